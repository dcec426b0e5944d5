//! Device profiles of a clinic: the `profiles` table. The profile itself is JSON text (a
//! `kinematics::fit::DeviceProfile`, validated and serialised by the HTTP layer); the name is
//! also a column, so that it is unique within the clinic among profiles not deleted. The
//! built-in profile is not a row: the HTTP layer answers for it.

use super::audit::{self, AuditAction, Caller};
use super::{
    Change, ClinicId, Cursor, Lookup, Page, Store, StoreError, changed, new_id, page,
    unique_violation,
};

/// A stored profile.
#[derive(Debug, Clone, PartialEq, sqlx::FromRow)]
pub struct ProfileRow {
    /// The row's place in insertion order (for list cursors).
    pub seq: i64,
    pub id: String,
    pub name: String,
    /// The device profile, JSON text.
    pub profile: String,
    pub created_at: String,
    pub updated_at: String,
    pub version: i64,
}

/// The columns of a [`ProfileRow`], for `concat!` (sqlx takes only `'static` SQL text).
macro_rules! columns {
    () => {
        "rowid AS seq, id, name, profile, created_at, updated_at, version"
    };
}

/// Marks the row `?1` of clinic `?2` deleted if it is visible and, when `?3` is given, at that
/// version.
const DELETE_PROFILE: &str = "UPDATE profiles SET deleted_at = strftime('%Y-%m-%dT%H:%M:%fZ', 'now'), \
    version = version + 1 \
    WHERE id = ?1 AND clinic_id = ?2 AND deleted_at IS NULL \
    AND (?3 IS NULL OR version = ?3)";

/// Whether a profile is there and deleted (for [`state`]).
const STATE: &str = "SELECT deleted_at IS NOT NULL FROM profiles WHERE id = ? AND clinic_id = ?";

#[derive(sqlx::FromRow)]
struct Row {
    #[sqlx(flatten)]
    profile: ProfileRow,
    gone: bool,
}

impl Store {
    /// A new profile, with its audit row (`profile.create`) in the same transaction;
    /// [`StoreError::Conflict`] on `name` when a live profile has it.
    pub async fn create_profile(
        &self,
        clinic: &ClinicId,
        name: &str,
        profile_json: &str,
        caller: &Caller,
    ) -> Result<ProfileRow, StoreError> {
        let mut tx = self.write().await?;
        let row = sqlx::query_as::<_, ProfileRow>(concat!(
            "INSERT INTO profiles (id, clinic_id, name, profile, created_at, updated_at) \
             VALUES (?, ?, ?, ?, strftime('%Y-%m-%dT%H:%M:%fZ', 'now'), \
             strftime('%Y-%m-%dT%H:%M:%fZ', 'now')) RETURNING ",
            columns!()
        ))
        .bind(new_id())
        .bind(&clinic.0)
        .bind(name)
        .bind(profile_json)
        .fetch_one(&mut *tx)
        .await
        .map_err(|e| unique_violation(e, "name"))?;
        audit::append(
            &mut tx,
            &caller.change(clinic, AuditAction::ProfileCreate, &row.id),
        )
        .await?;
        tx.commit().await?;
        Ok(row)
    }

    pub async fn profile(
        &self,
        clinic: &ClinicId,
        id: &str,
    ) -> Result<Lookup<ProfileRow>, StoreError> {
        self.lookup(
            concat!(
                "SELECT ",
                columns!(),
                ", deleted_at IS NOT NULL AS gone \
             FROM profiles WHERE id = ? AND clinic_id = ?"
            ),
            clinic,
            id,
            |r: Row| (r.profile, r.gone),
        )
        .await
    }

    /// The clinic's profiles not deleted, oldest first.
    pub async fn profiles(
        &self,
        clinic: &ClinicId,
        limit: u32,
        after: Option<&Cursor>,
    ) -> Result<Page<ProfileRow>, StoreError> {
        let rows = sqlx::query_as::<_, ProfileRow>(concat!(
            "SELECT ",
            columns!(),
            " FROM profiles WHERE clinic_id = ?1 AND deleted_at IS NULL \
             AND (?2 IS NULL OR rowid > ?2) ORDER BY rowid LIMIT ?3"
        ))
        .bind(&clinic.0)
        .bind(after.map(|c| c.seq))
        .bind(i64::from(limit) + 1)
        .fetch_all(self.reader())
        .await?;
        Ok(page(rows, limit, |p| Cursor { seq: p.seq }))
    }

    /// Replaces the profile's name and content if its version is still `version`, with its
    /// audit row (`profile.update`) in the same transaction.
    pub async fn update_profile(
        &self,
        clinic: &ClinicId,
        id: &str,
        version: i64,
        (name, profile_json): (&str, &str),
        caller: &Caller,
    ) -> Result<Change<ProfileRow>, StoreError> {
        let mut tx = self.write().await?;
        let updated = sqlx::query_as::<_, ProfileRow>(concat!(
            "UPDATE profiles SET name = ?, profile = ?, \
             updated_at = strftime('%Y-%m-%dT%H:%M:%fZ', 'now'), version = version + 1 \
             WHERE id = ? AND clinic_id = ? AND version = ? AND deleted_at IS NULL \
             RETURNING ",
            columns!()
        ))
        .bind(name)
        .bind(profile_json)
        .bind(id)
        .bind(&clinic.0)
        .bind(version)
        .fetch_optional(&mut *tx)
        .await
        .map_err(|e| unique_violation(e, "name"))?;
        let change = changed(
            &mut tx,
            updated,
            STATE,
            clinic,
            id,
            caller,
            AuditAction::ProfileUpdate,
        )
        .await?;
        tx.commit().await?;
        Ok(change)
    }

    /// Marks the profile deleted; its name is free again. Fits that used it keep the profile
    /// they resolved to (in their stored request). The audit row (`profile.delete`) goes in
    /// the same transaction.
    pub async fn delete_profile(
        &self,
        clinic: &ClinicId,
        id: &str,
        version: Option<i64>,
        caller: &Caller,
    ) -> Result<Change<()>, StoreError> {
        let audit = AuditAction::ProfileDelete;
        self.soft_delete(DELETE_PROFILE, STATE, clinic, id, version, caller, audit)
            .await
    }
}
