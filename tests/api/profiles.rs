//! Device profiles: the built-in `default` (read-only) and the clinic's own: create, read,
//! list with cursors, merge patch with If-Match, soft delete, names unique among live ones,
//! validation by the kinematics crate's rules (the same refusals as `exofit fit --profile`),
//! and nothing lost across a restart.

use exofit::http::AppConfig;
use serde_json::{Value, json};

use crate::support::{
    error_fields, etag, fixture, location, problem, sorted_error_fields, spawn_app, spawn_app_in,
    strings_of, validation,
};

const PROFILES: &str = "/api/v1/profiles";

/// The reference design of MECHANISM.md, as its table gives it.
fn reference_base() -> Value {
    json!({"AB": 12.5, "BC": 45.0, "BD": 82.0, "EC": 69.0, "DG": 250.0, "DI": 312.0,
           "FG": 90.0, "FH": 450.0, "HI": 150.0, "HM": 440.0, "Ax": 182.27, "Ay": -247.36,
           "Ex": 108.97, "Ey": -217.40})
}

fn slotted() -> Value {
    json!({
        "name": "Slotted frame",
        "base": {"FG": 100},
        "adjustable": [
            {"dimension": "FG", "min_mm": 60, "max_mm": 200, "step_mm": 5},
            {"dimension": "HI", "min_mm": 60, "max_mm": 300, "step_mm": 10}
        ]
    })
}

#[tokio::test]
async fn the_built_in_profile_is_first_readable_and_read_only() {
    let app = spawn_app().await;
    let response = app.get(&format!("{PROFILES}/default")).await;
    assert_eq!(response.status(), 200);
    // Version 2: the profile gained `motor_limits` (none stated).
    assert_eq!(etag(&response), "\"2\"");
    let built_in: Value = response.json().await.unwrap();
    assert_eq!(built_in["id"], "default");
    assert_eq!(built_in["built_in"], true);
    assert_eq!(built_in["version"], 2);
    assert_eq!(built_in["motor_limits"], Value::Null);
    assert_eq!(built_in["base"], reference_base());
    assert_eq!(
        built_in["name"],
        "reference design of Geonea & Rinderu 2019"
    );
    let adjustable: Vec<(String, f64, f64)> = built_in["adjustable"]
        .as_array()
        .unwrap()
        .iter()
        .map(|a| {
            (
                a["dimension"].as_str().unwrap().to_string(),
                a["min_mm"].as_f64().unwrap(),
                a["max_mm"].as_f64().unwrap(),
            )
        })
        .collect();
    assert_eq!(
        adjustable,
        [
            ("FG".into(), 60.0, 200.0),
            ("HI".into(), 60.0, 300.0),
            ("DG".into(), 200.0, 320.0),
            ("DI".into(), 250.0, 400.0)
        ]
    );
    for key in ["created_at", "updated_at"] {
        assert!(built_in[key].as_str().unwrap().ends_with('Z'), "{key}");
    }

    let list: Value = app.get_json(PROFILES).await;
    assert_eq!(list["items"], json!([built_in]));
    assert_eq!(list["next_cursor"], Value::Null);

    // 405 whatever the body, with Allow, saying it is built in.
    for response in [
        app.patch_json(&format!("{PROFILES}/default"), &json!({"name": "x"}), None)
            .await,
        app.client
            .patch(app.url(&format!("{PROFILES}/default")))
            .header("content-type", "text/plain")
            .body("x")
            .send()
            .await
            .unwrap(),
        app.delete(&format!("{PROFILES}/default"), Some("\"1\""))
            .await,
    ] {
        assert_eq!(response.headers()["allow"], "GET,HEAD");
        let body = problem(response, 405, "method-not-allowed").await;
        assert!(
            body["detail"].as_str().unwrap().contains("built in"),
            "{body}"
        );
    }
    let again: Value = app.get_json(&format!("{PROFILES}/default")).await;
    assert_eq!(again, built_in);
}

