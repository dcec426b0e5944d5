//! Uploading a recording: the use case behind `POST /sessions/{id}/recordings`.
//!
//! The session is checked first (before the body is read), then the bytes are hashed,
//! imported and analysed on the executor's analysis lane under the request's deadline, and
//! stored with their options and analysis (refused as a duplicate when the session already
//! has these bytes). The analysis is exactly what `exofit analyze --json` prints for the same
//! bytes and options.
//!
//! The deadline bounds the wait for a worker and the work: past it the upload answers
//! [`UploadFailure::TimedOut`] and nothing is stored; a client that goes away drops the
//! upload the same way. Either also stops the job on its blocking thread: the import and the
//! analysis check the job's control between their stages (`gait::import_until`,
//! `gait::analyze_until`), so a stopped upload frees its worker within one stage (parsing:
//! under a second for the largest file the limits accept) instead of running to its end.

use axum::body::Bytes;
use kinematics::gait::{
    self, AnalysisError, AnalysisOptions, AngleUnits, Channel, Format, ImportError, ImportOptions,
    KneeSign,
};
use kinematics::mechanism::Side;
use serde::Serialize;
use serde_json::Value;
use sha2::{Digest, Sha256};
use tokio::time::Instant;

use super::executor::{Control, Executor, ExecutorError};
use crate::store::json::JsonText;
use crate::store::{
    AuditAction, Caller, ClinicId, Lookup, NewRecording, Recording, Session, Store, StoreError,
};

/// An upload, read and checked by the adapter.
#[derive(Debug, Clone)]
pub struct NewUpload {
    pub file_name: String,
    pub content: Bytes,
    pub import: ImportOptions,
    pub analysis: AnalysisOptions,
}

