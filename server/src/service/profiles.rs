//! Device profiles: the built-in one ([`DEFAULT_PROFILE_ID`], the kinematics crate's default,
//! not stored) and a clinic's own: their audited actions, and the use cases that hold them as
//! typed profiles (create, read, list with the built-in first, change; deleting one is
//! `versioned`'s). What is stored is the whole profile as checked by the adapter (`DeviceProfile::validate`), every
//! field written out, so a later change of the defaults does not change it; its name is unique
//! among the clinic's profiles not deleted.

use kinematics::fit::DeviceProfile;

use super::fits::DEFAULT_PROFILE_ID;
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

/// A profile as a clinic sees it: the built-in one, or one of its own.
#[derive(Debug, Clone, PartialEq)]
pub enum Listed {
    BuiltIn,
    Stored(ProfileRow),
}

/// The profile `id`: the built-in one for [`DEFAULT_PROFILE_ID`], else the clinic's own.
pub async fn get(store: &Store, clinic: &ClinicId, id: &str) -> Result<Listed, Refusal> {
    if id == DEFAULT_PROFILE_ID {
        return Ok(Listed::BuiltIn);
    }
    Ok(Listed::Stored(versioned::get(store, clinic, id).await?))
}

/// The clinic's profiles: the built-in one first, then its own not deleted, oldest first.
pub async fn list(
    store: &Store,
    clinic: &ClinicId,
    limit: u32,
    after: Option<&Cursor>,
) -> Result<Page<Listed>, StoreError> {
    let stored = |page: Page<ProfileRow>| page.items.into_iter().map(Listed::Stored);
    if let Some(after) = after {
        let page = store.profiles(clinic, limit, Some(after)).await?;
        let next = page.next;
        return Ok(Page {
            items: stored(page).collect(),
            next,
        });
    }
    // The built-in profile is the first item, before every row: a cursor at sequence 0
    // (rowids start at 1) is the place just after it.
    let (rest, next) = if limit == 1 {
        let rest = store.profiles(clinic, 1, None).await?;
        let next = (!rest.items.is_empty()).then_some(Cursor { seq: 0 });
        (Vec::new(), next)
    } else {
        let page = store.profiles(clinic, limit - 1, None).await?;
        let next = page.next;
        (stored(page).collect(), next)
    };
    let mut items = vec![Listed::BuiltIn];
    items.extend(rest);
    Ok(Page { items, next })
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
