//! The role a handler needs, in its signature: [`Viewer`], [`Clinician`] or [`Admin`], each
//! the request's authenticated actor. The gate (`middleware::auth::check`) admits a request
//! by its route's declaration (`op(AuditAction::X, ...)` in `http::routes`); the extractor
//! says the same thing where the handler is written, and refuses to run when the two
//! disagree (a 500 naming both: a programming error, which the test calling every route with
//! its declared role finds), so a handler cannot be routed under a weaker declaration than
//! it was written for, nor a stronger one silently.

use axum::extract::FromRequestParts;
use axum::http::request::Parts;

use crate::access::{Access, Actor, Role};
use crate::http::middleware::auth::Declared;
use crate::http::problem::{Kind, Problem};

/// The actor of a request, checked against the role `needed` and the route's declaration.
fn actor_for(parts: &Parts, needed: Role) -> Result<Actor, Problem> {
    let declared = parts.extensions.get::<Declared>().map(|d| d.0);
    match declared.map(|action| action.access()) {
        Some(Access::Needs(role)) if role == needed => {}
        other => {
            return Err(Problem::internal(format!(
                "the handler needs a {needed} but its route is declared {}",
                match (declared, other) {
                    (Some(action), Some(Access::Needs(role))) =>
                        format!("{} (a {role})", action.as_str()),
                    (Some(action), _) => format!("{} (public)", action.as_str()),
                    (None, _) => "nowhere (no `op`)".to_string(),
                }
            )));
        }
    }
    let actor = parts
        .extensions
        .get::<Actor>()
        .cloned()
        .ok_or_else(|| Problem::internal("a request reached a handler without an actor"))?;
    // The gate admitted it by the same role; this holds should the gate ever be bypassed.
    if !actor.role.includes(needed) {
        return Err(Problem::new(
            Kind::Forbidden,
            format!("a {} may not do this: it needs a {needed}", actor.role),
        ));
    }
    Ok(actor)
}

macro_rules! role_extractor {
    ($(#[$doc:meta])* $name:ident, $role:expr) => {
        $(#[$doc])*
        #[derive(Debug, Clone)]
        pub struct $name(pub Actor);

        impl<S: Send + Sync> FromRequestParts<S> for $name {
            type Rejection = Problem;

            async fn from_request_parts(parts: &mut Parts, _: &S) -> Result<$name, Problem> {
                actor_for(parts, $role).map($name)
            }
        }
    };
}

role_extractor!(
    /// A handler for viewers and up (reads).
    Viewer,
    Role::Viewer
);
role_extractor!(
    /// A handler for clinicians and up (changes of patient data, fits, simulations).
    Clinician,
    Role::Clinician
);
role_extractor!(
    /// A handler for admins (users, tokens, the audit trail).
    Admin,
    Role::Admin
);

#[cfg(test)]
mod tests {
    use axum::Router;
    use axum::body::Body;
    use axum::http::{Request, StatusCode, header};
    use tower::ServiceExt;

    use super::*;
    use crate::audit::AuditAction;
    use crate::store::{ClinicId, Store};

    /// A route declared for viewers whose handler asks for a clinician fails (500, naming
    /// both), even for an admin whom both would admit; the same handler under a clinician's
    /// declaration answers.
    #[tokio::test]
    async fn a_handler_whose_role_is_not_its_routes_declaration_fails() {
        let dir = tempfile::tempdir().unwrap();
        let store = Store::open(&dir.path().join("roles.db")).await.unwrap();
        let clinic = ClinicId::default_clinic();
        let admin = store
            .create_token(&clinic, "admin", Role::Admin, None)
            .await
            .unwrap()
            .secret;
        async fn handler(Clinician(actor): Clinician) -> String {
            actor.role.to_string()
        }
        let routed = |action: AuditAction| {
            let router = Router::new().route(
                "/api/v1/x",
                axum::routing::get(handler).route_layer(axum::middleware::from_fn(
                    move |request, next| {
                        crate::http::middleware::auth::check(action, request, next)
                    },
                )),
            );
            router.layer(axum::Extension(store.clone()))
        };
        let call = |router: Router| {
            router.oneshot(
                Request::builder()
                    .uri("/api/v1/x")
                    .header(header::AUTHORIZATION, format!("Bearer {admin}"))
                    .body(Body::empty())
                    .unwrap(),
            )
        };
        let wrong = call(routed(AuditAction::PatientList)).await.unwrap();
        assert_eq!(wrong.status(), StatusCode::INTERNAL_SERVER_ERROR);
        let right = call(routed(AuditAction::PatientCreate)).await.unwrap();
        assert_eq!(right.status(), StatusCode::OK);
        let text = axum::body::to_bytes(right.into_body(), 100).await.unwrap();
        assert_eq!(&text[..], b"admin");
        store.close().await;
    }
}
