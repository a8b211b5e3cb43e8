//! A square plate stepped (or relaxed to equilibrium, `--static`) serially or distributed
//! over MPI ranks (feature `mpi`): the check that a distributed run is bit-identical to the
//! serial one (tests/mpi.rs) and the timing and halo measurements of docs/performance.md
//! ("Distributed runs").
//!
//! ```text
//! mpi_plate --serial [OPTIONS]                 # the serial Simulation, no MPI
//! mpirun -np 4 --oversubscribe mpi_plate [OPTIONS]
//!   --side N          (N+1)² particles (default 24)
//!   --steps S         explicit steps (default 100)
//!   --out FILE        displacements and directors as the bits of their f64 (hex), rank 0
//!   --no-consistency  skip the integration-consistent weights (set-up of large plates)
//!   --strain-gradient add the membrane strain-gradient energy (`SolverParams::strain_gradient`)
//!   --pressure-only   only the dead pressure (the timing runs: a suddenly applied point
//!                     force and edge moment on a fine plate fail the energy check)
//!   --viscosity       add the artificial viscosity (not distributed: the driver refuses)
//!   --symmetry        a symmetry plane at y = 0 (not distributed: the driver refuses)
//!   --vtu DIR         (distributed) each rank's piece DIR/plate_RANK.vtu, DIR/plate.pvtu
//!   --static L1,L2,.. instead of the steps, a quasi-static solve (FIRE, the defaults of
//!                     `QuasiStaticParams`) through the load factors L1, L2, ...
//!   --tolerance R     relative residual of the quasi-static solve (default 1e-5)
//!   --newton          the quasi-static solve by Newton (not distributed: refused)
//!   --budget S        step budget per level of the quasi-static solve; running out of it
//!                     is reported (steps, residual, wall) instead of failing (timing runs)
//! ```
//!
//! The plate: 1 × 1 m, t = 0.01 m, E = 1e6 Pa, ν = 0.3, ρ = 1, Morton-ordered particles,
//! clamped along `edge_x0`, a dead pressure, a consistent point force and a line moment on
//! `edge_x1`, the default hourglass control. Prints the particles, time per step
//! (measured over the steps after the first), the halo and bytes received per step, and
//! the resident memory (VmRSS) of every rank.

use std::io::Write;
use std::time::Instant;

use shellsph::nalgebra::Vector3;
use shellsph::prelude::*;
use shellsph::solve::DistributedSimulation;

struct Options {
    serial: bool,
    side: usize,
    steps: u64,
    out: Option<String>,
    consistency: bool,
    strain_gradient: bool,
    pressure_only: bool,
    viscosity: bool,
    symmetry: bool,
    vtu: Option<String>,
    levels: Option<Vec<f64>>,
    tolerance: f64,
    newton: bool,
    budget: Option<u64>,
}

fn options() -> std::result::Result<Options, String> {
    let mut o = Options {
        serial: false,
        side: 24,
        steps: 100,
        out: None,
        consistency: true,
        strain_gradient: false,
        pressure_only: false,
        viscosity: false,
        symmetry: false,
        vtu: None,
        levels: None,
        tolerance: 1e-5,
        newton: false,
        budget: None,
    };
    let mut args = std::env::args().skip(1);
    while let Some(a) = args.next() {
        let mut value = |name: &str| args.next().ok_or(format!("{name} needs a value"));
        match a.as_str() {
            "--serial" => o.serial = true,
            "--side" => {
                o.side = value("--side")?
                    .parse()
                    .map_err(|e| format!("--side: {e}"))?
            }
            "--steps" => {
                o.steps = value("--steps")?
                    .parse()
                    .map_err(|e| format!("--steps: {e}"))?
            }
            "--out" => o.out = Some(value("--out")?),
            "--no-consistency" => o.consistency = false,
            "--strain-gradient" => o.strain_gradient = true,
            "--pressure-only" => o.pressure_only = true,
            "--viscosity" => o.viscosity = true,
            "--symmetry" => o.symmetry = true,
            "--vtu" => o.vtu = Some(value("--vtu")?),
            "--static" => {
                let levels = value("--static")?
                    .split(',')
                    .map(|l| l.parse::<f64>().map_err(|e| format!("--static: {e}")))
                    .collect::<std::result::Result<Vec<_>, _>>()?;
                o.levels = Some(levels);
            }
            "--tolerance" => {
                o.tolerance = value("--tolerance")?
                    .parse()
                    .map_err(|e| format!("--tolerance: {e}"))?
            }
            "--newton" => o.newton = true,
            "--budget" => {
                o.budget = Some(
                    value("--budget")?
                        .parse()
                        .map_err(|e| format!("--budget: {e}"))?,
                )
            }
            other => return Err(format!("unknown argument `{other}`")),
        }
    }
    Ok(o)
}

