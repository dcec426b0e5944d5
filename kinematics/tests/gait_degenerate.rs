//! What is not a gait cycle is refused: a standing trial, heel strikes closer than any cycle,
//! and recordings built in code with channels that do not fit their times.

use std::collections::BTreeMap;
use std::f64::consts::TAU;

use kinematics::gait::{
    self, AnalysisError, AnalysisOptions, Channel, HeelStrike, ImportError, Joint, Recording,
    StillSide, WarningCode,
};
use kinematics::mechanism::Side;

const RATE_HZ: f64 = 100.0;
const STRIDE_S: f64 = 1.1;

/// A leg's hip and knee cycling every stride with these ranges of motion (peak to peak),
/// shaped like walking from a heel strike at every multiple of the stride (the plausibility
/// stage refuses other shapes): the hip most flexed at heel strike and most extended at 50 %,
/// the knee straightest at heel strike with one swing flexion peaking at 70 % (a raised
/// cosine, so its range is exactly `knee_range`). The right leg is half a stride later.
fn leg(side: Side, hip_range: f64, knee_range: f64, samples: usize) -> (Vec<f64>, Vec<f64>) {
    let later = if side == Side::Right { 0.5 } else { 0.0 };
    let phase = |i: usize| (i as f64 / RATE_HZ / STRIDE_S - later).rem_euclid(1.0);
    let hip = (0..samples)
        .map(|i| 10.0 + 0.5 * hip_range * (TAU * phase(i)).cos())
        .collect();
    let swing = |p: f64| {
        // 0 outside 40..100 %, 1 at 70 %.
        if p < 0.4 {
            0.0
        } else {
            0.5 - 0.5 * (TAU * (p - 0.4) / 0.6).cos()
        }
    };
    let knee = (0..samples)
        .map(|i| 5.0 + knee_range * swing(phase(i)))
        .collect();
    (hip, knee)
}

fn recording(sides: &[(Side, f64, f64)]) -> Recording {
    let samples = 1200;
    let times = (0..samples).map(|i| i as f64 / RATE_HZ).collect();
    let mut channels = BTreeMap::new();
    for &(side, hip_range, knee_range) in sides {
        let (hip, knee) = leg(side, hip_range, knee_range, samples);
        channels.insert(Channel::new(Joint::Hip, side), hip);
        channels.insert(Channel::new(Joint::Knee, side), knee);
    }
    Recording::new(times, channels).unwrap()
}

fn every_stride(side: Option<Side>) -> AnalysisOptions {
    AnalysisOptions {
        heel_strikes: (1..10)
            .map(|k| HeelStrike {
                side,
                time_s: k as f64 * STRIDE_S,
            })
            .collect(),
    }
}

#[test]
fn a_standing_trial_is_refused_as_not_walking_whatever_the_heel_strikes() {
    // Half a degree at the knee, 0.4 at the hip, with a rhythm the detector could lock onto.
    let standing = recording(&[(Side::Left, 0.4, 0.5)]);
    for options in [AnalysisOptions::default(), every_stride(None)] {
        let err = gait::analyze(&standing, &options).unwrap_err();
        let AnalysisError::NotWalking { sides, .. } = &err else {
            panic!("{err:?}");
        };
        let [
            StillSide {
                side,
                hip_range_deg: Some(hip),
                knee_range_deg: Some(knee),
                ..
            },
        ] = sides.as_slice()
        else {
            panic!("{sides:?}");
        };
        assert_eq!(*side, Side::Left);
        // The ranges found are the signal's peak to peak (sampled, so a hair under).
        assert!(
            (hip - 0.4).abs() < 0.01 && (knee - 0.5).abs() < 0.01,
            "{sides:?}"
        );
        assert_eq!(
            err.to_string(),
            "not walking: left side: hip flexion 0.4, knee flexion 0.5 degrees over the \
             recording; a walking leg moves its hip at least 10 or its knee at least 10 degrees \
             (even a stiff-knee gait keeps 15 to 20 degrees at the knee): this looks like a \
             standing or calibration trial"
        );
    }
}

#[test]
fn pathological_but_walking_legs_are_analysed() {
    // Stiff knee (15 degrees) with a small hip; a fused knee with a working hip; a stiff hip
    // with a working knee.
    for (hip, knee) in [(12.0, 15.0), (35.0, 2.0), (3.0, 40.0)] {
        let walking = recording(&[(Side::Left, hip, knee)]);
        let analysis = gait::analyze(&walking, &every_stride(None))
            .unwrap_or_else(|e| panic!("hip {hip}, knee {knee}: {e}"));
        assert_eq!(analysis.cycle_duration_s.count, 8);
    }
}

#[test]
fn a_still_side_beside_a_walking_one_is_left_out_with_its_ranges() {
    let both = recording(&[(Side::Left, 40.0, 60.0), (Side::Right, 0.3, 0.2)]);
    let mut options = every_stride(Some(Side::Left));
    options
        .heel_strikes
        .extend(every_stride(Some(Side::Right)).heel_strikes);
    let analysis = gait::analyze(&both, &options).unwrap();
    assert_eq!(analysis.sides(), vec![Side::Left]);
    let warning = analysis
        .warnings
        .iter()
        .find(|w| w.code == WarningCode::SideNotAnalysed)
        .unwrap();
    assert_eq!(
        warning.message,
        "right side: not walking (hip flexion 0.3, knee flexion 0.2 degrees over the \
         recording)"
    );
}

