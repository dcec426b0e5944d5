//! Sessions (visits): the `sessions` table. A session under a deleted patient is gone too.

use serde::Serialize;

use super::audit::{self, AuditAction, Caller};
use super::{Change, ClinicId, Cursor, Lookup, Page, Store, StoreError, changed, new_id};

/// What a client sets on a session (validated by the HTTP layer before it gets here).
#[derive(Debug, Clone, Default, PartialEq, Serialize, sqlx::FromRow, utoipa::ToSchema)]
pub struct SessionData {
    /// The visit's date, `YYYY-MM-DD`.
    pub date: String,
    pub clinician: Option<String>,
    pub height_m: Option<f64>,
    pub mass_kg: Option<f64>,
    pub thigh_mm: Option<f64>,
    pub shank_mm: Option<f64>,
    pub notes: Option<String>,
}

/// A stored session.
#[derive(Debug, Clone, PartialEq, Serialize, sqlx::FromRow, utoipa::ToSchema)]
#[schema(example = json!({"id": "5d2a9e40-1c7b-4e8a-b0d5-8f6c2a1e9b33",
    "patient_id": "0b6f3c1e-8d0c-4f59-9a43-3f1f5e2a7c11", "date": "2026-03-14",
    "clinician": "Dr. Example", "height_m": 1.52, "mass_kg": null, "thigh_mm": 370.0,
    "shank_mm": 360.0, "notes": null, "created_at": "2026-03-14T09:31:00.000Z",
    "updated_at": "2026-03-14T09:31:00.000Z", "version": 1}))]
pub struct Session {
    /// The row's place in insertion order (for list cursors); not shown.
    #[serde(skip)]
    pub seq: i64,
    pub id: String,
    pub patient_id: String,
    #[sqlx(flatten)]
    #[serde(flatten)]
    pub data: SessionData,
    pub created_at: String,
    pub updated_at: String,
    pub version: i64,
}

/// Marks the row `?1` of clinic `?2` deleted if it is visible and, when `?3` is given, at that
/// version.
const DELETE_SESSION: &str = "UPDATE sessions SET deleted_at = strftime('%Y-%m-%dT%H:%M:%fZ', 'now'), \
    version = version + 1 \
    WHERE id = ?1 AND clinic_id = ?2 AND deleted_at IS NULL \
    AND (?3 IS NULL OR version = ?3) \
    AND patient_id IN (SELECT id FROM patients WHERE deleted_at IS NULL)";

/// Whether a session is there, and deleted or under a deleted patient (for [`state`]).
pub(super) const STATE: &str = "SELECT s.deleted_at IS NOT NULL OR p.deleted_at IS NOT NULL \
                     FROM sessions s JOIN patients p ON p.id = s.patient_id \
                     WHERE s.id = ? AND s.clinic_id = ?";

#[derive(sqlx::FromRow)]
struct Row {
    #[sqlx(flatten)]
    session: Session,
    gone: bool,
}

impl Store {
    /// A new session of a patient, with its audit row (`session.create`) in the same
    /// transaction; `None` when the patient is not there (or deleted).
    pub async fn create_session(
        &self,
        clinic: &ClinicId,
        patient_id: &str,
        data: &SessionData,
        caller: &Caller,
    ) -> Result<Option<Session>, StoreError> {
        let mut tx = self.write().await?;
        let session = sqlx::query_as::<_, Session>(
            "INSERT INTO sessions (id, clinic_id, patient_id, date, clinician, height_m, \
             mass_kg, thigh_mm, shank_mm, notes, created_at, updated_at) \
             SELECT ?, ?, p.id, ?, ?, ?, ?, ?, ?, ?, strftime('%Y-%m-%dT%H:%M:%fZ', 'now'), \
             strftime('%Y-%m-%dT%H:%M:%fZ', 'now') \
             FROM patients p WHERE p.id = ? AND p.clinic_id = ? AND p.deleted_at IS NULL \
             RETURNING rowid AS seq, id, patient_id, date, clinician, height_m, mass_kg, thigh_mm, shank_mm, \
             notes, created_at, updated_at, version",
        )
        .bind(new_id())
        .bind(&clinic.0)
        .bind(&data.date)
        .bind(&data.clinician)
        .bind(data.height_m)
        .bind(data.mass_kg)
        .bind(data.thigh_mm)
        .bind(data.shank_mm)
        .bind(&data.notes)
        .bind(patient_id)
        .bind(&clinic.0)
        .fetch_optional(&mut *tx)
        .await?;
        if let Some(session) = &session {
            audit::append(
                &mut tx,
                &caller.change(clinic, AuditAction::SessionCreate, &session.id),
            )
            .await?;
        }
        tx.commit().await?;
        Ok(session)
    }

