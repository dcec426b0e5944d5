//! Fits: the stored result equal to what `exofit fit --json` prints (one leg and both), the
//! measurements resolved from the body, the session and the patient, lists, soft delete,
//! every error status, the bounded pool (503 with Retry-After, reads answered while a fit
//! runs), a restart, and the demo's fit.

use std::path::Path;
use std::time::Duration;

use exofit::http::AppConfig;
use serde_json::{Value, json};

use crate::support::{
    TestApp, cli_file_json, error_fields, etag, fixture, location, problem, read,
    sorted_error_fields, spawn_app, spawn_app_in, strings_of, validation,
};

#[path = "../../kinematics/tests/fit_support/mod.rs"]
mod fit_support;

pub const WINTER: &str = "winter2009/sagittal_angles.csv";
pub const WINTER_MAP: &str =
    "map=hip_flex_filt6Hz_deg%3Dhip_flexion_right&map=knee_flex_filt6Hz_deg%3Dknee_flexion_right";
pub const WINTER_FLAGS: [&str; 4] = [
    "--map",
    "hip_flex_filt6Hz_deg=hip_flexion_right",
    "--map",
    "knee_flex_filt6Hz_deg=knee_flexion_right",
];
/// The demo patient DEMO-001's body, as `exofit fit` flags: Table A.1's thigh and shank and a
/// body mass (so that the fit has dynamics).
pub const WINTER_BODY_FLAGS: [&str; 6] = [
    "--thigh-mm",
    "314",
    "--shank-mm",
    "417",
    "--mass-kg",
    "56.7",
];
/// A recording of both legs (an OpenCap export layout).
pub const BOTH_LEGS: &str = "layouts/opencap_rajagopal.mot";

/// What `exofit fit FILE ARGS --json` prints, parsed.
pub fn cli_fit(file: &Path, args: &[&str]) -> Value {
    cli_file_json("fit", file, args)
}

/// What `exofit fit` prints for the Winter recording's right leg with DEMO-001's body.
fn cli_fit_winter_right() -> Value {
    let args = [
        &WINTER_FLAGS[..],
        &["--side", "right"],
        &WINTER_BODY_FLAGS[..],
    ]
    .concat();
    cli_fit(&fixture(WINTER), &args)
}

/// A fit's JSON without the optimiser's wall-clock times (the only figures that differ
/// between two runs of the same fit).
pub fn without_timing(mut fit: Value) -> Value {
    let optimizer = |v: &mut Value| {
        let removed = v["optimizer"]
            .as_object_mut()
            .and_then(|o| o.remove("time_ms"));
        assert!(removed.is_some_and(|t| t.is_number()), "no time_ms in {v}");
    };
    optimizer(&mut fit["fit"]);
    for leg in fit["fit"]["legs"].as_array_mut().expect("legs") {
        optimizer(leg);
    }
    fit
}

/// Uploads a fixture to a session; returns the recording's path.
pub async fn upload(app: &TestApp, session: &str, name: &str, query: &str) -> String {
    let file_name = Path::new(name).file_name().unwrap().to_str().unwrap();
    let response = app
        .upload(
            session,
            &format!("filename={file_name}&{query}"),
            read(&fixture(name)),
        )
        .await;
    assert_eq!(response.status(), 201, "{:?}", response.text().await);
    location(&response)
}

/// A patient (with `patient` fields), a session (with `session` fields) and a recording.
pub async fn recording_of(app: &TestApp, patient: Value, session: Value, name: &str) -> String {
    let response = app.post_json("/api/v1/patients", &patient).await;
    assert_eq!(response.status(), 201);
    let patient = location(&response);
    let mut session_body = json!({"date": "2026-03-14"});
    session_body
        .as_object_mut()
        .unwrap()
        .extend(session.as_object().unwrap().clone());
    let response = app
        .post_json(&format!("{patient}/sessions"), &session_body)
        .await;
    assert_eq!(response.status(), 201);
    let session = location(&response);
    let query = if name == WINTER { WINTER_MAP } else { "" };
    upload(app, &session, name, query).await
}

