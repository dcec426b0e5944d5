//! Importing and analysing a 10-minute, 1 kHz, 4-channel goniometer recording (CSV with a time
//! column, 600,000 rows, about 24 MB): the goal is under 200 ms.
//!
//! `cargo bench -p kinematics --bench gait`

use std::hint::black_box;

use criterion::{Criterion, criterion_group, criterion_main};
use kinematics::gait::{self, AnalysisOptions, ImportOptions};

#[path = "../tests/gait_support/mod.rs"]
mod gait_support;

fn ten_minutes_at_1khz() -> String {
    let variation = gait_support::Variation {
        rate_hz: 1000.0,
        duration_s: 600.0,
        stride_s: 1.1,
        stride_jitter: 0.03,
        amplitude: 1.0,
        amplitude_wobble: 0.1,
        noise_deg: 0.5,
        drift_deg: 2.0,
        trend_deg_per_min: 0.5,
        stance_fraction: 0.6,
    };
    gait_support::to_csv(&gait_support::synthetic(variation, 1))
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

criterion_group!(benches, import_and_analyse);
criterion_main!(benches);