#[test]
fn a_recording_moving_only_between_its_cycles_is_refused_by_its_mean_cycle() {
    // The knee and hip stay still inside every given cycle; a jump between the two halves
    // gives the whole recording a range, the mean cycle none.
    let times: Vec<f64> = (0..1200).map(|i| i as f64 / RATE_HZ).collect();
    let step = |t: &f64| if *t < 6.0 { 0.0 } else { 30.0 };
    let mut channels = BTreeMap::new();
    channels.insert(
        Channel::new(Joint::Hip, Side::Left),
        times.iter().map(step).collect(),
    );
    channels.insert(
        Channel::new(Joint::Knee, Side::Left),
        times.iter().map(step).collect(),
    );
    let recording = Recording::new(times, channels).unwrap();
    let options = AnalysisOptions {
        heel_strikes: [1.0, 2.0, 3.0, 4.0]
            .map(|time_s| HeelStrike { side: None, time_s })
            .to_vec(),
    };
    let err = gait::analyze(&recording, &options).unwrap_err();
    let AnalysisError::NotWalking { sides, .. } = &err else {
        panic!("{err:?}");
    };
    assert_eq!(sides[0].measured_over.to_string(), "the mean cycle");
    assert_eq!(sides[0].knee_range_deg, Some(0.0));
}

#[test]
fn given_heel_strikes_closer_than_any_cycle_are_refused_by_their_place() {
    let walking = recording(&[(Side::Left, 40.0, 60.0)]);
    let options = AnalysisOptions {
        heel_strikes: [1.1, 2.2, 2.25, 3.3]
            .map(|time_s| HeelStrike { side: None, time_s })
            .to_vec(),
    };
    let err = gait::analyze(&walking, &options).unwrap_err();
    assert_eq!(
        err,
        AnalysisError::InvalidEvent {
            event: 3,
            time_s: 2.25,
            reason: "0.05 s after the left heel strike of event 2: no gait cycle is shorter \
                     than 0.1 s (a walking one lasts 0.4 to 4 s)"
                .into()
        }
    );
}

#[test]
fn recordings_built_in_code_must_fit_their_times() {
    let times: Vec<f64> = (0..100).map(|i| i as f64 / RATE_HZ).collect();
    let build = |hip: Vec<f64>, times: Vec<f64>| {
        let mut channels = BTreeMap::new();
        channels.insert(Channel::new(Joint::Hip, Side::Left), hip);
        channels.insert(Channel::new(Joint::Knee, Side::Left), vec![0.0; 100]);
        Recording::new(times, channels)
    };
    assert_eq!(
        build(vec![0.0; 99], times.clone()).unwrap_err(),
        ImportError::ChannelLengthMismatch {
            channel: kinematics::gait::Channel::recognise("hip_flexion_left").unwrap(),
            values: 99,
            samples: 100
        }
    );
    let mut nan = vec![0.0; 100];
    nan[7] = f64::NAN;
    let err = build(nan, times.clone()).unwrap_err();
    assert_eq!(
        err.to_string(),
        "channel hip_flexion_left, sample 7: \"NaN\" is not a finite number (NaN and infinity \
         are refused)"
    );
    let mut early = times.clone();
    early[0] = f64::NEG_INFINITY;
    assert!(matches!(
        build(vec![0.0; 100], early).unwrap_err(),
        ImportError::NotFinite { .. }
    ));
    let mut far = times;
    far[0] = -1e300;
    assert!(matches!(
        build(vec![0.0; 100], far).unwrap_err(),
        ImportError::TimeOutOfRange { .. }
    ));
}

#[test]
fn the_standing_fixture_is_refused_as_not_walking_on_both_sides() {
    // tests/fixtures/recordings/rejected/not_walking.csv (make_fixtures.py): 4 s of a sway of
    // plus or minus 0.5 degrees on every channel.
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../tests/fixtures/recordings/rejected/not_walking.csv");
    let bytes = std::fs::read(path).unwrap();
    let recording = gait::import(&bytes, &gait::ImportOptions::default()).unwrap();
    let err = gait::analyze(&recording, &AnalysisOptions::default()).unwrap_err();
    let AnalysisError::NotWalking { sides, .. } = &err else {
        panic!("{err:?}");
    };
    assert_eq!(
        sides.iter().map(|s| s.side).collect::<Vec<_>>(),
        [Side::Left, Side::Right]
    );
    // 0.5 sin(2 pi t / 7) for t = 0 to 3.99 s: from its peak, 0.5 at 1.75 s, to its value at
    // 3.99 s; each written to 3 decimals.
    let want = 0.5 - 0.5 * (TAU * 3.99 / 7.0).sin();
    for s in sides {
        for range in [s.hip_range_deg.unwrap(), s.knee_range_deg.unwrap()] {
            assert!((range - want).abs() <= 0.001, "{range} vs {want}");
        }
    }
    assert!(
        err.to_string()
            .starts_with("not walking: left side: hip flexion 0.7, knee flexion 0.7 degrees"),
        "{err}"
    );
}
