//! Fits: the `fits` table, a fit's request (as given and as resolved) and its result, both
//! JSON text written by the HTTP layer. A fit under a deleted recording, session or patient is
//! gone too.

use super::audit::{self, AuditAction, Caller};
use super::{
    Change, ClinicId, Cursor, Lookup, Page, RowState, Store, StoreError, new_id, page, state,
};

/// A stored fit without its result (for lists).
#[derive(Debug, Clone, PartialEq, sqlx::FromRow)]
pub struct FitMeta {
    /// The row's place in insertion order (for list cursors).
    pub seq: i64,
    pub id: String,
    pub recording_id: String,
    /// JSON text.
    pub request: String,
    pub created_at: String,
    pub updated_at: String,
    pub version: i64,
}

/// A stored fit with its result (JSON text).
#[derive(Debug, Clone, PartialEq, sqlx::FromRow)]
pub struct Fit {
    #[sqlx(flatten)]
    pub meta: FitMeta,
    pub result: String,
}

/// The outcome of storing a new fit.
#[derive(Debug)]
pub enum NewFit {
    Created(Fit),
    RecordingGone,
    RecordingMissing,
}

/// Whether a recording is there, and deleted or under something deleted.
const RECORDING_STATE: &str = "SELECT r.deleted_at IS NOT NULL OR s.deleted_at IS NOT NULL \
     OR p.deleted_at IS NOT NULL \
     FROM recordings r JOIN sessions s ON s.id = r.session_id \
     JOIN patients p ON p.id = s.patient_id \
     WHERE r.id = ? AND r.clinic_id = ?";

/// Whether a fit is there, and deleted or under something deleted.
const STATE: &str = "SELECT f.deleted_at IS NOT NULL OR r.deleted_at IS NOT NULL \
     OR s.deleted_at IS NOT NULL OR p.deleted_at IS NOT NULL \
     FROM fits f JOIN recordings r ON r.id = f.recording_id \
     JOIN sessions s ON s.id = r.session_id JOIN patients p ON p.id = s.patient_id \
     WHERE f.id = ? AND f.clinic_id = ?";

/// Marks the row `?1` of clinic `?2` deleted if it is visible and, when `?3` is given, at that
/// version.
const DELETE_FIT: &str = "UPDATE fits SET deleted_at = strftime('%Y-%m-%dT%H:%M:%fZ', 'now'), \
    version = version + 1 \
    WHERE id = ?1 AND clinic_id = ?2 AND deleted_at IS NULL \
    AND (?3 IS NULL OR version = ?3) \
    AND recording_id IN (SELECT r.id FROM recordings r JOIN sessions s ON s.id = r.session_id \
    JOIN patients p ON p.id = s.patient_id \
    WHERE r.deleted_at IS NULL AND s.deleted_at IS NULL AND p.deleted_at IS NULL)";

#[derive(sqlx::FromRow)]
struct Row {
    #[sqlx(flatten)]
    fit: Fit,
    gone: bool,
}

impl Store {
    /// Stores a fit of a recording that is still there (checked in the same transaction),
    /// with its audit row (`fit.create`) in that transaction too.
    pub async fn create_fit(
        &self,
        clinic: &ClinicId,
        recording_id: &str,
        request: &str,
        result: &str,
        caller: &Caller,
    ) -> Result<NewFit, StoreError> {
        let mut tx = self.write().await?;
        match state(&mut tx, RECORDING_STATE, clinic, recording_id).await? {
            RowState::Missing => return Ok(NewFit::RecordingMissing),
            RowState::Gone => return Ok(NewFit::RecordingGone),
            RowState::Present => {}
        }
        let fit = sqlx::query_as::<_, Fit>(
            "INSERT INTO fits (id, clinic_id, recording_id, request, result, created_at, \
             updated_at) \
             VALUES (?, ?, ?, ?, ?, strftime('%Y-%m-%dT%H:%M:%fZ', 'now'), \
             strftime('%Y-%m-%dT%H:%M:%fZ', 'now')) \
             RETURNING rowid AS seq, id, recording_id, request, created_at, updated_at, version, \
             result",
        )
        .bind(new_id())
        .bind(&clinic.0)
        .bind(recording_id)
        .bind(request)
        .bind(result)
        .fetch_one(&mut *tx)
        .await?;
        audit::append(
            &mut tx,
            &caller.change(clinic, AuditAction::FitCreate, &fit.meta.id),
        )
        .await?;
        tx.commit().await?;
        Ok(NewFit::Created(fit))
    }

    pub async fn fit(&self, clinic: &ClinicId, id: &str) -> Result<Lookup<Fit>, StoreError> {
        let row = sqlx::query_as::<_, Row>(
            "SELECT f.rowid AS seq, f.id, f.recording_id, f.request, f.created_at, f.updated_at, \
             f.version, f.result, \
             (f.deleted_at IS NOT NULL OR r.deleted_at IS NOT NULL OR s.deleted_at IS NOT NULL \
             OR p.deleted_at IS NOT NULL) AS gone \
             FROM fits f JOIN recordings r ON r.id = f.recording_id \
             JOIN sessions s ON s.id = r.session_id JOIN patients p ON p.id = s.patient_id \
             WHERE f.id = ? AND f.clinic_id = ?",
        )
        .bind(id)
        .bind(&clinic.0)
        .fetch_optional(self.reader())
        .await?;
        Ok(Lookup::from_row(row.map(|r| (r.fit, r.gone))))
    }

    /// A recording's fits not deleted, oldest first (the caller checks the recording).
    pub async fn fits(
        &self,
        clinic: &ClinicId,
        recording_id: &str,
        limit: u32,
        after: Option<&Cursor>,
    ) -> Result<Page<FitMeta>, StoreError> {
        let rows = sqlx::query_as::<_, FitMeta>(
            "SELECT rowid AS seq, id, recording_id, request, created_at, updated_at, version \
             FROM fits WHERE clinic_id = ?1 AND recording_id = ?2 AND deleted_at IS NULL \
             AND (?3 IS NULL OR rowid > ?3) \
             ORDER BY rowid LIMIT ?4",
        )
        .bind(&clinic.0)
        .bind(recording_id)
        .bind(after.map(|c| c.seq))
        .bind(i64::from(limit) + 1)
        .fetch_all(self.reader())
        .await?;
        Ok(page(rows, limit, |f| Cursor { seq: f.seq }))
    }

    /// Marks the fit deleted, with its audit row (`fit.delete`) in the same transaction.
    pub async fn delete_fit(
        &self,
        clinic: &ClinicId,
        id: &str,
        version: Option<i64>,
        caller: &Caller,
    ) -> Result<Change<()>, StoreError> {
        let audit = AuditAction::FitDelete;
        self.soft_delete(DELETE_FIT, STATE, clinic, id, version, caller, audit)
            .await
    }
}
