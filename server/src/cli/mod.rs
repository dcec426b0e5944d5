//! Command-line front end: one module per subcommand, each turning its arguments into a call
//! to the `kinematics` crate and its result into JSON, CSV or a short summary.
//!
//! Exit status: 0 on success, 2 for any input the model rejects (with a one-line message on
//! stderr), as clap does for bad arguments.

use std::process::ExitCode;

use clap::{Parser, Subcommand};

mod analyze;
mod fit;
mod recording_args;
mod simulate;

#[derive(Debug, Parser)]
#[command(
    name = "exofit",
    version,
    about = "Fits a one-motor leg exoskeleton to a patient's gait"
)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Debug, Subcommand)]
enum Command {
    /// Sweep the linkage over a crank turn: joints, hip and knee curves, rates, margins.
    Simulate(simulate::Args),
    /// Import a gait recording and analyse its cycles.
    Analyze(analyze::Args),
    /// Fit the device to a patient's recorded gait.
    Fit(fit::Args),
}

/// A failure the user can act on: printed as one line, exit status 2.
#[derive(Debug)]
pub struct CliError(pub String);

impl<E: std::error::Error> From<E> for CliError {
    fn from(e: E) -> Self {
        CliError(e.to_string())
    }
}

pub fn run() -> ExitCode {
    let cli = Cli::parse();
    let result = match cli.command {
        Command::Simulate(args) => simulate::run(args),
        Command::Analyze(args) => analyze::run(args),
        Command::Fit(args) => fit::run(args),
    };
    match result {
        Ok(()) => ExitCode::SUCCESS,
        Err(CliError(message)) => {
            eprintln!("exofit: {message}");
            ExitCode::from(2)
        }
    }
}
