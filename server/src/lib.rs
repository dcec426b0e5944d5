//! # exofit: the service's library
//!
//! The binary (`main.rs`, the command line in `cli/`) and the API tests (`tests/api/`) share
//! what is here:
//! - [`access`]: roles, principals and actors (who a request acts as);
//! - [`accounts`]: password hashes and policy, random secrets (no HTTP, no SQL);
//! - [`audit`]: the operations as the audit trail names them, and the access each needs;
//! - [`clock`]: the clock the service reads, replaced by a hand-moved one in tests;
//! - [`serve`]: `exofit serve`: configuration, logs, the database, the signals;
//! - [`listen`]: the connection loop: header-read timeout, connection cap, graceful shutdown;
//! - [`http`]: the router (routes, errors as problem+json, middleware), built without
//!   binding so tests can run it;
//! - [`service`]: the use cases (upload a recording, fit one) the handlers, the command line
//!   and the demo call, and the one executor for CPU work;
//! - [`store`]: SQLite storage (the only place with SQL), migrations from `migrations/`;
//! - [`recording_query`]: `COLUMN=CHANNEL` and heel-strike times as text, parsed alike for
//!   `--map`/`--events` and the upload's `map=`/`events=`;
//! - [`demo`]: the example data of `exofit serve --demo`, added through the API.
//!
//! Everything computed comes from the pure `kinematics` crate.

pub mod access;
pub mod accounts;
pub mod audit;
pub mod clock;
pub mod demo;
pub mod http;
pub mod listen;
pub mod recording_query;
pub mod serve;
pub mod service;
pub mod store;
