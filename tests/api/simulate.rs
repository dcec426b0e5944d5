//! `POST /api/v1/simulate`: the same JSON as `exofit simulate --format json` for the same
//! settings, and each refusal naming its field with the kinematics error's code.

use serde_json::{Value, json};

use crate::support::{
    SWEEP_FLAGS, cli_json, error_fields, problem, sorted_error_fields, spawn_app, validation,
};

const SIMULATE: &str = "/api/v1/simulate";

/// What `exofit simulate ARGS --format json` prints, parsed; or its exit status and stderr.
fn cli(args: &[&str]) -> Result<Value, (Option<i32>, String)> {
    cli_json("simulate", args)
}

#[tokio::test]
async fn the_sweep_is_what_the_command_line_prints_for_the_same_settings() {
    let app = spawn_app().await;
    for (body, args) in [
        (json!({}), vec![]),
        (
            json!({"geometry": {"FG": 100, "HI": 160.5}, "samples": 24, "crank_speed": -3.5,
                   "side": "right"}),
            SWEEP_FLAGS.to_vec(),
        ),
        (
            json!({"samples": 2, "crank_speed": 0, "side": "left"}),
            vec!["--samples", "2", "--crank-speed", "0"],
        ),
    ] {
        let response = app.post_json(SIMULATE, &body).await;
        assert_eq!(response.status(), 200, "{body}");
        assert_eq!(response.headers()["content-type"], "application/json");
        let api: Value = response.json().await.unwrap();
        let expected = cli(&args).expect("the command line sweeps it");
        assert_eq!(api, expected, "{body}");
    }
    // The defaults are the command line's: 360 samples of the reference design, left leg.
    let default: Value = app
        .post_json(SIMULATE, &json!({}))
        .await
        .json()
        .await
        .unwrap();
    assert_eq!(default["samples"].as_array().unwrap().len(), 360);
    assert_eq!(default["side"], "left");
    assert_eq!(default["crank_speed_rad_s"], -2.0);
    assert_eq!(default["geometry"]["FG"], 90.0);
    // Sample 60 of 360 is crank 60: MECHANISM.md's table row.
    let s = &default["samples"][60];
    assert_eq!(s["crank_deg"], 60.0);
    assert!((s["hip_flexion_deg"].as_f64().unwrap() - 9.076).abs() < 1e-3);
    assert!((s["knee_flexion_deg"].as_f64().unwrap() - 36.969).abs() < 1e-3);
}

#[tokio::test]
async fn a_geometry_that_cannot_assemble_is_a_422_naming_the_dyads_and_crank_ranges() {
    let app = spawn_app().await;
    let body = validation(
        app.post_json(SIMULATE, &json!({"geometry": {"AB": 30}}))
            .await,
    )
    .await;
    assert_eq!(error_fields(&body), ["geometry"]);
    let error = &body["errors"][0];
    assert_eq!(error["code"], "assembly", "{body}");
    assert_eq!(error["side"], "left");
    let failures = error["failures"].as_array().unwrap();
    assert_eq!(failures.len(), 2, "{body}");
    // The first failing range of dyad G, as the command line prints it (one decimal).
    let range = &failures[0]["ranges"][0];
    let from = range["from_deg"].as_f64().unwrap();
    let to = range["to_deg"].as_f64().unwrap();
    let (code, stderr) = cli(&["--set", "AB=30"]).unwrap_err();
    assert_eq!(code, Some(2));
    assert!(
        stderr.contains(&format!(
            "dyad G (bar DG meets femur at FG) fails for crank angles {from:.1}..{to:.1} deg"
        )),
        "{stderr}\n{body}"
    );
    // The same sentence in both front ends.
    assert!(
        stderr.contains(error["message"].as_str().unwrap()),
        "{stderr}\n{body}"
    );
}

