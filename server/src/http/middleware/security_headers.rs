//! Security headers on every answer ([`add`], the outermost middleware but for the request
//! id and tracing): JSON, problem+json errors (404s and timeouts included), the page's files,
//! Swagger UI and the OpenAPI document.
//!
//! - `Content-Security-Policy` ([`POLICY`]): scripts, styles, fetches only from this origin,
//!   no inline script or style, never framed. The page (`web/`) keeps its style in
//!   `style.css` for this; Swagger UI's `index.html` loads its initializer as a file
//!   (`swagger-initializer.js`), so the same policy serves it.
//! - `X-Frame-Options: DENY` and `frame-ancestors 'none'` (older browsers read the first),
//!   `X-Content-Type-Options: nosniff`, `Referrer-Policy: no-referrer`,
//!   `Cross-Origin-Opener-Policy: same-origin`.
//! - `Cache-Control: no-store` on everything under `/api/v1`: patient data is not kept by
//!   browsers or proxies.
//! - `Strict-Transport-Security` ([`HSTS`]) when the service sits behind HTTPS
//!   (`serve --behind-https`): browsers then never try it over plain HTTP again. Without
//!   HTTPS it is left out, as RFC 6797 asks (browsers ignore it over HTTP anyway).

use axum::extract::{Request, State};
use axum::http::{HeaderName, HeaderValue, header};
use axum::middleware::Next;
use axum::response::Response;

/// The Content-Security-Policy of every answer.
pub const POLICY: &str = "default-src 'self'; script-src 'self'; style-src 'self'; \
                          img-src 'self' data:; connect-src 'self'; object-src 'none'; \
                          base-uri 'none'; frame-ancestors 'none'; form-action 'self'";

const CROSS_ORIGIN_OPENER_POLICY: HeaderName =
    HeaderName::from_static("cross-origin-opener-policy");

/// HSTS behind HTTPS: a year (the preload lists' minimum), this host only (a clinic's other
/// hosts are not ours to promise).
pub const HSTS: &str = "max-age=31536000";

/// Whether the service is reached over HTTPS (`serve --behind-https`).
#[derive(Debug, Clone, Copy)]
pub struct BehindHttps(pub bool);

/// The middleware: see the module comment.
pub async fn add(State(https): State<BehindHttps>, request: Request, next: Next) -> Response {
    let patient_data = request.uri().path().starts_with("/api/v1");
    let mut response = next.run(request).await;
    let headers = response.headers_mut();
    for (name, value) in [
        (header::CONTENT_SECURITY_POLICY, POLICY),
        (header::X_CONTENT_TYPE_OPTIONS, "nosniff"),
        (header::X_FRAME_OPTIONS, "DENY"),
        (header::REFERRER_POLICY, "no-referrer"),
        (CROSS_ORIGIN_OPENER_POLICY, "same-origin"),
    ] {
        headers.insert(name, HeaderValue::from_static(value));
    }
    if patient_data {
        headers.insert(header::CACHE_CONTROL, HeaderValue::from_static("no-store"));
    }
    if https.0 {
        headers.insert(
            header::STRICT_TRANSPORT_SECURITY,
            HeaderValue::from_static(HSTS),
        );
    }
    response
}
