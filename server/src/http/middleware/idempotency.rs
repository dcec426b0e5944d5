//! `Idempotency-Key` on the POSTs that create (patients, sessions, recordings, fits,
//! profiles): [`guard`], a middleware on those routes, so a client can retry a create whose
//! answer it lost without creating twice.
//!
//! - A POST with the header has its body read (within the route's own limit, [`BodyLimit`])
//!   and hashed with its query string (SHA-256); the key is claimed for the clinic, the route
//!   and the caller in the store, then the handler runs. A key is its caller's own (a user or
//!   a token, issue 19): another clinician of the clinic sending the same key and body gets no
//!   one else's answer (the stored route is `POST /api/v1/patients as user:ID`, so the table's
//!   key and its migration stay as they were).
//! - A retry with the same key, route and request gets the first answer again (status, body,
//!   `Location`, `ETag`...), with `Idempotent-Replayed: true`, and nothing runs (its audit
//!   row says it was a replay, [`Replayed`]); the same key
//!   with another request answers 422 naming the header; while the first is still running,
//!   a retry answers 409 with `Retry-After: 1` (it does not wait: a client's retry loop already
//!   waits, and a held connection per retry would be a way to pile up work).
//! - Stored: 2xx and 4xx answers (a 4xx says the request itself is wrong: sent again it gets
//!   the same answer). Not stored: 5xx, including 503 when the fit queue is full or the time
//!   limit passed, so a retry runs again.
//! - The handler runs in a task of its own: a client that disconnects, or the time limit,
//!   does not stop a create half way between its commit and the storing of its answer.
//! - Keys are 1 to 255 printable ASCII characters (400 otherwise), kept 24 hours
//!   ([`crate::store::KEEP_SECONDS`]). Without the header nothing changes.

use axum::body::{Body, Bytes};
use axum::extract::{OriginalUri, Request, State};
use axum::http::{HeaderMap, HeaderName, HeaderValue, Method, StatusCode, header};
use axum::middleware::Next;
use axum::response::{IntoResponse, Response};
use sha2::{Digest, Sha256};

use crate::access::Actor;
use crate::http::problem::{FieldError, Kind, Problem};
use crate::store::{Claim, ClinicId, Store, StoredAnswer};

pub const HEADER: HeaderName = HeaderName::from_static("idempotency-key");

/// On a replayed answer, for the audit trail: nothing ran, the first answer was sent again.
#[derive(Debug, Clone, Copy)]
pub struct Replayed;
/// Set on a replayed answer.
pub const REPLAYED: HeaderName = HeaderName::from_static("idempotent-replayed");
pub const MAX_KEY_BYTES: usize = 255;
/// The largest answer stored (creates answer a resource: a few KiB; a recording's analysis
/// is the largest).
const MAX_STORED_ANSWER: usize = 16 * 1024 * 1024;

/// The body limit of the routes the guard is on (the same as their handlers').
#[derive(Debug, Clone, Copy)]
pub struct BodyLimit(pub usize);

/// The middleware: see the module comment. The store comes from the request's extensions
/// (`crate::http::app` puts it there), the clinic from the gate's actor.
pub async fn guard(
    State(BodyLimit(limit)): State<BodyLimit>,
    request: Request,
    next: Next,
) -> Response {
    match run(limit, request, next).await {
        Ok(response) => response,
        Err(problem) => problem.into_response(),
    }
}

