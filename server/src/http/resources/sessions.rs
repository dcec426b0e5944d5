//! `/api/v1/patients/{patient_id}/sessions` and `/api/v1/sessions/{session_id}`: a visit's
//! date, clinician, that visit's body measurements (which override the patient's for fits of
//! its recordings: children grow) and notes.

use axum::extract::{Path, RawQuery, State};
use axum::http::HeaderMap;
use axum::response::{IntoResponse, Response};
use serde::Deserialize;

use crate::http::AppState;
use crate::http::extract::body::JsonObject;
use crate::http::extract::clinic::Clinic;
use crate::http::extract::fields::{Date, Line, Patch, Text, kept};
use crate::http::extract::measurements::{HeightM, MassKg, ShankMm, ThighMm};
use crate::http::extract::query::ListParams;
use crate::http::extract::query::PageQuery;
use crate::http::extract::role::{Clinician, Viewer};
use crate::http::extract::valid::{self, Rules, Valid};
use crate::http::middleware::audit::audited;
use crate::http::openapi::{
    BadRequest, Gone, IfMatch, NotFound, PayloadTooLarge, PreconditionFailed, UnsupportedMediaType,
    Validation,
};
use crate::http::problem::Problem;
use crate::http::respond::{API, created, deleted, entity, expected, page_type};
use crate::service::{sessions, versioned};
use crate::store::{Caller, Patient, Session, SessionData};

pub fn location(id: &str) -> String {
    format!("{API}/sessions/{id}")
}

/// The body of `POST /patients/{patient_id}/sessions`. The visit's measurements override the
/// patient's for fits of its recordings (children grow).
#[derive(Debug, Deserialize, utoipa::ToSchema)]
#[serde(deny_unknown_fields)]
#[schema(example = json!({"date": "2026-03-14", "clinician": "Dr. Example",
    "height_m": 1.52, "thigh_mm": 370.0, "shank_mm": 360.0}))]
pub struct NewSession {
    /// The visit's date, a calendar date from 1900 to 2100.
    #[schema(inline)]
    date: Date,
    #[schema(inline)]
    clinician: Option<Line<200>>,
    #[schema(inline)]
    height_m: Option<HeightM>,
    #[schema(inline)]
    mass_kg: Option<MassKg>,
    #[schema(inline)]
    thigh_mm: Option<ThighMm>,
    #[schema(inline)]
    shank_mm: Option<ShankMm>,
    #[schema(inline)]
    notes: Option<Text<10_000>>,
}

impl Rules for NewSession {}

impl NewSession {
    fn data(self) -> SessionData {
        SessionData {
            date: self.date.0,
            clinician: self.clinician.map(|t| t.0),
            height_m: self.height_m.map(|m| m.0),
            mass_kg: self.mass_kg.map(|m| m.0),
            thigh_mm: self.thigh_mm.map(|m| m.0),
            shank_mm: self.shank_mm.map(|m| m.0),
            notes: self.notes.map(|t| t.0),
        }
    }
}

/// The body of `PATCH /sessions/{session_id}`: a JSON merge patch (RFC 7396) of
/// [`NewSession`]'s fields: left out stays, `null` removes (not `date`).
#[derive(Debug, Clone, Default, Deserialize, utoipa::ToSchema)]
#[serde(deny_unknown_fields)]
#[schema(example = json!({"clinician": "Dr. Other", "notes": null}))]
pub struct SessionPatch {
    #[serde(default, deserialize_with = "kept")]
    #[schema(inline, nullable = false)]
    date: Option<Date>,
    #[serde(default)]
    #[schema(inline)]
    clinician: Patch<Line<200>>,
    #[serde(default)]
    #[schema(inline)]
    height_m: Patch<HeightM>,
    #[serde(default)]
    #[schema(inline)]
    mass_kg: Patch<MassKg>,
    #[serde(default)]
    #[schema(inline)]
    thigh_mm: Patch<ThighMm>,
    #[serde(default)]
    #[schema(inline)]
    shank_mm: Patch<ShankMm>,
    #[serde(default)]
    #[schema(inline)]
    notes: Patch<Text<10_000>>,
}

impl Rules for SessionPatch {}

impl SessionPatch {
    /// The session's data with the patch applied.
    fn apply(self, mut data: SessionData) -> SessionData {
        if let Some(date) = self.date {
            data.date = date.0;
        }
        self.clinician.map(|t| t.0).apply(&mut data.clinician);
        self.height_m.map(|m| m.0).apply(&mut data.height_m);
        self.mass_kg.map(|m| m.0).apply(&mut data.mass_kg);
        self.thigh_mm.map(|m| m.0).apply(&mut data.thigh_mm);
        self.shank_mm.map(|m| m.0).apply(&mut data.shank_mm);
        self.notes.map(|t| t.0).apply(&mut data.notes);
        data
    }
}

page_type!(
    /// A page of sessions.
    SessionList,
    Session
);

const PATIENT_ID: &str = "The patient's id (opaque)";
const SESSION_ID: &str = "The session's id (opaque)";

