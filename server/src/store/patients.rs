//! Patients: the `patients` table.

use serde::Serialize;

use super::audit::{self, AuditAction, Caller};
use super::{
    Change, ClinicId, Cursor, Lookup, Page, Store, StoreError, changed, contains_pattern, new_id,
    page, unique_violation,
};

/// What a client sets on a patient (validated by the HTTP layer before it gets here).
#[derive(Debug, Clone, Default, PartialEq, Serialize, sqlx::FromRow, utoipa::ToSchema)]
pub struct PatientData {
    pub identifier: String,
    pub display_name: Option<String>,
    pub birth_year: Option<i64>,
    pub sex: Option<String>,
    pub height_m: Option<f64>,
    pub mass_kg: Option<f64>,
    pub thigh_mm: Option<f64>,
    pub shank_mm: Option<f64>,
    pub notes: Option<String>,
}

/// A stored patient.
#[derive(Debug, Clone, PartialEq, Serialize, sqlx::FromRow, utoipa::ToSchema)]
#[schema(example = json!({"id": "0b6f3c1e-8d0c-4f59-9a43-3f1f5e2a7c11", "identifier": "P-0042",
    "display_name": "Example patient", "birth_year": 2012, "sex": "female", "height_m": 1.52,
    "mass_kg": 41.0, "thigh_mm": 370.0, "shank_mm": 360.0, "notes": null,
    "created_at": "2026-03-14T09:30:00.000Z", "updated_at": "2026-03-14T09:30:00.000Z",
    "version": 1}))]
pub struct Patient {
    /// The row's place in insertion order (for list cursors); not shown.
    #[serde(skip)]
    pub seq: i64,
    pub id: String,
    #[sqlx(flatten)]
    #[serde(flatten)]
    pub data: PatientData,
    pub created_at: String,
    pub updated_at: String,
    pub version: i64,
}

impl Store {
    /// A new patient, and its audit row (`patient.create`) in the same transaction.
    pub async fn create_patient(
        &self,
        clinic: &ClinicId,
        data: &PatientData,
        caller: &Caller,
    ) -> Result<Patient, StoreError> {
        let mut tx = self.write().await?;
        let patient = sqlx::query_as::<_, Patient>(
            "INSERT INTO patients (id, clinic_id, identifier, display_name, birth_year, sex, \
             height_m, mass_kg, thigh_mm, shank_mm, notes, created_at, updated_at) \
             VALUES (?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, strftime('%Y-%m-%dT%H:%M:%fZ', 'now'), \
             strftime('%Y-%m-%dT%H:%M:%fZ', 'now')) \
             RETURNING rowid AS seq, id, identifier, display_name, birth_year, sex, height_m, mass_kg, \
             thigh_mm, shank_mm, notes, created_at, updated_at, version",
        )
        .bind(new_id())
        .bind(&clinic.0)
        .bind(&data.identifier)
        .bind(&data.display_name)
        .bind(data.birth_year)
        .bind(&data.sex)
        .bind(data.height_m)
        .bind(data.mass_kg)
        .bind(data.thigh_mm)
        .bind(data.shank_mm)
        .bind(&data.notes)
        .fetch_one(&mut *tx)
        .await
        .map_err(|e| unique_violation(e, "identifier"))?;
        audit::append(
            &mut tx,
            &caller.change(clinic, AuditAction::PatientCreate, &patient.id),
        )
        .await?;
        tx.commit().await?;
        Ok(patient)
    }

    pub async fn patient(
        &self,
        clinic: &ClinicId,
        id: &str,
    ) -> Result<Lookup<Patient>, StoreError> {
        self.lookup(
            "SELECT rowid AS seq, id, identifier, display_name, birth_year, sex, height_m, mass_kg, \
             thigh_mm, shank_mm, notes, created_at, updated_at, version, \
             deleted_at IS NOT NULL AS gone \
             FROM patients WHERE id = ? AND clinic_id = ?",
            clinic,
            id,
            |r: Row| (r.patient, r.gone),
        )
        .await
    }

