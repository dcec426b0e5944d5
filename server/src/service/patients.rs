//! Patients: their audited actions, and the search of a clinic's. Creating, reading,
//! changing and deleting one are `versioned`'s use cases; the adapter validates what a
//! client sends (`PatientData`).

use super::versioned::audited;
use crate::store::{AuditAction, ClinicId, Cursor, Page, Patient, Store, StoreError};

// A patient deleted takes its sessions, recordings and fits with it.
audited!(Patient: PatientCreate, PatientUpdate, PatientDelete);

/// The clinic's patients not deleted, oldest first; `q` matches part of the identifier or the
/// name (ASCII case-insensitive).
pub async fn list(
    store: &Store,
    clinic: &ClinicId,
    q: Option<&str>,
    limit: u32,
    after: Option<&Cursor>,
) -> Result<Page<Patient>, StoreError> {
    store.patients(clinic, q, limit, after).await
}