#[tokio::test]
async fn a_created_profile_is_whole_reads_back_and_lists_after_the_built_in() {
    let app = spawn_app().await;
    let response = app.post_json(PROFILES, &slotted()).await;
    assert_eq!(response.status(), 201);
    assert_eq!(etag(&response), "\"1\"");
    let path = location(&response);
    let created: Value = response.json().await.unwrap();
    let id = created["id"].as_str().unwrap();
    assert_eq!(path, format!("{PROFILES}/{id}"));
    assert_eq!(id.len(), 36, "{id}");
    assert_eq!(created["built_in"], false);
    assert_eq!(created["name"], "Slotted frame");
    assert_eq!(created["version"], 1);
    // Stored whole: the dimensions not given are the reference design's.
    let mut base = reference_base();
    base["FG"] = json!(100.0);
    assert_eq!(created["base"], base);
    assert_eq!(
        created["adjustable"][1],
        json!({"dimension": "HI", "min_mm": 60.0, "max_mm": 300.0, "step_mm": 10.0})
    );
    assert_eq!(created["created_at"], created["updated_at"]);

    let read = app.get(&path).await;
    assert_eq!(etag(&read), "\"1\"");
    assert_eq!(read.json::<Value>().await.unwrap(), created);

    // Left out, `adjustable` is the default profile's, as in a profile file.
    let bare: Value = app
        .post_json(PROFILES, &json!({"name": "Bare"}))
        .await
        .json()
        .await
        .unwrap();
    let built_in: Value = app.get_json(&format!("{PROFILES}/default")).await;
    assert_eq!(bare["adjustable"], built_in["adjustable"]);
    assert_eq!(bare["base"], reference_base());

    let list: Value = app.get_json(PROFILES).await;
    let ids: Vec<&str> = strings_of(&list["items"], "id");
    assert_eq!(ids, ["default", id, bare["id"].as_str().unwrap()]);
    assert_eq!(list["items"][1], created);
}

#[tokio::test]
async fn motor_limits_are_created_merged_limit_by_limit_read_back_and_checked() {
    let app = spawn_app().await;
    let mut body = slotted();
    body["motor_limits"] = json!({"rated_torque_nm": 4, "peak_torque_nm": 12.5});
    let response = app.post_json(PROFILES, &body).await;
    assert_eq!(response.status(), 201);
    let path = location(&response);
    let created: Value = response.json().await.unwrap();
    // Every limit written out, the one not given `null`.
    assert_eq!(
        created["motor_limits"],
        json!({"rated_torque_nm": 4.0, "peak_torque_nm": 12.5, "top_speed_rpm": null})
    );
    assert_eq!(app.get(&path).await.json::<Value>().await.unwrap(), created);
    // Without them, a profile has none.
    let bare: Value = app
        .post_json(PROFILES, &json!({"name": "No motor"}))
        .await
        .json()
        .await
        .unwrap();
    assert_eq!(bare["motor_limits"], Value::Null);

    // A merge patch sets one limit and removes another; the rest stays.
    let patched = app
        .patch_json(
            &path,
            &json!({"motor_limits": {"top_speed_rpm": 90, "rated_torque_nm": null}}),
            Some("\"1\""),
        )
        .await;
    assert_eq!(patched.status(), 200);
    let patched: Value = patched.json().await.unwrap();
    assert_eq!(
        patched["motor_limits"],
        json!({"rated_torque_nm": null, "peak_torque_nm": 12.5, "top_speed_rpm": 90.0})
    );
    assert_eq!(patched["adjustable"], created["adjustable"]);
    // Removing every limit, one by one or at once, leaves none.
    let cleared: Value = app
        .patch_json(
            &path,
            &json!({"motor_limits": {"peak_torque_nm": null, "top_speed_rpm": null}}),
            None,
        )
        .await
        .json()
        .await
        .unwrap();
    assert_eq!(cleared["motor_limits"], Value::Null);
    let set: Value = app
        .patch_json(&path, &json!({"motor_limits": {"peak_torque_nm": 3}}), None)
        .await
        .json()
        .await
        .unwrap();
    assert_eq!(set["motor_limits"]["peak_torque_nm"], 3.0);
    let cleared: Value = app
        .patch_json(&path, &json!({"motor_limits": null}), None)
        .await
        .json()
        .await
        .unwrap();
    assert_eq!(cleared["motor_limits"], Value::Null);

    // Each bad limit is named, with the kinematics code when the crate refuses it.
    for (limits, field, code) in [
        (
            json!({"peak_torque_nm": 0}),
            "motor_limits.peak_torque_nm",
            "profile",
        ),
        (
            json!({"rated_torque_nm": -1}),
            "motor_limits.rated_torque_nm",
            "profile",
        ),
        (
            json!({"top_speed_rpm": 1e9}),
            "motor_limits.top_speed_rpm",
            "profile",
        ),
        (
            json!({"peak_torque_nm": "12"}),
            "motor_limits.peak_torque_nm",
            "wrong_type",
        ),
        (
            json!({"peak_torque": 12}),
            "motor_limits.peak_torque",
            "unknown_field",
        ),
        (json!([12]), "motor_limits", "wrong_type"),
    ] {
        let mut body = slotted();
        body["name"] = json!("Bad motor");
        body["motor_limits"] = limits.clone();
        let answer = validation(app.post_json(PROFILES, &body).await).await;
        assert_eq!(error_fields(&answer), [field], "{limits}: {answer}");
        assert_eq!(answer["errors"][0]["code"], code, "{limits}: {answer}");
        let answer = validation(
            app.patch_json(&path, &json!({"motor_limits": limits}), None)
                .await,
        )
        .await;
        assert_eq!(error_fields(&answer), [field], "{answer}");
    }
}

