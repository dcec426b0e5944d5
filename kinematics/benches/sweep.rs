//! Benchmark of a 360-sample cycle sweep: `cargo bench -p kinematics --bench sweep`.

use criterion::{Criterion, criterion_group, criterion_main};
use kinematics::mechanism::{Geometry, Side};
use std::hint::black_box;

fn sweep(c: &mut Criterion) {
    let g = Geometry::reference();
    c.bench_function("sweep_360_samples_with_rates", |b| {
        b.iter(|| {
            black_box(&g)
                .sweep(Side::Left, black_box(360), -2.0)
                .unwrap()
        })
    });
}

fn pose(c: &mut Criterion) {
    let g = Geometry::reference();
    c.bench_function("pose_only_360", |b| {
        b.iter(|| {
            let mut acc = 0.0;
            for k in 0..360 {
                acc += black_box(&g)
                    .pose((k as f64).to_radians())
                    .unwrap()
                    .hip_flexion_deg;
            }
            acc
        })
    });
}

criterion_group!(benches, sweep, pose);
criterion_main!(benches);
