//! Accounts: the tables of `migrations/0003_accounts.sql` — clinics (created here; the table
//! is 0001's), users, API tokens, the page's sign-in sessions and first-admin setup links.
//!
//! Secrets are made by `accounts::secret` and never stored: rows hold their SHA-256 (hex), and
//! a presented secret is looked up by it. Validity (a token not revoked nor expired, a session
//! not ended, used recently and younger than its lifetime, a setup link unused and unexpired,
//! a user not disabled, a clinic not deleted) is decided in SQL against SQLite's clock, the
//! same clock that writes every time in the database.
//!
//! Password hashes arrive made (argon2id, `accounts::password`): hashing is slow CPU work that
//! the callers run off the async runtime, never inside a write transaction.

use std::time::Duration;

use serde::Serialize;

use super::audit::{self, AuditAction, Caller};

use super::{ClinicId, Store, StoreError, new_id, unique_violation};
use crate::access::{Actor, Principal, Role};
use crate::accounts::secret;

/// A token just made: its secret is shown once and never again.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct NewToken {
    pub id: String,
    pub secret: String,
}

/// A valid sign-in session: who it acts as, and the SHA-256 (hex) of its CSRF token.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct WebSession {
    pub id: String,
    pub actor: Actor,
    pub csrf_sha256: String,
}

/// A session just begun: the secrets for the two cookies, shown once.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct NewWebSession {
    pub id: String,
    /// The `exofit_session` cookie's value.
    pub secret: String,
    /// The `exofit_csrf` cookie's value (and the `X-CSRF-Token` header's).
    pub csrf_token: String,
}

/// How long a session lasts: unused for `idle` it ends; at `absolute` after sign-in it ends
/// whatever its use. Stored with the session when it begins.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct SessionLimits {
    pub idle: Duration,
    pub absolute: Duration,
}

/// A clinic.
#[derive(Debug, Clone, PartialEq, Eq, Serialize, sqlx::FromRow, utoipa::ToSchema)]
pub struct ClinicRow {
    pub id: String,
    pub name: String,
    pub created_at: String,
}

/// A user, without their password hash.
#[derive(Debug, Clone, PartialEq, Eq, Serialize, utoipa::ToSchema)]
#[schema(example = json!({"id": "5f0c6c9e-2a43-4a8e-9b1e-0f6f3d1c2b7a",
    "clinic_id": "00000000-0000-4000-8000-000000000001", "name": "alice", "role": "clinician",
    "created_at": "2026-03-14T09:30:00.000Z", "updated_at": "2026-03-14T09:30:00.000Z",
    "disabled": false}))]
pub struct UserRow {
    pub id: String,
    pub clinic_id: String,
    pub name: String,
    pub role: Role,
    pub created_at: String,
    pub updated_at: String,
    pub disabled: bool,
}

/// A user and their password hash, for signing in.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Credentials {
    pub user: UserRow,
    pub password_hash: String,
}

/// An API token, without its secret.
#[derive(Debug, Clone, PartialEq, Eq, Serialize, utoipa::ToSchema)]
#[schema(example = json!({"id": "9a1d3f0e-6c2b-4d7a-8e5f-1b2c3d4e5f60",
    "clinic_id": "00000000-0000-4000-8000-000000000001", "name": "gait-lab-import",
    "role": "clinician", "created_at": "2026-03-14T09:30:00.000Z",
    "expires_at": "2026-06-12T09:30:00.000Z", "revoked_at": null}))]
pub struct TokenRow {
    pub id: String,
    pub clinic_id: String,
    pub name: String,
    pub role: Role,
    pub created_at: String,
    /// `null`: never expires.
    pub expires_at: Option<String>,
    /// `null`: not revoked.
    pub revoked_at: Option<String>,
}

#[derive(sqlx::FromRow)]
struct RawUser {
    id: String,
    clinic_id: String,
    name: String,
    role: String,
    created_at: String,
    updated_at: String,
    disabled: bool,
    password_hash: String,
}

#[derive(sqlx::FromRow)]
struct RawToken {
    id: String,
    clinic_id: String,
    name: String,
    role: String,
    created_at: String,
    expires_at: Option<String>,
    revoked_at: Option<String>,
}

#[derive(sqlx::FromRow)]
struct RawActor {
    id: String,
    name: String,
    clinic_id: String,
    role: String,
}

#[derive(sqlx::FromRow)]
struct RawSession {
    session_id: String,
    csrf_sha256: String,
    user_id: String,
    name: String,
    clinic_id: String,
    role: String,
    /// Whether its last use is old enough to be written again (see [`Store::web_session`]).
    refresh: bool,
}

/// The columns of a [`RawUser`] from `users`.
macro_rules! user_columns {
    () => {
        "id, clinic_id, name, role, created_at, updated_at, disabled_at IS NOT NULL AS disabled, \
         password_hash"
    };
}

/// The columns of a [`RawToken`] from `api_tokens`.
macro_rules! token_columns {
    () => {
        "id, clinic_id, name, role, created_at, expires_at, revoked_at"
    };
}

/// SQLite's now, as every time in the database is written.
macro_rules! now {
    () => {
        "strftime('%Y-%m-%dT%H:%M:%fZ', 'now')"
    };
}

