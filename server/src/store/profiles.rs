//! Device profiles of a clinic: the `profiles` table. The profile itself is a JSON column (a
//! `kinematics::fit::DeviceProfile`, checked by the service layer); the name is also a column,
//! so that it is unique within the clinic among profiles not deleted. The built-in profile is
//! not a row: the service layer answers for it.

use kinematics::fit::DeviceProfile;

use super::json::JsonText;
use super::versioned::{versioned, writable};
use super::{ClinicId, Cursor, Page, Store, StoreError};

/// A stored profile.
#[derive(Debug, Clone, PartialEq, sqlx::FromRow)]
pub struct ProfileRow {
    /// The row's place in insertion order (for list cursors).
    pub seq: i64,
    pub id: String,
    pub name: String,
    #[sqlx(try_from = "String")]
    pub profile: JsonText<DeviceProfile>,
    pub created_at: String,
    pub updated_at: String,
    pub version: i64,
}

/// What a profile row holds: the profile, and its name as a column of its own.
#[derive(Debug, Clone, PartialEq)]
pub struct ProfileData {
    pub name: String,
    pub profile: JsonText<DeviceProfile>,
}

impl ProfileData {
    pub fn of(profile: &DeviceProfile) -> Result<ProfileData, serde_json::Error> {
        Ok(ProfileData {
            name: profile.name.clone(),
            profile: JsonText::of(profile)?,
        })
    }
}

/// The columns of a [`ProfileRow`], for `concat!` (sqlx takes only `'static` SQL text).
macro_rules! columns {
    () => {
        "rowid AS seq, id, name, profile, created_at, updated_at, version"
    };
}

versioned!(ProfileRow, "profile", "profiles", columns!());
writable!(
    ProfileRow,
    ProfileData,
    "profiles",
    columns!(),
    // Among the clinic's profiles not deleted.
    unique: Some("name"),
    fields: [name, profile]
);

impl Store {
    /// The clinic's profiles not deleted, oldest first.
    pub async fn profiles(
        &self,
        clinic: &ClinicId,
        limit: u32,
        after: Option<&Cursor>,
    ) -> Result<Page<ProfileRow>, StoreError> {
        let query = sqlx::query_as(concat!(
            "SELECT ",
            columns!(),
            " FROM profiles WHERE clinic_id = ?1 AND deleted_at IS NULL \
             AND (?2 IS NULL OR rowid > ?2) ORDER BY rowid LIMIT ?3"
        ))
        .bind(&clinic.0);
        self.page_of(query, limit, after, |p: &ProfileRow| p.seq)
            .await
    }
}