/// The Winter recording of a patient with Winter's segment lengths.
pub async fn winter_recording(app: &TestApp, identifier: &str) -> String {
    recording_of(
        app,
        json!({"identifier": identifier, "thigh_mm": 314, "shank_mm": 417}),
        json!({}),
        WINTER,
    )
    .await
}

/// Posts a fit; asserts 201 and returns (its path, its body).
pub async fn fit(app: &TestApp, recording: &str, body: Value) -> (String, Value) {
    let response = app.post_json(&format!("{recording}/fits"), &body).await;
    assert_eq!(response.status(), 201, "{:?}", response.text().await);
    let at = location(&response);
    (at, response.json().await.unwrap())
}

#[tokio::test]
async fn a_one_leg_fit_is_what_the_command_line_prints_with_the_measurements_it_resolved() {
    let app = spawn_app().await;
    // The thigh from the session (the patient's is older), the shank from the patient.
    let recording = recording_of(
        &app,
        json!({"identifier": "W1", "thigh_mm": 300, "shank_mm": 417, "mass_kg": 56.7}),
        json!({"thigh_mm": 314}),
        WINTER,
    )
    .await;
    let response = app
        .post_json(&format!("{recording}/fits"), &json!({"side": "right"}))
        .await;
    assert_eq!(response.status(), 201);
    let at = location(&response);
    assert!(at.starts_with("/api/v1/fits/"), "{at}");
    let tag = etag(&response);
    let created: Value = response.json().await.unwrap();
    let cli = cli_fit_winter_right();
    assert_eq!(
        without_timing(created["result"].clone()),
        without_timing(cli)
    );
    assert_eq!(
        created["recording_id"],
        recording.rsplit('/').next().unwrap()
    );
    let request = &created["request"];
    assert_eq!(request["given"], json!({"side": "right"}));
    assert_eq!(
        request["resolved"]["body"],
        json!({"height_m": null, "mass_kg": 56.7, "thigh_mm": 314.0, "shank_mm": 417.0})
    );
    assert_eq!(
        request["measurement_sources"],
        json!({"height_m": null, "mass_kg": "patient", "thigh_mm": "session", "shank_mm": "patient"})
    );
    assert_eq!(request["profile_id"], "default");
    assert_eq!(
        request["resolved"]["profile"]["name"],
        "reference design of Geonea & Rinderu 2019"
    );
    assert_eq!(request["time_limit_s"], 30.0);
    assert_eq!(request["resolved"]["side"], "right");
    assert_eq!(request["resolved"]["options"]["seed"], 1);

    // Read back: the same fit and ETag.
    let shown = app.get(&at).await;
    assert_eq!(shown.status(), 200);
    assert_eq!(etag(&shown), tag);
    assert_eq!(shown.json::<Value>().await.unwrap(), created);
}

#[tokio::test]
async fn a_both_legs_fit_with_options_is_what_the_command_line_prints() {
    let app = spawn_app().await;
    // The height from the body overrides the patient's.
    let recording = recording_of(
        &app,
        json!({"identifier": "B1", "height_m": 1.6}),
        json!({}),
        BOTH_LEGS,
    )
    .await;
    let body = json!({
        "side": "both", "height_m": 1.75, "seed": 7, "hip_weight": 2.0, "knee_weight": 0.5,
        "min_transmission_deg": 25.0, "min_margin_mm": 3.0, "time_limit_s": 20.0
    });
    let (_, created) = fit(&app, &recording, body.clone()).await;
    let cli = cli_fit(
        &fixture(BOTH_LEGS),
        &[
            "--side",
            "both",
            "--height-m",
            "1.75",
            "--seed",
            "7",
            "--hip-weight",
            "2",
            "--knee-weight",
            "0.5",
            "--min-transmission-deg",
            "25",
            "--min-margin-mm",
            "3",
            "--time-limit-s",
            "20",
        ],
    );
    let result = &created["result"];
    assert_eq!(result["fit"]["legs"].as_array().unwrap().len(), 2);
    assert_eq!(result["fit"]["legs"][1]["side"], "right");
    assert!(result["timing"].is_object(), "{}", result["timing"]);
    assert_eq!(without_timing(result.clone()), without_timing(cli));
    let request = &created["request"];
    assert_eq!(request["given"], body);
    assert_eq!(request["measurement_sources"]["height_m"], "request");
    assert_eq!(request["resolved"]["body"]["height_m"], 1.75);
    assert_eq!(
        request["resolved"]["options"],
        json!({"weights": {"hip": 2.0, "knee": 0.5}, "min_transmission_deg": 25.0,
               "min_margin_mm": 3.0, "seed": 7, "effort": 1.0})
    );
}