#[tokio::test]
async fn pages_of_profiles_follow_the_cursor_from_the_built_in_on() {
    let app = spawn_app().await;
    let mut expected = vec!["default".to_string()];
    for n in 0..4 {
        let r = app
            .post_json(PROFILES, &json!({"name": format!("P{n}")}))
            .await;
        assert_eq!(r.status(), 201);
        expected.push(
            r.json::<Value>().await.unwrap()["id"]
                .as_str()
                .unwrap()
                .into(),
        );
    }
    for limit in [1, 2, 3, 5, 6] {
        let mut seen = Vec::new();
        let mut cursor: Option<String> = None;
        loop {
            let query = match &cursor {
                Some(c) => format!("?limit={limit}&cursor={c}"),
                None => format!("?limit={limit}"),
            };
            let page: Value = app.get_json(&format!("{PROFILES}{query}")).await;
            let items = page["items"].as_array().unwrap();
            assert!(items.len() <= limit, "{limit}: {page}");
            seen.extend(items.iter().map(|p| p["id"].as_str().unwrap().to_string()));
            match page["next_cursor"].as_str() {
                Some(c) => cursor = Some(c.to_string()),
                None => break,
            }
        }
        assert_eq!(seen, expected, "limit {limit}");
    }
    problem(
        app.get(&format!("{PROFILES}?limit=0")).await,
        400,
        "bad-request",
    )
    .await;
    problem(
        app.get(&format!("{PROFILES}?q=x")).await,
        400,
        "bad-request",
    )
    .await;
}

