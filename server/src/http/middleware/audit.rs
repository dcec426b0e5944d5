//! The audit trail over HTTP: [`record`], the middleware that writes one row for every
//! request under `/api/v1` that its handler did not already audit in its own transaction
//! (`resources::audit` reads them back: `GET /api/v1/audit`).
//!
//! - A handler whose change (of patient data, or an account change: users, tokens,
//!   passwords, sign-in, sign-out, setup) wrote its row in the change's transaction (the
//!   store's write methods take a `store::Caller` for that) marks its answer
//!   [`AuditedInTransaction`] (with [`audited`]); the middleware then writes nothing more.
//!   Everything else gets its row here, after the inner service answered and before the
//!   answer leaves: reads, lists, searches, exports, file downloads, `simulate` and
//!   `dynamics`, requests that failed (a 404, a 422, a write that lost to another), denied
//!   attempts (401, 403) and failed sign-ins, on every path the gate guards.
//! - The actor is the one the authentication layer (`http::auth`) put in the answer's
//!   extensions, or the one its `Denied` names; a request without one (a 401, a failed
//!   sign-in) is `anonymous`, for no known clinic.
//! - **A request whose row cannot be written is not answered**: the client gets 503 instead
//!   of the answer (every access is recorded, so a read that cannot be recorded is not
//!   served; nothing was changed either, since a change writes its row in its own
//!   transaction). The row of such a 503 is the one that failed.
//! - Rows of reads are written by the store in batches (one transaction for the rows of
//!   every request waiting at that moment, each request answered only once its row
//!   committed): see `store::audit`.
//! - The middleware sits outside the authentication layer (which answers 401 and 403 itself)
//!   and inside the body limits; the time limit is outside it too, so a request stopped by
//!   the time limit or refused for its size before reaching it has no row (nothing was read
//!   or changed).
//!
//! ## Actions
//!
//! `KIND.VERB` from the method and the path ([`action`]): `patient.list` / `patient.create`
//! (`/patients`), `patient.read` / `patient.update` / `patient.delete` (`/patients/{id}`), the
//! same for sessions, recordings, fits and profiles, and `recording.upload` (a POST of a
//! session's recordings), `recording.file` (the original bytes), `fit.export` (a fit's
//! curves), `simulation.run`, `simulation.dynamics` (`/dynamics`), `audit.list`,
//! `auth.sign_in` and the other `auth.*`, `user.*`, `token.*`; a path no route has is
//! `api.METHOD`.

use axum::extract::{Request, State};
use axum::http::{HeaderValue, Method, header};
use axum::middleware::Next;
use axum::response::{IntoResponse, Response};

use crate::access::Actor;
use crate::http::extract::clinic::{actor_names, caller};
use crate::http::problem::{Kind, Problem};
use crate::store::{Entry, Store};

/// On an answer whose handler wrote its audit row in its own transaction: the middleware
/// writes none.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct AuditedInTransaction;

/// `response`, marked [`AuditedInTransaction`].
pub fn audited(mut response: Response) -> Response {
    response.extensions_mut().insert(AuditedInTransaction);
    response
}

/// The prefix of the paths the trail records.
const API_PREFIX: &str = "/api/v1/";

