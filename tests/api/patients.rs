//! Patients: create, read, list and search, merge patch with ETag / If-Match, soft delete.

use serde_json::{Value, json};

use crate::support::{
    error_fields, etag, location, problem, sorted_error_fields, spawn_app, validation,
};

#[tokio::test]
async fn a_created_patient_answers_201_with_location_etag_and_reads_back() {
    let app = spawn_app().await;
    let given = json!({
        "identifier": "MRN-0042",
        "display_name": "Ada L.",
        "birth_year": 2012,
        "sex": "female",
        "height_m": 1.52,
        "mass_kg": 41.5,
        "thigh_mm": 370,
        "shank_mm": 365.5,
        "notes": "first visit\nwalks on toes"
    });
    let response = app.post_json("/api/v1/patients", &given).await;
    assert_eq!(response.status(), 201);
    let path = location(&response);
    assert_eq!(etag(&response), "\"1\"");
    let created: Value = response.json().await.unwrap();
    let id = created["id"].as_str().unwrap();
    assert_eq!(path, format!("/api/v1/patients/{id}"));
    // An opaque UUID v4, not a counter.
    assert_eq!(uuid_version(id), Some('4'), "{id}");
    for (field, value) in given.as_object().unwrap() {
        let expected = if field == "thigh_mm" {
            json!(370.0)
        } else {
            value.clone()
        };
        assert_eq!(created[field], expected, "{field}");
    }
    assert_eq!(created["version"], 1);
    assert!(created["created_at"].as_str().unwrap().ends_with('Z'));

    let read = app.get(&path).await;
    assert_eq!(read.status(), 200);
    assert_eq!(etag(&read), "\"1\"");
    assert_eq!(read.json::<Value>().await.unwrap(), created);
}

fn uuid_version(id: &str) -> Option<char> {
    let parts: Vec<&str> = id.split('-').collect();
    if parts.len() != 5 || id.len() != 36 {
        return None;
    }
    parts[2].chars().next()
}

#[tokio::test]
async fn a_height_in_centimetres_is_refused_with_the_hint_that_it_is_metres() {
    let app = spawn_app().await;
    let body = validation(
        app.post_json(
            "/api/v1/patients",
            &json!({"identifier": "P1", "height_m": 172, "thigh_mm": 0.42}),
        )
        .await,
    )
    .await;
    assert_eq!(error_fields(&body), ["height_m", "thigh_mm"]);
    let height = body["errors"][0]["message"].as_str().unwrap();
    assert!(
        height.contains("centimetres") && height.contains("1.72 m"),
        "{height}"
    );
    let thigh = body["errors"][1]["message"].as_str().unwrap();
    assert!(
        thigh.contains("metres") && thigh.contains("420 mm"),
        "{thigh}"
    );
    let list: Value = app.get_json("/api/v1/patients").await;
    assert_eq!(list["items"], json!([]), "nothing stored");
}