/// A role as stored: the table's CHECK allows only the three names.
fn role(text: &str) -> Result<Role, StoreError> {
    text.parse()
        .map_err(|e: String| StoreError::Database(sqlx::Error::Decode(e.into())))
}

impl RawUser {
    fn into_credentials(self) -> Result<Credentials, StoreError> {
        Ok(Credentials {
            user: UserRow {
                role: role(&self.role)?,
                id: self.id,
                clinic_id: self.clinic_id,
                name: self.name,
                created_at: self.created_at,
                updated_at: self.updated_at,
                disabled: self.disabled,
            },
            password_hash: self.password_hash,
        })
    }
}

impl RawToken {
    fn into_row(self) -> Result<TokenRow, StoreError> {
        Ok(TokenRow {
            role: role(&self.role)?,
            id: self.id,
            clinic_id: self.clinic_id,
            name: self.name,
            created_at: self.created_at,
            expires_at: self.expires_at,
            revoked_at: self.revoked_at,
        })
    }
}

/// Whole seconds of a limit, at least 1 (the table's CHECK).
fn seconds(d: Duration) -> i64 {
    i64::try_from(d.as_secs()).unwrap_or(i64::MAX).max(1)
}

impl Store {
    /// A new clinic; its id.
    pub async fn create_clinic(&self, name: &str) -> Result<ClinicId, StoreError> {
        let id = new_id();
        let mut tx = self.write().await?;
        sqlx::query(concat!(
            "INSERT INTO clinics (id, name, created_at, updated_at) VALUES (?, ?, ",
            now!(),
            ", ",
            now!(),
            ")"
        ))
        .bind(&id)
        .bind(name)
        .execute(&mut *tx)
        .await?;
        tx.commit().await?;
        Ok(ClinicId(id))
    }

    /// The clinic `id`, if it is there and not deleted.
    pub async fn clinic(&self, id: &ClinicId) -> Result<Option<ClinicRow>, StoreError> {
        Ok(sqlx::query_as::<_, ClinicRow>(
            "SELECT id, name, created_at FROM clinics WHERE id = ? AND deleted_at IS NULL",
        )
        .bind(&id.0)
        .fetch_optional(self.reader())
        .await?)
    }

    /// The clinics not deleted, oldest first.
    pub async fn clinics(&self) -> Result<Vec<ClinicRow>, StoreError> {
        Ok(sqlx::query_as::<_, ClinicRow>(
            "SELECT id, name, created_at FROM clinics WHERE deleted_at IS NULL ORDER BY rowid",
        )
        .fetch_all(self.reader())
        .await?)
    }

    /// A new user; [`StoreError::Conflict`] on `name` when any user (of any clinic, in any
    /// letter case) has it.
    pub async fn create_user(
        &self,
        clinic: &ClinicId,
        name: &str,
        role: Role,
        password_hash: &str,
    ) -> Result<String, StoreError> {
        self.create_user_by(clinic, name, role, password_hash, None)
            .await
    }

    /// [`Store::create_user`] for `caller` (an admin over the API), with its audit row
    /// (`user.create`) in the same transaction.
    pub async fn create_user_by(
        &self,
        clinic: &ClinicId,
        name: &str,
        role: Role,
        password_hash: &str,
        caller: Option<&Caller>,
    ) -> Result<String, StoreError> {
        let id = new_id();
        let mut tx = self.write().await?;
        insert_user(&mut tx, &id, clinic, name, role, password_hash).await?;
        if let Some(caller) = caller {
            audit::append(
                &mut tx,
                &caller.change(clinic, AuditAction::UserCreate, &id),
            )
            .await?;
        }
        tx.commit().await?;
        Ok(id)
    }

    /// The clinic's users, oldest first.
    pub async fn users(&self, clinic: &ClinicId) -> Result<Vec<UserRow>, StoreError> {
        sqlx::query_as::<_, RawUser>(concat!(
            "SELECT ",
            user_columns!(),
            " FROM users WHERE clinic_id = ? ORDER BY rowid"
        ))
        .bind(&clinic.0)
        .fetch_all(self.reader())
        .await?
        .into_iter()
        .map(|u| u.into_credentials().map(|c| c.user))
        .collect()
    }

    /// How many users the database holds (none: the first admin is still to be set up).
    pub async fn user_count(&self) -> Result<i64, StoreError> {
        let (n,): (i64,) = sqlx::query_as("SELECT count(*) FROM users")
            .fetch_one(self.reader())
            .await?;
        Ok(n)
    }

    /// How many admins (not disabled) the database holds: none, and `exofit serve` prints a
    /// setup link.
    pub async fn admin_count(&self) -> Result<i64, StoreError> {
        let (n,): (i64,) = sqlx::query_as(
            "SELECT count(*) FROM users WHERE role = 'admin' AND disabled_at IS NULL",
        )
        .fetch_one(self.reader())
        .await?;
        Ok(n)
    }

