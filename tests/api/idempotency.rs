//! `Idempotency-Key` on the creates: a retry replays the first answer and creates nothing,
//! another body with the key is 422, routes are independent, malformed keys are 400, a key
//! being used answers 409, and the answers survive a restart.

use exofit::http::AppConfig;
use exofit::store::{Claim, ClinicId, Store};
use reqwest::Response;
use serde_json::{Value, json};

use crate::support::{
    TestApp, error_fields, fixture, location, problem, read, spawn_app, spawn_app_in, validation,
};

const KEY: &str = "5f0c2a54-3f4e-4d0b-9a57-0d7d6c1e4b21";

async fn post_with_key(app: &TestApp, path: &str, key: &str, body: &Value) -> Response {
    app.client
        .post(app.url(path))
        .header("idempotency-key", key)
        .json(body)
        .send()
        .await
        .unwrap()
}

/// Status, Location, ETag, content type and body of an answer.
async fn answer(response: Response) -> (u16, Option<String>, Option<String>, String, String) {
    let header = |name: &str| {
        response
            .headers()
            .get(name)
            .map(|v| v.to_str().unwrap().to_string())
    };
    let (location, etag, content_type) =
        (header("location"), header("etag"), header("content-type"));
    let status = response.status().as_u16();
    (
        status,
        location,
        etag,
        content_type.unwrap_or_default(),
        response.text().await.unwrap(),
    )
}

async fn count(app: &TestApp, path: &str) -> usize {
    let list: Value = app.get_json(path).await;
    list["items"].as_array().unwrap().len()
}

#[tokio::test]
async fn a_retry_with_the_key_replays_the_first_answer_and_creates_nothing() {
    let app = spawn_app().await;
    let body = json!({"identifier": "P-1", "display_name": "First"});
    let first = post_with_key(&app, "/api/v1/patients", KEY, &body).await;
    assert_eq!(first.status(), 201);
    assert!(first.headers().get("idempotent-replayed").is_none());
    let first = answer(first).await;
    for _ in 0..2 {
        let retry = post_with_key(&app, "/api/v1/patients", KEY, &body).await;
        assert_eq!(retry.headers().get("idempotent-replayed").unwrap(), "true");
        assert_eq!(answer(retry).await, first);
    }
    assert_eq!(count(&app, "/api/v1/patients").await, 1);
    // Without a key the same body is a new request: the identifier is taken.
    problem(
        app.post_json("/api/v1/patients", &body).await,
        409,
        "conflict",
    )
    .await;
}

#[tokio::test]
async fn a_4xx_answer_is_replayed_too() {
    let app = spawn_app().await;
    let bad = json!({"identifier": "P-1", "height_m": 172});
    let first = answer(post_with_key(&app, "/api/v1/patients", KEY, &bad).await).await;
    assert_eq!(first.0, 422);
    let retry = answer(post_with_key(&app, "/api/v1/patients", KEY, &bad).await).await;
    assert_eq!(retry, first);
    assert_eq!(count(&app, "/api/v1/patients").await, 0);
}

#[tokio::test]
async fn the_key_with_another_body_is_422_naming_the_header() {
    let app = spawn_app().await;
    let first = post_with_key(&app, "/api/v1/patients", KEY, &json!({"identifier": "P-1"})).await;
    assert_eq!(first.status(), 201);
    let other = post_with_key(&app, "/api/v1/patients", KEY, &json!({"identifier": "P-2"})).await;
    let body = validation(other).await;
    assert_eq!(error_fields(&body), ["Idempotency-Key"]);
    assert!(body["detail"].as_str().unwrap().contains("Idempotency-Key"));
    assert_eq!(count(&app, "/api/v1/patients").await, 1);
}

#[tokio::test]
async fn the_same_key_on_another_route_is_another_key() {
    let app = spawn_app().await;
    let patient = post_with_key(&app, "/api/v1/patients", KEY, &json!({"identifier": "P-1"})).await;
    assert_eq!(patient.status(), 201);
    let patient = location(&patient);
    let sessions = format!("{patient}/sessions");
    let session = post_with_key(&app, &sessions, KEY, &json!({"date": "2026-03-14"})).await;
    assert_eq!(session.status(), 201);
    assert!(session.headers().get("idempotent-replayed").is_none());
    assert_eq!(count(&app, &sessions).await, 1);
    // Another patient's sessions are another route as well.
    let other = app.create_patient("P-2").await;
    let other_sessions = format!("{other}/sessions");
    let session = post_with_key(&app, &other_sessions, KEY, &json!({"date": "2026-03-14"})).await;
    assert_eq!(session.status(), 201);
    assert!(session.headers().get("idempotent-replayed").is_none());
}

