//! # Fuzzing: every importer and every JSON body, arbitrary and mutated input
//!
//! Engines. The test command (`cargo test --workspace`, stable toolchain) runs this binary:
//! proptest with fixed seeds, a short reproducible run of every property. proptest runs in
//! process with the rest of the suite, drives the async router and asserts on its answers,
//! and shrinks what it finds; the structure it is given (the real files, the bodies' own field
//! names) reaches deeper than random bytes. Coverage-guided fuzzing runs beside it, outside the
//! test command: `tests/fuzz/afl/run SECONDS` (cargo-afl, AFL++, on the stable toolchain) fuzzes
//! the importers and the kinematics request types from the real recordings. cargo-fuzz was set
//! aside: it needs a nightly compiler (`-Zsanitizer`), which the test command does not use.
//!
//! - `importers`: the real recordings of `tests/fixtures/recordings/` (real, layouts,
//!   winter2009) with random mutations (bytes flipped, the file cut, two files spliced, lines
//!   doubled or dropped, huge numbers, NaN and infinity written out, other delimiters, invalid
//!   UTF-8), imported with every format and then analysed: Ok, or an error with a message.
//!   (`kinematics/tests/c3d_fuzz.rs` and `text_fuzz.rs` change one field of generated files;
//!   this starts from the real ones and changes several things at once.)
//! - `kinematics_bodies`: the request types the service reads from JSON (`DeviceProfile`,
//!   `RecordingFitRequest`, `FitOptions`, `BodyMeasurements`, `Geometry`) from arbitrary JSON:
//!   refused, or a value whose checks do not panic and that writes back as it was read.
//! - `api_bodies`: every create and patch body of the service (patients, sessions, profiles,
//!   fits, simulate) through the real router in process (no socket, like `demo.rs`): never a
//!   5xx, every error problem+json, every 2xx read back unchanged, no non-finite number stored.
//!
//! This binary's allocator refuses to hold more than 2 GiB at once, so an allocation sized by
//! a hostile count aborts the run instead of passing unnoticed.
//!
//! Case counts: each property's default keeps the whole binary under a minute on two cores;
//! `EXOFIT_FUZZ_CASES=N` runs N cases per property, and `EXOFIT_FUZZ_SEED=S` another seed,
//! for long runs (`EXOFIT_FUZZ_CASES=20000 EXOFIT_FUZZ_SEED=7 cargo test -p exofit --test fuzz`).
//! A failure found is kept as a named regression test beside the property that found it
//! (an input too large to write inline as a file in `tests/fuzz/regressions/`); the runs so
//! far (90,000 cases at `EXOFIT_FUZZ_CASES=10000`, and AFL++) found none in the importers or
//! the handlers.

mod api_bodies;
mod importers;
mod json;
mod kinematics_bodies;

use std::alloc::System;
use std::path::PathBuf;

use proptest::test_runner::{Config, RngSeed};

#[global_allocator]
static ALLOCATOR: cap::Cap<System> = cap::Cap::new(System, 2 << 30);

/// A property's configuration: `default_cases` cases (or `EXOFIT_FUZZ_CASES`), a fixed seed
/// (or `EXOFIT_FUZZ_SEED`), and no failure files: what fails is kept as a named test.
pub fn config(default_cases: u32) -> Config {
    let cases = std::env::var("EXOFIT_FUZZ_CASES")
        .ok()
        .and_then(|v| v.parse().ok())
        .unwrap_or(default_cases);
    let seed = std::env::var("EXOFIT_FUZZ_SEED")
        .ok()
        .and_then(|v| v.parse().ok())
        .unwrap_or(9);
    Config {
        cases,
        rng_seed: RngSeed::Fixed(seed),
        failure_persistence: None,
        max_shrink_iters: 2000,
        ..Config::default()
    }
}

/// The repository's root.
pub fn repository() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .parent()
        .unwrap()
        .to_path_buf()
}
