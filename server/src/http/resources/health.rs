//! `GET /healthz` (the process answers) and `GET /readyz` (the database answers and every
//! migration is applied: 503 with the reason otherwise).

use axum::Json;
use axum::extract::State;
use axum::response::{IntoResponse, Response};
use serde::Serialize;

use crate::http::AppState;
use crate::http::problem::{Kind, Problem};

/// `/healthz`'s answer.
#[derive(Debug, Serialize, utoipa::ToSchema)]
#[schema(example = json!({"status": "ok"}))]
pub struct Health {
    /// Always `ok`.
    status: &'static str,
}

/// `/readyz`'s answer.
#[derive(Debug, Serialize, utoipa::ToSchema)]
#[schema(example = json!({"status": "ready", "sqlite_version": "3.50.4"}))]
pub struct Ready {
    /// Always `ready`.
    status: &'static str,
    sqlite_version: String,
}

/// The process is up.
#[utoipa::path(get, operation_id = "healthz", path = "/healthz", tag = "health",
    responses((status = 200, description = "Up", body = Health)))]
pub async fn healthz() -> Response {
    Json(Health { status: "ok" }).into_response()
}

/// The database answers and every migration is applied (503 with the reason otherwise).
#[utoipa::path(get, operation_id = "readyz", path = "/readyz", tag = "health",
    responses((status = 200, description = "Ready", body = Ready)))]
pub async fn readyz(State(state): State<AppState>) -> Result<Response, Problem> {
    state
        .store
        .ready()
        .await
        .map_err(|reason| Problem::new(Kind::Unavailable, reason))?;
    Ok(Json(Ready {
        status: "ready",
        sqlite_version: state.store.sqlite_version().to_string(),
    })
    .into_response())
}
