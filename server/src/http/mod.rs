//! # The HTTP layer: axum routes over the store
//!
//! [`app`] builds the whole router without binding a socket (tests and `exofit serve` bind
//! it). The layout says what is what:
//! - `resources/`: one module per path family (patients, sessions, recordings, fits,
//!   profiles, exports, simulate, dynamics, accounts, audit, health), each handler
//!   translating HTTP around one store call (or the linkage, for simulate and dynamics);
//! - `middleware/`: what every request passes: the gate (`auth`), the audit trail, security
//!   headers, idempotency, the sign-in limit;
//! - `extract/`: how handlers read their input: bodies, queries, measurements, the clinic;
//! - `problem`: RFC 9457 error answers, and the middleware that turns any other error
//!   response into one; `respond`: ETags, `If-Match`, answers;
//! - `openapi`: the OpenAPI document, built from [`routes`] (each handler's
//!   `#[utoipa::path]`), served at `/api/openapi.json` with Swagger UI (vendored) at
//!   `/api/docs`; its module comment says how to add a route;
//!
//! Middleware, outermost first: request id (`x-request-id`, made when absent, returned),
//! tracing span per request, the security headers, the problem+json guarantee, the time
//! limit, gzip and deflate bodies decompressed, body limits counting the decompressed bytes
//! (JSON 1 MiB, recordings 64 MiB; 413 beyond, with or without Content-Length), the audit
//! trail (`audit`: one row per request, outside the gate so it records denials too), the gate
//! (`auth`: 401 and 403 before any route runs), then per route the idempotency guard. The
//! page in `web/` is served at `/`.

pub mod extract;
pub mod middleware;
pub mod openapi;
pub mod problem;
pub mod resources;
mod respond;

use middleware::{audit, auth, idempotency, security_headers, sign_in_limit};
use resources::{
    accounts, dynamics, exports, fits, health, patients, profiles, recordings, sessions, simulate,
};

use std::path::PathBuf;
use std::sync::Arc;
use std::time::Duration;

use axum::extract::DefaultBodyLimit;
use axum::http::{HeaderName, Request};
use axum::middleware::{from_fn, from_fn_with_state};
use axum::{Extension, Router};
use tower_http::decompression::RequestDecompressionLayer;
use tower_http::limit::RequestBodyLimitLayer;
use tower_http::request_id::{MakeRequestUuid, PropagateRequestIdLayer, SetRequestIdLayer};
use tower_http::services::ServeDir;
use tower_http::timeout::TimeoutLayer;
use tower_http::trace::{DefaultOnResponse, TraceLayer};
use utoipa::OpenApi;
use utoipa_axum::router::OpenApiRouter;
use utoipa_axum::routes;
use utoipa_swagger_ui::SwaggerUi;

use crate::clock::SharedClock;
use crate::service::executor::{Executor, cores};
use crate::store::Store;

/// The largest JSON body accepted.
pub const JSON_LIMIT: usize = 1024 * 1024;
/// The largest recording upload accepted (a 10-minute 1 kHz multi-channel export is a few
/// MiB; C3D files with analog data are larger).
pub const RECORDING_LIMIT: usize = 64 * 1024 * 1024;
/// What a fit's time limit leaves of the request's: a fit stopped at its deadline still has
/// its result to store and send before the request's own limit answers 503 instead.
pub const FIT_ANSWER_MARGIN: Duration = Duration::from_secs(10);
/// The request id header, set on the request when the client sent none and returned.
pub const REQUEST_ID: HeaderName = HeaderName::from_static("x-request-id");

/// What the router needs besides the store.
#[derive(Debug, Clone)]
pub struct AppConfig {
    /// The page's files, served at `/`.
    pub web_dir: PathBuf,
    /// Every request's time limit (503 beyond).
    pub request_timeout: Duration,
    /// Fits that run at once (CPU work: one per core by default).
    pub fit_workers: usize,
    /// Fits that may wait for a worker; more answer 503 with `Retry-After`.
    pub fit_queue: usize,
    /// A sign-in session unused this long ends (`serve --session-idle-minutes`).
    pub session_idle: Duration,
    /// A sign-in session ends this long after it began, however it is used.
    pub session_lifetime: Duration,
    /// Cookies carry `Secure`: the service sits behind HTTPS (`serve --behind-https`).
    pub secure_cookies: bool,
    /// Failed sign-ins allowed per user name and per address (`sign_in_limit`).
    pub sign_in_limits: sign_in_limit::SignInLimits,
    /// The clock of the sign-in sessions' times (the system's; tests move one by hand).
    pub clock: SharedClock,
}

impl Default for AppConfig {
    fn default() -> AppConfig {
        AppConfig {
            web_dir: PathBuf::from("web"),
            request_timeout: Duration::from_secs(60),
            fit_workers: cores(),
            fit_queue: 4 * cores(),
            session_idle: Duration::from_secs(30 * 60),
            session_lifetime: Duration::from_secs(12 * 60 * 60),
            secure_cookies: false,
            sign_in_limits: sign_in_limit::SignInLimits::default(),
            clock: crate::clock::system(),
        }
    }
}

/// What every handler can reach.
#[derive(Debug, Clone)]
pub struct AppState {
    pub store: Store,
    /// Where CPU work runs (`service::executor`): fits (at most `fit_workers` at a time,
    /// `fit_queue` waiting), imports and analyses, sweeps and password hashes.
    pub executor: Executor,
    /// The longest time limit a fit may ask for, and an upload's analysis's deadline: the
    /// request's own less [`FIT_ANSWER_MARGIN`].
    pub max_fit_time: Duration,
    /// Sessions' limits, cookies, the sign-in limiter, the password-hashing slots.
    pub accounts: accounts::AccountsState,
}

