//! What of a request may be written down, and which request id it goes by (issue 19, items
//! 1, 2 and 8).
//!
//! - [`written_down`]: the path, and the query's parameter names with every value replaced
//!   by [`REDACTED`]. A query carries patient data (`?q=Smith`, an upload's `filename=`) and,
//!   from a careless client, credentials (`?access_token=...`, which the gate refuses): none
//!   of it reaches a log line or an audit row, which are kept for years.
//! - [`client_request_id`]: a client's own `x-request-id` is kept only when it is 1 to
//!   [`MAX_REQUEST_ID`] characters of `[A-Za-z0-9._-]`; any other (an 8,000-character one, a
//!   second one) is dropped before the id layer runs, which then makes a UUID.

use axum::extract::Request;
use axum::http::{HeaderValue, Uri};
use axum::middleware::Next;
use axum::response::Response;

use crate::http::REQUEST_ID;

/// What stands for every query value written down.
pub const REDACTED: &str = "~";
/// The longest client request id kept.
pub const MAX_REQUEST_ID: usize = 64;

/// The path and the query's names, each value redacted: `/api/v1/patients?q=~&limit=~`.
pub fn written_down(uri: &Uri) -> String {
    let Some(query) = uri.query() else {
        return uri.path().to_string();
    };
    let names: Vec<String> = query
        .split('&')
        .filter(|pair| !pair.is_empty())
        .map(|pair| {
            let name = pair.split_once('=').map_or(pair, |(name, _)| name);
            format!("{name}={REDACTED}")
        })
        .collect();
    format!("{}?{}", uri.path(), names.join("&"))
}

/// Whether a client's request id is kept.
fn acceptable(id: &HeaderValue) -> bool {
    let id = id.as_bytes();
    (1..=MAX_REQUEST_ID).contains(&id.len())
        && id
            .iter()
            .all(|c| c.is_ascii_alphanumeric() || b"._-".contains(c))
}

/// The middleware, outside the id layer: drops a client's request id that is not acceptable
/// (or given twice), so that one is made instead.
pub async fn client_request_id(mut request: Request, next: Next) -> Response {
    let headers = request.headers_mut();
    let mut given = headers.get_all(REQUEST_ID).iter();
    let keep = matches!((given.next(), given.next()), (Some(id), None) if acceptable(id));
    if !keep {
        headers.remove(REQUEST_ID);
    }
    next.run(request).await
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn query_values_are_never_written_down() {
        let uri: Uri = "/api/v1/patients?q=Smith&limit=5&access_token=s3cr3t&flag"
            .parse()
            .unwrap();
        assert_eq!(
            written_down(&uri),
            "/api/v1/patients?q=~&limit=~&access_token=~&flag=~"
        );
        let plain: Uri = "/api/v1/patients".parse().unwrap();
        assert_eq!(written_down(&plain), "/api/v1/patients");
    }

    #[test]
    fn only_short_plain_request_ids_are_kept() {
        for ok in ["a", "req-1.2_3", &"x".repeat(64)] {
            assert!(acceptable(&HeaderValue::from_str(ok).unwrap()), "{ok}");
        }
        for bad in ["", "has space", "semi;colon", "é", &"x".repeat(65)] {
            let value = HeaderValue::from_bytes(bad.as_bytes()).unwrap();
            assert!(!acceptable(&value), "{bad}");
        }
    }
}
