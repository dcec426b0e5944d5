//! # Storage: SQLite through sqlx
//!
//! The only place with SQL. The service layer (`crate::service`) and the HTTP handlers call
//! the methods of [`Store`] (one file per resource: `patients`, `sessions`, `recordings`,
//! `fits`, `profiles`, `accounts/`) and see domain rows and [`StoreError`], never a
//! connection. The SQL is SQLite's own (`strftime`/`julianday` times, `BEGIN IMMEDIATE`,
//! `rowid` cursors, STRICT tables): a PostgreSQL store needs its own queries behind these
//! methods, not these ones run elsewhere.
//!
//! - Two pools on one file: readers (read-only connections, four per core) and
//!   one writer connection. Every write runs in a `BEGIN IMMEDIATE` transaction on the writer,
//!   so concurrent requests queue for the writer instead of failing with "database is
//!   locked" (a deferred transaction that upgrades from read to write is not saved by
//!   `busy_timeout`), and only one connection ever writes or checkpoints the WAL.
//! - [`Store::open`] creates the file, applies the embedded migrations (`migrations/`) and
//!   refuses to start unless the journal is WAL, `synchronous` is FULL, foreign keys are
//!   enforced and SQLite is recent enough for STRICT tables.
//! - `audit`: the audit trail, append-only; every write method takes the [`Caller`] and
//!   writes its row in its own transaction; rows of reads are written in batches.
//! - [`backup_into`] (`backup`) writes a consistent copy of the live file with
//!   `VACUUM INTO` and checks it.
//! - Queries are runtime `sqlx::query_as` with `FromRow` rows (no `query!` macros: a fresh
//!   clone builds with no database); the API tests cover every query.

mod accounts;
pub mod audit;
mod backup;
mod fits;
mod idempotency;
pub mod json;
mod patients;
mod profiles;
mod recordings;
mod sessions;

use std::path::{Path, PathBuf};
use std::str::FromStr;
use std::time::Duration;

use sqlx::sqlite::{
    SqliteConnectOptions, SqliteJournalMode, SqlitePool, SqlitePoolOptions, SqliteSynchronous,
};
use sqlx::{Sqlite, Transaction};

use crate::clock::SharedClock;

pub use accounts::{
    ClinicRow, Credentials, NewToken, NewWebSession, SessionLimits, TokenRow, UserRow, WebSession,
};
pub use audit::{Action, AuditAction, AuditFilter, AuditRow, Caller, Entry, Outcome};
pub use backup::{Backup, BackupError, backup_into};
pub use fits::{Fit, FitContext, FitMeta, NewFit};
pub use idempotency::{Claim, KEEP_SECONDS, StoredAnswer};
pub use patients::{Patient, PatientData};
pub use profiles::ProfileRow;
pub use recordings::{NewRecording, Recording, RecordingFile, RecordingMeta, Upload};
pub use sessions::{Session, SessionData};

/// The migrations in `migrations/`, compiled into the binary.
pub static MIGRATOR: sqlx::migrate::Migrator = sqlx::migrate!("../migrations");

// Clinic ids belong to `access` (every layer names clinics; the store scopes by them).
pub use crate::access::{ClinicId, DEFAULT_CLINIC_ID};

/// STRICT tables arrived in SQLite 3.37.0.
const MIN_SQLITE: (u32, u32, u32) = (3, 37, 0);

/// How long a request waits for a connection (the writer is one connection; writes are
/// short, so a long wait means the server is overloaded).
const ACQUIRE_TIMEOUT: Duration = Duration::from_secs(30);

/// A row looked up by id: there, deleted (or under something deleted), or never there.
#[derive(Debug)]
pub enum Lookup<T> {
    Found(T),
    Gone,
    Missing,
}

/// The outcome of a change that names the version it expects (`If-Match`).
#[derive(Debug)]
pub enum Change<T> {
    Done(T),
    /// The row exists but its version is not the expected one.
    Stale,
    Gone,
    Missing,
}

impl<T> Lookup<T> {
    /// From an optional row and whether it (or what it is under) is deleted.
    fn from_row(row: Option<(T, bool)>) -> Lookup<T> {
        match row {
            None => Lookup::Missing,
            Some((_, true)) => Lookup::Gone,
            Some((row, false)) => Lookup::Found(row),
        }
    }
}

/// Whether a row is there (and not deleted), deleted, or was never there.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum RowState {
    Present,
    Gone,
    Missing,
}