fn model(o: &Options) -> Result<Simulation> {
    let cloud = shellsph::model::rectangle(1.0, 1.0, o.side, o.side)?;
    let cloud = cloud.renumbered(&shellsph::model::morton_order(&cloud.positions))?;
    let edge = cloud.set("edge_x1")?.clone();
    // a particle near (0.7, 0.4)
    let target = Vector3::new(0.7, 0.4, 0.0);
    let point = (0..cloud.len())
        .min_by(|&a, &b| {
            (cloud.positions[a] - target)
                .norm()
                .total_cmp(&(cloud.positions[b] - target).norm())
        })
        .unwrap_or(0);
    let mut builder = SimulationBuilder::new()
        .params(SolverParams {
            consistency: o.consistency,
            strain_gradient: o.strain_gradient,
            ..SolverParams::new()
        })
        .particles(cloud)
        .thickness(0.01)
        .material(SaintVenantKirchhoff::new(1.0e6, 0.3, 1.0)?)
        .constraint(Constraint::clamped("edge_x0"))
        .load(Load::DeadPressure {
            pressure: -1.0,
            particles: Particles::All,
            time_function: TimeFunction::Constant,
        });
    if o.viscosity {
        builder = builder.effect(ArtificialViscosity::new(1.0, 0.0)?);
    }
    if o.symmetry {
        builder = builder.symmetry_plane(Vector3::zeros(), Vector3::y());
    }
    if o.pressure_only {
        return builder.build();
    }
    builder
        .load(Load::PointForce {
            particle: point,
            force: Vector3::new(0.0, 0.0, 0.05),
            time_function: TimeFunction::Constant,
        })
        .load(Load::LineMoment {
            set: edge,
            moment_per_length: Vector3::new(0.0, 0.02, 0.0),
            time_function: TimeFunction::Constant,
        })
        .build()
}

/// CPU time of the calling thread \[s\] (Linux `/proc/thread-self/schedstat`; 0
/// elsewhere): the work of a rank, apart from the share of the cores other processes take.
fn thread_cpu_s() -> f64 {
    std::fs::read_to_string("/proc/thread-self/schedstat")
        .ok()
        .and_then(|s| {
            s.split_whitespace()
                .next()
                .and_then(|v| v.parse::<f64>().ok())
        })
        .map_or(0.0, |ns| ns * 1e-9)
}

/// Resident memory of this process \[kB\] (Linux `/proc/self/status`; 0 elsewhere).
fn vm_rss_kb() -> u64 {
    std::fs::read_to_string("/proc/self/status")
        .ok()
        .and_then(|s| {
            s.lines()
                .find(|l| l.starts_with("VmRSS:"))
                .and_then(|l| l.split_whitespace().nth(1).map(|v| v.parse().unwrap_or(0)))
        })
        .unwrap_or(0)
}

fn write_state(path: &str, u: &[Vector3<f64>], d: &[Vector3<f64>]) -> std::io::Result<()> {
    let mut f = std::io::BufWriter::new(std::fs::File::create(path)?);
    for (u, d) in u.iter().zip(d) {
        let b: Vec<String> = u
            .iter()
            .chain(d.iter())
            .map(|c| format!("{:016x}", c.to_bits()))
            .collect();
        writeln!(f, "{}", b.join(" "))?;
    }
    f.flush()
}

fn static_params(o: &Options) -> QuasiStaticParams {
    let mut p = QuasiStaticParams::new();
    p.tolerance = o.tolerance;
    if o.newton {
        p.solver = shellsph::solve::StaticSolver::Newton;
    }
    if let Some(b) = o.budget {
        p.max_steps_per_level = b;
    }
    p
}

