//! Recordings: the `recordings` table, the original bytes with their analysis. A recording
//! under a deleted session or patient is gone too.

use kinematics::gait::GaitAnalysis;
use serde::Serialize;

use super::audit::{self, AuditAction, Caller};
use super::json::JsonText;
use super::{
    Change, ClinicId, Cursor, Lookup, Page, RowState, Store, StoreError, new_id, sessions, state,
};

/// An upload, checked and analysed by the service layer.
#[derive(Debug, Clone)]
pub struct NewRecording {
    pub file_name: String,
    pub content: Vec<u8>,
    /// Lower-case hex SHA-256 of `content`.
    pub sha256: String,
    /// The import and analysis options, JSON text.
    pub options: String,
    pub analysis: JsonText<GaitAnalysis>,
}

/// A stored recording without its bytes or analysis (for lists).
#[derive(Debug, Clone, PartialEq, Serialize, sqlx::FromRow)]
pub struct RecordingMeta {
    /// The row's place in insertion order (for list cursors); not shown.
    #[serde(skip)]
    pub seq: i64,
    pub id: String,
    pub session_id: String,
    pub file_name: String,
    pub size_bytes: i64,
    pub sha256: String,
    /// JSON text.
    pub options: String,
    pub created_at: String,
    pub updated_at: String,
    pub version: i64,
}

/// A stored recording with its analysis, without its bytes.
#[derive(Debug, Clone, PartialEq, sqlx::FromRow)]
pub struct Recording {
    #[sqlx(flatten)]
    pub meta: RecordingMeta,
    #[sqlx(try_from = "String")]
    pub analysis: JsonText<GaitAnalysis>,
}

/// The original bytes and their file name.
#[derive(Debug, Clone, PartialEq, sqlx::FromRow)]
pub struct RecordingFile {
    pub file_name: String,
    pub content: Vec<u8>,
}

/// The outcome of an upload.
#[derive(Debug)]
pub enum Upload {
    Created(Recording),
    /// The session already has a recording with these bytes: its id.
    Duplicate(String),
    SessionGone,
    SessionMissing,
}

/// Marks the row `?1` of clinic `?2` deleted if it is visible and, when `?3` is given, at that
/// version.
const DELETE_RECORDING: &str = "UPDATE recordings SET deleted_at = strftime('%Y-%m-%dT%H:%M:%fZ', 'now'), \
    version = version + 1 \
    WHERE id = ?1 AND clinic_id = ?2 AND deleted_at IS NULL \
    AND (?3 IS NULL OR version = ?3) \
    AND session_id IN (SELECT s.id FROM sessions s JOIN patients p \
    ON p.id = s.patient_id WHERE s.deleted_at IS NULL AND p.deleted_at IS NULL)";

/// Whether a recording is there, and deleted or under something deleted.
const STATE: &str = "SELECT r.deleted_at IS NOT NULL OR s.deleted_at IS NOT NULL \
                     OR p.deleted_at IS NOT NULL \
                     FROM recordings r JOIN sessions s ON s.id = r.session_id \
                     JOIN patients p ON p.id = s.patient_id \
                     WHERE r.id = ? AND r.clinic_id = ?";

#[derive(sqlx::FromRow)]
struct Row {
    #[sqlx(flatten)]
    recording: Recording,
    gone: bool,
}

