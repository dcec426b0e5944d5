//! Issue 17, items 4 to 6: layouts of other tools that were refused for a reason the user
//! cannot fix, each on a file derived from a real one (`tests/fixtures/recordings/import/`,
//! how in `make_import_layouts.py`, provenance in its README):
//! - a channel the analysis does not need (an ankle) that cannot be read is left out with a
//!   warning naming it, with or without a mapping of the hip and knee;
//! - angles written from 0 to 360 degrees (jumps of about 360 degrees) are unwrapped, with a
//!   warning naming the channel and the line (a curve that never jumps is never shifted: see
//!   `c3d_real_files`' markers mapped as angles, still refused);
//! - a column of text (`True`/`False`) is ignored and named, unless it is mapped;
//! - a time column named by a path (`Study.t`, `/time`) is the time;
//! - an OpenSim marker file (TRC) is refused as one, naming its markers.

use std::path::PathBuf;

use kinematics::gait::{
    self, Channel, Format, ImportError, ImportOptions, Joint, Recording, TimeSource, WarningCode,
};
use kinematics::mechanism::Side;

fn fixture(folder: &str, name: &str) -> Vec<u8> {
    let path = PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("../tests/fixtures/recordings")
        .join(folder)
        .join(name);
    std::fs::read(&path).unwrap_or_else(|e| panic!("{}: {e}", path.display()))
}

fn import(bytes: &[u8], options: ImportOptions) -> Result<Recording, ImportError> {
    gait::import(bytes, &options)
}

fn warnings(recording: &Recording, code: WarningCode) -> Vec<String> {
    recording
        .warnings()
        .iter()
        .filter(|w| w.code == code)
        .map(|w| w.message.clone())
        .collect()
}

fn channel(joint: Joint, side: Side) -> Channel {
    Channel::new(joint, side)
}

const ANKLE_WRAPPED: &str = "running_ankle_r_wrapped_past_180.mot";

#[test]
fn an_ankle_wrapped_past_180_degrees_is_left_out_not_the_file() {
    let bytes = fixture("import", ANKLE_WRAPPED);
    let hip_knee_mapped = vec![
        (
            "hip_flexion_r".to_string(),
            channel(Joint::Hip, Side::Right),
        ),
        (
            "knee_angle_r".to_string(),
            channel(Joint::Knee, Side::Right),
        ),
    ];
    for mapping in [Vec::new(), hip_knee_mapped] {
        let recording = import(
            &bytes,
            ImportOptions {
                mapping: mapping.clone(),
                ..ImportOptions::default()
            },
        )
        .unwrap_or_else(|e| panic!("mapping {mapping:?}: {e}"));
        let channels = recording.channels();
        assert!(!channels.contains_key(&channel(Joint::Ankle, Side::Right)));
        for (joint, side) in [
            (Joint::Hip, Side::Right),
            (Joint::Knee, Side::Right),
            (Joint::Hip, Side::Left),
            (Joint::Knee, Side::Left),
            (Joint::Ankle, Side::Left),
        ] {
            assert!(
                channels.contains_key(&channel(joint, side)),
                "{joint:?} {side}"
            );
        }
        let left_out = warnings(&recording, WarningCode::ChannelLeftOut);
        assert_eq!(left_out.len(), 1, "{left_out:?}");
        assert!(
            left_out[0].contains("ankle_angle_r")
                && left_out[0].contains("ankle_dorsiflexion_right")
                && left_out[0].contains("180"),
            "{}",
            left_out[0]
        );
        // Its values are not silently used anywhere: the source list has no such column.
        assert!(
            recording
                .sources()
                .iter()
                .all(|s| s.column != "ankle_angle_r")
        );
    }
}

#[test]
fn a_mapped_ankle_that_cannot_be_read_is_still_refused() {
    // The caller asked for that column by name: a refusal naming it, not a silent omission.
    let err = import(
        &fixture("import", ANKLE_WRAPPED),
        ImportOptions {
            mapping: vec![(
                "ankle_angle_r".to_string(),
                channel(Joint::Ankle, Side::Right),
            )],
            ..ImportOptions::default()
        },
    )
    .unwrap_err();
    assert!(
        matches!(&err, ImportError::AngleOutOfRange { channel: c, .. } if c.joint == Joint::Ankle),
        "{err:?}"
    );
    assert!(err.to_string().contains("ankle_angle_r"), "{err}");
}

