//! `exofit analyze` end to end: the real binary on the Winter recording and on a rejected
//! file. JSON has the documented keys; errors exit with status 2 and name the place.

use crate::support::{exofit, fixture, refused, scratch, succeeded};

fn winter_args() -> Vec<String> {
    vec![
        "analyze".into(),
        fixture("winter2009/sagittal_angles.csv")
            .display()
            .to_string(),
        "--map".into(),
        "hip_flex_filt6Hz_deg=hip_flexion_right".into(),
        "--map".into(),
        "knee_flex_filt6Hz_deg=knee_flexion_right".into(),
        "--units".into(),
        "deg".into(),
    ]
}

#[test]
fn analyze_json_has_the_documented_keys() {
    let mut args = winter_args();
    args.push("--json".into());
    let args: Vec<&str> = args.iter().map(String::as_str).collect();
    let out = exofit(&args);
    succeeded(&out);
    let json: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    for key in [
        "channels",
        "sample_rate_hz",
        "cycles",
        "cadence_steps_per_min",
        "cycle_duration_s",
        "mean_cycle",
        "sd_cycle",
        "range_of_motion_deg",
        "warnings",
    ] {
        assert!(json.get(key).is_some(), "missing {key}");
    }
    assert_eq!(json["channels"][0]["name"], "hip_flexion_right");
    assert_eq!(json["channels"][0]["samples"], 106);
    assert_eq!(
        json["mean_cycle"]["knee_flexion_right"]
            .as_array()
            .unwrap()
            .len(),
        101
    );
    assert_eq!(
        json["sd_cycle"]["hip_flexion_right"]
            .as_array()
            .unwrap()
            .len(),
        101
    );
    let cycle = &json["cycles"]["right"][0];
    assert!(
        (cycle["start_s"].as_f64().unwrap() - 0.386).abs() < 0.02,
        "{cycle}"
    );
    assert!(json["cycle_duration_s"]["mean"].as_f64().unwrap() > 0.9);
    assert_eq!(
        json["warnings"]
            .as_array()
            .unwrap()
            .iter()
            .filter(|w| w["code"] == "single_cycle")
            .count(),
        1
    );
}

#[test]
fn analyze_uses_the_given_heel_strikes() {
    let mut args = winter_args();
    args.extend(["--events".into(), "0.40,1.37".into(), "--json".into()]);
    let args: Vec<&str> = args.iter().map(String::as_str).collect();
    let out = exofit(&args);
    succeeded(&out);
    let json: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(json["cycle_source"]["right"], "given");
    assert_eq!(json["cycles"]["right"][0]["start_s"], 0.40);
    assert_eq!(json["cycles"]["right"][0]["end_s"], 1.37);
}

#[test]
fn analyze_prints_a_summary_without_json() {
    let args = winter_args();
    let args: Vec<&str> = args.iter().map(String::as_str).collect();
    let out = exofit(&args);
    assert!(out.status.success());
    let text = String::from_utf8(out.stdout).unwrap();
    assert!(
        text.contains("right: 1 cycle from detected heel strikes"),
        "{text}"
    );
    assert!(text.contains("(SD 0.000, 1 cycle)\n"), "{text}");
    assert!(!text.contains("1 cycles"), "{text}");
    assert!(
        text.contains("range of motion knee_flexion_right"),
        "{text}"
    );
}

#[test]
fn a_rejected_file_exits_with_status_2_and_names_the_cell() {
    let path = fixture("rejected/nan.csv");
    let out = exofit(&["analyze", path.to_str().unwrap(), "--json"]);
    assert_eq!(out.status.code(), Some(2));
    assert!(out.stdout.is_empty());
    let stderr = String::from_utf8(out.stderr).unwrap();
    assert!(
        stderr.contains("nan.csv: line 9, column 5 (R Knee (deg)): \"NaN\" is not a finite number"),
        "{stderr}"
    );
}

#[test]
fn no_complete_cycle_and_bad_arguments_exit_with_status_2() {
    let path = fixture("rejected/no_complete_cycle.csv");
    let out = exofit(&["analyze", path.to_str().unwrap()]);
    assert!(refused(&out).contains("no complete gait cycle"));

    let winter = fixture("winter2009/sagittal_angles.csv");
    let out = exofit(&[
        "analyze",
        winter.to_str().unwrap(),
        "--map",
        "frame=elbow_left",
    ]);
    assert!(refused(&out).contains("is not a channel"));

    let out = exofit(&["analyze", "/nonexistent/walk.csv"]);
    assert!(refused(&out).contains("cannot read the file"));
}