    /// Patients not deleted, oldest first; `q` matches part of the identifier or the name
    /// (ASCII case-insensitive).
    pub async fn patients(
        &self,
        clinic: &ClinicId,
        q: Option<&str>,
        limit: u32,
        after: Option<&Cursor>,
    ) -> Result<Page<Patient>, StoreError> {
        let rows = sqlx::query_as::<_, Patient>(
            "SELECT rowid AS seq, id, identifier, display_name, birth_year, sex, height_m, mass_kg, \
             thigh_mm, shank_mm, notes, created_at, updated_at, version \
             FROM patients WHERE clinic_id = ?1 AND deleted_at IS NULL \
             AND (?2 IS NULL OR identifier LIKE ?2 ESCAPE '\\' OR display_name LIKE ?2 ESCAPE '\\') \
             AND (?3 IS NULL OR rowid > ?3) \
             ORDER BY rowid LIMIT ?4",
        )
        .bind(&clinic.0)
        .bind(q.map(contains_pattern))
        .bind(after.map(|c| c.seq))
        .bind(i64::from(limit) + 1)
        .fetch_all(self.reader())
        .await?;
        Ok(page(rows, limit, |p| Cursor { seq: p.seq }))
    }

    /// Replaces the patient's data if its version is still `version`, with its audit row
    /// (`patient.update`) in the same transaction.
    pub async fn update_patient(
        &self,
        clinic: &ClinicId,
        id: &str,
        version: i64,
        data: &PatientData,
        caller: &Caller,
    ) -> Result<Change<Patient>, StoreError> {
        let mut tx = self.write().await?;
        let updated = sqlx::query_as::<_, Patient>(
            "UPDATE patients SET identifier = ?, display_name = ?, birth_year = ?, sex = ?, \
             height_m = ?, mass_kg = ?, thigh_mm = ?, shank_mm = ?, notes = ?, \
             updated_at = strftime('%Y-%m-%dT%H:%M:%fZ', 'now'), version = version + 1 \
             WHERE id = ? AND clinic_id = ? AND version = ? AND deleted_at IS NULL \
             RETURNING rowid AS seq, id, identifier, display_name, birth_year, sex, height_m, mass_kg, \
             thigh_mm, shank_mm, notes, created_at, updated_at, version",
        )
        .bind(&data.identifier)
        .bind(&data.display_name)
        .bind(data.birth_year)
        .bind(&data.sex)
        .bind(data.height_m)
        .bind(data.mass_kg)
        .bind(data.thigh_mm)
        .bind(data.shank_mm)
        .bind(&data.notes)
        .bind(id)
        .bind(&clinic.0)
        .bind(version)
        .fetch_optional(&mut *tx)
        .await
        .map_err(|e| unique_violation(e, "identifier"))?;
        let change = changed(
            &mut tx,
            updated,
            STATE,
            clinic,
            id,
            caller,
            AuditAction::PatientUpdate,
        )
        .await?;
        tx.commit().await?;
        Ok(change)
    }

    /// Marks the patient deleted (its sessions and recordings are hidden with it). `version`
    /// is the one the caller expects, if it said. The audit row (`patient.delete`) goes in
    /// the same transaction.
    pub async fn delete_patient(
        &self,
        clinic: &ClinicId,
        id: &str,
        version: Option<i64>,
        caller: &Caller,
    ) -> Result<Change<()>, StoreError> {
        let audit = AuditAction::PatientDelete;
        self.soft_delete(DELETE_PATIENT, STATE, clinic, id, version, caller, audit)
            .await
    }
}

/// Marks the row `?1` of clinic `?2` deleted if it is visible and, when `?3` is given, at that
/// version.
const DELETE_PATIENT: &str = "UPDATE patients SET deleted_at = strftime('%Y-%m-%dT%H:%M:%fZ', 'now'), \
    version = version + 1 \
    WHERE id = ?1 AND clinic_id = ?2 AND deleted_at IS NULL \
    AND (?3 IS NULL OR version = ?3)";

/// Whether a patient is there and not deleted (for [`state`]).
const STATE: &str = "SELECT deleted_at IS NOT NULL FROM patients WHERE id = ? AND clinic_id = ?";

/// A patient row with whether it is deleted.
#[derive(sqlx::FromRow)]
struct Row {
    #[sqlx(flatten)]
    patient: Patient,
    gone: bool,
}
