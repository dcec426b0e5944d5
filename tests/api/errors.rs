//! Every error is problem+json: axum's own rejections, routing, limits, the time limit.

use std::time::Duration;

use exofit::http::AppConfig;
use serde_json::json;

use crate::support::{
    error_fields, problem, sorted_error_fields, spawn_app, spawn_app_in, validation,
};

#[tokio::test]
async fn an_unknown_route_is_a_404_problem() {
    let app = spawn_app().await;
    problem(app.get("/api/v1/nothing/here").await, 404, "not-found").await;
    problem(app.get("/no-such-page.html").await, 404, "not-found").await;
}

#[tokio::test]
async fn an_unknown_method_is_a_405_problem_with_allow() {
    let app = spawn_app().await;
    let response = app.put_empty("/api/v1/patients").await;
    let allow = response.headers()["allow"].to_str().unwrap().to_string();
    assert!(allow.contains("GET") && allow.contains("POST"), "{allow}");
    problem(response, 405, "method-not-allowed").await;
}

#[tokio::test]
async fn malformed_json_is_a_400_problem_naming_line_and_column() {
    let app = spawn_app().await;
    let response = app
        .client
        .post(app.url("/api/v1/patients"))
        .header("content-type", "application/json")
        .body("{\n  \"identifier\": \"P1\",\n  oops\n}")
        .send()
        .await
        .unwrap();
    let body = problem(response, 400, "bad-request").await;
    assert_eq!(body["errors"][0]["field"], "body");
    assert_eq!(body["errors"][0]["code"], "malformed_json");
    assert_eq!(body["errors"][0]["line"], 3);
    assert_eq!(body["errors"][0]["column"], 3);
}

#[tokio::test]
async fn a_body_that_is_not_json_by_its_content_type_is_a_415_problem() {
    let app = spawn_app().await;
    for content_type in [Some("text/plain"), None] {
        let mut request = app
            .client
            .post(app.url("/api/v1/patients"))
            .body(r#"{"identifier": "P1"}"#);
        if let Some(t) = content_type {
            request = request.header("content-type", t);
        }
        problem(request.send().await.unwrap(), 415, "unsupported-media-type").await;
    }
}

#[tokio::test]
async fn json_that_is_not_an_object_is_a_422_problem() {
    let app = spawn_app().await;
    let body = validation(app.post_json("/api/v1/patients", &json!(["P1"])).await).await;
    assert_eq!(error_fields(&body), ["body"]);
}

#[tokio::test]
async fn missing_mistyped_and_unknown_fields_are_each_named() {
    let app = spawn_app().await;
    let body = validation(
        app.post_json(
            "/api/v1/patients",
            &json!({"birth_year": "1980", "min_transmision_deg": 30, "mass_kg": 70}),
        )
        .await,
    )
    .await;
    let fields = sorted_error_fields(&body);
    assert_eq!(fields, ["birth_year", "identifier", "min_transmision_deg"]);
    let code = |field: &str| {
        body["errors"]
            .as_array()
            .unwrap()
            .iter()
            .find(|e| e["field"] == field)
            .unwrap()["code"]
            .clone()
    };
    assert_eq!(code("birth_year"), "wrong_type");
    assert_eq!(code("identifier"), "required");
    assert_eq!(code("min_transmision_deg"), "unknown_field");
}

#[tokio::test]
async fn a_json_body_over_1_mib_is_a_413_problem() {
    let app = spawn_app().await;
    let notes = "x".repeat(1024 * 1024);
    let response = app
        .post_json(
            "/api/v1/patients",
            &json!({"identifier": "P1", "notes": notes}),
        )
        .await;
    problem(response, 413, "payload-too-large").await;
    // Nothing was stored.
    let list: serde_json::Value = app.get_json("/api/v1/patients").await;
    assert_eq!(list["items"], json!([]));
}

#[tokio::test]
async fn bad_query_parameters_are_a_400_problem_naming_each() {
    let app = spawn_app().await;
    for (query, field) in [
        ("limit=0", "limit"),
        ("limit=101", "limit"),
        ("limit=ten", "limit"),
        ("cursor=not-a-cursor", "cursor"),
        ("serach=P1", "serach"),
        ("q=a&q=b", "q"),
    ] {
        let body = problem(
            app.get(&format!("/api/v1/patients?{query}")).await,
            400,
            "bad-request",
        )
        .await;
        assert_eq!(error_fields(&body), [field], "{query}");
    }
}

#[tokio::test]
async fn a_request_over_its_time_limit_is_a_503_problem() {
    // A limit that reading and analysing a few MiB of recording cannot meet.
    let config = AppConfig {
        request_timeout: Duration::from_millis(1),
        ..AppConfig::default()
    };
    let app = spawn_app_in(tempfile::tempdir().unwrap(), AppConfig::default()).await;
    let session = app.create_session("P1").await;
    let dir = app.stop().await;
    let app = spawn_app_in(dir, config).await;
    let mut csv = String::from("time,hip_flexion_right,knee_flexion_right\n");
    for i in 0..200_000 {
        let t = f64::from(i) / 1000.0;
        csv.push_str(&format!(
            "{t:.3},{:.3},{:.3}\n",
            20.0 * t.sin(),
            30.0 * t.cos()
        ));
    }
    let response = app.upload(&session, "", csv.into_bytes()).await;
    let body = problem(response, 503, "unavailable").await;
    assert!(
        body["detail"].as_str().unwrap().contains("time limit"),
        "{body}"
    );
}
