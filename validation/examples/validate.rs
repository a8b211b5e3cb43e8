//! Runs every validation case of `shellsph_validation` at the builder's defaults on a
//! refinement row, prints one JSON object per measured quantity (keys: refinement,
//! solver, case, quantity, reference, measured, rel_error, particles, steps, wall_s,
//! stabilisation, iterations, residual_evaluations, tangent_evaluations, factorisations,
//! factor_s) and writes `docs/validation.md`: per case and quantity the convergence row,
//! whether it is monotone, and the Richardson-extrapolated limit with its observed order.
//! Every quasi-static case is solved again at refinement 1 by the Newton solver
//! (`solver` = `"newton"` in its JSON lines); the comparison of both solvers (answers,
//! iterations, residual evaluations, factorisations, wall time) goes to the section of
//! `docs/quasistatic.md` between `<!-- solvers:begin -->` and `<!-- solvers:end -->`.
//! A quasi-static quantity whose row is not monotone is solved again by Newton at
//! refinements 1.5 and 2, and docs/validation.md continues its row there (with a filter,
//! that table goes to stderr).
//!
//! ```text
//! cargo run --release --example validate                   # refinements 0.5, 0.75, 1
//! cargo run --release --example validate -- --other-gradient # + refinement 1 with the other
//!                                                          #   gradient correction
//! cargo run --release --example validate -- sze            # only cases whose name contains "sze"
//! cargo run --release --example validate -- --solver=newton  # only the implicit runs
//!                                       # (--solver=relaxation | newton | arc_length | both)
//! cargo run --release --example validate -- --refinement=0.25 # another refinement row
//!                                       # (comma-separated; prints only, writes no docs)
//! cargo run --release --example validate -- --jobs=2   # the runs on two threads (same
//!                                       # report; wall times then share the cores)
//! cargo run --release --example validate -- --check  # CI: every case once at refinement
//!                                       # 0.25 and its implicit solve there, prints only,
//!                                       # exits 1 if a case fails to run
//! cargo run --release --features serde --example validate -- --scenes
//!     # every scene file of scenes/ (the files the tests read): writes docs/validation_scenes.md
//! ```
//!
//! Refinement 1 is the resolution each case states and the tests check; 0.5 and 0.75 have
//! 2× and 4/3× its spacing.

use std::fmt::Write as _;

use shellsph::solve::StaticSolver;
use shellsph::sph::GradientCorrection;
use shellsph_validation::{self as cases, Case, CaseKind, CaseOptions, Measurement};

/// docs/validation.md of the workspace, wherever the example is run from.
fn validation_md() -> String {
    cases::workspace_path("docs/validation.md")
}

/// The refinement row (spacing ∝ 1/refinement).
const ROW: [f64; 3] = [0.5, 0.75, 1.0];

/// Short label of a gradient correction for the table.
fn label(g: GradientCorrection) -> &'static str {
    match g {
        GradientCorrection::Cspm => "CSPM",
        GradientCorrection::Quadratic => "2nd order",
        GradientCorrection::Adaptive => "adaptive",
        _ => "other",
    }
}