    /// The user of this name (any letter case) with their password hash, disabled or not;
    /// `None` if there is none, or their clinic is deleted.
    pub async fn credentials(&self, name: &str) -> Result<Option<Credentials>, StoreError> {
        sqlx::query_as::<_, RawUser>(concat!(
            "SELECT ",
            user_columns!(),
            " FROM users WHERE name = ? \
             AND clinic_id IN (SELECT id FROM clinics WHERE deleted_at IS NULL)"
        ))
        .bind(name)
        .fetch_optional(self.reader())
        .await?
        .map(RawUser::into_credentials)
        .transpose()
    }

    /// The user `id` with their password hash.
    pub async fn credentials_by_id(&self, id: &str) -> Result<Option<Credentials>, StoreError> {
        sqlx::query_as::<_, RawUser>(concat!(
            "SELECT ",
            user_columns!(),
            " FROM users WHERE id = ?"
        ))
        .bind(id)
        .fetch_optional(self.reader())
        .await?
        .map(RawUser::into_credentials)
        .transpose()
    }

    /// Replaces the user's password hash and ends their sessions except `keep` (the session
    /// that changed it, if any). False if there is no such user.
    pub async fn set_password(
        &self,
        user_id: &str,
        password_hash: &str,
        keep: Option<&str>,
    ) -> Result<bool, StoreError> {
        self.set_password_by(user_id, password_hash, keep, None)
            .await
    }

    /// [`Store::set_password`] for `caller` (the user, over the API, acting for `clinic`),
    /// with its audit row (`auth.password`) in the same transaction.
    pub async fn set_password_by(
        &self,
        user_id: &str,
        password_hash: &str,
        keep: Option<&str>,
        caller: Option<(&Caller, &ClinicId)>,
    ) -> Result<bool, StoreError> {
        let mut tx = self.write().await?;
        let found = sqlx::query(concat!(
            "UPDATE users SET password_hash = ?, version = version + 1, updated_at = ",
            now!(),
            " WHERE id = ?"
        ))
        .bind(password_hash)
        .bind(user_id)
        .execute(&mut *tx)
        .await?
        .rows_affected()
            == 1;
        sqlx::query(concat!(
            "UPDATE web_sessions SET ended_at = ",
            now!(),
            " WHERE user_id = ? AND ended_at IS NULL AND (?2 IS NULL OR id <> ?2)"
        ))
        .bind(user_id)
        .bind(keep)
        .execute(&mut *tx)
        .await?;
        if let (Some((caller, clinic)), true) = (caller, found) {
            audit::append(
                &mut tx,
                &caller.change(clinic, AuditAction::AuthPassword, user_id),
            )
            .await?;
        }
        tx.commit().await?;
        Ok(found)
    }

    /// A new API token. `expires_days`: `None` never expires; `Some(n)` expires `n` days
    /// from now (`Some(0)` is expired from the start, for tests).
    pub async fn create_token(
        &self,
        clinic: &ClinicId,
        name: &str,
        role: Role,
        expires_days: Option<u32>,
    ) -> Result<NewToken, StoreError> {
        self.create_token_by(clinic, name, role, expires_days, None)
            .await
    }

    /// [`Store::create_token`] for `caller` (an admin over the API), with its audit row
    /// (`token.create`) in the same transaction.
    pub async fn create_token_by(
        &self,
        clinic: &ClinicId,
        name: &str,
        role: Role,
        expires_days: Option<u32>,
        caller: Option<&Caller>,
    ) -> Result<NewToken, StoreError> {
        let token = NewToken {
            id: new_id(),
            secret: secret::new_token(),
        };
        let mut tx = self.write().await?;
        sqlx::query(concat!(
            "INSERT INTO api_tokens (id, clinic_id, name, role, secret_sha256, created_at, \
             expires_at) VALUES (?1, ?2, ?3, ?4, ?5, ",
            now!(),
            ", CASE WHEN ?6 IS NULL THEN NULL \
             ELSE strftime('%Y-%m-%dT%H:%M:%fZ', 'now', '+' || ?6 || ' days') END)"
        ))
        .bind(&token.id)
        .bind(&clinic.0)
        .bind(name)
        .bind(role.as_str())
        .bind(secret::sha256_hex(&token.secret))
        .bind(expires_days.map(i64::from))
        .execute(&mut *tx)
        .await?;
        if let Some(caller) = caller {
            audit::append(
                &mut tx,
                &caller.change(clinic, AuditAction::TokenCreate, &token.id),
            )
            .await?;
        }
        tx.commit().await?;
        Ok(token)
    }

    /// The tokens of `clinic` (of every clinic when `None`), oldest first, revoked and expired
    /// ones included.
    pub async fn tokens(&self, clinic: Option<&ClinicId>) -> Result<Vec<TokenRow>, StoreError> {
        sqlx::query_as::<_, RawToken>(concat!(
            "SELECT ",
            token_columns!(),
            " FROM api_tokens WHERE ?1 IS NULL OR clinic_id = ?1 ORDER BY rowid"
        ))
        .bind(clinic.map(|c| c.0.as_str()))
        .fetch_all(self.reader())
        .await?
        .into_iter()
        .map(RawToken::into_row)
        .collect()
    }

    /// Revokes the token `id` (of `clinic`, or of any clinic when `None`). True if the token
    /// exists, revoked now or before (a second revocation keeps the first time).
    pub async fn revoke_token(
        &self,
        clinic: Option<&ClinicId>,
        id: &str,
    ) -> Result<bool, StoreError> {
        self.revoke_token_by(clinic, id, None).await
    }

