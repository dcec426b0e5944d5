//! Sessions under a patient: the same rules as patients.

use serde_json::{Value, json};

use crate::support::{
    error_fields, etag, location, problem, sorted_error_fields, spawn_app, strings_of, validation,
};

#[tokio::test]
async fn a_session_is_created_under_its_patient_listed_changed_and_deleted() {
    let app = spawn_app().await;
    let patient = app.create_patient("P1").await;
    let given = json!({
        "date": "2026-02-28", "clinician": "Dr. Okafor", "height_m": 1.31,
        "mass_kg": 28, "thigh_mm": 310, "shank_mm": 300, "notes": "after surgery"
    });
    let response = app.post_json(&format!("{patient}/sessions"), &given).await;
    assert_eq!(response.status(), 201);
    let path = location(&response);
    let created: Value = response.json().await.unwrap();
    assert_eq!(
        path,
        format!("/api/v1/sessions/{}", created["id"].as_str().unwrap())
    );
    assert_eq!(
        created["patient_id"].as_str().unwrap(),
        patient.rsplit('/').next().unwrap()
    );
    assert_eq!(created["date"], "2026-02-28");
    assert_eq!(created["mass_kg"], 28.0);

    let second = app
        .post_json(
            &format!("{patient}/sessions"),
            &json!({"date": "2026-03-28"}),
        )
        .await;
    assert_eq!(second.status(), 201);
    let list: Value = app.get_json(&format!("{patient}/sessions")).await;
    let dates: Vec<&str> = strings_of(&list["items"], "date");
    assert_eq!(dates, ["2026-02-28", "2026-03-28"]);
    assert_eq!(list["next_cursor"], Value::Null);

    let read = app.get(&path).await;
    assert_eq!(etag(&read), "\"1\"");
    let patched = app
        .patch_json(
            &path,
            &json!({"height_m": 1.33, "notes": null}),
            Some("\"1\""),
        )
        .await;
    assert_eq!(patched.status(), 200);
    assert_eq!(etag(&patched), "\"2\"");
    let patched: Value = patched.json().await.unwrap();
    assert_eq!(patched["height_m"], 1.33);
    assert_eq!(patched["notes"], Value::Null);
    assert_eq!(patched["clinician"], "Dr. Okafor");
    problem(
        app.patch_json(&path, &json!({"height_m": 1.4}), Some("\"1\""))
            .await,
        412,
        "precondition-failed",
    )
    .await;

    assert_eq!(app.delete(&path, Some("\"2\"")).await.status(), 204);
    problem(app.get(&path).await, 410, "gone").await;
    let list: Value = app.get_json(&format!("{patient}/sessions")).await;
    assert_eq!(list["items"].as_array().unwrap().len(), 1);
}

#[tokio::test]
async fn a_session_needs_a_real_date_and_plausible_measurements() {
    let app = spawn_app().await;
    let patient = app.create_patient("P1").await;
    let sessions = format!("{patient}/sessions");
    let body = validation(app.post_json(&sessions, &json!({})).await).await;
    assert_eq!(error_fields(&body), ["date"]);
    let body = validation(
        app.post_json(
            &sessions,
            &json!({"date": "2026-02-30", "height_m": 131, "shank_mm": 30, "visit": 2}),
        )
        .await,
    )
    .await;
    let fields = sorted_error_fields(&body);
    assert_eq!(fields, ["date", "height_m", "shank_mm", "visit"]);
    let shank = body["errors"]
        .as_array()
        .unwrap()
        .iter()
        .find(|e| e["field"] == "shank_mm")
        .unwrap()["message"]
        .as_str()
        .unwrap()
        .to_string();
    assert!(shank.contains("centimetres"), "{shank}");
}

#[tokio::test]
async fn a_session_of_an_unknown_patient_is_404() {
    let app = spawn_app().await;
    let patient = "/api/v1/patients/6a0b7c1d-2e3f-4a5b-8c6d-7e8f9a0b1c2d";
    problem(
        app.post_json(
            &format!("{patient}/sessions"),
            &json!({"date": "2026-01-01"}),
        )
        .await,
        404,
        "not-found",
    )
    .await;
    problem(
        app.get("/api/v1/sessions/6a0b7c1d-2e3f-4a5b-8c6d-7e8f9a0b1c2d")
            .await,
        404,
        "not-found",
    )
    .await;
}
