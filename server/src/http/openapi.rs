//! # The OpenAPI 3.1 document, built from the routes themselves
//!
//! [`super::routes`] registers every operation with `utoipa_axum`'s `routes!`, which takes the
//! handler's `#[utoipa::path]` annotation and its axum route together: an operation cannot be
//! served without being documented, or documented at a path it is not served at. [`document`]
//! is that router's document plus [`ApiDoc`] (info, tags, the problem responses), the
//! kinematics crate's schemas, and what [`complete`] applies to every operation: each
//! response carries `x-request-id`, each operation can answer 500 and 503 ([`EveryResponse`]),
//! the two security schemes with the 401 and 403 of every protected operation and the role it
//! needs (`x-required-role`), from `super::auth::access` ([`Security`]), and the [`LINKS`]
//! between operations. `openapi/openapi.json` is this document,
//! pretty-printed (`exofit openapi` prints it; `tests/api/openapi.rs` fails when they differ).
//!
//! ## Adding a route (the pattern to copy)
//!
//! 1. On the handler (see `sessions.rs`):
//!    `#[utoipa::path(get, operation_id = "get_thing", path = "/things/{thing_id}",
//!    tag = "things", params(...), request_body(...), responses(...))]`.
//!    - `operation_id`: unique, `verb_noun` (the default, the function name, repeats).
//!    - `path`: relative to where the router is nested (`/api/v1`), as axum writes it.
//!    - `params`: path parameters `("thing_id" = String, Path, description = THING_ID)`; query
//!      parameters as a struct deriving [`utoipa::IntoParams`] (`query::PageQuery` for lists);
//!      `IfMatch` (from here) on PATCH and DELETE; `IdempotencyKey` (from here) on a POST that
//!      creates, which also goes under `super::idempotency::guard` in [`super::routes`]
//!      ([`Idempotency`] adds the answers the guard can give).
//!    - `request_body(content = NewThing, content_type = "application/json")`: a schema of
//!      exactly what the handler accepts (a doc-only struct deriving `ToSchema` with
//!      `#[serde(deny_unknown_fields)]`, its lengths, ranges and patterns the handler's own
//!      rules, and a unit test that its fields are the handler's list); merge patches with
//!      `content_type = "application/merge-patch+json"`.
//!    - `responses`: the success with its `body` and `headers` (`ETag`, `Location`), then
//!      EVERY error the handler can answer, as `(status = 404, response = NotFound)` with the
//!      problem responses below (`application/problem+json`, the [`Problem`] schema). Leave
//!      out 500 and 503 ([`EveryResponse`] adds them), and 401 and 403 ([`Security`] adds
//!      them, and `security: []` on a public operation, from `super::auth::access`: a route
//!      needing another role than its method's is a line there).
//! 2. In [`super::routes`], `.routes(routes!(things::show, things::update, things::delete))`:
//!    ONE `routes!` per path (handlers of different paths in one `routes!` panic at runtime).
//!    A route needing its own layer (a body limit) goes in its own `OpenApiRouter`, merged.
//! 3. If the operation answers with an id another operation takes, add rows to [`LINKS`]
//!    (schemathesis follows links to chain requests: create, then read, change, delete).
//! 4. Schemas named in an annotation are collected with it; a new tag goes in [`ApiDoc`]'s
//!    `tags`, a new problem response in `problem_responses!` and [`ApiDoc`]'s `responses`.
//! 5. `cargo run -q -- openapi > openapi/openapi.json`, then `tests/contract/run`.
//!
//! [`Problem`]: super::problem::ProblemBody

use axum::http::Method;
use utoipa::openapi::header::HeaderBuilder;
use utoipa::openapi::security::{
    ApiKey, ApiKeyValue, HttpAuthScheme, HttpBuilder, SecurityRequirement, SecurityScheme,
};
use utoipa::openapi::{ObjectBuilder, OpenApi as Document, RefOr, Type};
use utoipa::{Modify, OpenApi, ToResponse};

