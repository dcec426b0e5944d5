//! Opening the database: the two pools on one file (the readers and the one writer), the
//! embedded migrations, and the settings the store refuses to start without.

use std::path::{Path, PathBuf};
use std::str::FromStr;
use std::time::Duration;

use sqlx::sqlite::{
    SqliteConnectOptions, SqliteJournalMode, SqlitePool, SqlitePoolOptions, SqliteSynchronous,
};

use super::tx::LATE_COMMIT;
use super::{MIGRATOR, Store, audit, idempotency};
use crate::clock::SharedClock;

/// STRICT tables arrived in SQLite 3.37.0.
const MIN_SQLITE: (u32, u32, u32) = (3, 37, 0);

/// How long a request waits for a connection (the writer is one connection; writes are
/// short, so a long wait means the server is overloaded).
const ACQUIRE_TIMEOUT: Duration = Duration::from_secs(30);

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
    pub(super) fn now(&self) -> f64 {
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
}

/// Checks one connection of `pool`; returns the SQLite version.
async fn check_settings(path: &Path, pool: &SqlitePool) -> Result<String, OpenError> {
    let check_error = |source| OpenError::Check {
        path: path.to_path_buf(),
        source,
    };
    let mut conn = pool.acquire().await.map_err(check_error)?;
    let (journal, synchronous, foreign_keys, version): (String, i64, i64, String) = sqlx::query_as(
        "SELECT journal_mode, synchronous, foreign_keys, sqlite_version() \
             FROM pragma_journal_mode, pragma_synchronous, pragma_foreign_keys",
    )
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

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn versions_parse() {
        assert_eq!(parse_version("3.54.1"), Some((3, 54, 1)));
        assert_eq!(parse_version("3.37"), Some((3, 37, 0)));
        assert_eq!(parse_version("x"), None);
    }
}