#[tokio::test]
async fn a_number_too_large_for_a_double_never_reaches_the_database() {
    let app = spawn_app().await;
    let response = app
        .client
        .post(app.url("/api/v1/patients"))
        .header("content-type", "application/json")
        .body(r#"{"identifier": "P1", "mass_kg": 1e999}"#)
        .send()
        .await
        .unwrap();
    problem(response, 400, "bad-request").await;
    let list: Value = app.get_json("/api/v1/patients").await;
    assert_eq!(list["items"], json!([]));
}

#[tokio::test]
async fn other_invalid_values_are_named() {
    let app = spawn_app().await;
    let body = validation(
        app.post_json(
            "/api/v1/patients",
            &json!({"identifier": "  ", "birth_year": 1850, "sex": "F", "mass_kg": 5000,
                    "display_name": "a\u{0007}b"}),
        )
        .await,
    )
    .await;
    let fields = sorted_error_fields(&body);
    assert_eq!(
        fields,
        ["birth_year", "display_name", "identifier", "mass_kg", "sex"]
    );
}

#[tokio::test]
async fn an_identifier_is_unique_within_the_clinic() {
    let app = spawn_app().await;
    app.create_patient("P1").await;
    let body = problem(
        app.post_json("/api/v1/patients", &json!({"identifier": "P1"}))
            .await,
        409,
        "conflict",
    )
    .await;
    assert_eq!(error_fields(&body), ["identifier"]);
}

#[tokio::test]
async fn the_list_searches_identifier_and_name_and_pages_with_a_cursor() {
    let app = spawn_app().await;
    for (identifier, name) in [
        ("MRN-001", "Ada Lovelace"),
        ("MRN-002", "Alan Turing"),
        ("X-100", "Grace Hopper"),
        ("MRN-003", "Edsger 50% Dijkstra"),
        ("X-101", "Barbara Liskov"),
    ] {
        let r = app
            .post_json(
                "/api/v1/patients",
                &json!({"identifier": identifier, "display_name": name}),
            )
            .await;
        assert_eq!(r.status(), 201);
    }
    let identifiers = |list: &Value| -> Vec<String> {
        list["items"]
            .as_array()
            .unwrap()
            .iter()
            .map(|p| p["identifier"].as_str().unwrap().to_string())
            .collect()
    };
    let search = |q: &str| {
        let app = &app;
        let q = q.to_string();
        async move {
            let r = app
                .client
                .get(app.url("/api/v1/patients"))
                .query(&[("q", q)])
                .send()
                .await
                .unwrap();
            assert_eq!(r.status(), 200);
            r.json::<Value>().await.unwrap()
        }
    };
    assert_eq!(
        identifiers(&search("mrn").await),
        ["MRN-001", "MRN-002", "MRN-003"]
    );
    assert_eq!(identifiers(&search("HOPPER").await), ["X-100"]);
    // A wildcard in q is a character, not a pattern.
    assert_eq!(identifiers(&search("50%").await), ["MRN-003"]);
    assert_eq!(identifiers(&search("_").await), Vec::<String>::new());

    // Pages of two: every patient once, oldest first, then no cursor.
    let mut seen = Vec::new();
    let mut path = "/api/v1/patients?limit=2".to_string();
    let mut pages = 0;
    loop {
        let page: Value = app.get_json(&path).await;
        pages += 1;
        assert!(page["items"].as_array().unwrap().len() <= 2);
        seen.extend(identifiers(&page));
        match page["next_cursor"].as_str() {
            Some(cursor) => path = format!("/api/v1/patients?limit=2&cursor={cursor}"),
            None => break,
        }
    }
    assert_eq!(pages, 3);
    assert_eq!(seen, ["MRN-001", "MRN-002", "X-100", "MRN-003", "X-101"]);
}

#[tokio::test]
async fn a_merge_patch_changes_only_what_it_names_and_bumps_the_etag() {
    let app = spawn_app().await;
    let created = app
        .post_json(
            "/api/v1/patients",
            &json!({"identifier": "P1", "notes": "old", "mass_kg": 40}),
        )
        .await;
    let path = location(&created);
    let response = app
        .patch_json(
            &path,
            &json!({"display_name": "Kim", "notes": null}),
            Some("\"1\""),
        )
        .await;
    assert_eq!(response.status(), 200);
    assert_eq!(etag(&response), "\"2\"");
    let patched: Value = response.json().await.unwrap();
    assert_eq!(patched["display_name"], "Kim");
    assert_eq!(patched["notes"], Value::Null);
    assert_eq!(patched["mass_kg"], 40.0);
    assert_eq!(patched["identifier"], "P1");
    assert_eq!(patched["version"], 2);
    assert_eq!(app.get(&path).await.json::<Value>().await.unwrap(), patched);

    // Without If-Match the change applies to the current version.
    let response = app.patch_json(&path, &json!({"mass_kg": 41}), None).await;
    assert_eq!(etag(&response), "\"3\"");
}

#[tokio::test]
async fn a_stale_if_match_is_412_and_changes_nothing() {
    let app = spawn_app().await;
    let path = app.create_patient("P1").await;
    let first = app
        .patch_json(&path, &json!({"display_name": "A"}), Some("\"1\""))
        .await;
    assert_eq!(first.status(), 200);
    // A second client still holding version 1.
    problem(
        app.patch_json(&path, &json!({"display_name": "B"}), Some("\"1\""))
            .await,
        412,
        "precondition-failed",
    )
    .await;
    problem(
        app.delete(&path, Some("\"1\"")).await,
        412,
        "precondition-failed",
    )
    .await;
    let now: Value = app.get_json(&path).await;
    assert_eq!(now["display_name"], "A");
    assert_eq!(now["version"], 2);
    // `*` and a list holding the current tag pass.
    let ok = app
        .patch_json(&path, &json!({"display_name": "C"}), Some("\"7\", \"2\""))
        .await;
    assert_eq!(ok.status(), 200);
    let ok = app
        .patch_json(&path, &json!({"display_name": "D"}), Some("*"))
        .await;
    assert_eq!(ok.status(), 200);
}

#[tokio::test]
async fn a_patch_is_validated_like_a_create() {
    let app = spawn_app().await;
    let path = app.create_patient("P1").await;
    let body = validation(
        app.patch_json(
            &path,
            &json!({"identifier": null, "height_m": 172, "hieght_m": 1.7}),
            None,
        )
        .await,
    )
    .await;
    let fields = sorted_error_fields(&body);
    assert_eq!(fields, ["height_m", "hieght_m", "identifier"]);
    let now: Value = app.get_json(&path).await;
    assert_eq!(now["version"], 1);
}

#[tokio::test]
async fn a_deleted_patient_is_gone_and_everything_under_it_too() {
    let app = spawn_app().await;
    let path = app.create_patient("P1").await;
    let session = app
        .post_json(&format!("{path}/sessions"), &json!({"date": "2026-01-05"}))
        .await;
    let session = location(&session);
    let response = app.delete(&path, Some("\"1\"")).await;
    assert_eq!(response.status(), 204);
    problem(app.get(&path).await, 410, "gone").await;
    problem(
        app.patch_json(&path, &json!({"notes": "x"}), None).await,
        410,
        "gone",
    )
    .await;
    problem(app.delete(&path, None).await, 410, "gone").await;
    problem(app.get(&format!("{path}/sessions")).await, 410, "gone").await;
    problem(
        app.post_json(&format!("{path}/sessions"), &json!({"date": "2026-01-06"}))
            .await,
        410,
        "gone",
    )
    .await;
    problem(app.get(&session).await, 410, "gone").await;
    problem(app.get(&format!("{session}/recordings")).await, 410, "gone").await;
    let list: Value = app.get_json("/api/v1/patients").await;
    assert_eq!(list["items"], json!([]));
    // The identifier is free again for a new patient.
    app.create_patient("P1").await;
}

#[tokio::test]
async fn an_unknown_patient_is_404() {
    let app = spawn_app().await;
    let path = "/api/v1/patients/3f1d8f0e-4b7a-4c2e-9a61-0c1f6f2b9d77";
    problem(app.get(path).await, 404, "not-found").await;
    problem(
        app.patch_json(path, &json!({}), None).await,
        404,
        "not-found",
    )
    .await;
    problem(app.delete(path, None).await, 404, "not-found").await;
    problem(app.get(&format!("{path}/sessions")).await, 404, "not-found").await;
}
