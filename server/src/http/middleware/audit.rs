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
//! Each operation's action is the one its route declares (`crate::audit::AuditAction`, read from
//! the answer's `auth::Declared`); a request no operation answered (an unknown path, a method
//! the path does not have) is `api.METHOD`.

use axum::extract::{Request, State};
use axum::http::{HeaderValue, Method, header};
use axum::middleware::Next;
use axum::response::{IntoResponse, Response};

use crate::access::{Actor, ClinicId};
use crate::http::extract::clinic::{actor_names, caller};
use crate::http::middleware::auth::{Declared, Denied, PublicDocs};
use crate::http::middleware::idempotency::Replayed;
use crate::http::problem::{Kind, Problem};
use crate::store::{Action, Entry, Outcome, Store};

/// On an answer whose handler wrote its audit row in its own transaction: the middleware
/// writes none.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct AuditedInTransaction;

/// `response`, marked [`AuditedInTransaction`].
pub fn audited(mut response: Response) -> Response {
    response.extensions_mut().insert(AuditedInTransaction);
    response
}

/// In a failed sign-in's response extensions, for the audit trail: the user name it tried
/// when that is an existing user's, else `None`. A name no user has is often a password typed
/// into the wrong field: the append-only trail never keeps it (issue 19, item 9).
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct SignInName(pub Option<String>);

/// The clinic of the user a failed sign-in named, when that user exists (in the answer's
/// extensions, for the audit trail: the row is then that clinic's, so its admins see the
/// attempts on their users; the answer itself does not change).
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct SignInClinic(pub ClinicId);

/// The prefix of the paths the trail records (but the public docs under it).
const API_PREFIX: &str = "/api/";

/// The middleware: see the module comment.
pub async fn record(State(store): State<Store>, request: Request, next: Next) -> Response {
    let path = request.uri().path();
    // Everything under `/api/` is recorded, not only the operations: a credential tried on
    // `/api/x` or `/api/v1` must leave its row too.
    if !path.starts_with(API_PREFIX) {
        return next.run(request).await;
    }
    let method = request.method().clone();
    // Query values are patient data or credentials: never stored (`request_line`).
    let resource = super::request_line::written_down(request.uri());
    // The request id and the client's address, read before the request is handed on.
    let anonymous = caller(None, request.extensions(), request.headers());

    let response = next.run(request).await;
    if response
        .extensions()
        .get::<AuditedInTransaction>()
        .is_some()
        || response.extensions().get::<PublicDocs>().is_some()
    {
        return response;
    }
    let action = match response.extensions().get::<Declared>() {
        Some(Declared(action)) => Action::Operation(*action),
        None => no_operation(&method),
    };
    let status = response.status().as_u16();
    let (denied_actor, mut detail) = what_the_gate_and_sign_in_said(response.extensions());
    if response.extensions().get::<Replayed>().is_some() {
        detail = Some(
            "a replay: the first answer to this Idempotency-Key sent again, nothing done".into(),
        );
    }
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
                .get::<SignInClinic>()
                .map(|c| c.0.clone())
        });
    let mut who = anonymous;
    (who.actor, who.actor_name) = actor_names(actor.as_ref());
    let entry = Entry {
        clinic,
        caller: who,
        action,
        resource,
        outcome: outcome(status),
        status,
        detail,
    };
    match store.append_audit(&entry).await {
        Ok(()) => response,
        Err(error) => {
            tracing::error!(%error, action = %entry.action.text(), resource = %entry.resource,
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
    let denied = extensions.get::<Denied>();
    let tried = extensions.get::<SignInName>();
    let tried = tried.map(|SignInName(name)| match name {
        Some(name) => format!("user name {name:?}"),
        None => "a user name no user has".to_string(),
    });
    let detail = match (denied, tried) {
        (Some(d), Some(tried)) => Some(format!("{}; {tried}", d.reason)),
        (Some(d), None) => Some(d.reason.to_string()),
        (None, tried) => tried,
    };
    (denied.and_then(|d| d.actor.clone()), detail)
}

/// How a status ended a request: 401 and 403 refused it, other 4xx and 5xx failed.
fn outcome(status: u16) -> Outcome {
    match status {
        401 | 403 => Outcome::Denied,
        100..=399 => Outcome::Ok,
        _ => Outcome::Failed,
    }
}

/// The action of a request no operation answered: `api.METHOD`. The method as the request
/// spelled it is the client's: only the standard ones are named (the table's CHECK takes
/// lower-case letters only).
fn no_operation(method: &Method) -> Action {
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
    Action::NoOperation(if standard.contains(method) {
        method.as_str().to_ascii_lowercase()
    } else {
        "other".to_string()
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn outcomes_follow_the_status() {
        assert_eq!(outcome(200), Outcome::Ok);
        assert_eq!(outcome(204), Outcome::Ok);
        assert_eq!(outcome(401), Outcome::Denied);
        assert_eq!(outcome(403), Outcome::Denied);
        assert_eq!(outcome(404), Outcome::Failed);
        assert_eq!(outcome(503), Outcome::Failed);
    }

    #[test]
    fn a_request_no_operation_answered_is_named_by_its_method() {
        assert_eq!(no_operation(&Method::GET).text(), "api.get");
        assert_eq!(no_operation(&Method::PUT).text(), "api.put");
        let odd = Method::from_bytes(b"1PURGE").unwrap();
        assert_eq!(no_operation(&odd).text(), "api.other");
    }
}