/// Why an upload was not stored.
#[derive(Debug, thiserror::Error)]
pub enum UploadFailure {
    #[error("no such session")]
    SessionMissing,
    #[error("the session is deleted")]
    SessionGone,
    /// The session already has a recording with these bytes: its id.
    #[error("the session already has a recording with these bytes")]
    Duplicate(String),
    #[error(transparent)]
    Import(ImportError),
    #[error(transparent)]
    Analysis(AnalysisError),
    /// The deadline passed before the analysis ended.
    #[error("the recording's analysis did not finish within the request's time limit")]
    TimedOut,
    /// A fault of ours: a job that panicked, an analysis that does not serialise.
    #[error("{0}")]
    Internal(String),
    #[error(transparent)]
    Store(#[from] StoreError),
}

/// 404 or 410 for the session comes before the body is read.
pub async fn check_session(
    store: &Store,
    clinic: &ClinicId,
    session_id: &str,
) -> Result<(), UploadFailure> {
    match store.find::<Session>(clinic, session_id).await? {
        Lookup::Found(_) => Ok(()),
        Lookup::Gone => Err(UploadFailure::SessionGone),
        Lookup::Missing => Err(UploadFailure::SessionMissing),
    }
}

/// Hashes, imports and analyses `upload` on the executor before `deadline`, and stores it.
pub async fn upload(
    store: &Store,
    executor: &Executor,
    clinic: &ClinicId,
    session_id: &str,
    upload: NewUpload,
    deadline: Instant,
    caller: &Caller,
) -> Result<Recording, UploadFailure> {
    let NewUpload {
        file_name,
        content,
        import,
        analysis,
    } = upload;
    let options = stored_options(&import, &analysis).to_string();
    // Hashing tens of MB is CPU work too: off the async runtime with the analysis.
    let (content, sha256, analysis) = executor
        .analyses
        .run_until(deadline, move |control| {
            let analysis = analyse(&content, &import, &analysis, control);
            let sha256 = hex(&Sha256::digest(&content));
            (content, sha256, analysis)
        })
        .await
        .map_err(|e| match e {
            ExecutorError::TimedOut => UploadFailure::TimedOut,
            other => UploadFailure::Internal(other.to_string()),
        })?;
    let new = NewRecording {
        file_name,
        sha256,
        content: content.into(),
        options,
        analysis: analysis?,
    };
    let mut tx = store.begin().await?;
    match tx.presence::<Session>(clinic, session_id).await? {
        Lookup::Found(()) => {}
        Lookup::Gone => return Err(UploadFailure::SessionGone),
        Lookup::Missing => return Err(UploadFailure::SessionMissing),
    }
    if let Some(id) = tx
        .recording_with_bytes(clinic, session_id, &new.sha256)
        .await?
    {
        return Err(UploadFailure::Duplicate(id));
    }
    // The session was present above, in this transaction.
    let recording = tx
        .insert_recording(clinic, session_id, &new)
        .await?
        .ok_or(UploadFailure::SessionGone)?;
    let action = AuditAction::RecordingUpload;
    tx.audit(&caller.change(clinic, action, &recording.meta.id))
        .await?;
    tx.commit().await?;
    Ok(recording)
}

/// The options stored with a recording: what its import and analysis were given (the upload's
/// query parameters, read).
#[derive(Debug, Serialize, utoipa::ToSchema)]
pub struct RecordingOptions {
    file_name: Option<String>,
    format: Format,
    rate_hz: Option<f64>,
    units: Option<AngleUnits>,
    map: Vec<StoredMapping>,
    events: Vec<StoredEvent>,
    knee_sign: KneeSign,
}

/// `map=COLUMN=CHANNEL`, stored.
#[derive(Debug, Serialize, utoipa::ToSchema)]
pub struct StoredMapping {
    column: String,
    channel: Channel,
}

/// A heel strike given in `events`, stored.
#[derive(Debug, Serialize, utoipa::ToSchema)]
pub struct StoredEvent {
    side: Option<Side>,
    time_s: f64,
}

/// The options as stored with a recording, as JSON (through a `Value`, whose keys are sorted,
/// as the stored options have always been).
pub fn stored_options(import: &ImportOptions, analysis: &AnalysisOptions) -> Value {
    let options = RecordingOptions {
        file_name: import.file_name.clone(),
        format: import.format,
        rate_hz: import.sample_rate_hz,
        units: import.units,
        map: (import.mapping.iter())
            .map(|(column, channel)| StoredMapping {
                column: column.clone(),
                channel: *channel,
            })
            .collect(),
        events: (analysis.heel_strikes.iter())
            .map(|h| StoredEvent {
                side: h.side,
                time_s: h.time_s,
            })
            .collect(),
        knee_sign: import.knee_sign,
    };
    serde_json::to_value(options).expect("plain data serialises")
}

/// Imports and analyses; the analysis as JSON. Stopped by `control`, it is
/// [`UploadFailure::TimedOut`]: the deadline passed, or the client went away (and nobody
/// reads the answer).
fn analyse(
    content: &[u8],
    import: &ImportOptions,
    analysis: &AnalysisOptions,
    control: &Control,
) -> Result<JsonText<gait::GaitAnalysis>, UploadFailure> {
    let stopped = |_| UploadFailure::TimedOut;
    let recording = gait::import_until(content, import, control)
        .map_err(stopped)?
        .map_err(UploadFailure::Import)?;
    let analysis = gait::analyze_until(&recording, analysis, control)
        .map_err(stopped)?
        .map_err(UploadFailure::Analysis)?;
    JsonText::of(&analysis).map_err(|e| UploadFailure::Internal(e.to_string()))
}

fn hex(bytes: &[u8]) -> String {
    bytes.iter().map(|b| format!("{b:02x}")).collect()
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::sync::Arc;
    use std::sync::atomic::AtomicBool;

    fn walk() -> Vec<u8> {
        let mut csv = String::from("time,hip_flexion_left,knee_flexion_left\n");
        for i in 0..1000 {
            let t = i as f64 / 100.0;
            let p = std::f64::consts::TAU * t / 1.1;
            csv.push_str(&format!(
                "{t},{},{}\n",
                15.0 * p.cos(),
                30.0 - 28.0 * p.sin()
            ));
        }
        csv.into_bytes()
    }

    #[test]
    fn a_job_whose_caller_stopped_waiting_gives_up_before_it_analyses() {
        let cancelled = Control {
            deadline: None,
            cancel: Some(Arc::new(AtomicBool::new(true))),
        };
        let (import, analysis) = (ImportOptions::default(), AnalysisOptions::default());
        let stopped = analyse(&walk(), &import, &analysis, &cancelled);
        assert!(
            matches!(stopped, Err(UploadFailure::TimedOut)),
            "{stopped:?}"
        );
        // The same bytes with a control that does not stop are analysed (or refused as a
        // recording): never taken for a stop.
        let running = analyse(&walk(), &import, &analysis, &Control::default());
        assert!(
            !matches!(running, Err(UploadFailure::TimedOut)),
            "{running:?}"
        );
    }
}