#[tokio::test]
async fn an_inline_profile_is_used_and_recorded() {
    let app = spawn_app().await;
    let recording = winter_recording(&app, "W1").await;
    // The reference design with FG in 5 mm steps only.
    let profile = json!({"name": "slotted", "adjustable": [
        {"dimension": "FG", "min_mm": 60, "max_mm": 200, "step_mm": 5}]});
    let (_, created) = fit(&app, &recording, json!({"profile": profile.clone()})).await;
    let leg = &created["result"]["fit"]["legs"][0];
    let fg = leg["setting"]["FG"].as_f64().unwrap();
    assert_eq!((fg - 60.0) % 5.0, 0.0, "{fg}");
    assert!(leg["setting"]["HI"].is_null(), "{}", leg["setting"]);
    assert_eq!(created["result"]["fit"]["profile"], "slotted");
    assert_eq!(created["request"]["profile_id"], Value::Null);
    assert_eq!(created["request"]["resolved"]["profile"]["name"], "slotted");
    // Given as sent; resolved with the reference design's base filled in.
    assert_eq!(created["request"]["given"]["profile"], profile);
    assert_eq!(
        created["request"]["resolved"]["profile"]["adjustable"][0]["step_mm"],
        5.0
    );
    assert!(created["request"]["resolved"]["profile"]["base"]["FG"].is_number());
}

#[tokio::test]
async fn fits_are_listed_by_cursor_and_deleted_softly() {
    let app = spawn_app().await;
    let recording = winter_recording(&app, "W1").await;
    let (first, _) = fit(&app, &recording, json!({"seed": 1})).await;
    let (second, _) = fit(&app, &recording, json!({"seed": 2})).await;
    let page: Value = app.get_json(&format!("{recording}/fits?limit=1")).await;
    assert_eq!(page["items"].as_array().unwrap().len(), 1);
    assert_eq!(
        format!("/api/v1/fits/{}", page["items"][0]["id"].as_str().unwrap()),
        first
    );
    // Lists leave the result out (the request stays).
    assert!(page["items"][0].get("result").is_none());
    assert_eq!(page["items"][0]["request"]["given"], json!({"seed": 1}));
    let cursor = page["next_cursor"].as_str().unwrap();
    let page: Value = app
        .get_json(&format!("{recording}/fits?limit=1&cursor={cursor}"))
        .await;
    assert_eq!(
        format!("/api/v1/fits/{}", page["items"][0]["id"].as_str().unwrap()),
        second
    );
    assert_eq!(page["next_cursor"], Value::Null);

    // Delete: a stale If-Match is 412, the current one 204, then 410 everywhere.
    let tag = etag(&app.get(&first).await);
    problem(
        app.delete(&first, Some("\"999\"")).await,
        412,
        "precondition-failed",
    )
    .await;
    assert_eq!(app.delete(&first, Some(&tag)).await.status(), 204);
    problem(app.get(&first).await, 410, "gone").await;
    problem(app.get(&format!("{first}/curves.csv")).await, 410, "gone").await;
    problem(app.get(&format!("{first}/curves.mot")).await, 410, "gone").await;
    problem(app.delete(&first, None).await, 410, "gone").await;
    let page: Value = app.get_json(&format!("{recording}/fits")).await;
    let ids: Vec<&str> = strings_of(&page["items"], "id");
    assert_eq!(ids, [second.rsplit('/').next().unwrap()]);

    // The recording deleted: its fits and its fit list are gone, and it takes no new fit.
    assert_eq!(app.delete(&recording, None).await.status(), 204);
    problem(app.get(&second).await, 410, "gone").await;
    problem(app.get(&format!("{recording}/fits")).await, 410, "gone").await;
    problem(
        app.post_json(&format!("{recording}/fits"), &json!({}))
            .await,
        410,
        "gone",
    )
    .await;
    problem(app.delete(&second, None).await, 410, "gone").await;
}

