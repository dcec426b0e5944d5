//! Accounts over HTTP: signing in and out, who am I, changing one's password, the first
//! admin's setup, and the admin API for the clinic's users and tokens.
//!
//! - `POST /auth/sign-in` `{name, password}`: 200 with the user, role, clinic and CSRF token,
//!   and two cookies: [`SESSION_COOKIE`] (HttpOnly) and [`CSRF_COOKIE`] (readable by the page,
//!   which sends it back in [`crate::http::middleware::auth::CSRF_HEADER`]); both SameSite=Strict, Path=/, Secure when
//!   `AppConfig::secure_cookies`. A wrong password and an unknown name are the same 401 in the
//!   same time (an unknown name is verified against a dummy hash). Failures are rate-limited
//!   (`crate::http::middleware::sign_in_limit`: 429 with `Retry-After`). The response's extensions carry the
//!   signed-in [`Actor`], or on failure [`SignInName`], for the audit trail.
//! - `POST /auth/sign-out`, `GET /auth/me`, `POST /auth/password` (ends the user's other
//!   sessions) for any signed-in actor; `POST /auth/setup` redeems a one-time setup link
//!   (`exofit serve` prints it while the database has no admin), creating the clinic's first
//!   admin and signing them in.
//! - `GET/POST /users`, `GET/POST /tokens`, `DELETE /tokens/{token_id}` for the clinic's
//!   admins (a token's secret is in the creation's answer only).
//!
//! Password hashing (argon2id, `crate::accounts::password`) is slow CPU work and 19 MiB of
//! memory: it runs on the executor's password lane (`service::executor`), at most one per
//! core at a time, so a burst of sign-ins queues instead of exhausting memory.
//!
//! The caller ([`caller`]) is the `Actor` the gate (`crate::http::middleware::auth`) put in the request's
//! extensions. Without a gate in front (a router built without it), the handlers find it
//! themselves from the same credentials, checking the CSRF token as the gate does.

use std::net::{IpAddr, SocketAddr};
use std::sync::Arc;
use std::time::Instant;

use axum::extract::{ConnectInfo, FromRequestParts, Path, State};
use axum::http::request::Parts;
use axum::http::{HeaderMap, HeaderValue, StatusCode, header};
use axum::response::{AppendHeaders, IntoResponse, Response};
use axum::{Extension, Json};
use serde::Serialize;

use crate::access::{Actor, Principal, Role};
use crate::accounts::{password, policy};
use crate::http::AppState;
use crate::http::extract::body::{Fields, JsonObject, Patch};
use crate::http::middleware::sign_in_limit::SignInLimiter;
use crate::http::openapi::{
    BadRequest, Conflict, NotFound, PayloadTooLarge, UnsupportedMediaType, Validation,
};
use crate::http::problem::{FieldError, Kind, Problem, ProblemBody};
use crate::service::executor::Executor;
use crate::store::{ClinicId, NewWebSession, SessionLimits, TokenRow, UserRow, WebSession};

use crate::http::middleware::audit::audited;
use crate::http::middleware::auth::{CSRF_COOKIE, SESSION_COOKIE};
use crate::store::Caller as AuditCaller;

/// The longest user or token name, in characters (the tables' CHECK).
const MAX_NAME_CHARS: usize = 100;
/// The longest password read, in characters (the policy's limit is checked after).
const MAX_PASSWORD_CHARS: usize = 1024;
/// The longest token expiry, days.
const MAX_EXPIRES_DAYS: i64 = 3650;

/// In a failed sign-in's response extensions: the user name it tried (for the audit trail).
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct SignInName(pub String);

/// The clinic of the user a failed sign-in named, when that user exists (in the answer's
/// extensions, for the audit trail: the row is then that clinic's, so its admins see the
/// attempts on their users; the answer itself does not change).
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct SignInClinic(pub ClinicId);

/// What the account handlers share (`AppState::accounts`).
#[derive(Debug, Clone)]
pub struct AccountsState {
    /// The limits every new session gets.
    pub limits: SessionLimits,
    /// Cookies carry `Secure` (the service sits behind HTTPS).
    pub secure_cookies: bool,
    pub limiter: Arc<SignInLimiter>,
}

/// The client's address, when the server knows it (`ConnectInfo`; absent in process).
pub struct ClientAddr(pub Option<IpAddr>);

