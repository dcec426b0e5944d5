//! `/api/v1/patients/{patient_id}/sessions` and `/api/v1/sessions/{session_id}`: a visit's
//! date, clinician, that visit's body measurements (which override the patient's for fits of
//! its recordings: children grow) and notes.

use axum::extract::{Path, RawQuery, State};
use axum::http::HeaderMap;
use axum::response::Response;
use serde_json::{Map, Value};

use crate::http::AppState;
use crate::http::extract::body::{Fields, JsonObject, Patch};
use crate::http::extract::clinic::Clinic;
use crate::http::extract::measurements;
use crate::http::extract::query::ListParams;
use crate::http::extract::query::PageQuery;
use crate::http::middleware::audit::audited;
use crate::http::openapi::{
    BadRequest, Gone, IfMatch, NotFound, PayloadTooLarge, PreconditionFailed, UnsupportedMediaType,
    Validation,
};
use crate::http::problem::Problem;
use crate::http::respond::{API, created, deleted, entity, expected, list};
use crate::service::{sessions, versioned};
use crate::store::{Caller, Patient, Session, SessionData};

const FIELDS: &[&str] = &[
    "date",
    "clinician",
    "height_m",
    "mass_kg",
    "thigh_mm",
    "shank_mm",
    "notes",
];

pub fn location(id: &str) -> String {
    format!("{API}/sessions/{id}")
}

/// The body of `POST /patients/{patient_id}/sessions`: the schema of what [`apply`] accepts
/// (a unit test keeps the field lists equal).
#[allow(dead_code)]
#[derive(utoipa::ToSchema)]
#[serde(deny_unknown_fields)]
#[schema(example = json!({"date": "2026-03-14", "clinician": "Dr. Example",
    "height_m": 1.52, "thigh_mm": 370.0, "shank_mm": 360.0}))]
pub struct NewSession {
    /// The visit's date, a calendar date from 1900 to 2100.
    #[schema(format = Date, pattern = r"^(19[0-9]{2}|20[0-9]{2}|2100)-(0[1-9]|1[0-2])-(0[1-9]|[12][0-9]|3[01])$")]
    date: String,
    #[schema(
        min_length = 1,
        max_length = 200,
        pattern = r"^[^\u0000-\u001f\u007f-\u009f]*[^\s\u0000-\u001f\u007f-\u009f][^\u0000-\u001f\u007f-\u009f]*$"
    )]
    clinician: Option<String>,
    /// This visit's height, metres: overrides the patient's for fits of its recordings.
    #[schema(minimum = 0.5, maximum = 2.5)]
    height_m: Option<f64>,
    #[schema(minimum = 10, maximum = 300)]
    mass_kg: Option<f64>,
    #[schema(minimum = 150, maximum = 700)]
    thigh_mm: Option<f64>,
    #[schema(minimum = 150, maximum = 700)]
    shank_mm: Option<f64>,
    #[schema(
        min_length = 1,
        max_length = 10000,
        pattern = r"^[^\u0000-\u0008\u000b\u000c\u000e-\u001f\u007f-\u009f]*[^\s\u0000-\u001f\u007f-\u009f][^\u0000-\u0008\u000b\u000c\u000e-\u001f\u007f-\u009f]*$"
    )]
    notes: Option<String>,
}

/// The body of `PATCH /sessions/{session_id}`: a JSON merge patch (RFC 7396) of
/// [`NewSession`]'s fields: left out stays, `null` removes (not `date`).
#[allow(dead_code)]
#[derive(utoipa::ToSchema)]
#[serde(deny_unknown_fields)]
#[schema(example = json!({"clinician": "Dr. Other", "notes": null}))]
pub struct SessionPatch {
    #[schema(format = Date, pattern = r"^(19[0-9]{2}|20[0-9]{2}|2100)-(0[1-9]|1[0-2])-(0[1-9]|[12][0-9]|3[01])$", nullable = false)]
    date: Option<String>,
    #[schema(
        min_length = 1,
        max_length = 200,
        pattern = r"^[^\u0000-\u001f\u007f-\u009f]*[^\s\u0000-\u001f\u007f-\u009f][^\u0000-\u001f\u007f-\u009f]*$"
    )]
    clinician: Option<String>,
    #[schema(minimum = 0.5, maximum = 2.5)]
    height_m: Option<f64>,
    #[schema(minimum = 10, maximum = 300)]
    mass_kg: Option<f64>,
    #[schema(minimum = 150, maximum = 700)]
    thigh_mm: Option<f64>,
    #[schema(minimum = 150, maximum = 700)]
    shank_mm: Option<f64>,
    #[schema(
        min_length = 1,
        max_length = 10000,
        pattern = r"^[^\u0000-\u0008\u000b\u000c\u000e-\u001f\u007f-\u009f]*[^\s\u0000-\u001f\u007f-\u009f][^\u0000-\u0008\u000b\u000c\u000e-\u001f\u007f-\u009f]*$"
    )]
    notes: Option<String>,
}