use super::auth::{Access, CSRF_COOKIE, CSRF_HEADER, SESSION_COOKIE};
use super::problem::{FieldError, ProblemBody};

/// Info, tags and the components no annotation names directly.
#[derive(OpenApi)]
#[openapi(
    info(
        title = "exofit",
        description = "Fits a one-motor seven-link leg exoskeleton to a patient's recorded gait: \
                       patients, their sessions (visits) and recordings, each recording's gait \
                       analysis and fits, device profiles, the linkage's simulation. Errors are RFC 9457 `application/problem+json`. \
                       Every operation except health, sign-in and setup needs credentials: an API token \
                       (`Authorization: Bearer exo_...`, the `bearer` scheme) or the session cookie of a \
                       user signed in on the page (the `session` scheme); without valid ones it answers \
                       401, and 403 when the actor's role (`x-required-role` on each operation: viewer \
                       < clinician < admin) may not act. Each clinic sees only its own data.",
    ),
    tags(
        (name = "patients", description = "Patients of the clinic"),
        (name = "sessions", description = "Visits: date, clinician, that visit's body measurements"),
        (name = "recordings", description = "Gait recordings, their analysis and their original bytes"),
        (name = "fits", description = "Fits of the device to a recording, and their curves as CSV and OpenSim .mot"),
        (name = "profiles", description = "Device profiles: the built-in `default` (read-only) and the clinic's own"),
        (name = "simulate", description = "The linkage over a crank turn, for a geometry: its motion (`/simulate`) and its dynamics (`/dynamics`, for an unloaded leg)"),
        (name = "health", description = "Liveness and readiness"),
        (name = "auth", description = "Signing in on the page (session cookie and CSRF token), signing out, the caller, password changes, the first admin's setup"),
        (name = "users", description = "The clinic's users (admins only)"),
        (name = "tokens", description = "The clinic's API tokens (admins only): shown once, stored as a hash, revocable"),
        (name = "audit", description = "The audit trail of every access to patient data, sign-in and denied attempt (admins only)"),
    ),
    components(
        schemas(ProblemBody, FieldError),
        responses(
            BadRequest,
            NotFound,
            MethodNotAllowed,
            Conflict,
            Gone,
            PreconditionFailed,
            PayloadTooLarge,
            UnsupportedMediaType,
            Validation,
            RecordingRejected,
            FitRejected,
            FitBusy,
            Internal,
            Unavailable,
            Unauthenticated,
            Forbidden,
        ),
    ),
)]
pub struct ApiDoc;

/// The whole document: the routes' operations, [`ApiDoc`], and the kinematics schemas.
pub fn document() -> Document {
    complete(super::routes().split_for_parts().1)
}

/// The routes' document with the version and the kinematics schemas added.
pub fn complete(mut doc: Document) -> Document {
    // After the routes are in: a derive's `modifiers` would run before them.
    EveryResponse.modify(&mut doc);
    Idempotency.modify(&mut doc);
    CompressedBodies.modify(&mut doc);
    Security.modify(&mut doc);
    Links.modify(&mut doc);
    doc.info.version = env!("CARGO_PKG_VERSION").to_string();
    let kinematics = kinematics::schema::KinematicsSchemas::openapi();
    if let (Some(ours), Some(theirs)) = (doc.components.as_mut(), kinematics.components) {
        ours.schemas.extend(theirs.schemas);
    }
    doc
}

/// The document as committed: pretty JSON with a final newline (the maps inside utoipa's
/// document are ordered, so the text is the same from run to run).
pub fn document_json() -> String {
    let mut text =
        serde_json::to_string_pretty(&document()).expect("the document serialises as JSON");
    text.push('\n');
    text
}

