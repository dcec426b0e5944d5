//! RFC 9457 problem details: every error the service answers is `application/problem+json`
//! with a stable `type`, a `title`, the `status`, a `detail` sentence, and for validation
//! `errors`, one entry per bad field (`field`, `code`, `message`, and the place in a
//! recording: `line`, `column`, `channel`... when the kinematics crate names one).
//!
//! The `type` is `urn:exofit:problem:<kind>`; the kinds are [`Kind`]'s variants and never
//! change meaning. [`ensure_problem`] turns any other error response (axum's own 404 and 405,
//! the timeout, the body-size cap) into one, so no error body is ever plain text.

use axum::http::{HeaderMap, HeaderName, HeaderValue, StatusCode, header};
use axum::response::{IntoResponse, Response};
use serde::Serialize;
use serde_json::{Map, Value};
use utoipa::ToSchema;

pub const CONTENT_TYPE: &str = "application/problem+json";

/// The stable problem types.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Kind {
    /// 400: the body is not valid JSON, or a query parameter is wrong.
    BadRequest,
    /// 401: no valid credentials (missing, malformed, unknown, revoked or expired: one answer
    /// for all, with `WWW-Authenticate: Bearer`).
    Unauthenticated,
    /// 403: the actor's role may not do this.
    Forbidden,
    /// 403: a state-changing request with a session cookie lacks the right `X-CSRF-Token`.
    Csrf,
    /// 404: no such route or resource.
    NotFound,
    /// 405: the route exists, the method does not.
    MethodNotAllowed,
    /// 409: a unique rule (a patient's identifier, a recording's bytes in a session).
    Conflict,
    /// 410: the resource, or something it belongs to, was deleted.
    Gone,
    /// 412: `If-Match` names a version that is no longer current.
    PreconditionFailed,
    /// 413: the body is larger than the route accepts.
    PayloadTooLarge,
    /// 415: the body's content type is not one the route reads.
    UnsupportedMediaType,
    /// 422: fields with wrong values; `errors` names each.
    Validation,
    /// 422: the recording cannot be imported or analysed; `errors` names the place.
    RecordingRejected,
    /// 422: the fit cannot be done (no feasible setting, the side not recorded...);
    /// `errors[0]` carries the fit error's `code` and fields.
    FitRejected,
    /// 500: a fault of the service (logged with the request id).
    Internal,
    /// 503: not ready, overloaded, or the request took longer than its time limit.
    Unavailable,
    /// 429: too many failed sign-ins for the user name or from the address (`Retry-After`).
    TooManyRequests,
}

impl Kind {
    pub fn slug(self) -> &'static str {
        match self {
            Kind::BadRequest => "bad-request",
            Kind::Unauthenticated => "unauthenticated",
            Kind::Forbidden => "forbidden",
            Kind::Csrf => "csrf",
            Kind::NotFound => "not-found",
            Kind::MethodNotAllowed => "method-not-allowed",
            Kind::Conflict => "conflict",
            Kind::Gone => "gone",
            Kind::PreconditionFailed => "precondition-failed",
            Kind::PayloadTooLarge => "payload-too-large",
            Kind::UnsupportedMediaType => "unsupported-media-type",
            Kind::Validation => "validation",
            Kind::RecordingRejected => "recording-rejected",
            Kind::FitRejected => "fit-rejected",
            Kind::Internal => "internal",
            Kind::Unavailable => "unavailable",
            Kind::TooManyRequests => "too-many-requests",
        }
    }

    pub fn status(self) -> StatusCode {
        match self {
            Kind::BadRequest => StatusCode::BAD_REQUEST,
            Kind::Unauthenticated => StatusCode::UNAUTHORIZED,
            Kind::Forbidden | Kind::Csrf => StatusCode::FORBIDDEN,
            Kind::NotFound => StatusCode::NOT_FOUND,
            Kind::MethodNotAllowed => StatusCode::METHOD_NOT_ALLOWED,
            Kind::Conflict => StatusCode::CONFLICT,
            Kind::Gone => StatusCode::GONE,
            Kind::PreconditionFailed => StatusCode::PRECONDITION_FAILED,
            Kind::PayloadTooLarge => StatusCode::PAYLOAD_TOO_LARGE,
            Kind::UnsupportedMediaType => StatusCode::UNSUPPORTED_MEDIA_TYPE,
            Kind::Validation | Kind::RecordingRejected | Kind::FitRejected => {
                StatusCode::UNPROCESSABLE_ENTITY
            }
            Kind::Internal => StatusCode::INTERNAL_SERVER_ERROR,
            Kind::Unavailable => StatusCode::SERVICE_UNAVAILABLE,
            Kind::TooManyRequests => StatusCode::TOO_MANY_REQUESTS,
        }
    }

    pub fn title(self) -> &'static str {
        match self {
            Kind::BadRequest => "The request is malformed",
            Kind::Unauthenticated => "Authentication required",
            Kind::Forbidden => "Not allowed",
            Kind::Csrf => "CSRF token missing or wrong",
            Kind::NotFound => "Not found",
            Kind::MethodNotAllowed => "Method not allowed",
            Kind::Conflict => "Conflict",
            Kind::Gone => "Deleted",
            Kind::PreconditionFailed => "The resource has changed",
            Kind::PayloadTooLarge => "The body is too large",
            Kind::UnsupportedMediaType => "Unsupported content type",
            Kind::Validation => "Invalid fields",
            Kind::RecordingRejected => "The recording cannot be used",
            Kind::FitRejected => "The device cannot be fitted",
            Kind::Internal => "Internal error",
            Kind::Unavailable => "Service unavailable",
            Kind::TooManyRequests => "Too many attempts",
        }
    }

    /// The kind a bare status stands for (for responses that arrive without a body).
    pub(crate) fn from_status(status: StatusCode) -> Kind {
        match status {
            StatusCode::UNAUTHORIZED => Kind::Unauthenticated,
            StatusCode::FORBIDDEN => Kind::Forbidden,
            StatusCode::NOT_FOUND => Kind::NotFound,
            StatusCode::METHOD_NOT_ALLOWED => Kind::MethodNotAllowed,
            StatusCode::CONFLICT => Kind::Conflict,
            StatusCode::GONE => Kind::Gone,
            StatusCode::PRECONDITION_FAILED => Kind::PreconditionFailed,
            StatusCode::PAYLOAD_TOO_LARGE => Kind::PayloadTooLarge,
            StatusCode::UNSUPPORTED_MEDIA_TYPE => Kind::UnsupportedMediaType,
            StatusCode::UNPROCESSABLE_ENTITY => Kind::Validation,
            StatusCode::SERVICE_UNAVAILABLE | StatusCode::REQUEST_TIMEOUT => Kind::Unavailable,
            StatusCode::TOO_MANY_REQUESTS => Kind::TooManyRequests,
            s if s.is_server_error() => Kind::Internal,
            _ => Kind::BadRequest,
        }
    }
}