    /// [`Store::revoke_token`] for `caller` (an admin of `clinic`, over the API), with its
    /// audit row (`token.delete`) in the same transaction when the token is found.
    pub async fn revoke_token_by(
        &self,
        clinic: Option<&ClinicId>,
        id: &str,
        caller: Option<&Caller>,
    ) -> Result<bool, StoreError> {
        let mut tx = self.write().await?;
        let found = sqlx::query(concat!(
            "UPDATE api_tokens SET revoked_at = coalesce(revoked_at, ",
            now!(),
            ") WHERE id = ?1 AND (?2 IS NULL OR clinic_id = ?2)"
        ))
        .bind(id)
        .bind(clinic.map(|c| c.0.as_str()))
        .execute(&mut *tx)
        .await?
        .rows_affected()
            == 1;
        if let (Some(caller), Some(clinic), true) = (caller, clinic, found) {
            audit::append(
                &mut tx,
                &caller.change(clinic, AuditAction::TokenDelete, id),
            )
            .await?;
        }
        tx.commit().await?;
        Ok(found)
    }

    /// None unless the token exists, is not revoked and not expired (and its clinic is not
    /// deleted).
    pub async fn actor_for_token(&self, secret: &str) -> Result<Option<Actor>, StoreError> {
        if !secret::looks_like_token(secret) {
            return Ok(None);
        }
        let row = sqlx::query_as::<_, RawActor>(concat!(
            "SELECT t.id, t.name, t.clinic_id, t.role FROM api_tokens t \
             JOIN clinics c ON c.id = t.clinic_id \
             WHERE t.secret_sha256 = ? AND t.revoked_at IS NULL AND c.deleted_at IS NULL \
             AND (t.expires_at IS NULL OR t.expires_at > ",
            now!(),
            ")"
        ))
        .bind(secret::sha256_hex(secret))
        .fetch_optional(self.reader())
        .await?;
        row.map(|r| {
            Ok(Actor {
                role: role(&r.role)?,
                principal: Principal::Token {
                    id: r.id,
                    name: r.name,
                },
                clinic: ClinicId(r.clinic_id),
            })
        })
        .transpose()
    }

    /// Begins a session for the user `user_id` (who must exist).
    pub async fn create_web_session(
        &self,
        user_id: &str,
        limits: SessionLimits,
    ) -> Result<NewWebSession, StoreError> {
        self.create_web_session_by(user_id, limits, None).await
    }

    /// [`Store::create_web_session`] for a sign-in over the API, with its audit row
    /// (`auth.sign_in` by `caller`, the user, for `clinic`) in the same transaction.
    pub async fn create_web_session_by(
        &self,
        user_id: &str,
        limits: SessionLimits,
        caller: Option<(&Caller, &ClinicId)>,
    ) -> Result<NewWebSession, StoreError> {
        let mut tx = self.write().await?;
        let session = insert_web_session(&mut tx, user_id, limits).await?;
        if let Some((caller, clinic)) = caller {
            let entry = caller.change(clinic, AuditAction::AuthSignIn, "");
            audit::append(&mut tx, &entry).await?;
        }
        tx.commit().await?;
        Ok(session)
    }

    /// None unless the session exists, is not ended and was used within the inactivity
    /// limit; refreshes its last use.
    ///
    /// The check reads; the refresh writes only when the last use is older than a tenth of
    /// the inactivity limit (at most a minute), so that a page's burst of requests does not
    /// queue one write each on the writer. A session thus ends between 90 % and 100 % of its
    /// inactivity limit after its last use.
    pub async fn web_session(&self, secret: &str) -> Result<Option<WebSession>, StoreError> {
        if !secret::looks_like_secret(secret) {
            return Ok(None);
        }
        let row = sqlx::query_as::<_, RawSession>(concat!(
            "SELECT s.id AS session_id, s.csrf_sha256, u.id AS user_id, u.name, u.clinic_id, \
             u.role, (julianday('now') - julianday(s.last_seen_at)) * 86400.0 \
               > min(s.idle_seconds / 10.0, 60.0) AS refresh \
             FROM web_sessions s JOIN users u ON u.id = s.user_id \
             JOIN clinics c ON c.id = u.clinic_id \
             WHERE s.secret_sha256 = ? AND s.ended_at IS NULL AND u.disabled_at IS NULL \
             AND c.deleted_at IS NULL AND s.expires_at > ",
            now!(),
            " AND (julianday('now') - julianday(s.last_seen_at)) * 86400.0 < s.idle_seconds"
        ))
        .bind(secret::sha256_hex(secret))
        .fetch_optional(self.reader())
        .await?;
        let Some(row) = row else {
            return Ok(None);
        };
        if row.refresh {
            let mut tx = self.write().await?;
            sqlx::query(concat!(
                "UPDATE web_sessions SET last_seen_at = ",
                now!(),
                " WHERE id = ? AND ended_at IS NULL"
            ))
            .bind(&row.session_id)
            .execute(&mut *tx)
            .await?;
            tx.commit().await?;
        }
        Ok(Some(WebSession {
            actor: Actor {
                role: role(&row.role)?,
                principal: Principal::User {
                    id: row.user_id,
                    name: row.name,
                },
                clinic: ClinicId(row.clinic_id),
            },
            id: row.session_id,
            csrf_sha256: row.csrf_sha256,
        }))
    }

