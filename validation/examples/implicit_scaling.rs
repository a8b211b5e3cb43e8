//! Cost of the implicit static solver against particle count: a clamped square plate
//! under a small uniform pressure (one linear level, Newton at the defaults), `n × n`
//! intervals for each `n` given. Prints a markdown row per size: particles, free DOFs,
//! nonzeros of the tangent (after its pattern has grown to the stabilisation's three
//! hops) and per row, the first and a later assembly \[s\], and for the solve: Newton
//! iterations, factorisations, assembly and factorisation time \[s\], wall \[s\], and the
//! peak resident set of the process so far (VmHWM, Linux; run one size per process for the
//! peak of that size). With `--iterative` each Newton step is solved by IC(0)-preconditioned
//! GMRES ([`LinearSolver::Iterative`], tolerance 1e-8) instead of the direct
//! factorisation; the Krylov iterations are printed too, and the deflection at the
//! centre so that the two solvers' answers can be compared. See docs/quasistatic.md.
//!
//! ```text
//! cargo run --release --example implicit_scaling -- 20 30 40
//! cargo run --release --example implicit_scaling -- 20 30 40 --iterative
//! ```

use shellsph::prelude::*;
use shellsph::solve::{Implicit, LinearSolver, StaticSolver};

fn main() -> Result<()> {
    let iterative = std::env::args().any(|a| a == "--iterative");
    println!(
        "| particles | DOFs | nonzeros | per row | first assembly [s] | assembly [s] | iterations | factorisations | Krylov iterations | assembly total [s] | factorisation (or IC(0) + GMRES) [s] | wall [s] | peak RSS [MB] | w_centre |"
    );
    println!("|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|");
    for n in std::env::args()
        .skip(1)
        .filter_map(|a| a.parse::<usize>().ok())
    {
        let cloud = shellsph::model::rectangle(1.0, 1.0, n, n)?;
        let edges = cloud.indices("boundary")?.to_vec();
        let build = || {
            SimulationBuilder::new()
                .particles(cloud.clone())
                .thickness(0.01)
                .material(
                    SaintVenantKirchhoff::builder()
                        .youngs_modulus(1e6)
                        .poisson_ratio(0.3)
                        .density(1.0)
                        .build()?,
                )
                .constraint(Constraint::clamped(edges.clone()))
                .load(Load::DeadPressure {
                    pressure: -1e-4,
                    particles: Particles::All,
                    time_function: TimeFunction::Constant,
                })
                .build()
        };
        let mut sim = build()?;
        let mut imp = Implicit::new(&mut sim)?;
        let v = vec![1.0; imp.ndof()];
        let t0 = std::time::Instant::now();
        imp.tangent_times(&sim, &v)?;
        let first = t0.elapsed().as_secs_f64();
        imp.tangent_times(&sim, &v)?;
        let later = t0.elapsed().as_secs_f64() - first;
        let (ndof, nnz) = (imp.ndof(), imp.nnz());
        let mut sim = build()?;
        let mut q = QuasiStaticParams {
            solver: StaticSolver::Newton,
            ..QuasiStaticParams::new()
        };
        if iterative {
            q.newton.linear_solver = LinearSolver::iterative();
        }
        let centre = cloud
            .nearest(nalgebra::Vector3::new(0.5, 0.5, 0.0))
            .expect("a plate has particles");
        let t = std::time::Instant::now();
        let p = solve(&mut sim, &[1.0], &q, keep_going)?;
        let c = &p[0].cost;
        println!(
            "| {} | {} | {} | {:.0} | {:.2} | {:.2} | {} | {} | {} | {:.2} | {:.2} | {:.2} | {:.0} | {:.6e} |",
            sim.len(),
            ndof,
            nnz,
            nnz as f64 / ndof as f64,
            first,
            later,
            c.iterations,
            c.factorisations,
            c.krylov_iterations,
            c.assembly_s,
            c.factor_s,
            t.elapsed().as_secs_f64(),
            shellsph_validation::process_memory("VmHWM:").unwrap_or(f64::NAN) / 1e6,
            sim.displacement(centre)?.z
        );
    }
    Ok(())
}
