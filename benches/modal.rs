//! Cost of `solve::natural_modes`: the six lowest modes of a cantilever plate (clamped
//! along one edge, `t/a = 0.01`) of 625 and 2,401 particles (only 625 in test mode,
//! `cargo test --benches`, where cargo does not pass `--bench`). Each iteration builds the
//! tangent, factorises `K − σM` once and runs the subspace iteration.
//!
//! Run: `cargo bench --bench modal`.

use criterion::{BenchmarkId, Criterion, Throughput, criterion_group, criterion_main};
use shellsph::prelude::*;
use shellsph::solve::{ModalParams, natural_modes};

mod common;

fn build(side: usize) -> Simulation {
    common::cantilever_plate(side)
        .build()
        .expect("plate simulation")
}

fn bench_modal(c: &mut Criterion) {
    let test_mode = !std::env::args().any(|a| a == "--bench");
    let sides: &[usize] = if test_mode { &[24] } else { &[24, 48] };
    let mut group = c.benchmark_group("natural_modes");
    group.sample_size(10);
    for &side in sides {
        let n = (side + 1) * (side + 1);
        let mut sim = build(side);
        group.throughput(Throughput::Elements(n as u64));
        group.bench_with_input(BenchmarkId::new("six_modes", n), &side, |b, _| {
            b.iter(|| {
                natural_modes(&mut sim, &ModalParams::new())
                    .expect("modes")
                    .modes
                    .len()
            })
        });
    }
    group.finish();
}

criterion_group!(benches, bench_modal);
criterion_main!(benches);