#[tokio::test]
async fn a_fit_under_a_deleted_session_or_patient_is_gone() {
    let app = spawn_app().await;
    for deleted in ["session", "patient"] {
        let recording = winter_recording(&app, deleted).await;
        let (at, _) = fit(&app, &recording, json!({})).await;
        let meta: Value = app.get_json(&recording).await;
        let session = format!("/api/v1/sessions/{}", meta["session_id"].as_str().unwrap());
        let target = if deleted == "session" {
            session
        } else {
            let s: Value = app.get_json(&session).await;
            format!("/api/v1/patients/{}", s["patient_id"].as_str().unwrap())
        };
        assert_eq!(app.delete(&target, None).await.status(), 204, "{deleted}");
        problem(app.get(&at).await, 410, "gone").await;
        problem(app.get(&format!("{at}/curves.csv")).await, 410, "gone").await;
    }
}

#[tokio::test]
async fn unknown_ids_are_404() {
    let app = spawn_app().await;
    let nobody = "/api/v1/fits/00000000-0000-4000-8000-00000000abcd";
    problem(app.get(nobody).await, 404, "not-found").await;
    problem(
        app.get(&format!("{nobody}/curves.csv")).await,
        404,
        "not-found",
    )
    .await;
    problem(
        app.get(&format!("{nobody}/curves.mot")).await,
        404,
        "not-found",
    )
    .await;
    problem(app.delete(nobody, None).await, 404, "not-found").await;
    let no_recording = "/api/v1/recordings/00000000-0000-4000-8000-00000000abcd/fits";
    problem(
        app.post_json(no_recording, &json!({})).await,
        404,
        "not-found",
    )
    .await;
    problem(app.get(no_recording).await, 404, "not-found").await;
    let recording = winter_recording(&app, "W1").await;
    let body = problem(
        app.post_json(
            &format!("{recording}/fits"),
            &json!({"profile_id": "no-such-profile"}),
        )
        .await,
        404,
        "not-found",
    )
    .await;
    assert!(
        body["detail"].as_str().unwrap().contains("profile"),
        "{body}"
    );
}

/// The recording's fit list is empty: a refused fit stores nothing.
async fn assert_no_fit(app: &TestApp, recording: &str) {
    let page: Value = app.get_json(&format!("{recording}/fits")).await;
    assert_eq!(page["items"], json!([]), "{page}");
}