impl<S: Send + Sync> FromRequestParts<S> for ClientAddr {
    type Rejection = std::convert::Infallible;

    async fn from_request_parts(parts: &mut Parts, _: &S) -> Result<ClientAddr, Self::Rejection> {
        Ok(ClientAddr(
            parts
                .extensions
                .get::<ConnectInfo<SocketAddr>>()
                .map(|c| c.0.ip()),
        ))
    }
}

/// A user or a clinic, by id and name.
#[derive(Debug, Clone, PartialEq, Eq, Serialize, utoipa::ToSchema)]
pub struct Named {
    pub id: String,
    pub name: String,
}

/// The answer of sign-in and setup.
#[derive(Debug, Clone, PartialEq, Eq, Serialize, utoipa::ToSchema)]
#[schema(example = json!({"user": {"id": "5f0c6c9e-2a43-4a8e-9b1e-0f6f3d1c2b7a", "name": "alice"},
    "role": "clinician", "clinic": {"id": "00000000-0000-4000-8000-000000000001", "name": "Default clinic"},
    "csrf_token": "q3I2mD0yXj0kq6mK3cQxkS8pJ0m1c2ZkYQ9o6hW4v1E"}))]
pub struct SignedIn {
    pub user: Named,
    pub role: Role,
    pub clinic: Named,
    /// Send it in `X-CSRF-Token` with every POST, PUT, PATCH and DELETE (it is also the
    /// `exofit_csrf` cookie's value).
    pub csrf_token: String,
}

/// Who a credential is.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, utoipa::ToSchema)]
#[serde(rename_all = "lowercase")]
pub enum PrincipalKind {
    /// A user signed in on the page.
    User,
    /// An API token.
    Token,
}

/// The answer of `GET /auth/me`.
#[derive(Debug, Clone, PartialEq, Eq, Serialize, utoipa::ToSchema)]
pub struct Me {
    pub kind: PrincipalKind,
    /// The user's or token's id.
    pub id: String,
    /// The user's or token's name.
    pub name: String,
    pub role: Role,
    pub clinic: Named,
}

/// The clinic's users.
#[derive(Debug, Serialize, utoipa::ToSchema)]
pub struct UserList {
    pub items: Vec<UserRow>,
}

/// The clinic's tokens, revoked and expired ones included.
#[derive(Debug, Serialize, utoipa::ToSchema)]
pub struct TokenList {
    pub items: Vec<TokenRow>,
}

/// A new token: its secret is shown here only.
#[derive(Debug, Serialize, utoipa::ToSchema)]
pub struct CreatedToken {
    pub token: TokenRow,
    /// `Authorization: Bearer <secret>`. Not stored: it cannot be shown again.
    #[schema(example = "exo_q3I2mD0yXj0kq6mK3cQxkS8pJ0m1c2ZkYQ9o6hW4v1E")]
    pub secret: String,
}

/// The body of sign-in.
#[allow(dead_code)]
#[derive(utoipa::ToSchema)]
#[serde(deny_unknown_fields)]
#[schema(example = json!({"name": "alice", "password": "a long passphrase of mine"}))]
pub struct SignIn {
    /// The user name (any letter case).
    #[schema(
        min_length = 1,
        max_length = 100,
        pattern = r"^[^\u0000-\u001f\u007f-\u009f]*$"
    )]
    name: String,
    #[schema(
        min_length = 1,
        max_length = 1024,
        pattern = r"^[^\u0000-\u001f\u007f-\u009f]*$"
    )]
    password: String,
}

/// The body of a password change.
#[allow(dead_code)]
#[derive(utoipa::ToSchema)]
#[serde(deny_unknown_fields)]
pub struct PasswordChange {
    #[schema(
        min_length = 1,
        max_length = 1024,
        pattern = r"^[^\u0000-\u001f\u007f-\u009f]*$"
    )]
    current_password: String,
    /// At least 12 characters, at most 256 bytes, not a common password.
    #[schema(
        min_length = 12,
        max_length = 256,
        pattern = r"^[^\u0000-\u001f\u007f-\u009f]*$"
    )]
    new_password: String,
}

