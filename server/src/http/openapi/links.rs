//! The OpenAPI links between operations ([`LINKS`]), which schemathesis follows to chain
//! requests (create, then read, change, delete).

use utoipa::Modify;
use utoipa::openapi::{OpenApi as Document, RefOr};

/// OpenAPI links: (operation, status, link to operation, its path parameter, the runtime
/// expression giving the value). Lists link their first item, so a client (or schemathesis)
/// can walk from `GET /patients` to the demo's recording, and from it to its fits.
pub const LINKS: &[(&str, &str, &str, &str, &str)] = &[
    (
        "create_patient",
        "201",
        "get_patient",
        "patient_id",
        "$response.body#/id",
    ),
    (
        "create_patient",
        "201",
        "update_patient",
        "patient_id",
        "$response.body#/id",
    ),
    (
        "create_patient",
        "201",
        "delete_patient",
        "patient_id",
        "$response.body#/id",
    ),
    (
        "create_patient",
        "201",
        "create_session",
        "patient_id",
        "$response.body#/id",
    ),
    (
        "create_patient",
        "201",
        "list_sessions",
        "patient_id",
        "$response.body#/id",
    ),
    (
        "list_patients",
        "200",
        "get_patient",
        "patient_id",
        "$response.body#/items/0/id",
    ),
    (
        "list_patients",
        "200",
        "list_sessions",
        "patient_id",
        "$response.body#/items/0/id",
    ),
    (
        "create_session",
        "201",
        "get_session",
        "session_id",
        "$response.body#/id",
    ),
    (
        "create_session",
        "201",
        "update_session",
        "session_id",
        "$response.body#/id",
    ),
    (
        "create_session",
        "201",
        "delete_session",
        "session_id",
        "$response.body#/id",
    ),
    (
        "create_session",
        "201",
        "upload_recording",
        "session_id",
        "$response.body#/id",
    ),
    (
        "create_session",
        "201",
        "list_recordings",
        "session_id",
        "$response.body#/id",
    ),
    (
        "list_sessions",
        "200",
        "get_session",
        "session_id",
        "$response.body#/items/0/id",
    ),
    (
        "list_sessions",
        "200",
        "list_recordings",
        "session_id",
        "$response.body#/items/0/id",
    ),
    (
        "upload_recording",
        "201",
        "get_recording",
        "recording_id",
        "$response.body#/id",
    ),
    (
        "upload_recording",
        "201",
        "get_recording_file",
        "recording_id",
        "$response.body#/id",
    ),
    (
        "upload_recording",
        "201",
        "delete_recording",
        "recording_id",
        "$response.body#/id",
    ),
    (
        "list_recordings",
        "200",
        "get_recording",
        "recording_id",
        "$response.body#/items/0/id",
    ),
    (
        "list_recordings",
        "200",
        "get_recording_file",
        "recording_id",
        "$response.body#/items/0/id",
    ),
    (
        "create_profile",
        "201",
        "get_profile",
        "profile_id",
        "$response.body#/id",
    ),
    (
        "create_profile",
        "201",
        "update_profile",
        "profile_id",
        "$response.body#/id",
    ),
    (
        "create_profile",
        "201",
        "delete_profile",
        "profile_id",
        "$response.body#/id",
    ),
    (
        "list_profiles",
        "200",
        "get_profile",
        "profile_id",
        "$response.body#/items/0/id",
    ),
    (
        "list_recordings",
        "200",
        "list_fits",
        "recording_id",
        "$response.body#/items/0/id",
    ),
    (
        "get_recording",
        "200",
        "list_fits",
        "recording_id",
        "$response.body#/id",
    ),
    (
        "get_recording",
        "200",
        "create_fit",
        "recording_id",
        "$response.body#/id",
    ),
    (
        "create_fit",
        "201",
        "get_fit",
        "fit_id",
        "$response.body#/id",
    ),
    (
        "create_fit",
        "201",
        "get_fit_curves_csv",
        "fit_id",
        "$response.body#/id",
    ),
    (
        "create_fit",
        "201",
        "get_fit_curves_mot",
        "fit_id",
        "$response.body#/id",
    ),
    (
        "create_fit",
        "201",
        "delete_fit",
        "fit_id",
        "$response.body#/id",
    ),
    (
        "list_fits",
        "200",
        "get_fit",
        "fit_id",
        "$response.body#/items/0/id",
    ),
    (
        "list_fits",
        "200",
        "get_fit_curves_csv",
        "fit_id",
        "$response.body#/items/0/id",
    ),
    (
        "list_fits",
        "200",
        "get_fit_curves_mot",
        "fit_id",
        "$response.body#/items/0/id",
    ),
];

/// Adds [`LINKS`] to the responses they start from.
pub struct Links;

impl Modify for Links {
    fn modify(&self, doc: &mut Document) {
        for &(from, status, to, parameter, expression) in LINKS {
            let response = doc
                .paths
                .paths
                .values_mut()
                .flat_map(|item| {
                    [
                        &mut item.get,
                        &mut item.post,
                        &mut item.patch,
                        &mut item.put,
                        &mut item.delete,
                    ]
                })
                .flatten()
                .filter(|op| op.operation_id.as_deref() == Some(from))
                .find_map(|op| op.responses.responses.get_mut(status));
            let Some(RefOr::T(response)) = response else {
                panic!("LINKS: no response {status} of {from}");
            };
            {
                let link = utoipa::openapi::link::Link::builder()
                    .operation_id(to)
                    .parameter(parameter, expression)
                    .build();
                response.links.insert(to.to_string(), RefOr::T(link));
            }
        }
    }
}
