//! `POST /api/v1/dynamics`: the same JSON as `exofit dynamics --format json` for the same
//! settings, DYNAMICS.md's reference figures, and each refusal naming its field with the
//! kinematics error's code.

use serde_json::{Value, json};

use crate::support::{SWEEP_FLAGS, cli_json, error_fields, spawn_app, validation};

const DYNAMICS: &str = "/api/v1/dynamics";

/// What `exofit dynamics ARGS --format json` prints, parsed; or its exit status and stderr.
fn cli(args: &[&str]) -> Result<Value, (Option<i32>, String)> {
    cli_json("dynamics", args)
}

fn num(v: &Value) -> f64 {
    v.as_f64().unwrap_or_else(|| panic!("not a number: {v}"))
}

#[tokio::test]
async fn the_dynamics_are_what_the_command_line_prints_for_the_same_settings() {
    let app = spawn_app().await;
    for (body, args) in [
        (json!({"mass_kg": 75}), vec!["--mass-kg", "75"]),
        (
            json!({"mass_kg": 60.5, "geometry": {"FG": 100, "HI": 160.5}, "samples": 24,
                   "crank_speed": -3.5, "side": "right"}),
            [&["--mass-kg", "60.5"][..], &SWEEP_FLAGS].concat(),
        ),
        (
            json!({"mass_kg": 0, "samples": null, "side": null}),
            vec!["--mass-kg", "0"],
        ),
    ] {
        let response = app.post_json(DYNAMICS, &body).await;
        assert_eq!(response.status(), 200, "{body}");
        assert_eq!(response.headers()["content-type"], "application/json");
        let api: Value = response.json().await.unwrap();
        let expected = cli(&args).expect("the command line computes it");
        assert_eq!(api, expected, "{body}");
    }
}

#[tokio::test]
async fn a_75_kg_patient_at_2_rad_s_gives_the_reference_figures_said_to_be_for_an_unloaded_leg() {
    let app = spawn_app().await;
    let response = app
        .post_json(DYNAMICS, &json!({"mass_kg": 75, "crank_speed": -2}))
        .await;
    assert_eq!(response.status(), 200);
    let d: Value = response.json().await.unwrap();
    assert!(
        d["note"].as_str().unwrap().contains("unloaded leg"),
        "{}",
        d["note"]
    );
    assert_eq!(d["body_mass_kg"], 75.0);
    let samples = d["samples"].as_array().unwrap();
    assert_eq!(samples.len(), 360);
    // phi1 = 60 (sample 60 of 360): power, drive torque, both legs; joint forces at 240.
    let s = &samples[60];
    assert_eq!(s["crank_deg"], 60.0);
    assert!((num(&s["power_w"]) - 4.5856).abs() < 1e-3);
    assert!((num(&s["drive_torque_nm"]) - 2.2928).abs() < 1e-4);
    assert!((num(&s["both_legs_drive_torque_nm"]) - 0.0901).abs() < 1e-4);
    let f = &samples[240]["joint_forces_n"];
    for (joint, x, y) in [
        ("A", 92.91, -191.45),
        ("F", 100.83, -109.44),
        ("I", 24.11, 36.76),
    ] {
        assert!(
            (num(&f[joint][0]) - x).abs() < 0.01,
            "{joint}: {}",
            f[joint]
        );
        assert!(
            (num(&f[joint][1]) - y).abs() < 0.01,
            "{joint}: {}",
            f[joint]
        );
    }
    let summary = &d["summary"];
    assert!((num(&summary["peak_drive_torque_nm"]) - 2.4233).abs() < 1e-4);
    assert!((num(&summary["rms_drive_torque_nm"]) - 1.6542).abs() < 1e-4);
    assert!((num(&summary["peak_power_w"]) - 4.8465).abs() < 1e-3);
    assert!((num(&summary["positive_work_j"]) - 4.6302).abs() < 1e-3);
    assert!((num(&summary["negative_work_j"]) + 4.6302).abs() < 1e-3);
    assert!((num(&summary["both_legs_peak_drive_torque_nm"]) - 0.1427).abs() < 1e-4);
    assert_eq!(summary["max_joint_force_n"].as_object().unwrap().len(), 10);
}

