//! `/api/v1/recordings/{recording_id}/fits` and `/api/v1/fits/{fit_id}`: run a fit of a
//! recording and store it, list a recording's fits, read one, delete one.
//!
//! The body takes what `exofit fit` takes ([`FitBody`]), checked as the command line checks
//! it (unknown fields refused, a height of 172 "looks like centimetres"). A measurement not
//! given comes from the recording's session, then its patient, field by field. The fit runs
//! on the bounded pool (`fit_pool`) with the body's time limit; the stored result is exactly
//! the [`RecordingFit`] that `exofit fit --json` prints for the same recording, options and
//! measurements, and the stored request ([`StoredFitRequest`]) says what was given and what
//! it resolved to. A fit that cannot be done answers 422 with the fit error's `code` and
//! fields, and nothing is stored.

mod input;

use input::*;
use std::time::Duration;

use axum::extract::{Path, RawQuery, State};
use axum::http::{HeaderMap, HeaderValue, header};
use axum::response::Response;
use kinematics::excerpt::excerpt;
use kinematics::fit::{
    self, BodyMeasurements, DeviceProfile, FitError, FitOptions, JointWeights, RecordingFit,
    RecordingFitRequest, SideChoice,
};
use kinematics::gait::GaitAnalysis;
use serde::Serialize;
use serde_json::value::RawValue;
use serde_json::{Map, Value};

use crate::http::AppState;
use crate::http::extract::body::{Fields, JsonObject, Patch};
use crate::http::extract::clinic::Clinic;
use crate::http::extract::measurements;
use crate::http::extract::query::{ListParams, PageQuery};
use crate::http::fit_pool::PoolError;
use crate::http::middleware::audit::audited;
use crate::http::openapi::{
    BadRequest, FitBusy, FitRejected, Gone, IfMatch, NotFound, PayloadTooLarge, PreconditionFailed,
    UnsupportedMediaType,
};
use crate::http::problem::{FieldError, Kind, Problem};
use crate::http::resources::profiles;
use crate::http::respond::{API, created, entity, found, list};
use crate::store::{Caller, FitMeta, NewFit, PatientData, SessionData};

const FIELDS: &[&str] = &[
    "side",
    "thigh_mm",
    "shank_mm",
    "height_m",
    "mass_kg",
    "profile_id",
    "profile",
    "hip_weight",
    "knee_weight",
    "min_transmission_deg",
    "min_margin_mm",
    "seed",
    "time_limit_s",
];

/// A fit's time limit: by default `exofit fit --time-limit-s`'s; at most what the default
/// request time limit (60 s) leaves after `FIT_ANSWER_MARGIN` (a longer fit is one for the
/// command line, which allows 600 s). A service with a shorter request limit allows less.
pub const DEFAULT_TIME_LIMIT_S: f64 = 30.0;
pub const MAX_TIME_LIMIT_S: f64 = 50.0;

/// What a 503 for a full fit queue tells the client to wait: a typical fit takes tens of
/// milliseconds, a wide profile a few seconds.
const RETRY_AFTER_S: &str = "2";

/// The id a fit's request records when it named no profile: the built-in one.
const DEFAULT_PROFILE_ID: &str = "default";

pub fn location(id: &str) -> String {
    format!("{API}/fits/{id}")
}

