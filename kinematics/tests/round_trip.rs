//! Results and errors read back as they were written: what the service stores and the CLI
//! prints (serde JSON) deserialises to an equal value, errors carry one `code` tag and their
//! machine-readable fields, and a request with a misspelt field is refused.

use std::path::Path;

use kinematics::fit::{
    self, BodyMeasurements, DeviceProfile, FitError, FitOptions, FitRequest, FitResult, LegTarget,
    SideChoice,
};
use kinematics::gait::{
    self, AnalysisError, AnalysisOptions, Channel, GaitAnalysis, ImportError, ImportOptions,
};
use kinematics::mechanism::{Dimension, Geometry, GeometryError, Side, Sweep, SweepError};
use serde::Serialize;
use serde::de::DeserializeOwned;
use serde_json::{Value, json};

/// Serialises, reads back, and checks the value and its JSON are unchanged.
fn round_trip<T: Serialize + DeserializeOwned + PartialEq + std::fmt::Debug>(value: &T) -> Value {
    let text = serde_json::to_string(value).unwrap();
    let back: T = serde_json::from_str(&text).unwrap();
    assert_eq!(&back, value);
    assert_eq!(serde_json::to_string(&back).unwrap(), text);
    serde_json::from_str(&text).unwrap()
}

fn winter_bytes() -> Vec<u8> {
    std::fs::read(
        Path::new(env!("CARGO_MANIFEST_DIR"))
            .join("../tests/fixtures/recordings/winter2009/sagittal_angles.csv"),
    )
    .unwrap()
}

fn winter_options() -> ImportOptions {
    ImportOptions {
        file_name: Some("sagittal_angles.csv".into()),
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
    }
}

fn winter_analysis() -> GaitAnalysis {
    let recording = gait::import(&winter_bytes(), &winter_options()).unwrap();
    gait::analyze(&recording, &AnalysisOptions::default()).unwrap()
}

fn winter_request() -> FitRequest {
    let targets = fit::targets_from_analysis(&winter_analysis(), SideChoice::Auto).unwrap();
    FitRequest {
        legs: targets.legs,
        cadence_steps_per_min: targets.cadence_steps_per_min,
        body: BodyMeasurements {
            thigh_mm: Some(314.0),
            shank_mm: Some(417.0),
            ..BodyMeasurements::default()
        },
        profile: DeviceProfile::default(),
        options: FitOptions::default(),
    }
}

#[test]
fn winters_analysis_reads_back_equal() {
    let analysis = winter_analysis();
    let json = round_trip(&analysis);
    // Channels are keys by their canonical name; curves are 101 numbers.
    assert_eq!(
        json["mean_cycle"]["knee_flexion_right"]
            .as_array()
            .unwrap()
            .len(),
        101
    );
    assert!(json["warnings"].as_array().is_some());
}

#[test]
fn a_curve_of_the_wrong_length_is_refused_when_read_back() {
    let mut json = serde_json::to_value(winter_analysis()).unwrap();
    json["mean_cycle"]["knee_flexion_right"]
        .as_array_mut()
        .unwrap()
        .pop();
    let err = serde_json::from_value::<GaitAnalysis>(json).unwrap_err();
    assert!(err.to_string().contains("101"), "{err}");
}

#[test]
fn winters_fit_of_one_leg_and_of_two_reads_back_equal() {
    let request = winter_request();
    round_trip(&request);
    let one = fit::fit(&request).unwrap();
    let json = round_trip(&one);
    assert_eq!(json["legs"].as_array().unwrap().len(), 1);
    // Settings are keyed by dimension name, the termination is our own code.
    assert!(json["legs"][0]["setting"]["FG"].is_number());
    assert!(json["optimizer"]["local_termination"].is_string());

    // Both legs: Winter's right cycle for the left leg too, half a cycle later.
    let mut both = request.clone();
    let mut left: LegTarget = both.legs[0].clone();
    left.side = Side::Left;
    both.legs[0].heel_strike_offset_cycles = 0.0;
    left.heel_strike_offset_cycles = 0.5;
    both.legs.push(left);
    let two: FitResult = fit::fit(&both).unwrap();
    let json = round_trip(&two);
    let sides: Vec<&str> = json["legs"]
        .as_array()
        .unwrap()
        .iter()
        .map(|l| l["side"].as_str().unwrap())
        .collect();
    assert_eq!(sides, ["right", "left"]);
}

