//! The corpus of real files written by other software (`tests/fixtures/recordings/real/`,
//! provenance and licences in its README), each read and analysed as a user would, against
//! the truths in its `truth.json`: derived by `derive_truth.py` with pandas and ezc3d, heel
//! strikes from the ground-reaction forces (or the foot's forward excursion where a file has
//! no force data), never by exofit.
//!
//! For each file and case (options such as `units deg`): the import's outcome (read, or
//! refused with which error code), the sample rate, the sample count, the channels found
//! and their values at a few samples (degrees, flexion positive); then the analysis with the
//! true heel strikes (cycle count, cadence, the mean cycle at every 10 %) and without them
//! (detection: the cadence; a file whose own events are the true heel strikes: all of it).
//! A refusal must carry the expected error `code`, and name what truth.json says it must
//! (a C3D's point labels, a line). A failure lists every mismatch of the file, naming the
//! file and the case.
//!
//! Tolerances, and why:
//! - sample rate 0.1 %: both sides take the rate from the file (OpenSim's times are printed
//!   to 8 decimals, so 1/60 s steps give 59.99999 Hz).
//! - channel values 0.01 degree: values copied from the file (text to 4-6 decimals, C3D float).
//! - cadence with the true heel strikes 0.5 %: the same times and arithmetic; the truth's
//!   times are rounded to 0.1 ms.
//! - mean cycle with the true heel strikes 1 degree: both resample linearly between the same
//!   times; the truth averages every cycle (none is an outlier: durations within 2.8 % of
//!   their median, against the 25 % that excludes one).
//! - cadence without them 5 %: detection misplaces a heel strike by up to 1.6 % of the cycle
//!   (docs/gait.md, measured), so a duration by up to 3.2 %, and it may use strides the force
//!   plates do not cover (strides within 2.8 % of their median in these trials).

use std::path::PathBuf;
use std::sync::OnceLock;

use kinematics::gait::{
    self, AnalysisOptions, AngleUnits, Channel, GaitAnalysis, HeelStrike, ImportOptions, Recording,
};
use kinematics::mechanism::Side;
use serde_json::Value;

const RATE_TOLERANCE: f64 = 0.001;
const VALUE_TOLERANCE_DEG: f64 = 0.01;
const GIVEN_CADENCE_TOLERANCE: f64 = 0.005;
const MEAN_CYCLE_TOLERANCE_DEG: f64 = 1.0;
const DETECTED_CADENCE_TOLERANCE: f64 = 0.05;

fn corpus(name: &str) -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("../tests/fixtures/recordings/real")
        .join(name)
}

fn truth() -> &'static Value {
    static TRUTH: OnceLock<Value> = OnceLock::new();
    TRUTH.get_or_init(|| {
        let text = std::fs::read_to_string(corpus("truth.json")).expect("truth.json");
        serde_json::from_str(&text).expect("truth.json is JSON")
    })
}

fn entry(file: &str) -> &'static Value {
    truth()["files"]
        .as_array()
        .expect("files")
        .iter()
        .find(|e| e["file"] == file)
        .unwrap_or_else(|| panic!("{file} is not in truth.json"))
}

fn side(name: &str) -> Side {
    match name {
        "left" => Side::Left,
        "right" => Side::Right,
        other => panic!("side {other}"),
    }
}

/// False for a NaN too.
fn within(got: f64, want: f64, tolerance: f64) -> bool {
    (got - want).abs() <= tolerance
}

fn num(v: &Value) -> f64 {
    v.as_f64().unwrap_or_else(|| panic!("not a number: {v}"))
}

/// The `code` an error serialises with (`missing_channels`, ...).
fn code_of<E: serde::Serialize>(error: &E) -> String {
    serde_json::to_value(error).expect("error serialises")["code"]
        .as_str()
        .unwrap_or("?")
        .to_string()
}

