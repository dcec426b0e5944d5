//! `exofit simulate`, run as a user would.

use crate::support::{exofit, refused, succeeded};

#[test]
fn json_output_has_one_sample_per_crank_angle_with_every_field() {
    let out = exofit(&["simulate", "--samples", "6"]);
    succeeded(&out);
    let json: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(json["geometry"]["FG"], 90.0);
    let samples = json["samples"].as_array().unwrap();
    assert_eq!(samples.len(), 6);
    for key in [
        "crank_deg",
        "hip_flexion_deg",
        "knee_flexion_deg",
        "hip_rate_deg_s",
        "knee_rate_deg_s",
        "hip_accel_deg_s2",
        "knee_accel_deg_s2",
        "min_transmission_deg",
        "min_margin_mm",
    ] {
        assert!(samples[0][key].is_number(), "{key} missing");
    }
    for joint in ["B", "C", "D", "G", "H", "I", "M"] {
        assert_eq!(samples[0]["joints"][joint].as_array().unwrap().len(), 2);
    }
    // Sample 1 of 6 is crank 60: MECHANISM.md's table row.
    let s = &samples[1];
    assert_eq!(s["crank_deg"].as_f64().unwrap().round(), 60.0);
    assert!((s["hip_flexion_deg"].as_f64().unwrap() - 9.076).abs() < 1e-3);
    assert!((s["knee_flexion_deg"].as_f64().unwrap() - 36.969).abs() < 1e-3);
    assert!((s["hip_rate_deg_s"].as_f64().unwrap() - 18.64).abs() < 5e-3);
    assert!((s["joints"]["M"][0].as_f64().unwrap() - 134.853).abs() < 1e-3);
}

#[test]
fn set_overrides_a_dimension_and_crank_speed_scales_rates() {
    let base = exofit(&["simulate", "--samples", "4", "--crank-speed", "-4"]);
    let json: serde_json::Value = serde_json::from_slice(&base.stdout).unwrap();
    // Twice the reference speed: twice the table's 11.33 deg/s at crank 0.
    let rate = json["samples"][0]["hip_rate_deg_s"].as_f64().unwrap();
    assert!((rate - 22.66).abs() < 0.01, "{rate}");

    let out = exofit(&[
        "simulate",
        "--samples",
        "4",
        "--set",
        "FG=100",
        "--set",
        "hi=160",
    ]);
    succeeded(&out);
    let json: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(json["geometry"]["FG"], 100.0);
    assert_eq!(json["geometry"]["HI"], 160.0);
}

#[test]
fn csv_output_has_a_header_and_a_row_per_sample() {
    let out = exofit(&["simulate", "--samples", "12", "--format", "csv"]);
    assert!(out.status.success());
    let text = String::from_utf8(out.stdout).unwrap();
    let lines: Vec<&str> = text.lines().collect();
    assert_eq!(lines.len(), 13);
    assert!(lines[0].starts_with("crank_deg,hip_flexion_deg,knee_flexion_deg,"));
    let first: Vec<f64> = lines[1].split(',').map(|v| v.parse().unwrap()).collect();
    assert_eq!(first.len(), lines[0].split(',').count());
    assert!((first[1] - 17.447).abs() < 1e-3);
}

#[test]
fn a_geometry_that_cannot_assemble_exits_2_naming_dyad_and_ranges() {
    let out = exofit(&["simulate", "--set", "DG=225"]);
    let stderr = refused(&out);
    assert_eq!(stderr.lines().count(), 1, "{stderr}");
    assert!(stderr.contains("dyad G"), "{stderr}");
    assert!(stderr.contains("deg"), "{stderr}");
    assert!(out.stdout.is_empty());
}

#[test]
fn bad_settings_exit_2_with_the_dimension_named() {
    for (arg, needle) in [
        ("AB=-5", "AB"),
        ("HM=abc", "HM"),
        ("XY=3", "unknown dimension"),
        ("FG", "NAME=VALUE"),
        ("HM=1e300", "HM"),
    ] {
        let out = exofit(&["simulate", "--set", arg]);
        assert_eq!(out.status.code(), Some(2), "{arg}");
        let stderr = String::from_utf8_lossy(&out.stderr);
        assert!(stderr.contains(needle), "{arg}: {stderr}");
    }
}

#[test]
fn samples_are_capped_at_a_hundredth_of_a_degree() {
    let out = exofit(&["simulate", "--samples", "36000", "--format", "csv"]);
    assert!(out.status.success());
    assert_eq!(
        String::from_utf8(out.stdout).unwrap().lines().count(),
        36001
    );
    for samples in ["36001", "1000000"] {
        let out = exofit(&["simulate", "--samples", samples]);
        let stderr = refused(&out);
        assert!(
            stderr.contains("--samples") && stderr.contains("36000"),
            "{stderr}"
        );
        assert!(out.stdout.is_empty());
    }
}

#[test]
fn crank_speeds_beyond_any_gait_are_refused_not_turned_into_nan() {
    for speed in ["1e200", "nan", "inf", "-2000"] {
        let out = exofit(&["simulate", "--crank-speed", speed]);
        assert_eq!(out.status.code(), Some(2), "{speed}");
        let stderr = String::from_utf8_lossy(&out.stderr);
        assert!(stderr.contains("crank speed"), "{speed}: {stderr}");
    }
}

#[test]
fn a_reader_that_stops_early_is_not_an_input_error() {
    use std::io::Read;
    use std::process::{Command, Stdio};
    let mut child = Command::new(env!("CARGO_BIN_EXE_exofit"))
        .args(["simulate", "--samples", "36000"])
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    let mut first = [0u8; 64];
    child.stdout.take().unwrap().read_exact(&mut first).unwrap();
    // The pipe's read end is dropped here, like `exofit simulate | head -c 64`.
    let out = child.wait_with_output().unwrap();
    assert_eq!(out.status.code(), Some(0));
    assert!(
        out.stderr.is_empty(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
}

#[test]
fn json_output_is_the_library_sweep_read_back_equal() {
    use kinematics::mechanism::{Dimension, Geometry, Side, Sweep};
    let out = exofit(&[
        "simulate",
        "--samples",
        "12",
        "--side",
        "right",
        "--set",
        "FG=100",
    ]);
    assert!(out.status.success());
    let printed: Sweep = serde_json::from_slice(&out.stdout).unwrap();
    let library = Geometry::reference()
        .with(Dimension::FG, 100.0)
        .unwrap()
        .sweep(Side::Right, 12, -2.0)
        .unwrap();
    assert_eq!(printed, library);
}
