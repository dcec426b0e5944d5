//! `GET /healthz` (the process answers) and `GET /readyz` (the database answers and every
//! migration is applied: 503 with the reason otherwise).

use axum::Json;
use axum::extract::State;
use axum::response::{IntoResponse, Response};
use serde_json::json;

use super::AppState;
use super::problem::{Kind, Problem};

pub async fn healthz() -> Response {
    Json(json!({"status": "ok"})).into_response()
}

pub async fn readyz(State(state): State<AppState>) -> Result<Response, Problem> {
    state
        .store
        .ready()
        .await
        .map_err(|reason| Problem::new(Kind::Unavailable, reason))?;
    Ok(
        Json(json!({"status": "ready", "sqlite_version": state.store.sqlite_version()}))
            .into_response(),
    )
}