#[tokio::test]
async fn a_merge_patch_with_if_match_changes_a_profile_and_a_stale_one_is_412() {
    let app = spawn_app().await;
    let path = location(&app.post_json(PROFILES, &slotted()).await);

    // `base` merges member by member; `adjustable` (a list) is replaced.
    let response = app
        .patch_json(
            &path,
            &json!({"base": {"HI": 170}, "adjustable": [
                {"dimension": "DG", "min_mm": 220, "max_mm": 300, "step_mm": 2}]}),
            Some("\"1\""),
        )
        .await;
    assert_eq!(response.status(), 200);
    assert_eq!(etag(&response), "\"2\"");
    let patched: Value = response.json().await.unwrap();
    assert_eq!(patched["version"], 2);
    assert_eq!(patched["name"], "Slotted frame");
    assert_eq!(patched["base"]["FG"], 100.0);
    assert_eq!(patched["base"]["HI"], 170.0);
    assert_eq!(patched["adjustable"].as_array().unwrap().len(), 1);
    assert_eq!(patched["adjustable"][0]["dimension"], "DG");

    // Stale: 412, nothing changed.
    let stale = app
        .patch_json(&path, &json!({"name": "Renamed"}), Some("\"1\""))
        .await;
    problem(stale, 412, "precondition-failed").await;
    let read = app.get(&path).await;
    assert_eq!(etag(&read), "\"2\"");
    assert_eq!(read.json::<Value>().await.unwrap(), patched);

    // null removes a member: the default profile's value comes back, as for a file without it.
    let reset: Value = app
        .patch_json(
            &path,
            &json!({"adjustable": null, "base": {"FG": null}}),
            None,
        )
        .await
        .json()
        .await
        .unwrap();
    let built_in: Value = app.get_json(&format!("{PROFILES}/default")).await;
    assert_eq!(reset["adjustable"], built_in["adjustable"]);
    assert_eq!(reset["base"]["FG"], 90.0);
    assert_eq!(reset["base"]["HI"], 170.0);
    assert_eq!(reset["version"], 3);

    // An invalid result is refused and leaves the profile as it was.
    let body = validation(
        app.patch_json(&path, &json!({"base": {"HI": 500}, "nmae": "x"}), None)
            .await,
    )
    .await;
    let fields = sorted_error_fields(&body);
    assert_eq!(fields, ["base.HI", "nmae"]);
    let name_removed = validation(app.patch_json(&path, &json!({"name": null}), None).await).await;
    assert_eq!(error_fields(&name_removed), ["name"]);
    assert_eq!(etag(&app.get(&path).await), "\"3\"");
}

#[tokio::test]
async fn names_are_unique_among_live_profiles_of_the_clinic() {
    let app = spawn_app().await;
    let first = location(&app.post_json(PROFILES, &slotted()).await);
    let body = problem(app.post_json(PROFILES, &slotted()).await, 409, "conflict").await;
    assert_eq!(error_fields(&body), ["name"]);
    // Surrounding spaces do not make another name.
    let mut spaced = slotted();
    spaced["name"] = json!("  Slotted frame ");
    problem(app.post_json(PROFILES, &spaced).await, 409, "conflict").await;
    // Nor can a profile take the built-in one's name.
    let body = problem(
        app.post_json(
            PROFILES,
            &json!({"name": "reference design of Geonea & Rinderu 2019"}),
        )
        .await,
        409,
        "conflict",
    )
    .await;
    assert_eq!(error_fields(&body), ["name"]);

    let other = location(&app.post_json(PROFILES, &json!({"name": "Other"})).await);
    let body = problem(
        app.patch_json(&other, &json!({"name": "Slotted frame"}), None)
            .await,
        409,
        "conflict",
    )
    .await;
    assert_eq!(error_fields(&body), ["name"]);

    // Deleted, its name is free again.
    assert_eq!(app.delete(&first, None).await.status(), 204);
    assert_eq!(app.post_json(PROFILES, &slotted()).await.status(), 201);
}