    pub async fn session(
        &self,
        clinic: &ClinicId,
        id: &str,
    ) -> Result<Lookup<Session>, StoreError> {
        self.lookup(
            "SELECT s.rowid AS seq, s.id, s.patient_id, s.date, s.clinician, s.height_m, s.mass_kg, s.thigh_mm, \
             s.shank_mm, s.notes, s.created_at, s.updated_at, s.version, \
             (s.deleted_at IS NOT NULL OR p.deleted_at IS NOT NULL) AS gone \
             FROM sessions s JOIN patients p ON p.id = s.patient_id \
             WHERE s.id = ? AND s.clinic_id = ?",
            clinic,
            id,
            |r: Row| (r.session, r.gone),
        )
        .await
    }

    /// A patient's sessions not deleted, oldest first (the caller checks the patient).
    pub async fn sessions(
        &self,
        clinic: &ClinicId,
        patient_id: &str,
        limit: u32,
        after: Option<&Cursor>,
    ) -> Result<Page<Session>, StoreError> {
        self.children(
            "SELECT rowid AS seq, id, patient_id, date, clinician, height_m, mass_kg, thigh_mm, shank_mm, \
             notes, created_at, updated_at, version \
             FROM sessions WHERE clinic_id = ?1 AND patient_id = ?2 AND deleted_at IS NULL \
             AND (?3 IS NULL OR rowid > ?3) \
             ORDER BY rowid LIMIT ?4",
            clinic,
            patient_id,
            limit,
            after,
            |r: &Session| r.seq,
        )
        .await
    }

    /// Replaces the session's data if its version is still `version` and its patient is
    /// not deleted, with its audit row (`session.update`) in the same transaction.
    pub async fn update_session(
        &self,
        clinic: &ClinicId,
        id: &str,
        version: i64,
        data: &SessionData,
        caller: &Caller,
    ) -> Result<Change<Session>, StoreError> {
        let mut tx = self.write().await?;
        let updated = sqlx::query_as::<_, Session>(
            "UPDATE sessions SET date = ?, clinician = ?, height_m = ?, mass_kg = ?, \
             thigh_mm = ?, shank_mm = ?, notes = ?, \
             updated_at = strftime('%Y-%m-%dT%H:%M:%fZ', 'now'), version = version + 1 \
             WHERE id = ? AND clinic_id = ? AND version = ? AND deleted_at IS NULL \
             AND patient_id IN (SELECT id FROM patients WHERE deleted_at IS NULL) \
             RETURNING rowid AS seq, id, patient_id, date, clinician, height_m, mass_kg, thigh_mm, shank_mm, \
             notes, created_at, updated_at, version",
        )
        .bind(&data.date)
        .bind(&data.clinician)
        .bind(data.height_m)
        .bind(data.mass_kg)
        .bind(data.thigh_mm)
        .bind(data.shank_mm)
        .bind(&data.notes)
        .bind(id)
        .bind(&clinic.0)
        .bind(version)
        .fetch_optional(&mut *tx)
        .await?;
        let change = changed(
            &mut tx,
            updated,
            STATE,
            clinic,
            id,
            caller,
            AuditAction::SessionUpdate,
        )
        .await?;
        tx.commit().await?;
        Ok(change)
    }

    /// Marks the session deleted (its recordings are hidden with it), with its audit row
    /// (`session.delete`) in the same transaction.
    pub async fn delete_session(
        &self,
        clinic: &ClinicId,
        id: &str,
        version: Option<i64>,
        caller: &Caller,
    ) -> Result<Change<()>, StoreError> {
        let audit = AuditAction::SessionDelete;
        self.soft_delete(DELETE_SESSION, STATE, clinic, id, version, caller, audit)
            .await
    }
}
