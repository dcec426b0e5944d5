//! `/api/v1/patients`: create, list and search, read, change (JSON merge patch), delete.

use axum::extract::{Path, RawQuery, State};
use axum::http::HeaderMap;
use axum::response::Response;
use serde_json::{Map, Value};

use crate::http::AppState;
use crate::http::extract::body::{Fields, JsonObject, Patch};
use crate::http::extract::clinic::Clinic;
use crate::http::extract::measurements;
use crate::http::extract::query::ListParams;
use crate::http::extract::query::SearchQuery;
use crate::http::middleware::audit::audited;
use crate::http::openapi::{
    BadRequest, Conflict, Gone, IfMatch, NotFound, PayloadTooLarge, PreconditionFailed,
    UnsupportedMediaType, Validation,
};
use crate::http::problem::Problem;
use crate::http::respond::{API, created, deleted, entity, expected, list};
use crate::service::{patients, versioned};
use crate::store::{Caller, Patient, PatientData};

const FIELDS: &[&str] = &[
    "identifier",
    "display_name",
    "birth_year",
    "sex",
    "height_m",
    "mass_kg",
    "thigh_mm",
    "shank_mm",
    "notes",
];

const SEXES: &[&str] = &["female", "male", "other", "unknown"];

/// The earliest and latest birth year accepted (the table's CHECK says the same).
const BIRTH_YEARS: (i64, i64) = (1900, 2100);

pub fn location(id: &str) -> String {
    format!("{API}/patients/{id}")
}

/// The body of `POST /patients`: the schema of what [`apply`] accepts (it reads the fields
/// itself, to name every bad one; a unit test keeps the two lists equal).
#[allow(dead_code)]
#[derive(utoipa::ToSchema)]
#[serde(deny_unknown_fields)]
#[schema(example = json!({"identifier": "P-0042", "display_name": "Example patient",
    "birth_year": 2012, "sex": "female", "height_m": 1.52, "mass_kg": 41.0,
    "thigh_mm": 370.0, "shank_mm": 360.0}))]
pub struct NewPatient {
    /// A pseudonym or record number, unique within the clinic (stored without surrounding
    /// spaces).
    #[schema(
        min_length = 1,
        max_length = 100,
        pattern = r"^[^\u0000-\u001f\u007f-\u009f]*[^\s\u0000-\u001f\u007f-\u009f][^\u0000-\u001f\u007f-\u009f]*$"
    )]
    identifier: String,
    #[schema(
        min_length = 1,
        max_length = 200,
        pattern = r"^[^\u0000-\u001f\u007f-\u009f]*[^\s\u0000-\u001f\u007f-\u009f][^\u0000-\u001f\u007f-\u009f]*$"
    )]
    display_name: Option<String>,
    #[schema(minimum = 1900, maximum = 2100)]
    birth_year: Option<i64>,
    sex: Option<Sex>,
    /// Metres (a height of 172 is refused with a hint).
    #[schema(minimum = 0.5, maximum = 2.5)]
    height_m: Option<f64>,
    #[schema(minimum = 10, maximum = 300)]
    mass_kg: Option<f64>,
    /// Hip to knee joint centre, mm.
    #[schema(minimum = 150, maximum = 700)]
    thigh_mm: Option<f64>,
    /// Knee to ankle joint centre, mm.
    #[schema(minimum = 150, maximum = 700)]
    shank_mm: Option<f64>,
    /// Free text; line breaks and tabs allowed.
    #[schema(
        min_length = 1,
        max_length = 10000,
        pattern = r"^[^\u0000-\u0008\u000b\u000c\u000e-\u001f\u007f-\u009f]*[^\s\u0000-\u001f\u007f-\u009f][^\u0000-\u0008\u000b\u000c\u000e-\u001f\u007f-\u009f]*$"
    )]
    notes: Option<String>,
}