/// One bad field: its name (`identifier`, `height_m`, the query parameter `rate_hz`, or
/// `file` for the recording's content), a code, a sentence, and any further fields that
/// place it (`line`, `column`, `channel`...).
#[derive(Debug, Clone, PartialEq, Serialize, ToSchema)]
#[schema(example = json!({"field": "height_m", "code": "out_of_range",
    "message": "172 m is outside 0.5-2.5 m: it looks like centimetres; height is in metres (172 cm = 1.72 m)"}))]
pub struct FieldError {
    /// The body field, the query parameter, or `file` for the recording's content.
    pub field: String,
    /// What is wrong, for programs: `required`, `out_of_range`, `unknown_field`, or the
    /// kinematics crate's own code for a recording.
    pub code: String,
    /// What is wrong, for people.
    pub message: String,
    /// Where in a recording (`line`, `column`, `channel`...), when the error names a place.
    #[serde(flatten)]
    #[schema(ignore)]
    pub extra: Map<String, Value>,
}

impl FieldError {
    pub fn new(field: impl Into<String>, code: &str, message: impl Into<String>) -> FieldError {
        FieldError {
            field: field.into(),
            code: code.to_string(),
            message: message.into(),
            extra: Map::new(),
        }
    }
}

/// An error answer.
#[derive(Debug)]
pub struct Problem {
    pub kind: Kind,
    pub detail: String,
    pub errors: Vec<FieldError>,
    /// Extra response headers (`Location` of the existing recording on a 409, `Allow`...).
    pub headers: Vec<(HeaderName, HeaderValue)>,
    /// The status when it is not the kind's own (a bare 408 or 418 passed through).
    pub status: Option<StatusCode>,
}

impl Problem {
    pub fn new(kind: Kind, detail: impl Into<String>) -> Problem {
        Problem {
            kind,
            detail: detail.into(),
            errors: Vec::new(),
            headers: Vec::new(),
            status: None,
        }
    }

    pub fn validation(errors: Vec<FieldError>) -> Problem {
        let names: Vec<&str> = errors.iter().map(|e| e.field.as_str()).collect();
        let detail = match errors.as_slice() {
            [one] => format!("{}: {}", one.field, one.message),
            _ => format!("{} fields are invalid: {}", errors.len(), names.join(", ")),
        };
        Problem {
            errors,
            ..Problem::new(Kind::Validation, detail)
        }
    }

    pub fn not_found(what: &str) -> Problem {
        Problem::new(Kind::NotFound, format!("no {what} with this id"))
    }

    pub fn gone(what: &str) -> Problem {
        Problem::new(
            Kind::Gone,
            format!("this {what}, or what it belongs to, was deleted"),
        )
    }

