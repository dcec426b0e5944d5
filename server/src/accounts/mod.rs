//! # Accounts: passwords and secrets, with no HTTP and no SQL
//!
//! - [`password`]: argon2id hashing and verification (blocking CPU work: callers on the async
//!   runtime run it with `tokio::task::spawn_blocking`);
//! - [`policy`]: what a new password must be (length, not a common password);
//! - [`names`]: what a user's, token's or clinic's name must be;
//! - [`secret`]: random secrets from the OS (API tokens, session cookies, CSRF tokens, setup
//!   links) and the SHA-256 by which the store finds them.
//!
//! The store (`store::accounts`) keeps what these make; the CLI (`cli::{user,token}`) and the
//! HTTP layer (`http::accounts`) call them.

pub mod names;
pub mod password;
pub mod policy;
pub mod secret;