#[tokio::test]
async fn bad_bodies_are_422_naming_each_field_like_the_command_line() {
    let app = spawn_app().await;
    let recording = winter_recording(&app, "W1").await;
    let fits = format!("{recording}/fits");
    let body = validation(
        app.post_json(
            &fits,
            &json!({"min_transmision_deg": 10, "height_m": 172, "side": "up", "seed": -1,
                    "time_limit_s": 0, "profile": "wide"}),
        )
        .await,
    )
    .await;
    let fields = sorted_error_fields(&body);
    assert_eq!(
        fields,
        [
            "height_m",
            "min_transmision_deg",
            "profile",
            "seed",
            "side",
            "time_limit_s"
        ]
    );
    let height = body["errors"]
        .as_array()
        .unwrap()
        .iter()
        .find(|e| e["field"] == "height_m")
        .unwrap();
    assert!(
        height["message"]
            .as_str()
            .unwrap()
            .contains("looks like centimetres"),
        "{height}"
    );
    // Both a profile id and an inline profile.
    let body = validation(
        app.post_json(&fits, &json!({"profile_id": "default", "profile": {}}))
            .await,
    )
    .await;
    assert_eq!(error_fields(&body), ["profile_id"]);
    // A profile that is not one: serde's message, under `profile`.
    let body = validation(
        app.post_json(
            &fits,
            &json!({"profile": {"adjustable": [{"dimension": "ZZ"}]}}),
        )
        .await,
    )
    .await;
    assert_eq!(error_fields(&body), ["profile"]);
    // Limits the fit library refuses, under the body's names, with its code.
    let body = validation(app.post_json(&fits, &json!({"knee_weight": 1000})).await).await;
    assert_eq!(error_fields(&body), ["knee_weight"]);
    assert_eq!(body["errors"][0]["code"], "options");
    let body = validation(
        app.post_json(&fits, &json!({"hip_weight": 0, "knee_weight": 0}))
            .await,
    )
    .await;
    assert_eq!(error_fields(&body), ["hip_weight", "knee_weight"]);
    // A profile the library refuses names its entry and dimension.
    let body = validation(
        app.post_json(
            &fits,
            &json!({"profile": {"adjustable": [
                {"dimension": "FG", "min_mm": 200, "max_mm": 60, "step_mm": 1}]}}),
        )
        .await,
    )
    .await;
    assert_eq!(error_fields(&body), ["profile.adjustable[0]"]);
    assert_eq!(body["errors"][0]["code"], "profile");
    assert_eq!(body["errors"][0]["dimension"], "FG");
    // A time limit beyond the service's request time limit (60 s) is one for the CLI.
    let body = validation(app.post_json(&fits, &json!({"time_limit_s": 120})).await).await;
    assert_eq!(error_fields(&body), ["time_limit_s"]);
    assert_no_fit(&app, &recording).await;
}

#[tokio::test]
async fn a_fit_that_cannot_be_done_is_422_with_the_fit_error_and_stores_nothing() {
    let app = spawn_app().await;
    // No thigh, shank or height anywhere.
    let bare = recording_of(&app, json!({"identifier": "bare"}), json!({}), WINTER).await;
    let body = validation(app.post_json(&format!("{bare}/fits"), &json!({})).await).await;
    assert_eq!(error_fields(&body), ["thigh_mm"]);
    assert_eq!(body["errors"][0]["code"], "measurement");
    assert!(
        body["errors"][0]["message"]
            .as_str()
            .unwrap()
            .contains("session"),
        "{body}"
    );
    assert_no_fit(&app, &bare).await;

    let recording = winter_recording(&app, "W1").await;
    let fits = format!("{recording}/fits");
    // Winter recorded the right leg only.
    let body = problem(
        app.post_json(&fits, &json!({"side": "left"})).await,
        422,
        "fit-rejected",
    )
    .await;
    assert_eq!(error_fields(&body), ["side"]);
    assert_eq!(body["errors"][0]["code"], "target");
    // No setting keeps 89 degrees of transmission.
    let body = problem(
        app.post_json(&fits, &json!({"min_transmission_deg": 89}))
            .await,
        422,
        "fit-rejected",
    )
    .await;
    assert_eq!(body["errors"][0]["code"], "no_feasible_setting");
    assert_eq!(body["errors"][0]["side"], "right");
    assert_eq!(body["errors"][0]["field"], "min_transmission_deg");
    assert!(body["errors"][0]["closest"].is_object(), "{body}");
    // A thigh outside the device's femur range.
    let body = problem(
        app.post_json(
            &fits,
            &json!({"thigh_mm": 700, "profile": {"adjustable": [
                {"dimension": "FH", "min_mm": 300, "max_mm": 500, "step_mm": 1}]}}),
        )
        .await,
        422,
        "fit-rejected",
    )
    .await;
    assert_eq!(body["errors"][0]["code"], "segment_outside_device");
    assert_eq!(body["errors"][0]["field"], "thigh_mm");
    assert_no_fit(&app, &recording).await;
}

