//! `/api/v1/patients`: create, list and search, read, change (JSON merge patch), delete.

use axum::extract::{Path, RawQuery, State};
use axum::http::{HeaderMap, StatusCode, header};
use axum::response::{IntoResponse, Response};
use serde_json::{Map, Value};

use super::body::{Fields, JsonObject, Patch};
use super::clinic::Clinic;
use super::problem::Problem;
use super::query::ListParams;
use super::respond::{API, changed, check_if_match, created, entity, found, list};
use super::{AppState, measurements};
use crate::store::{Change, PatientData};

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

/// How many times a PATCH without `If-Match` re-reads and retries when another change
/// landed between its read and its write.
const UNCONDITIONAL_ATTEMPTS: usize = 3;

pub fn location(id: &str) -> String {
    format!("{API}/patients/{id}")
}

pub async fn create(
    State(state): State<AppState>,
    Clinic(clinic): Clinic,
    JsonObject(body): JsonObject,
) -> Result<Response, Problem> {
    let data = apply(body, PatientData::default(), true)?;
    let patient = state.store.create_patient(&clinic, &data).await?;
    Ok(created(&location(&patient.id), patient.version, &patient))
}

pub async fn list_all(
    State(state): State<AppState>,
    Clinic(clinic): Clinic,
    RawQuery(query): RawQuery,
) -> Result<Response, Problem> {
    let params = ListParams::parse(query.as_deref(), true)?;
    let page = state
        .store
        .patients(
            &clinic,
            params.q.as_deref(),
            params.limit,
            params.cursor.as_ref(),
        )
        .await?;
    Ok(list(page, |p| p.clone()))
}

pub async fn show(
    State(state): State<AppState>,
    Clinic(clinic): Clinic,
    Path(id): Path<String>,
) -> Result<Response, Problem> {
    let patient = found(state.store.patient(&clinic, &id).await?, "patient")?;
    Ok(entity(patient.version, &patient))
}

pub async fn update(
    State(state): State<AppState>,
    Clinic(clinic): Clinic,
    Path(id): Path<String>,
    headers: HeaderMap,
    JsonObject(body): JsonObject,
) -> Result<Response, Problem> {
    let conditional = headers.contains_key(header::IF_MATCH);
    for _ in 0..UNCONDITIONAL_ATTEMPTS {
        let current = found(state.store.patient(&clinic, &id).await?, "patient")?;
        check_if_match(&headers, current.version)?;
        let data = apply(body.clone(), current.data, false)?;
        match state
            .store
            .update_patient(&clinic, &id, current.version, &data)
            .await?
        {
            Change::Stale if !conditional => continue,
            change => {
                let patient = changed(change, "patient")?;
                return Ok(entity(patient.version, &patient));
            }
        }
    }
    Err(Problem::stale())
}

pub async fn delete(
    State(state): State<AppState>,
    Clinic(clinic): Clinic,
    Path(id): Path<String>,
    headers: HeaderMap,
) -> Result<Response, Problem> {
    let current = found(state.store.patient(&clinic, &id).await?, "patient")?;
    check_if_match(&headers, current.version)?;
    changed(
        state
            .store
            .delete_patient(&clinic, &id, Some(current.version))
            .await?,
        "patient",
    )?;
    Ok(StatusCode::NO_CONTENT.into_response())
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
