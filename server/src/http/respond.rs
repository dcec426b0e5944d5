//! What the handlers share: ETags and `If-Match`, the answers for a created, read or listed
//! resource, and the problems for a lookup or a conditional change that failed.

use axum::Json;
use axum::http::{HeaderMap, HeaderValue, StatusCode, header};
use axum::response::{IntoResponse, Response};
use serde::Serialize;
use serde_json::json;

use super::problem::Problem;
use crate::store::{Change, Lookup, Page};

/// The prefix of every resource path.
pub const API: &str = "/api/v1";

/// A resource's strong ETag: its version.
pub fn etag(version: i64) -> HeaderValue {
    HeaderValue::from_str(&format!("\"{version}\"")).expect("digits and quotes are a header value")
}

/// Checks `If-Match` (RFC 9110, strong comparison) against the current version: absent or
/// `*` or naming it passes, anything else is 412.
pub fn check_if_match(headers: &HeaderMap, version: i64) -> Result<(), Problem> {
    let current = format!("\"{version}\"");
    let mut values = headers.get_all(header::IF_MATCH).iter().peekable();
    if values.peek().is_none() {
        return Ok(());
    }
    let matches = values
        .filter_map(|v| v.to_str().ok())
        .flat_map(|v| v.split(','))
        .map(str::trim)
        .any(|tag| tag == "*" || tag == current);
    if matches {
        Ok(())
    } else {
        Err(Problem::stale())
    }
}

/// 200 with the resource and its ETag.
pub fn entity(version: i64, body: impl Serialize) -> Response {
    ([(header::ETAG, etag(version))], Json(body)).into_response()
}

/// 201 with the resource, its `Location` and its ETag.
pub fn created(location: &str, version: i64, body: impl Serialize) -> Response {
    let location = HeaderValue::from_str(location).expect("ids are header-safe");
    (
        StatusCode::CREATED,
        [(header::LOCATION, location), (header::ETAG, etag(version))],
        Json(body),
    )
        .into_response()
}

/// 200 with `{"items": [...], "next_cursor": ...}`.
pub fn list<T, U: Serialize>(page: Page<T>, view: impl Fn(&T) -> U) -> Response {
    let items: Vec<U> = page.items.iter().map(view).collect();
    Json(json!({
        "items": items,
        "next_cursor": page.next.map(|c| c.encode()),
    }))
    .into_response()
}

/// The row, or 404 / 410 naming `what`.
pub fn found<T>(lookup: Lookup<T>, what: &str) -> Result<T, Problem> {
    match lookup {
        Lookup::Found(row) => Ok(row),
        Lookup::Gone => Err(Problem::gone(what)),
        Lookup::Missing => Err(Problem::not_found(what)),
    }
}

/// The changed row, or 412 / 410 / 404.
pub fn changed<T>(change: Change<T>, what: &str) -> Result<T, Problem> {
    match change {
        Change::Done(row) => Ok(row),
        Change::Stale => Err(Problem::stale()),
        Change::Gone => Err(Problem::gone(what)),
        Change::Missing => Err(Problem::not_found(what)),
    }
}