fn main() {
    let args: Vec<String> = std::env::args().skip(1).collect();
    if args.iter().any(|a| a == "--scenes") {
        scenes::run_all();
        return;
    }
    let other_gradient = args.iter().any(|a| a == "--other-gradient");
    let check = args.iter().any(|a| a == "--check");
    let filters: Vec<&String> = args.iter().filter(|a| !a.starts_with("--")).collect();
    let row: Vec<f64> = match args.iter().find_map(|a| a.strip_prefix("--refinement=")) {
        Some(list) => list
            .split(',')
            .map(|r| {
                r.parse().unwrap_or_else(|_| {
                    eprintln!("--refinement: not a number: {r}");
                    std::process::exit(2)
                })
            })
            .collect(),
        None if check => vec![0.25],
        None => ROW.to_vec(),
    };
    // the documents are written only by the full run
    let write_docs = filters.is_empty() && !check && row == ROW;
    let top = row.last().copied().unwrap_or(1.0);
    let default = CaseOptions::new().params.gradient;
    let other = match default {
        GradientCorrection::Cspm => GradientCorrection::Quadratic,
        _ => GradientCorrection::Cspm,
    };
    let mut runs: Vec<(f64, GradientCorrection)> = row.iter().map(|&r| (r, default)).collect();
    if other_gradient {
        runs.push((top, other));
    }
    // the implicit solver: every quasi-static case once more at refinement 1
    let solver_arg = args
        .iter()
        .find_map(|a| a.strip_prefix("--solver="))
        .unwrap_or("both");
    let (relax, implicit) = match solver_arg {
        "relaxation" => (true, None),
        "newton" => (false, Some(StaticSolver::Newton)),
        "arc_length" => (false, Some(StaticSolver::ArcLength)),
        _ => (true, Some(StaticSolver::Newton)),
    };
    let jobs_arg: usize = match args.iter().find_map(|a| a.strip_prefix("--jobs=")) {
        Some(n) => n.parse().ok().filter(|&n| n >= 1).unwrap_or_else(|| {
            eprintln!("--jobs: not a positive integer: {n}");
            std::process::exit(2)
        }),
        None => 1,
    };
    // every (case, refinement, gradient, solver) run, in report order
    let mut jobs: Vec<Job> = Vec::new();
    for case in cases::all() {
        if !filters.is_empty() && !filters.iter().any(|f| case.name.contains(f.as_str())) {
            continue;
        }
        if relax {
            jobs.extend(
                runs.iter()
                    .map(|&(r, g)| (case, r, g, StaticSolver::Relaxation)),
            );
        }
        if let Some(s) = implicit
            && case.kind == CaseKind::Static
        {
            jobs.push((case, top, default, s));
        }
    }
    let results = run_jobs(&jobs, jobs_arg);
    let mut rows: Vec<Row> = Vec::new();
    let mut implicit_rows: Vec<Measurement> = Vec::new();
    let mut failures = Vec::new();
    for (k, out) in results {
        let (case, r, g, solver) = jobs[k];
        match out {
            Ok(ms) => {
                for m in ms {
                    if solver == StaticSolver::Relaxation {
                        rows.push(Row {
                            refinement: r,
                            gradient: g,
                            m,
                        });
                    } else {
                        implicit_rows.push(m);
                    }
                }
            }
            Err(e) => {
                let name = case.kind.solver_name(solver);
                let what = format!("{} (refinement {r}, {}, {name}): {e}", case.name, label(g));
                eprintln!("{what}");
                failures.push(what);
            }
        }
    }
    if check && !failures.is_empty() {
        eprintln!("{} run(s) failed", failures.len());
        std::process::exit(1);
    }
    // the rows the refinement row leaves not monotone, continued past refinement 1 by Newton
    // (printed when a filter keeps the documents unwritten)
    let beyond = if !check && row == ROW && relax && implicit == Some(StaticSolver::Newton) {
        beyond_table(&rows, &implicit_rows, default, jobs_arg)
    } else {
        String::new()
    };
    if !write_docs && !beyond.is_empty() {
        eprintln!("{beyond}");
    }
    if write_docs && relax && implicit.is_some() {
        let table = solver_table(&rows, &implicit_rows, &failures);
        let path = cases::workspace_path("docs/quasistatic.md");
        let (begin, end) = ("<!-- solvers:begin -->", "<!-- solvers:end -->");
        let old = std::fs::read_to_string(&path).unwrap_or_default();
        let md = match (old.find(begin), old.find(end)) {
            (Some(a), Some(b)) if b > a => {
                format!("{}{begin}\n{table}{}", &old[..a], &old[b..])
            }
            _ => format!("{}\n\n{begin}\n{table}{end}\n", old.trim_end()),
        };
        if let Err(e) = std::fs::write(&path, md) {
            eprintln!("could not write {path}: {e}");
            std::process::exit(1);
        }
        eprintln!("wrote the solver table of {path}");
    }
    if write_docs {
        let mut md = report(&rows, &failures, default, &beyond);
        // keep the sections that examples/layouts.rs and examples/vibration.rs write between
        // their markers
        let path = validation_md();
        if let Ok(old) = std::fs::read_to_string(&path) {
            for (begin, end) in [
                ("<!-- layouts:begin", "<!-- layouts:end -->"),
                ("<!-- layouts-fine:begin", "<!-- layouts-fine:end -->"),
                ("<!-- vibration:begin", "<!-- vibration:end -->"),
            ] {
                if let (Some(a), Some(b)) = (old.find(begin), old.find(end))
                    && b > a
                {
                    md = format!("{}\n\n{}\n", md.trim_end(), &old[a..b + end.len()]);
                }
            }
        }
        if let Err(e) = std::fs::write(&path, md) {
            eprintln!("could not write {path}: {e}");
            std::process::exit(1);
        }
        eprintln!("wrote docs/validation.md");
    }
}

