//! What the handlers share: ETags and `If-Match`, the answers for a created, read or listed
//! resource, the problems for a lookup, a conditional change or a use case that failed, the
//! versions `If-Match` accepts ([`expected`]), and the conditional DELETE of the resources
//! whose use cases are not yet the service's ([`delete`]).

use axum::Json;
use axum::http::{HeaderMap, HeaderValue, StatusCode, header};
use axum::response::{IntoResponse, Response};
use serde::Serialize;

use super::problem::Problem;
use crate::service::versioned::{Expected, Refusal};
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

/// The versions `If-Match` accepts (RFC 9110, strong comparison), for the service: absent
/// or `*`, any; else the versions its entity tags name (a tag that is no ETag of ours names
/// none, so that a list of only such tags is 412).
pub fn expected(headers: &HeaderMap) -> Expected {
    let mut values = headers.get_all(header::IF_MATCH).iter().peekable();
    if values.peek().is_none() {
        return Expected::Any;
    }
    let tags: Vec<&str> = values
        .filter_map(|v| v.to_str().ok())
        .flat_map(|v| v.split(','))
        .map(str::trim)
        .collect();
    if tags.contains(&"*") {
        return Expected::Any;
    }
    Expected::OneOf(
        tags.iter()
            .filter_map(|tag| tag.strip_prefix('"')?.strip_suffix('"'))
            .filter_map(|digits| {
                digits
                    .parse::<i64>()
                    .ok()
                    .filter(|v| v.to_string() == digits)
            })
            .collect(),
    )
}

/// A refusal of the service: 404, 410 or 412 for the resource, the change's own problem, or
/// the store's.
impl<E> From<Refusal<E>> for Problem
where
    Problem: From<E>,
{
    fn from(refusal: Refusal<E>) -> Problem {
        match refusal {
            Refusal::Missing(what) => Problem::not_found(what),
            Refusal::Gone(what) => Problem::gone(what),
            Refusal::Stale => Problem::stale(),
            Refusal::Invalid(e) => e.into(),
            Refusal::Internal(message) => Problem::internal(message),
            Refusal::Store(e) => e.into(),
        }
    }
}

impl From<std::convert::Infallible> for Problem {
    fn from(never: std::convert::Infallible) -> Problem {
        match never {}
    }
}

/// 204, for a resource deleted.
pub fn deleted() -> Response {
    StatusCode::NO_CONTENT.into_response()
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