#[tokio::test]
async fn a_deleted_profile_is_gone_and_unknown_ones_are_not_found() {
    let app = spawn_app().await;
    let path = location(&app.post_json(PROFILES, &slotted()).await);
    problem(
        app.delete(&path, Some("\"7\"")).await,
        412,
        "precondition-failed",
    )
    .await;
    assert_eq!(app.delete(&path, Some("\"1\"")).await.status(), 204);
    problem(app.get(&path).await, 410, "gone").await;
    problem(
        app.patch_json(&path, &json!({"name": "x"}), None).await,
        410,
        "gone",
    )
    .await;
    problem(app.delete(&path, None).await, 410, "gone").await;
    let list: Value = app.get_json(PROFILES).await;
    assert_eq!(list["items"].as_array().unwrap().len(), 1, "{list}");

    let unknown = format!("{PROFILES}/00000000-0000-4000-8000-00000000beef");
    problem(app.get(&unknown).await, 404, "not-found").await;
    problem(
        app.patch_json(&unknown, &json!({"name": "x"}), None).await,
        404,
        "not-found",
    )
    .await;
    problem(app.delete(&unknown, None).await, 404, "not-found").await;
    problem(
        app.get(&format!("{PROFILES}/Default")).await,
        404,
        "not-found",
    )
    .await;
}

/// What `exofit fit --profile FILE` says about `profile` (it must refuse it).
fn cli_refusal(profile: &Value) -> String {
    let dir = tempfile::tempdir().unwrap();
    let file = dir.path().join("profile.json");
    std::fs::write(&file, profile.to_string()).unwrap();
    let out = std::process::Command::new(env!("CARGO_BIN_EXE_exofit"))
        .arg("fit")
        .arg(fixture("winter2009/sagittal_angles.csv"))
        .args([
            "--map",
            "hip_flex_filt6Hz_deg=hip_flexion_right",
            "--map",
            "knee_flex_filt6Hz_deg=knee_flexion_right",
            "--thigh-mm",
            "314",
            "--shank-mm",
            "417",
            "--profile",
        ])
        .arg(&file)
        .output()
        .expect("the exofit binary runs");
    assert_eq!(out.status.code(), Some(2), "{out:?}");
    String::from_utf8_lossy(&out.stderr).into_owned()
}

#[tokio::test]
async fn a_profile_is_refused_by_the_rules_exofit_fit_applies_naming_the_field() {
    let app = spawn_app().await;
    let entry = |d: &str, min: f64, max: f64, step: f64| json!({"dimension": d, "min_mm": min, "max_mm": max, "step_mm": step});
    // Each breaks one of DeviceProfile::validate's rules: (profile, field, dimension).
    let cases = [
        (
            json!({"name": "a", "adjustable": [entry("FG", 60.0, 200.0, 1.0), entry("DG", 400.0, 300.0, 1.0)]}),
            "adjustable[1]",
            json!("DG"),
        ),
        (
            json!({"name": "b", "adjustable": [entry("HI", 60.0, 300.0, 0.0)]}),
            "adjustable[0]",
            json!("HI"),
        ),
        (
            json!({"name": "c", "adjustable": [entry("FG", 60.0, 200.0, 1.0), entry("FG", 60.0, 100.0, 1.0)]}),
            "adjustable[1]",
            json!("FG"),
        ),
        (
            json!({"name": "d", "adjustable": [entry("DI", 250.0, 400.0, 500.0)]}),
            "adjustable[0]",
            json!("DI"),
        ),
        (json!({"name": "x".repeat(101)}), "name", Value::Null),
    ];
    for (profile, field, dimension) in cases {
        let body = validation(app.post_json(PROFILES, &profile).await).await;
        assert_eq!(error_fields(&body), [field], "{body}");
        let error = &body["errors"][0];
        assert_eq!(error["code"], "profile", "{body}");
        assert_eq!(error["dimension"], dimension, "{body}");
        // The command line refuses the same file with the same sentence.
        let message = error["message"].as_str().unwrap();
        let cli = cli_refusal(&profile);
        assert!(cli.contains(message), "API: {message}\nCLI: {cli}");
    }
    // Geometry: the kinematics error's code and fields, under base.DIMENSION.
    let body = validation(
        app.post_json(PROFILES, &json!({"name": "e", "base": {"FG": 460}}))
            .await,
    )
    .await;
    assert_eq!(error_fields(&body), ["base.FG"]);
    assert_eq!(body["errors"][0]["code"], "attachment_beyond_link");
    assert_eq!(body["errors"][0]["of"], "FH");
    assert_eq!(body["errors"][0]["of_value"], 450.0);
    cli_refusal(&json!({"name": "e", "base": {"FG": 460}}));
    // Types, unknown fields and a missing name, each named at once.
    let body = validation(
        app.post_json(
            PROFILES,
            &json!({"base": {"FQ": 1, "AB": "long"}, "adjustable": [{"dimension": "XX"}, 3],
                    "adjustible": []}),
        )
        .await,
    )
    .await;
    let fields = sorted_error_fields(&body);
    assert_eq!(
        fields,
        [
            "adjustable[0]",
            "adjustable[1]",
            "adjustible",
            "base.AB",
            "base.FQ",
            "name"
        ]
    );
    for wrong in [
        json!({"name": "f", "adjustable": {}}),
        json!({"name": "f", "base": [1]}),
        json!({"name": 3}),
    ] {
        let body = validation(app.post_json(PROFILES, &wrong).await).await;
        assert_eq!(body["errors"][0]["code"], "wrong_type", "{body}");
    }
    // Read-only fields of the resource are not fields of a body.
    let body = validation(
        app.post_json(
            PROFILES,
            &json!({"name": "g", "id": "default", "version": 3}),
        )
        .await,
    )
    .await;
    let fields = sorted_error_fields(&body);
    assert_eq!(fields, ["id", "version"]);
    let list: Value = app.get_json(PROFILES).await;
    assert_eq!(list["items"].as_array().unwrap().len(), 1, "nothing stored");
}

