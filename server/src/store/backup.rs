//! Backups: a consistent copy of a live database file (`exofit backup`), made with
//! `VACUUM INTO` on a read-only connection, then checked.
//!
//! `VACUUM INTO` reads one snapshot (a read transaction), so the copy holds exactly the
//! writes committed before it began, none half done, while the server keeps writing (in WAL
//! mode readers and the writer do not block each other). The copy is then opened on its own
//! and must answer `PRAGMA integrity_check` with `ok` and hold the same applied migrations as
//! the source; a copy that fails is removed, so nobody restores it.

use std::path::{Path, PathBuf};
use std::str::FromStr;

use sqlx::sqlite::{SqliteConnectOptions, SqliteConnection};
use sqlx::{ConnectOptions, Connection};

/// What a backup wrote.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Backup {
    pub path: PathBuf,
    pub size_bytes: u64,
    /// Rows in the copy, soft-deleted ones included.
    pub patients: i64,
    pub sessions: i64,
    pub recordings: i64,
    pub fits: i64,
    /// Migrations applied (the same in the source and the copy).
    pub migrations: usize,
}

/// Why no backup was written: each message names the file and what to do.
#[derive(Debug, thiserror::Error)]
pub enum BackupError {
    #[error("the database {0} does not exist (give the file `exofit serve --db` uses)")]
    SourceMissing(PathBuf),
    #[error("{0} already exists: a backup never overwrites a file; choose a new name")]
    OutExists(PathBuf),
    #[error("the directory {0} for the backup does not exist")]
    OutDirMissing(PathBuf),
    #[error("cannot read the database {path}: {source}")]
    Source { path: PathBuf, source: sqlx::Error },
    #[error("cannot write the backup {path}: {source}")]
    Write { path: PathBuf, source: sqlx::Error },
    #[error("the backup {path} failed its check ({problem}) and was removed")]
    Check { path: PathBuf, problem: String },
}

/// Copies the database `db` (live or not) to the new file `out` and checks the copy.
pub async fn backup_into(db: &Path, out: &Path) -> Result<Backup, BackupError> {
    if !db.is_file() {
        return Err(BackupError::SourceMissing(db.to_path_buf()));
    }
    if out.exists() {
        return Err(BackupError::OutExists(out.to_path_buf()));
    }
    let dir = match out.parent() {
        Some(d) if !d.as_os_str().is_empty() => d,
        _ => Path::new("."),
    };
    if !dir.is_dir() {
        return Err(BackupError::OutDirMissing(dir.to_path_buf()));
    }
    let source_error = |source| BackupError::Source {
        path: db.to_path_buf(),
        source,
    };
    let mut source = open_read_only(db).await.map_err(source_error)?;
    let source_migrations = migrations(&mut source).await.map_err(source_error)?;
    // SQLite itself refuses an INTO file that appeared meanwhile and is not empty.
    let written = sqlx::query("VACUUM INTO ?")
        .bind(out.to_string_lossy().into_owned())
        .execute(&mut source)
        .await;
    let _ = source.close().await;
    written.map_err(|source| BackupError::Write {
        path: out.to_path_buf(),
        source,
    })?;
    match check(out, &source_migrations).await {
        Ok(backup) => Ok(backup),
        Err(problem) => {
            let _ = std::fs::remove_file(out);
            Err(BackupError::Check {
                path: out.to_path_buf(),
                problem,
            })
        }
    }
}

/// Opens the copy on its own: integrity, the same migrations as the source, the counts.
async fn check(out: &Path, source_migrations: &[(i64, Vec<u8>)]) -> Result<Backup, String> {
    let mut copy = open_read_only(out).await.map_err(|e| e.to_string())?;
    let checked = async {
        let (integrity,): (String,) = sqlx::query_as("PRAGMA integrity_check")
            .fetch_one(&mut copy)
            .await?;
        let copied_migrations = migrations(&mut copy).await?;
        let counts: (i64, i64, i64, i64) = sqlx::query_as(
            "SELECT (SELECT count(*) FROM patients), (SELECT count(*) FROM sessions), \
             (SELECT count(*) FROM recordings), (SELECT count(*) FROM fits)",
        )
        .fetch_one(&mut copy)
        .await?;
        Ok::<_, sqlx::Error>((integrity, copied_migrations, counts))
    }
    .await;
    let _ = copy.close().await;
    let (integrity, copied_migrations, (patients, sessions, recordings, fits)) =
        checked.map_err(|e| e.to_string())?;
    if integrity != "ok" {
        return Err(format!("integrity_check answered {integrity:?}"));
    }
    if copied_migrations != source_migrations {
        return Err("its migrations differ from the database's".to_string());
    }
    let size_bytes = std::fs::metadata(out).map_err(|e| e.to_string())?.len();
    Ok(Backup {
        path: out.to_path_buf(),
        size_bytes,
        patients,
        sessions,
        recordings,
        fits,
        migrations: copied_migrations.len(),
    })
}

/// The applied migrations: version and checksum.
async fn migrations(conn: &mut SqliteConnection) -> Result<Vec<(i64, Vec<u8>)>, sqlx::Error> {
    sqlx::query_as(
        "SELECT version, checksum FROM _sqlx_migrations WHERE success = 1 ORDER BY version",
    )
    .fetch_all(conn)
    .await
}

async fn open_read_only(path: &Path) -> Result<SqliteConnection, sqlx::Error> {
    SqliteConnectOptions::from_str("sqlite:")?
        .filename(path)
        .read_only(true)
        .connect()
        .await
}
