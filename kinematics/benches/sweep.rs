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

criterion_group!(benches, sweep);
criterion_main!(benches);
