//! The clinic a request acts for. Until accounts exist it is the one default clinic; the
//! authentication layer will put the caller's [`ClinicId`] in the request's extensions, and
//! every handler already scopes its queries by what this extractor gives.

use axum::extract::FromRequestParts;
use axum::http::request::Parts;

use crate::store::ClinicId;

#[derive(Debug, Clone)]
pub struct Clinic(pub ClinicId);

impl<S: Send + Sync> FromRequestParts<S> for Clinic {
    type Rejection = std::convert::Infallible;

    async fn from_request_parts(parts: &mut Parts, _state: &S) -> Result<Clinic, Self::Rejection> {
        Ok(Clinic(
            parts
                .extensions
                .get::<ClinicId>()
                .cloned()
                .unwrap_or_else(ClinicId::default_clinic),
        ))
    }
}
