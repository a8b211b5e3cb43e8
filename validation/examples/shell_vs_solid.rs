//! The shell against the 3-D continuum solid at equal accuracy (issue 12). Static cases,
//! both methods solved by Newton (the shell's [`shellsph::solve::StaticSolver::Newton`],
//! the solid's [`shellsph::solve::SolidNewton`]): the cantilever strip of BENCHMARKS.md
//! 1.1 under a small tip load (`P = 0.04`), Sze 3.1 at `Pmax = 4`, the SSSS plate
//! (`t/a = 0.02`, uniform pressure); optionally the strip's first frequency (1.6,
//! explicit, `--cases frequency`, solid levels `--frequency 3x70x7,3x100x10`). Error against the reference, particles, Newton
//! iterations / factorisations, wall time, peak memory, the explicit critical time
//! steps; the cost ratio at equal error interpolated along each method's error–wall
//! curve (log–log), and an SVG plot of error against wall time
//! (docs/img/shell_vs_solid.svg).
//!
//! ```sh
//! cargo run --release --example shell_vs_solid -- --write   # the report's runs, rewrites docs/accuracy.md's section
//! cargo run --release --example shell_vs_solid -- --cases small --solid 3x100x10
//! cargo run --release --example shell_vs_solid -- --cases frequency --quick   # shell r = 0.5, solid 3x70x7
//! ```

use std::time::Instant;

use shellsph::error::Result;
use shellsph::model::{Constraint, rectangle, rectangle_with_spacing};
use shellsph::shell::SaintVenantKirchhoff;
use shellsph::solve::{SimulationBuilder, StaticSolver};
use shellsph_validation::plates::ssss_uniform;
use shellsph_validation::solid::{
    SolidRun, SolidStaticRun, solid_ssss_plate, solid_strip_frequency, solid_strip_newton,
};
use shellsph_validation::strips::{cantilever_frequency, cantilever_small_load, sze_end_shear};
use shellsph_validation::{CaseOptions, Measurement, process_memory};

const BEGIN: &str = "<!-- shell-vs-solid:begin (written by `cargo run --release --example shell_vs_solid -- --write`) -->";
const END: &str = "<!-- shell-vs-solid:end -->";

/// One row of either method.
#[derive(Clone)]
struct Row {
    method: String,
    resolution: String,
    error: f64,
    particles: usize,
    /// Newton iterations / factorisations (static) or explicit steps (dynamic)
    cost: String,
    /// the explicit time step (critical × the builder's safety) [s]
    dt: f64,
    wall: f64,
    /// peak resident memory of the process so far [MB]
    memory: Option<f64>,
}

/// The shell's explicit time step (the builder's safety × critical step) on a
/// rectangle `lx × ly` with spacing `dp`, thickness `t`, clamped along `edge_x0`.
fn shell_time_step(lx: f64, ly: f64, dp: f64, t: f64, e: f64, nu: f64, rho: f64) -> Result<f64> {
    let cloud = rectangle_with_spacing(lx, ly, dp)?;
    let root = cloud.indices("edge_x0")?.to_vec();
    let sim = SimulationBuilder::new()
        .particles(cloud)
        .thickness(t)
        .material(SaintVenantKirchhoff::new(e, nu, rho)?)
        .constraint(Constraint::clamped(root))
        .build()?;
    Ok(sim.time_step())
}

fn mem() -> Option<f64> {
    process_memory("VmHWM:").map(|b| b / 1e6)
}

fn shell_row(m: &Measurement, resolution: String, dt: f64) -> Row {
    Row {
        method: "shell".into(),
        resolution,
        error: m.rel_error(),
        particles: m.particles,
        cost: format!("{} / {}", m.cost.iterations, m.cost.factorisations),
        dt,
        wall: m.wall_s,
        memory: mem(),
    }
}