/// A fit that takes a second or more: both legs, every dimension adjustable (docs/fit.md).
fn slow_fit_body(time_limit_s: f64) -> Value {
    json!({
        "side": "both",
        "profile": fit_support::every_dimension_profile(),
        "time_limit_s": time_limit_s,
    })
}

/// The app with one fit worker and no queue, a recording of both legs and its patient's path.
async fn one_worker_app() -> (std::sync::Arc<TestApp>, String, String) {
    let config = AppConfig {
        fit_workers: 1,
        fit_queue: 0,
        ..AppConfig::default()
    };
    let app = std::sync::Arc::new(spawn_app_in(tempfile::tempdir().unwrap(), config).await);
    let recording = recording_of(
        &app,
        json!({"identifier": "B1", "height_m": 1.75}),
        json!({}),
        BOTH_LEGS,
    )
    .await;
    let meta: Value = app.get_json(&recording).await;
    let session: Value = app
        .get_json(&format!(
            "/api/v1/sessions/{}",
            meta["session_id"].as_str().unwrap()
        ))
        .await;
    let patient = format!(
        "/api/v1/patients/{}",
        session["patient_id"].as_str().unwrap()
    );
    (app, recording, patient)
}

/// Starts a fit of both legs with every dimension adjustable (about a second or more: it
/// takes the one worker; retried if a probe held the worker at that moment) and waits until
/// a probe is refused with 503, which proves the slow fit is running. Returns the slow fit's
/// task and the 503.
async fn hold_the_worker(
    app: &std::sync::Arc<TestApp>,
    recording: &str,
) -> (tokio::task::JoinHandle<(u16, String)>, reqwest::Response) {
    let fits = format!("{recording}/fits");
    let slow = {
        let (app, fits) = (app.clone(), fits.clone());
        tokio::spawn(async move {
            for _ in 0..100 {
                let r = app.post_json(&fits, &slow_fit_body(50.0)).await;
                if r.status() != 503 {
                    return (r.status().as_u16(), r.text().await.unwrap());
                }
                tokio::time::sleep(Duration::from_millis(20)).await;
            }
            panic!("the slow fit never got the worker");
        })
    };
    // A probe that reaches the pool and fails at once there (the fit library refuses the
    // option): 422 while the worker is free, 503 once the slow fit holds it.
    for _ in 0..500 {
        let r = app
            .post_json(&fits, &json!({"min_transmission_deg": 95}))
            .await;
        if r.status() == 503 {
            return (slow, r);
        }
        assert_eq!(r.status(), 422);
        tokio::time::sleep(Duration::from_millis(10)).await;
    }
    panic!("the queue never filled");
}

#[tokio::test(flavor = "multi_thread", worker_threads = 4)]
async fn a_full_fit_queue_is_503_with_retry_after_and_reads_answer_while_a_fit_runs() {
    let (app, recording, patient) = one_worker_app().await;
    let (slow, full) = hold_the_worker(&app, &recording).await;
    assert_eq!(full.headers()["retry-after"], "2");
    let body = problem(full, 503, "unavailable").await;
    assert!(body["detail"].as_str().unwrap().contains("busy"), "{body}");

    // While the fit runs, a patient reads as ever.
    let read = app.get(&patient).await;
    assert_eq!(read.status(), 200);
    assert!(
        !slow.is_finished(),
        "the slow fit ended before the read: it no longer proves anything"
    );
    let (status, text) = slow.await.unwrap();
    assert_eq!(status, 201, "{text}");
}