/// The body of the first admin's setup.
#[allow(dead_code)]
#[derive(utoipa::ToSchema)]
#[serde(deny_unknown_fields)]
pub struct Setup {
    /// The `token` of the setup link `exofit serve` printed (`/setup.html#token=...`).
    #[schema(
        min_length = 1,
        max_length = 100,
        pattern = r"^[^\u0000-\u001f\u007f-\u009f]*$"
    )]
    setup_token: String,
    /// The admin's user name (unique in the whole service, any letter case).
    #[schema(
        min_length = 1,
        max_length = 100,
        pattern = r"^[^\u0000-\u001f\u007f-\u009f]*$"
    )]
    name: String,
    /// At least 12 characters, at most 256 bytes, not a common password.
    #[schema(
        min_length = 12,
        max_length = 256,
        pattern = r"^[^\u0000-\u001f\u007f-\u009f]*$"
    )]
    password: String,
}

/// The body of `POST /users`.
#[allow(dead_code)]
#[derive(utoipa::ToSchema)]
#[serde(deny_unknown_fields)]
#[schema(example = json!({"name": "bob", "role": "viewer", "password": "another long passphrase"}))]
pub struct NewUser {
    /// Unique in the whole service, any letter case.
    #[schema(
        min_length = 1,
        max_length = 100,
        pattern = r"^[^\u0000-\u001f\u007f-\u009f]*$"
    )]
    name: String,
    role: Role,
    /// At least 12 characters, at most 256 bytes, not a common password.
    #[schema(
        min_length = 12,
        max_length = 256,
        pattern = r"^[^\u0000-\u001f\u007f-\u009f]*$"
    )]
    password: String,
}

/// The body of `POST /tokens`.
#[allow(dead_code)]
#[derive(utoipa::ToSchema)]
#[serde(deny_unknown_fields)]
#[schema(example = json!({"name": "gait-lab-import", "role": "clinician", "expires_days": 90}))]
pub struct NewTokenBody {
    #[schema(
        min_length = 1,
        max_length = 100,
        pattern = r"^[^\u0000-\u001f\u007f-\u009f]*$"
    )]
    name: String,
    role: Role,
    /// Days until it expires; absent or `null`: never.
    #[schema(minimum = 1, maximum = 3650)]
    expires_days: Option<u32>,
}

/// Who is calling, and the session cookie's session when the call carries one of theirs.
struct Caller {
    actor: Actor,
    session: Option<WebSession>,
}

fn unauthenticated(detail: &str) -> Problem {
    Problem::new(Kind::Unauthenticated, detail)
        .with_header(header::WWW_AUTHENTICATE, HeaderValue::from_static("Bearer"))
}

fn forbidden(detail: &str) -> Problem {
    Problem::new(Kind::Forbidden, detail)
}

/// The caller of a route that needs one: the gate's `Actor` (the gate has checked the
/// credentials and, for the session cookie, the CSRF token), with the session of the session
/// cookie if it is the caller's.
async fn caller(
    state: &AppState,
    gate_actor: Option<Extension<Actor>>,
    headers: &HeaderMap,
) -> Result<Caller, Problem> {
    let Some(Extension(actor)) = gate_actor else {
        return Err(Problem::internal(
            "an account route was reached without the authentication layer's actor",
        ));
    };
    // The session the gate signed the request in with, read by the gate's own parser.
    let session = match crate::http::middleware::auth::credentials(headers) {
        crate::http::middleware::auth::Credentials::Session(secret) => {
            state.store.web_session(secret).await?
        }
        _ => None,
    };
    let session = session.filter(|s| s.actor.principal == actor.principal);
    Ok(Caller { actor, session })
}

/// The caller, who must be an admin.
async fn admin(
    state: &AppState,
    gate_actor: Option<Extension<Actor>>,
    headers: &HeaderMap,
) -> Result<Actor, Problem> {
    let caller = caller(state, gate_actor, headers).await?;
    if caller.actor.role.includes(Role::Admin) {
        Ok(caller.actor)
    } else {
        Err(forbidden(
            "only the clinic's admins manage its users and tokens",
        ))
    }
}

/// Runs `work` (password hashing) on the executor's password lane.
async fn hashing<T: Send + 'static>(
    executor: &Executor,
    work: impl FnOnce() -> T + Send + 'static,
) -> Result<T, Problem> {
    executor
        .passwords
        .run_to_end(work)
        .await
        .map_err(Problem::internal)
}

