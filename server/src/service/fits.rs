//! Fitting a recording: the use case behind `POST /recordings/{id}/fits` and `exofit fit`.
//!
//! What was asked ([`FitBody`], every field optional) becomes what the fit runs with
//! ([`request`]: the options' defaults filled in, once for the API and the command line). For
//! a stored recording, [`create`] reads its context in one query (the analysis, the session's
//! and the patient's measurements, the stored profile named), takes each measurement from the
//! body, else the session, else the patient ([`resolve_measurements`]), runs the fit on the
//! executor's fit lane with its time limit, and stores the result with the request as given
//! and as resolved ([`StoredFitRequest`]). Nothing here knows of HTTP: the outcome is a
//! [`FitFailure`] or the stored [`Fit`].

use std::time::Duration;

use kinematics::fit::{
    self, BodyMeasurements, DeviceProfile, FitError, FitOptions, JointWeights, RecordingFit,
    RecordingFitRequest, SideChoice,
};
use serde::Serialize;
use serde_json::Value;

use super::executor::{Control, Executor, ExecutorError};
use crate::store::json::JsonText;
use crate::store::{AuditAction, Caller, ClinicId, Fit, Lookup, Recording, Store, StoreError};

/// A fit's time limit when none is asked for, in the API and on the command line: the fit of
/// the default profile takes about 30 ms, a wide or every-dimension profile a few seconds
/// (docs/fit.md).
pub const DEFAULT_TIME_LIMIT_S: f64 = 30.0;

/// The id a fit's request records when it named no profile: the built-in one.
pub const DEFAULT_PROFILE_ID: &str = "default";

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