#[tokio::test]
async fn a_stored_fit_reads_back_after_a_restart() {
    let app = spawn_app().await;
    let recording = winter_recording(&app, "W1").await;
    let (at, created) = fit(&app, &recording, json!({"side": "right"})).await;
    let csv = app
        .get(&format!("{at}/curves.csv"))
        .await
        .text()
        .await
        .unwrap();
    let dir = app.stop().await;
    let app = spawn_app_in(dir, AppConfig::default()).await;
    let shown: Value = app.get_json(&at).await;
    assert_eq!(shown, created);
    // It reads back as the library's type, unchanged.
    let back: kinematics::fit::RecordingFit =
        serde_json::from_value(shown["result"].clone()).unwrap();
    assert_eq!(serde_json::to_value(&back).unwrap(), shown["result"]);
    assert_eq!(
        app.get(&format!("{at}/curves.csv"))
            .await
            .text()
            .await
            .unwrap(),
        csv
    );
}

#[tokio::test]
async fn the_demo_data_includes_a_fit_of_the_winter_recording() {
    let dir = tempfile::tempdir().unwrap();
    let store = exofit::store::Store::open(&dir.path().join("exofit.db"))
        .await
        .unwrap();
    assert!(exofit::demo::fill_if_empty(&store).await.unwrap());
    store.close().await;
    let app = spawn_app_in(dir, AppConfig::default()).await;
    let patients: Value = app.get_json("/api/v1/patients").await;
    let patient = patients["items"][0]["id"].as_str().unwrap();
    let sessions: Value = app
        .get_json(&format!("/api/v1/patients/{patient}/sessions"))
        .await;
    let session = sessions["items"][0]["id"].as_str().unwrap();
    let recordings: Value = app
        .get_json(&format!("/api/v1/sessions/{session}/recordings"))
        .await;
    let recording = recordings["items"][0]["id"].as_str().unwrap();
    let fits: Value = app
        .get_json(&format!("/api/v1/recordings/{recording}/fits"))
        .await;
    let items = fits["items"].as_array().unwrap();
    assert_eq!(items.len(), 1);
    assert_eq!(items[0]["request"]["profile_id"], "default");
    assert_eq!(items[0]["request"]["resolved"]["side"], "right");
    let shown: Value = app
        .get_json(&format!(
            "/api/v1/fits/{}",
            items[0]["id"].as_str().unwrap()
        ))
        .await;
    // The patient's Table A.1 lengths and body mass: the command line's fit of the same file,
    // with its dynamics.
    let cli = cli_fit_winter_right();
    assert_eq!(shown["result"]["fit"]["dynamics"]["body_mass_kg"], 56.7);
    assert_eq!(without_timing(shown["result"].clone()), without_timing(cli));
}

#[tokio::test(flavor = "multi_thread", worker_threads = 4)]
async fn a_client_that_goes_away_cancels_its_fit_and_frees_the_worker() {
    let (app, recording, _) = one_worker_app().await;
    let (slow, _) = hold_the_worker(&app, &recording).await;
    // The client goes away: its connection closes and the handler is dropped, which sets the
    // fit's cancel flag (`fit_pool`'s unit test checks that the fit sees it); measured once,
    // the worker was free 46 ms later instead of after the fit's 2.4 s.
    slow.abort();
    let fits = format!("{recording}/fits");
    let mut quick = None;
    for _ in 0..2000 {
        let r = app.post_json(&fits, &json!({"side": "left"})).await;
        if r.status() != 503 {
            quick = Some(r);
            break;
        }
        tokio::time::sleep(Duration::from_millis(5)).await;
    }
    let quick = quick.expect("the worker was never free again");
    assert_eq!(quick.status(), 201);
    // The abandoned fit stored nothing: had it run to its end, its handler would have stored
    // it before the quick fit that waited for its worker.
    let page: Value = app.get_json(&fits).await;
    let ids: Vec<&str> = strings_of(&page["items"], "id");
    assert_eq!(ids, [location(&quick).rsplit('/').next().unwrap()]);
}