fn solid_static_row(s: &SolidStaticRun) -> Row {
    let r = &s.report;
    println!(
        "  solid {} layers {} x {}: {} dofs, {} nonzeros; {} increments, {} cut-backs, {} iterations, {} factorisations ({} Cholesky), {} GMRES iterations, {} inexact solves, {} force evaluations; tangent {:.2} s, linear {:.2} s, solve {:.2} s; last correction {:.1e}, residuals {}",
        s.layers,
        s.intervals.0,
        s.intervals.1,
        s.dofs,
        s.nonzeros,
        r.increments,
        r.cutbacks,
        r.iterations,
        r.factorisations,
        r.cholesky,
        r.gmres_iterations,
        r.inexact_solves,
        r.force_evaluations,
        r.tangent_s,
        r.linear_s,
        r.wall_s,
        r.correction,
        r.history
            .iter()
            .map(|x| format!("{x:.1e}"))
            .collect::<Vec<_>>()
            .join(" ")
    );
    Row {
        method: "solid".into(),
        resolution: format!("{} layers, {} x {}", s.layers, s.intervals.0, s.intervals.1),
        error: s.rel_error(),
        particles: s.particles,
        cost: format!("{} / {}", s.report.iterations, s.report.factorisations),
        dt: 0.8 * s.critical_time_step,
        wall: s.wall_s,
        memory: s.peak_memory.map(|b| b / 1e6),
    }
}

fn solid_dynamic_row(s: &SolidRun, nx: usize, ny: usize) -> Row {
    Row {
        method: "solid".into(),
        resolution: format!("{} layers, {nx} x {ny}", s.layers),
        error: s.rel_error(),
        particles: s.particles,
        cost: format!("{} steps", s.steps),
        dt: s.time_step,
        wall: s.wall_s,
        memory: mem(),
    }
}

/// Wall time at `|error| = target` by log–log interpolation between the two rows whose
/// errors bracket it; `None` outside the measured range.
fn wall_at(rows: &[Row], target: f64) -> Option<f64> {
    let mut pts: Vec<(f64, f64)> = rows
        .iter()
        .filter(|r| r.error.is_finite() && r.error != 0.0)
        .map(|r| (r.error.abs().ln(), r.wall.ln()))
        .collect();
    pts.sort_by(|a, b| b.0.total_cmp(&a.0));
    let t = target.ln();
    pts.windows(2).find_map(|w| {
        let ((e0, w0), (e1, w1)) = (w[0], w[1]);
        (t <= e0 && t >= e1 && e0 != e1).then(|| (w0 + (w1 - w0) * (t - e0) / (e1 - e0)).exp())
    })
}

fn table<'a>(title: &str, rows: impl Iterator<Item = &'a Row>) -> String {
    let mut s = format!(
        "\n**{title}**\n\n| method | resolution | error | particles | Newton it. / fact. (or steps) | explicit Δt [s] | wall [s] | peak RSS [MB] |\n|---|---|---|---|---|---|---|---|\n"
    );
    for r in rows {
        s += &format!(
            "| {} | {} | {:+.3} % | {} | {} | {:.3e} | {:.2} | {} |\n",
            r.method,
            r.resolution,
            100.0 * r.error,
            r.particles,
            r.cost,
            r.dt,
            r.wall,
            r.memory.map_or("–".into(), |m| format!("{m:.0}")),
        );
    }
    s
}

/// For every solid row, the shell's wall time at the same |error| and the ratio; the
/// cheapest shell run that is at least as accurate when the error is outside the shell's
/// curve.
fn ratios(shell: &[Row], solid: &[Row], case: &str, notes: &mut Vec<String>) -> String {
    let mut s = String::from(
        "\n| solid run | solid error | solid wall [s] | shell wall at that error [s] | cost ratio solid / shell |\n|---|---|---|---|---|\n",
    );
    for r in solid {
        let w = wall_at(shell, r.error.abs());
        let better: Vec<&Row> = shell
            .iter()
            .filter(|s| s.error.abs() <= r.error.abs())
            .collect();
        let best = better.iter().map(|s| s.wall).fold(f64::INFINITY, f64::min);
        let (at, ratio) = match w {
            Some(w) => (
                format!("{w:.3} (interpolated)"),
                format!("{:.0}", r.wall / w),
            ),
            None if best.is_finite() => (
                format!("the cheapest shell run at least as accurate: {best:.2}"),
                format!("≥ {:.0}", r.wall / best),
            ),
            None => (
                "every shell run is less accurate".into(),
                "– (the solid is more accurate)".into(),
            ),
        };
        s += &format!(
            "| {} | {:+.3} % | {:.2} | {at} | {ratio} |\n",
            r.resolution,
            100.0 * r.error,
            r.wall,
        );
        notes.push(format!(
            "{case}, solid {} ({:+.2} %): {ratio}",
            r.resolution,
            100.0 * r.error
        ));
    }
    s
}

