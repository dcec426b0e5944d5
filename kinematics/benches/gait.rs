//! Importing and analysing a 10-minute, 1 kHz, 4-channel goniometer recording (CSV with a time
//! column, 600,000 rows, about 24 MB): the goal is under 200 ms. Then the largest
//! recording the limits accept, 2,000,000 samples, at 1 kHz (33 minutes), at 50 Hz (11 hours:
//! the most autocorrelation lags per sample) and at 100 kHz (20 s), each 4 channels: import
//! and analysis must stay well under a second per million samples.
//!
//! `cargo bench -p kinematics --bench gait`

use std::hint::black_box;

use criterion::{Criterion, criterion_group, criterion_main};
use std::collections::BTreeMap;

use kinematics::gait::{self, AnalysisOptions, Channel, ImportOptions, Joint, Recording};
use kinematics::mechanism::Side;

#[path = "../tests/gait_support/mod.rs"]
mod gait_support;

fn ten_minutes_at_1khz() -> String {
    gait_support::to_csv(&gait_support::walk(1000.0, 600.0, 0.5))
}

/// 2,000,000 samples (the most a recording may have) of both legs at `rate_hz`.
fn two_million_samples(rate_hz: f64) -> Recording {
    let s = gait_support::walk(rate_hz, gait::MAX_SAMPLES as f64 / rate_hz, 0.0);
    assert_eq!(s.times.len(), gait::MAX_SAMPLES);
    let mut channels = BTreeMap::new();
    for (joint, side, values) in [
        (Joint::Hip, Side::Left, &s.hip_left),
        (Joint::Knee, Side::Left, &s.knee_left),
        (Joint::Hip, Side::Right, &s.hip_right),
        (Joint::Knee, Side::Right, &s.knee_right),
    ] {
        channels.insert(Channel::new(joint, side), values.clone());
    }
    Recording::new(s.times, channels).unwrap()
}

fn the_largest_recordings(c: &mut Criterion) {
    let mut group = c.benchmark_group("gait_2m");
    group.sample_size(10);
    let csv = gait_support::to_csv(&gait_support::walk(
        1000.0,
        gait::MAX_SAMPLES as f64 / 1000.0,
        0.0,
    ));
    let options = ImportOptions {
        units: Some(gait::AngleUnits::Degrees),
        ..ImportOptions::default()
    };
    group.bench_function("import_2m_rows_4_channels_csv", |b| {
        b.iter(|| gait::import(black_box(csv.as_bytes()), &options).unwrap())
    });
    drop(csv);
    for (name, rate_hz) in [
        ("analyse_2m_samples_1khz", 1000.0),
        ("analyse_2m_samples_50hz", 50.0),
        ("analyse_2m_samples_100khz", 100_000.0),
    ] {
        let recording = two_million_samples(rate_hz);
        group.bench_function(name, |b| {
            b.iter(|| gait::analyze(black_box(&recording), &AnalysisOptions::default()).unwrap())
        });
    }
    group.finish();
}

fn import_and_analyse(c: &mut Criterion) {
    let csv = ten_minutes_at_1khz();
    let options = ImportOptions {
        units: Some(gait::AngleUnits::Degrees),
        ..ImportOptions::default()
    };
    let mut group = c.benchmark_group("gait");
    group.sample_size(10);
    group.bench_function("import_600k_rows_4_channels", |b| {
        b.iter(|| gait::import(black_box(csv.as_bytes()), &options).unwrap())
    });
    let recording = gait::import(csv.as_bytes(), &options).unwrap();
    group.bench_function("analyse_600k_samples_4_channels", |b| {
        b.iter(|| gait::analyze(black_box(&recording), &AnalysisOptions::default()).unwrap())
    });
    group.bench_function("import_and_analyse_10_min_1khz", |b| {
        b.iter(|| {
            let recording = gait::import(black_box(csv.as_bytes()), &options).unwrap();
            gait::analyze(&recording, &AnalysisOptions::default()).unwrap()
        })
    });
    group.finish();
}

criterion_group!(benches, import_and_analyse, the_largest_recordings);
criterion_main!(benches);
