//! Patients: the `patients` table.

use serde::Serialize;

use super::versioned::{versioned, writable};
use super::{ClinicId, Cursor, Page, Store, StoreError, contains_pattern};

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

/// The columns of a [`Patient`], for `concat!` (sqlx takes only `'static` SQL text).
macro_rules! columns {
    () => {
        "rowid AS seq, id, identifier, display_name, birth_year, sex, height_m, mass_kg, \
         thigh_mm, shank_mm, notes, created_at, updated_at, version"
    };
}

versioned!(Patient, "patient", "patients", columns!());
writable!(
    Patient,
    PatientData,
    "patients",
    columns!(),
    unique: Some("identifier"),
    fields: [identifier, display_name, birth_year, sex, height_m, mass_kg, thigh_mm, shank_mm, notes]
);

impl Store {
    /// Patients not deleted, oldest first; `q` matches part of the identifier or the name
    /// (ASCII case-insensitive).
    pub async fn patients(
        &self,
        clinic: &ClinicId,
        q: Option<&str>,
        limit: u32,
        after: Option<&Cursor>,
    ) -> Result<Page<Patient>, StoreError> {
        let query = sqlx::query_as(concat!(
            "SELECT ",
            columns!(),
            " FROM patients WHERE clinic_id = ?1 AND deleted_at IS NULL \
             AND (?2 IS NULL OR identifier LIKE ?2 ESCAPE '\\' OR display_name LIKE ?2 ESCAPE '\\') \
             AND (?3 IS NULL OR rowid > ?3) ORDER BY rowid LIMIT ?4"
        ))
        .bind(&clinic.0)
        .bind(q.map(contains_pattern));
        self.page_of(query, limit, after, |p: &Patient| p.seq).await
    }
}