#[tokio::test]
async fn each_bad_setting_is_named_with_the_kinematics_code() {
    let app = spawn_app().await;
    for (body, field, code) in [
        (json!({"samples": 1}), "samples", "too_few_samples"),
        (json!({"samples": 36_001}), "samples", "too_many_samples"),
        (json!({"samples": -4}), "samples", "wrong_type"),
        (json!({"samples": 2.5}), "samples", "wrong_type"),
        (
            json!({"crank_speed": 1e4}),
            "crank_speed",
            "crank_speed_out_of_range",
        ),
        (json!({"crank_speed": "fast"}), "crank_speed", "wrong_type"),
        (json!({"side": "both"}), "side", "invalid"),
        (
            json!({"geometry": {"FG": 500}}),
            "geometry.FG",
            "attachment_beyond_link",
        ),
        (
            json!({"geometry": {"AB": -1}}),
            "geometry.AB",
            "not_positive",
        ),
        (
            json!({"geometry": {"BD": 40}}),
            "geometry.BD",
            "coupler_too_short",
        ),
        (
            json!({"geometry": {"fg": 100}}),
            "geometry.fg",
            "unknown_dimension",
        ),
        (json!({"geometry": [1, 2]}), "geometry", "wrong_type"),
        (json!({"sampels": 10}), "sampels", "unknown_field"),
    ] {
        let answer = validation(app.post_json(SIMULATE, &body).await).await;
        assert_eq!(error_fields(&answer), [field], "{body}: {answer}");
        assert_eq!(answer["errors"][0]["code"], code, "{body}: {answer}");
    }
    // A kinematics error keeps its fields: the dimension and the value refused.
    let answer = validation(
        app.post_json(SIMULATE, &json!({"geometry": {"AB": -1}}))
            .await,
    )
    .await;
    assert_eq!(answer["errors"][0]["dimension"], "AB");
    assert_eq!(answer["errors"][0]["value"], -1.0);
    // Several at once.
    let answer = validation(
        app.post_json(
            SIMULATE,
            &json!({"side": 1, "geometry": {"XY": 1}, "speed": 2}),
        )
        .await,
    )
    .await;
    let fields = sorted_error_fields(&answer);
    assert_eq!(fields, ["geometry.XY", "side", "speed"]);
}

#[tokio::test]
async fn bodies_too_large_not_json_or_malformed_and_other_methods_are_refused() {
    let app = spawn_app().await;
    let huge = json!({"geometry": {}, "padding": "x".repeat(1024 * 1024)});
    problem(
        app.post_json(SIMULATE, &huge).await,
        413,
        "payload-too-large",
    )
    .await;
    let response = app
        .client
        .post(app.url(SIMULATE))
        .header("content-type", "text/plain")
        .body("{}")
        .send()
        .await
        .unwrap();
    problem(response, 415, "unsupported-media-type").await;
    let response = app
        .client
        .post(app.url(SIMULATE))
        .header("content-type", "application/json")
        .body("{\"samples\": }")
        .send()
        .await
        .unwrap();
    problem(response, 400, "bad-request").await;
    let body = validation(app.post_json(SIMULATE, &json!([])).await).await;
    assert_eq!(error_fields(&body), ["body"]);
    let response = app.get(SIMULATE).await;
    assert_eq!(response.headers()["allow"], "POST");
    problem(response, 405, "method-not-allowed").await;
}

#[tokio::test]
async fn the_largest_sweep_is_answered_whole() {
    let app = spawn_app().await;
    let response = app
        .post_json(SIMULATE, &json!({"samples": 36_000, "side": "right"}))
        .await;
    assert_eq!(response.status(), 200);
    let sweep: Value = response.json().await.unwrap();
    let samples = sweep["samples"].as_array().unwrap();
    assert_eq!(samples.len(), 36_000);
    // Sample k is at 360 k / N degrees: 0.01 degree apart.
    assert_eq!(samples[1].get("crank_deg"), Some(&json!(0.01)));
    assert_eq!(samples[35_999]["crank_deg"], 359.99);
}