async fn run(limit: usize, request: Request, next: Next) -> Result<Response, Problem> {
    if request.method() != Method::POST {
        return Ok(next.run(request).await);
    }
    let Some(key) = key(request.headers())? else {
        return Ok(next.run(request).await);
    };
    let store = request
        .extensions()
        .get::<Store>()
        .cloned()
        .ok_or_else(|| Problem::internal("the idempotency guard has no store"))?;
    let clinic = crate::http::extract::clinic::of_request(request.extensions())?;
    let caller = request
        .extensions()
        .get::<Actor>()
        .map(|actor| actor.principal.audit_name())
        .ok_or_else(|| Problem::internal("the idempotency guard has no actor"))?;
    // The whole path: inside `nest` the request's own URI has lost `/api/v1`.
    let path = request
        .extensions()
        .get::<OriginalUri>()
        .map_or_else(|| request.uri().path(), |uri| uri.path());
    let route = format!("POST {path} as {caller}");
    let (parts, body) = request.into_parts();
    let bytes = axum::body::to_bytes(body, limit)
        .await
        .map_err(body_error)?;
    let hash = request_hash(parts.uri.query(), &bytes);
    match store
        .claim_idempotency_key(&clinic, &route, &key, &hash)
        .await?
    {
        Claim::Answered(answer) => replay(answer),
        Claim::InProgress => Err(Problem::new(
            Kind::Conflict,
            "a request with this Idempotency-Key is still running: retry in a moment",
        )
        .with_header(header::RETRY_AFTER, HeaderValue::from_static("1"))),
        Claim::OtherRequest => {
            let mut p = Problem::validation(vec![FieldError::new(
                "Idempotency-Key",
                "reused",
                "this key was used for another request on this route: use a new key for a new \
                 request",
            )]);
            p.detail = format!("Idempotency-Key: {}", p.errors[0].message);
            Err(p)
        }
        Claim::Claimed => {
            let request = Request::from_parts(parts, Body::from(bytes));
            let (task_store, task_clinic, task_route, task_key) =
                (store.clone(), clinic.clone(), route.clone(), key.clone());
            let task = tokio::spawn(async move {
                let response = next.run(request).await;
                settle(&task_store, &task_clinic, &task_route, &task_key, response).await
            });
            match task.await {
                Ok(response) => Ok(response),
                Err(e) => {
                    release(&store, &clinic, &route, &key).await;
                    Err(Problem::internal(e))
                }
            }
        }
    }
}

/// The key, if the request has one; 400 for a malformed one.
fn key(headers: &HeaderMap) -> Result<Option<String>, Problem> {
    let mut values = headers.get_all(HEADER).iter();
    let Some(value) = values.next() else {
        return Ok(None);
    };
    let bad = |message: &str| {
        let mut p = Problem::new(Kind::BadRequest, format!("Idempotency-Key: {message}"));
        p.errors
            .push(FieldError::new("Idempotency-Key", "invalid", message));
        p
    };
    if values.next().is_some() {
        return Err(bad("send one key, not several"));
    }
    let bytes = value.as_bytes();
    if bytes.is_empty() || bytes.len() > MAX_KEY_BYTES {
        return Err(bad(&format!(
            "{} characters: a key has 1 to {MAX_KEY_BYTES}",
            bytes.len()
        )));
    }
    if !bytes.iter().all(|b| (0x20..=0x7e).contains(b)) || bytes.iter().all(|&b| b == b' ') {
        return Err(bad(
            "a key is printable ASCII characters (a UUID is a good key)",
        ));
    }
    Ok(Some(String::from_utf8_lossy(bytes).into_owned()))
}

/// SHA-256 of the query string and the body (the query's length first, so the two cannot be
/// confused).
fn request_hash(query: Option<&str>, body: &[u8]) -> [u8; 32] {
    let query = query.unwrap_or("");
    let mut hash = Sha256::new();
    hash.update((query.len() as u64).to_be_bytes());
    hash.update(query.as_bytes());
    hash.update(body);
    hash.finalize().into()
}

