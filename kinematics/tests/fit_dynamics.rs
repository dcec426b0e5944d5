//! A fit carries the dynamics of its setting at the patient's cadence (DYNAMICS.md): checked
//! against the specification's whole-turn figures on a fit whose setting is the reference
//! design at -2 rad/s, and the motor limits of the profile against them.

use std::f64::consts::PI;

use kinematics::dynamics::{CrankAngles, DynamicsLoad, UNLOADED_LEG_NOTE};
use kinematics::fit::{
    self, BodyMeasurements, DeviceProfile, DynamicsUnavailable, FitRequest, FitResult, LegTarget,
    MotorLimit, MotorLimits,
};
use kinematics::mechanism::{Geometry, Side};

/// The reference design's own cycle for `side` with its crank at `phase` at heel strike.
fn reference_target(side: Side, phase: f64, offset: f64) -> LegTarget {
    let cycle = Geometry::reference().cycle(side, phase, -2.0).unwrap();
    LegTarget {
        side,
        hip_flexion_deg: cycle.samples.iter().map(|s| s.hip_flexion_deg).collect(),
        knee_flexion_deg: cycle.samples.iter().map(|s| s.knee_flexion_deg).collect(),
        heel_strike_offset_cycles: offset,
    }
}

/// A fit whose setting is the reference design: nothing adjustable, the reference femur and
/// tibia (FH 450, HM 440), a cadence of 120 / pi steps/min (a cycle of pi s: -2 rad/s).
fn reference_fit(
    legs: Vec<LegTarget>,
    mass_kg: Option<f64>,
    limits: Option<MotorLimits>,
) -> FitResult {
    let request = FitRequest {
        legs,
        cadence_steps_per_min: 120.0 / PI,
        body: BodyMeasurements {
            thigh_mm: Some(450.0),
            shank_mm: Some(440.0),
            mass_kg,
            ..BodyMeasurements::default()
        },
        profile: DeviceProfile {
            name: "reference design, fixed".into(),
            base: Geometry::reference(),
            adjustable: Vec::new(),
            motor_limits: limits,
        },
        options: Default::default(),
    };
    fit::fit(&request).unwrap()
}

fn close(what: &str, got: f64, want: f64, tolerance: f64) {
    assert!(
        (got - want).abs() <= tolerance,
        "{what}: {got} vs {want} (tolerance {tolerance})"
    );
}

