//! One fixture per rejection (tests/fixtures/recordings/rejected/, written by its
//! make_fixtures.py), each with the error it must get: the right kind, the right position,
//! and a message that names it.

mod gait_support;

use kinematics::gait::{
    self, AnalysisError, AnalysisOptions, ImportError, ImportOptions, Position,
};

fn import(name: &str) -> Result<gait::Recording, ImportError> {
    let bytes = gait_support::read_fixture(&format!("rejected/{name}"));
    let options = ImportOptions {
        file_name: Some(name.into()),
        ..ImportOptions::default()
    };
    gait::import(&bytes, &options)
}

fn rejected(name: &str) -> ImportError {
    match import(name) {
        Ok(_) => panic!("{name} was accepted"),
        Err(e) => e,
    }
}

fn cell(line: usize, column: usize) -> Position {
    Position::Cell { line, column }
}

#[test]
fn non_numeric_cell() {
    let err = rejected("non_numeric.csv");
    assert_eq!(
        err,
        ImportError::NotANumber {
            line: 13,
            column: 3,
            column_name: "L Knee (deg)".into(),
            text: "12.5x".into()
        }
    );
    assert_eq!(
        err.to_string(),
        r#"line 13, column 3 (L Knee (deg)): "12.5x" is not a number"#
    );
}

#[test]
fn nan_cell() {
    let err = rejected("nan.csv");
    assert_eq!(
        err,
        ImportError::NotFinite {
            at: cell(9, 5),
            text: "NaN".into()
        }
    );
    assert!(err.to_string().starts_with("line 9, column 5:"), "{err}");
}

#[test]
fn infinite_cell() {
    let err = rejected("infinite.csv");
    assert_eq!(
        err,
        ImportError::NotFinite {
            at: cell(22, 2),
            text: "inf".into()
        }
    );
}

#[test]
fn nan_sample_in_c3d_names_channel_and_sample() {
    let err = rejected("nan_in_c3d.c3d");
    assert_eq!(
        err,
        ImportError::NotFinite {
            at: Position::Sample {
                channel: "RKneeAngles".into(),
                sample: 17
            },
            text: "NaN".into()
        }
    );
    assert!(
        err.to_string()
            .starts_with("channel RKneeAngles, sample 17:"),
        "{err}"
    );
}

#[test]
fn time_not_strictly_increasing() {
    let err = rejected("time_not_increasing.csv");
    let ImportError::TimeNotIncreasing {
        at,
        previous_s,
        time_s,
    } = &err
    else {
        panic!("{err:?}");
    };
    assert_eq!(*at, cell(17, 1));
    assert_eq!(previous_s, time_s);
}

#[test]
fn missing_required_channels() {
    let err = rejected("missing_channels.csv");
    assert_eq!(
        err,
        ImportError::MissingChannels {
            missing: vec!["knee_flexion_left".into()],
            found: vec!["hip_flexion_left".into()],
            unrecognised_columns: vec!["L Hip Abduction (deg)".into(), "Force (N)".into()],
        }
    );
    assert!(err.to_string().contains("COLUMN=CHANNEL"), "{err}");
}

#[test]
fn no_complete_gait_cycle() {
    let recording = import("no_complete_cycle.csv").unwrap();
    let err = gait::analyze(&recording, &AnalysisOptions::default()).unwrap_err();
    let AnalysisError::NoCompleteCycle { reason } = &err else {
        panic!("{err:?}");
    };
    assert!(
        reason.contains("left side") && reason.contains("right side"),
        "{reason}"
    );
    assert!(
        err.to_string().starts_with("no complete gait cycle:"),
        "{err}"
    );
}

#[test]
fn more_than_two_million_samples() {
    let err = rejected("too_many_samples.c3d");
    assert_eq!(
        err,
        ImportError::TooManySamples {
            limit: 2_000_000,
            found: 2_000_001
        }
    );
}

#[test]
fn more_than_64_channels() {
    let err = rejected("too_many_channels.csv");
    assert_eq!(
        err,
        ImportError::TooManyChannels {
            limit: 64,
            found: 65,
            line: 1
        }
    );
}

#[test]
fn angle_beyond_180_degrees() {
    let err = rejected("angle_beyond_180.csv");
    assert_eq!(
        err,
        ImportError::AngleOutOfRange {
            at: cell(7, 4),
            channel: "hip_flexion_right".into(),
            value_deg: 181.0
        }
    );
}

#[test]
fn errors_serialise_with_a_code_and_their_position() {
    let json = serde_json::to_value(rejected("nan.csv")).unwrap();
    assert_eq!(json["code"], "not_finite");
    assert_eq!(json["at"]["line"], 9);
    assert_eq!(json["at"]["column"], 5);
}