/// After a conditional change matched no row: a row still present has another version.
impl<T> From<RowState> for Change<T> {
    fn from(s: RowState) -> Change<T> {
        match s {
            RowState::Present => Change::Stale,
            RowState::Gone => Change::Gone,
            RowState::Missing => Change::Missing,
        }
    }
}

/// Runs `sql` (one boolean column, "deleted or under something deleted", for the row `id`
/// of `clinic`) to tell a present row from a deleted or missing one.
async fn state(
    conn: &mut sqlx::SqliteConnection,
    sql: &'static str,
    clinic: &ClinicId,
    id: &str,
) -> Result<RowState, StoreError> {
    let row: Option<(bool,)> = sqlx::query_as(sql)
        .bind(id)
        .bind(&clinic.0)
        .fetch_optional(conn)
        .await?;
    Ok(match row {
        None => RowState::Missing,
        Some((true,)) => RowState::Gone,
        Some((false,)) => RowState::Present,
    })
}

#[derive(Debug, thiserror::Error)]
pub enum StoreError {
    /// A unique rule was broken: the field that must be unique.
    #[error("{field} is already in use")]
    Conflict { field: &'static str },
    #[error(transparent)]
    Database(#[from] sqlx::Error),
}

/// Why the store could not open: each message says what to do.
#[derive(Debug, thiserror::Error)]
pub enum OpenError {
    #[error("cannot open the database {path}: {source}")]
    Connect { path: PathBuf, source: sqlx::Error },
    #[error("cannot apply the migrations to {path}: {source}")]
    Migrate {
        path: PathBuf,
        source: sqlx::migrate::MigrateError,
    },
    #[error(
        "the database {path} refuses a required setting: {setting} is {found}, expected {expected}"
    )]
    Setting {
        path: PathBuf,
        setting: &'static str,
        found: String,
        expected: &'static str,
    },
    #[error("SQLite {found} is too old: exofit needs {}.{}.{} or newer (STRICT tables)", MIN_SQLITE.0, MIN_SQLITE.1, MIN_SQLITE.2)]
    SqliteTooOld { found: String },
    #[error("cannot check the database {path}: {source}")]
    Check { path: PathBuf, source: sqlx::Error },
}

/// The database: a read pool and the one writer.
#[derive(Debug, Clone)]
pub struct Store {
    reader: SqlitePool,
    writer: SqlitePool,
    sqlite_version: String,
    /// `None` always, except in the crash test's broken variant (see
    /// [`Store::acknowledging_before_commit_for_crash_test`]).
    late_commit: Option<Duration>,
    /// Where audit rows written on their own wait to be written in a batch; `None` in the
    /// writer of those batches itself.
    audit_queue: Option<audit::Queue>,
    /// The clock of the sign-in sessions' times (`crate::clock`).
    clock: SharedClock,
}

/// How late the broken variant commits: long enough that a SIGKILL under load nearly always
/// lands between an answer and its commit.
const LATE_COMMIT: Duration = Duration::from_millis(200);

/// A write transaction on the one writer connection ([`Store::write`]): the connection through
/// `Deref`, [`WriteTx::commit`] to commit, rolled back when dropped.
struct WriteTx {
    tx: Transaction<'static, Sqlite>,
    late_commit: Option<Duration>,
}

