//! Device profiles: what a fit's `profile_id` names.
// Placeholder: the profiles branch replaces this file.

use kinematics::fit::DeviceProfile;

use super::AppState;
use super::problem::Problem;
use crate::store::ClinicId;

/// The profile `id` of `clinic`: the built-in read-only `default`; 404 for anything else.
pub async fn resolve(
    _state: &AppState,
    _clinic: &ClinicId,
    id: &str,
) -> Result<DeviceProfile, Problem> {
    if id == "default" {
        Ok(DeviceProfile::default())
    } else {
        Err(Problem::not_found("profile"))
    }
}