/// A log–log plot of |error| against wall time, one polyline per (case, method).
fn plot(curves: &[(String, Vec<Row>, Vec<Row>)]) -> String {
    let (w, h, m) = (760.0, 520.0, 70.0);
    let pts: Vec<(f64, f64)> = curves
        .iter()
        .flat_map(|(_, a, b)| a.iter().chain(b))
        .filter(|r| r.error.is_finite() && r.error != 0.0 && r.wall > 0.0)
        .map(|r| (r.wall.log10(), (100.0 * r.error.abs()).log10()))
        .collect();
    let fl = |v: f64| v.floor();
    let ce = |v: f64| v.ceil();
    let x0 = fl(pts.iter().map(|p| p.0).fold(f64::INFINITY, f64::min));
    let x1 = ce(pts.iter().map(|p| p.0).fold(f64::NEG_INFINITY, f64::max)).max(x0 + 1.0);
    let y0 = fl(pts.iter().map(|p| p.1).fold(f64::INFINITY, f64::min));
    let y1 = ce(pts.iter().map(|p| p.1).fold(f64::NEG_INFINITY, f64::max)).max(y0 + 1.0);
    let sx = |x: f64| m + (x - x0) / (x1 - x0) * (w - 2.0 * m);
    let sy = |y: f64| h - m - (y - y0) / (y1 - y0) * (h - 2.0 * m);
    let mut s = format!(
        "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"{w}\" height=\"{h}\" font-family=\"sans-serif\" font-size=\"12\">\n<rect width=\"100%\" height=\"100%\" fill=\"white\"/>\n"
    );
    s += &format!(
        "<rect x=\"{m}\" y=\"{m}\" width=\"{}\" height=\"{}\" fill=\"none\" stroke=\"black\"/>\n",
        w - 2.0 * m,
        h - 2.0 * m
    );
    for d in (x0 as i32)..=(x1 as i32) {
        let x = sx(d as f64);
        s += &format!(
            "<line x1=\"{x}\" y1=\"{m}\" x2=\"{x}\" y2=\"{}\" stroke=\"#ddd\"/><text x=\"{x}\" y=\"{}\" text-anchor=\"middle\">1e{d}</text>\n",
            h - m,
            h - m + 16.0
        );
    }
    for d in (y0 as i32)..=(y1 as i32) {
        let y = sy(d as f64);
        s += &format!(
            "<line x1=\"{m}\" y1=\"{y}\" x2=\"{}\" y2=\"{y}\" stroke=\"#ddd\"/><text x=\"{}\" y=\"{}\" text-anchor=\"end\">1e{d} %</text>\n",
            w - m,
            m - 6.0,
            y + 4.0
        );
    }
    s += &format!(
        "<text x=\"{}\" y=\"{}\" text-anchor=\"middle\">wall time [s]</text>\n",
        w / 2.0,
        h - 20.0
    );
    s += &format!(
        "<text x=\"16\" y=\"{}\" transform=\"rotate(-90 16 {})\" text-anchor=\"middle\">|error| [%]</text>\n",
        h / 2.0,
        h / 2.0
    );
    let colours = ["#1f77b4", "#d62728", "#2ca02c", "#9467bd"];
    for (k, (name, shell, solid)) in curves.iter().enumerate() {
        let c = colours[k % colours.len()];
        for (rows, dash, marker) in [(shell, "", "circle"), (solid, "6,4", "rect")] {
            let p: Vec<(f64, f64)> = rows
                .iter()
                .filter(|r| r.error.is_finite() && r.error != 0.0 && r.wall > 0.0)
                .map(|r| (sx(r.wall.log10()), sy((100.0 * r.error.abs()).log10())))
                .collect();
            let line: Vec<String> = p.iter().map(|(x, y)| format!("{x:.1},{y:.1}")).collect();
            s += &format!(
                "<polyline points=\"{}\" fill=\"none\" stroke=\"{c}\" stroke-dasharray=\"{dash}\"/>\n",
                line.join(" ")
            );
            for (x, y) in p {
                s += &if marker == "circle" {
                    format!("<circle cx=\"{x:.1}\" cy=\"{y:.1}\" r=\"4\" fill=\"{c}\"/>\n")
                } else {
                    format!(
                        "<rect x=\"{:.1}\" y=\"{:.1}\" width=\"8\" height=\"8\" fill=\"none\" stroke=\"{c}\"/>\n",
                        x - 4.0,
                        y - 4.0
                    )
                };
            }
        }
        s += &format!(
            "<text x=\"{}\" y=\"{}\" fill=\"{c}\">{name}: shell ● solid □</text>\n",
            m + 10.0,
            m + 18.0 + 16.0 * k as f64
        );
    }
    s + "</svg>\n"
}

