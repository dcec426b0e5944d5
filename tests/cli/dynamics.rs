//! `exofit dynamics`, run as a user would, against DYNAMICS.md's reference table (reference
//! design, -2 rad/s).

use serde_json::Value;

use crate::support::{exofit, refused, succeeded};

fn json_of(args: &[&str]) -> Value {
    let out = exofit(&[&["dynamics"], args].concat());
    succeeded(&out);
    serde_json::from_slice(&out.stdout).unwrap()
}

fn num(v: &Value) -> f64 {
    v.as_f64().unwrap_or_else(|| panic!("not a number: {v}"))
}

fn close(actual: &Value, expected: f64, tolerance: f64, what: &str) {
    let a = num(actual);
    assert!(
        (a - expected).abs() <= tolerance,
        "{what}: {a} vs {expected}"
    );
}

#[test]
fn a_75_kg_patient_at_2_rad_s_gives_the_reference_table() {
    let json = json_of(&["--mass-kg", "75", "--crank-speed", "-2", "--samples", "6"]);
    assert!(
        json["note"].as_str().unwrap().contains("unloaded leg"),
        "{}",
        json["note"]
    );
    let samples = json["samples"].as_array().unwrap();
    assert_eq!(samples.len(), 6);
    // phi1 = 0, 60, .., 300: power, drive torque, both legs' drive torque.
    let table = [
        (0.0, 3.1702, 1.5851, -0.1025),
        (60.0, 4.5856, 2.2928, 0.0901),
        (120.0, 1.3310, 0.6655, -0.0151),
        (180.0, -3.3753, -1.6877, -0.1025),
        (240.0, -4.4054, -2.2027, 0.0901),
        (300.0, -1.3613, -0.6806, -0.0151),
    ];
    for (s, (deg, power, torque, both)) in samples.iter().zip(table) {
        close(&s["crank_deg"], deg, 1e-9, "crank_deg");
        close(&s["power_w"], power, 1e-3, &format!("power at {deg}"));
        close(
            &s["drive_torque_nm"],
            torque,
            1e-4,
            &format!("torque at {deg}"),
        );
        close(
            &s["both_legs_drive_torque_nm"],
            both,
            1e-4,
            &format!("both legs at {deg}"),
        );
    }
    // Joint forces at phi1 = 0 and 120 (N, x and y).
    for (k, forces) in [
        (
            0,
            [
                ("A", 213.38, -126.75),
                ("C", 325.56, -361.26),
                ("E", -325.56, 361.90),
                ("D_DG", -139.93, 188.63),
                ("D_DI", 27.75, 45.01),
                ("G", -139.93, 186.32),
                ("F", 113.00, -102.57),
                ("H", -27.53, 6.15),
                ("I", 27.74, 42.15),
            ],
        ),
        (
            2,
            [
                ("A", 95.87, -59.52),
                ("C", 155.58, -212.09),
                ("E", -155.58, 212.73),
                ("D_DG", -71.56, 117.87),
                ("D_DI", 11.85, 33.84),
                ("G", -71.54, 115.55),
                ("F", 57.56, -19.09),
                ("H", -12.44, 18.67),
                ("I", 11.89, 30.94),
            ],
        ),
    ] {
        for (joint, x, y) in forces {
            let f = &samples[k]["joint_forces_n"][joint];
            close(&f[0], x, 0.01, &format!("{joint} x at sample {k}"));
            close(&f[1], y, 0.01, &format!("{joint} y at sample {k}"));
        }
    }
}

#[test]
fn the_summary_of_a_whole_turn_is_the_reference_figures() {
    let json = json_of(&["--mass-kg", "75", "--crank-speed", "-2"]);
    let s = &json["summary"];
    close(&s["peak_drive_torque_nm"], 2.4233, 1e-4, "peak torque");
    close(&s["peak_drive_torque_crank_deg"], 216.5, 0.1, "where");
    close(&s["rms_drive_torque_nm"], 1.6542, 1e-4, "rms");
    close(&s["peak_power_w"], 4.8465, 1e-3, "peak power");
    close(&s["positive_work_j"], 4.6302, 1e-3, "positive work");
    close(&s["negative_work_j"], -4.6302, 1e-3, "negative work");
    close(
        &s["both_legs_peak_drive_torque_nm"],
        0.1427,
        1e-4,
        "both peak",
    );
    close(
        &s["both_legs_rms_drive_torque_nm"],
        0.0766,
        1e-4,
        "both rms",
    );
    for joint in ["A", "B", "C", "E", "D_DG", "D_DI", "G", "F", "H", "I"] {
        assert!(num(&s["max_joint_force_n"][joint]) > 0.0, "{joint}");
    }
    // The largest force over the turn is at least the table's at phi1 = 0 (|C| = 486.3 N).
    assert!(num(&s["max_joint_force_n"]["C"]) >= (325.56f64.hypot(361.26)) - 0.01);
    let fast = json_of(&["--mass-kg", "75", "--crank-speed", "-6"]);
    close(
        &fast["summary"]["peak_drive_torque_nm"],
        2.3626,
        1e-4,
        "peak at -6",
    );
    close(
        &fast["summary"]["peak_power_w"],
        14.1757,
        1e-3,
        "power at -6",
    );
}