/// Left leg only, 10 s at 100 Hz, with a time column: a smooth gait-like pattern.
fn left_only_csv(name: &str) -> std::path::PathBuf {
    let mut text = String::from("time,L Hip,L Knee\n");
    for i in 0..1000 {
        let t = i as f64 / 100.0;
        let p = std::f64::consts::TAU * t / 1.1;
        let knee = 30.0 - 28.0 * (2.0 * p + 0.5).cos() * (0.5 + 0.5 * (p - 1.0).sin());
        text.push_str(&format!("{t:.2},{:.3},{knee:.3}\n", 10.0 + 20.0 * p.cos()));
    }
    scratch(name, text.as_bytes())
}

fn stderr_of(args: &[&str]) -> String {
    refused(&exofit(args))
}

#[test]
fn heel_strikes_that_do_not_apply_or_repeat_are_refused_with_their_number() {
    let path = left_only_csv("left_only_events.csv");
    let file = path.to_str().unwrap();
    let stderr = stderr_of(&["analyze", file, "--units", "deg", "--events", "R:0.5,R:1.6"]);
    assert!(
        stderr.contains(
            "none of the given heel strikes applies: event 1 (right 0.5 s), event 2 (right 1.6 s)"
        ),
        "{stderr}"
    );
    let stderr = stderr_of(&["analyze", file, "--units", "deg", "--events", "0.5,0.5,1.6"]);
    assert!(
        stderr.contains("heel-strike event 2 (0.5 s): the same left heel strike as event 1"),
        "{stderr}"
    );
}

#[test]
fn dropped_and_implausible_heel_strikes_are_warned_about() {
    // Left heel strikes every 1.1 s (the recording's cycle) with one 0.2 s after the first,
    // where the knee shows no swing ending: it is left out and named, and so is the right
    // strike of a recording that has no right side.
    let path = left_only_csv("left_only_warnings.csv");
    let file = path.to_str().unwrap();
    let events = "0.5,0.7,1.6,2.7,3.8,R:3";
    let out = exofit(&["analyze", file, "--units", "deg", "--events", events]);
    assert!(out.status.success(), "{out:?}");
    let text = String::from_utf8(out.stdout).unwrap();
    assert!(
        text.contains("warning: given heel strikes left out: event 6 (right 3 s)"),
        "{text}"
    );
    assert!(
        text.contains("warning: left side: the heel strike at 0.700 s (the given heel strikes)"),
        "{text}"
    );
    assert!(
        text.contains("left: 3 cycles from the given heel strikes"),
        "{text}"
    );
    // Alone with the first, the out-of-place strike leaves no cycle: the refusal says where
    // the caller's second strike went (a 0.2 s "cycle" is no stride to report).
    let stderr = stderr_of(&["analyze", file, "--units", "deg", "--events", "0.5,0.7"]);
    assert!(
        stderr.contains("1 heel strikes give no usable cycle"),
        "{stderr}"
    );
    assert!(stderr.contains("the heel strike at 0.700 s"), "{stderr}");
}

#[test]
fn a_millisecond_time_column_is_named_as_the_cause() {
    let path = fixture("rejected/time_in_milliseconds.csv");
    let stderr = stderr_of(&["analyze", path.to_str().unwrap()]);
    assert!(!stderr.contains("too short"), "{stderr}");
    assert!(stderr.contains("800 samples over 7990 s"), "{stderr}");
    assert!(
        stderr.contains("say so in its name (`time (ms)` or `time_ms`)"),
        "{stderr}"
    );
}

#[test]
fn unmapped_winter_and_a_mapped_time_column_get_clear_messages() {
    let winter = fixture("winter2009/sagittal_angles.csv");
    let stderr = stderr_of(&["analyze", winter.to_str().unwrap()]);
    assert!(
        stderr.contains("needs hip and knee flexion of at least one side; found none of"),
        "{stderr}"
    );
    assert!(stderr.contains("--map"), "{stderr}");
    let path = left_only_csv("left_only_map_time.csv");
    let stderr = stderr_of(&[
        "analyze",
        path.to_str().unwrap(),
        "--map",
        "time=hip_flexion_left",
    ]);
    assert!(
        stderr.contains("mapped column \"time\" is the file's time column, not an angle"),
        "{stderr}"
    );
}