fn codes(expected: &Value) -> Vec<String> {
    expected["codes"]
        .as_array()
        .expect("codes")
        .iter()
        .map(|c| c.as_str().unwrap().to_string())
        .collect()
}

// What the test reads of a `Recording` directly, in one place.

/// The recording's first sample time: the truth gives heel strikes from the first sample, so
/// they hold whatever time base a format uses (a Vicon C3D starts at its first frame's time).
fn first_time(recording: &Recording) -> f64 {
    recording.times_s()[0]
}

fn rate(recording: &Recording) -> f64 {
    recording.sample_rate_hz()
}

/// The canonical channels found (`hip_flexion_left`, ...).
fn found(recording: &Recording) -> Vec<String> {
    recording.channels().keys().map(|c| c.name()).collect()
}

fn warnings(recording: &Recording) -> &[gait::Warning] {
    recording.warnings()
}

/// Every mismatch of one file, named by its case.
struct Report {
    file: String,
    case: String,
    failures: Vec<String>,
}

impl Report {
    fn fail(&mut self, what: String) {
        self.failures.push(format!("[{}] {what}", self.case));
    }

    fn close(&mut self, what: &str, got: f64, want: f64, tolerance: f64) {
        if !within(got, want, tolerance) {
            self.fail(format!(
                "{what}: got {got}, want {want} (tolerance {tolerance})"
            ));
        }
    }
}

/// Checks every case of `file` and fails with the list of mismatches.
fn check(file: &str) {
    let entry = entry(file);
    let mut report = Report {
        file: file.to_string(),
        case: String::new(),
        failures: Vec::new(),
    };
    let bytes = std::fs::read(corpus(file)).unwrap_or_else(|e| panic!("{file}: {e}"));
    for case in entry["cases"].as_array().expect("cases") {
        report.case = case["name"].as_str().unwrap_or("?").to_string();
        check_case(&bytes, case, &mut report);
    }
    assert!(
        report.failures.is_empty(),
        "{} ({}):\n  {}",
        report.file,
        entry["kind"].as_str().unwrap_or(""),
        report.failures.join("\n  ")
    );
}

fn import_options(file: &str, options: &Value) -> ImportOptions {
    let name = file.rsplit('/').next().unwrap_or(file);
    ImportOptions {
        file_name: Some(name.to_string()),
        units: match options["units"].as_str() {
            Some("deg") => Some(AngleUnits::Degrees),
            Some("rad") => Some(AngleUnits::Radians),
            _ => None,
        },
        ..ImportOptions::default()
    }
}

fn check_case(bytes: &[u8], case: &Value, report: &mut Report) {
    let expected_import = &case["import"];
    let expected_analysis = &case["analysis"];
    let options = import_options(&report.file, &case["options"]);
    let recording = match gait::import(bytes, &options) {
        Ok(recording) => recording,
        Err(error) => {
            let code = code_of(&error);
            // A refusal is right at either stage when the truth expects that code.
            let expected = if expected_import["outcome"] == "refused" {
                codes(expected_import)
            } else if expected_analysis["outcome"] == "refused" {
                codes(expected_analysis)
            } else {
                Vec::new()
            };
            if !expected.contains(&code) {
                report.fail(format!(
                    "import refused with {code} ({error}); want {}",
                    outcome_text(expected_import, expected_analysis)
                ));
            }
            // What the message must name to help (a C3D's point labels, ...).
            let message = error.to_string();
            for word in expected_import["message_mentions"]
                .as_array()
                .into_iter()
                .flatten()
            {
                let word = word.as_str().unwrap();
                if !message.contains(word) {
                    report.fail(format!("the refusal does not mention {word:?}: {message}"));
                }
            }
            return;
        }
    };
    if expected_import["outcome"] == "refused" {
        report.fail(format!(
            "imported ({} samples at {} Hz, channels {:?}); want refusal {:?} ({})",
            recording.samples(),
            rate(&recording),
            found(&recording),
            codes(expected_import),
            expected_import["why"].as_str().unwrap_or("")
        ));
        return;
    }
    if expected_import["outcome"] == "ok" {
        check_import(&recording, expected_import, report);
    }
    if expected_analysis.is_object() {
        check_analysis(&recording, expected_analysis, report);
    }
}

