//! The gait plausibility stage and the event cross-check on real files of the corpus
//! (`tests/fixtures/recordings/real/`, provenance in its README): every real walk passes every
//! check, and each check refuses or warns on a real file cut to show the fault it looks for.
//!
//! How the files are cut (in code, below, from the corpus files as committed):
//! - **knees in phase**: the right leg's hip and knee copied onto the left (both legs then
//!   bend together, as in squats or sit-to-stand);
//! - **hip and knee together**: one leg kept, its knee copied onto its hip (the two joints
//!   flex and extend together through the cycle, as in a squat);
//! - **radians**: every angle divided by 180 / pi (a file in radians, read as degrees);
//! - **signs**: the hips, or the knees, negated (flexion written negative);
//! - **events**: the file's own right heel strikes (its C3D `EVENT` group, as
//!   `toe_off.json` lists them, derived with ezc3d, not exofit) given as the caller's, with
//!   one left out, one moved 0.13 s late, or one added in mid-stride; the truth is the cadence
//!   of the file's complete event cycles.

use std::collections::BTreeMap;
use std::path::PathBuf;

use kinematics::gait::{
    self, AnalysisError, AnalysisOptions, Channel, CycleFlag, GaitAnalysis, HeelStrike,
    ImportOptions, Joint, Recording, WalkingCheck, WarningCode,
};
use kinematics::mechanism::Side;
use serde_json::Value;

fn corpus(name: &str) -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("../tests/fixtures/recordings/real")
        .join(name)
}

fn import(name: &str) -> Recording {
    let bytes = std::fs::read(corpus(name)).unwrap();
    let options = ImportOptions {
        file_name: Some(name.into()),
        ..ImportOptions::default()
    };
    gait::import(&bytes, &options).unwrap_or_else(|e| panic!("{name}: {e}"))
}

/// The recording with its channels replaced.
fn with_channels(recording: &Recording, channels: BTreeMap<Channel, Vec<f64>>) -> Recording {
    Recording::new(recording.times_s().to_vec(), channels).unwrap()
}

fn mapped(recording: &Recording, f: impl Fn(Channel, &[f64]) -> Option<Vec<f64>>) -> Recording {
    let channels = recording
        .channels()
        .iter()
        .filter_map(|(&c, v)| f(c, v).map(|v| (c, v)))
        .collect();
    with_channels(recording, channels)
}

fn codes(analysis: &GaitAnalysis) -> Vec<String> {
    analysis
        .warnings
        .iter()
        .map(|w| {
            serde_json::to_value(w.code)
                .unwrap()
                .as_str()
                .unwrap()
                .to_string()
        })
        .collect()
}

fn refused_check(result: Result<GaitAnalysis, AnalysisError>) -> (WalkingCheck, String) {
    match result {
        Err(error @ AnalysisError::NotWalking { check, .. }) => (check, error.to_string()),
        other => panic!("want not_walking, got {other:?}"),
    }
}

/// Walking (and one running) files of the corpus, analysed without options: their own events
/// or detection.
const WALKS: [&str; 9] = [
    "c3d/vicon_nexus_flat_events.c3d",
    "c3d/vicon_flat_events_120hz.c3d",
    "c3d/vicon_angles_v_suffix.c3d",
    "c3d/vicon_dec_int_subject_prefix.c3d",
    "c3d_gait/flat_event_times_from_Movement_trial.c3d",
    "nexus/Movement_trial.csv",
    "opensim/gait2392_subject01_walk1_ik.mot",
    "opensim/gait10dof18musc_subject01_walk_IK.mot",
    "opensim/subject02_running_arms_ik_first300.mot",
];

#[test]
fn every_real_walk_passes_every_check() {
    const STAGE: [&str; 6] = [
        "event_inconsistent",
        "hip_sign_suspect",
        "knee_sign_suspect",
        "irregular_cycles",
        "running",
        "side_cadence_mismatch",
    ];
    for name in WALKS {
        let analysis = gait::analyze(&import(name), &AnalysisOptions::default())
            .unwrap_or_else(|e| panic!("{name}: {e}"));
        let mut flagged: Vec<String> = codes(&analysis)
            .into_iter()
            .filter(|c| STAGE.contains(&c.as_str()))
            .collect();
        // Measured: 173 steps/min, the knee at 107 degrees in swing.
        if name.contains("running") {
            assert_eq!(flagged, ["running"], "{name}");
            continue;
        }
        // One cycle per side in a slow trial (87.5 steps/min): 1.43 s against 1.32 s, 8 %
        // apart, over the 5 % that warns (but under the 25 % that refuses).
        if name.contains("vicon_dec_int") {
            assert_eq!(flagged, ["side_cadence_mismatch"], "{name}");
            continue;
        }
        flagged.sort();
        assert!(flagged.is_empty(), "{name}: {flagged:?}");
        for side in [Side::Left, Side::Right] {
            assert!(
                analysis.cycles.get(side).iter().all(|c| c.flags.is_empty()),
                "{name}"
            );
        }
    }
}