impl WriteTx {
    /// Commits; the caller answers only after this returns. In the crash test's broken
    /// variant it returns at once and commits [`LATE_COMMIT`] later.
    async fn commit(self) -> Result<(), sqlx::Error> {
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
    type Target = sqlx::SqliteConnection;
    fn deref(&self) -> &sqlx::SqliteConnection {
        &self.tx
    }
}

impl std::ops::DerefMut for WriteTx {
    fn deref_mut(&mut self) -> &mut sqlx::SqliteConnection {
        &mut self.tx
    }
}

/// The page size of a new database file: 16 KiB instead of SQLite's 4 KiB, because most of
/// the bytes stored are recordings of several MB (an overflow chain of a quarter as many
/// pages); measured, a 21 MB upload stores about 10 % faster. A file made before keeps its own.
const PAGE_SIZE: u32 = 16384;

impl Store {
    /// Opens (creating if needed) and migrates the database file, then checks its settings.
    pub async fn open(path: &Path) -> Result<Store, OpenError> {
        let connect_error = |source| OpenError::Connect {
            path: path.to_path_buf(),
            source,
        };
        let options = SqliteConnectOptions::from_str("sqlite:")
            .map_err(connect_error)?
            .filename(path)
            .page_size(PAGE_SIZE)
            .journal_mode(SqliteJournalMode::Wal)
            .synchronous(SqliteSynchronous::Full)
            .foreign_keys(true)
            .busy_timeout(Duration::from_secs(10));
        let writer = SqlitePoolOptions::new()
            .max_connections(1)
            .acquire_timeout(ACQUIRE_TIMEOUT)
            .connect_with(options.clone().create_if_missing(true))
            .await
            .map_err(connect_error)?;
        MIGRATOR
            .run(&writer)
            .await
            .map_err(|source| OpenError::Migrate {
                path: path.to_path_buf(),
                source,
            })?;
        idempotency::forget_interrupted(&mut *writer.acquire().await.map_err(connect_error)?)
            .await
            .map_err(connect_error)?;
        // Four readers per core: every authenticated request now reads twice (its token, then
        // its data), and each sqlx query hands off to its connection's own thread, so with one
        // reader per core the pool, not the CPU, was the limit. Measured with `tests/load/run`
        // on 2 cores (patient GET, 50 connections): 2 readers 3,608 req/s, 4: 5,067, 8: 5,405,
        // 16: 5,142.
        let readers = 4 * std::thread::available_parallelism().map_or(2, |n| n.get()) as u32;
        let reader = SqlitePoolOptions::new()
            .max_connections(readers.max(2))
            .acquire_timeout(ACQUIRE_TIMEOUT)
            .connect_with(options.read_only(true))
            .await
            .map_err(connect_error)?;
        let sqlite_version = check_settings(path, &writer).await?;
        check_settings(path, &reader).await?;
        let mut store = Store {
            reader,
            writer,
            sqlite_version,
            late_commit: None,
            audit_queue: None,
            clock: crate::clock::system(),
        };
        store.audit_queue = Some(audit::Queue::start(store.clone()));
        Ok(store)
    }

    /// TEST ONLY, deliberately broken: this store answers every write before committing it
    /// (the commit follows [`LATE_COMMIT`] later), so a crash loses writes it acknowledged.
    /// It exists for the crash test's self-check (`tests/crash/`), which must detect those
    /// losses. A library call only: no flag, variable or setting of `exofit serve` reaches it.
    #[doc(hidden)]
    pub fn acknowledging_before_commit_for_crash_test(mut self) -> Store {
        self.late_commit = Some(LATE_COMMIT);
        let mut batches = self.clone();
        batches.audit_queue = None;
        self.audit_queue = Some(audit::Queue::start(batches));
        self
    }

    /// This store reading the sign-in sessions' times from `clock` (tests move it by hand).
    pub fn with_clock(mut self, clock: SharedClock) -> Store {
        self.clock = clock;
        self
    }

    /// Now by the store's clock, in seconds since 1970 (bound as `?, 'unixepoch'` in SQL).
    fn now(&self) -> f64 {
        crate::clock::unix_seconds(self.clock.now())
    }

    /// The SQLite library's version, as `sqlite_version()` reports it.
    pub fn sqlite_version(&self) -> &str {
        &self.sqlite_version
    }

    /// Ready to serve: the database answers and every embedded migration is applied.
    pub async fn ready(&self) -> Result<(), String> {
        let applied: Vec<(i64,)> =
            sqlx::query_as("SELECT version FROM _sqlx_migrations WHERE success = 1")
                .fetch_all(&self.reader)
                .await
                .map_err(|e| format!("the database does not answer: {e}"))?;
        let missing: Vec<String> = MIGRATOR
            .iter()
            .filter(|m| !m.migration_type.is_down_migration())
            .filter(|m| !applied.iter().any(|(v,)| *v == m.version))
            .map(|m| format!("{} {}", m.version, m.description))
            .collect();
        if missing.is_empty() {
            Ok(())
        } else {
            Err(format!("migrations not applied: {}", missing.join(", ")))
        }
    }

    /// Closes both pools, waiting for connections in use; SQLite checkpoints the WAL when the
    /// last connection closes.
    pub async fn close(&self) {
        self.reader.close().await;
        self.writer.close().await;
    }

    fn reader(&self) -> &SqlitePool {
        &self.reader
    }