fn outcome_text(import: &Value, analysis: &Value) -> String {
    if import["outcome"] == "refused" {
        format!("import refused with one of {:?}", codes(import))
    } else if analysis["outcome"] == "refused" {
        format!("analysis refused with one of {:?}", codes(analysis))
    } else {
        "a recording".to_string()
    }
}

fn check_import(recording: &Recording, expected: &Value, report: &mut Report) {
    // null: an irregular time column (an integrator's steps) has no nominal rate to assert.
    if let Some(want_rate) = expected["sample_rate_hz"].as_f64() {
        report.close(
            "sample rate (Hz)",
            rate(recording),
            want_rate,
            want_rate * RATE_TOLERANCE,
        );
    }
    let want_samples = expected["samples"].as_u64().unwrap() as usize;
    if recording.samples() != want_samples {
        report.fail(format!(
            "samples: got {}, want {want_samples}",
            recording.samples()
        ));
    }
    for (name, channel) in expected["channels"].as_object().expect("channels") {
        let parsed: Channel = name.parse().expect("channel name");
        let Some(values) = recording.channel(parsed.side, parsed.joint) else {
            report.fail(format!(
                "channel {name} (column {}) not found; found {:?}",
                channel["column"],
                found(recording)
            ));
            continue;
        };
        // One line per channel: the samples that differ (a sign error shows in all of them).
        let samples = channel["samples"].as_array().unwrap();
        let off: Vec<String> = samples
            .iter()
            .filter_map(|sample| {
                let index = sample[0].as_u64().unwrap() as usize;
                let want = num(&sample[1]);
                match values.get(index) {
                    Some(&got) if within(got, want, VALUE_TOLERANCE_DEG) => None,
                    Some(&got) => Some(format!("sample {index}: got {got:.4}, want {want:.4}")),
                    None => Some(format!("no sample {index}")),
                }
            })
            .collect();
        if !off.is_empty() {
            report.fail(format!(
                "{name} (deg, flexion positive), {} of {} samples differ: {}",
                off.len(),
                samples.len(),
                off.join("; ")
            ));
        }
    }
    for warning in expected["warnings"].as_array().into_iter().flatten() {
        let want = warning.as_str().unwrap();
        let warned = warnings(recording)
            .iter()
            .any(|w| serde_json::to_value(w.code).unwrap() == want);
        if !warned {
            report.fail(format!("no {want} warning"));
        }
    }
}

/// The truth's heel strikes, moved to the recording's time base.
fn true_heel_strikes(recording: &Recording, expected: &Value) -> Vec<HeelStrike> {
    let origin = first_time(recording);
    let mut strikes = Vec::new();
    for (name, times) in expected["heel_strikes_s"].as_object().into_iter().flatten() {
        for t in times.as_array().unwrap() {
            strikes.push(HeelStrike {
                side: Some(side(name)),
                time_s: origin + num(t),
            });
        }
    }
    strikes
}