/// Why a fit was not made.
#[derive(Debug, thiserror::Error)]
pub enum FitFailure {
    #[error("no such recording")]
    RecordingMissing,
    #[error("the recording is deleted")]
    RecordingGone,
    #[error("no such profile")]
    ProfileMissing,
    #[error("the profile is deleted")]
    ProfileGone,
    /// The fit library refused the request or could not fit (its error says which field).
    #[error(transparent)]
    Refused(#[from] FitError),
    /// Every fit worker is busy and the queue is full.
    #[error("every fit worker is busy and the queue is full")]
    Busy,
    /// A fault of ours: a job that panicked, a stored value that does not read.
    #[error("{0}")]
    Internal(String),
    #[error(transparent)]
    Store(#[from] StoreError),
}

impl From<ExecutorError> for FitFailure {
    fn from(e: ExecutorError) -> FitFailure {
        match e {
            ExecutorError::Full => FitFailure::Busy,
            other => FitFailure::Internal(other.to_string()),
        }
    }
}

/// What the fit runs with: `given`'s side and options, the defaults for what it leaves out,
/// and the body measurements and profile as resolved by the caller.
pub fn request(
    given: &FitBody,
    body: BodyMeasurements,
    profile: DeviceProfile,
) -> RecordingFitRequest {
    let defaults = FitOptions::default();
    RecordingFitRequest {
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
    }
}

/// Fits a stored recording and stores the fit. `inline_profile` is the body's `profile` as
/// read (the body keeps it as sent); the body's `profile_id` names a stored one otherwise.
pub async fn create(
    store: &Store,
    executor: &Executor,
    clinic: &ClinicId,
    recording_id: &str,
    given: FitBody,
    inline_profile: Option<DeviceProfile>,
    caller: &Caller,
) -> Result<Fit, FitFailure> {
    let stored_id = given
        .profile_id
        .as_deref()
        .filter(|id| *id != DEFAULT_PROFILE_ID);
    let context = match store.fit_context(clinic, recording_id, stored_id).await? {
        Lookup::Found(context) => context,
        Lookup::Gone => return Err(FitFailure::RecordingGone),
        Lookup::Missing => return Err(FitFailure::RecordingMissing),
    };
    let (body, measurement_sources) =
        resolve_measurements(&given, &context.session, &context.patient);
    // No thigh or shank anywhere (nor a height to estimate them): refused before queueing.
    body.segments()?;
    let (profile_id, profile) = match (&given.profile_id, inline_profile, context.profile) {
        (Some(id), _, Some(Lookup::Found(profile))) => (Some(id.clone()), profile),
        (Some(_), _, Some(Lookup::Gone)) => return Err(FitFailure::ProfileGone),
        (Some(_), _, Some(Lookup::Missing)) => return Err(FitFailure::ProfileMissing),
        // The built-in profile, by id or by default.
        (Some(id), _, None) => (Some(id.clone()), DeviceProfile::default()),
        (None, Some(inline), _) => (None, inline),
        (None, None, _) => (
            Some(DEFAULT_PROFILE_ID.to_string()),
            DeviceProfile::default(),
        ),
    };
    let resolved = request(&given, body, profile);
    let time_limit_s = given.time_limit_s.unwrap_or(DEFAULT_TIME_LIMIT_S);
    let analysis = context.analysis;
    let job_request = resolved.clone();
    let result = executor
        .fits
        .run(Duration::from_secs_f64(time_limit_s), move |control| {
            run_fit(&analysis, &job_request, control)
        })
        .await??;
    let stored = StoredFitRequest {
        given,
        resolved,
        measurement_sources,
        profile_id,
        time_limit_s,
    };
    let request =
        serde_json::to_string(&stored).map_err(|e| FitFailure::Internal(e.to_string()))?;
    let mut tx = store.begin().await?;
    match tx.presence::<Recording>(clinic, recording_id).await? {
        Lookup::Found(()) => {}
        // Deleted while the fit ran.
        Lookup::Gone => return Err(FitFailure::RecordingGone),
        Lookup::Missing => return Err(FitFailure::RecordingMissing),
    }
    let fit = tx
        .insert_fit(clinic, recording_id, &request, &result)
        .await?;
    tx.audit(&caller.change(clinic, AuditAction::FitCreate, &fit.meta.id))
        .await?;
    tx.commit().await?;
    Ok(fit)
}

/// On an executor thread: parses the stored analysis, fits, and writes the result as JSON,
/// checked to read back as the same fit (serde_json would write a non-finite number as
/// `null`: such a result is refused, never stored).
fn run_fit(
    analysis: &JsonText<kinematics::gait::GaitAnalysis>,
    request: &RecordingFitRequest,
    control: &Control,
) -> Result<JsonText<RecordingFit>, FitFailure> {
    let internal = |e: serde_json::Error| FitFailure::Internal(e.to_string());
    let analysis = analysis.parse().map_err(internal)?;
    let fit = fit::fit_recording(&analysis, request, control)?;
    let text = JsonText::of(&fit).map_err(internal)?;
    match text.parse() {
        Ok(back) if back == fit => Ok(text),
        _ => Err(FitFailure::Internal(
            "a fit result does not read back as itself (a number that is not finite?)".into(),
        )),
    }
}

/// Each measurement from the body, else the session, else the patient.
pub fn resolve_measurements(
    given: &FitBody,
    session: &BodyMeasurements,
    patient: &BodyMeasurements,
) -> (BodyMeasurements, MeasurementSources) {
    let pick = |request: Option<f64>, session: Option<f64>, patient: Option<f64>| match (
        request, session, patient,
    ) {
        (Some(v), _, _) => (Some(v), Some(MeasurementSource::Request)),
        (None, Some(v), _) => (Some(v), Some(MeasurementSource::Session)),
        (None, None, Some(v)) => (Some(v), Some(MeasurementSource::Patient)),
        (None, None, None) => (None, None),
    };
    let height = pick(given.height_m, session.height_m, patient.height_m);
    let mass = pick(given.mass_kg, session.mass_kg, patient.mass_kg);
    let thigh = pick(given.thigh_mm, session.thigh_mm, patient.thigh_mm);
    let shank = pick(given.shank_mm, session.shank_mm, patient.shank_mm);
    (
        BodyMeasurements {
            height_m: height.0,
            mass_kg: mass.0,
            thigh_mm: thigh.0,
            shank_mm: shank.0,
        },
        MeasurementSources {
            height_m: height.1,
            mass_kg: mass.1,
            thigh_mm: thigh.1,
            shank_mm: shank.1,
        },
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_measurement_comes_from_the_body_then_the_session_then_the_patient() {
        let given = FitBody {
            thigh_mm: Some(400.0),
            ..FitBody::default()
        };
        let session = BodyMeasurements {
            thigh_mm: Some(410.0),
            shank_mm: Some(420.0),
            ..BodyMeasurements::default()
        };
        let patient = BodyMeasurements {
            shank_mm: Some(430.0),
            height_m: Some(1.8),
            ..BodyMeasurements::default()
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
    fn what_is_not_given_takes_the_fit_library_s_defaults() {
        let given = FitBody {
            side: Some(SideChoice::Both),
            knee_weight: Some(2.0),
            ..FitBody::default()
        };
        let r = request(
            &given,
            BodyMeasurements::default(),
            DeviceProfile::default(),
        );
        let defaults = FitOptions::default();
        assert_eq!(r.side, SideChoice::Both);
        assert_eq!(r.options.weights.knee, 2.0);
        assert_eq!(r.options.weights.hip, defaults.weights.hip);
        assert_eq!(r.options.seed, defaults.seed);
        assert_eq!(r.options.min_margin_mm, defaults.min_margin_mm);
    }
}
