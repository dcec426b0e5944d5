//! Reading a C3D file whose parameter section is the worst case the format allows for its
//! size (issue 17): hundreds of thousands of one-letter groups and parameters, half of them in
//! groups the file never defines, before the trial's real parameters. The goal is at least
//! 10 MB/s of file, in time proportional to its size (criterion reports the throughput).
//!
//! `cargo bench -p kinematics --bench c3d_params`

use std::hint::black_box;

use criterion::{Criterion, Throughput, criterion_group, criterion_main};

use kinematics::gait::{self, Format, ImportOptions};

#[path = "../tests/c3d_params_support/mod.rs"]
mod c3d_params_support;

fn parameter_sections(c: &mut Criterion) {
    let options = ImportOptions {
        format: Format::C3d,
        ..ImportOptions::default()
    };
    let mut group = c.benchmark_group("c3d_params");
    group.sample_size(10);
    for (name, bytes) in [("500kb", 500_000), ("2500kb", 2_500_000)] {
        let file = c3d_params_support::file(bytes);
        group.throughput(Throughput::Bytes(file.len() as u64));
        group.bench_function(format!("import_{name}_of_one_letter_groups"), |b| {
            b.iter(|| gait::import(black_box(&file), &options).unwrap())
        });
    }
    group.finish();
}

criterion_group!(benches, parameter_sections);
criterion_main!(benches);
