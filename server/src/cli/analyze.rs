//! `exofit analyze`: not built yet (its issue is open).

use super::CliError;

#[derive(Debug, clap::Args)]
pub struct Args {}

pub fn run(_args: Args) -> Result<(), CliError> {
    Err(CliError("`exofit analyze` is not built yet".into()))
}
