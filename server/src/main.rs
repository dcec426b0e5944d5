//! # exofit: the binary
//!
//! The command line, and `exofit serve`, the HTTP service over SQLite (its code is in the
//! library, `lib.rs`: `serve`, `http`, `store`). Everything computed comes from the pure
//! `kinematics` crate; this crate reads files, parses arguments, stores and answers.
//!
//! - `cli`: one module per subcommand (`simulate`, `dynamics`, `analyze`, `fit`, `serve`,
//!   `backup`, `openapi`, `clinic`, `user`, `token`), the recording options `analyze` and
//!   `fit` share (`cli::recording_args`), the geometry options `simulate` and `dynamics` share
//!   (`cli::geometry_args`), the database the account subcommands open (`cli::accounts_db`),
//!   and the exit-status policy (0, or 2 with a one-line message for input the model rejects).

use std::process::ExitCode;

mod cli;

fn main() -> ExitCode {
    cli::run()
}