#[test]
fn without_a_patient_the_device_alone_gives_its_column() {
    let json = json_of(&["--mass-kg", "0", "--samples", "6"]);
    let expected = [0.2947, 0.4671, 0.1668, -0.3100, -0.4530, -0.1729];
    let samples = json["samples"].as_array().unwrap();
    assert_eq!(samples.len(), expected.len(), "one sample per --samples");
    for (s, power) in samples.iter().zip(expected) {
        close(&s["power_w"], power, 1e-3, "power, no patient");
        close(
            &s["drive_torque_nm"],
            power / 2.0,
            1e-4,
            "torque, no patient",
        );
    }
}

#[test]
fn csv_says_the_leg_is_unloaded_then_a_row_per_sample() {
    let out = exofit(&[
        "dynamics",
        "--mass-kg",
        "75",
        "--samples",
        "6",
        "--format",
        "csv",
    ]);
    assert!(out.status.success());
    let text = String::from_utf8(out.stdout).unwrap();
    let lines: Vec<&str> = text.lines().collect();
    assert_eq!(lines.len(), 8);
    assert!(
        lines[0].starts_with('#') && lines[0].contains("unloaded leg"),
        "{}",
        lines[0]
    );
    let header: Vec<&str> = lines[1].split(',').collect();
    assert_eq!(header.len(), 6 + 20);
    assert_eq!(&header[..3], ["crank_deg", "power_w", "drive_torque_nm"]);
    let row: Vec<f64> = lines[3].split(',').map(|v| v.parse().unwrap()).collect();
    assert_eq!(row.len(), header.len());
    let at = |name: &str| row[header.iter().position(|h| *h == name).unwrap()];
    assert_eq!(at("crank_deg"), 60.0);
    assert!((at("power_w") - 4.5856).abs() < 1e-3);
    assert!((at("both_legs_drive_torque_nm") - 0.0901).abs() < 1e-4);
    let row0: Vec<f64> = lines[2].split(',').map(|v| v.parse().unwrap()).collect();
    let at0 = |name: &str| row0[header.iter().position(|h| *h == name).unwrap()];
    assert!((at0("D_DI_x_n") - 27.75).abs() < 0.01);
    assert!((at0("H_y_n") - 6.15).abs() < 0.01);
}

#[test]
fn help_says_the_figures_are_for_an_unloaded_leg() {
    let out = exofit(&["dynamics", "--help"]);
    assert!(out.status.success());
    let help = String::from_utf8_lossy(&out.stdout);
    assert!(help.contains("Unloaded leg"), "{help}");
    assert!(help.contains("--mass-kg"), "{help}");
}

#[test]
fn a_geometry_that_cannot_assemble_is_refused_as_by_simulate() {
    let dynamics = exofit(&["dynamics", "--mass-kg", "75", "--set", "DG=225"]);
    let simulate = exofit(&["simulate", "--set", "DG=225"]);
    let stderr = refused(&dynamics);
    assert_eq!(stderr, refused(&simulate));
    assert!(stderr.contains("dyad G"), "{stderr}");
    assert!(dynamics.stdout.is_empty());
}

#[test]
fn bad_input_exits_2_naming_what_is_wrong() {
    for (args, needle) in [
        (&["--mass-kg", "-1"][..], "body mass"),
        (&["--mass-kg", "600"][..], "body mass"),
        (&["--mass-kg", "nan"][..], "body mass"),
        (&["--mass-kg", "75", "--crank-speed", "0"][..], "crank"),
        (
            &["--mass-kg", "75", "--crank-speed", "inf"][..],
            "crank speed",
        ),
        (&["--mass-kg", "75", "--set", "HM=abc"][..], "HM"),
        (&["--mass-kg", "75", "--samples", "1"][..], "--samples"),
        (&[][..], "--mass-kg"),
    ] {
        let out = exofit(&[&["dynamics"], args].concat());
        let stderr = refused(&out);
        assert!(stderr.contains(needle), "{args:?}: {stderr}");
        assert!(out.stdout.is_empty(), "{args:?}");
    }
}

#[test]
fn json_output_is_the_library_dynamics_read_back_equal() {
    use kinematics::dynamics::{CrankAngles, Dynamics, DynamicsLoad};
    use kinematics::mechanism::{Dimension, Geometry, Side};
    let out = exofit(&[
        "dynamics",
        "--mass-kg",
        "60",
        "--samples",
        "24",
        "--side",
        "right",
        "--set",
        "FG=100",
        "--crank-speed",
        "-3",
    ]);
    assert!(out.status.success());
    let printed: Dynamics = serde_json::from_slice(&out.stdout).unwrap();
    let library = Geometry::reference()
        .with(Dimension::FG, 100.0)
        .unwrap()
        .dynamics(
            Side::Right,
            &DynamicsLoad::new(60.0, -3.0),
            &CrankAngles::Turn { samples: 24 },
        )
        .unwrap();
    assert_eq!(printed, library);
}
