//! Benchmark of one 360-sample turn of the dynamics with joint forces, both legs on the motor and
//! the summary: `cargo bench -p kinematics --bench dynamics`.

use criterion::{Criterion, criterion_group, criterion_main};
use kinematics::dynamics::{CrankAngles, DynamicsLoad};
use kinematics::mechanism::{Geometry, Side};
use std::hint::black_box;

fn turn(c: &mut Criterion) {
    let g = Geometry::reference();
    let load = DynamicsLoad::new(75.0, -2.0);
    let angles = CrankAngles::Turn { samples: 360 };
    c.bench_function("dynamics_turn_360_samples_with_joint_forces", |b| {
        b.iter(|| {
            black_box(&g)
                .dynamics(Side::Left, black_box(&load), black_box(&angles))
                .unwrap()
        })
    });
}

criterion_group!(benches, turn);
criterion_main!(benches);