    /// Ends the session `id` (signing out). True if it was running.
    pub async fn end_web_session(&self, id: &str) -> Result<bool, StoreError> {
        self.end_web_session_by(id, None).await
    }

    /// [`Store::end_web_session`] for a sign-out over the API, with its audit row
    /// (`auth.sign_out` by `caller` for `clinic`) in the same transaction.
    pub async fn end_web_session_by(
        &self,
        id: &str,
        caller: Option<(&Caller, &ClinicId)>,
    ) -> Result<bool, StoreError> {
        let mut tx = self.write().await?;
        let ended = sqlx::query(concat!(
            "UPDATE web_sessions SET ended_at = ",
            now!(),
            " WHERE id = ? AND ended_at IS NULL"
        ))
        .bind(id)
        .execute(&mut *tx)
        .await?
        .rows_affected()
            == 1;
        if let Some((caller, clinic)) = caller {
            let entry = caller.change(clinic, AuditAction::AuthSignOut, "");
            audit::append(&mut tx, &entry).await?;
        }
        tx.commit().await?;
        Ok(ended)
    }

    /// A new setup link for `clinic`'s first admin, valid for `valid_for`; its secret (shown
    /// once). Every older unused link is retired: only the newest one printed works.
    pub async fn create_setup_link(
        &self,
        clinic: &ClinicId,
        valid_for: Duration,
    ) -> Result<String, StoreError> {
        let secret = secret::new_secret();
        let mut tx = self.write().await?;
        sqlx::query(concat!(
            "UPDATE setup_links SET used_at = ",
            now!(),
            " WHERE used_at IS NULL AND clinic_id = ?"
        ))
        .bind(&clinic.0)
        .execute(&mut *tx)
        .await?;
        sqlx::query(concat!(
            "INSERT INTO setup_links (id, clinic_id, secret_sha256, created_at, expires_at) \
             VALUES (?, ?, ?, ",
            now!(),
            ", strftime('%Y-%m-%dT%H:%M:%fZ', 'now', '+' || ? || ' seconds'))"
        ))
        .bind(new_id())
        .bind(&clinic.0)
        .bind(secret::sha256_hex(&secret))
        .bind(seconds(valid_for))
        .execute(&mut *tx)
        .await?;
        tx.commit().await?;
        Ok(secret)
    }

    /// Whether the setup link would be redeemed now (unused, unexpired): checked before the
    /// slow password hash, so that guessing links costs the server nothing.
    pub async fn setup_link_usable(&self, setup_secret: &str) -> Result<bool, StoreError> {
        if !secret::looks_like_secret(setup_secret) {
            return Ok(false);
        }
        let row: Option<(i64,)> = sqlx::query_as(concat!(
            "SELECT 1 FROM setup_links WHERE secret_sha256 = ? AND used_at IS NULL \
             AND NOT EXISTS (SELECT 1 FROM users WHERE users.clinic_id = setup_links.clinic_id \
             AND users.role = 'admin') AND expires_at > ",
            now!()
        ))
        .bind(secret::sha256_hex(setup_secret))
        .fetch_optional(self.reader())
        .await?;
        Ok(row.is_some())
    }

    /// Redeems a setup link: in one transaction, marks it used, creates the admin `name` of
    /// its clinic with `password_hash` and begins their session. `Ok(None)` if the link is
    /// unknown, used or expired, or its clinic has an admin already (nothing is written); [`StoreError::Conflict`] on `name` if
    /// the name is taken (the link stays unused).
    pub async fn redeem_setup_link(
        &self,
        setup_secret: &str,
        name: &str,
        password_hash: &str,
        limits: SessionLimits,
        caller: Option<&Caller>,
    ) -> Result<Option<(UserRow, NewWebSession)>, StoreError> {
        if !secret::looks_like_secret(setup_secret) {
            return Ok(None);
        }
        let mut tx = self.write().await?;
        let user_id = new_id();
        let clinic: Option<(String,)> = sqlx::query_as(concat!(
            "UPDATE setup_links SET used_at = ",
            now!(),
            " WHERE secret_sha256 = ? AND used_at IS NULL \
             AND NOT EXISTS (SELECT 1 FROM users WHERE users.clinic_id = setup_links.clinic_id \
             AND users.role = 'admin') AND expires_at > ",
            now!(),
            " RETURNING clinic_id"
        ))
        .bind(secret::sha256_hex(setup_secret))
        .fetch_optional(&mut *tx)
        .await?;
        let Some((clinic_id,)) = clinic else {
            return Ok(None);
        };
        let clinic = ClinicId(clinic_id);
        insert_user(&mut tx, &user_id, &clinic, name, Role::Admin, password_hash).await?;
        sqlx::query("UPDATE setup_links SET user_id = ? WHERE secret_sha256 = ?")
            .bind(&user_id)
            .bind(secret::sha256_hex(setup_secret))
            .execute(&mut *tx)
            .await?;
        let session = insert_web_session(&mut tx, &user_id, limits).await?;
        let user = sqlx::query_as::<_, RawUser>(concat!(
            "SELECT ",
            user_columns!(),
            " FROM users WHERE id = ?"
        ))
        .bind(&user_id)
        .fetch_one(&mut *tx)
        .await?
        .into_credentials()?
        .user;
        if let Some(caller) = caller {
            // The row names the admin just made: the request came without an actor.
            let admin = Actor {
                principal: Principal::User {
                    id: user.id.clone(),
                    name: user.name.clone(),
                },
                clinic: clinic.clone(),
                role: Role::Admin,
            };
            let mut caller = caller.clone();
            caller.actor = admin.principal.audit_name();
            caller.actor_name = Some(user.name.clone());
            let entry = caller.change(&clinic, AuditAction::AuthSetup, "");
            audit::append(&mut tx, &entry).await?;
        }
        tx.commit().await?;
        Ok(Some((user, session)))
    }
}

