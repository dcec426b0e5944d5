//! # Reading a request: the extractors handlers take their input with
//!
//! - `body`: JSON object bodies, field by field (every bad field named, unknown ones refused);
//! - `query`: query strings (lists, searches, pages);
//! - `measurements`: body measurements, by the model's rules;
//! - `clinic`: the clinic a request acts for, and the audit caller (who, from where).

pub mod body;
pub mod clinic;
pub mod measurements;
pub mod query;