/// One run: a case at a refinement with a gradient correction and a static solver.
type Job = (Case, f64, GradientCorrection, StaticSolver);

/// Runs `jobs` on `threads` threads (each run is serial and independent), printing one
/// JSON line per measured quantity; the results come back in the order of `jobs`
/// whatever order they finish in.
fn run_jobs(jobs: &[Job], threads: usize) -> Vec<(usize, Result<Vec<Measurement>, String>)> {
    let next = std::sync::atomic::AtomicUsize::new(0);
    std::thread::scope(|scope| {
        let workers: Vec<_> = (0..threads.min(jobs.len()).max(1))
            .map(|_| {
                scope.spawn(|| {
                    let mut done = Vec::new();
                    loop {
                        let k = next.fetch_add(1, std::sync::atomic::Ordering::Relaxed);
                        let Some(&(case, r, g, solver)) = jobs.get(k) else {
                            return done;
                        };
                        let mut opts = CaseOptions::new().refined(r);
                        opts.params.gradient = g;
                        opts.quasi_static.solver = solver;
                        let name = case.kind.solver_name(solver);
                        let out = (case.run)(&opts).map_err(|e| e.to_string());
                        if let Ok(ms) = &out {
                            for m in ms {
                                let json = m.to_json();
                                println!(
                                    "{{\"refinement\":{r},\"solver\":\"{name}\",{}",
                                    &json[1..]
                                );
                            }
                        }
                        done.push((k, out));
                    }
                })
            })
            .collect();
        let mut all: Vec<_> = workers
            .into_iter()
            .flat_map(|w| w.join().expect("a validation worker panicked"))
            .collect();
        all.sort_by_key(|(k, _)| *k);
        all
    })
}

/// One measured quantity of one run.
struct Row {
    refinement: f64,
    gradient: GradientCorrection,
    m: Measurement,
}

/// The cost table of docs/quasistatic.md: every quantity of the quasi-static cases at
/// refinement 1 with dynamic relaxation (the default) and with the implicit solver.
fn solver_table(relax: &[Row], implicit: &[Measurement], failures: &[String]) -> String {
    let mut s = String::new();
    let _ = writeln!(
        s,
        "Written by `cargo run --release --example validate` (refinement 1, the defaults; \
         wall times on the shared two-core machine). *Residual ev.* counts force \
         evaluations (one per explicit step for relaxation); *iter.* Newton iterations \
         (tangent assemblies), *fact.* sparse factorisations and their time.\n"
    );
    let _ = writeln!(
        s,
        "| case | quantity | relaxation | Newton | difference | relaxation steps | Newton iter. / residual ev. / fact. | factorisation [s] | wall relaxation [s] | wall Newton [s] | wall ratio |"
    );
    let _ = writeln!(s, "|---|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|");
    for n in implicit {
        let Some(r) = relax
            .iter()
            .find(|r| r.refinement == 1.0 && r.m.case == n.case && r.m.quantity == n.quantity)
        else {
            continue;
        };
        let r = &r.m;
        let c = &n.cost;
        let _ = writeln!(
            s,
            "| {} | {} | {} | {} | {:+.3} % | {} | {} / {} / {} | {:.2} | {:.2} | {:.2} | {:.1}× |",
            n.case,
            cell(&n.quantity),
            significant(r.measured),
            significant(n.measured),
            100.0 * (n.measured - r.measured) / r.measured.abs(),
            r.steps,
            c.iterations,
            c.residual_evaluations,
            c.factorisations,
            c.factor_s,
            r.wall_s,
            n.wall_s,
            r.wall_s / n.wall_s
        );
    }
    let failed: Vec<&String> = failures
        .iter()
        .filter(|f| !f.contains("relaxation)"))
        .collect();
    if !failed.is_empty() {
        let _ = writeln!(s, "\nImplicit runs that failed:\n");
        for f in failed {
            let _ = writeln!(s, "- {f}");
        }
    }
    s
}

