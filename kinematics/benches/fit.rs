//! A default-profile fit (FG, HI, DG, DI and the phase, 101-point cycle), on real gait and on a
//! cycle the device itself produced: `cargo bench -p kinematics --bench fit`. The goal
//! is a median of at most 100 ms on one core. Also the largest search a profile can ask for:
//! every dimension adjustable (12 optimised), on Winter's cycle (docs/fit.md).

use std::hint::black_box;
use std::path::Path;

use criterion::{Criterion, criterion_group, criterion_main};
use kinematics::fit::{self, BodyMeasurements, FitRequest, LegTarget, SideChoice};
use kinematics::gait::{self, AnalysisOptions, Channel, ImportOptions};
use kinematics::mechanism::{Dimension, Geometry, Side};

#[path = "../tests/fit_support/mod.rs"]
mod fit_support;

fn winter_request() -> FitRequest {
    let path = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../tests/fixtures/recordings/winter2009/sagittal_angles.csv");
    let options = ImportOptions {
        file_name: Some("sagittal_angles.csv".into()),
        mapping: vec![
            (
                "hip_flex_filt6Hz_deg".into(),
                "hip_flexion_right".parse::<Channel>().unwrap(),
            ),
            (
                "knee_flex_filt6Hz_deg".into(),
                "knee_flexion_right".parse::<Channel>().unwrap(),
            ),
        ],
        ..ImportOptions::default()
    };
    let recording = gait::import(&std::fs::read(path).unwrap(), &options).unwrap();
    let analysis = gait::analyze(&recording, &AnalysisOptions::default()).unwrap();
    let targets = fit::targets_from_analysis(&analysis, SideChoice::Auto).unwrap();
    FitRequest {
        legs: targets.legs,
        cadence_steps_per_min: targets.cadence_steps_per_min,
        body: BodyMeasurements {
            thigh_mm: Some(314.0),
            shank_mm: Some(417.0),
            ..BodyMeasurements::default()
        },
        profile: Default::default(),
        options: Default::default(),
    }
}

fn model_request() -> FitRequest {
    let g = Geometry::reference()
        .with_values([
            (Dimension::FG, 100.0),
            (Dimension::HI, 170.0),
            (Dimension::DG, 260.0),
            (Dimension::DI, 320.0),
        ])
        .unwrap();
    let cycle = g.cycle(Side::Left, 1.0, -2.0).unwrap();
    FitRequest {
        legs: vec![LegTarget {
            side: Side::Left,
            hip_flexion_deg: cycle.samples.iter().map(|s| s.hip_flexion_deg).collect(),
            knee_flexion_deg: cycle.samples.iter().map(|s| s.knee_flexion_deg).collect(),
            heel_strike_offset_cycles: 0.0,
        }],
        cadence_steps_per_min: 38.2,
        body: BodyMeasurements {
            thigh_mm: Some(450.0),
            shank_mm: Some(440.0),
            ..BodyMeasurements::default()
        },
        profile: Default::default(),
        options: Default::default(),
    }
}

/// The every-dimension profile of the fit_quality test, on Winter's cycle.
fn every_dimension_request() -> FitRequest {
    FitRequest {
        profile: fit_support::every_dimension_profile(),
        ..winter_request()
    }
}

fn fits(c: &mut Criterion) {
    let mut group = c.benchmark_group("fit_default_profile");
    group.sample_size(30);
    let winter = winter_request();
    group.bench_function("winter_right_leg", |b| {
        b.iter(|| fit::fit(black_box(&winter)).unwrap())
    });
    let model = model_request();
    group.bench_function("device_own_cycle", |b| {
        b.iter(|| fit::fit(black_box(&model)).unwrap())
    });
    group.finish();
    let mut group = c.benchmark_group("fit_every_dimension");
    group.sample_size(10);
    let every = every_dimension_request();
    group.bench_function("winter_right_leg", |b| {
        b.iter(|| fit::fit(black_box(&every)).unwrap())
    });
    let mut long = every.clone();
    long.options.effort = fit::request::EFFORT_RANGE.1;
    group.bench_function("winter_right_leg_effort_50", |b| {
        b.iter(|| fit::fit(black_box(&long)).unwrap())
    });
    group.finish();
}

criterion_group!(benches, fits);
criterion_main!(benches);
