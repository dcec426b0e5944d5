//! The fit finds the optimum, is honest about what it predicts, and refuses what it cannot do.

use std::f64::consts::{PI, TAU};
use std::path::Path;

use kinematics::fit::{
    self, BodyMeasurements, DeviceProfile, FitError, FitRequest, LegTarget, SideChoice,
};
use kinematics::gait::{self, AnalysisOptions, Channel, ImportOptions};
use kinematics::mechanism::{Dimension, Geometry, Side};

const FREE: [Dimension; 4] = [Dimension::FG, Dimension::HI, Dimension::DG, Dimension::DI];

fn body(thigh: f64, shank: f64) -> BodyMeasurements {
    BodyMeasurements {
        thigh_mm: Some(thigh),
        shank_mm: Some(shank),
        ..BodyMeasurements::default()
    }
}

/// The cycle the device itself imposes for a geometry and a leg phase.
fn model_target(g: &Geometry, side: Side, phase: f64, offset: f64) -> LegTarget {
    let cycle = g.cycle(side, phase, -2.0).unwrap();
    LegTarget {
        side,
        hip_flexion_deg: cycle.samples.iter().map(|s| s.hip_flexion_deg).collect(),
        knee_flexion_deg: cycle.samples.iter().map(|s| s.knee_flexion_deg).collect(),
        heel_strike_offset_cycles: offset,
    }
}

fn request(legs: Vec<LegTarget>, thigh: f64, shank: f64, seed: u64) -> FitRequest {
    let mut r = FitRequest {
        legs,
        cadence_steps_per_min: 38.2,
        body: body(thigh, shank),
        profile: DeviceProfile::default(),
        options: Default::default(),
    };
    r.options.seed = seed;
    r
}

/// Whole-millimetre settings inside the default profile that keep the constraints with room to
/// spare (so the truth is not on a constraint boundary that rounding could cross).
fn feasible_settings(count: usize) -> Vec<(Geometry, f64)> {
    let mut state = 0x5eed_u64;
    let mut next = |lo: f64, hi: f64| {
        state = state
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        lo + (hi - lo) * ((state >> 11) as f64 / (1u64 << 53) as f64)
    };
    let mut out = Vec::new();
    while out.len() < count {
        let values = [
            next(70.0, 180.0).round(),
            next(80.0, 280.0).round(),
            next(210.0, 310.0).round(),
            next(260.0, 390.0).round(),
        ];
        let Ok(g) = Geometry::reference().with_values(FREE.into_iter().zip(values)) else {
            continue;
        };
        if let Ok(turn) = g.sweep(Side::Left, 720, -2.0)
            && turn.min_transmission_deg() > 33.0
            && turn.min_margin_mm() > 4.0
        {
            out.push((g, next(0.0, TAU)));
        }
    }
    out
}

#[test]
fn recovers_settings_the_model_produced_from_many_seeds() {
    let (mut worst, mut exact, mut fits): (f64, usize, usize) = (0.0, 0, 0);
    for (g, phase) in feasible_settings(5) {
        let target = model_target(&g, Side::Left, phase, 0.0);
        for seed in 0..4 {
            let result = fit::fit(&request(vec![target.clone()], 450.0, 440.0, seed)).unwrap();
            let side = &result.sides[0];
            for d in FREE {
                let got = side.setting[d.name()];
                assert!(
                    (got - g.get(d)).abs() <= 1.0,
                    "seed {seed}: {d} {got} vs truth {} ({:?})",
                    g.get(d),
                    side.setting
                );
            }
            worst = worst.max(side.rmse_deg.hip).max(side.rmse_deg.knee);
            fits += 1;
            exact += FREE.iter().all(|d| side.setting[d.name()] == g.get(*d)) as usize;
            assert!(
                side.rmse_deg.hip < 0.05 && side.rmse_deg.knee < 0.05,
                "seed {seed}: RMSE {:?} for {:?}",
                side.rmse_deg,
                side.setting
            );
        }
    }
    eprintln!(
        "recovery: {exact} of {fits} fits found the exact setting; worst RMSE {worst:.2e} deg"
    );
}