/// Adds a session (a visit) to a patient.
#[utoipa::path(post, operation_id = "create_session", path = "/patients/{patient_id}/sessions", tag = "sessions",
    params(("patient_id" = String, Path, description = PATIENT_ID), crate::http::openapi::IdempotencyKey),
    request_body(content = NewSession, content_type = "application/json"),
    responses(
        (status = 201, description = "Created", body = Session, headers(
            ("Location" = String, description = "The new session's URL"),
            ("ETag" = String, description = "Its version"))),
        (status = 400, response = BadRequest),
        (status = 404, response = NotFound),
        (status = 410, response = Gone),
        (status = 413, response = PayloadTooLarge),
        (status = 415, response = UnsupportedMediaType),
        (status = 422, response = Validation),
    ))]
pub async fn create(
    _role: Clinician,
    State(state): State<AppState>,
    Clinic(clinic): Clinic,
    caller: Caller,
    Path(patient_id): Path<String>,
    JsonObject(body): JsonObject,
) -> Result<Response, Problem> {
    // 404 or 410 for the patient comes before the body's errors.
    let make = || valid::read::<NewSession>(body).map(|new| new.data());
    let session = sessions::create(&state.store, &clinic, &patient_id, make, &caller).await?;
    Ok(audited(created(
        &location(&session.id),
        session.version,
        &session,
    )))
}

/// Lists a patient's sessions, oldest first.
#[utoipa::path(get, operation_id = "list_sessions", path = "/patients/{patient_id}/sessions", tag = "sessions",
    params(("patient_id" = String, Path, description = PATIENT_ID), PageQuery),
    responses(
        (status = 200, description = "A page of sessions", body = SessionList),
        (status = 400, response = BadRequest),
        (status = 404, response = NotFound),
        (status = 410, response = Gone),
    ))]
pub async fn list_all(
    _role: Viewer,
    State(state): State<AppState>,
    Clinic(clinic): Clinic,
    Path(patient_id): Path<String>,
    RawQuery(query): RawQuery,
) -> Result<Response, Problem> {
    let params = ListParams::parse(query.as_deref(), false)?;
    let (limit, after) = (params.limit, params.cursor.as_ref());
    let page =
        versioned::children::<Session, Patient>(&state.store, &clinic, &patient_id, limit, after)
            .await?;
    Ok(SessionList::new(page.items, page.next).into_response())
}

/// One session.
#[utoipa::path(get, operation_id = "get_session", path = "/sessions/{session_id}", tag = "sessions",
    params(("session_id" = String, Path, description = SESSION_ID)),
    responses(
        (status = 200, description = "The session", body = Session, headers(
            ("ETag" = String, description = "Its version, for If-Match"))),
        (status = 404, response = NotFound),
        (status = 410, response = Gone),
    ))]
pub async fn show(
    _role: Viewer,
    State(state): State<AppState>,
    Clinic(clinic): Clinic,
    Path(id): Path<String>,
) -> Result<Response, Problem> {
    let session = versioned::get::<Session>(&state.store, &clinic, &id).await?;
    Ok(entity(session.version, &session))
}

/// Changes a session (JSON merge patch).
#[utoipa::path(patch, operation_id = "update_session", path = "/sessions/{session_id}", tag = "sessions",
    params(("session_id" = String, Path, description = SESSION_ID), IfMatch),
    request_body(content = SessionPatch, content_type = "application/merge-patch+json"),
    responses(
        (status = 200, description = "The changed session", body = Session, headers(
            ("ETag" = String, description = "Its new version"))),
        (status = 400, response = BadRequest),
        (status = 404, response = NotFound),
        (status = 410, response = Gone),
        (status = 412, response = PreconditionFailed),
        (status = 413, response = PayloadTooLarge),
        (status = 415, response = UnsupportedMediaType),
        (status = 422, response = Validation),
    ))]
pub async fn update(
    _role: Clinician,
    State(state): State<AppState>,
    Clinic(clinic): Clinic,
    caller: Caller,
    Path(id): Path<String>,
    headers: HeaderMap,
    Valid(body): Valid<SessionPatch>,
) -> Result<Response, Problem> {
    let apply = |current: Session| Ok::<_, Problem>(body.apply(current.data));
    let expected = expected(&headers);
    let session = versioned::update(&state.store, &clinic, &id, &expected, apply, &caller).await?;
    Ok(audited(entity(session.version, &session)))
}

/// Deletes a session (soft: it and its recordings answer 410 afterwards).
#[utoipa::path(delete, operation_id = "delete_session", path = "/sessions/{session_id}", tag = "sessions",
    params(("session_id" = String, Path, description = SESSION_ID), IfMatch),
    responses(
        (status = 204, description = "Deleted"),
        (status = 404, response = NotFound),
        (status = 410, response = Gone),
        (status = 412, response = PreconditionFailed),
    ))]
pub async fn delete(
    _role: Clinician,
    State(state): State<AppState>,
    Clinic(clinic): Clinic,
    caller: Caller,
    Path(id): Path<String>,
    headers: HeaderMap,
) -> Result<Response, Problem> {
    let expected = expected(&headers);
    versioned::delete::<Session>(&state.store, &clinic, &id, &expected, &caller).await?;
    Ok(audited(deleted()))
}