/// The steps and the last residual of a solve; with a budget, running out of it is an
/// outcome (the levels converged before it, its steps and residual), not an error.
fn outcome(
    o: &Options,
    result: Result<Vec<LoadPathPoint>>,
    report: bool,
) -> std::result::Result<(Vec<LoadPathPoint>, u64, f64), String> {
    match result {
        Ok(path) => {
            let steps = path.iter().map(|p| p.steps).sum();
            let residual = path.last().map_or(f64::NAN, |p| p.residual);
            Ok((path, steps, residual))
        }
        Err(ShellError::NotConverged {
            load_factor,
            steps,
            residual,
            ..
        }) if o.budget.is_some() => {
            if report {
                println!(
                    "level {load_factor} ran out of its budget: {steps} steps, residual {residual:.3e}"
                );
            }
            Ok((Vec::new(), steps, residual))
        }
        Err(e) => Err(e.to_string()),
    }
}

fn print_levels(path: &[LoadPathPoint]) {
    for p in path {
        println!(
            "level {} steps {} residual {:.3e} kinetic {:.3e} strain {:.6e}",
            p.load_factor, p.steps, p.residual, p.kinetic_energy, p.strain_energy
        );
    }
}

/// The quasi-static solve, serial.
fn serial_static(o: &Options, levels: &[f64]) -> std::result::Result<(), String> {
    let mut sim = model(o).map_err(|e| e.to_string())?;
    let t = Instant::now();
    let result = shellsph::solve::solve(&mut sim, levels, &static_params(o), |_, _| {
        Ok(std::ops::ControlFlow::Continue(()))
    });
    let wall = t.elapsed().as_secs_f64();
    let (path, steps, residual) = outcome(o, result, true)?;
    print_levels(&path);
    println!(
        "serial particles {} static steps {steps} residual {residual:.3e} wall {wall:.3} s",
        sim.len(),
    );
    if let Some(out) = &o.out {
        let d = sim.directors().to_vec();
        write_state(out, &sim.displacements(), &d).map_err(|e| e.to_string())?;
    }
    Ok(())
}

/// The quasi-static solve, distributed: rank 0 prints the levels, every rank its line.
fn distributed_static(
    o: &Options,
    levels: &[f64],
    run: &mut DistributedSimulation,
    world: &mpi::topology::SimpleCommunicator,
) -> std::result::Result<(), String> {
    use mpi::traits::*;
    let (b0, r0, e0) = (run.bytes_received(), run.reduction_bytes(), run.exchanges());
    world.barrier();
    let t = Instant::now();
    let result = run.solve(levels, &static_params(o), |_, _| {
        Ok(std::ops::ControlFlow::Continue(()))
    });
    world.barrier();
    let wall = t.elapsed().as_secs_f64();
    let (path, steps, residual) = outcome(o, result, run.rank() == 0)?;
    let per = steps.max(1) as f64;
    let line = format!(
        "rank {} of {} owned {} static steps {steps} residual {residual:.3e} halo bytes received/step {:.0} in {:.2} exchanges reduction bytes received/step {:.0}",
        run.rank(),
        run.ranks(),
        run.owned().len(),
        (run.bytes_received() - b0) as f64 / per,
        (run.exchanges() - e0) as f64 / per,
        (run.reduction_bytes() - r0) as f64 / per,
    );
    if run.rank() == 0 {
        print_levels(&path);
        println!(
            "ranks {} particles {} static steps {steps} wall {wall:.3} s",
            run.ranks(),
            run.local().len()
        );
        println!("{line}");
        for r in 1..run.ranks() {
            let (msg, _) = world.process_at_rank(r as i32).receive_vec::<u8>();
            println!("{}", String::from_utf8_lossy(&msg));
        }
    } else {
        world.process_at_rank(0).send(line.as_bytes());
    }
    let state = run.gather_state();
    if let (Some((u, d)), Some(path)) = (state, &o.out) {
        write_state(path, &u, &d).map_err(|e| e.to_string())?;
    }
    Ok(())
}