fn json_of(args: &[&str]) -> serde_json::Value {
    let out = exofit(args);
    succeeded(&out);
    serde_json::from_slice(&out.stdout).unwrap()
}

fn warning_codes(json: &serde_json::Value) -> Vec<String> {
    json["warnings"]
        .as_array()
        .unwrap()
        .iter()
        .map(|w| w["code"].as_str().unwrap().to_string())
        .collect()
}

/// The layouts' pattern strides every 1.1 s (tests/fixtures/recordings/layouts/make_layouts.py).
const LAYOUT_CADENCE: f64 = 120.0 / 1.1;

#[test]
fn a_nexus_csv_export_is_analysed_from_its_model_outputs() {
    let path = fixture("layouts/nexus_export.csv");
    let json = json_of(&["analyze", path.to_str().unwrap(), "--json"]);
    assert_eq!(json["sample_rate_hz"], 100.0);
    assert_eq!(json["channels"].as_array().unwrap().len(), 4);
    let cadence = json["cadence_steps_per_min"].as_f64().unwrap();
    assert!(
        (cadence - LAYOUT_CADENCE).abs() < 0.02 * LAYOUT_CADENCE,
        "{cadence}"
    );
}

#[test]
fn the_knee_sign_is_read_off_an_opensim_file_and_can_be_forced() {
    let path = fixture("layouts/gait2392_ik_saved_as.txt");
    let file = path.to_str().unwrap();
    // Saved as .txt, still read as OpenSim: radians converted, knee negated, and said so.
    let json = json_of(&["analyze", file, "--json"]);
    let chosen: Vec<&serde_json::Value> = json["warnings"]
        .as_array()
        .unwrap()
        .iter()
        .filter(|w| w["code"] == "knee_sign_chosen")
        .collect();
    assert_eq!(chosen.len(), 1, "{json}");
    assert!(
        chosen[0]["message"].as_str().unwrap().contains("negated"),
        "{}",
        chosen[0]
    );
    let cadence = json["cadence_steps_per_min"].as_f64().unwrap();
    assert!(
        (cadence - LAYOUT_CADENCE).abs() < 0.02 * LAYOUT_CADENCE,
        "{cadence}"
    );
    let knee_max = |json: &serde_json::Value| {
        json["mean_cycle"]["knee_flexion_right"]
            .as_array()
            .unwrap()
            .iter()
            .map(|v| v.as_f64().unwrap())
            .fold(f64::NEG_INFINITY, f64::max)
    };
    // The pattern's largest knee flexion, computed from its formula.
    let truth = (0..10_000)
        .map(|i| {
            let p = std::f64::consts::TAU * i as f64 / 10_000.0;
            30.0 - 28.0 * (2.0 * p + 0.5).cos() * (0.5 + 0.5 * (p - 1.0).sin())
        })
        .fold(f64::NEG_INFINITY, f64::max);
    assert!(
        (knee_max(&json) - truth).abs() < 1.0,
        "{} vs {truth}",
        knee_max(&json)
    );
    // Forced as written: the knee stays negative (its mean cycle peaks near zero).
    let forced = json_of(&["analyze", file, "--knee-sign", "flexion-positive", "--json"]);
    assert!(!warning_codes(&forced).contains(&"knee_sign_chosen".to_string()));
    assert!(knee_max(&forced) < 0.0, "{}", knee_max(&forced));
}

#[test]
fn fit_takes_the_knee_sign_too() {
    let path = fixture("layouts/opencap_rajagopal.mot");
    let out = exofit(&[
        "fit",
        path.to_str().unwrap(),
        "--height-m",
        "1.75",
        "--knee-sign",
        "flexion-positive",
        "--json",
    ]);
    succeeded(&out);
    let out = exofit(&["fit", path.to_str().unwrap(), "--knee-sign", "sideways"]);
    assert_eq!(out.status.code(), Some(2), "{out:?}");
}

#[test]
fn a_wrong_in_degrees_header_is_named_and_units_deg_overrides_it() {
    let path = fixture("layouts/indegrees_no_over_degrees.mot");
    let file = path.to_str().unwrap();
    let stderr = stderr_of(&["analyze", file]);
    assert!(
        stderr.contains("an impossible angle in radians"),
        "{stderr}"
    );
    assert!(stderr.contains("--units deg"), "{stderr}");
    let json = json_of(&["analyze", file, "--units", "deg", "--json"]);
    assert!(
        warning_codes(&json).contains(&"units_overridden".to_string()),
        "{json}"
    );
    let cadence = json["cadence_steps_per_min"].as_f64().unwrap();
    assert!(
        (cadence - LAYOUT_CADENCE).abs() < 0.02 * LAYOUT_CADENCE,
        "{cadence}"
    );
}