/// The body of `POST /recordings/{recording_id}/fits`: what `exofit fit` takes, every field
/// optional. Stored as given in [`StoredFitRequest::given`] (fields left out are absent).
#[derive(Debug, Clone, Default, PartialEq, Serialize, utoipa::ToSchema)]
#[serde(deny_unknown_fields)]
#[schema(example = json!({"side": "both", "thigh_mm": 420.0, "shank_mm": 410.0, "seed": 7}))]
pub struct FitBody {
    /// Which legs to fit: `left`, `right`, `both`, or `auto` (the left when it is recorded,
    /// else the right). Default `auto`.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub side: Option<SideChoice>,
    /// Thigh length, hip to knee joint centre, mm (150-700). Default: the session's, then the
    /// patient's; estimated from height when none has it.
    #[serde(skip_serializing_if = "Option::is_none")]
    #[schema(minimum = 150, maximum = 700)]
    pub thigh_mm: Option<f64>,
    /// Shank length, knee to ankle joint centre, mm (150-700). Default as for `thigh_mm`.
    #[serde(skip_serializing_if = "Option::is_none")]
    #[schema(minimum = 150, maximum = 700)]
    pub shank_mm: Option<f64>,
    /// Height, m (0.5-2.5): estimates a thigh or shank length that no one gives.
    #[serde(skip_serializing_if = "Option::is_none")]
    #[schema(minimum = 0.5, maximum = 2.5)]
    pub height_m: Option<f64>,
    /// Body mass, kg (10-300): the fit's dynamics (motor torque and power, joint loads, for
    /// an unloaded leg) need it; the kinematic fit does not use it.
    #[serde(skip_serializing_if = "Option::is_none")]
    #[schema(minimum = 10, maximum = 300)]
    pub mass_kg: Option<f64>,
    /// A device profile by id (`default` is the built-in one). Not with `profile`.
    #[serde(skip_serializing_if = "Option::is_none")]
    #[schema(
        min_length = 1,
        max_length = 100,
        pattern = r"^[^\u0000-\u001f\u007f-\u009f]*[^\s\u0000-\u001f\u007f-\u009f][^\u0000-\u001f\u007f-\u009f]*$"
    )]
    pub profile_id: Option<String>,
    /// A device profile given inline (fields left out take the default profile's). Not with
    /// `profile_id`; neither means `default`. Stored as sent.
    #[serde(skip_serializing_if = "Option::is_none")]
    #[schema(value_type = Option<DeviceProfile>)]
    pub profile: Option<Value>,
    /// Weight of the hip's squared error (0, or 0.01-100). Default 1.
    #[serde(skip_serializing_if = "Option::is_none")]
    #[schema(minimum = 0, maximum = 100)]
    pub hip_weight: Option<f64>,
    /// Weight of the knee's squared error (0, or 0.01-100). Default 1.
    #[serde(skip_serializing_if = "Option::is_none")]
    #[schema(minimum = 0, maximum = 100)]
    pub knee_weight: Option<f64>,
    /// Smallest transmission angle every dyad keeps over the whole turn, degrees [0, 90).
    /// Default 30.
    #[serde(skip_serializing_if = "Option::is_none")]
    #[schema(minimum = 0, exclusive_maximum = 90)]
    pub min_transmission_deg: Option<f64>,
    /// Smallest closure margin every dyad keeps over the whole turn, mm (>= 0). Default 2.
    #[serde(skip_serializing_if = "Option::is_none")]
    #[schema(minimum = 0)]
    pub min_margin_mm: Option<f64>,
    /// Seed of the global search: the same seed gives the same fit. Default 1.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub seed: Option<u64>,
    /// Stop the search after this many seconds (more than 0, at most 50: the service's 60 s
    /// request time limit less the time to store and answer) and keep the best setting found
    /// by then, marked as stopped early. Default 30. Longer fits are for the command line's
    /// `--time-limit-s` (up to 600).
    #[serde(skip_serializing_if = "Option::is_none")]
    #[schema(exclusive_minimum = 0, maximum = 50)]
    pub time_limit_s: Option<f64>,
}

/// Where a body measurement of a fit came from.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, utoipa::ToSchema)]
#[serde(rename_all = "snake_case")]
pub enum MeasurementSource {
    /// The fit's body.
    Request,
    /// The recording's session (that visit's measurements).
    Session,
    /// The patient.
    Patient,
}

/// For each body measurement, where its value came from; `null` when none had it.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, utoipa::ToSchema)]
pub struct MeasurementSources {
    pub height_m: Option<MeasurementSource>,
    pub mass_kg: Option<MeasurementSource>,
    pub thigh_mm: Option<MeasurementSource>,
    pub shank_mm: Option<MeasurementSource>,
}

/// A fit's request as stored: what was given and what the fit ran with.
#[derive(Debug, Clone, PartialEq, Serialize, utoipa::ToSchema)]
pub struct StoredFitRequest {
    /// The body as given (fields left out are absent).
    pub given: FitBody,
    /// What the fit ran with: the side, the body measurements after filling in the session's
    /// and the patient's, the device profile used and the options. `exofit fit` with these
    /// on the recording's file gives the stored result.
    pub resolved: RecordingFitRequest,
    /// Where each measurement in `resolved.body` came from.
    pub measurement_sources: MeasurementSources,
    /// The profile used, by id (`default` when the body named none), or `null` for an
    /// inline profile.
    pub profile_id: Option<String>,
    /// The fit's time limit, seconds.
    pub time_limit_s: f64,
}