fn winter_targets() -> fit::GaitTargets {
    let path = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../tests/fixtures/recordings/winter2009/sagittal_angles.csv");
    let bytes = std::fs::read(path).unwrap();
    let options = ImportOptions {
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
    };
    let recording = gait::import(&bytes, &options).unwrap();
    let analysis = gait::analyze(&recording, &AnalysisOptions::default()).unwrap();
    fit::targets_from_analysis(&analysis, SideChoice::Auto).unwrap()
}

/// A fit of Winter's right-leg cycle at its own cadence.
fn winter_request(thigh: f64, shank: f64, seed: u64) -> FitRequest {
    let targets = winter_targets();
    let mut r = request(targets.legs, thigh, shank, seed);
    r.cadence_steps_per_min = targets.cadence_steps_per_min;
    r
}

/// On real normal gait, the default search's combined RMSE is within 2 % of what a search
/// with at least 50 times the evaluations finds.
#[test]
fn real_gait_fit_is_within_two_percent_of_a_search_fifty_times_longer() {
    let targets = winter_targets();
    assert_eq!(targets.legs[0].side, Side::Right);
    // Marker distances of Winter's Table A.1: trochanter-condyle 314 mm, condyle-malleolus 417 mm.
    let base = winter_request(314.0, 417.0, 1);
    let default = fit::fit(&base).unwrap();
    let mut long = base.clone();
    long.options.effort = 50.0;
    long.options.seed = 99;
    let thorough = fit::fit(&long).unwrap();
    assert!(
        thorough.optimizer.evaluations >= 50 * default.optimizer.evaluations,
        "{} vs {}",
        thorough.optimizer.evaluations,
        default.optimizer.evaluations
    );
    let (d, t) = (
        default.sides[0].combined_rmse_deg,
        thorough.sides[0].combined_rmse_deg,
    );
    eprintln!(
        "winter: default search {d:.4} deg in {} evaluations ({:.0} ms), long search {t:.4} deg in {} ({:.0} ms)",
        default.optimizer.evaluations,
        default.optimizer.time_ms,
        thorough.optimizer.evaluations,
        thorough.optimizer.time_ms
    );
    assert!(
        d <= 1.02 * t,
        "default {d:.4} deg vs long search {t:.4} deg"
    );
    // The device cannot follow normal gait closely (MECHANISM.md: about 11 deg at the hip and
    // 16 at the knee against a typical cycle); the fit says so rather than pretending.
    assert!(d > 3.0, "{d}");
    assert!(
        default.sides[0]
            .notes
            .iter()
            .any(|n| n.contains("as close as this device can come"))
    );
}

#[test]
fn predicted_curves_are_the_models_curves_for_the_returned_setting() {
    let targets = winter_targets();
    let r = winter_request(314.0, 417.0, 3);
    let result = fit::fit(&r).unwrap();
    let side = &result.sides[0];
    let g = side.geometry;
    for (name, value) in &side.setting {
        assert_eq!(g.get(name.parse().unwrap()), *value);
    }
    // Each cycle point, recomputed one pose at a time: the crank turns clockwise from the phase.
    for j in 0..101 {
        let crank = side.phase_deg.to_radians() - TAU * j as f64 / 100.0;
        let pose = g.pose(crank).unwrap();
        assert!((pose.hip_flexion_deg - side.predicted_cycle.hip_flexion_deg[j]).abs() < 1e-9);
        assert!((pose.knee_flexion_deg - side.predicted_cycle.knee_flexion_deg[j]).abs() < 1e-9);
        assert!(pose.joints.m.distance(side.foot_path_mm[j]) < 1e-9);
    }
    // The reported margins are those of the whole turn, and they keep the limits.
    let turn = g.sweep(side.side, 3600, result.crank_speed_rad_s).unwrap();
    assert_eq!(side.min_margin_mm, turn.min_margin_mm());
    assert!(side.min_transmission_deg >= 30.0 && side.min_margin_mm >= 2.0);
    // Every setting is a position the device has: whole millimetres inside the ranges.
    for a in &DeviceProfile::default().adjustable {
        let v = side.setting[a.dimension.name()];
        assert_eq!(v, v.round());
        assert!((a.min_mm..=a.max_mm).contains(&v));
    }
    // Cadence sets the motor: a cycle is two steps.
    let cycle_s = 120.0 / targets.cadence_steps_per_min;
    assert!((result.motor_rpm - 60.0 / cycle_s).abs() < 1e-9);
    assert!((result.crank_speed_rad_s + TAU / cycle_s).abs() < 1e-9);
}