/// `If-Match` on a change or a delete.
#[derive(utoipa::IntoParams)]
#[into_params(parameter_in = Header)]
pub struct IfMatch {
    /// The resource's `ETag` as last read (`"3"`), or `*`; absent, the change is unconditional.
    /// Another version answers 412.
    #[param(rename = "If-Match", nullable = false, example = "\"1\"")]
    pub if_match: Option<String>,
}

/// `Idempotency-Key` on a POST that creates (`super::idempotency` reads it).
#[derive(utoipa::IntoParams)]
#[into_params(parameter_in = Header)]
pub struct IdempotencyKey {
    /// Any 1 to 255 printable ASCII characters (a UUID is a good key), new for each new
    /// request: a retry with the same key and request (query and body) answers the first
    /// answer again (`Idempotent-Replayed: true`) and creates nothing; another request with the
    /// key answers 422, and a retry while the first still runs 409. Keys are the clinic's own,
    /// per route, kept 24 hours; 5xx answers are not kept (a retry runs again).
    #[param(
        rename = "Idempotency-Key",
        nullable = false,
        min_length = 1,
        max_length = 255,
        pattern = r"^[\x20-\x7e]*[\x21-\x7e][\x20-\x7e]*$",
        example = "5f0c2a54-3f4e-4d0b-9a57-0d7d6c1e4b21"
    )]
    pub idempotency_key: Option<String>,
}

/// The answers an operation taking `Idempotency-Key` may get from the guard: 400 (a
/// malformed key), 409 (the key's first request still runs), 413 (the body read to hash it),
/// 422 (the key was used for another request).
pub struct Idempotency;

impl Modify for Idempotency {
    fn modify(&self, doc: &mut Document) {
        for item in doc.paths.paths.values_mut() {
            let Some(operation) = item.post.as_mut() else {
                continue;
            };
            let takes_key = operation.parameters.iter().flatten().any(|p| {
                matches!(p, RefOr::T(p) if p.name == "Idempotency-Key"
                    && p.parameter_in == utoipa::openapi::path::ParameterIn::Header)
            });
            if !takes_key {
                continue;
            }
            for (status, name) in [
                ("400", "BadRequest"),
                ("409", "Conflict"),
                ("413", "PayloadTooLarge"),
                ("422", "Validation"),
            ] {
                operation
                    .responses
                    .responses
                    .entry(status.to_string())
                    .or_insert_with(|| RefOr::Ref(utoipa::openapi::Ref::from_response_name(name)));
            }
        }
    }
}

/// 415 on every operation with a body: a body in a `Content-Encoding` other than `gzip`,
/// `deflate` or `identity` is refused (gzip and deflate are decompressed, the body limits
/// counting the decompressed bytes).
pub struct CompressedBodies;

impl Modify for CompressedBodies {
    fn modify(&self, doc: &mut Document) {
        for item in doc.paths.paths.values_mut() {
            for operation in [&mut item.post, &mut item.patch, &mut item.put]
                .into_iter()
                .flatten()
                .filter(|op| op.request_body.is_some())
            {
                operation
                    .responses
                    .responses
                    .entry("415".to_string())
                    .or_insert_with(|| {
                        RefOr::Ref(utoipa::openapi::Ref::from_response_name(
                            "UnsupportedMediaType",
                        ))
                    });
            }
        }
    }
}

/// The names of the two security schemes.
pub const BEARER_SCHEME: &str = "bearer";
pub const SESSION_SCHEME: &str = "session";

/// Authentication and roles, from `super::auth::access` (the gate's own table): the two
/// schemes, either of them required everywhere, `security: []` on public operations, and on
/// every other one the 401 and 403 answers and `x-required-role`.
pub struct Security;

