//! # What every request passes through, whichever route it reaches
//!
//! - `auth`: the gate: credentials to an `Actor` (401, CSRF), the role each route needs (403);
//! - `audit`: one audit row per `/api/v1` request its handler did not record itself;
//! - `security_headers`: CSP, nosniff, framing, referrer, `no-store` on `/api/v1`;
//! - `idempotency`: `Idempotency-Key` on the POSTs that create;
//! - `sign_in_limit`: failed sign-ins per name and address (429);
//! - `request_line`: what of a request is logged and audited (query values redacted), and the
//!   client request ids kept.

pub mod audit;
pub mod auth;
pub mod idempotency;
pub mod request_line;
pub mod security_headers;
pub mod sign_in_limit;
