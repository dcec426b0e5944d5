//! Sessions (a patient's visits): their audited actions, and adding one to a patient. Reading,
//! listing, changing and deleting them are [`versioned`]'s use cases. A session's
//! body measurements override its patient's for the fits of its recordings (`fits`).

use super::versioned::{self, Refusal, audited};
use crate::store::{AuditAction, Caller, ClinicId, Patient, Session, SessionData, Store};

// A session deleted takes its recordings and fits with it.
audited!(Session: SessionCreate, SessionUpdate, SessionDelete);

/// A new session of the patient `patient_id`, its data made by `make` (the adapter's
/// validation) once the patient is known to be there: a missing or deleted patient is
/// refused whatever the data.
pub async fn create<E>(
    store: &Store,
    clinic: &ClinicId,
    patient_id: &str,
    make: impl FnOnce() -> Result<SessionData, E>,
    caller: &Caller,
) -> Result<Session, Refusal<E>> {
    versioned::create_under::<Session, Patient, E>(store, clinic, patient_id, make, caller).await
}