/// Six significant digits.
fn significant(x: f64) -> String {
    if x != 0.0 && (x.abs() < 0.1 || x.abs() >= 1e5) {
        format!("{x:.5e}")
    } else {
        format!("{x:.6}")
    }
}

/// The measured values of `(case, quantity)` at the levels of [`ROW`] with the default
/// gradient correction (`None` where a level failed).
fn levels<'a>(
    rows: &'a [Row],
    default: GradientCorrection,
    case: &str,
    quantity: &str,
) -> Vec<Option<&'a Row>> {
    ROW.iter()
        .map(|&rf| {
            rows.iter().find(|r| {
                r.gradient == default
                    && r.refinement == rf
                    && r.m.case == case
                    && r.m.quantity == quantity
            })
        })
        .collect()
}

/// Whether three values change in one direction.
fn monotone(f: [f64; 3]) -> bool {
    (f[0] - f[1]) * (f[1] - f[2]) > 0.0
}

/// The cells *monotone*, *limit (order)* and *limit error* of a row of three values `f` at
/// spacings `h` against `reference` (dashes where [`shellsph_validation::richardson`] gives no limit).
fn convergence_cells(h: [f64; 3], f: [f64; 3], reference: f64) -> (&'static str, String, String) {
    let mono = if monotone(f) { "yes" } else { "no" };
    match shellsph_validation::richardson(h, f) {
        Some((l, p)) => (
            mono,
            format!("{l:.6} ({p:.2})"),
            format!("{:+.2} %", 100.0 * (l - reference) / reference.abs()),
        ),
        None => (mono, "–".into(), "–".into()),
    }
}

/// A quantity's name as a table cell (`|` escaped).
fn cell(quantity: &str) -> String {
    quantity.replace('|', "\\|")
}

/// The refinements past [`ROW`] at which a row that is not monotone is continued.
const BEYOND: [f64; 2] = [1.5, 2.0];