/// A `Set-Cookie` value: SameSite=Strict, Path=/, Secure if asked; `max_age` 0 clears it.
fn set_cookie(name: &str, value: &str, http_only: bool, secure: bool, max_age: u64) -> HeaderValue {
    let mut text = format!("{name}={value}; Path=/; SameSite=Strict; Max-Age={max_age}");
    if http_only {
        text.push_str("; HttpOnly");
    }
    if secure {
        text.push_str("; Secure");
    }
    HeaderValue::from_str(&text).expect("secrets are base64url: header-safe")
}

/// The cookies of a new session.
fn session_cookies(
    state: &AccountsState,
    session: &NewWebSession,
) -> AppendHeaders<[(header::HeaderName, HeaderValue); 2]> {
    let age = state.limits.absolute.as_secs();
    AppendHeaders([
        (
            header::SET_COOKIE,
            set_cookie(
                SESSION_COOKIE,
                &session.secret,
                true,
                state.secure_cookies,
                age,
            ),
        ),
        (
            header::SET_COOKIE,
            set_cookie(
                CSRF_COOKIE,
                &session.csrf_token,
                false,
                state.secure_cookies,
                age,
            ),
        ),
    ])
}

/// The clinic `id` by id and name.
async fn clinic_named(state: &AppState, id: &ClinicId) -> Result<Named, Problem> {
    let name = state
        .store
        .clinic(id)
        .await?
        .map(|c| c.name)
        .unwrap_or_default();
    Ok(Named {
        id: id.0.clone(),
        name,
    })
}

/// The answer of a sign-in or a setup: the body, the cookies, the actor in the extensions.
async fn signed_in(
    state: &AppState,
    user: &UserRow,
    session: &NewWebSession,
) -> Result<Response, Problem> {
    let clinic = ClinicId(user.clinic_id.clone());
    let body = SignedIn {
        user: Named {
            id: user.id.clone(),
            name: user.name.clone(),
        },
        role: user.role,
        clinic: clinic_named(state, &clinic).await?,
        csrf_token: session.csrf_token.clone(),
    };
    let mut response = (session_cookies(&state.accounts, session), Json(body)).into_response();
    response.extensions_mut().insert(Actor {
        principal: Principal::User {
            id: user.id.clone(),
            name: user.name.clone(),
        },
        clinic,
        role: user.role,
    });
    Ok(response)
}

/// A name field (user or token): 1 to 100 characters without control characters, trimmed.
fn name_field(fields: &mut Fields, field: &str) -> Option<String> {
    match fields.text(field, MAX_NAME_CHARS, false) {
        Patch::Set(name) => Some(name.trim().to_string()),
        Patch::Null | Patch::Absent => {
            if !fields.has_error(field) {
                fields.error(field, "required", "is required");
            }
            None
        }
    }
}

/// A password field as typed (not trimmed).
fn password_field(fields: &mut Fields, field: &str) -> Option<String> {
    match fields.text(field, MAX_PASSWORD_CHARS, true) {
        Patch::Set(password) => Some(password),
        Patch::Null | Patch::Absent => {
            if !fields.has_error(field) {
                fields.error(field, "required", "is required");
            }
            None
        }
    }
}

/// A new password field: read, then checked against the policy.
fn new_password_field(fields: &mut Fields, field: &str) -> Option<String> {
    let password = password_field(fields, field)?;
    match policy::check(&password) {
        Ok(()) => Some(password),
        Err(refusal) => {
            fields.error(field, refusal.code(), refusal.to_string());
            None
        }
    }
}

fn role_field(fields: &mut Fields) -> Option<Role> {
    match fields.text("role", 20, false) {
        Patch::Set(text) => match text.parse::<Role>() {
            Ok(role) => Some(role),
            Err(message) => {
                fields.error("role", "invalid", message);
                None
            }
        },
        _ => {
            if !fields.has_error("role") {
                fields.error(
                    "role",
                    "required",
                    "is required: admin, clinician or viewer",
                );
            }
            None
        }
    }
}

