//! Idempotency keys: the `idempotency_keys` table (`migrations/0002_idempotency.sql`).
//!
//! A request with a key first [`Store::claim_idempotency_key`]s it (a pending row), then either
//! [`Store::complete_idempotency_key`]s it with its answer or
//! [`Store::release_idempotency_key`]s it (the answer was a 5xx: a retry may run again). Rows
//! older than [`KEEP_SECONDS`] are ignored and deleted on the next claim.

use sqlx::SqliteConnection;

use super::tx::Statement;
use super::{ClinicId, Store, StoreError};

/// How long a key's answer is kept: 24 hours.
pub const KEEP_SECONDS: i64 = 24 * 60 * 60;

/// A stored answer.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct StoredAnswer {
    pub status: u16,
    /// `[[name, value], ...]` as JSON.
    pub headers: String,
    pub body: Vec<u8>,
}

/// What a claim found.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum Claim {
    /// The key is new: the caller runs the request and completes or releases it.
    Claimed,
    /// Another request with this key is running.
    InProgress,
    /// The key was used with another request (its hash differs).
    OtherRequest,
    /// The key's first answer, to replay.
    Answered(StoredAnswer),
}

#[derive(sqlx::FromRow)]
struct Row {
    request_hash: Vec<u8>,
    status: Option<i64>,
    headers: Option<String>,
    body: Option<Vec<u8>>,
}

impl Store {
    /// Claims `key` on `route` for `clinic` with the request's SHA-256, or tells what holds it.
    pub async fn claim_idempotency_key(
        &self,
        clinic: &ClinicId,
        route: &str,
        key: &str,
        request_hash: &[u8; 32],
    ) -> Result<Claim, StoreError> {
        let mut tx = self.write().await?;
        sqlx::query(
            "DELETE FROM idempotency_keys \
             WHERE created_at < CAST(strftime('%s', 'now') AS INTEGER) - ?",
        )
        .bind(KEEP_SECONDS)
        .execute(&mut *tx)
        .await?;
        let existing = sqlx::query_as::<_, Row>(
            "SELECT request_hash, status, headers, body FROM idempotency_keys \
             WHERE clinic_id = ? AND route = ? AND key = ?",
        )
        .bind(&clinic.0)
        .bind(route)
        .bind(key)
        .fetch_optional(&mut *tx)
        .await?;
        let claim = match existing {
            // Still running: 409 whatever the request (a retry of it may well follow).
            Some(Row { status: None, .. }) => Claim::InProgress,
            Some(row) if row.request_hash != request_hash.as_slice() => Claim::OtherRequest,
            Some(Row {
                status: Some(status),
                headers: Some(headers),
                body: Some(body),
                ..
            }) => Claim::Answered(StoredAnswer {
                status: u16::try_from(status).unwrap_or(500),
                headers,
                body,
            }),
            Some(_) => Claim::InProgress,
            None => {
                sqlx::query(
                    "INSERT INTO idempotency_keys \
                     (clinic_id, route, key, request_hash, created_at) \
                     VALUES (?, ?, ?, ?, CAST(strftime('%s', 'now') AS INTEGER))",
                )
                .bind(&clinic.0)
                .bind(route)
                .bind(key)
                .bind(request_hash.as_slice())
                .execute(&mut *tx)
                .await?;
                Claim::Claimed
            }
        };
        tx.commit().await?;
        Ok(claim)
    }

    /// Stores the answer of a claimed key.
    pub async fn complete_idempotency_key(
        &self,
        clinic: &ClinicId,
        route: &str,
        key: &str,
        answer: &StoredAnswer,
    ) -> Result<(), StoreError> {
        let sql = "UPDATE idempotency_keys SET status = ?4, headers = ?5, body = ?6 \
                   WHERE clinic_id = ?1 AND route = ?2 AND key = ?3 AND status IS NULL";
        let statement = claimed(sql, clinic, route, key)
            .bind(i64::from(answer.status))
            .bind(&answer.headers)
            .bind(&answer.body);
        self.write_one(statement).await
    }

    /// Forgets a claimed key whose request failed, so a retry runs it again.
    pub async fn release_idempotency_key(
        &self,
        clinic: &ClinicId,
        route: &str,
        key: &str,
    ) -> Result<(), StoreError> {
        let sql = "DELETE FROM idempotency_keys \
                   WHERE clinic_id = ?1 AND route = ?2 AND key = ?3 AND status IS NULL";
        self.write_one(claimed(sql, clinic, route, key)).await
    }
}

/// `sql` on the claimed key `key` (`?1` the clinic, `?2` the route, `?3` the key).
fn claimed<'q>(
    sql: &'static str,
    clinic: &'q ClinicId,
    route: &'q str,
    key: &'q str,
) -> Statement<'q> {
    sqlx::query(sql).bind(&clinic.0).bind(route).bind(key)
}

/// Deletes the pending claims a crash left (run when the store opens, before any request).
pub(super) async fn forget_interrupted(conn: &mut SqliteConnection) -> Result<(), sqlx::Error> {
    sqlx::query("DELETE FROM idempotency_keys WHERE status IS NULL")
        .execute(conn)
        .await?;
    Ok(())
}
