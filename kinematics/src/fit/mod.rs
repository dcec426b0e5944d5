//! Device fitting (issue 4).