/// A page of sessions.
#[allow(dead_code)]
#[derive(utoipa::ToSchema)]
pub struct SessionList {
    items: Vec<Session>,
    /// Pass as `cursor` for the next page; `null` on the last.
    next_cursor: Option<String>,
}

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
    State(state): State<AppState>,
    Clinic(clinic): Clinic,
    caller: Caller,
    Path(patient_id): Path<String>,
    JsonObject(body): JsonObject,
) -> Result<Response, Problem> {
    // 404 or 410 for the patient comes before the body's errors.
    let make = || apply(body, SessionData::default(), true);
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
    Ok(list(page, |s| s.clone()))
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
    State(state): State<AppState>,
    Clinic(clinic): Clinic,
    caller: Caller,
    Path(id): Path<String>,
    headers: HeaderMap,
    JsonObject(body): JsonObject,
) -> Result<Response, Problem> {
    let apply = |current: Session| apply(body, current.data, false);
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

fn apply(
    body: Map<String, Value>,
    mut data: SessionData,
    creating: bool,
) -> Result<SessionData, Problem> {
    let mut f = Fields::new(body, FIELDS);
    match f.text("date", 10, false) {
        Patch::Set(v) => match check_date(&v) {
            Ok(()) => data.date = v,
            Err(message) => f.error("date", "invalid", message),
        },
        Patch::Null => f.error("date", "required", "a session needs its date"),
        Patch::Absent if creating && !f.has_error("date") => {
            f.error("date", "required", "the visit's date, YYYY-MM-DD")
        }
        Patch::Absent => {}
    }
    f.text("clinician", 200, false).apply(&mut data.clinician);
    f.number("height_m").apply(&mut data.height_m);
    f.number("mass_kg").apply(&mut data.mass_kg);
    f.number("thigh_mm").apply(&mut data.thigh_mm);
    f.number("shank_mm").apply(&mut data.shank_mm);
    f.text("notes", 10_000, true).apply(&mut data.notes);
    measurements::check(
        &mut f,
        data.height_m,
        data.mass_kg,
        data.thigh_mm,
        data.shank_mm,
    );
    f.finish()?;
    Ok(data)
}

/// A calendar date `YYYY-MM-DD` from 1900 to 2100.
fn check_date(text: &str) -> Result<(), String> {
    let wrong = || format!("{text:?} is not a date YYYY-MM-DD");
    let b = text.as_bytes();
    if b.len() != 10 || b[4] != b'-' || b[7] != b'-' {
        return Err(wrong());
    }
    let number = |range: std::ops::Range<usize>| -> Result<u32, String> {
        let part = &text[range];
        if part.bytes().all(|c| c.is_ascii_digit()) {
            part.parse().map_err(|_| wrong())
        } else {
            Err(wrong())
        }
    };
    let (year, month, day) = (number(0..4)?, number(5..7)?, number(8..10)?);
    if !(1900..=2100).contains(&year) {
        return Err(format!("{text:?}: the year must be from 1900 to 2100"));
    }
    let leap = year % 4 == 0 && (year % 100 != 0 || year % 400 == 0);
    let days = match month {
        1 | 3 | 5 | 7 | 8 | 10 | 12 => 31,
        4 | 6 | 9 | 11 => 30,
        2 if leap => 29,
        2 => 28,
        _ => return Err(format!("{text:?}: there is no month {month}")),
    };
    if day == 0 || day > days {
        return Err(format!("{text:?}: that month has no day {day}"));
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::http::openapi::assert_properties;

    #[test]
    fn the_documented_bodies_have_exactly_the_fields_apply_reads() {
        assert_properties::<NewSession>(FIELDS);
        assert_properties::<SessionPatch>(FIELDS);
    }

    #[test]
    fn dates_are_calendar_dates() {
        assert!(check_date("2024-02-29").is_ok());
        assert!(check_date("2000-02-29").is_ok());
        assert!(check_date("1900-02-29").is_err());
        assert!(check_date("2023-02-29").is_err());
        assert!(check_date("2024-04-31").is_err());
        assert!(check_date("2024-13-01").is_err());
        assert!(check_date("2024-1-01").is_err());
        assert!(check_date("+024-01-01").is_err());
        assert!(check_date("1899-12-31").is_err());
    }
}