async fn insert_user(
    conn: &mut sqlx::SqliteConnection,
    id: &str,
    clinic: &ClinicId,
    name: &str,
    role: Role,
    password_hash: &str,
) -> Result<(), StoreError> {
    sqlx::query(concat!(
        "INSERT INTO users (id, clinic_id, name, role, password_hash, created_at, updated_at) \
         VALUES (?, ?, ?, ?, ?, ",
        now!(),
        ", ",
        now!(),
        ")"
    ))
    .bind(id)
    .bind(&clinic.0)
    .bind(name)
    .bind(role.as_str())
    .bind(password_hash)
    .execute(conn)
    .await
    .map_err(|e| unique_violation(e, "name"))?;
    Ok(())
}

async fn insert_web_session(
    conn: &mut sqlx::SqliteConnection,
    user_id: &str,
    limits: SessionLimits,
) -> Result<NewWebSession, StoreError> {
    let session = NewWebSession {
        id: new_id(),
        secret: secret::new_secret(),
        csrf_token: secret::new_secret(),
    };
    sqlx::query(concat!(
        "INSERT INTO web_sessions (id, user_id, secret_sha256, csrf_sha256, created_at, \
         last_seen_at, idle_seconds, expires_at) VALUES (?, ?, ?, ?, ",
        now!(),
        ", ",
        now!(),
        ", ?, strftime('%Y-%m-%dT%H:%M:%fZ', 'now', '+' || ? || ' seconds'))"
    ))
    .bind(&session.id)
    .bind(user_id)
    .bind(secret::sha256_hex(&session.secret))
    .bind(secret::sha256_hex(&session.csrf_token))
    .bind(seconds(limits.idle))
    .bind(seconds(limits.absolute))
    .execute(conn)
    .await?;
    Ok(session)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::accounts::secret::sha256_hex;

    /// Not argon2 (the store never reads it): any text the table's CHECK accepts.
    const HASH: &str = "$argon2id$v=19$m=19456,t=2,p=1$c2FsdHNhbHQ$aGFzaGhhc2g";

    const LIMITS: SessionLimits = SessionLimits {
        idle: Duration::from_secs(1800),
        absolute: Duration::from_secs(12 * 3600),
    };

    async fn store() -> (tempfile::TempDir, Store) {
        let dir = tempfile::tempdir().unwrap();
        let store = Store::open(&dir.path().join("t.db")).await.unwrap();
        (dir, store)
    }

    /// Runs one statement on the writer (to age a row as time would).
    async fn exec(store: &Store, sql: &'static str, id: &str) {
        sqlx::query(sql)
            .bind(id)
            .execute(&store.writer)
            .await
            .unwrap();
    }

    #[tokio::test]
    async fn clinics_and_users() {
        let (_dir, store) = store().await;
        let default = ClinicId::default_clinic();
        let other = store.create_clinic("Second clinic").await.unwrap();
        let names: Vec<String> = store
            .clinics()
            .await
            .unwrap()
            .into_iter()
            .map(|c| c.name)
            .collect();
        assert_eq!(names, ["Default clinic", "Second clinic"]);

        assert_eq!(store.user_count().await.unwrap(), 0);
        let alice = store
            .create_user(&default, "alice", Role::Clinician, HASH)
            .await
            .unwrap();
        // Names are unique across clinics and letter case.
        for (clinic, name) in [(&default, "alice"), (&other, "Alice")] {
            let e = store
                .create_user(clinic, name, Role::Viewer, HASH)
                .await
                .unwrap_err();
            assert!(matches!(e, StoreError::Conflict { field: "name" }), "{e:?}");
        }
        // The hash must be argon2id's PHC string.
        assert!(
            store
                .create_user(&other, "bob", Role::Viewer, "plain")
                .await
                .is_err()
        );
        store
            .create_user(&other, "bob", Role::Admin, HASH)
            .await
            .unwrap();
        assert_eq!(store.user_count().await.unwrap(), 2);

        let users = store.users(&default).await.unwrap();
        assert_eq!(users.len(), 1);
        assert_eq!(
            (users[0].id.as_str(), users[0].role),
            (alice.as_str(), Role::Clinician)
        );
        let found = store.credentials("ALICE").await.unwrap().unwrap();
        assert_eq!(found.user.id, alice);
        assert_eq!(found.password_hash, HASH);
        assert!(store.credentials("carol").await.unwrap().is_none());
    }

    #[tokio::test]
    async fn tokens_are_found_by_secret_until_revoked_or_expired() {
        let (_dir, store) = store().await;
        let clinic = ClinicId::default_clinic();
        let other = store.create_clinic("Other").await.unwrap();
        let token = store
            .create_token(&clinic, "lab import", Role::Clinician, None)
            .await
            .unwrap();
        assert!(token.secret.starts_with("exo_") && token.secret.len() == 47);
        let actor = store.actor_for_token(&token.secret).await.unwrap().unwrap();
        assert_eq!(
            actor,
            Actor {
                principal: Principal::Token {
                    id: token.id.clone(),
                    name: "lab import".into()
                },
                clinic: clinic.clone(),
                role: Role::Clinician,
            }
        );
        // Only the hash is stored.
        let (stored,): (String,) = sqlx::query_as("SELECT secret_sha256 FROM api_tokens")
            .fetch_one(store.reader())
            .await
            .unwrap();
        assert_eq!(stored, sha256_hex(&token.secret));
        // Near misses find nothing.
        let mut wrong = token.secret.clone();
        wrong.pop();
        wrong.push(if token.secret.ends_with('A') {
            'B'
        } else {
            'A'
        });
        assert!(store.actor_for_token(&wrong).await.unwrap().is_none());
        assert!(store.actor_for_token("").await.unwrap().is_none());
        assert!(store.actor_for_token(&stored).await.unwrap().is_none());

        // Another clinic cannot revoke it; its own can, and a second revocation keeps the first.
        assert!(!store.revoke_token(Some(&other), &token.id).await.unwrap());
        assert!(
            store
                .actor_for_token(&token.secret)
                .await
                .unwrap()
                .is_some()
        );
        assert!(store.revoke_token(Some(&clinic), &token.id).await.unwrap());
        assert!(
            store
                .actor_for_token(&token.secret)
                .await
                .unwrap()
                .is_none()
        );
        let first = store.tokens(None).await.unwrap()[0].revoked_at.clone();
        assert!(first.is_some());
        assert!(store.revoke_token(None, &token.id).await.unwrap());
        assert_eq!(store.tokens(None).await.unwrap()[0].revoked_at, first);
        assert!(!store.revoke_token(None, "no-such-id").await.unwrap());

        // Some(0) is expired at once; Some(30) is valid for 30 days.
        let expired = store
            .create_token(&other, "old", Role::Viewer, Some(0))
            .await
            .unwrap();
        assert!(
            store
                .actor_for_token(&expired.secret)
                .await
                .unwrap()
                .is_none()
        );
        let month = store
            .create_token(&other, "month", Role::Admin, Some(30))
            .await
            .unwrap();
        let actor = store.actor_for_token(&month.secret).await.unwrap().unwrap();
        assert_eq!((actor.clinic, actor.role), (other.clone(), Role::Admin));
        let (days,): (f64,) = sqlx::query_as(
            "SELECT julianday(expires_at) - julianday(created_at) FROM api_tokens WHERE id = ?",
        )
        .bind(&month.id)
        .fetch_one(store.reader())
        .await
        .unwrap();
        assert!((days - 30.0).abs() < 1e-6, "{days}");

        let of_other: Vec<String> = store
            .tokens(Some(&other))
            .await
            .unwrap()
            .into_iter()
            .map(|t| t.name)
            .collect();
        assert_eq!(of_other, ["old", "month"]);
        assert_eq!(store.tokens(None).await.unwrap().len(), 3);
    }

    #[tokio::test]
    async fn sessions_end_when_signed_out_idle_too_long_or_too_old() {
        let (_dir, store) = store().await;
        let clinic = ClinicId::default_clinic();
        let user = store
            .create_user(&clinic, "alice", Role::Viewer, HASH)
            .await
            .unwrap();
        let session = store.create_web_session(&user, LIMITS).await.unwrap();
        let found = store.web_session(&session.secret).await.unwrap().unwrap();
        assert_eq!(found.id, session.id);
        assert_eq!(found.csrf_sha256, sha256_hex(&session.csrf_token));
        assert_eq!(
            found.actor,
            Actor {
                principal: Principal::User {
                    id: user.clone(),
                    name: "alice".into()
                },
                clinic,
                role: Role::Viewer
            }
        );
        assert!(
            store
                .web_session(&session.csrf_token)
                .await
                .unwrap()
                .is_none()
        );

        // Unused for 29 minutes: still valid, and its use is written again.
        let idle = store.create_web_session(&user, LIMITS).await.unwrap();
        exec(
            &store,
            "UPDATE web_sessions SET last_seen_at = strftime('%Y-%m-%dT%H:%M:%fZ', 'now', \
             '-29 minutes') WHERE id = ?",
            &idle.id,
        )
        .await;
        assert!(store.web_session(&idle.secret).await.unwrap().is_some());
        let (age,): (f64,) = sqlx::query_as(
            "SELECT (julianday('now') - julianday(last_seen_at)) * 86400 FROM web_sessions \
             WHERE id = ?",
        )
        .bind(&idle.id)
        .fetch_one(store.reader())
        .await
        .unwrap();
        assert!(age < 60.0, "{age}");
        // Unused for 31 minutes: ended.
        exec(
            &store,
            "UPDATE web_sessions SET last_seen_at = strftime('%Y-%m-%dT%H:%M:%fZ', 'now', \
             '-31 minutes') WHERE id = ?",
            &idle.id,
        )
        .await;
        assert!(store.web_session(&idle.secret).await.unwrap().is_none());

        // Past its lifetime: ended, however recently used.
        let old = store.create_web_session(&user, LIMITS).await.unwrap();
        exec(
            &store,
            "UPDATE web_sessions SET expires_at = strftime('%Y-%m-%dT%H:%M:%fZ', 'now', \
             '-1 seconds') WHERE id = ?",
            &old.id,
        )
        .await;
        assert!(store.web_session(&old.secret).await.unwrap().is_none());

        // Signed out.
        assert!(store.end_web_session(&session.id).await.unwrap());
        assert!(!store.end_web_session(&session.id).await.unwrap());
        assert!(store.web_session(&session.secret).await.unwrap().is_none());

        // A disabled user's sessions stop.
        let other = store.create_web_session(&user, LIMITS).await.unwrap();
        exec(
            &store,
            "UPDATE users SET disabled_at = 'x' WHERE id = ?",
            &user,
        )
        .await;
        assert!(store.web_session(&other.secret).await.unwrap().is_none());
    }

    #[tokio::test]
    async fn a_new_password_ends_the_other_sessions() {
        let (_dir, store) = store().await;
        let user = store
            .create_user(&ClinicId::default_clinic(), "alice", Role::Admin, HASH)
            .await
            .unwrap();
        let kept = store.create_web_session(&user, LIMITS).await.unwrap();
        let ended = store.create_web_session(&user, LIMITS).await.unwrap();
        let new_hash = "$argon2id$v=19$m=19456,t=2,p=1$bmV3c2FsdA$bmV3aGFzaA";
        assert!(
            store
                .set_password(&user, new_hash, Some(&kept.id))
                .await
                .unwrap()
        );
        assert!(store.web_session(&kept.secret).await.unwrap().is_some());
        assert!(store.web_session(&ended.secret).await.unwrap().is_none());
        let creds = store.credentials_by_id(&user).await.unwrap().unwrap();
        assert_eq!(creds.password_hash, new_hash);
        // Without a session to keep (the command line), every session ends.
        assert!(store.set_password(&user, HASH, None).await.unwrap());
        assert!(store.web_session(&kept.secret).await.unwrap().is_none());
        assert!(!store.set_password("nobody", HASH, None).await.unwrap());
    }

    #[tokio::test]
    async fn a_setup_link_works_once_and_only_the_newest() {
        let (_dir, store) = store().await;
        let clinic = ClinicId::default_clinic();
        let older = store
            .create_setup_link(&clinic, Duration::from_secs(3600))
            .await
            .unwrap();
        let link = store
            .create_setup_link(&clinic, Duration::from_secs(3600))
            .await
            .unwrap();
        assert!(
            store
                .redeem_setup_link(&older, "admin", HASH, LIMITS, None)
                .await
                .unwrap()
                .is_none()
        );
        // A taken name leaves the link unused.
        store
            .create_user(&clinic, "taken", Role::Viewer, HASH)
            .await
            .unwrap();
        let e = store
            .redeem_setup_link(&link, "Taken", HASH, LIMITS, None)
            .await
            .unwrap_err();
        assert!(matches!(e, StoreError::Conflict { field: "name" }));
        let (user, session) = store
            .redeem_setup_link(&link, "admin", HASH, LIMITS, None)
            .await
            .unwrap()
            .unwrap();
        assert_eq!((user.name.as_str(), user.role), ("admin", Role::Admin));
        assert_eq!(user.clinic_id, clinic.0);
        let actor = store
            .web_session(&session.secret)
            .await
            .unwrap()
            .unwrap()
            .actor;
        assert_eq!(actor.role, Role::Admin);
        assert!(
            store
                .redeem_setup_link(&link, "admin2", HASH, LIMITS, None)
                .await
                .unwrap()
                .is_none()
        );
        assert_eq!(store.user_count().await.unwrap(), 2);

        // Once the clinic has an admin (made by the command line, say), a link does nothing.
        let late = store
            .create_setup_link(&clinic, Duration::from_secs(3600))
            .await
            .unwrap();
        assert!(!store.setup_link_usable(&late).await.unwrap());
        assert!(
            store
                .redeem_setup_link(&late, "second", HASH, LIMITS, None)
                .await
                .unwrap()
                .is_none()
        );

        // An expired link does nothing (in a clinic without an admin).
        let fresh = store.create_clinic("Fresh").await.unwrap();
        let expired = store
            .create_setup_link(&fresh, Duration::from_secs(3600))
            .await
            .unwrap();
        assert!(store.setup_link_usable(&expired).await.unwrap());
        sqlx::query("UPDATE setup_links SET expires_at = '2000-01-01T00:00:00.000Z'")
            .execute(&store.writer)
            .await
            .unwrap();
        assert!(
            store
                .redeem_setup_link(&expired, "late", HASH, LIMITS, None)
                .await
                .unwrap()
                .is_none()
        );
    }
}