fn run() -> std::result::Result<(), String> {
    let o = options()?;
    if let (true, Some(levels)) = (o.serial, &o.levels) {
        return serial_static(&o, levels);
    }
    if o.serial {
        let t0 = Instant::now();
        let mut sim = model(&o).map_err(|e| e.to_string())?;
        let setup = t0.elapsed().as_secs_f64();
        sim.step().map_err(|e| e.to_string())?;
        let (t1, c1) = (Instant::now(), thread_cpu_s());
        sim.run_steps(o.steps.saturating_sub(1))
            .map_err(|e| e.to_string())?;
        let timed = o.steps.saturating_sub(1).max(1) as f64;
        let per_step = t1.elapsed().as_secs_f64() / timed;
        let cpu = (thread_cpu_s() - c1) / timed;
        println!(
            "serial particles {} steps {} setup {setup:.2} s time/step {:.3} ms CPU/step {:.3} ms VmRSS {} kB",
            sim.len(),
            sim.steps(),
            per_step * 1e3,
            cpu * 1e3,
            vm_rss_kb()
        );
        if let Some(path) = &o.out {
            let d = sim.directors().to_vec();
            write_state(path, &sim.displacements(), &d).map_err(|e| e.to_string())?;
        }
        return Ok(());
    }
    let universe = mpi::initialize().ok_or("MPI was initialised already")?;
    let world = universe.world();
    use mpi::traits::*;
    let t0 = Instant::now();
    let sim = model(&o).map_err(|e| e.to_string())?;
    let setup = t0.elapsed().as_secs_f64();
    let mut run = DistributedSimulation::new(sim, world.duplicate()).map_err(|e| e.to_string())?;
    if let Some(levels) = &o.levels {
        return distributed_static(&o, levels, &mut run, &world);
    }
    run.step().map_err(|e| e.to_string())?;
    let (b0, e0) = (run.bytes_received(), run.exchanges());
    world.barrier();
    let (t1, c1) = (Instant::now(), thread_cpu_s());
    run.run_steps(o.steps.saturating_sub(1))
        .map_err(|e| e.to_string())?;
    let cpu = thread_cpu_s() - c1;
    world.barrier();
    let timed = o.steps.saturating_sub(1).max(1);
    let per_step = t1.elapsed().as_secs_f64() / timed as f64;
    let cpu = cpu / timed as f64;
    let bytes = (run.bytes_received() - b0) as f64 / timed as f64;
    let exchanges = (run.exchanges() - e0) as f64 / timed as f64;
    // one line per rank, in rank order
    let line = format!(
        "rank {} of {} particles {} owned {} halo {} ({:.2} % of owned) bytes received/step {bytes:.0} in {exchanges:.0} exchanges CPU/step {:.3} ms VmRSS {} kB",
        run.rank(),
        run.ranks(),
        run.local().len(),
        run.owned().len(),
        run.decomposition().halo(run.rank()).len(),
        100.0 * run.decomposition().halo(run.rank()).len() as f64 / run.owned().len() as f64,
        cpu * 1e3,
        vm_rss_kb()
    );
    if run.rank() == 0 {
        println!(
            "ranks {} particles {} steps {} setup {setup:.2} s time/step {:.3} ms",
            run.ranks(),
            run.local().len(),
            run.steps(),
            per_step * 1e3
        );
        println!("{line}");
        for r in 1..run.ranks() {
            let (msg, _) = world.process_at_rank(r as i32).receive_vec::<u8>();
            println!("{}", String::from_utf8_lossy(&msg));
        }
    } else {
        world.process_at_rank(0).send(line.as_bytes());
    }
    if let Some(dir) = &o.vtu {
        shellsph::output::write_distributed_vtu(&run, dir, "plate").map_err(|e| e.to_string())?;
    }
    let state = run.gather_state();
    if let (Some((u, d)), Some(path)) = (state, &o.out) {
        write_state(path, &u, &d).map_err(|e| e.to_string())?;
    }
    Ok(())
}

fn main() {
    if let Err(e) = run() {
        eprintln!("mpi_plate: {e}");
        std::process::exit(1);
    }
}
