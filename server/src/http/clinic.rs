//! Who a request acts as: the clinic ([`Clinic`]) and, for the audit trail, the caller
//! ([`Caller`]: the actor, the request id, the client's address). Both come from the
//! authenticated [`Actor`] the authentication layer puts in the request's extensions. Every
//! handler scopes its queries by the clinic, so another clinic's rows are never found (404, as
//! if absent); every change of patient data hands the caller to the store, which writes the
//! audit row in the change's own transaction.
//!
//! Until the authentication layer exists, a request without an actor acts for the default
//! clinic, as `anonymous`.

use std::net::SocketAddr;

use axum::extract::{ConnectInfo, FromRequestParts};
use axum::http::request::Parts;
use axum::http::{Extensions, HeaderMap};

use crate::access::{Actor, Principal};
use crate::store::audit::ANONYMOUS;
use crate::store::{Caller, ClinicId};

#[derive(Debug, Clone)]
pub struct Clinic(pub ClinicId);

/// The clinic of the request whose extensions these are.
pub fn of_request(extensions: &Extensions) -> ClinicId {
    extensions
        .get::<Actor>()
        .map(|actor| actor.clinic.clone())
        .unwrap_or_else(ClinicId::default_clinic)
}

impl<S: Send + Sync> FromRequestParts<S> for Clinic {
    type Rejection = std::convert::Infallible;

    async fn from_request_parts(parts: &mut Parts, _state: &S) -> Result<Clinic, Self::Rejection> {
        Ok(Clinic(of_request(&parts.extensions)))
    }
}

/// The caller of a request: `actor` (when known) as the audit trail names it, the request's
/// `x-request-id` and the client's IP address (from `ConnectInfo`; none in process).
pub fn caller(actor: Option<&Actor>, extensions: &Extensions, headers: &HeaderMap) -> Caller {
    let (name, display) = actor_names(actor);
    Caller {
        actor: name,
        actor_name: display,
        request_id: headers
            .get(super::REQUEST_ID)
            .map(|v| String::from_utf8_lossy(v.as_bytes()).into_owned()),
        client: extensions
            .get::<ConnectInfo<SocketAddr>>()
            .map(|ConnectInfo(address)| address.ip().to_string()),
    }
}

/// How the audit trail names `actor` (`user:ID`, `token:ID`, or `anonymous` for none), and
/// its display name.
pub fn actor_names(actor: Option<&Actor>) -> (String, Option<String>) {
    match actor.map(|a| &a.principal) {
        Some(principal @ (Principal::User { name, .. } | Principal::Token { name, .. })) => {
            (principal.audit_name(), Some(name.clone()))
        }
        None => (ANONYMOUS.to_string(), None),
    }
}

impl<S: Send + Sync> FromRequestParts<S> for Caller {
    type Rejection = std::convert::Infallible;

    async fn from_request_parts(parts: &mut Parts, _state: &S) -> Result<Caller, Self::Rejection> {
        let actor = parts.extensions.get::<Actor>();
        Ok(caller(actor, &parts.extensions, &parts.headers))
    }
}