#[test]
fn both_legs_get_their_own_setting_on_one_motor_timing() {
    let settings = feasible_settings(2);
    let (left_g, phase) = settings[0];
    let (right_g, _) = settings[1];
    // The right heel strike comes 0.47 cycles after the left (not 0.5, where the half turn
    // between the cranks and the half cycle between the heel strikes would cancel and hide a
    // timing error). The crank turns clockwise, so by the right heel strike the motor has
    // turned back 2 pi 0.47, and the right crank is half a turn from the left.
    let offset = 0.47;
    let right_phase = phase - TAU * offset + PI;
    let legs = vec![
        model_target(&left_g, Side::Left, phase, 0.0),
        model_target(&right_g, Side::Right, right_phase, offset),
    ];
    let result = fit::fit(&request(legs, 450.0, 440.0, 5)).unwrap();
    for (side, truth) in [(Side::Left, left_g), (Side::Right, right_g)] {
        let s = result.side(side).unwrap();
        for d in FREE {
            assert!(
                (s.setting[d.name()] - truth.get(d)).abs() <= 1.0,
                "{side} {d}: {:?}",
                s.setting
            );
        }
        assert!(
            s.combined_rmse_deg < 0.05,
            "{side}: {}",
            s.combined_rmse_deg
        );
    }
    let (l, r) = (
        result.side(Side::Left).unwrap(),
        result.side(Side::Right).unwrap(),
    );
    let expected = (l.phase_deg + (PI - TAU * offset).to_degrees()).rem_euclid(360.0);
    let gap = (r.phase_deg - expected).rem_euclid(360.0);
    assert!(
        gap.min(360.0 - gap) < 1e-6,
        "left {} right {}",
        l.phase_deg,
        r.phase_deg
    );
    // 0.47 is not the device's half cycle: the report says the right leg runs out of step.
    assert_eq!(r.heel_strike_offset_cycles, offset);
    assert!(
        r.notes
            .iter()
            .any(|n| n.contains("always half a cycle apart")),
        "{:?}",
        r.notes
    );
    assert!(!l.notes.iter().any(|n| n.contains("half a cycle apart")));
    let truth = right_phase.to_degrees().rem_euclid(360.0);
    assert!(
        (r.phase_deg - truth).abs() < 0.5,
        "{} vs {truth}",
        r.phase_deg
    );
}

#[test]
fn the_same_seed_gives_the_same_fit() {
    let (g, phase) = feasible_settings(1)[0];
    let r = request(
        vec![model_target(&g, Side::Left, phase, 0.0)],
        450.0,
        440.0,
        11,
    );
    let (a, b) = (fit::fit(&r).unwrap(), fit::fit(&r).unwrap());
    assert_eq!(a.sides[0].setting, b.sides[0].setting);
    assert_eq!(a.sides[0].phase_deg, b.sides[0].phase_deg);
    assert_eq!(a.optimizer.evaluations, b.optimizer.evaluations);
}

#[test]
fn impossible_limits_are_refused_not_returned() {
    let (g, phase) = feasible_settings(1)[0];
    let mut r = request(
        vec![model_target(&g, Side::Left, phase, 0.0)],
        450.0,
        440.0,
        1,
    );
    r.options.min_transmission_deg = 80.0;
    match fit::fit(&r) {
        Err(FitError::NoFeasibleSetting {
            side,
            min_transmission_deg,
            ..
        }) => {
            assert_eq!(side, Side::Left);
            assert_eq!(min_transmission_deg, 80.0);
        }
        other => panic!("expected no feasible setting, got {other:?}"),
    }
}

