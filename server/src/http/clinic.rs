//! The clinic a request acts for: the authenticated [`Actor`]'s, which the authentication
//! layer puts in the request's extensions. Every handler scopes its queries by what this
//! extractor gives, so another clinic's rows are never found (404, as if absent).
//!
//! Until the authentication layer exists, a request without an actor acts for the default
//! clinic.

use axum::extract::FromRequestParts;
use axum::http::Extensions;
use axum::http::request::Parts;

use crate::access::Actor;
use crate::store::ClinicId;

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
