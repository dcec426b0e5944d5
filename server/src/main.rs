//! The `exofit` binary: the command line now, the HTTP service later.

use std::process::ExitCode;

mod cli;

fn main() -> ExitCode {
    cli::run()
}