#[test]
fn bad_requests_name_the_field() {
    let (g, phase) = feasible_settings(1)[0];
    let good = request(
        vec![model_target(&g, Side::Left, phase, 0.0)],
        450.0,
        440.0,
        1,
    );

    let mut r = good.clone();
    r.legs[0].knee_flexion_deg[37] = f64::NAN;
    assert!(
        fit::fit(&r)
            .unwrap_err()
            .to_string()
            .contains("legs[0].knee_flexion_deg[37]")
    );

    let mut r = good.clone();
    r.legs[0].hip_flexion_deg.pop();
    assert!(
        fit::fit(&r)
            .unwrap_err()
            .to_string()
            .contains("expected 101 values")
    );

    let mut r = good.clone();
    r.body = BodyMeasurements {
        height_m: Some(175.0),
        ..BodyMeasurements::default()
    };
    let msg = fit::fit(&r).unwrap_err().to_string();
    assert!(
        msg.contains("height_m") && msg.contains("centimetres"),
        "{msg}"
    );

    let mut r = good.clone();
    let leg = &mut r.legs[0];
    for v in leg
        .hip_flexion_deg
        .iter_mut()
        .chain(leg.knee_flexion_deg.iter_mut())
    {
        *v = v.to_radians();
    }
    let msg = fit::fit(&r).unwrap_err().to_string();
    assert!(msg.contains("legs[0]") && msg.contains("radians"), "{msg}");

    let mut r = good.clone();
    r.cadence_steps_per_min = 0.0;
    assert!(
        fit::fit(&r)
            .unwrap_err()
            .to_string()
            .contains("cadence_steps_per_min")
    );

    let mut r = good.clone();
    r.profile.adjustable[1].max_mm = 10.0;
    assert!(fit::fit(&r).unwrap_err().to_string().contains("HI"));

    let mut r = good;
    r.options.weights.knee = -1.0;
    assert!(
        fit::fit(&r)
            .unwrap_err()
            .to_string()
            .contains("weights.knee")
    );
}

#[test]
fn a_missing_segment_is_estimated_from_height_and_said_so() {
    let (g, phase) = feasible_settings(1)[0];
    let mut r = request(
        vec![model_target(&g, Side::Left, phase, 0.0)],
        450.0,
        440.0,
        1,
    );
    r.body = BodyMeasurements {
        height_m: Some(1.8),
        thigh_mm: None,
        shank_mm: Some(440.0),
        mass_kg: None,
    };
    let result = fit::fit(&r).unwrap();
    assert!(result.segments.thigh_estimated && !result.segments.shank_estimated);
    assert!((result.sides[0].setting["FH"] - 441.0).abs() < 1e-9);
    assert!(
        result.sides[0]
            .notes
            .iter()
            .any(|n| n.contains("estimated"))
    );
}

/// A profile whose box is mostly linkages that do not assemble: every seed still finds the
/// same match.
#[test]
fn a_wide_profile_gives_the_same_match_from_every_seed() {
    let mut profile = DeviceProfile::default();
    for a in &mut profile.adjustable {
        (a.min_mm, a.max_mm) = (1.0, 10_000.0);
    }
    let fits: Vec<_> = (0..8)
        .map(|seed| {
            let mut r = winter_request(450.0, 440.0, seed);
            r.profile = profile.clone();
            fit::fit(&r).unwrap()
        })
        .collect();
    let rmse: Vec<f64> = fits.iter().map(|f| f.sides[0].combined_rmse_deg).collect();
    let (lo, hi) = rmse.iter().fold((f64::INFINITY, 0.0f64), |(lo, hi), &v| {
        (lo.min(v), hi.max(v))
    });
    let evaluations: Vec<usize> = fits.iter().map(|f| f.optimizer.evaluations).collect();
    let mut settings: Vec<String> = fits
        .iter()
        .map(|f| format!("{:?}", f.sides[0].setting))
        .collect();
    settings.sort();
    settings.dedup();
    eprintln!(
        "wide profile: combined RMSE {lo:.3}..{hi:.3} deg over 8 seeds, {} distinct setting(s) (first {}), evaluations {:?}",
        settings.len(),
        settings[0],
        evaluations
    );
    assert!(hi <= 1.01 * lo, "{rmse:?}");
    // Better than the default profile can do on the same cycle (the box contains it).
    let r = winter_request(450.0, 440.0, 1);
    assert!(hi <= fit::fit(&r).unwrap().sides[0].combined_rmse_deg + 1e-9);
}
