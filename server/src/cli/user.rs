//! `exofit user add --name NAME --role ROLE [--clinic ID]`, `exofit user password --name NAME`
//! and `exofit user list [--clinic ID]`.
//!
//! The password is never an argument (it would be in the shell's history and in `ps`): it is
//! read from standard input when that is not a terminal (its first line), else asked twice
//! at a prompt that does not echo. The password policy (`exofit::accounts::policy`) applies;
//! a refusal exits with status 2 and says why. User names are unique in the whole database
//! (any letter case), so `user password` needs no clinic.

use std::io::{BufRead, IsTerminal, Write};

use exofit::access::Role;
use exofit::accounts::{names, password, policy};
use exofit::store::StoreError;

use super::CliError;
use super::accounts_db::{DbArg, clinic, db_error, open, runtime};

#[derive(Debug, clap::Args)]
pub struct Args {
    #[command(subcommand)]
    command: Command,
}

#[derive(Debug, clap::Subcommand)]
enum Command {
    /// Add a user; the password comes from standard input or a prompt.
    Add {
        /// The user name they sign in with (unique in the database, any letter case).
        #[arg(long)]
        name: String,
        /// admin, clinician or viewer.
        #[arg(long)]
        role: Role,
        /// The clinic's id (`exofit clinic list`); may be left out when there is one.
        #[arg(long, value_name = "ID")]
        clinic: Option<String>,
        #[command(flatten)]
        db: DbArg,
    },
    /// Set a user's password (standard input or a prompt); ends all their sessions.
    Password {
        #[arg(long)]
        name: String,
        #[command(flatten)]
        db: DbArg,
    },
    /// List a clinic's users: id, name, role, clinic, created, disabled.
    List {
        #[arg(long, value_name = "ID")]
        clinic: Option<String>,
        #[command(flatten)]
        db: DbArg,
    },
}

/// The new password: standard input's first line, or typed twice at a prompt; checked.
fn read_new_password() -> Result<String, CliError> {
    let password = if std::io::stdin().is_terminal() {
        let first = rpassword::prompt_password("New password: ")?;
        let again = rpassword::prompt_password("The same again: ")?;
        if first != again {
            return Err(CliError::input(
                "the two passwords differ; nothing was changed",
            ));
        }
        first
    } else {
        let mut line = String::new();
        std::io::stdin().lock().read_line(&mut line)?;
        line.strip_suffix('\n')
            .map(|l| l.strip_suffix('\r').unwrap_or(l))
            .unwrap_or(&line)
            .to_string()
    };
    policy::check(&password).map_err(|refusal| CliError::input(refusal.to_string()))?;
    Ok(password)
}

fn valid_name(name: &str) -> Result<&str, CliError> {
    names::check(name, names::MAX_NAME_CHARS)
        .map_err(|_| CliError::input(names::rule("the user name", names::MAX_NAME_CHARS)))
}

pub fn run(args: Args) -> Result<(), CliError> {
    runtime()?.block_on(async {
        match args.command {
            Command::Add {
                name,
                role,
                clinic: given,
                db,
            } => {
                let name = valid_name(&name)?;
                let store = open(&db.db).await?;
                let clinic = clinic(&store, given.as_deref()).await?;
                if store.credentials(name).await.map_err(db_error)?.is_some() {
                    return Err(CliError::input(format!("the user name {name:?} is taken")));
                }
                let password = read_new_password()?;
                let hash = password::hash(&password);
                let id = match store.create_user(&clinic, name, role, &hash).await {
                    Err(StoreError::Conflict { .. }) => {
                        return Err(CliError::input(format!("the user name {name:?} is taken")));
                    }
                    other => other.map_err(db_error)?,
                };
                store.close().await;
                writeln!(std::io::stdout(), "{id}")?;
            }
            Command::Password { name, db } => {
                let store = open(&db.db).await?;
                let Some(user) = store.credentials(&name).await.map_err(db_error)? else {
                    return Err(CliError::input(format!("no user named {name:?}")));
                };
                let password = read_new_password()?;
                let hash = password::hash(&password);
                store
                    .set_password(&user.user.id, &hash, None)
                    .await
                    .map_err(db_error)?;
                store.close().await;
                writeln!(
                    std::io::stdout(),
                    "password of {} changed; their sessions have ended",
                    user.user.name
                )?;
            }
            Command::List { clinic: given, db } => {
                let store = open(&db.db).await?;
                let clinic = clinic(&store, given.as_deref()).await?;
                let users = store.users(&clinic).await.map_err(db_error)?;
                store.close().await;
                let mut out = std::io::stdout().lock();
                for u in users {
                    writeln!(
                        out,
                        "{}\t{}\t{}\t{}\t{}\t{}",
                        u.id,
                        u.name,
                        u.role,
                        u.clinic_id,
                        u.created_at,
                        if u.disabled { "disabled" } else { "active" }
                    )?;
                }
            }
        }
        Ok(())
    })
}