fn too_many(wait: std::time::Duration, name: &str) -> Response {
    let seconds = wait.as_secs() + u64::from(wait.subsec_nanos() > 0);
    let mut response = Problem::new(
        Kind::TooManyRequests,
        format!(
            "too many failed sign-ins for this name or from this address: try again in {seconds} s"
        ),
    )
    .with_header(header::RETRY_AFTER, HeaderValue::from(seconds.max(1)))
    .into_response();
    response
        .extensions_mut()
        .insert(SignInName(name.to_string()));
    response
        .extensions_mut()
        .insert(crate::http::middleware::auth::Denied {
            actor: None,
            reason: "too many failed sign-ins",
        });
    response
}

/// Signs in with a user name and password.
#[utoipa::path(post, operation_id = "sign_in", path = "/auth/sign-in", tag = "auth",
    request_body(content = SignIn, content_type = "application/json"),
    responses(
        (status = 200, description = "Signed in: the session cookie `exofit_session` (HttpOnly) \
            and the CSRF cookie `exofit_csrf` are set", body = SignedIn, headers(
            ("Set-Cookie" = String, description = "`exofit_session` and `exofit_csrf`: SameSite=Strict, Path=/, Secure behind HTTPS"))),
        (status = 400, response = BadRequest),
        (status = 401, description = "The user name or the password is wrong (one answer for both)",
            body = ProblemBody, content_type = "application/problem+json", headers(
            ("WWW-Authenticate" = String, description = "`Bearer`"))),
        (status = 413, response = PayloadTooLarge),
        (status = 415, response = UnsupportedMediaType),
        (status = 422, response = Validation),
        (status = 429, description = "Too many failed sign-ins for the name (5 in 15 minutes) or \
            from the address (20): wait `Retry-After` seconds",
            body = ProblemBody, content_type = "application/problem+json", headers(
            ("Retry-After" = u64, description = "Seconds until sign-in is accepted again"))),
    ))]
pub async fn sign_in(
    State(state): State<AppState>,
    ClientAddr(address): ClientAddr,
    headers: HeaderMap,
    JsonObject(body): JsonObject,
) -> Result<Response, Problem> {
    let mut fields = Fields::new(body, &["name", "password"]);
    let name = name_field(&mut fields, "name");
    let password = password_field(&mut fields, "password");
    fields.finish()?;
    let (Some(name), Some(password)) = (name, password) else {
        unreachable!("finish refuses a body without both fields")
    };
    let limiter = &state.accounts.limiter;
    if let Err(wait) = limiter.begin(&name, address, Instant::now()) {
        return Ok(too_many(wait, &name));
    }
    let credentials = state.store.credentials(&name).await?;
    let clinic_of_name = credentials
        .as_ref()
        .map(|c| ClinicId(c.user.clinic_id.clone()));
    let hash = credentials.as_ref().map_or_else(
        || password::dummy_hash().to_string(),
        |c| c.password_hash.clone(),
    );
    let matches = hashing(&state.executor, move || password::verify(&password, &hash)).await?;
    let user = credentials
        .filter(|c| matches && !c.user.disabled)
        .map(|c| c.user);
    let Some(user) = user else {
        let mut response =
            unauthenticated("the user name or the password is wrong").into_response();
        response.extensions_mut().insert(SignInName(name));
        if let Some(clinic) = clinic_of_name {
            response.extensions_mut().insert(SignInClinic(clinic));
        }
        response
            .extensions_mut()
            .insert(crate::http::middleware::auth::Denied {
                actor: None,
                reason: "bad credentials",
            });
        return Ok(response);
    };
    limiter.succeeded(&name, address);
    let actor = Actor {
        principal: Principal::User {
            id: user.id.clone(),
            name: user.name.clone(),
        },
        clinic: ClinicId(user.clinic_id.clone()),
        role: user.role,
    };
    let who = crate::http::extract::clinic::caller_from(Some(&actor), &headers, address);
    let session = state
        .store
        .create_web_session_by(&user.id, state.accounts.limits, Some((&who, &actor.clinic)))
        .await?;
    Ok(audited(signed_in(&state, &user, &session).await?))
}

/// Signs out: ends the session of the session cookie and clears the cookies.
#[utoipa::path(post, operation_id = "sign_out", path = "/auth/sign-out", tag = "auth",
    responses(
        (status = 204, description = "Signed out; the cookies are cleared", headers(
            ("Set-Cookie" = String, description = "`exofit_session` and `exofit_csrf`, expired"))),
    ))]