fn check_analysis(recording: &Recording, expected: &Value, report: &mut Report) {
    let given = AnalysisOptions {
        heel_strikes: true_heel_strikes(recording, expected),
    };
    let with_given = !given.heel_strikes.is_empty();
    let mut runs = vec![(false, AnalysisOptions::default())];
    if with_given {
        runs.insert(0, (true, given));
    }
    for (given, options) in runs {
        let label = if given {
            "with the true heel strikes"
        } else {
            "without heel strikes"
        };
        let result = gait::analyze(recording, &options);
        match (expected["outcome"].as_str(), result) {
            (Some("refused"), Ok(analysis)) => report.fail(format!(
                "analysis {label}: {} cycles at {:.1} steps/min; want refusal {:?} ({})",
                analysis.cycle_duration_s.count,
                analysis.cadence_steps_per_min,
                codes(expected),
                expected["why"].as_str().unwrap_or("")
            )),
            (Some("refused"), Err(error)) => {
                let code = code_of(&error);
                if !codes(expected).contains(&code) {
                    report.fail(format!(
                        "analysis {label} refused with {code} ({error}); want one of {:?}",
                        codes(expected)
                    ));
                }
            }
            // Detection may refuse a recording too short for it (one swing phase per side),
            // as long as it says so rather than report other cycles.
            (_, Err(error))
                if !given
                    && expected["detection_may_refuse"].is_string()
                    && code_of(&error) == "no_complete_cycle" => {}
            (_, Err(error)) => report.fail(format!(
                "analysis {label} refused with {} ({error}); want cadence {}",
                code_of(&error),
                expected["cadence_steps_per_min"]
            )),
            (_, Ok(analysis)) => {
                finite_json(&analysis, label, report);
                // A file whose own events are the true heel strikes must give the same
                // analysis without them.
                if given || expected["heel_strikes_in_file"] == true {
                    check_given(&analysis, expected, label, report);
                } else {
                    let want = num(&expected["cadence_steps_per_min"]);
                    report.close(
                        &format!("cadence {label} (steps/min; detection or the file's events)"),
                        analysis.cadence_steps_per_min,
                        want,
                        want * DETECTED_CADENCE_TOLERANCE,
                    );
                }
            }
        }
    }
}

fn check_given(analysis: &GaitAnalysis, expected: &Value, label: &str, report: &mut Report) {
    for (name, count) in expected["cycles"].as_object().unwrap() {
        let want = count.as_u64().unwrap() as usize;
        let got = analysis.cycles.get(side(name)).len();
        if got != want {
            report.fail(format!("{name} cycles {label}: got {got}, want {want}"));
        }
    }
    let want = num(&expected["cadence_steps_per_min"]);
    report.close(
        &format!("cadence {label} (steps/min)"),
        analysis.cadence_steps_per_min,
        want,
        want * GIVEN_CADENCE_TOLERANCE,
    );
    for (name, points) in expected["mean_cycle"].as_object().unwrap() {
        let channel: Channel = name.parse().unwrap();
        let Some(mean) = analysis.mean_cycle(channel.side, channel.joint) else {
            report.fail(format!("no mean cycle of {name}"));
            continue;
        };
        // One line per channel: how many points are off, and the worst.
        let mut off = Vec::new();
        for (percent, value) in points.as_object().unwrap() {
            let p: usize = percent.parse().unwrap();
            let (got, want) = (mean[p], num(value));
            if !within(got, want, MEAN_CYCLE_TOLERANCE_DEG) {
                off.push((p, got, want));
            }
        }
        if let Some(&(p, got, want)) = off
            .iter()
            .max_by(|a, b| (a.1 - a.2).abs().total_cmp(&(b.1 - b.2).abs()))
        {
            report.fail(format!(
                "mean {name} {label}: {} of {} points off by more than {MEAN_CYCLE_TOLERANCE_DEG} deg; \
                 worst at {p} %: got {got:.2}, want {want:.2}",
                off.len(),
                points.as_object().unwrap().len()
            ));
        }
    }
}

/// No result holds a non-finite number: serde_json writes one as `null`, and no field of an
/// analysis of a two-sided or one-sided recording with cycles is otherwise null.
fn finite_json(analysis: &GaitAnalysis, label: &str, report: &mut Report) {
    let json = serde_json::to_value(analysis).unwrap();
    for key in [
        "cadence_steps_per_min",
        "mean_cycle",
        "sd_cycle",
        "range_of_motion_deg",
        "cycle_duration_s",
    ] {
        if json[key].is_null() || json[key].to_string().contains("null") {
            report.fail(format!(
                "analysis {label}: {key} holds a null: {}",
                json[key]
            ));
        }
    }
}

