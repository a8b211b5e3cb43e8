//! Cost of one explicit step on a clamped elastic plate (Wendland C2, h/dp = 1.3, exact
//! through-thickness integration, symmetric form: the defaults), and of its parts: the stress pass, the force pass and the
//! integrator. Sizes 10k, 40k, 160k and 1M particles; the 1M case is skipped in test mode
//! (`cargo test --benches`, where cargo does not pass `--bench`) to keep that fast.
//!
//! Run: `cargo bench --features rayon --bench step` (serial and `Parallelism::Rayon`).

use criterion::{BenchmarkId, Criterion, Throughput, criterion_group, criterion_main};
use shellsph::prelude::*;

mod common;

/// A `side × side`-interval clamped square plate (`(side+1)²` particles) under a dead
/// pressure, with the default solver and the given parallelism.
fn plate(side: usize, par: Parallelism) -> Simulation {
    plate_with(
        side,
        SolverParams {
            parallelism: par,
            ..SolverParams::new()
        },
    )
}

/// The plate of [`plate`] with the given solver parameters.
fn plate_with(side: usize, params: SolverParams) -> Simulation {
    let mut sim = common::cantilever_plate(side)
        .params(params)
        .load(Load::DeadPressure {
            pressure: -1.0,
            particles: Particles::All,
            time_function: TimeFunction::Constant,
        })
        .build()
        .expect("plate simulation");
    // a few steps so that the state is deformed (non-trivial rotations and stresses)
    sim.run_steps(5).expect("warm-up steps");
    sim
}

fn test_mode() -> bool {
    !std::env::args().any(|a| a == "--bench")
}

fn parallelisms() -> Vec<(&'static str, Parallelism)> {
    #[allow(unused_mut)]
    let mut v = vec![("serial", Parallelism::Serial)];
    #[cfg(feature = "rayon")]
    v.push(("rayon", Parallelism::Rayon));
    v
}

fn sides() -> Vec<usize> {
    // (side+1)² ≈ 10k, 40k, 160k, 1M particles
    if test_mode() {
        vec![99, 199]
    } else {
        vec![99, 199, 399, 999]
    }
}

fn bench_step(c: &mut Criterion) {
    let mut group = c.benchmark_group("step");
    group.sample_size(10);
    for side in sides() {
        for (name, par) in parallelisms() {
            let n = (side + 1) * (side + 1);
            group.throughput(Throughput::Elements(n as u64));
            // built inside the closure: only when the benchmark is selected
            group.bench_function(BenchmarkId::new(name, n), |b| {
                let mut sim = plate(side, par);
                b.iter(|| sim.step().expect("step"))
            });
        }
    }
    group.finish();
}

fn bench_parts(c: &mut Criterion) {
    let mut group = c.benchmark_group("parts_40k");
    group.sample_size(10);
    for (name, par) in parallelisms() {
        let mut sim = plate(199, par);
        group.throughput(Throughput::Elements(sim.len() as u64));
        group.bench_function(BenchmarkId::new("stress_pass", name), |b| {
            b.iter(|| sim.stress_pass_now())
        });
        sim.stress_pass_now();
        group.bench_function(BenchmarkId::new("force_pass", name), |b| {
            b.iter(|| sim.force_pass_now())
        });
        sim.evaluate_forces_now();
        group.bench_function(BenchmarkId::new("all_forces", name), |b| {
            b.iter(|| sim.evaluate_forces_now())
        });
        group.bench_function(BenchmarkId::new("integrator", name), |b| {
            b.iter(|| sim.integrate_now())
        });
    }
    group.finish();
}

/// The stress pass at 40k particles with each through-thickness integration (serial):
/// 0 = exact closed form, 1–5 Gauss points.
fn bench_integration(c: &mut Criterion) {
    let mut group = c.benchmark_group("stress_pass_40k");
    group.sample_size(10);
    for g in [0, 2, 3, 5] {
        let mut sim = plate_with(
            199,
            SolverParams {
                gauss_points: g,
                ..SolverParams::new()
            },
        );
        group.throughput(Throughput::Elements(sim.len() as u64));
        group.bench_function(BenchmarkId::new("gauss_points", g), |b| {
            b.iter(|| sim.stress_pass_now())
        });
    }
    group.finish();
}

criterion_group!(benches, bench_step, bench_parts, bench_integration);
criterion_main!(benches);