#[tokio::test]
async fn an_upload_retried_with_its_key_is_replayed_not_a_duplicate() {
    let app = spawn_app().await;
    let session = app.create_session("P-1").await;
    let bytes = read(&fixture("winter2009/sagittal_angles.csv"));
    let upload = |query: &'static str| {
        app.client
            .post(app.url(&format!("{session}/recordings?{query}")))
            .header("content-type", "application/octet-stream")
            .header("idempotency-key", KEY)
            .body(bytes.clone())
            .send()
    };
    let query = "filename=sagittal_angles.csv&map=hip_flex_filt6Hz_deg%3Dhip_flexion_right&map=knee_flex_filt6Hz_deg%3Dknee_flexion_right";
    let first = answer(upload(query).await.unwrap()).await;
    assert_eq!(first.0, 201, "{}", first.4);
    // Without the key the same bytes would be 409 (a duplicate in the session).
    assert_eq!(answer(upload(query).await.unwrap()).await, first);
    assert_eq!(count(&app, &format!("{session}/recordings")).await, 1);
    // The same bytes with other options (the query) are another request.
    let other = upload("filename=other.csv").await.unwrap();
    assert_eq!(error_fields(&validation(other).await), ["Idempotency-Key"]);
}

#[tokio::test]
async fn malformed_keys_are_400_and_create_nothing() {
    let app = spawn_app().await;
    let body = json!({"identifier": "P-1"});
    let long = "k".repeat(256);
    for key in [b"".as_slice(), b"   ", long.as_bytes(), b"caf\xc3\xa9"] {
        let response = app
            .client
            .post(app.url("/api/v1/patients"))
            .header(
                "idempotency-key",
                reqwest::header::HeaderValue::from_bytes(key).unwrap(),
            )
            .json(&body)
            .send()
            .await
            .unwrap();
        let problem = problem(response, 400, "bad-request").await;
        assert_eq!(error_fields(&problem), ["Idempotency-Key"], "{key:?}");
    }
    let twice = app
        .client
        .post(app.url("/api/v1/patients"))
        .header("idempotency-key", "a")
        .header("idempotency-key", "b")
        .json(&body)
        .send()
        .await
        .unwrap();
    problem(twice, 400, "bad-request").await;
    assert_eq!(count(&app, "/api/v1/patients").await, 0);
    // The longest key is fine.
    let longest = "k".repeat(255);
    assert_eq!(
        post_with_key(&app, "/api/v1/patients", &longest, &body)
            .await
            .status(),
        201
    );
}

#[tokio::test]
async fn a_key_whose_first_request_still_runs_is_409_with_retry_after() {
    let app = spawn_app().await;
    // A second handle on the server's database plays the first request, still running: it
    // holds the key's claim.
    let store = Store::open(&app.dir.path().join("exofit.db"))
        .await
        .unwrap();
    let clinic = ClinicId::default_clinic();
    // Keys are the caller's own (issue 19): the claim of the test's own token.
    let route = format!("POST /api/v1/patients as token:{}", app.token_id);
    let route = route.as_str();
    let claim = store
        .claim_idempotency_key(&clinic, route, KEY, &[0; 32])
        .await
        .unwrap();
    assert_eq!(claim, Claim::Claimed);
    let body = json!({"identifier": "P-1"});
    let busy = post_with_key(&app, "/api/v1/patients", KEY, &body).await;
    assert_eq!(
        busy.headers()
            .get("retry-after")
            .map(|v| v.to_str().unwrap()),
        Some("1"),
        "{busy:?}"
    );
    problem(busy, 409, "conflict").await;
    assert_eq!(count(&app, "/api/v1/patients").await, 0);
    // The first request failed (a 5xx releases its key): a retry now runs.
    store
        .release_idempotency_key(&clinic, route, KEY)
        .await
        .unwrap();
    let retry = post_with_key(&app, "/api/v1/patients", KEY, &body).await;
    assert_eq!(retry.status(), 201);
    assert_eq!(count(&app, "/api/v1/patients").await, 1);
    store.close().await;
}

#[tokio::test]
async fn answers_survive_a_restart_and_unfinished_claims_do_not() {
    let app = spawn_app().await;
    let body = json!({"identifier": "P-1"});
    let first = answer(post_with_key(&app, "/api/v1/patients", KEY, &body).await).await;
    assert_eq!(first.0, 201);
    // A claim left by a request a crash interrupted.
    let store = Store::open(&app.dir.path().join("exofit.db"))
        .await
        .unwrap();
    let route = "POST /api/v1/profiles";
    store
        .claim_idempotency_key(&ClinicId::default_clinic(), route, KEY, &[0; 32])
        .await
        .unwrap();
    store.close().await;
    // The same client after the restart (the harness makes a new token for a new server).
    let token = app.token.clone();
    let dir = app.stop().await;
    let mut app = spawn_app_in(dir, AppConfig::default()).await;
    app.client = crate::support::client_with(Some(&token));
    let retry = post_with_key(&app, "/api/v1/patients", KEY, &body).await;
    assert_eq!(retry.headers().get("idempotent-replayed").unwrap(), "true");
    assert_eq!(answer(retry).await, first);
    assert_eq!(count(&app, "/api/v1/patients").await, 1);
    // The interrupted claim is gone: the key is free on its route (a 422 of the profile's own
    // validation, not a 409).
    let profile = post_with_key(&app, "/api/v1/profiles", KEY, &json!({})).await;
    assert_ne!(profile.status(), 409);
}
