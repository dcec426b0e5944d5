//! End-to-end tests of the `exofit` command line: each module runs the real binary.

mod accounts;
mod analyze;
mod dynamics;
mod fit;
mod simulate;
mod support;