    /// Runs a soft delete (`delete_sql`: `?1` id, `?2` clinic, `?3` the expected version or
    /// NULL) and, when it matched no row, tells why with `state_sql` (see [`state`]).
    /// A deletion done writes its audit row (`action` on `id`) in the same transaction.
    #[allow(clippy::too_many_arguments)]
    async fn soft_delete(
        &self,
        delete_sql: &'static str,
        state_sql: &'static str,
        clinic: &ClinicId,
        id: &str,
        version: Option<i64>,
        caller: &Caller,
        action: audit::AuditAction,
    ) -> Result<Change<()>, StoreError> {
        let mut tx = self.write().await?;
        let done = sqlx::query(delete_sql)
            .bind(id)
            .bind(&clinic.0)
            .bind(version)
            .execute(&mut *tx)
            .await?
            .rows_affected()
            == 1;
        let change = if done {
            audit::append(&mut tx, &caller.change(clinic, action, id)).await?;
            Change::Done(())
        } else {
            state(&mut tx, state_sql, clinic, id).await?.into()
        };
        tx.commit().await?;
        Ok(change)
    }

    /// Looks one row up with `sql` (`?1` the id, `?2` the clinic), whose row `split`s into
    /// the value and whether it (or what it is under) is deleted.
    async fn lookup<R, T>(
        &self,
        sql: &'static str,
        clinic: &ClinicId,
        id: &str,
        split: fn(R) -> (T, bool),
    ) -> Result<Lookup<T>, StoreError>
    where
        R: for<'r> sqlx::FromRow<'r, sqlx::sqlite::SqliteRow> + Send + Unpin,
    {
        let row = sqlx::query_as::<_, R>(sql)
            .bind(id)
            .bind(&clinic.0)
            .fetch_optional(self.reader())
            .await?;
        Ok(Lookup::from_row(row.map(split)))
    }

    /// A page of the rows `sql` lists under a parent (`?1` the clinic, `?2` the parent's id,
    /// `?3` the cursor's position or NULL, `?4` the page's size plus one), oldest first.
    async fn children<T>(
        &self,
        sql: &'static str,
        clinic: &ClinicId,
        parent: &str,
        limit: u32,
        after: Option<&Cursor>,
        seq: fn(&T) -> i64,
    ) -> Result<Page<T>, StoreError>
    where
        T: for<'r> sqlx::FromRow<'r, sqlx::sqlite::SqliteRow> + Send + Unpin,
    {
        let rows = sqlx::query_as::<_, T>(sql)
            .bind(&clinic.0)
            .bind(parent)
            .bind(after.map(|c| c.seq))
            .bind(i64::from(limit) + 1)
            .fetch_all(self.reader())
            .await?;
        Ok(page(rows, limit, |r| Cursor { seq: seq(r) }))
    }

    /// A write transaction on the one writer connection, taken with `BEGIN IMMEDIATE`.
    async fn write(&self) -> Result<WriteTx, sqlx::Error> {
        Ok(WriteTx {
            tx: self.writer.begin_with("BEGIN IMMEDIATE").await?,
            late_commit: self.late_commit,
        })
    }
}

/// After a conditional update in `tx` of the row `id`: the row it returned gets its audit row
/// (`action` on `id`); none, and `state_sql` tells why (see [`state`]).
async fn changed<T>(
    tx: &mut WriteTx,
    updated: Option<T>,
    state_sql: &'static str,
    clinic: &ClinicId,
    id: &str,
    caller: &Caller,
    action: audit::AuditAction,
) -> Result<Change<T>, StoreError> {
    match updated {
        Some(row) => {
            audit::append(tx, &caller.change(clinic, action, id)).await?;
            Ok(Change::Done(row))
        }
        None => Ok(state(tx, state_sql, clinic, id).await?.into()),
    }
}

/// Checks one connection of `pool`; returns the SQLite version.
async fn check_settings(path: &Path, pool: &SqlitePool) -> Result<String, OpenError> {
    let check_error = |source| OpenError::Check {
        path: path.to_path_buf(),
        source,
    };
    let mut conn = pool.acquire().await.map_err(check_error)?;
    let (journal,): (String,) = sqlx::query_as("PRAGMA journal_mode")
        .fetch_one(&mut *conn)
        .await
        .map_err(check_error)?;
    let (synchronous,): (i64,) = sqlx::query_as("PRAGMA synchronous")
        .fetch_one(&mut *conn)
        .await
        .map_err(check_error)?;
    let (foreign_keys,): (i64,) = sqlx::query_as("PRAGMA foreign_keys")
        .fetch_one(&mut *conn)
        .await
        .map_err(check_error)?;
    let (version,): (String,) = sqlx::query_as("SELECT sqlite_version()")
        .fetch_one(&mut *conn)
        .await
        .map_err(check_error)?;
    let setting = |setting, found: String, expected| OpenError::Setting {
        path: path.to_path_buf(),
        setting,
        found,
        expected,
    };
    if !journal.eq_ignore_ascii_case("wal") {
        return Err(setting("journal_mode", journal, "wal"));
    }
    // 2 is FULL.
    if synchronous != 2 {
        return Err(setting("synchronous", synchronous.to_string(), "2 (FULL)"));
    }
    if foreign_keys != 1 {
        return Err(setting("foreign_keys", foreign_keys.to_string(), "1 (on)"));
    }
    if parse_version(&version).is_none_or(|v| v < MIN_SQLITE) {
        return Err(OpenError::SqliteTooOld { found: version });
    }
    Ok(version)
}

fn parse_version(text: &str) -> Option<(u32, u32, u32)> {
    let mut parts = text.split('.').map(|p| p.parse::<u32>().ok());
    Some((
        parts.next()??,
        parts.next()??,
        parts.next().flatten().unwrap_or(0),
    ))
}

/// A unique-index violation becomes [`StoreError::Conflict`] naming `field`.
fn unique_violation(error: sqlx::Error, field: &'static str) -> StoreError {
    match &error {
        sqlx::Error::Database(db) if db.is_unique_violation() => StoreError::Conflict { field },
        _ => StoreError::Database(error),
    }
}

/// A list position: the internal sequence of the last row returned (lists are oldest
/// first: SQLite's rowid grows with every insert, and rows are never removed). Opaque to
/// clients (hex text).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Cursor {
    pub seq: i64,
}