/// Every quasi-static quantity whose row is not monotone on [`ROW`], solved again by
/// Newton at the refinements of [`BEYOND`] (the same discrete equations as the
/// relaxation, docs/quasistatic.md); with the Newton run at refinement 1 that makes a
/// second row of three levels, tabulated with its Richardson limit. Empty when every row
/// is monotone.
fn beyond_table(
    rows: &[Row],
    implicit: &[Measurement],
    default: GradientCorrection,
    threads: usize,
) -> String {
    let mut keys: Vec<(String, String)> = Vec::new();
    for r in rows {
        let k = (r.m.case.clone(), r.m.quantity.clone());
        let f: Option<Vec<f64>> = levels(rows, default, &k.0, &k.1)
            .iter()
            .map(|l| l.map(|r| r.m.measured))
            .collect();
        if !keys.contains(&k) && f.is_some_and(|f| !monotone([f[0], f[1], f[2]])) {
            keys.push(k);
        }
    }
    let mut jobs: Vec<Job> = Vec::new();
    for case in cases::all() {
        if !keys.iter().any(|k| k.0 == case.name) {
            continue;
        }
        match case.kind {
            CaseKind::Static => jobs.extend(
                BEYOND
                    .iter()
                    .map(|&r| (case, r, default, StaticSolver::Newton)),
            ),
            // a vibration case is continued by its natural modes, from refinement 1 (the
            // implicit runs of the report are the quasi-static cases' only)
            CaseKind::Vibration => jobs.extend(
                std::iter::once(&ROW[2])
                    .chain(&BEYOND)
                    .map(|&r| (case, r, default, StaticSolver::Newton)),
            ),
            CaseKind::Dynamic | CaseKind::ArcLength => {}
        }
    }
    if jobs.is_empty() {
        return String::new();
    }
    let mut finer: Vec<(f64, Measurement)> = Vec::new();
    let mut failed = Vec::new();
    for (k, out) in run_jobs(&jobs, threads) {
        let (case, r, ..) = jobs[k];
        match out {
            Ok(ms) => finer.extend(ms.into_iter().map(|m| (r, m))),
            Err(e) => failed.push(format!("{} (refinement {r}, newton): {e}", case.name)),
        }
    }
    let mut s = String::new();
    let _ = writeln!(
        s,
        "## Rows not monotone on {ROW:?}, continued\n\n\
         A row above whose three levels do not change in one direction is solved again by \
         Newton–Raphson (the same discrete equations as the relaxation, docs/quasistatic.md) \
         at refinements {BEYOND:?}; with the Newton solve at refinement 1 that is a second \
         row of three levels, and its limit is the Richardson extrapolation of those. A \
         free-vibration frequency is continued the same way by the lowest natural mode of \
         the same model (`natural_modes`: its tangent and the explicit step's lumped mass, \
         docs/quasistatic.md \"Natural modes\") at refinements 1, {}, {}.\n",
        BEYOND[0], BEYOND[1]
    );
    let _ = writeln!(
        s,
        "| case | quantity | error at 0.5 / 0.75 / 1 (relaxation) | error at 1 / {} / {} (Newton or modal) | particles at {} | monotone | limit (order) | limit error |",
        BEYOND[0], BEYOND[1], BEYOND[1]
    );
    let _ = writeln!(s, "|---|---|---|---|---|---|---|---|");
    let pct = |m: &Measurement| format!("{:+.2} %", 100.0 * m.rel_error());
    for (case, quantity) in &keys {
        let coarse: Vec<String> = levels(rows, default, case, quantity)
            .iter()
            .map(|l| l.map_or("–".into(), |r| pct(&r.m)))
            .collect();
        let at1 = implicit
            .iter()
            .chain(finer.iter().filter(|(r, _)| *r == ROW[2]).map(|(_, m)| m))
            .find(|m| &m.case == case && &m.quantity == quantity);
        let fine: Vec<Option<&Measurement>> = BEYOND
            .iter()
            .map(|&rf| {
                finer
                    .iter()
                    .find(|(r, m)| *r == rf && &m.case == case && &m.quantity == quantity)
                    .map(|(_, m)| m)
            })
            .collect();
        let row: Vec<Option<&Measurement>> = std::iter::once(at1).chain(fine).collect();
        let errs: Vec<String> = row.iter().map(|m| m.map_or("–".into(), pct)).collect();
        let particles = row[2].map_or("–".into(), |m| m.particles.to_string());
        let (mono, lim, lim_err) = match (row[0], row[1], row[2]) {
            (Some(a), Some(b), Some(c)) => {
                let f = [a.measured, b.measured, c.measured];
                let h = [1.0, 1.0 / BEYOND[0], 1.0 / BEYOND[1]];
                convergence_cells(h, f, c.reference)
            }
            _ => ("–", "–".into(), "–".into()),
        };
        let _ = writeln!(
            s,
            "| {case} | {} | {} | {} | {particles} | {mono} | {lim} | {lim_err} |",
            cell(quantity),
            coarse.join(" / "),
            errs.join(" / ")
        );
    }
    for f in failed {
        let _ = writeln!(s, "\nRun that failed: {f}");
    }
    s
}