/// The middleware: see the module comment.
pub async fn record(State(store): State<Store>, request: Request, next: Next) -> Response {
    let path = request.uri().path();
    // Everything the gate guards is recorded, not only the API's own paths: a credential
    // tried on `/api/x` or `/api/v1` must leave its row too.
    let guarded = !matches!(
        crate::http::middleware::auth::access(request.method(), path),
        crate::http::middleware::auth::Access::Public
    );
    if !path.starts_with(API_PREFIX) && !guarded {
        return next.run(request).await;
    }
    let method = request.method().clone();
    let action = action(&method, path);
    let resource = request
        .uri()
        .path_and_query()
        .map_or_else(|| path.to_string(), |pq| pq.as_str().to_string());
    // The request id and the client's address, read before the request is handed on.
    let anonymous = caller(None, request.extensions(), request.headers());

    let response = next.run(request).await;
    if response
        .extensions()
        .get::<AuditedInTransaction>()
        .is_some()
    {
        return response;
    }
    let status = response.status().as_u16();
    let (denied_actor, detail) = what_the_gate_and_sign_in_said(response.extensions());
    let actor = response
        .extensions()
        .get::<Actor>()
        .cloned()
        .or(denied_actor);
    // A request that named no actor (a 401, a failed sign-in) is for no known clinic, except
    // a failed sign-in as an existing user: that user's clinic.
    let clinic = actor
        .as_ref()
        .map(|actor| actor.clinic.clone())
        .or_else(|| {
            response
                .extensions()
                .get::<crate::http::resources::accounts::SignInClinic>()
                .map(|c| c.0.clone())
        });
    let mut who = anonymous;
    (who.actor, who.actor_name) = actor_names(actor.as_ref());
    let entry = Entry {
        clinic,
        caller: who,
        action,
        resource,
        status,
        detail,
    };
    match store.append_audit(&entry).await {
        Ok(()) => response,
        Err(error) => {
            tracing::error!(%error, action = %entry.action, resource = %entry.resource,
                "an access could not be recorded in the audit trail: answering 503 instead");
            Problem::new(
                Kind::Unavailable,
                "this access could not be recorded in the audit trail, so it was not \
                 answered: retry in a moment",
            )
            .with_header(header::RETRY_AFTER, HeaderValue::from_static("1"))
            .into_response()
        }
    }
}

/// What the authentication layer and the sign-in handler put in an answer's extensions
/// (CONTRACT9, interface 4): the actor a denial names, and the row's `detail` (why it was
/// denied; the user name a failed sign-in tried).
fn what_the_gate_and_sign_in_said(
    extensions: &axum::http::Extensions,
) -> (Option<Actor>, Option<String>) {
    let denied = extensions.get::<crate::http::middleware::auth::Denied>();
    let tried = extensions.get::<crate::http::resources::accounts::SignInName>();
    let detail = match (denied, tried) {
        (Some(d), Some(crate::http::resources::accounts::SignInName(name))) => {
            Some(format!("{}; user name {name:?}", d.reason))
        }
        (Some(d), None) => Some(d.reason.to_string()),
        (None, Some(crate::http::resources::accounts::SignInName(name))) => {
            Some(format!("user name {name:?}"))
        }
        (None, None) => None,
    };
    (denied.and_then(|d| d.actor.clone()), detail)
}

/// The singular names of the API's collections, for [`action`].
const KINDS: &[(&str, &str)] = &[
    ("patients", "patient"),
    ("sessions", "session"),
    ("recordings", "recording"),
    ("fits", "fit"),
    ("profiles", "profile"),
    ("users", "user"),
    ("tokens", "token"),
];

/// The action of a request: `KIND.VERB` (see the module comment).
pub fn action(method: &Method, path: &str) -> String {
    let segments: Vec<&str> = path
        .trim_start_matches(API_PREFIX)
        .trim_end_matches('/')
        .split('/')
        .collect();
    let kind = |collection: &str| {
        KINDS
            .iter()
            .find(|(plural, _)| *plural == collection)
            .map(|(_, singular)| *singular)
    };
    let reads = matches!(*method, Method::GET | Method::HEAD);
    let verb = |on_item: bool| -> Option<&'static str> {
        Some(match (method.clone(), on_item) {
            (_, false) if reads => "list",
            (Method::POST, false) => "create",
            (_, true) if reads => "read",
            (Method::PATCH | Method::PUT, true) => "update",
            (Method::DELETE, true) => "delete",
            _ => return None,
        })
    };
    let named = match segments.as_slice() {
        ["simulate"] => Some("simulation.run".to_string()),
        ["dynamics"] => Some("simulation.dynamics".to_string()),
        ["audit"] => reads.then(|| "audit.list".to_string()),
        ["auth", operation] => operation_name(operation).map(|op| format!("auth.{op}")),
        ["sessions", _, "recordings"] if *method == Method::POST => {
            Some("recording.upload".to_string())
        }
        ["recordings", _, "file"] if reads => Some("recording.file".to_string()),
        ["fits", _, "curves.csv" | "curves.mot"] if reads => Some("fit.export".to_string()),
        [collection] => kind(collection)
            .zip(verb(false))
            .map(|(k, v)| format!("{k}.{v}")),
        [collection, _] => kind(collection)
            .zip(verb(true))
            .map(|(k, v)| format!("{k}.{v}")),
        // A collection under an item (a patient's sessions, a recording's fits).
        [parent, _, collection] if kind(parent).is_some() && kind(collection).is_some() => {
            kind(collection)
                .zip(verb(false))
                .map(|(k, v)| format!("{k}.{v}"))
        }
        // An operation on an item (a token's `revoke`...).
        [collection, _, operation] => kind(collection)
            .zip(operation_name(operation))
            .map(|(k, op)| format!("{k}.{op}")),
        _ => None,
    };
    named.unwrap_or_else(|| {
        // The method as the request spelled it is the client's: only the standard ones are
        // named (the table's CHECK takes lower-case letters only).
        let standard = [
            Method::GET,
            Method::HEAD,
            Method::POST,
            Method::PUT,
            Method::PATCH,
            Method::DELETE,
            Method::OPTIONS,
            Method::TRACE,
            Method::CONNECT,
        ];
        let verb = if standard.contains(method) {
            method.as_str().to_ascii_lowercase()
        } else {
            "other".to_string()
        };
        format!("api.{verb}")
    })
}

