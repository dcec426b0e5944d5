//! # exofit: the binary
//!
//! Today the command line; the HTTP service, its SQLite storage and the page join it in later
//! stages. Everything computed here comes from the pure `kinematics` crate; this crate reads
//! files, parses arguments and prints.
//!
//! - `cli`: one module per subcommand (`simulate`, `analyze`, `fit`), the recording options
//!   `analyze` and `fit` share (`cli::recording_args`), and the exit-status policy (0, or 2
//!   with a one-line message for input the model rejects).

use std::process::ExitCode;

mod cli;

fn main() -> ExitCode {
    cli::run()
}