impl Store {
    /// Stores an upload, with its audit row (`recording.upload`) in the same transaction.
    pub async fn create_recording(
        &self,
        clinic: &ClinicId,
        session_id: &str,
        new: &NewRecording,
        caller: &Caller,
    ) -> Result<Upload, StoreError> {
        let mut tx = self.write().await?;
        match state(&mut tx, sessions::STATE, clinic, session_id).await? {
            RowState::Missing => return Ok(Upload::SessionMissing),
            RowState::Gone => return Ok(Upload::SessionGone),
            RowState::Present => {}
        }
        let existing: Option<(String,)> = sqlx::query_as(
            "SELECT id FROM recordings WHERE session_id = ? AND clinic_id = ? AND sha256 = ? \
             AND deleted_at IS NULL",
        )
        .bind(session_id)
        .bind(&clinic.0)
        .bind(&new.sha256)
        .fetch_optional(&mut *tx)
        .await?;
        if let Some((id,)) = existing {
            return Ok(Upload::Duplicate(id));
        }
        // The row returned without its analysis: reading 4 MB back that is in memory anyway
        // would cost as much as writing it.
        let created = sqlx::query_as::<_, RecordingMeta>(
            "INSERT INTO recordings (id, clinic_id, session_id, file_name, content, size_bytes, \
             sha256, options, analysis, created_at, updated_at) \
             SELECT ?1, ?2, s.id, ?3, ?4, length(?4), ?5, ?6, ?7, \
             strftime('%Y-%m-%dT%H:%M:%fZ', 'now'), strftime('%Y-%m-%dT%H:%M:%fZ', 'now') \
             FROM sessions s JOIN patients p ON p.id = s.patient_id \
             WHERE s.id = ?8 AND s.clinic_id = ?2 AND s.deleted_at IS NULL \
             AND p.deleted_at IS NULL \
             RETURNING rowid AS seq, id, session_id, file_name, size_bytes, sha256, options, \
             created_at, updated_at, version",
        )
        .bind(new_id())
        .bind(&clinic.0)
        .bind(&new.file_name)
        .bind(&new.content)
        .bind(&new.sha256)
        .bind(&new.options)
        .bind(new.analysis.as_str())
        .bind(session_id)
        .fetch_optional(&mut *tx)
        .await?;
        // The writer is the only connection that writes, and the session was present above.
        let meta = created.ok_or(sqlx::Error::RowNotFound)?;
        audit::append(
            &mut tx,
            &caller.change(clinic, AuditAction::RecordingUpload, &meta.id),
        )
        .await?;
        tx.commit().await?;
        Ok(Upload::Created(Recording {
            meta,
            analysis: new.analysis.clone(),
        }))
    }

    pub async fn recording(
        &self,
        clinic: &ClinicId,
        id: &str,
    ) -> Result<Lookup<Recording>, StoreError> {
        self.lookup(
            "SELECT r.rowid AS seq, r.id, r.session_id, r.file_name, r.size_bytes, r.sha256, r.options, \
             r.analysis, r.created_at, r.updated_at, r.version, \
             (r.deleted_at IS NOT NULL OR s.deleted_at IS NOT NULL OR p.deleted_at IS NOT NULL) \
             AS gone \
             FROM recordings r JOIN sessions s ON s.id = r.session_id \
             JOIN patients p ON p.id = s.patient_id \
             WHERE r.id = ? AND r.clinic_id = ?",
            clinic,
            id,
            |r: Row| (r.recording, r.gone),
        )
        .await
    }

    pub async fn recording_file(
        &self,
        clinic: &ClinicId,
        id: &str,
    ) -> Result<Lookup<RecordingFile>, StoreError> {
        #[derive(sqlx::FromRow)]
        struct FileRow {
            #[sqlx(flatten)]
            file: RecordingFile,
            gone: bool,
        }
        self.lookup(
            "SELECT r.file_name, r.content, \
             (r.deleted_at IS NOT NULL OR s.deleted_at IS NOT NULL OR p.deleted_at IS NOT NULL) \
             AS gone \
             FROM recordings r JOIN sessions s ON s.id = r.session_id \
             JOIN patients p ON p.id = s.patient_id \
             WHERE r.id = ? AND r.clinic_id = ?",
            clinic,
            id,
            |r: FileRow| (r.file, r.gone),
        )
        .await
    }

    /// A session's recordings not deleted, oldest first (the caller checks the session).
    pub async fn recordings(
        &self,
        clinic: &ClinicId,
        session_id: &str,
        limit: u32,
        after: Option<&Cursor>,
    ) -> Result<Page<RecordingMeta>, StoreError> {
        self.children(
            "SELECT rowid AS seq, id, session_id, file_name, size_bytes, sha256, options, created_at, \
             updated_at, version \
             FROM recordings WHERE clinic_id = ?1 AND session_id = ?2 AND deleted_at IS NULL \
             AND (?3 IS NULL OR rowid > ?3) \
             ORDER BY rowid LIMIT ?4",
            clinic,
            session_id,
            limit,
            after,
            |r: &RecordingMeta| r.seq,
        )
        .await
    }

    /// Marks the recording deleted, with its audit row (`recording.delete`) in the same
    /// transaction.
    pub async fn delete_recording(
        &self,
        clinic: &ClinicId,
        id: &str,
        version: Option<i64>,
        caller: &Caller,
    ) -> Result<Change<()>, StoreError> {
        let audit = AuditAction::RecordingDelete;
        self.soft_delete(DELETE_RECORDING, STATE, clinic, id, version, caller, audit)
            .await
    }
}