#[test]
fn a_75_kg_fit_of_the_reference_design_at_2_rad_s_gives_the_whole_turn_figures() {
    let result = reference_fit(
        vec![reference_target(Side::Left, 1.0, 0.0)],
        Some(75.0),
        None,
    );
    assert_eq!(result.legs[0].geometry, Geometry::reference());
    close("crank speed", result.crank_speed_rad_s, -2.0, 1e-12);
    let d = result
        .dynamics
        .as_ref()
        .expect("a body mass gives dynamics");
    assert!(result.dynamics_unavailable.is_none());
    assert_eq!(d.note, UNLOADED_LEG_NOTE);
    assert_eq!(
        (d.body_mass_kg, d.crank_speed_rad_s),
        (75.0, result.crank_speed_rad_s)
    );
    let leg = &d.legs[0];
    assert_eq!(leg.side, Side::Left);
    assert!(leg.other_leg_assumed_alike);
    assert_eq!(leg.samples.len(), 101);
    // DYNAMICS.md, over the whole turn with a 75 kg patient at -2 rad/s: a gait cycle is one
    // turn, sampled every 3.6 degrees.
    let s = &leg.summary;
    close("peak drive torque", s.peak_drive_torque_nm, 2.4233, 1e-4);
    close("where", s.peak_drive_torque_crank_deg, 216.5, 0.5);
    close("RMS drive torque", s.rms_drive_torque_nm, 1.6542, 1e-4);
    close("peak power", s.peak_power_w, 4.8465, 2e-4);
    // The positive part of the power has a kink where it crosses zero: the trapezoid rule
    // on the cycle's 3.6-degree grid comes within 1e-3 J of the fine turn's figure.
    close("positive work", s.positive_work_j, 4.6302, 1e-3);
    close("negative work", s.negative_work_j, -4.6302, 1e-3);
    let m = &d.motor;
    assert_eq!(m.cycle_of, Side::Left);
    assert_eq!((m.drive_torque_nm.len(), m.power_w.len()), (101, 101));
    close("both legs' peak", m.peak_drive_torque_nm, 0.1427, 1e-4);
    close("both legs' RMS", m.rms_drive_torque_nm, 0.0766, 1e-4);
    // The cycle is the fit's: the dynamics' crank angles are those of the predicted cycle,
    // and each sample is what the geometry's own dynamics give at that angle.
    let cycle = Geometry::reference()
        .cycle(Side::Left, result.legs[0].phase_deg.to_radians(), -2.0)
        .unwrap();
    let direct = Geometry::reference()
        .dynamics(
            Side::Left,
            &DynamicsLoad::new(75.0, -2.0),
            &CrankAngles::List {
                motor_deg: cycle.samples.iter().map(|c| c.crank_deg).collect(),
            },
        )
        .unwrap();
    for (j, (sample, expected)) in leg.samples.iter().zip(&direct.samples).enumerate() {
        close(
            &format!("angle at {j} %"),
            sample.crank_deg,
            expected.crank_deg,
            1e-9,
        );
        close(
            &format!("torque at {j} %"),
            sample.drive_torque_nm,
            expected.drive_torque_nm,
            1e-9,
        );
        close(
            &format!("motor at {j} %"),
            m.drive_torque_nm[j],
            expected.both_legs_drive_torque_nm,
            1e-9,
        );
    }
    // The notes say it, in plain words, for an unloaded leg.
    let notes = &result.legs[0].notes;
    assert!(
        notes
            .iter()
            .any(|n| n.contains("unloaded leg") && n.contains("0.14 N m")),
        "{notes:?}"
    );
    assert!(
        notes.iter().any(|n| n.contains("same setting")),
        "{notes:?}"
    );
    assert!(result.motor_limits.is_none());
}

#[test]
fn a_fit_of_both_legs_puts_each_leg_s_own_setting_on_the_motor() {
    let legs = vec![
        reference_target(Side::Left, 2.0, 0.0),
        reference_target(Side::Right, 2.0, 0.5),
    ];
    let result = reference_fit(legs, Some(60.0), None);
    let d = result.dynamics.unwrap();
    assert_eq!(d.legs.len(), 2);
    assert!(d.legs.iter().all(|l| !l.other_leg_assumed_alike));
    assert_eq!(d.legs[1].side, Side::Right);
    // The motor carries the same two legs whichever leg's cycle it is seen over: the same
    // RMS and work (a whole turn either way).
    let (left, right) = (&d.legs[0].summary, &d.legs[1].summary);
    close(
        "RMS",
        right.both_legs_rms_drive_torque_nm,
        left.both_legs_rms_drive_torque_nm,
        1e-9,
    );
    close(
        "work",
        right.both_legs_positive_work_j,
        left.both_legs_positive_work_j,
        1e-9,
    );
    // 60 kg: the patient's part scales with the mass, so a leg needs less than with 75 kg.
    assert!(left.peak_drive_torque_nm < 2.4233 && left.peak_drive_torque_nm > 1.5);
}

#[test]
fn without_a_body_mass_the_fit_says_the_dynamics_need_it() {
    let limits = MotorLimits {
        rated_torque_nm: Some(1.0),
        peak_torque_nm: None,
        top_speed_rpm: Some(100.0),
    };
    let result = reference_fit(
        vec![reference_target(Side::Right, 0.5, 0.0)],
        None,
        Some(limits),
    );
    assert!(result.dynamics.is_none());
    match &result.dynamics_unavailable {
        Some(DynamicsUnavailable::BodyMassRequired { field, .. }) => assert_eq!(field, "mass_kg"),
        other => panic!("{other:?}"),
    }
    let notes = &result.legs[0].notes;
    assert!(notes.iter().any(|n| n.contains("body mass")), "{notes:?}");
    // The speed is checked all the same (19.1 rpm is within 100); the torque cannot be.
    let check = result.motor_limits.unwrap();
    assert!(check.exceeded.is_empty());
    assert_eq!(check.unchecked, [MotorLimit::RatedTorque]);
    let json = serde_json::to_value(&result.dynamics_unavailable).unwrap();
    assert_eq!(json["code"], "body_mass_required");
}