/// A stored fit.
#[derive(Debug, Serialize, utoipa::ToSchema)]
pub struct FitView {
    pub id: String,
    pub recording_id: String,
    /// What was asked and what it resolved to.
    #[schema(value_type = StoredFitRequest)]
    pub request: Box<RawValue>,
    /// What `exofit fit --json` prints for the same recording, options and measurements.
    /// Left out in lists.
    #[serde(skip_serializing_if = "Option::is_none")]
    #[schema(value_type = Option<RecordingFit>)]
    pub result: Option<Box<RawValue>>,
    pub created_at: String,
    pub updated_at: String,
    /// The ETag's value: grows with every change.
    pub version: i64,
}

fn view(meta: &FitMeta, result: Option<&str>) -> Result<FitView, Problem> {
    let raw = |text: &str| RawValue::from_string(text.to_string()).map_err(Problem::internal);
    Ok(FitView {
        id: meta.id.clone(),
        recording_id: meta.recording_id.clone(),
        request: raw(&meta.request)?,
        result: result.map(raw).transpose()?,
        created_at: meta.created_at.clone(),
        updated_at: meta.updated_at.clone(),
        version: meta.version,
    })
}

/// A page of a recording's fits (each without its `result`: read one fit for it).
#[allow(dead_code)]
#[derive(utoipa::ToSchema)]
pub struct FitList {
    items: Vec<FitView>,
    /// Pass as `cursor` for the next page; `null` on the last.
    next_cursor: Option<String>,
}

const RECORDING_ID: &str = "The recording's id (opaque)";
const FIT_ID: &str = "The fit's id (opaque)";

/// Fits the device to a recording and stores the fit: what `exofit fit --json` gives.
#[utoipa::path(post, operation_id = "create_fit", path = "/recordings/{recording_id}/fits", tag = "fits",
    params(("recording_id" = String, Path, description = RECORDING_ID), crate::http::openapi::IdempotencyKey),
    request_body(content = FitBody, content_type = "application/json"),
    responses(
        (status = 201, description = "Fitted and stored", body = FitView, headers(
            ("Location" = String, description = "The new fit's URL"),
            ("ETag" = String, description = "Its version"))),
        (status = 400, response = BadRequest),
        (status = 404, response = NotFound),
        (status = 410, response = Gone),
        (status = 413, response = PayloadTooLarge),
        (status = 415, response = UnsupportedMediaType),
        (status = 422, response = FitRejected),
        (status = 503, response = FitBusy),
    ))]
pub async fn create(
    State(state): State<AppState>,
    Clinic(clinic): Clinic,
    caller: Caller,
    Path(recording_id): Path<String>,
    JsonObject(body): JsonObject,
) -> Result<Response, Problem> {
    // 404 or 410 for the recording comes before the body's errors.
    let recording = found(
        state.store.recording(&clinic, &recording_id).await?,
        "recording",
    )?;
    let (given, inline_profile) = parse(body, state.max_fit_time)?;
    let session = found(
        state
            .store
            .session(&clinic, &recording.meta.session_id)
            .await?,
        "recording",
    )?;
    let patient = found(
        state.store.patient(&clinic, &session.patient_id).await?,
        "recording",
    )?;
    let (body, measurement_sources) = resolve_measurements(&given, &session.data, &patient.data);
    // No thigh or shank anywhere (nor a height to estimate them): refused before queueing.
    body.segments().map_err(|e| fit_problem(&e))?;
    let (profile_id, profile) = match (&given.profile_id, inline_profile) {
        (Some(id), _) => (
            Some(id.clone()),
            profiles::resolve(&state, &clinic, id).await?,
        ),
        (None, Some(inline)) => (None, inline),
        (None, None) => (
            Some(DEFAULT_PROFILE_ID.to_string()),
            DeviceProfile::default(),
        ),
    };
    let defaults = FitOptions::default();
    let resolved = RecordingFitRequest {
        side: given.side.unwrap_or_default(),
        body,
        profile,
        options: FitOptions {
            weights: JointWeights {
                hip: given.hip_weight.unwrap_or(defaults.weights.hip),
                knee: given.knee_weight.unwrap_or(defaults.weights.knee),
            },
            min_transmission_deg: given
                .min_transmission_deg
                .unwrap_or(defaults.min_transmission_deg),
            min_margin_mm: given.min_margin_mm.unwrap_or(defaults.min_margin_mm),
            seed: given.seed.unwrap_or(defaults.seed),
            ..defaults
        },
    };
    let time_limit_s = given.time_limit_s.unwrap_or(DEFAULT_TIME_LIMIT_S);
    let analysis = recording.analysis;
    let job_request = resolved.clone();
    let result = state
        .fit_pool
        .run(Duration::from_secs_f64(time_limit_s), move |control| {
            run_fit(&analysis, &job_request, control)
        })
        .await
        .map_err(pool_problem)??;
    let stored = StoredFitRequest {
        given,
        resolved,
        measurement_sources,
        profile_id,
        time_limit_s,
    };
    let request = serde_json::to_string(&stored).map_err(Problem::internal)?;
    match state
        .store
        .create_fit(&clinic, &recording_id, &request, &result, &caller)
        .await?
    {
        NewFit::Created(fit) => Ok(audited(created(
            &location(&fit.meta.id),
            fit.meta.version,
            view(&fit.meta, Some(&fit.result))?,
        ))),
        // Deleted while the fit ran.
        NewFit::RecordingGone => Err(Problem::gone("recording")),
        NewFit::RecordingMissing => Err(Problem::not_found("recording")),
    }
}