pub async fn sign_out(
    State(state): State<AppState>,
    ClientAddr(address): ClientAddr,
    gate_actor: Option<Extension<Actor>>,
    headers: HeaderMap,
) -> Result<Response, Problem> {
    let caller = caller(&state, gate_actor, &headers).await?;
    let Some(session) = &caller.session else {
        // Nothing to end (a token, or a request signed in another way): the middleware's row
        // records it.
        return Ok(signed_out(&state));
    };
    let who = crate::http::extract::clinic::caller_from(Some(&caller.actor), &headers, address);
    state
        .store
        .end_web_session_by(&session.id, Some((&who, &caller.actor.clinic)))
        .await?;
    Ok(audited(signed_out(&state)))
}

/// The answer of a sign-out: no content, both cookies cleared.
fn signed_out(state: &AppState) -> Response {
    let secure = state.accounts.secure_cookies;
    (
        StatusCode::NO_CONTENT,
        AppendHeaders([
            (
                header::SET_COOKIE,
                set_cookie(SESSION_COOKIE, "", true, secure, 0),
            ),
            (
                header::SET_COOKIE,
                set_cookie(CSRF_COOKIE, "", false, secure, 0),
            ),
        ]),
    )
        .into_response()
}

/// Who the credentials are: a user or a token, its role and clinic.
#[utoipa::path(get, operation_id = "get_me", path = "/auth/me", tag = "auth",
    responses((status = 200, description = "The caller", body = Me)))]
pub async fn me(
    State(state): State<AppState>,
    gate_actor: Option<Extension<Actor>>,
    headers: HeaderMap,
) -> Result<Response, Problem> {
    let actor = caller(&state, gate_actor, &headers).await?.actor;
    let (kind, id, name) = match &actor.principal {
        Principal::User { id, name } => (PrincipalKind::User, id, name),
        Principal::Token { id, name } => (PrincipalKind::Token, id, name),
    };
    Ok(Json(Me {
        kind,
        id: id.clone(),
        name: name.clone(),
        role: actor.role,
        clinic: clinic_named(&state, &actor.clinic).await?,
    })
    .into_response())
}

/// Changes the signed-in user's password; their other sessions end.
#[utoipa::path(post, operation_id = "change_password", path = "/auth/password", tag = "auth",
    request_body(content = PasswordChange, content_type = "application/json"),
    responses(
        (status = 204, description = "Changed; the user's other sessions have ended"),
        (status = 400, response = BadRequest),
        (status = 403, description = "An API token has no password",
            body = ProblemBody, content_type = "application/problem+json"),
        (status = 413, response = PayloadTooLarge),
        (status = 415, response = UnsupportedMediaType),
        (status = 422, response = Validation),
        (status = 429, description = "Too many wrong passwords for this user: wait `Retry-After` seconds",
            body = ProblemBody, content_type = "application/problem+json", headers(
            ("Retry-After" = u64, description = "Seconds until it is accepted again"))),
    ))]
pub async fn change_password(
    State(state): State<AppState>,
    ClientAddr(address): ClientAddr,
    gate_actor: Option<Extension<Actor>>,
    who: AuditCaller,
    headers: HeaderMap,
    JsonObject(body): JsonObject,
) -> Result<Response, Problem> {
    let caller = caller(&state, gate_actor, &headers).await?;
    let Principal::User { id, name } = &caller.actor.principal else {
        return Err(forbidden("an API token has no password; sign in as a user"));
    };
    let mut fields = Fields::new(body, &["current_password", "new_password"]);
    let current = password_field(&mut fields, "current_password");
    let new = new_password_field(&mut fields, "new_password");
    fields.finish()?;
    let (Some(current), Some(new)) = (current, new) else {
        unreachable!("finish refuses a body without both fields")
    };
    let limiter = &state.accounts.limiter;
    if let Err(wait) = limiter.begin(name, address, Instant::now()) {
        return Ok(too_many(wait, name));
    }
    let Some(credentials) = state.store.credentials_by_id(id).await? else {
        return Err(unauthenticated("the user no longer exists"));
    };
    let hash = credentials.password_hash;
    let new_hash = hashing(&state.executor, move || {
        password::verify(&current, &hash).then(|| password::hash(&new))
    })
    .await?;
    let Some(new_hash) = new_hash else {
        return Err(Problem::validation(vec![FieldError::new(
            "current_password",
            "wrong",
            "is not the user's current password",
        )]));
    };
    limiter.succeeded(name, address);
    let keep = caller.session.as_ref().map(|s| s.id.as_str());
    state
        .store
        .set_password_by(id, &new_hash, keep, Some((&who, &caller.actor.clinic)))
        .await?;
    Ok(audited(StatusCode::NO_CONTENT.into_response()))
}