#[test]
fn angles_written_from_0_to_360_degrees_are_unwrapped_with_a_warning() {
    let original = import(
        &fixture("real/opensim", "gait2354_subject01_walk1_ik.mot"),
        ImportOptions::default(),
    )
    .unwrap();
    let text = fixture("import", "gait2354_walk1_angles_0_to_360.mot");
    let wrapped = import(&text, ImportOptions::default()).unwrap();
    assert_eq!(wrapped.channels().len(), 6);
    for (c, values) in original.channels() {
        let got = &wrapped.channels()[c];
        for (i, (g, w)) in got.iter().zip(values).enumerate() {
            assert!((g - w).abs() < 1e-6, "{c} sample {i}: {g} vs {w}");
        }
    }
    // The first line where the right hip jumps by about 360 degrees, found in the text.
    let text = String::from_utf8(text).unwrap();
    let lines: Vec<&str> = text.lines().collect();
    let names = lines.iter().position(|l| l.starts_with("time")).unwrap();
    let column = lines[names]
        .split('\t')
        .position(|n| n == "hip_flexion_r")
        .unwrap();
    let value = |l: &str| -> f64 { l.split('\t').nth(column).unwrap().trim().parse().unwrap() };
    let jump = (names + 2..lines.len())
        .find(|&k| (value(lines[k]) - value(lines[k - 1])).abs() > 180.0)
        .expect("the hip crosses 0 degrees");
    let unwrapped = warnings(&wrapped, WarningCode::AngleUnwrapped);
    let hip = unwrapped
        .iter()
        .find(|m| m.contains("hip_flexion_r"))
        .unwrap_or_else(|| panic!("{unwrapped:?}"));
    assert!(
        hip.contains(&format!("line {}", jump + 1)),
        "{hip} (line {})",
        jump + 1
    );
    for column in ["hip_flexion_l", "ankle_angle_r", "ankle_angle_l"] {
        assert!(
            unwrapped.iter().any(|m| m.contains(column)),
            "{column}: {unwrapped:?}"
        );
    }
    // The knees, written as they were, are not touched.
    assert!(
        unwrapped.iter().all(|m| !m.contains("knee")),
        "{unwrapped:?}"
    );
    // Nothing was left out or refused: every channel is usable once unwrapped.
    assert!(warnings(&wrapped, WarningCode::ChannelLeftOut).is_empty());
}

const RESULTS: &str = "gait2354_walk1_results_text_column.csv";

#[test]
fn a_true_false_column_is_ignored_and_named_and_a_dotted_time_is_the_time() {
    let recording = import(&fixture("import", RESULTS), ImportOptions::default()).unwrap();
    assert_eq!(
        recording.time_source(),
        &TimeSource::Column {
            name: "Study.t".into(),
            milliseconds: false
        }
    );
    assert!((recording.sample_rate_hz() - 60.0).abs() < 0.01);
    assert_eq!(recording.channels().len(), 6);
    let original = import(
        &fixture("real/opensim", "gait2354_subject01_walk1_ik.mot"),
        ImportOptions::default(),
    )
    .unwrap();
    assert_eq!(recording.times_s(), original.times_s());
    for (c, values) in original.channels() {
        let got = &recording.channels()[c];
        assert!(
            got.iter().zip(values).all(|(g, w)| (g - w).abs() < 1e-6),
            "{c}"
        );
    }
    let text = warnings(&recording, WarningCode::NonNumericColumns);
    assert_eq!(text.len(), 1, "{:?}", recording.warnings());
    assert!(
        text[0].contains("in_contact_r") && text[0].contains("False"),
        "{}",
        text[0]
    );
    // Named once: not again among the columns merely unused.
    assert!(
        warnings(&recording, WarningCode::IgnoredColumns)
            .iter()
            .all(|m| !m.contains("in_contact_r"))
    );
}

#[test]
fn a_mapped_text_column_is_refused_naming_the_column_and_the_row() {
    let err = import(
        &fixture("import", RESULTS),
        ImportOptions {
            mapping: vec![(
                "in_contact_r".to_string(),
                channel(Joint::Ankle, Side::Right),
            )],
            ..ImportOptions::default()
        },
    )
    .unwrap_err();
    match &err {
        ImportError::NotANumber {
            line,
            column,
            column_name,
            text,
        } => {
            assert_eq!((*line, *column), (2, 5));
            assert_eq!(column_name, "in_contact_r");
            assert_eq!(text, "False");
        }
        other => panic!("{other:?}"),
    }
}

#[test]
fn time_columns_named_by_a_path_are_the_time() {
    let text = String::from_utf8(fixture("import", RESULTS)).unwrap();
    for name in [
        "/time",
        "something.time",
        "Results/Study.t",
        "study.time (s)",
    ] {
        let renamed = text.replacen("Study.t", name, 1);
        let recording = import(renamed.as_bytes(), ImportOptions::default())
            .unwrap_or_else(|e| panic!("{name}: {e}"));
        assert!(
            matches!(recording.time_source(), TimeSource::Column { name: n, .. } if n == name),
            "{name}: {:?}",
            recording.time_source()
        );
        assert!((recording.sample_rate_hz() - 60.0).abs() < 0.01, "{name}");
    }
    // A path whose last part is not time is not the time: the file then has no time column.
    let renamed = text.replacen("Study.t", "Study.tilt", 1);
    let err = import(renamed.as_bytes(), ImportOptions::default()).unwrap_err();
    assert!(matches!(err, ImportError::MissingSampleRate), "{err:?}");
}

#[test]
fn an_opensim_marker_file_is_refused_as_one_naming_its_markers() {
    let bytes = fixture("import", "gait2354_subject01_walk1_markers_first10.trc");
    for format in [Format::Auto, Format::Csv] {
        let err = import(
            &bytes,
            ImportOptions {
                format,
                file_name: Some("subject01_walk1.trc".into()),
                ..ImportOptions::default()
            },
        )
        .unwrap_err();
        let ImportError::MarkerFile { markers, .. } = &err else {
            panic!("{format:?}: {err:?}");
        };
        assert_eq!(markers.len(), 41, "{markers:?}");
        assert_eq!(&markers[..3], ["R.ASIS", "L.ASIS", "V.Sacral"]);
        let message = err.to_string();
        assert!(
            message.contains("marker")
                && message.contains("joint angles are needed")
                && message.contains("R.ASIS")
                && !message.contains("column 3"),
            "{message}"
        );
    }
}