/// Lists a recording's fits, oldest first, without their results.
#[utoipa::path(get, operation_id = "list_fits", path = "/recordings/{recording_id}/fits", tag = "fits",
    params(("recording_id" = String, Path, description = RECORDING_ID), PageQuery),
    responses(
        (status = 200, description = "A page of fits", body = FitList),
        (status = 400, response = BadRequest),
        (status = 404, response = NotFound),
        (status = 410, response = Gone),
    ))]
pub async fn list_all(
    State(state): State<AppState>,
    Clinic(clinic): Clinic,
    Path(recording_id): Path<String>,
    RawQuery(query): RawQuery,
) -> Result<Response, Problem> {
    let params = ListParams::parse(query.as_deref(), false)?;
    found(
        state.store.recording(&clinic, &recording_id).await?,
        "recording",
    )?;
    let page = state
        .store
        .fits(&clinic, &recording_id, params.limit, params.cursor.as_ref())
        .await?;
    let items = page
        .items
        .iter()
        .map(|m| view(m, None).and_then(|v| serde_json::to_value(v).map_err(Problem::internal)))
        .collect::<Result<Vec<_>, _>>()?;
    Ok(list(
        crate::store::Page {
            items,
            next: page.next,
        },
        Value::clone,
    ))
}

/// One fit: its request and its result.
#[utoipa::path(get, operation_id = "get_fit", path = "/fits/{fit_id}", tag = "fits",
    params(("fit_id" = String, Path, description = FIT_ID)),
    responses(
        (status = 200, description = "The fit", body = FitView, headers(
            ("ETag" = String, description = "Its version, for If-Match"))),
        (status = 404, response = NotFound),
        (status = 410, response = Gone),
    ))]
pub async fn show(
    State(state): State<AppState>,
    Clinic(clinic): Clinic,
    Path(id): Path<String>,
) -> Result<Response, Problem> {
    let fit = found(state.store.fit(&clinic, &id).await?, "fit")?;
    Ok(entity(
        fit.meta.version,
        view(&fit.meta, Some(&fit.result))?,
    ))
}

/// Deletes a fit (soft: it answers 410 afterwards).
#[utoipa::path(delete, operation_id = "delete_fit", path = "/fits/{fit_id}", tag = "fits",
    params(("fit_id" = String, Path, description = FIT_ID), IfMatch),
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
    crate::http::respond::delete(
        &headers,
        "fit",
        state.store.fit(&clinic, &id).await?,
        |fit| fit.meta.version,
        |version| state.store.delete_fit(&clinic, &id, Some(version), &caller),
    )
    .await
    .map(audited)
}

/// On a pool thread: reads the stored analysis, fits, and writes the result as JSON text,
/// checked to read back as the same fit (serde_json would write a non-finite number as
/// `null`: such a result is refused, never stored).
fn run_fit(
    analysis: &str,
    request: &RecordingFitRequest,
    control: &fit::FitControl,
) -> Result<String, Problem> {
    let analysis: GaitAnalysis = serde_json::from_str(analysis).map_err(Problem::internal)?;
    let fit = fit::fit_recording(&analysis, request, control).map_err(|e| fit_problem(&e))?;
    let text = serde_json::to_string(&fit).map_err(Problem::internal)?;
    match serde_json::from_str::<RecordingFit>(&text) {
        Ok(back) if back == fit => Ok(text),
        _ => Err(Problem::internal(
            "a fit result does not read back as itself (a number that is not finite?)",
        )),
    }
}