#[test]
fn an_absurd_rate_is_refused_naming_the_option() {
    let path = left_only_csv_without_time("left_only_no_time.csv");
    let stderr = stderr_of(&["analyze", path.to_str().unwrap(), "--rate", "1e300"]);
    assert!(
        stderr.contains("sample rate 1e300 Hz (caller) is outside 0.01 to 1e6 Hz"),
        "{stderr}"
    );
    assert!(stderr.contains("--rate HZ"), "{stderr}");
}

#[test]
fn unrecognised_columns_get_the_map_that_would_use_them() {
    let mut text = String::from("time,R Knee Flex,R Hip Flex\n");
    for i in 0..600 {
        let t = i as f64 / 100.0;
        let p = std::f64::consts::TAU * t / 1.1;
        let knee = 30.0 - 28.0 * (2.0 * p + 0.5).cos() * (0.5 + 0.5 * (p - 1.0).sin());
        text.push_str(&format!("{t:.2},{knee:.3},{:.3}\n", 10.0 + 20.0 * p.cos()));
    }
    // `R Knee Flex` is recognised; rename it so it is not.
    let text = text.replacen(
        "R Knee Flex,R Hip Flex",
        "R Knee Flex raw,R Hip Flex raw",
        1,
    );
    let path = scratch("unrecognised_flex.csv", text.as_bytes());
    let stderr = stderr_of(&["analyze", path.to_str().unwrap()]);
    assert!(
        stderr.contains("map \"R Knee Flex raw\"=knee_flexion_right"),
        "{stderr}"
    );
    let out = exofit(&[
        "analyze",
        path.to_str().unwrap(),
        "--map",
        "R Knee Flex raw=knee_flexion_right",
        "--map",
        "R Hip Flex raw=hip_flexion_right",
    ]);
    succeeded(&out);
}

#[test]
fn a_byte_order_mark_does_not_hide_the_time_column() {
    let plain = std::fs::read(left_only_csv("left_only_plain.csv")).unwrap();
    let mut bom = vec![0xEF, 0xBB, 0xBF];
    bom.extend_from_slice(&plain);
    let path = scratch("left_only_bom.csv", &bom);
    let json = json_of(&[
        "analyze",
        path.to_str().unwrap(),
        "--units",
        "deg",
        "--json",
    ]);
    assert!(
        (json["sample_rate_hz"].as_f64().unwrap() - 100.0).abs() < 1e-6,
        "{json}"
    );
    assert!(
        !warning_codes(&json).contains(&"ignored_columns".to_string()),
        "{json}"
    );
}

/// [`left_only_csv`] without its time column (the rate must be given).
fn left_only_csv_without_time(name: &str) -> std::path::PathBuf {
    let text = std::fs::read_to_string(left_only_csv(name)).unwrap();
    let stripped: String = text
        .lines()
        .map(|l| l.split_once(',').unwrap().1.to_string() + "\n")
        .collect();
    scratch(name, stripped.as_bytes())
}

#[test]
fn analyze_json_is_the_library_analysis_read_back_equal() {
    use kinematics::gait::{
        self, AnalysisOptions, AngleUnits, Channel, GaitAnalysis, ImportOptions,
    };
    let mut args = winter_args();
    args.push("--json".into());
    let out = exofit(&args);
    assert!(out.status.success());
    let printed: GaitAnalysis = serde_json::from_slice(&out.stdout).unwrap();
    let options = ImportOptions {
        file_name: Some("sagittal_angles.csv".into()),
        units: Some(AngleUnits::Degrees),
        mapping: vec![
            (
                "hip_flex_filt6Hz_deg".into(),
                Channel::recognise("hip_flexion_right").unwrap(),
            ),
            (
                "knee_flex_filt6Hz_deg".into(),
                Channel::recognise("knee_flexion_right").unwrap(),
            ),
        ],
        ..ImportOptions::default()
    };
    let bytes = std::fs::read(fixture("winter2009/sagittal_angles.csv")).unwrap();
    let recording = gait::import(&bytes, &options).unwrap();
    let library = gait::analyze(&recording, &AnalysisOptions::default()).unwrap();
    assert_eq!(printed, library);
}