impl Modify for Security {
    fn modify(&self, doc: &mut Document) {
        let components = doc.components.get_or_insert_with(Default::default);
        components.add_security_scheme(
            BEARER_SCHEME,
            SecurityScheme::Http(
                HttpBuilder::new()
                    .scheme(HttpAuthScheme::Bearer)
                    .bearer_format("exo_ + 43 base64url characters")
                    .description(Some(
                        "An API token of the clinic (`exofit token create`, or an admin through \
                         `/api/v1/tokens`): `Authorization: Bearer exo_...`. Its role is the \
                         token's; it may expire and be revoked. No CSRF token is needed.",
                    ))
                    .build(),
            ),
        );
        components.add_security_scheme(
            SESSION_SCHEME,
            SecurityScheme::ApiKey(ApiKey::Cookie(ApiKeyValue::with_description(
                SESSION_COOKIE.to_string(),
                format!(
                    "The session of a user signed in on the page (`POST /api/v1/auth/sign-in`): \
                     an HttpOnly, SameSite=Strict cookie, ended by signing out or after a time \
                     without use. Every POST, PUT, PATCH and DELETE made with it must also send \
                     the `{CSRF_COOKIE}` cookie's value (also the sign-in answer's `csrf_token`) \
                     in the `{CSRF_HEADER}` header, or it answers 403 (`csrf`)."
                ),
            ))),
        );
        doc.security = Some(vec![
            SecurityRequirement::new(BEARER_SCHEME, Vec::<String>::new()),
            SecurityRequirement::new(SESSION_SCHEME, Vec::<String>::new()),
        ]);
        for (path, item) in doc.paths.paths.iter_mut() {
            for (method, operation) in [
                (Method::GET, &mut item.get),
                (Method::POST, &mut item.post),
                (Method::PUT, &mut item.put),
                (Method::PATCH, &mut item.patch),
                (Method::DELETE, &mut item.delete),
                (Method::HEAD, &mut item.head),
                (Method::OPTIONS, &mut item.options),
            ] {
                let Some(operation) = operation.as_mut() else {
                    continue;
                };
                let Access::Needs(role) = super::auth::access(&method, path) else {
                    operation.security = Some(Vec::new());
                    continue;
                };
                for (status, name) in [("401", "Unauthenticated"), ("403", "Forbidden")] {
                    operation
                        .responses
                        .responses
                        .entry(status.to_string())
                        .or_insert_with(|| {
                            RefOr::Ref(utoipa::openapi::Ref::from_response_name(name))
                        });
                }
                operation
                    .extensions
                    .get_or_insert_with(Default::default)
                    .insert("x-required-role".to_string(), role.as_str().into());
            }
        }
    }
}

/// Adds `x-request-id` to every response and the 500 and 503 every operation can answer.
pub struct EveryResponse;

impl Modify for EveryResponse {
    fn modify(&self, doc: &mut Document) {
        let request_id = HeaderBuilder::new()
            .schema(Some(ObjectBuilder::new().schema_type(Type::String)))
            .description(Some(
                "The request's id: the client's own `x-request-id`, or one made for it; logged \
                 with every line of the request",
            ))
            .build();
        for item in doc.paths.paths.values_mut() {
            for operation in [
                &mut item.get,
                &mut item.post,
                &mut item.patch,
                &mut item.put,
                &mut item.delete,
            ]
            .into_iter()
            .flatten()
            {
                let responses = &mut operation.responses.responses;
                for (status, name) in [("500", "Internal"), ("503", "Unavailable")] {
                    responses.entry(status.to_string()).or_insert_with(|| {
                        RefOr::Ref(utoipa::openapi::Ref::from_response_name(name))
                    });
                }
                for response in responses.values_mut() {
                    if let RefOr::T(response) = response {
                        response
                            .headers
                            .insert("x-request-id".to_string(), RefOr::T(request_id.clone()));
                    }
                }
            }
        }
        if let Some(components) = doc.components.as_mut() {
            for response in components.responses.values_mut() {
                if let RefOr::T(response) = response {
                    response
                        .headers
                        .insert("x-request-id".to_string(), RefOr::T(request_id.clone()));
                }
            }
        }
    }
}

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