// ------------------------------------------------------------------- one test per file

#[test]
fn opensim_gait2392_ik() {
    check("opensim/gait2392_subject01_walk1_ik.mot");
}

#[test]
fn opensim_gait10dof18musc_ik() {
    check("opensim/gait10dof18musc_subject01_walk_IK.mot");
}

#[test]
fn opensim_ik_saved_as_txt() {
    check("opensim/gait10dof18musc_subject01_walk_IK_saved_as.txt");
}

#[test]
fn opensim_gait2354_ik_shorter_than_a_stride() {
    check("opensim/gait2354_subject01_walk1_ik.mot");
}

#[test]
fn opensim_rra_kinematics_in_degrees_under_a_radians_header() {
    check("opensim/gait2392_subject01_walk1_RRA_Kinematics_q_sagittal.sto");
}

#[test]
fn opensim_running_ik_with_161_columns() {
    check("opensim/subject02_running_arms_ik_first300.mot");
}

#[test]
fn opensim_states_with_155_columns() {
    check("opensim/gait2354_subject01_walk1_states_degrees.mot");
}

#[test]
fn opensim_ground_reaction_forces_walking() {
    check("opensim/subject01_walk1_grf.mot");
}

#[test]
fn opensim_static_pose_with_302_columns() {
    check("opensim/gait2354_subject01_static_output.mot");
}

#[test]
fn opencap_walking() {
    check("opencap/walking1_videoAndMocap.mot");
}

#[test]
fn opencap_layout_rajagopal_knee_sign() {
    check("opencap/rajagopal_sign_gait10dof18musc_walk.mot");
}

#[test]
fn opencap_default_pose() {
    check("opencap/DefaultPosition_rajagopal.mot");
}

#[test]
fn vicon_c3d_stair_descent_with_force_plates() {
    check("c3d_gait/Movement_trial.c3d");
}

#[test]
fn vicon_nexus_csv_model_outputs() {
    check("nexus/Movement_trial.csv");
}

#[test]
fn c3d_flat_event_times() {
    check("c3d_gait/flat_event_times_from_Movement_trial.c3d");
}

#[test]
fn vicon_c3d_static_trial() {
    check("c3d_gait/Sample_Static.c3d");
}

#[test]
fn c3d_markers_only() {
    check("c3d_gait/kinematics_racing_static.c3d");
}

#[test]
fn vicon_nexus_csv_gap_in_a_used_column() {
    check("nexus/Movement_trial_hip_knee_gap.csv");
}

#[test]
fn vicon_csv_trajectories_only() {
    check("nexus/Sample_Static_trajectories_first50.csv");
}

/// Every file of truth.json has its test above, and every file in the corpus has its truth.
#[test]
fn every_corpus_file_has_a_truth_and_a_test() {
    let source = include_str!("real_files.rs");
    let mut missing = Vec::new();
    for entry in truth()["files"].as_array().unwrap() {
        let file = entry["file"].as_str().unwrap();
        if !source.contains(&format!("check(\"{file}\")")) {
            missing.push(format!("{file}: no test"));
        }
        if !corpus(file).is_file() {
            missing.push(format!("{file}: not in the corpus"));
        }
    }
    for folder in ["opensim", "opencap", "nexus", "c3d_gait"] {
        for file in std::fs::read_dir(corpus(folder)).unwrap() {
            let name = format!("{folder}/{}", file.unwrap().file_name().to_string_lossy());
            let known = truth()["files"]
                .as_array()
                .unwrap()
                .iter()
                .any(|e| e["file"] == name.as_str());
            // A force file read only for the truth of another is listed as refused itself.
            if !known {
                missing.push(format!("{name}: no truth"));
            }
        }
    }
    assert!(missing.is_empty(), "{missing:#?}");
}
