//! Crash safety and backups, against the real `exofit serve` process.
//!
//! - `server`: starts a server process on a database file (the binary, or the deliberately
//!   broken variant that answers before it commits), kills it with SIGKILL, stops it;
//! - `workload`: client tasks that create patients and sessions, upload recordings and fit
//!   them, recording every write the server acknowledged (a 2xx answer read in full);
//! - `verify`: after a restart, every acknowledged write read back unchanged, nothing
//!   half-written visible, the lists matching the file; `PRAGMA integrity_check` after a kill;
//! - `crash`: the crash test (SIGKILL at seeded random moments) and its self-check;
//! - `backup`: `exofit backup` while the server writes, restored and read back;
//! - `broken_server`: the process the self-check kills (this test binary, run again).

mod backup;
mod broken_server;
mod crash;
mod server;
mod verify;
mod workload;