#[test]
fn the_same_leg_on_both_sides_is_refused_as_knees_in_phase() {
    for name in [
        "opensim/gait2392_subject01_walk1_ik.mot",
        "c3d/vicon_nexus_flat_events.c3d",
    ] {
        let recording = import(name);
        let right = |joint| recording.channel(Side::Right, joint).unwrap().to_vec();
        let mut channels = BTreeMap::new();
        for side in [Side::Left, Side::Right] {
            for joint in [Joint::Hip, Joint::Knee] {
                channels.insert(Channel::new(joint, side), right(joint));
            }
        }
        let cut = with_channels(&recording, channels);
        let (check, message) = refused_check(gait::analyze(&cut, &AnalysisOptions::default()));
        assert_eq!(check, WalkingCheck::KneesInPhase, "{name}: {message}");
        assert!(
            message.starts_with("not walking: both knees bend together (correlation 1.00"),
            "{name}: {message}"
        );
    }
}

#[test]
fn a_hip_that_follows_the_knee_is_refused_as_hip_and_knee_together() {
    let recording = import("c3d/vicon_nexus_flat_events.c3d");
    let knee = recording
        .channel(Side::Right, Joint::Knee)
        .unwrap()
        .to_vec();
    let mut channels = BTreeMap::new();
    channels.insert(Channel::new(Joint::Hip, Side::Right), knee.clone());
    channels.insert(Channel::new(Joint::Knee, Side::Right), knee);
    let cut = with_channels(&recording, channels);
    let (check, message) = refused_check(gait::analyze(&cut, &AnalysisOptions::default()));
    assert_eq!(check, WalkingCheck::HipAndKneeTogether, "{message}");
    assert!(
        message.contains("the right hip and knee flex and extend together"),
        "{message}"
    );
}

#[test]
fn a_walk_in_radians_read_as_degrees_is_refused_naming_the_units() {
    for name in [
        "opensim/gait2392_subject01_walk1_ik.mot",
        "c3d/vicon_nexus_flat_events.c3d",
    ] {
        let recording = import(name);
        let cut = mapped(&recording, |_, v| {
            Some(v.iter().map(|x| x.to_radians()).collect())
        });
        let error = gait::analyze(&cut, &AnalysisOptions::default()).unwrap_err();
        let json = serde_json::to_value(&error).unwrap();
        assert_eq!(json["code"], "implausible_radians", "{name}: {error}");
        assert!(
            error
                .to_string()
                .starts_with("these values look like radians, read as degrees")
                && error.to_string().contains("units rad"),
            "{name}: {error}"
        );
        // The walk itself, in degrees, is not refused.
        assert!(gait::analyze(&recording, &AnalysisOptions::default()).is_ok());
    }
}

#[test]
fn negated_hips_and_knees_are_named() {
    let recording = import("c3d/vicon_nexus_flat_events.c3d");
    let hips = mapped(&recording, |c, v| {
        Some(if c.joint == Joint::Hip {
            v.iter().map(|x| -x).collect()
        } else {
            v.to_vec()
        })
    });
    let analysis = gait::analyze(&hips, &AnalysisOptions::default()).unwrap();
    let hip_warnings = codes(&analysis)
        .iter()
        .filter(|c| *c == "hip_sign_suspect")
        .count();
    assert_eq!(hip_warnings, 2, "{:?}", analysis.warnings);
    let knees = mapped(&recording, |c, v| {
        Some(if c.joint == Joint::Knee {
            v.iter().map(|x| -x).collect()
        } else {
            v.to_vec()
        })
    });
    let analysis = gait::analyze(&knees, &AnalysisOptions::default()).unwrap();
    assert!(
        codes(&analysis).contains(&"knee_sign_suspect".to_string()),
        "{:?}",
        analysis.warnings
    );
}

/// The right heel strikes of `vicon_nexus_flat_events.c3d` (its `EVENT` group, from
/// `toe_off.json`), and the cadence of its complete cycles.
fn file_strikes() -> (Vec<f64>, f64) {
    let text = std::fs::read_to_string(corpus("toe_off.json")).unwrap();
    let toe_off: Value = serde_json::from_str(&text).unwrap();
    let file = toe_off["files"]
        .as_array()
        .unwrap()
        .iter()
        .find(|f| f["file"] == "c3d/vicon_nexus_flat_events.c3d")
        .unwrap();
    let cycles = file["sides"]["right"]["cycles"].as_array().unwrap();
    let mut strikes: Vec<f64> = cycles
        .iter()
        .map(|c| c["start_s"].as_f64().unwrap())
        .collect();
    strikes.push(cycles.last().unwrap()["end_s"].as_f64().unwrap());
    let mean = (strikes[strikes.len() - 1] - strikes[0]) / (strikes.len() - 1) as f64;
    (strikes, 120.0 / mean)
}