fn parse_levels(v: &str) -> Vec<(usize, usize, usize)> {
    v.split(',')
        .filter_map(|l| {
            let v: Vec<usize> = l.split('x').filter_map(|x| x.parse().ok()).collect();
            (v.len() == 3).then(|| (v[0], v[1], v[2]))
        })
        .collect()
}

fn main() -> Result<()> {
    let args: Vec<String> = std::env::args().collect();
    let quick = args.iter().any(|a| a == "--quick");
    let write = args.iter().any(|a| a == "--write");
    let arg = |name: &str| {
        args.iter()
            .position(|a| a == name)
            .and_then(|k| args.get(k + 1))
            .cloned()
    };
    let start = Instant::now();
    let mut opts = CaseOptions::new();
    opts.quasi_static.solver = StaticSolver::Newton;
    let cases = arg("--cases").unwrap_or_else(|| "small,sze,ssss".into());
    let has = |c: &str| cases.split(',').any(|x| x == c);
    // (layers, nx, ny) of the solid strip: in-plane spacing at most 4.3 times the layer
    // spacing (the neighbour search's support check)
    let strip_levels = parse_levels(&arg("--solid").unwrap_or_else(|| "3x100x10,4x100x10".into()));
    let sze_levels = parse_levels(&arg("--sze").unwrap_or_else(|| "3x100x10".into()));
    let plate_levels: Vec<usize> = arg("--plate")
        .unwrap_or_else(|| "20,34".into())
        .split(',')
        .filter_map(|v| v.parse().ok())
        .collect();
    // the solid strip of the frequency run (explicit: its cost is its step count, set by
    // the layer spacing, times its particle count)
    let frequency_levels = parse_levels(
        &arg("--frequency")
            .unwrap_or_else(|| if quick { "3x70x7" } else { "3x70x7,3x100x10" }.into()),
    );
    let sze_increments: usize = arg("--sze-increments")
        .and_then(|v| v.parse().ok())
        .unwrap_or(2);
    let mut out = String::new();
    let mut curves: Vec<(String, Vec<Row>, Vec<Row>)> = Vec::new();
    let mut notes: Vec<String> = Vec::new();
    let say = |r: &Row, what: &str| {
        println!(
            "{what} {} {}: error {:+.4e}, {} particles, {}, dt {:.3e}, {:.2} s, {:?} MB",
            r.method, r.resolution, r.error, r.particles, r.cost, r.dt, r.wall, r.memory
        )
    };
    let dt_note = |shell: &[Row], solid: &[Row]| {
        let mut s = String::new();
        if let (Some(a), Some(b)) = (shell.first(), solid.first()) {
            s += &format!(
                "\nExplicit time steps: shell {:.3e} s ({}) against solid {:.3e} s ({}), ratio {:.1}.\n",
                a.dt,
                a.resolution,
                b.dt,
                b.resolution,
                a.dt / b.dt
            );
        }
        s
    };
    if has("small") {
        let mut shell = Vec::new();
        for r in [0.5, 1.0, 2.0] {
            let m = cantilever_small_load(&opts.refined(r))?;
            let dt = shell_time_step(10.0, 1.0, 0.2 / r, 0.1, 1.2e6, 0.0, 1.0)?;
            let row = shell_row(&m[0], format!("dp = {:.3}", 0.2 / r), dt);
            say(&row, "small");
            shell.push(row);
        }
        let mut solid = Vec::new();
        for &(l, nx, ny) in &strip_levels {
            match solid_strip_newton(l, nx, ny, false, 1) {
                Ok(v) => {
                    let row = solid_static_row(&v[0]);
                    say(&row, "small");
                    solid.push(row);
                }
                Err(e) => println!("small solid {l}x{nx}x{ny}: failed: {e}"),
            }
        }
        out += &table(
            "Cantilever strip (BENCHMARKS 1.1), small tip load P = 0.04: tip deflection against the Timoshenko beam",
            shell.iter().chain(&solid),
        );
        out += &ratios(&shell, &solid, "strip P = 0.04", &mut notes);
        out += &dt_note(&shell, &solid);
        curves.push(("strip P = 0.04".into(), shell, solid));
    }
    if has("sze") {
        let mut shell = Vec::new();
        for r in [0.5, 1.0] {
            let m = sze_end_shear(&opts.refined(r))?;
            let w: Vec<&Measurement> = m
                .iter()
                .filter(|m| m.quantity.starts_with("W_tip"))
                .collect();
            // the wall time of the whole path to Pmax
            let wall: f64 = w.iter().map(|m| m.wall_s).sum();
            let last = w.last().copied().cloned();
            if let Some(mut last) = last {
                last.wall_s = wall;
                let it: u64 = w.iter().map(|m| m.cost.iterations).sum();
                let fa: u64 = w.iter().map(|m| m.cost.factorisations).sum();
                last.cost.iterations = it;
                last.cost.factorisations = fa;
                let dt = shell_time_step(10.0, 1.0, 0.2 / r, 0.1, 1.2e6, 0.0, 1.0)?;
                let row = shell_row(&last, format!("dp = {:.3}", 0.2 / r), dt);
                say(&row, "sze");
                shell.push(row);
            }
        }
        let mut solid = Vec::new();
        for &(l, nx, ny) in &sze_levels {
            match solid_strip_newton(l, nx, ny, true, sze_increments) {
                Ok(v) => {
                    let w: Vec<&SolidStaticRun> =
                        v.iter().filter(|r| r.case.contains("W_tip")).collect();
                    for r in &v {
                        println!(
                            "sze solid {}: {:.4} against {:.4} ({:+.3} %)",
                            r.case,
                            r.measured,
                            r.reference,
                            100.0 * r.rel_error()
                        );
                    }
                    if let Some(&last) = w.last() {
                        let mut last = last.clone();
                        last.wall_s = w.iter().map(|r| r.wall_s).sum();
                        // the whole path's Newton counts (each level is one solve)
                        last.report.iterations = w.iter().map(|r| r.report.iterations).sum();
                        last.report.factorisations =
                            w.iter().map(|r| r.report.factorisations).sum();
                        let row = solid_static_row(&last);
                        say(&row, "sze");
                        solid.push(row);
                    }
                }
                Err(e) => println!("sze solid {l}x{nx}x{ny}: failed: {e}"),
            }
        }
        out += &table(
            &format!(
                "Sze 3.1, end shear to Pmax = 4 (levels 0.25, 0.5, 1; solid {sze_increments} increments per level): W_tip at Pmax against ABAQUS S4R (6.698); wall and Newton counts of the whole path"
            ),
            shell.iter().chain(&solid),
        );
        out += &ratios(&shell, &solid, "Sze 3.1 at Pmax", &mut notes);
        out += &dt_note(&shell, &solid);
        curves.push(("Sze 3.1 W at Pmax".into(), shell, solid));
    }
    if has("ssss") {
        let mut shell = Vec::new();
        for r in [0.5, 1.0, 2.0] {
            let m = ssss_uniform(&opts.refined(r))?;
            let n = (40.0 * r) as usize;
            let dt = shell_time_step(1.0, 1.0, 1.0 / n as f64, 0.02, 1.0e6, 0.3, 1.0)?;
            let row = shell_row(&m[0], format!("{n} x {n}"), dt);
            say(&row, "ssss");
            shell.push(row);
        }
        let _ = rectangle; // the shell plate's generator (used through ssss_uniform)
        let mut solid = Vec::new();
        for &n in &plate_levels {
            match solid_ssss_plate(3, n) {
                Ok(v) => {
                    let row = solid_static_row(&v[0]);
                    say(&row, "ssss");
                    solid.push(row);
                }
                Err(e) => println!("ssss solid 3 layers {n}x{n}: failed: {e}"),
            }
        }
        out += &table(
            "SSSS plate, t/a = 0.02, uniform pressure: w_centre D/(q a⁴) against Navier + Mindlin shear",
            shell.iter().chain(&solid),
        );
        out += &ratios(&shell, &solid, "SSSS plate", &mut notes);
        out += &dt_note(&shell, &solid);
        curves.push(("SSSS plate".into(), shell, solid));
    }
    if has("frequency") {
        let rho = 3.1314e-4;
        let mut shell = Vec::new();
        for r in if quick { vec![0.5] } else { vec![0.5, 1.0] } {
            let m = cantilever_frequency(&CaseOptions::new().refined(r))?;
            let dt = shell_time_step(10.0, 1.0, 0.2 / r, 0.1, 1.2e6, 0.0, rho)?;
            let mut row = shell_row(&m[0], format!("dp = {:.3}", 0.2 / r), dt);
            row.cost = format!("{} steps", m[0].steps);
            say(&row, "frequency");
            shell.push(row);
        }
        let mut solid = Vec::new();
        for &(l, nx, ny) in &frequency_levels {
            match solid_strip_frequency(l, nx, ny) {
                Ok(s) => {
                    let row = solid_dynamic_row(&s, nx, ny);
                    say(&row, "frequency");
                    solid.push(row);
                }
                Err(e) => println!("frequency solid {l}x{nx}x{ny}: failed: {e}"),
            }
        }
        out += &table(
            "Cantilever strip (BENCHMARKS 1.6), first frequency against 10 Hz (explicit central differences, one period from the first mode's velocity)",
            shell.iter().chain(&solid),
        );
        out += &ratios(&shell, &solid, "first frequency", &mut notes);
        out += &dt_note(&shell, &solid);
        if let (Some(a), Some(b)) = (shell.first(), solid.first()) {
            let ps: Vec<f64> = solid
                .iter()
                .map(|r| r.particles as f64 / a.particles as f64)
                .collect();
            let (lo, hi) = ps
                .iter()
                .fold((f64::INFINITY, 0.0f64), |m, &p| (m.0.min(p), m.1.max(p)));
            out += &format!(
                "\nSo per simulated second the solid takes {:.1} × the shell's explicit steps (its critical step follows the layer spacing `t/layers`, the shell's the in-plane spacing and the rotary inertia), each over {lo:.0}–{hi:.0} × the particles of the shell's {}: the explicit cost ratio is that product, before any difference in accuracy.\n",
                a.dt / b.dt,
                a.resolution
            );
        }
        curves.push(("first frequency".into(), shell, solid));
    }
    if has("small") && has("sze") && has("ssss") {
        out += &format!(
            "\n**Reading.** The solid's error on the strip is not a convergence curve: at 3 layers it is −1.9 % at the in-plane spacing 0.1 (3 × the layer spacing) and +2.5 % at 0.067 (2 ×), and at 4 layers with 0.1 it is −6.4 %. Two errors of opposite sign cancel: the coarse in-plane kernel (support radius 0.26, wider than the thickness) stiffens bending, the cell-centred layers soften it (the midpoint rule's integral of `z²`, +12.5 % at 3 layers, the limit the isotropic block of `validation/tests/solid.rs` approaches: +10.8 %). Refining the plane at fixed layers moves the solid towards that +10–12 %, so its −0.5 % on Sze 3.1 and −1.9 % on the strip are coincidences of one resolution, not accuracy the solid can be relied on for; every ratio above that is computed from them is a lower bound of what equal, *converged* accuracy would cost. On the SSSS plate (`t/a = 0.02`, in-plane spacing 3.0–4.4 × the layer spacing) the solid's −0.7 % at 50 × 50 is below the shell's 40 × 40 error and costs 3–4 × the shell's interpolated wall (sessions 10 and 11); that plate's shell converges slowly (−8.5 % at 20 × 20). Where the solid reaches the shell's accuracy at all: on the SSSS plate at 3 layers, 50 × 50 (7,803 particles: −0.72 %, the shell's 40 × 40 reads −1.03 %); on the strip and Sze 3.1 not convergently at 3–4 layers (at fixed layers the limit is the +10–12 % above, and with the error falling as `1/layers²` about 18 layers would bring it to 0.3 %); for the first frequency not within the budget of the 100 × 10 run (+0.89 % in 2,234 s against the shell's +0.13 % at 104 particles in 15 s). Not run (budget): 6 layers (about 20 M tangent nonzeros at 100 × 10, 2–3 × the 4-layer run), {}Sze 3.1 at 4 layers. Both the critical time steps are in the tables: the solid's 0.8 Δt_c is 3.1 × smaller than the shell's on the strip (ρ = 1) and 3.8 × on the plate, which with the 10–30 × more particles is the cost of an explicit solid run per simulated second.\n",
            if has("frequency") {
                ""
            } else {
                "the solid's first frequency (`--cases frequency`; measured in session 7 at 3 layers, 70 × 7: +2.95 %, 433,875 steps, 432 s), "
            }
        );
    }
    if !notes.is_empty() {
        out += &format!(
            "\n**Closing note (issue 12).** The cost ratio solid / shell at equal error, per solid run (interpolated along the shell's error–wall curve; `≥` where the solid run is less accurate than every shell run but the cheapest more accurate one is the bound): {}.\n",
            notes.join("; ")
        );
    }
    println!("{out}");
    let total = start.elapsed().as_secs_f64();
    println!("total {total:.1} s");
    let command = args[1..].join(" ");
    let load = std::fs::read_to_string("/proc/loadavg")
        .ok()
        .and_then(|l| l.split_whitespace().nth(1).map(str::to_owned))
        .unwrap_or_else(|| "unknown".into());
    if write {
        let root = shellsph_validation::workspace_path("");
        let io = |path: &str, e: std::io::Error| shellsph::ShellError::Io {
            path: path.into(),
            message: e.to_string(),
        };
        let svg = format!("{root}/docs/img/shell_vs_solid.svg");
        std::fs::write(&svg, plot(&curves)).map_err(|e| io(&svg, e))?;
        let path = format!("{root}/docs/accuracy.md");
        let doc = std::fs::read_to_string(&path).map_err(|e| io(&path, e))?;
        let section = format!(
            "{BEGIN}\n## Shell against the 3-D continuum solid\n\nReproduce with `cd validation && cargo run --release --example shell_vs_solid -- {command}` ({total:.0} s wall on the shared 2-core machine, load average {load}; the solid's levels run are the whole budget: a level not listed was not run). Both methods static by Newton: the shell's `StaticSolver::Newton`, the solid's `solve::SolidNewton` with its analytic tangent (Hessian of the stored energy, Cholesky + GMRES; an increment converged at `|r| / |λ f_ext|` < 1e-8 or a full Newton correction below 1e-9 of the displacements, the round-off floor of the thin solid's residual lying near 2e-8). Solid layers are cell-centred through the thickness, the in-plane spacing is the strip's `L/nx`. The explicit time step is 0.8 × the measured critical step for the solid and the builder's step for the shell; an explicit run would need `T / Δt` steps for a simulated time `T`, so the ratio of the two steps is the ratio of step counts at equal `T`. Peak RSS is the process's high-water mark so far (a row run after a larger one shows the larger one's). Error against wall time: ![error against wall time](img/shell_vs_solid.svg)\n{out}\n{END}"
        );
        let new = match (doc.find(BEGIN), doc.find(END)) {
            (Some(a), Some(b)) if b > a => {
                format!("{}{}{}", &doc[..a], section, &doc[b + END.len()..])
            }
            _ => format!("{}\n\n{}\n", doc.trim_end(), section),
        };
        std::fs::write(&path, new).map_err(|e| io(&path, e))?;
    }
    Ok(())
}