/// The body of `PATCH /patients/{patient_id}`: a JSON merge patch (RFC 7396) of
/// [`NewPatient`]'s fields: a field left out stays, `null` removes it (not `identifier`).
#[allow(dead_code)]
#[derive(utoipa::ToSchema)]
#[serde(deny_unknown_fields)]
#[schema(example = json!({"height_m": 1.55, "notes": null}))]
pub struct PatientPatch {
    #[schema(
        min_length = 1,
        max_length = 100,
        pattern = r"^[^\u0000-\u001f\u007f-\u009f]*[^\s\u0000-\u001f\u007f-\u009f][^\u0000-\u001f\u007f-\u009f]*$",
        nullable = false
    )]
    identifier: Option<String>,
    #[schema(
        min_length = 1,
        max_length = 200,
        pattern = r"^[^\u0000-\u001f\u007f-\u009f]*[^\s\u0000-\u001f\u007f-\u009f][^\u0000-\u001f\u007f-\u009f]*$"
    )]
    display_name: Option<String>,
    #[schema(minimum = 1900, maximum = 2100)]
    birth_year: Option<i64>,
    sex: Option<Sex>,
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

/// The values of `sex` (as [`SEXES`]).
#[allow(dead_code)]
#[derive(utoipa::ToSchema)]
#[serde(rename_all = "lowercase")]
pub enum Sex {
    Female,
    Male,
    Other,
    Unknown,
}

/// A page of patients.
#[allow(dead_code)]
#[derive(utoipa::ToSchema)]
pub struct PatientList {
    items: Vec<Patient>,
    /// Pass as `cursor` for the next page; `null` on the last.
    next_cursor: Option<String>,
}

/// The patient id in the path.
const PATIENT_ID: &str = "The patient's id (opaque)";

/// Creates a patient.
#[utoipa::path(post, operation_id = "create_patient", path = "/patients", tag = "patients",
    params(crate::http::openapi::IdempotencyKey),
    request_body(content = NewPatient, content_type = "application/json"),
    responses(
        (status = 201, description = "Created", body = Patient, headers(
            ("Location" = String, description = "The new patient's URL"),
            ("ETag" = String, description = "Its version"))),
        (status = 400, response = BadRequest),
        (status = 409, response = Conflict),
        (status = 413, response = PayloadTooLarge),
        (status = 415, response = UnsupportedMediaType),
        (status = 422, response = Validation),
    ))]
pub async fn create(
    State(state): State<AppState>,
    Clinic(clinic): Clinic,
    caller: Caller,
    JsonObject(body): JsonObject,
) -> Result<Response, Problem> {
    let data = apply(body, PatientData::default(), true)?;
    let patient: Patient = versioned::create(&state.store, &clinic, &data, &caller).await?;
    Ok(audited(created(
        &location(&patient.id),
        patient.version,
        &patient,
    )))
}

/// Lists the clinic's patients, oldest first; `q` searches identifiers and names.
#[utoipa::path(get, operation_id = "list_patients", path = "/patients", tag = "patients", params(SearchQuery),
    responses(
        (status = 200, description = "A page of patients", body = PatientList),
        (status = 400, response = BadRequest),
    ))]
pub async fn list_all(
    State(state): State<AppState>,
    Clinic(clinic): Clinic,
    RawQuery(query): RawQuery,
) -> Result<Response, Problem> {
    let params = ListParams::parse(query.as_deref(), true)?;
    let (q, limit, after) = (params.q.as_deref(), params.limit, params.cursor.as_ref());
    let page = patients::list(&state.store, &clinic, q, limit, after).await?;
    Ok(list(page, |p| p.clone()))
}

/// One patient.
#[utoipa::path(get, operation_id = "get_patient", path = "/patients/{patient_id}", tag = "patients",
    params(("patient_id" = String, Path, description = PATIENT_ID)),
    responses(
        (status = 200, description = "The patient", body = Patient, headers(
            ("ETag" = String, description = "Its version, for If-Match"))),
        (status = 404, response = NotFound),
        (status = 410, response = Gone),
    ))]