    pub fn stale() -> Problem {
        Problem::new(
            Kind::PreconditionFailed,
            "If-Match does not name the current version: read the resource again (its ETag) and \
             retry",
        )
    }

    /// A fault of ours: logged in full, answered without internals.
    pub fn internal(error: impl std::fmt::Display) -> Problem {
        tracing::error!(%error, "internal error");
        Problem::new(
            Kind::Internal,
            "the service failed to answer; the fault is logged with this request's id",
        )
    }

    pub fn with_header(mut self, name: HeaderName, value: HeaderValue) -> Problem {
        self.headers.push((name, value));
        self
    }

    pub fn status(&self) -> StatusCode {
        self.status.unwrap_or(self.kind.status())
    }

    fn body(&self) -> ProblemBody<'_> {
        ProblemBody {
            problem_type: format!("urn:exofit:problem:{}", self.kind.slug()),
            title: self.kind.title(),
            status: self.status().as_u16(),
            detail: &self.detail,
            errors: &self.errors,
        }
    }
}

/// What an error answer's body holds (RFC 9457); the document's `Problem` schema.
#[derive(Serialize, ToSchema)]
#[schema(as = Problem, example = json!({
    "type": "urn:exofit:problem:validation", "title": "Invalid fields", "status": 422,
    "detail": "height_m: 172 m is outside 0.5-2.5 m",
    "errors": [{"field": "height_m", "code": "out_of_range", "message": "172 m is outside 0.5-2.5 m"}]}))]
pub struct ProblemBody<'a> {
    /// `urn:exofit:problem:<kind>`: stable, one per kind of error.
    #[serde(rename = "type")]
    #[schema(pattern = "^urn:exofit:problem:[a-z-]+$")]
    pub problem_type: String,
    /// The kind's short summary, the same for every error of the kind.
    pub title: &'static str,
    /// The HTTP status, repeated.
    #[schema(minimum = 400, maximum = 599)]
    pub status: u16,
    /// This occurrence, in a sentence.
    pub detail: &'a str,
    /// One entry per bad field (validation), or the place in a recording.
    #[serde(skip_serializing_if = "<[FieldError]>::is_empty")]
    #[schema(required = false)]
    pub errors: &'a [FieldError],
}

impl IntoResponse for Problem {
    fn into_response(self) -> Response {
        let mut response = (
            self.status(),
            [(header::CONTENT_TYPE, HeaderValue::from_static(CONTENT_TYPE))],
            serde_json::to_string(&self.body()).unwrap_or_default(),
        )
            .into_response();
        for (name, value) in self.headers {
            response.headers_mut().append(name, value);
        }
        response
    }
}

impl From<crate::store::StoreError> for Problem {
    fn from(e: crate::store::StoreError) -> Problem {
        match e {
            crate::store::StoreError::Conflict { field } => {
                let mut p = Problem::new(Kind::Conflict, format!("{field} is already in use"));
                p.errors.push(FieldError::new(
                    field,
                    "taken",
                    format!("{field} is already in use"),
                ));
                p
            }
            crate::store::StoreError::Database(e) => Problem::internal(e),
        }
    }
}

/// Middleware: an error response that is not problem+json (axum's 404 and 405, the timeout's
/// and the body limit's bare statuses, an extractor's plain-text rejection) becomes one,
/// keeping its status and headers (`Allow` on a 405). Plain text from axum becomes `detail`.
pub async fn ensure_problem(response: Response) -> Response {
    let status = response.status();
    if !(status.is_client_error() || status.is_server_error()) || is_problem(response.headers()) {
        return response;
    }
    let (parts, body) = response.into_parts();
    let text = axum::body::to_bytes(body, 4096).await.unwrap_or_default();
    let text = String::from_utf8_lossy(&text).trim().to_string();
    let kind = Kind::from_status(status);
    let detail = if !text.is_empty() {
        text
    } else {
        match kind {
            Kind::NotFound => "no such route or file".to_string(),
            Kind::MethodNotAllowed => "this route does not take this method (see Allow)".into(),
            Kind::Unavailable => "the request took longer than its time limit".into(),
            Kind::PayloadTooLarge => "the body is larger than this route accepts".into(),
            _ => status.canonical_reason().unwrap_or("error").to_string(),
        }
    };
    let mut problem = Problem {
        status: Some(status),
        ..Problem::new(kind, detail)
    }
    .into_response();
    for (name, value) in parts.headers.iter() {
        if name != header::CONTENT_TYPE && name != header::CONTENT_LENGTH {
            problem.headers_mut().append(name.clone(), value.clone());
        }
    }
    problem
}

fn is_problem(headers: &HeaderMap) -> bool {
    headers
        .get(header::CONTENT_TYPE)
        .and_then(|v| v.to_str().ok())
        .is_some_and(|v| v.starts_with(CONTENT_TYPE))
}
