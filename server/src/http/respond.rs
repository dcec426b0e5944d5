//! What the handlers share: ETags and `If-Match`, the answers for a created, read or listed
//! resource, the problems for a lookup or a conditional change that failed, and the two
//! conditional changes every versioned resource makes the same way ([`patch`], [`delete`]).

use axum::Json;
use axum::http::{HeaderMap, HeaderValue, StatusCode, header};
use axum::response::{IntoResponse, Response};
use serde::Serialize;

use super::problem::Problem;
use crate::store::{Change, Lookup, StoreError};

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

/// Declares a list answer: `$name`, a page of `$item`s (`items`, `next_cursor`), the type a
/// list handler answers with and the document's schema of it.
macro_rules! page_type {
    ($(#[$doc:meta])* $name:ident $(<$lt:lifetime>)?, $item:ty) => {
        $(#[$doc])*
        #[derive(serde::Serialize, utoipa::ToSchema)]
        pub struct $name $(<$lt>)? {
            pub items: Vec<$item>,
            /// Pass as `cursor` for the next page; `null` on the last.
            pub next_cursor: Option<String>,
        }

        impl $(<$lt>)? $name $(<$lt>)? {
            /// The page of `items`, `next` the cursor after them.
            pub fn new(items: Vec<$item>, next: Option<crate::store::Cursor>) -> Self {
                $name {
                    items,
                    next_cursor: next.map(|c| c.encode()),
                }
            }
        }

        impl $(<$lt>)? axum::response::IntoResponse for $name $(<$lt>)? {
            fn into_response(self) -> axum::response::Response {
                axum::Json(self).into_response()
            }
        }
    };
}
pub(crate) use page_type;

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

/// How many times a PATCH without `If-Match` re-reads and retries when another change landed
/// between its read and its write.
const UNCONDITIONAL_ATTEMPTS: usize = 3;

/// A PATCH of the resource `what`: reads it, checks `If-Match` against its `version`, makes the
/// new data from it (`apply`), and writes that data only if the row is still at the version
/// read. With `If-Match` a write that lost the race is 412; without, the client asked for no
/// particular version, so the patch is applied again to the newer row (a few times). The
/// changed row.
///
/// `read` and `write` are plain closures returning futures (not async closures, whose futures
/// axum's handlers cannot prove `Send` today); they capture references to what they need.
pub async fn patch<T, D, R, W>(
    headers: &HeaderMap,
    what: &str,
    version: impl Fn(&T) -> i64,
    read: impl Fn() -> R,
    apply: impl Fn(T) -> Result<D, Problem>,
    write: impl Fn(i64, D) -> W,
) -> Result<T, Problem>
where
    R: Future<Output = Result<Lookup<T>, StoreError>>,
    W: Future<Output = Result<Change<T>, StoreError>>,
{
    let conditional = headers.contains_key(header::IF_MATCH);
    for _ in 0..UNCONDITIONAL_ATTEMPTS {
        let current = found(read().await?, what)?;
        let read_version = version(&current);
        check_if_match(headers, read_version)?;
        match write(read_version, apply(current)?).await? {
            Change::Stale if !conditional => continue,
            change => return changed(change, what),
        }
    }
    Err(Problem::stale())
}

/// A soft DELETE of the resource `what`: 404 or 410 unless it is there, 412 unless `If-Match`
/// (when given) names its `version`, then the delete of exactly that version (a change in
/// between is 412 too). 204.
pub async fn delete<T, F>(
    headers: &HeaderMap,
    what: &str,
    current: Lookup<T>,
    version: impl Fn(&T) -> i64,
    remove: impl FnOnce(i64) -> F,
) -> Result<Response, Problem>
where
    F: Future<Output = Result<Change<()>, StoreError>>,
{
    let current = version(&found(current, what)?);
    check_if_match(headers, current)?;
    changed(remove(current).await?, what)?;
    Ok(StatusCode::NO_CONTENT.into_response())
}