fn right_only(times: &[f64]) -> AnalysisOptions {
    AnalysisOptions {
        heel_strikes: times
            .iter()
            .map(|&time_s| HeelStrike {
                side: Some(Side::Right),
                time_s,
            })
            .collect(),
    }
}

fn analyse_right(times: &[f64]) -> GaitAnalysis {
    let recording = import("c3d/vicon_nexus_flat_events.c3d");
    let right = mapped(&recording, |c, v| {
        (c.side == Side::Right).then(|| v.to_vec())
    });
    gait::analyze(&right, &right_only(times)).unwrap()
}

fn inconsistent(analysis: &GaitAnalysis) -> Vec<&str> {
    analysis
        .warnings
        .iter()
        .filter(|w| w.code == WarningCode::EventInconsistent)
        .map(|w| w.message.as_str())
        .collect()
}

#[test]
fn the_files_own_strikes_pass_unchanged() {
    let (strikes, cadence) = file_strikes();
    let analysis = analyse_right(&strikes);
    assert!(inconsistent(&analysis).is_empty());
    assert_eq!(analysis.heel_strikes(Side::Right), strikes.as_slice());
    assert!((analysis.cadence_steps_per_min - cadence).abs() < 1e-9);
}

#[test]
fn a_missing_heel_strike_is_read_off_the_knee() {
    let (strikes, cadence) = file_strikes();
    let mut cut = strikes.clone();
    let missing = cut.remove(1);
    let analysis = analyse_right(&cut);
    let messages = inconsistent(&analysis);
    assert_eq!(messages.len(), 1, "{messages:?}");
    assert!(
        messages[0].contains("holds two swings of the knee"),
        "{}",
        messages[0]
    );
    let cycles = &analysis.cycles.right;
    assert_eq!(cycles.len(), 3, "{cycles:?}");
    assert_eq!(cycles[0].flags, [CycleFlag::EndFromKnee]);
    assert_eq!(cycles[1].flags, [CycleFlag::StartFromKnee]);
    let found = cycles[0].end_s;
    assert!((found - missing).abs() < 0.03, "{found} for {missing}");
    let error = (analysis.cadence_steps_per_min - cadence).abs() / cadence;
    assert!(
        error < 0.005,
        "{} against {cadence}",
        analysis.cadence_steps_per_min
    );
}

#[test]
fn a_late_heel_strike_is_moved_back_and_a_doubled_one_left_out() {
    let (strikes, cadence) = file_strikes();
    // Inside the trial (cycles 13 % long and short, the cadence unchanged), as in issue 17:
    // moved back to the knee's.
    let mut late = strikes.clone();
    late[2] += 0.13;
    let analysis = analyse_right(&late);
    let messages = inconsistent(&analysis);
    assert_eq!(messages.len(), 1, "{messages:?}");
    assert!(
        messages[0].contains(&format!("the heel strike at {:.3} s", late[2])),
        "{}",
        messages[0]
    );
    // Within 5 % of a stride of the file's strike: the knee's accuracy (its strikes lie
    // within 1.6 % of a cycle of the plates' on average) and the median offset allowed.
    let moved = analysis.heel_strikes(Side::Right)[2];
    assert!(
        (moved - strikes[2]).abs() < 0.05,
        "{moved} for {}",
        strikes[2]
    );
    for (cycle, truth) in analysis.cycles.right.iter().zip(strikes.windows(2)) {
        let want = truth[1] - truth[0];
        assert!(
            (cycle.duration_s - want).abs() < 0.05 * want,
            "{cycle:?} for {want}"
        );
    }
    assert_eq!(analysis.cycles.right[1].flags, [CycleFlag::EndMoved]);
    // The first strike late (before the knee's first, so nothing to check it against): its
    // cycle, 14 % short, is named.
    let mut late = strikes.clone();
    late[0] += 0.13;
    let analysis = analyse_right(&late);
    let irregular: Vec<&str> = analysis
        .warnings
        .iter()
        .filter(|w| w.code == WarningCode::IrregularCycles)
        .map(|w| w.message.as_str())
        .collect();
    assert_eq!(irregular.len(), 1, "{:?}", analysis.warnings);
    assert!(
        irregular[0].starts_with(&format!("right side: the cycle from {:.3} to", late[0])),
        "{}",
        irregular[0]
    );

    let mut doubled = strikes.clone();
    let extra = 0.5 * (strikes[1] + strikes[2]);
    doubled.insert(2, extra);
    let analysis = analyse_right(&doubled);
    let messages = inconsistent(&analysis);
    assert_eq!(messages.len(), 1, "{messages:?}");
    assert!(
        messages[0].contains(&format!("at {extra:.3} s")) && messages[0].contains("left out"),
        "{}",
        messages[0]
    );
    assert_eq!(analysis.heel_strikes(Side::Right), strikes.as_slice());
    assert!((analysis.cadence_steps_per_min - cadence).abs() < 1e-9);
}
