//! A fit's dynamics over the API: with the patient's body mass the stored result carries them
//! (and the check of the profile's motor limits), exactly as `exofit fit --json` prints them for
//! the same recording, measurements and profile; without it, the fit says they need it.

use serde_json::{Value, json};

use crate::fits::{
    WINTER, WINTER_BODY_FLAGS, WINTER_FLAGS, cli_fit, fit, recording_of, without_timing,
};
use crate::support::{fixture, location, strings_of};

fn num(v: &Value) -> f64 {
    v.as_f64().unwrap_or_else(|| panic!("not a number: {v}"))
}

#[tokio::test]
async fn a_patient_s_body_mass_gives_the_fit_its_dynamics_and_the_motor_limits_their_check() {
    let app = crate::support::spawn_app().await;
    // A clinic profile whose motor is too weak and too slow for this patient: the built-in
    // ranges, limits the fit exceeds (the Winter cadence turns the crank at 60.6 rpm).
    let response = app
        .post_json(
            "/api/v1/profiles",
            &json!({"name": "Small motor",
                    "motor_limits": {"rated_torque_nm": 0.001, "peak_torque_nm": 50, "top_speed_rpm": 40}}),
        )
        .await;
    assert_eq!(response.status(), 201);
    let profile_id = location(&response).rsplit('/').next().unwrap().to_string();
    // The mass is the patient's.
    let recording = recording_of(
        &app,
        json!({"identifier": "D1", "thigh_mm": 314, "shank_mm": 417, "mass_kg": 56.7}),
        json!({}),
        WINTER,
    )
    .await;
    let (_, created) = fit(&app, &recording, json!({"profile_id": profile_id})).await;
    let result = &created["result"];
    let f = &result["fit"];
    let d = &f["dynamics"];
    assert!(d.is_object(), "{f}");
    assert_eq!(f["dynamics_unavailable"], Value::Null);
    assert!(d["note"].as_str().unwrap().contains("unloaded leg"));
    assert_eq!(d["body_mass_kg"], 56.7);
    assert_eq!(d["crank_speed_rad_s"], f["crank_speed_rad_s"]);
    let leg = &d["legs"][0];
    assert_eq!(leg["side"], "right");
    assert_eq!(leg["other_leg_assumed_alike"], true);
    let samples = leg["samples"].as_array().unwrap();
    assert_eq!(samples.len(), 101);
    for key in [
        "crank_deg",
        "power_w",
        "drive_torque_nm",
        "both_legs_drive_torque_nm",
    ] {
        assert!(samples[50][key].is_number(), "{key}");
    }
    assert_eq!(
        samples[0]["joint_forces_n"]["D_DG"]
            .as_array()
            .unwrap()
            .len(),
        2
    );
    let summary = &leg["summary"];
    for key in [
        "peak_drive_torque_nm",
        "rms_drive_torque_nm",
        "peak_power_w",
        "positive_work_j",
        "negative_work_j",
        "both_legs_peak_drive_torque_nm",
    ] {
        assert!(summary[key].is_number(), "{key}");
    }
    assert_eq!(summary["max_joint_force_n"].as_object().unwrap().len(), 10);
    let motor = &d["motor"];
    assert_eq!(motor["drive_torque_nm"].as_array().unwrap().len(), 101);
    assert_eq!(
        motor["peak_drive_torque_nm"],
        summary["both_legs_peak_drive_torque_nm"]
    );
    // Power is torque times the crank speed, sample by sample.
    let speed = num(&f["crank_speed_rad_s"]).abs();
    for s in samples {
        let (p, t) = (num(&s["power_w"]), num(&s["drive_torque_nm"]));
        assert!((p - t * speed).abs() <= 1e-9 * p.abs().max(1.0), "{s}");
    }

    // The check: the rated torque and the top speed exceeded, the peak torque not.
    let check = &f["motor_limits"];
    assert_eq!(
        check["limits"],
        json!({"rated_torque_nm": 0.001, "peak_torque_nm": 50.0, "top_speed_rpm": 40.0})
    );
    let exceeded: Vec<&str> = strings_of(&check["exceeded"], "limit");
    assert_eq!(exceeded, ["rated_torque_nm", "top_speed_rpm"]);
    assert_eq!(check["exceeded"][0]["needed"], motor["rms_drive_torque_nm"]);
    assert_eq!(check["exceeded"][1]["needed"], f["motor_rpm"]);
    assert_eq!(check["unchecked"], json!([]));
    let notes: Vec<&str> = f["legs"][0]["notes"]
        .as_array()
        .unwrap()
        .iter()
        .map(|n| n.as_str().unwrap())
        .collect();
    assert!(
        notes
            .iter()
            .any(|n| n.contains("rated torque (0.001 N m) is exceeded")),
        "{notes:?}"
    );
    assert!(
        notes
            .iter()
            .any(|n| n.contains("top speed (40 rpm) is exceeded")),
        "{notes:?}"
    );
    assert!(
        notes.iter().any(|n| n.contains("unloaded leg")),
        "{notes:?}"
    );

    // The command line, given the same measurements and the profile the fit resolved to,
    // prints the same result.
    let profile = created["request"]["resolved"]["profile"].clone();
    let dir = tempfile::tempdir().unwrap();
    let file = dir.path().join("small-motor.json");
    std::fs::write(&file, serde_json::to_vec(&profile).unwrap()).unwrap();
    let cli = cli_fit(
        &fixture(WINTER),
        &[
            &WINTER_FLAGS[..],
            &WINTER_BODY_FLAGS[..],
            &["--profile", file.to_str().unwrap()],
        ]
        .concat(),
    );
    assert_eq!(without_timing(result.clone()), without_timing(cli));
}

#[tokio::test]
async fn without_a_body_mass_the_fit_says_its_dynamics_need_one() {
    let app = crate::support::spawn_app().await;
    let recording = recording_of(
        &app,
        json!({"identifier": "D2", "thigh_mm": 314, "shank_mm": 417}),
        json!({}),
        WINTER,
    )
    .await;
    let (at, created) = fit(&app, &recording, json!({})).await;
    let f = &created["result"]["fit"];
    assert_eq!(f["dynamics"], Value::Null);
    assert_eq!(f["dynamics_unavailable"]["code"], "body_mass_required");
    assert_eq!(f["dynamics_unavailable"]["field"], "mass_kg");
    // The built-in profile states no motor limits: nothing to check.
    assert_eq!(f["motor_limits"], Value::Null);
    let notes = f["legs"][0]["notes"].as_array().unwrap();
    assert!(
        notes
            .iter()
            .any(|n| n.as_str().unwrap().contains("body mass")),
        "{notes:?}"
    );
    // The mass given in the body instead: the dynamics.
    let (_, with_mass) = fit(&app, &recording, json!({"mass_kg": 70})).await;
    assert_eq!(with_mass["result"]["fit"]["dynamics"]["body_mass_kg"], 70.0);
    // The first fit reads back as stored.
    let shown: Value = app.get_json(&at).await;
    assert_eq!(shown, created);
}