/// Redeems the one-time setup link `exofit serve` printed: creates the clinic's first admin
/// and signs them in.
#[utoipa::path(post, operation_id = "set_up_admin", path = "/auth/setup", tag = "auth",
    request_body(content = Setup, content_type = "application/json"),
    responses(
        (status = 200, description = "The admin exists and is signed in (cookies as for sign-in)",
            body = SignedIn, headers(
            ("Set-Cookie" = String, description = "`exofit_session` and `exofit_csrf`"))),
        (status = 400, response = BadRequest),
        (status = 401, description = "The setup link is unknown, already used or expired",
            body = ProblemBody, content_type = "application/problem+json", headers(
            ("WWW-Authenticate" = String, description = "`Bearer`"))),
        (status = 409, response = Conflict),
        (status = 413, response = PayloadTooLarge),
        (status = 415, response = UnsupportedMediaType),
        (status = 422, response = Validation),
    ))]
pub async fn setup(
    State(state): State<AppState>,
    ClientAddr(address): ClientAddr,
    headers: HeaderMap,
    JsonObject(body): JsonObject,
) -> Result<Response, Problem> {
    let mut fields = Fields::new(body, &["setup_token", "name", "password"]);
    let token = password_field(&mut fields, "setup_token");
    let name = name_field(&mut fields, "name");
    let password = new_password_field(&mut fields, "password");
    fields.finish()?;
    let (Some(token), Some(name), Some(password)) = (token, name, password) else {
        unreachable!("finish refuses a body without every field")
    };
    let invalid = || unauthenticated("the setup link is unknown, already used or expired");
    if !state.store.setup_link_usable(&token).await? {
        return Err(invalid());
    }
    let hash = hashing(&state.executor, move || password::hash(&password)).await?;
    // The store names the new admin as the row's actor.
    let who = crate::http::extract::clinic::caller_from(None, &headers, address);
    let redeemed = state
        .store
        .redeem_setup_link(&token, &name, &hash, state.accounts.limits, Some(&who))
        .await?;
    let Some((user, session)) = redeemed else {
        return Err(invalid());
    };
    Ok(audited(signed_in(&state, &user, &session).await?))
}

/// The clinic's users.
#[utoipa::path(get, operation_id = "list_users", path = "/users", tag = "users",
    responses((status = 200, description = "The clinic's users, oldest first", body = UserList)))]
pub async fn list_users(
    State(state): State<AppState>,
    gate_actor: Option<Extension<Actor>>,
    headers: HeaderMap,
) -> Result<Response, Problem> {
    let actor = admin(&state, gate_actor, &headers).await?;
    let items = state.store.users(&actor.clinic).await?;
    Ok(Json(UserList { items }).into_response())
}

/// Adds a user to the clinic.
#[utoipa::path(post, operation_id = "create_user", path = "/users", tag = "users",
    request_body(content = NewUser, content_type = "application/json"),
    responses(
        (status = 201, description = "Created", body = UserRow),
        (status = 400, response = BadRequest),
        (status = 409, response = Conflict),
        (status = 413, response = PayloadTooLarge),
        (status = 415, response = UnsupportedMediaType),
        (status = 422, response = Validation),
    ))]
pub async fn create_user(
    State(state): State<AppState>,
    gate_actor: Option<Extension<Actor>>,
    who: AuditCaller,
    headers: HeaderMap,
    JsonObject(body): JsonObject,
) -> Result<Response, Problem> {
    let actor = admin(&state, gate_actor, &headers).await?;
    let mut fields = Fields::new(body, &["name", "role", "password"]);
    let name = name_field(&mut fields, "name");
    let role = role_field(&mut fields);
    let password = new_password_field(&mut fields, "password");
    fields.finish()?;
    let (Some(name), Some(role), Some(password)) = (name, role, password) else {
        unreachable!("finish refuses a body without every field")
    };
    let hash = hashing(&state.executor, move || password::hash(&password)).await?;
    let id = state
        .store
        .create_user_by(&actor.clinic, &name, role, &hash, Some(&who))
        .await?;
    let user = state
        .store
        .credentials_by_id(&id)
        .await?
        .ok_or_else(|| Problem::internal("a user just created is not found"))?
        .user;
    Ok(audited((StatusCode::CREATED, Json(user)).into_response()))
}

