//! Write transactions: every write runs in one, on the one writer connection, taken with
//! `BEGIN IMMEDIATE` (so that concurrent writers queue for the writer instead of failing with
//! "database is locked"). A use case that writes several rows, or writes and audits, does it
//! in one [`Tx`] ([`Store::begin`]) handed to the store's methods, and commits once.

use std::time::Duration;

use sqlx::{Sqlite, SqliteConnection, Transaction};

use super::audit::{self, Entry};
use super::{Store, StoreError};

/// How late the crash test's broken variant commits: long enough that a SIGKILL under load
/// nearly always lands between an answer and its commit.
pub(super) const LATE_COMMIT: Duration = Duration::from_millis(200);

/// A statement that returns no rows, with its arguments bound.
pub(super) type Statement<'q> = sqlx::query::Query<'q, Sqlite, sqlx::sqlite::SqliteArguments>;

/// A write transaction on the writer ([`Store::write`]), as the store's own methods use it:
/// the connection through `Deref`, [`WriteTx::commit`] to commit, rolled back when dropped.
pub(super) struct WriteTx {
    tx: Transaction<'static, Sqlite>,
    late_commit: Option<Duration>,
}

impl WriteTx {
    /// Commits; the caller answers only after this returns. In the crash test's broken
    /// variant it returns at once and commits [`LATE_COMMIT`] later.
    pub(super) async fn commit(self) -> Result<(), sqlx::Error> {
        match self.late_commit {
            None => self.tx.commit().await,
            Some(delay) => {
                tokio::spawn(async move {
                    tokio::time::sleep(delay).await;
                    let _ = self.tx.commit().await;
                });
                Ok(())
            }
        }
    }
}

impl std::ops::Deref for WriteTx {
    type Target = SqliteConnection;
    fn deref(&self) -> &SqliteConnection {
        &self.tx
    }
}

impl std::ops::DerefMut for WriteTx {
    fn deref_mut(&mut self) -> &mut SqliteConnection {
        &mut self.tx
    }
}

/// A write transaction handed to the store's methods by a use case: what it writes commits
/// together at [`Tx::commit`], or not at all when it is dropped. What it reads is what it
/// wrote and what was committed before it began (no other write can come between).
pub struct Tx(WriteTx);

impl Tx {
    pub async fn commit(self) -> Result<(), StoreError> {
        Ok(self.0.commit().await?)
    }

    /// Appends an audit row in this transaction: the change and its row commit together.
    pub async fn audit(&mut self, entry: &Entry) -> Result<(), StoreError> {
        Ok(audit::append(self.conn(), entry).await?)
    }

    pub(super) fn conn(&mut self) -> &mut SqliteConnection {
        &mut self.0
    }
}

impl Store {
    /// A write transaction on the one writer connection, taken with `BEGIN IMMEDIATE`.
    pub(super) async fn write(&self) -> Result<WriteTx, sqlx::Error> {
        Ok(WriteTx {
            tx: self.writer.begin_with("BEGIN IMMEDIATE").await?,
            late_commit: self.late_commit,
        })
    }

    /// Runs one statement in a write transaction of its own.
    pub(super) async fn write_one(&self, statement: Statement<'_>) -> Result<(), StoreError> {
        let mut tx = self.write().await?;
        statement.execute(&mut *tx).await?;
        tx.commit().await?;
        Ok(())
    }

    /// A write transaction for a use case (see [`Tx`]).
    pub async fn begin(&self) -> Result<Tx, StoreError> {
        Ok(Tx(self.write().await?))
    }
}