fn report(rows: &[Row], failures: &[String], default: GradientCorrection, beyond: &str) -> String {
    let mut s = String::new();
    let _ = writeln!(s, "# Validation\n");
    let _ = writeln!(
        s,
        "Generated by `cargo run --release --example validate` at the defaults of \
         `SimulationBuilder::new()` (`SolverParams::new()`: Wendland C2, h/dp = 1.3, {} \
         gradient correction made integration-consistent, boundary quadrature at free edges, \
         smoothed consistent point loads (two passes of the kernel interpolant), symmetry \
         edges given as boundary conditions made mirror planes, exact \
         through-thickness integration, symmetric force form, \
         stabilisation `HourglassControl` c_hg = {} on by default; FIRE dynamic relaxation \
         with the measured critical step to a relative residual of 1e-5). Every case runs at \
         refinements {:?} of its stated resolution (refinement 1, the one the tests check). \
         *Stab.* is the energy stored by the stabilisation over the strain energy at the \
         measured state. *Limit* is the Richardson extrapolation of the row (observed order \
         p) — only where the row is monotone. References are external (BENCHMARKS.md, or an \
         independent solution named under the sources) and \
         only compared against. Wall times were taken with other jobs on the two cores and \
         are indicative only; steps are deterministic.\n",
        label(default),
        shellsph::model::DEFAULT_HOURGLASS,
        ROW
    );
    let _ = writeln!(s, "## Convergence rows and limits\n");
    let _ = writeln!(
        s,
        "| case | quantity | particles (finest) | reference | error at 0.5 / 0.75 / 1 | monotone | limit (order) | limit error | steps (finest) | wall [s] (finest) | stab. (finest) |"
    );
    let _ = writeln!(s, "|---|---|---|---|---|---|---|---|---|---|---|");
    let mut keys: Vec<(String, String)> = Vec::new();
    for r in rows {
        let k = (r.m.case.clone(), r.m.quantity.clone());
        if !keys.contains(&k) {
            keys.push(k);
        }
    }
    for (case, quantity) in &keys {
        // a level that failed (listed under "Runs that failed") leaves a gap, not the case out
        let level = levels(rows, default, case, quantity);
        let Some(finest) = level[ROW.len() - 1] else {
            continue;
        };
        let reference = finest.m.reference;
        let errs: Vec<String> = level
            .iter()
            .map(|r| {
                r.map_or("–".into(), |r| {
                    format!("{:+.2} %", 100.0 * r.m.rel_error())
                })
            })
            .collect();
        let all: Option<Vec<&Row>> = level.iter().copied().collect();
        let (monotone, lim, lim_err) = match all {
            Some(row) => {
                let f = [row[0].m.measured, row[1].m.measured, row[2].m.measured];
                let h = [1.0 / ROW[0], 1.0 / ROW[1], 1.0 / ROW[2]];
                convergence_cells(h, f, reference)
            }
            None => ("–", "–".into(), "–".into()),
        };
        let fin = &finest.m;
        let _ = writeln!(
            s,
            "| {case} | {} | {} | {:.6} | {} | {} | {lim} | {lim_err} | {} | {:.2} | {:.1e} |",
            cell(quantity),
            fin.particles,
            reference,
            errs.join(" / "),
            monotone,
            fin.steps,
            fin.wall_s,
            fin.stabilisation
        );
    }
    if !beyond.is_empty() {
        let _ = write!(s, "\n{beyond}");
    }
    let others: Vec<&Row> = rows.iter().filter(|r| r.gradient != default).collect();
    if !others.is_empty() {
        let _ = writeln!(
            s,
            "\n## The other gradient correction at refinement 1\n\n| case | quantity | gradient | particles | measured | error | steps | wall [s] |\n|---|---|---|---|---|---|---|---|"
        );
        for r in others {
            let m = &r.m;
            let _ = writeln!(
                s,
                "| {} | {} | {} | {} | {:.6} | {:+.2} % | {} | {:.2} |",
                m.case,
                m.quantity,
                label(r.gradient),
                m.particles,
                m.measured,
                100.0 * m.rel_error(),
                m.steps,
                m.wall_s
            );
        }
    }
    let _ = writeln!(s, "\nReference sources:\n");
    let mut seen = std::collections::BTreeSet::new();
    for Row { m, .. } in rows {
        if seen.insert((m.case.clone(), m.source)) {
            let _ = writeln!(s, "- `{}`: {}", m.case, m.source);
        }
    }
    if rows.iter().any(|r| r.m.case == "hinged_roof_snap_through") {
        let _ = writeln!(
            s,
            "\nSnap-through: `hinged_roof_snap_through` is the hinged cylindrical roof of Sabir \
             & Lock (1972) in the tabulation of K. Y. Sze, X. H. Liu, S. H. Lo, *Popular \
             benchmark problems for geometric nonlinear analysis of shells*, Finite Elements \
             in Analysis and Design 40 (2004) 1551–1569 (isotropic roof, R = 2540, L = 508, \
             θ = ±0.1 rad, t = 12.7, E = 3102.75, ν = 0.3, straight edges hinged, curved edges \
             free, central point load; ABAQUS S4R). It is followed by arc length \
             (`solve::follow`) through its limit point whatever the static solver; the \
             quantities are the first maximum of the load `P` and the centre deflection \
             there (the table's first maximum: P/Pmax = 0.7421 with Pmax = 3000, at \
             −W = 11.293). The rows *vs shallow shell* compare the same two quantities with \
             the limit point of an independent solution, the roof as a Marguerre shallow \
             shell on conforming C1 elements, converged (`curved::SHALLOW_SHELL_LIMIT`, \
             validation/scripts/shallow_shell.py): its path passes through the \
             S4R sample (+0.03 % in P at −W = 11.293), which lies past the maximum, on the \
             flat top of the curve (docs/quasistatic.md)."
        );
    }
    if !failures.is_empty() {
        let _ = writeln!(s, "\nRuns that failed:\n");
        for f in failures {
            let _ = writeln!(s, "- {f}");
        }
    }
    s
}