#[test]
fn a_motor_weaker_than_the_fit_needs_is_named_limit_by_limit() {
    // Both legs at 75 kg and -2 rad/s: peak 0.1427 N m, RMS 0.0766 N m; the motor at
    // 60 / pi = 19.10 rpm.
    let limits = MotorLimits {
        rated_torque_nm: Some(0.1),
        peak_torque_nm: Some(0.1),
        top_speed_rpm: Some(10.0),
    };
    let result = reference_fit(
        vec![reference_target(Side::Left, 1.0, 0.0)],
        Some(75.0),
        Some(limits),
    );
    let check = result.motor_limits.as_ref().unwrap();
    assert_eq!(check.limits, limits);
    assert!(check.unchecked.is_empty());
    let exceeded: Vec<(MotorLimit, f64, f64)> = check
        .exceeded
        .iter()
        .map(|e| (e.limit, e.allowed, e.needed))
        .collect();
    assert_eq!(exceeded.len(), 2, "{exceeded:?}");
    assert_eq!(
        (exceeded[0].0, exceeded[0].1),
        (MotorLimit::PeakTorque, 0.1)
    );
    close("peak needed", exceeded[0].2, 0.1427, 1e-3);
    assert_eq!((exceeded[1].0, exceeded[1].1), (MotorLimit::TopSpeed, 10.0));
    close("speed needed", exceeded[1].2, 60.0 / PI, 1e-9);
    let notes = &result.legs[0].notes;
    assert!(
        notes
            .iter()
            .any(|n| n.contains("peak torque (0.1 N m) is exceeded")),
        "{notes:?}"
    );
    assert!(
        notes
            .iter()
            .any(|n| n.contains("top speed (10 rpm) is exceeded")),
        "{notes:?}"
    );
    let json = serde_json::to_value(check).unwrap();
    assert_eq!(json["exceeded"][0]["limit"], "peak_torque_nm");
    // A motor strong and fast enough: nothing exceeded, and the notes say so.
    let enough = MotorLimits {
        rated_torque_nm: Some(0.5),
        peak_torque_nm: Some(1.0),
        top_speed_rpm: Some(60.0),
    };
    let result = reference_fit(
        vec![reference_target(Side::Left, 1.0, 0.0)],
        Some(75.0),
        Some(enough),
    );
    assert!(result.motor_limits.unwrap().exceeded.is_empty());
    assert!(
        result.legs[0]
            .notes
            .iter()
            .any(|n| n.contains("within every limit"))
    );
}

#[test]
fn a_fit_stored_before_the_dynamics_still_reads() {
    let result = reference_fit(
        vec![reference_target(Side::Left, 1.0, 0.0)],
        Some(75.0),
        None,
    );
    let mut json = serde_json::to_value(&result).unwrap();
    let object = json.as_object_mut().unwrap();
    for key in ["dynamics", "dynamics_unavailable", "motor_limits"] {
        object.remove(key);
    }
    let read: FitResult = serde_json::from_value(json).unwrap();
    assert!(read.dynamics.is_none() && read.motor_limits.is_none());
    assert_eq!(read.legs, result.legs);
}

#[test]
fn each_leg_s_notes_hold_the_motor_s_figures_and_its_own_only() {
    let legs = vec![
        reference_target(Side::Left, 2.0, 0.0),
        reference_target(Side::Right, 2.0, 0.5),
    ];
    let result = reference_fit(legs, Some(60.0), None);
    for (leg, other) in [
        (&result.legs[0], "Right leg"),
        (&result.legs[1], "Left leg"),
    ] {
        assert!(
            leg.notes.iter().any(|n| n.starts_with("Motor at")),
            "{:?}",
            leg.notes
        );
        assert!(
            !leg.notes.iter().any(|n| n.starts_with(other)),
            "{:?}",
            leg.notes
        );
    }
    assert!(
        result.legs[1]
            .notes
            .iter()
            .any(|n| n.starts_with("Right leg alone"))
    );
}