#[tokio::test]
async fn a_geometry_that_cannot_assemble_is_a_422_as_for_simulate() {
    let app = spawn_app().await;
    let body = validation(
        app.post_json(DYNAMICS, &json!({"mass_kg": 75, "geometry": {"AB": 30}}))
            .await,
    )
    .await;
    let simulated = validation(
        app.post_json("/api/v1/simulate", &json!({"geometry": {"AB": 30}}))
            .await,
    )
    .await;
    assert_eq!(error_fields(&body), ["geometry"]);
    // The same error, word for word and field by field.
    assert_eq!(body["errors"], simulated["errors"]);
    assert_eq!(body["errors"][0]["code"], "assembly");
    let (code, stderr) = cli(&["--mass-kg", "75", "--set", "AB=30"]).unwrap_err();
    assert_eq!(code, Some(2));
    assert!(
        stderr.contains(body["errors"][0]["message"].as_str().unwrap()),
        "{stderr}\n{body}"
    );
}

#[tokio::test]
async fn each_bad_field_is_named_with_its_code() {
    let app = spawn_app().await;
    for (body, field, code) in [
        (json!({}), "mass_kg", "required"),
        (json!({"mass_kg": null}), "mass_kg", "required"),
        (json!({"mass_kg": "75"}), "mass_kg", "wrong_type"),
        (json!({"mass_kg": -1}), "mass_kg", "body_mass_out_of_range"),
        (json!({"mass_kg": 501}), "mass_kg", "body_mass_out_of_range"),
        (
            json!({"mass_kg": 75, "crank_speed": 0}),
            "crank_speed",
            "crank_at_rest",
        ),
        (
            json!({"mass_kg": 75, "crank_speed": 1e4}),
            "crank_speed",
            "crank_speed_out_of_range",
        ),
        (
            json!({"mass_kg": 75, "samples": 1}),
            "samples",
            "too_few_samples",
        ),
        (
            json!({"mass_kg": 75, "samples": 36_001}),
            "samples",
            "too_many_samples",
        ),
        (json!({"mass_kg": 75, "side": "both"}), "side", "invalid"),
        (
            json!({"mass_kg": 75, "geometry": {"FG": 500}}),
            "geometry.FG",
            "attachment_beyond_link",
        ),
        (json!({"mass_kg": 75, "mass": 75}), "mass", "unknown_field"),
    ] {
        let answer = validation(app.post_json(DYNAMICS, &body).await).await;
        assert_eq!(error_fields(&answer), [field], "{body}: {answer}");
        assert_eq!(answer["errors"][0]["code"], code, "{body}: {answer}");
    }
    // The crate's own fields come along: the mass refused.
    let answer = validation(app.post_json(DYNAMICS, &json!({"mass_kg": 600})).await).await;
    assert_eq!(answer["errors"][0]["body_mass_kg"], 600.0);
}

#[tokio::test]
async fn the_document_describes_the_route_its_body_and_its_answer() {
    let app = spawn_app().await;
    let doc: Value = app.get_json("/api/openapi.json").await;
    let op = &doc["paths"]["/api/v1/dynamics"]["post"];
    assert_eq!(op["operationId"], "dynamics");
    assert_eq!(op["x-required-role"], "clinician");
    let body = &op["requestBody"]["content"]["application/json"]["schema"]["$ref"];
    assert_eq!(body, "#/components/schemas/DynamicsBody");
    let schema = &doc["components"]["schemas"]["DynamicsBody"];
    assert_eq!(schema["required"], json!(["mass_kg"]));
    assert_eq!(
        op["responses"]["200"]["content"]["application/json"]["schema"]["$ref"],
        "#/components/schemas/Dynamics"
    );
    for status in ["400", "413", "415", "422"] {
        assert!(op["responses"][status].is_object(), "{status}");
    }
    let answer = &doc["components"]["schemas"]["Dynamics"];
    assert!(answer["properties"]["note"].is_object(), "{answer}");
}