/// The `--scenes` mode: run every scene file and tabulate its `[[expect]]` checks.
#[cfg(feature = "serde")]
mod scenes {
    use std::fmt::Write as _;
    use std::time::Instant;

    use shellsph::scene::Scene;
    use shellsph::solve::keep_going;

    pub fn run_all() {
        let mut files: Vec<_> = std::fs::read_dir(shellsph_validation::workspace_path("scenes"))
            .map(|d| d.filter_map(|e| e.ok().map(|e| e.path())).collect())
            .unwrap_or_default();
        files.retain(|p| p.extension().is_some_and(|e| e == "toml"));
        files.sort();
        let mut s = String::new();
        let _ = writeln!(
            s,
            "# Validation from the scene files\n\nGenerated by `cargo run --release --features serde \
             --example validate -- --scenes`: every file of `scenes/` (the files `validation/tests/scenes.rs` \
             reads) is built and run as it stands, and each `[[expect]]` check is listed. \
             Wall times are single-thread.\n"
        );
        let _ = writeln!(
            s,
            "| scene | probe | at | reference | measured | error | tolerance | result | wall [s] |"
        );
        let _ = writeln!(s, "|---|---|---|---|---|---|---|---|---|");
        let mut failed = 0;
        for f in &files {
            let start = Instant::now();
            let outcome = Scene::from_file(f).and_then(|scene| {
                let mut sim = scene.build()?;
                let report = scene.run(&mut sim, keep_going)?;
                Ok((scene.name.clone(), report))
            });
            let wall = start.elapsed().as_secs_f64();
            match outcome {
                Ok((name, report)) => {
                    for c in &report.checks {
                        failed += usize::from(!c.passed);
                        let line = format!(
                            "| {name} | {} | {} | {:.6e} | {:.6e} | {:.2e} | {:.2e} | {} | {wall:.1} |",
                            c.probe,
                            c.at,
                            c.reference,
                            c.measured,
                            c.error,
                            c.tolerance,
                            if c.passed { "pass" } else { "**FAIL**" }
                        );
                        println!("{line}");
                        let _ = writeln!(s, "{line}");
                    }
                }
                Err(e) => {
                    failed += 1;
                    eprintln!("{}: {e}", f.display());
                    let _ = writeln!(
                        s,
                        "| {} | – | – | – | – | – | – | error: {e} | {wall:.1} |",
                        f.display()
                    );
                }
            }
        }
        let _ = writeln!(
            s,
            "\n{} scene files, {failed} failed checks or runs.",
            files.len()
        );
        if let Err(e) = std::fs::write(
            shellsph_validation::workspace_path("docs/validation_scenes.md"),
            s,
        ) {
            eprintln!("could not write docs/validation_scenes.md: {e}");
            std::process::exit(1);
        }
        eprintln!("wrote docs/validation_scenes.md");
        if failed > 0 {
            std::process::exit(1);
        }
    }
}

/// Without the `serde` feature there are no scene files.
#[cfg(not(feature = "serde"))]
mod scenes {
    pub fn run_all() {
        eprintln!("--scenes needs `--features serde`");
        std::process::exit(2);
    }
}
