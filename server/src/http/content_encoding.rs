//! Compressed request bodies are refused ([`refuse_encoded`]): 415 with
//! `Accept-Encoding: identity` (RFC 7694) for a `Content-Encoding` other than `identity`.
//! Decompressing would make the body limits count compressed bytes unless applied again
//! after decompression, and no client of the service needs to compress what it sends (a
//! recording is uploaded once, over a clinic's network).

use axum::extract::Request;
use axum::http::{HeaderValue, header};
use axum::middleware::Next;
use axum::response::{IntoResponse, Response};

use super::problem::{Kind, Problem};

pub async fn refuse_encoded(request: Request, next: Next) -> Response {
    let encoded = request
        .headers()
        .get_all(header::CONTENT_ENCODING)
        .iter()
        .flat_map(|v| v.to_str().unwrap_or("?").split(','))
        .map(str::trim)
        .any(|coding| !coding.is_empty() && !coding.eq_ignore_ascii_case("identity"));
    if encoded {
        return Problem::new(
            Kind::UnsupportedMediaType,
            "compressed bodies are not accepted (Content-Encoding): send the body uncompressed",
        )
        .with_header(
            header::ACCEPT_ENCODING,
            HeaderValue::from_static("identity"),
        )
        .into_response();
    }
    next.run(request).await
}