fn pool_problem(e: PoolError) -> Problem {
    match e {
        PoolError::Full => Problem::new(
            Kind::Unavailable,
            format!("every fit worker is busy and the queue is full: retry in {RETRY_AFTER_S} s"),
        )
        .with_header(header::RETRY_AFTER, HeaderValue::from_static(RETRY_AFTER_S)),
        PoolError::Failed(message) => Problem::internal(message),
    }
}

/// Reads the body, and the inline profile it holds; every bad field is named.
#[cfg(test)]
mod tests {
    use super::*;
    use serde_json::json;

    fn body(value: Value) -> Map<String, Value> {
        value.as_object().unwrap().clone()
    }

    #[test]
    fn the_documented_body_has_exactly_the_fields_parse_reads() {
        let schema = crate::http::openapi::assert_properties::<FitBody>(FIELDS);
        assert_eq!(schema["additionalProperties"], false);
        assert_eq!(
            schema["properties"]["time_limit_s"]["maximum"],
            MAX_TIME_LIMIT_S
        );
    }

    #[test]
    fn the_body_is_read_like_the_command_line_flags() {
        let (given, profile) = parse(
            body(
                json!({"side": "both", "height_m": 1.72, "seed": u64::MAX, "hip_weight": 2,
                        "time_limit_s": 5, "profile": {"name": "p"}}),
            ),
            Duration::from_secs(60),
        )
        .unwrap();
        assert_eq!(given.side, Some(SideChoice::Both));
        assert_eq!(given.height_m, Some(1.72));
        assert_eq!(given.seed, Some(u64::MAX));
        assert_eq!(given.hip_weight, Some(2.0));
        // The profile as sent, and as read (with the default profile's base and ranges).
        assert_eq!(given.profile, Some(json!({"name": "p"})));
        let profile = profile.unwrap();
        assert_eq!(profile.name, "p");
        assert_eq!(profile.adjustable, DeviceProfile::default().adjustable);
        let e = parse(
            body(
                json!({"side": "up", "height_m": 172, "seed": -1, "time_limit_s": 61,
                        "min_transmision_deg": 3, "profile": [], "profile_id": "default"}),
            ),
            Duration::from_secs(60),
        )
        .unwrap_err();
        let mut fields: Vec<&str> = e.errors.iter().map(|e| e.field.as_str()).collect();
        fields.sort();
        assert_eq!(
            fields,
            [
                "height_m",
                "min_transmision_deg",
                "profile",
                "seed",
                "side",
                "time_limit_s"
            ]
        );
        let height = e.errors.iter().find(|e| e.field == "height_m").unwrap();
        assert!(height.message.contains("centimetres"), "{}", height.message);
    }

    #[test]
    fn a_measurement_comes_from_the_body_then_the_session_then_the_patient() {
        let given = FitBody {
            thigh_mm: Some(400.0),
            ..FitBody::default()
        };
        let session = SessionData {
            thigh_mm: Some(410.0),
            shank_mm: Some(420.0),
            ..SessionData::default()
        };
        let patient = PatientData {
            shank_mm: Some(430.0),
            height_m: Some(1.8),
            ..PatientData::default()
        };
        let (m, s) = resolve_measurements(&given, &session, &patient);
        assert_eq!(
            (m.thigh_mm, m.shank_mm, m.height_m, m.mass_kg),
            (Some(400.0), Some(420.0), Some(1.8), None)
        );
        assert_eq!(s.thigh_mm, Some(MeasurementSource::Request));
        assert_eq!(s.shank_mm, Some(MeasurementSource::Session));
        assert_eq!(s.height_m, Some(MeasurementSource::Patient));
        assert_eq!(s.mass_kg, None);
    }

    #[test]
    fn fit_errors_keep_their_code_and_fields_under_the_body_s_names() {
        let p = fit_problem(&FitError::Options {
            field: "weights.knee".into(),
            message: "a weight must be 0".into(),
        });
        assert_eq!(p.kind, Kind::Validation);
        assert_eq!(p.errors[0].field, "knee_weight");
        assert_eq!(p.errors[0].code, "options");
        let p = fit_problem(&FitError::Target {
            field: "side".into(),
            message: "no left".into(),
        });
        assert_eq!(p.kind, Kind::FitRejected);
        assert_eq!(
            (p.errors[0].field.as_str(), p.errors[0].code.as_str()),
            ("side", "target")
        );
    }
}