/// Every documented operation, each path with its handlers in one `routes!` (the handlers'
/// `#[utoipa::path]` give the paths; see `openapi` for how to add one). The API's paths are
/// nested under `/api/v1`.
pub(crate) fn routes() -> OpenApiRouter<AppState> {
    // The POSTs that create take an `Idempotency-Key` (the guard passes other methods by).
    let creates = OpenApiRouter::new()
        .routes(routes!(patients::list_all, patients::create))
        .routes(routes!(sessions::list_all, sessions::create))
        .routes(routes!(fits::list_all, fits::create))
        .routes(routes!(profiles::list_all, profiles::create))
        .layer(from_fn_with_state(
            idempotency::BodyLimit(JSON_LIMIT),
            idempotency::guard,
        ));
    let api = OpenApiRouter::new()
        .merge(creates)
        .routes(routes!(patients::show, patients::update, patients::delete))
        .routes(routes!(sessions::show, sessions::update, sessions::delete))
        .merge(
            // Uploads may be larger than the JSON limit set for everything else.
            OpenApiRouter::new()
                .routes(routes!(recordings::list_all, recordings::upload))
                .layer(from_fn_with_state(
                    idempotency::BodyLimit(RECORDING_LIMIT),
                    idempotency::guard,
                ))
                .layer(DefaultBodyLimit::max(RECORDING_LIMIT)),
        )
        .routes(routes!(recordings::show, recordings::delete))
        .routes(routes!(recordings::file))
        .routes(routes!(fits::show, fits::delete))
        .routes(routes!(exports::curves_csv))
        .routes(routes!(exports::curves_mot))
        .routes(routes!(profiles::show, profiles::update, profiles::delete))
        .routes(routes!(simulate::simulate))
        .routes(routes!(dynamics::dynamics))
        .routes(routes!(accounts::sign_in))
        .routes(routes!(accounts::sign_out))
        .routes(routes!(accounts::me))
        .routes(routes!(accounts::change_password))
        .routes(routes!(accounts::setup))
        .routes(routes!(accounts::list_users, accounts::create_user))
        .routes(routes!(accounts::list_tokens, accounts::create_token))
        .routes(routes!(accounts::revoke_token))
        .routes(routes!(resources::audit::list));
    OpenApiRouter::with_openapi(openapi::ApiDoc::openapi())
        .nest("/api/v1", api)
        .routes(routes!(health::healthz))
        .routes(routes!(health::readyz))
}

/// The service's router: `/api/v1/...`, `/healthz`, `/readyz`, the OpenAPI document at
/// `/api/openapi.json` with Swagger UI at `/api/docs`, and the page at `/`.
pub fn app(store: Store, config: &AppConfig) -> Router {
    let store = store.with_clock(config.clock.clone());
    let (router, doc) = routes().split_for_parts();
    router
        .merge(SwaggerUi::new("/api/docs").url("/api/openapi.json", openapi::complete(doc)))
        .fallback_service(ServeDir::new(&config.web_dir))
        .with_state(AppState {
            store: store.clone(),
            executor: Executor::new(config.fit_workers, config.fit_queue),
            // Half of a short request time limit (tests set a few seconds).
            max_fit_time: config
                .request_timeout
                .saturating_sub(FIT_ANSWER_MARGIN)
                .max(config.request_timeout / 2),
            accounts: accounts::AccountsState {
                limits: crate::store::SessionLimits {
                    idle: config.session_idle,
                    absolute: config.session_lifetime,
                },
                secure_cookies: config.secure_cookies,
                limiter: Arc::new(sign_in_limit::SignInLimiter::new(config.sign_in_limits)),
            },
        })
        // Authentication and roles, before any route runs (so the idempotency guard and the
        // handlers always see the request's Actor).
        .layer(from_fn_with_state(store.clone(), auth::gate))
        // One audit row for every /api/v1 request its handler did not record in its own
        // transaction. Outside the gate: it reads the gate's `Actor` or `Denied` from the
        // response's extensions, so denials are recorded too.
        .layer(from_fn_with_state(store.clone(), audit::record))
        .layer(DefaultBodyLimit::max(JSON_LIMIT))
        // The idempotency guard's store.
        .layer(Extension(store))
        // A cap for every body, whatever reads it: refused from Content-Length before reading.
        .layer(RequestBodyLimitLayer::new(RECORDING_LIMIT))
        // A gzip or deflate body is decompressed as it is read, outside every cap above, so
        // each counts decompressed bytes (JSON 1 MiB, recordings 64 MiB): a small body that
        // expands beyond them is a 413 like any other, and memory stays bounded (the body is
        // a stream). Other codings are 415.
        .layer(RequestDecompressionLayer::new())
        .layer(TimeoutLayer::with_status_code(
            axum::http::StatusCode::SERVICE_UNAVAILABLE,
            config.request_timeout,
        ))
        .layer(axum::middleware::map_response(problem::ensure_problem))
        .layer(from_fn(security_headers::add))
        .layer(PropagateRequestIdLayer::new(REQUEST_ID))
        .layer(
            TraceLayer::new_for_http()
                .make_span_with(|request: &Request<_>| {
                    let id = request
                        .headers()
                        .get(REQUEST_ID)
                        .and_then(|v| v.to_str().ok())
                        .unwrap_or("");
                    tracing::info_span!(
                        "request",
                        method = %request.method(),
                        uri = %request.uri(),
                        request_id = %id,
                    )
                })
                .on_response(DefaultOnResponse::new().level(tracing::Level::INFO)),
        )
        .layer(SetRequestIdLayer::new(REQUEST_ID, MakeRequestUuid))
}