impl Cursor {
    pub fn encode(&self) -> String {
        self.seq
            .to_string()
            .bytes()
            .map(|b| format!("{b:02x}"))
            .collect()
    }

    /// `None` for anything [`Cursor::encode`] did not write.
    pub fn decode(text: &str) -> Option<Cursor> {
        if !text.len().is_multiple_of(2) || text.len() > 64 {
            return None;
        }
        let bytes: Option<Vec<u8>> = (0..text.len())
            .step_by(2)
            .map(|i| u8::from_str_radix(text.get(i..i + 2)?, 16).ok())
            .collect();
        let digits = String::from_utf8(bytes?).ok()?;
        if !digits.bytes().all(|b| b.is_ascii_digit()) {
            return None;
        }
        Some(Cursor {
            seq: digits.parse().ok()?,
        })
    }
}

/// A page of a list: the rows, and where the next page starts.
#[derive(Debug)]
pub struct Page<T> {
    pub items: Vec<T>,
    pub next: Option<Cursor>,
}

/// Cuts `rows` (fetched with `limit + 1`) to a page.
fn page<T>(mut rows: Vec<T>, limit: u32, key: impl Fn(&T) -> Cursor) -> Page<T> {
    let next = if rows.len() > limit as usize {
        rows.truncate(limit as usize);
        rows.last().map(key)
    } else {
        None
    };
    Page { items: rows, next }
}

/// `LIKE` pattern for "contains `q`", with `%`, `_` and `\` escaped.
fn contains_pattern(q: &str) -> String {
    let mut p = String::from("%");
    for c in q.chars() {
        if matches!(c, '%' | '_' | '\\') {
            p.push('\\');
        }
        p.push(c);
    }
    p.push('%');
    p
}

fn new_id() -> String {
    uuid::Uuid::new_v4().to_string()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn cursors_round_trip_and_garbage_is_refused() {
        let c = Cursor { seq: 1234 };
        assert_eq!(c.encode(), "31323334");
        assert_eq!(Cursor::decode(&c.encode()), Some(c));
        assert_eq!(Cursor::decode("zz"), None);
        assert_eq!(Cursor::decode("abc"), None);
        assert_eq!(Cursor::decode("2d31"), None); // "-1"
        assert_eq!(Cursor::decode("6162"), None); // "ab"
    }

    #[test]
    fn like_patterns_escape_wildcards() {
        assert_eq!(contains_pattern("a%b_c\\"), "%a\\%b\\_c\\\\%");
    }

    #[test]
    fn versions_parse() {
        assert_eq!(parse_version("3.54.1"), Some((3, 54, 1)));
        assert_eq!(parse_version("3.37"), Some((3, 37, 0)));
        assert_eq!(parse_version("x"), None);
    }
}