/// A path segment as an action's verb: lower-case letters with `-` or `_` (as `_`), at most
/// 32; anything else is not an operation this service names.
fn operation_name(segment: &str) -> Option<String> {
    let ok = !segment.is_empty()
        && segment.len() <= 32
        && segment.starts_with(|c: char| c.is_ascii_lowercase())
        && segment
            .chars()
            .all(|c| c.is_ascii_lowercase() || c == '-' || c == '_');
    ok.then(|| segment.replace('-', "_"))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn actions_are_named_from_the_method_and_the_path() {
        let cases = [
            (Method::GET, "/api/v1/patients", "patient.list"),
            (Method::POST, "/api/v1/patients", "patient.create"),
            (Method::GET, "/api/v1/patients/p1", "patient.read"),
            (Method::HEAD, "/api/v1/patients/p1", "patient.read"),
            (Method::PATCH, "/api/v1/patients/p1", "patient.update"),
            (Method::DELETE, "/api/v1/patients/p1", "patient.delete"),
            (Method::GET, "/api/v1/patients/p1/sessions", "session.list"),
            (
                Method::POST,
                "/api/v1/patients/p1/sessions",
                "session.create",
            ),
            (Method::GET, "/api/v1/sessions/s1", "session.read"),
            (
                Method::GET,
                "/api/v1/sessions/s1/recordings",
                "recording.list",
            ),
            (
                Method::POST,
                "/api/v1/sessions/s1/recordings",
                "recording.upload",
            ),
            (Method::GET, "/api/v1/recordings/r1", "recording.read"),
            (Method::GET, "/api/v1/recordings/r1/file", "recording.file"),
            (Method::GET, "/api/v1/recordings/r1/fits", "fit.list"),
            (Method::POST, "/api/v1/recordings/r1/fits", "fit.create"),
            (Method::DELETE, "/api/v1/fits/f1", "fit.delete"),
            (Method::GET, "/api/v1/fits/f1/curves.csv", "fit.export"),
            (Method::GET, "/api/v1/fits/f1/curves.mot", "fit.export"),
            (Method::PATCH, "/api/v1/profiles/x", "profile.update"),
            (Method::POST, "/api/v1/simulate", "simulation.run"),
            (Method::POST, "/api/v1/dynamics", "simulation.dynamics"),
            (Method::GET, "/api/v1/audit", "audit.list"),
            (Method::POST, "/api/v1/auth/sign-in", "auth.sign_in"),
            (Method::POST, "/api/v1/auth/sign-out", "auth.sign_out"),
            (Method::POST, "/api/v1/tokens/t1/revoke", "token.revoke"),
            (Method::GET, "/api/v1/users", "user.list"),
            (Method::GET, "/api/v1/nonsense", "api.get"),
            (Method::PUT, "/api/v1/patients", "api.put"),
            (Method::GET, "/api/v1/fits/f1/Weird%20", "api.get"),
            (Method::GET, "/api/v1/a/b/c/d", "api.get"),
        ];
        for (method, path, expected) in cases {
            assert_eq!(action(&method, path), expected, "{method} {path}");
        }
    }
}