#[test]
fn a_sweep_reads_back_equal() {
    let sweep: Sweep = Geometry::reference().sweep(Side::Left, 36, -2.0).unwrap();
    let json = round_trip(&sweep);
    assert_eq!(json["samples"].as_array().unwrap().len(), 36);
    round_trip(&Geometry::reference());
}

/// The tag and fields of an error's JSON, after checking it reads back equal.
fn shape<T: Serialize + DeserializeOwned + PartialEq + std::fmt::Debug>(error: &T) -> Value {
    let json = round_trip(error);
    assert!(json["code"].is_string(), "{json}");
    json
}

#[test]
fn every_kind_of_error_has_one_code_and_its_fields() {
    // Import: line, column and column name.
    let path = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../tests/fixtures/recordings/rejected/non_numeric.csv");
    let import =
        gait::import(&std::fs::read(path).unwrap(), &ImportOptions::default()).unwrap_err();
    assert!(
        matches!(import, ImportError::NotANumber { .. }),
        "{import:?}"
    );
    let json = shape(&import);
    assert_eq!(
        (&json["code"], &json["line"], &json["column"]),
        (&json!("not_a_number"), &json!(13), &json!(3))
    );

    // Who stated a rate, and which channel: enums, not sentences.
    let mut text = b"Sample rate: 5000000 Hz\n".to_vec();
    text.extend(winter_bytes());
    let rate = gait::import(&text, &winter_options()).unwrap_err();
    let json = shape(&rate);
    assert_eq!(
        (&json["code"], &json["stated_by"]),
        (
            &json!("sample_rate_out_of_range"),
            &json!({"kind": "file_header"})
        )
    );

    // Analysis.
    let analysis = AnalysisError::NoCompleteCycle {
        reason: "one heel strike".into(),
    };
    assert_eq!(shape(&analysis)["code"], "no_complete_cycle");

    // Geometry: the dimension by name.
    let geometry = Geometry::reference()
        .with(Dimension::FG, f64::MAX)
        .unwrap_err();
    let json = shape(&geometry);
    assert_eq!(
        (&json["code"], &json["dimension"]),
        (&json!("too_large"), &json!("FG"))
    );
    let unknown: GeometryError = "XY".parse::<Dimension>().unwrap_err();
    assert_eq!(shape(&unknown)["name"], "XY");

    // Sweep and assembly: the failing dyads and their crank ranges.
    let short = Geometry::reference()
        .sweep(Side::Left, 1, -2.0)
        .unwrap_err();
    assert_eq!(
        shape(&short),
        json!({"code": "too_few_samples", "samples": 1})
    );
    let jammed = Geometry::reference()
        .with(Dimension::EC, 30.0)
        .unwrap()
        .sweep(Side::Right, 360, -2.0)
        .unwrap_err();
    let SweepError::Assembly(_) = &jammed else {
        panic!("{jammed:?}")
    };
    let json = shape(&jammed);
    assert_eq!(
        (&json["code"], &json["side"]),
        (&json!("assembly"), &json!("right"))
    );
    assert!(json["failures"][0]["dyad"].is_string(), "{json}");
    assert!(json["failures"][0]["ranges"][0]["from_deg"].is_number());

    // Fit: a measurement, a profile entry with its dimension, no feasible setting with what
    // the closest setting reaches.
    let mut request = winter_request();
    request.body.height_m = Some(172.0);
    let json = shape(&fit::fit(&request).unwrap_err());
    assert_eq!(
        (&json["code"], &json["field"]),
        (&json!("measurement"), &json!("height_m"))
    );

    let mut request = winter_request();
    request.profile.adjustable[1].step_mm = 0.0;
    let json = shape(&fit::fit(&request).unwrap_err());
    assert_eq!(
        (&json["code"], &json["field"], &json["dimension"]),
        (
            &json!("profile"),
            &json!("profile.adjustable[1]"),
            &json!("HI")
        )
    );

    let mut request = winter_request();
    request.options.min_transmission_deg = 89.0;
    let err = fit::fit(&request).unwrap_err();
    let FitError::NoFeasibleSetting { .. } = &err else {
        panic!("{err:?}")
    };
    let json = shape(&err);
    assert_eq!(json["code"], "no_feasible_setting");
    assert_eq!(json["field"], "min_transmission_deg");
    assert_eq!(json["closest"]["kind"], "short_of_limits");
    assert!(json["closest"]["tightest_dyad"].is_string());
    assert!(json["closest"]["transmission_deg"].as_f64().unwrap() < 89.0);
}