#[tokio::test]
async fn bodies_too_large_not_json_or_malformed_are_refused() {
    let app = spawn_app().await;
    let path = location(&app.post_json(PROFILES, &slotted()).await);
    let huge = json!({"name": "x".repeat(1024 * 1024)});
    problem(
        app.post_json(PROFILES, &huge).await,
        413,
        "payload-too-large",
    )
    .await;
    problem(
        app.patch_json(&path, &huge, None).await,
        413,
        "payload-too-large",
    )
    .await;
    for target in [PROFILES.to_string(), path.clone()] {
        let request = if target == PROFILES {
            app.client.post(app.url(&target))
        } else {
            app.client.patch(app.url(&target))
        };
        let response = request
            .header("content-type", "text/plain")
            .body(r#"{"name": "t"}"#)
            .send()
            .await
            .unwrap();
        problem(response, 415, "unsupported-media-type").await;
    }
    let response = app
        .client
        .post(app.url(PROFILES))
        .header("content-type", "application/json")
        .body("{\"name\": ")
        .send()
        .await
        .unwrap();
    problem(response, 400, "bad-request").await;
    let response = app.put_empty(PROFILES).await;
    problem(response, 405, "method-not-allowed").await;
    assert_eq!(etag(&app.get(&path).await), "\"1\"");
}

#[tokio::test]
async fn a_clinic_profile_survives_a_restart() {
    let app = spawn_app().await;
    let kept = location(&app.post_json(PROFILES, &slotted()).await);
    let patched = app
        .patch_json(&kept, &json!({"base": {"DG": 260}}), Some("\"1\""))
        .await;
    assert_eq!(patched.status(), 200);
    let deleted = location(&app.post_json(PROFILES, &json!({"name": "Old"})).await);
    assert_eq!(app.delete(&deleted, None).await.status(), 204);
    let before: Value = app.get_json(PROFILES).await;
    let kept_before: Value = app.get_json(&kept).await;

    let dir = app.stop().await;
    let app = spawn_app_in(dir, AppConfig::default()).await;
    let read = app.get(&kept).await;
    assert_eq!(etag(&read), "\"2\"");
    assert_eq!(read.json::<Value>().await.unwrap(), kept_before);
    assert_eq!(kept_before["base"]["DG"], 260.0);
    let after: Value = app.get_json(PROFILES).await;
    assert_eq!(after, before);
    problem(app.get(&deleted).await, 410, "gone").await;
}