pub async fn show(
    State(state): State<AppState>,
    Clinic(clinic): Clinic,
    Path(id): Path<String>,
) -> Result<Response, Problem> {
    let patient = versioned::get::<Patient>(&state.store, &clinic, &id).await?;
    Ok(entity(patient.version, &patient))
}

/// Changes a patient (JSON merge patch).
#[utoipa::path(patch, operation_id = "update_patient", path = "/patients/{patient_id}", tag = "patients",
    params(("patient_id" = String, Path, description = PATIENT_ID), IfMatch),
    request_body(content = PatientPatch, content_type = "application/merge-patch+json"),
    responses(
        (status = 200, description = "The changed patient", body = Patient, headers(
            ("ETag" = String, description = "Its new version"))),
        (status = 400, response = BadRequest),
        (status = 404, response = NotFound),
        (status = 409, response = Conflict),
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
    let apply = |current: Patient| apply(body, current.data, false);
    let expected = expected(&headers);
    let patient = versioned::update(&state.store, &clinic, &id, &expected, apply, &caller).await?;
    Ok(audited(entity(patient.version, &patient)))
}

/// Deletes a patient (soft: it and everything under it answer 410 afterwards).
#[utoipa::path(delete, operation_id = "delete_patient", path = "/patients/{patient_id}", tag = "patients",
    params(("patient_id" = String, Path, description = PATIENT_ID), IfMatch),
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
    versioned::delete::<Patient>(&state.store, &clinic, &id, &expected, &caller).await?;
    Ok(audited(deleted()))
}

/// Applies a create body (`creating`) or a merge patch to `data` and validates the result.
fn apply(
    body: Map<String, Value>,
    mut data: PatientData,
    creating: bool,
) -> Result<PatientData, Problem> {
    let mut f = Fields::new(body, FIELDS);
    match f.text("identifier", 100, false) {
        Patch::Set(v) => data.identifier = v.trim().to_string(),
        Patch::Null => f.error("identifier", "required", "a patient needs an identifier"),
        Patch::Absent if creating && !f.has_error("identifier") => f.error(
            "identifier",
            "required",
            "a pseudonym or record number, unique within the clinic",
        ),
        Patch::Absent => {}
    }
    f.text("display_name", 200, false)
        .apply(&mut data.display_name);
    f.integer("birth_year").apply(&mut data.birth_year);
    f.text("sex", 20, false).apply(&mut data.sex);
    f.number("height_m").apply(&mut data.height_m);
    f.number("mass_kg").apply(&mut data.mass_kg);
    f.number("thigh_mm").apply(&mut data.thigh_mm);
    f.number("shank_mm").apply(&mut data.shank_mm);
    f.text("notes", 10_000, true).apply(&mut data.notes);
    if let Some(year) = data.birth_year
        && !(BIRTH_YEARS.0..=BIRTH_YEARS.1).contains(&year)
    {
        f.error(
            "birth_year",
            "out_of_range",
            format!("{year} is outside {}-{}", BIRTH_YEARS.0, BIRTH_YEARS.1),
        );
    }
    if let Some(sex) = &data.sex
        && !SEXES.contains(&sex.as_str())
    {
        f.error(
            "sex",
            "invalid",
            format!("expected one of {}", SEXES.join(", ")),
        );
    }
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

#[cfg(test)]
mod tests {
    use utoipa::PartialSchema;

    use super::*;
    use crate::http::openapi::assert_properties;

    #[test]
    fn the_documented_bodies_have_exactly_the_fields_apply_reads() {
        assert_properties::<NewPatient>(FIELDS);
        assert_properties::<PatientPatch>(FIELDS);
        let sexes = serde_json::to_value(Sex::schema()).unwrap();
        assert_eq!(sexes["enum"], serde_json::json!(SEXES));
    }
}