/// A body that could not be read: 413 past the limit, 400 otherwise (the client went away).
fn body_error(error: axum::Error) -> Problem {
    let mut source: Option<&(dyn std::error::Error + 'static)> = Some(&error);
    while let Some(e) = source {
        if e.is::<http_body_util::LengthLimitError>() {
            return Problem::new(
                Kind::PayloadTooLarge,
                "the body is larger than this route accepts",
            );
        }
        source = e.source();
    }
    Problem::new(
        Kind::BadRequest,
        format!("the body could not be read: {error}"),
    )
}

/// Stores the handler's answer (2xx, 4xx) or releases the key (anything else).
async fn settle(
    store: &Store,
    clinic: &ClinicId,
    route: &str,
    key: &str,
    response: Response,
) -> Response {
    let status = response.status();
    if !(status.is_success() || status.is_client_error()) {
        release(store, clinic, route, key).await;
        return response;
    }
    let (parts, body) = response.into_parts();
    let bytes = match axum::body::to_bytes(body, MAX_STORED_ANSWER).await {
        Ok(bytes) => bytes,
        Err(e) => {
            release(store, clinic, route, key).await;
            return Problem::internal(format!("the answer could not be stored: {e}"))
                .into_response();
        }
    };
    let headers: Vec<(&str, &str)> = parts
        .headers
        .iter()
        .filter(|(name, _)| replayable(name))
        .filter_map(|(name, value)| Some((name.as_str(), value.to_str().ok()?)))
        .collect();
    let answer = StoredAnswer {
        status: status.as_u16(),
        headers: serde_json::to_string(&headers).unwrap_or_else(|_| "[]".into()),
        body: bytes.to_vec(),
    };
    if let Err(e) = store
        .complete_idempotency_key(clinic, route, key, &answer)
        .await
    {
        // The create is done and its answer goes out; a retry will find the key pending
        // until the next start, and answer 409.
        tracing::error!(error = %e, "an idempotency key's answer could not be stored");
    }
    Response::from_parts(parts, Body::from(bytes))
}

/// The headers a replay repeats: the answer's own, not the connection's or this request's.
fn replayable(name: &HeaderName) -> bool {
    ![
        header::CONTENT_LENGTH,
        header::TRANSFER_ENCODING,
        header::CONNECTION,
        header::DATE,
        crate::http::REQUEST_ID,
    ]
    .contains(name)
}

async fn release(store: &Store, clinic: &ClinicId, route: &str, key: &str) {
    if let Err(e) = store.release_idempotency_key(clinic, route, key).await {
        tracing::error!(error = %e, "an idempotency key could not be released");
    }
}

/// The stored answer as a response.
fn replay(answer: StoredAnswer) -> Result<Response, Problem> {
    let status = StatusCode::from_u16(answer.status).map_err(Problem::internal)?;
    let headers: Vec<(String, String)> =
        serde_json::from_str(&answer.headers).map_err(Problem::internal)?;
    let mut response = Response::new(Body::from(Bytes::from(answer.body)));
    *response.status_mut() = status;
    for (name, value) in headers {
        let name = HeaderName::from_bytes(name.as_bytes()).map_err(Problem::internal)?;
        let value = HeaderValue::from_str(&value).map_err(Problem::internal)?;
        response.headers_mut().append(name, value);
    }
    response
        .headers_mut()
        .insert(REPLAYED, HeaderValue::from_static("true"));
    response.extensions_mut().insert(Replayed);
    Ok(response)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn headers(value: &[u8]) -> HeaderMap {
        let mut h = HeaderMap::new();
        h.insert(HEADER, HeaderValue::from_bytes(value).unwrap());
        h
    }

    #[test]
    fn keys_are_one_to_255_printable_ascii_characters() {
        assert_eq!(key(&HeaderMap::new()).unwrap(), None);
        assert_eq!(key(&headers(b"a")).unwrap().as_deref(), Some("a"));
        let longest = "k".repeat(255);
        assert_eq!(
            key(&headers(longest.as_bytes())).unwrap(),
            Some(longest.clone())
        );
        assert!(key(&headers("k".repeat(256).as_bytes())).is_err());
        assert!(key(&headers(b"")).is_err());
        assert!(key(&headers(b"   ")).is_err());
        assert!(key(&headers(b"caf\xc3\xa9")).is_err());
        assert!(key(&headers(b"tab\there")).is_err());
    }

    #[test]
    fn the_query_and_the_body_are_both_hashed() {
        assert_ne!(request_hash(Some("a"), b"b"), request_hash(Some("ab"), b""));
        assert_ne!(request_hash(None, b"x"), request_hash(None, b"y"));
        assert_eq!(request_hash(None, b"x"), request_hash(Some(""), b"x"));
    }
}
