//! `exofit backup`: tested in a later commit.