/// The clinic's API tokens (never their secrets).
#[utoipa::path(get, operation_id = "list_tokens", path = "/tokens", tag = "tokens",
    responses((status = 200, description = "The clinic's tokens, oldest first, revoked and \
        expired ones included", body = TokenList)))]
pub async fn list_tokens(
    State(state): State<AppState>,
    gate_actor: Option<Extension<Actor>>,
    headers: HeaderMap,
) -> Result<Response, Problem> {
    let actor = admin(&state, gate_actor, &headers).await?;
    let items = state.store.tokens(Some(&actor.clinic)).await?;
    Ok(Json(TokenList { items }).into_response())
}

/// Makes an API token of the clinic; its secret is in this answer only.
#[utoipa::path(post, operation_id = "create_token", path = "/tokens", tag = "tokens",
    request_body(content = NewTokenBody, content_type = "application/json"),
    responses(
        (status = 201, description = "Created: the secret is shown once", body = CreatedToken),
        (status = 400, response = BadRequest),
        (status = 413, response = PayloadTooLarge),
        (status = 415, response = UnsupportedMediaType),
        (status = 422, response = Validation),
    ))]
pub async fn create_token(
    State(state): State<AppState>,
    gate_actor: Option<Extension<Actor>>,
    who: AuditCaller,
    headers: HeaderMap,
    JsonObject(body): JsonObject,
) -> Result<Response, Problem> {
    let actor = admin(&state, gate_actor, &headers).await?;
    let mut fields = Fields::new(body, &["name", "role", "expires_days"]);
    let name = name_field(&mut fields, "name");
    let role = role_field(&mut fields);
    let expires_days = match fields.integer("expires_days") {
        Patch::Set(days) if (1..=MAX_EXPIRES_DAYS).contains(&days) => u32::try_from(days).ok(),
        Patch::Set(days) => {
            fields.error(
                "expires_days",
                "out_of_range",
                format!("{days} is outside 1-{MAX_EXPIRES_DAYS} days (leave it out for a token that never expires)"),
            );
            None
        }
        Patch::Null | Patch::Absent => None,
    };
    fields.finish()?;
    let (Some(name), Some(role)) = (name, role) else {
        unreachable!("finish refuses a body without name and role")
    };
    let new = state
        .store
        .create_token_by(&actor.clinic, &name, role, expires_days, Some(&who))
        .await?;
    let token = state
        .store
        .tokens(Some(&actor.clinic))
        .await?
        .into_iter()
        .find(|t| t.id == new.id)
        .ok_or_else(|| Problem::internal("a token just created is not found"))?;
    Ok(audited(
        (
            StatusCode::CREATED,
            Json(CreatedToken {
                token,
                secret: new.secret,
            }),
        )
            .into_response(),
    ))
}

/// Revokes an API token of the clinic (at once: its next request is 401).
#[utoipa::path(delete, operation_id = "revoke_token", path = "/tokens/{token_id}", tag = "tokens",
    params(("token_id" = String, Path, description = "The token's id (not its secret)")),
    responses(
        (status = 204, description = "Revoked (or already revoked)"),
        (status = 404, response = NotFound),
    ))]
pub async fn revoke_token(
    State(state): State<AppState>,
    gate_actor: Option<Extension<Actor>>,
    who: AuditCaller,
    headers: HeaderMap,
    Path(id): Path<String>,
) -> Result<Response, Problem> {
    let actor = admin(&state, gate_actor, &headers).await?;
    let revoked = state
        .store
        .revoke_token_by(Some(&actor.clinic), &id, Some(&who))
        .await?;
    if revoked {
        Ok(audited(StatusCode::NO_CONTENT.into_response()))
    } else {
        Err(Problem::not_found("token"))
    }
}