/// Declares a problem response: its component name, description and extra headers.
macro_rules! problem_responses {
    ($($name:ident: $description:literal $(, header $header:literal: $header_description:literal)*;)*) => {$(
        #[doc = $description]
        pub struct $name;

        impl<'s> ToResponse<'s> for $name {
            fn response() -> (&'s str, RefOr<utoipa::openapi::Response>) {
                #[allow(unused_mut)]
                let mut response = utoipa::openapi::ResponseBuilder::new()
                    .description($description)
                    .content(
                        super::problem::CONTENT_TYPE,
                        utoipa::openapi::ContentBuilder::new()
                            .schema(Some(RefOr::Ref(utoipa::openapi::Ref::from_schema_name("Problem"))))
                            .build(),
                    );
                $(
                    response = response.header(
                        $header,
                        HeaderBuilder::new()
                            .schema(Some(ObjectBuilder::new().schema_type(Type::String)))
                            .description(Some($header_description))
                            .build(),
                    );
                )*
                (stringify!($name), response.build().into())
            }
        }
    )*};
}

problem_responses! {
    BadRequest: "The body is not valid JSON, or a query parameter is unknown, repeated or wrong \
                 (`errors` names each)";
    NotFound: "No such resource in this clinic";
    MethodNotAllowed: "The resource does not take this method: the built-in profile is read-only",
        header "Allow": "The methods it takes";
    Conflict: "A unique rule: the identifier or the profile name is taken, or the session has a \
               recording with these bytes (its `Location`)",
        header "Location": "The existing recording, when the conflict is a duplicate upload";
    Gone: "The resource, or something it belongs to, was deleted";
    PreconditionFailed: "`If-Match` does not name the current version";
    PayloadTooLarge: "The body is larger than the route accepts (JSON 1 MiB, recordings 64 MiB)";
    UnsupportedMediaType: "The body's content type is not one the route reads, or its content \
        coding is not gzip, deflate or identity";
    Validation: "Fields with wrong values: `errors` names each (`field`, `code`, `message`)";
    RecordingRejected: "The recording cannot be imported or analysed: `errors[0]` names the place \
                        (`line`, `column`, `channel`...) when the file has one";
    FitRejected: "Fields with wrong values (`validation`: measurements, options, the profile), \
                  or a fit that cannot be done for this recording and device (`fit-rejected`: \
                  the side is not recorded, no setting is feasible...): `errors[0]` carries \
                  the fit error's `code` and fields";
    FitBusy: "Every fit worker is busy and the fit queue is full, or the request took longer \
              than its time limit",
        header "Retry-After": "Seconds to wait before retrying, when the queue is full";
    Internal: "A fault of the service, logged with the request id";
    Unavailable: "Not ready, or the request took longer than its time limit",
        header "Retry-After": "Seconds to wait before retrying, when the service is overloaded";
    Unauthenticated: "No valid credentials: none, malformed, or a token or session that is \
                      unknown, revoked or expired (one answer for all of them)",
        header "WWW-Authenticate": "`Bearer`";
    Forbidden: "The actor's role may not do this (`forbidden`: see the operation's \
                `x-required-role`), or a state-changing request with the session cookie lacks \
                the right `X-CSRF-Token` (`csrf`)";
}

/// Test support: asserts that the schema of `T` (a documented body) has exactly `fields` as its
/// properties, the handler's own list, so the document and the handler cannot drift apart;
/// returns the schema for further checks.
#[cfg(test)]
pub(crate) fn assert_properties<T: utoipa::PartialSchema>(fields: &[&str]) -> serde_json::Value {
    let schema = serde_json::to_value(T::schema()).expect("a schema is JSON");
    let mut names: Vec<&str> = schema["properties"]
        .as_object()
        .expect("an object schema")
        .keys()
        .map(String::as_str)
        .collect();
    names.sort_unstable();
    let mut expected = fields.to_vec();
    expected.sort_unstable();
    assert_eq!(names, expected, "{}", std::any::type_name::<T>());
    schema
}
