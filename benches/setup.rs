//! Cost of the one-off set-up: neighbour search, CSPM correction and reference metric
//! (`SimulationBuilder::build`) for plates of 10k, 40k and 160k particles (only 10k in test mode,
//! `cargo test --benches`, where cargo does not pass `--bench`).
//!
//! Run: `cargo bench --bench setup`.

use criterion::{BenchmarkId, Criterion, Throughput, criterion_group, criterion_main};
use shellsph::prelude::*;

mod common;

fn build(side: usize) -> Simulation {
    common::cantilever_plate(side)
        .build()
        .expect("plate simulation")
}

fn bench_setup(c: &mut Criterion) {
    let test_mode = !std::env::args().any(|a| a == "--bench");
    let sides: &[usize] = if test_mode { &[99] } else { &[99, 199, 399] };
    let mut group = c.benchmark_group("setup");
    group.sample_size(10);
    for &side in sides {
        let n = (side + 1) * (side + 1);
        group.throughput(Throughput::Elements(n as u64));
        group.bench_with_input(BenchmarkId::new("build", n), &side, |b, &s| {
            b.iter(|| build(s))
        });
    }
    group.finish();
}

criterion_group!(benches, bench_setup);
criterion_main!(benches);
