//! A clinic's own device profiles: their audited actions, and the use cases that hold them as
//! typed profiles (create, list, change; reading and deleting one are `versioned`'s). What is
//! stored is the whole profile as checked by the adapter (`DeviceProfile::validate`), every
//! field written out, so a later change of the defaults does not change it; its name is unique
//! among the clinic's profiles not deleted. The built-in profile is not stored: it is
//! [`crate::service::fits::DEFAULT_PROFILE_ID`], answered by the adapter.

use kinematics::fit::DeviceProfile;

use super::versioned::{self, Expected, Refusal, audited};
use crate::store::{
    AuditAction, Caller, ClinicId, Cursor, Page, ProfileData, ProfileRow, Store, StoreError,
};

/// `profile` as a row's data; a profile that does not serialise is a fault of ours.
fn data<E>(profile: &DeviceProfile) -> Result<ProfileData, Refusal<E>> {
    ProfileData::of(profile).map_err(|e| Refusal::Internal(e.to_string()))
}

/// The profile a row holds.
pub fn profile_of<E>(row: &ProfileRow) -> Result<DeviceProfile, Refusal<E>> {
    row.profile
        .parse()
        .map_err(|e| Refusal::Internal(e.to_string()))
}

// A profile deleted frees its name; fits that used it keep the profile they resolved to (in
// their stored request).
audited!(ProfileRow: ProfileCreate, ProfileUpdate, ProfileDelete);

pub async fn create(
    store: &Store,
    clinic: &ClinicId,
    profile: &DeviceProfile,
    caller: &Caller,
) -> Result<ProfileRow, Refusal> {
    versioned::create(store, clinic, &data(profile)?, caller).await
}

/// The clinic's profiles not deleted, oldest first.
pub async fn list(
    store: &Store,
    clinic: &ClinicId,
    limit: u32,
    after: Option<&Cursor>,
) -> Result<Page<ProfileRow>, StoreError> {
    store.profiles(clinic, limit, after).await
}

/// Replaces the profile with what `apply` makes of the stored one.
pub async fn update<E>(
    store: &Store,
    clinic: &ClinicId,
    id: &str,
    expected: &Expected,
    apply: impl FnOnce(DeviceProfile) -> Result<DeviceProfile, E>,
    caller: &Caller,
) -> Result<ProfileRow, Refusal<E>> {
    let apply = |current: ProfileRow| -> Result<ProfileData, Refusal<E>> {
        data(&apply(profile_of(&current)?).map_err(Refusal::Invalid)?)
    };
    versioned::update_with(store, clinic, id, expected, apply, caller).await
}
