//! `exofit backup --db PATH OUT`: a consistent copy of the database, taken while the server
//! runs, checked, and summed up on standard output (the SQL is in `store::backup`).

use std::path::PathBuf;

use super::CliError;

#[derive(Debug, clap::Args)]
pub struct Args {
    /// The database file `exofit serve` uses.
    #[arg(
        long,
        env = "EXOFIT_DB",
        default_value = "exofit.db",
        value_name = "PATH"
    )]
    pub db: PathBuf,
    /// The new file to write (an existing file is never overwritten).
    #[arg(value_name = "OUT")]
    pub out: PathBuf,
}

pub fn run(args: Args) -> Result<(), CliError> {
    let runtime = tokio::runtime::Builder::new_current_thread()
        .enable_all()
        .build()
        .map_err(|e| CliError::input(format!("cannot start the runtime: {e}")))?;
    let backup = runtime
        .block_on(exofit::store::backup_into(&args.db, &args.out))
        .map_err(|e| CliError::input(e.to_string()))?;
    use std::io::Write;
    let mut out = std::io::stdout().lock();
    writeln!(
        out,
        "wrote {} ({} bytes): {} patients, {} sessions, {} recordings, {} fits \
         (deleted rows included); integrity ok, {} migrations as in {}",
        backup.path.display(),
        backup.size_bytes,
        backup.patients,
        backup.sessions,
        backup.recordings,
        backup.fits,
        backup.migrations,
        args.db.display(),
    )?;
    Ok(())
}