#[test]
fn a_misspelt_field_is_refused_not_ignored() {
    let mut json = serde_json::to_value(winter_request()).unwrap();
    json["options"]
        .as_object_mut()
        .unwrap()
        .insert("min_transmision_deg".into(), json!(45.0));
    let err = serde_json::from_value::<FitRequest>(json.clone()).unwrap_err();
    assert!(err.to_string().contains("min_transmision_deg"), "{err}");

    for (path, typo) in [
        ("", "cadence"),
        ("body", "thigh"),
        ("options/weights", "ankle"),
        ("profile", "adjustible"),
        ("legs/0", "offset"),
    ] {
        let mut json = serde_json::to_value(winter_request()).unwrap();
        let place = if path.is_empty() {
            &mut json
        } else {
            json.pointer_mut(&format!("/{path}")).unwrap()
        };
        place.as_object_mut().unwrap().insert(typo.into(), json!(1));
        let err = serde_json::from_value::<FitRequest>(json).unwrap_err();
        assert!(
            err.to_string().contains("unknown field"),
            "{path}.{typo}: {err}"
        );
    }
    let geometry = serde_json::from_value::<Geometry>(json!({"FG": 100, "GF": 1})).unwrap_err();
    assert!(geometry.to_string().contains("unknown field"), "{geometry}");
}

/// Every fixture recording the defaults can analyse reads back equal: no figure of an analysis
/// is a NaN that JSON would write as `null` and refuse to read back.
#[test]
fn every_analysable_fixture_reads_back_equal() {
    fn files(dir: &Path, out: &mut Vec<std::path::PathBuf>) {
        for entry in std::fs::read_dir(dir).unwrap() {
            let path = entry.unwrap().path();
            if path.is_dir() {
                files(&path, out);
            } else if matches!(
                path.extension().and_then(|e| e.to_str()),
                Some("csv" | "mot" | "sto" | "c3d" | "txt")
            ) {
                out.push(path);
            }
        }
    }
    let mut all = Vec::new();
    files(
        &Path::new(env!("CARGO_MANIFEST_DIR")).join("../tests/fixtures/recordings"),
        &mut all,
    );
    let mut analysed = 0;
    for path in &all {
        let options = ImportOptions {
            file_name: path.file_name().map(|n| n.to_string_lossy().into_owned()),
            ..ImportOptions::default()
        };
        let Ok(recording) = gait::import(&std::fs::read(path).unwrap(), &options) else {
            continue;
        };
        let Ok(analysis) = gait::analyze(&recording, &AnalysisOptions::default()) else {
            continue;
        };
        let text = serde_json::to_string(&analysis).unwrap();
        let back: GaitAnalysis =
            serde_json::from_str(&text).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
        assert_eq!(back, analysis, "{}", path.display());
        analysed += 1;
    }
    // Most of the corpus is analysable with the defaults (the rest is refused on purpose).
    assert!(analysed >= 10, "{analysed} of {}", all.len());
}
