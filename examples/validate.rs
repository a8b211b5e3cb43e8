//! Runs every validation case of `shellsph::cases`, prints one JSON object per measured
//! quantity (keys: case, quantity, reference, measured, rel_error, particles, steps,
//! wall_s) and writes `docs/validation.md`.
//!
//! ```text
//! cargo run --release --example validate            # validated resolution + a coarser one
//! cargo run --release --example validate -- --full  # also the next finer resolution
//! cargo run --release --example validate -- sze     # only cases whose name contains "sze"
//! cargo run --release --features serde --example validate -- --scenes
//!     # every scene file of scenes/ (the files the tests read): writes docs/validation_scenes.md
//! ```
//!
//! Each case runs with the default options at refinement 1 and 0.5, and once more at
//! refinement 1 with the other kernel-gradient correction (first-order CSPM against the
//! default second-order one), so the table shows what that choice does on every case.
//! Every quasi-static case is solved twice in each run, by dynamic relaxation (the
//! default) and by Newton–Raphson (`shellsph::newton`); the JSON lines carry a `solver`
//! field and, for both, `steps` counts residual (force) evaluations.
//! `--solver=relaxation` or `--solver=newton` runs only one of them.

use std::fmt::Write as _;

use shellsph::cases::{self, CaseOptions, Measurement};
use shellsph::correction::GradientCorrection;
use shellsph::quasistatic::StaticSolver;

/// Short label of a static solver.
fn solver_label(s: StaticSolver) -> &'static str {
    match s {
        StaticSolver::Relaxation => "relaxation",
        StaticSolver::Newton => "newton",
        StaticSolver::ArcLength => "arc_length",
    }
}

/// Short label of a gradient correction for the table.
fn label(g: GradientCorrection) -> &'static str {
    match g {
        GradientCorrection::Cspm => "CSPM",
        GradientCorrection::Quadratic => "2nd order",
    }
}

fn main() {
    let args: Vec<String> = std::env::args().skip(1).collect();
    if args.iter().any(|a| a == "--scenes") {
        scenes::run_all();
        return;
    }
    let full = args.iter().any(|a| a == "--full");
    let filters: Vec<&String> = args.iter().filter(|a| !a.starts_with("--")).collect();
    let solvers: Vec<StaticSolver> = match args.iter().find_map(|a| a.strip_prefix("--solver=")) {
        Some("relaxation") => vec![StaticSolver::Relaxation],
        Some("newton") => vec![StaticSolver::Newton],
        Some(other) => {
            eprintln!("unknown solver `{other}` (relaxation, newton)");
            std::process::exit(2);
        }
        None => vec![StaticSolver::Relaxation, StaticSolver::Newton],
    };
    let mut refinements = vec![1.0, 0.5];
    if full {
        refinements.push(2.0);
    }
    let default = CaseOptions::new().params.gradient;
    let other = match default {
        GradientCorrection::Cspm => GradientCorrection::Quadratic,
        GradientCorrection::Quadratic => GradientCorrection::Cspm,
    };
    let mut runs: Vec<(f64, GradientCorrection)> =
        refinements.iter().map(|&r| (r, default)).collect();
    runs.push((1.0, other));
    let mut rows: Vec<Row> = Vec::new();
    let mut failures = Vec::new();
    for case in cases::all() {
        if !filters.is_empty() && !filters.iter().any(|f| case.name.contains(f.as_str())) {
            continue;
        }
        for &(r, g) in &runs {
            for &solver in &solvers {
                // the dynamic case has no static solver to choose
                if case.name.contains("frequency") && solver != solvers[0] {
                    continue;
                }
                let mut opts = CaseOptions::new().refined(r);
                opts.params.gradient = g;
                opts.quasi_static.solver = solver;
                match (case.run)(&opts) {
                    Ok(ms) => {
                        for m in ms {
                            let json = m.to_json();
                            println!("{{\"solver\":\"{}\",{}", solver_label(solver), &json[1..]);
                            rows.push(Row {
                                refinement: r,
                                gradient: g,
                                solver,
                                m,
                            });
                        }
                    }
                    Err(e) => {
                        let what = format!(
                            "{} (refinement {r}, {}, {}): {e}",
                            case.name,
                            label(g),
                            solver_label(solver)
                        );
                        eprintln!("{what}");
                        failures.push(what);
                    }
                }
            }
        }
    }
    if filters.is_empty() {
        let md = report(&rows, &failures);
        if let Err(e) =
            std::fs::create_dir_all("docs").and_then(|_| std::fs::write("docs/validation.md", md))
        {
            eprintln!("could not write docs/validation.md: {e}");
            std::process::exit(1);
        }
        eprintln!("wrote docs/validation.md");
    }
}

/// One measured quantity of one run.
struct Row {
    refinement: f64,
    gradient: GradientCorrection,
    solver: StaticSolver,
    m: Measurement,
}

fn report(rows: &[Row], failures: &[String]) -> String {
    let mut s = String::new();
    let _ = writeln!(s, "# Validation\n");
    let _ = writeln!(
        s,
        "Generated by `cargo run --release --example validate` (single thread, default options of \
         `CaseOptions::new()`: Wendland C2, h/dp = 1.3, first-order CSPM gradient correction, \
         exact (closed-form) through-thickness integration, symmetric force form, hourglass \
         control c_hg = 0.03, FIRE dynamic relaxation with the measured critical step to a \
         relative residual of 1e-5; the rows marked newton solve the same cases by \
         Newton–Raphson on the exact tangent to a relative residual of 1e-8, and for them \
         `steps` counts residual evaluations, as an explicit step costs one). Refinement 1 is the resolution the tests check; 0.5 has \
         twice the spacing (convergence row); the rows marked 2nd order repeat refinement 1 \
         with the second-order gradient correction (`GradientCorrection::Quadratic`, which the \
         MacNeal–Harder test and scene files use). References are external (BENCHMARKS.md) \
         and are only compared against. Wall times were taken with other jobs on the two \
         cores and are indicative only; steps are deterministic.\n"
    );
    let _ = writeln!(
        s,
        "| case | quantity | refinement | gradient | solver | particles | reference | measured | error | steps | wall [s] |"
    );
    let _ = writeln!(s, "|---|---|---|---|---|---|---|---|---|---|---|");
    let mut sorted: Vec<&Row> = rows.iter().collect();
    sorted.sort_by(|a, b| {
        a.m.case
            .cmp(&b.m.case)
            .then(a.m.quantity.cmp(&b.m.quantity))
            .then(a.refinement.total_cmp(&b.refinement))
            .then(label(b.gradient).cmp(label(a.gradient)))
            .then(solver_label(b.solver).cmp(solver_label(a.solver)))
    });
    for row in sorted {
        let m = &row.m;
        let _ = writeln!(
            s,
            "| {} | {} | {} | {} | {} | {} | {:.6} | {:.6} | {:+.2} % | {} | {:.2} |",
            m.case,
            m.quantity,
            row.refinement,
            label(row.gradient),
            solver_label(row.solver),
            m.particles,
            m.reference,
            m.measured,
            100.0 * m.rel_error(),
            m.steps,
            m.wall_s
        );
    }
    let _ = writeln!(s, "\nReference sources:\n");
    let mut seen = std::collections::BTreeSet::new();
    for Row { m, .. } in rows {
        if seen.insert((m.case.clone(), m.source)) {
            let _ = writeln!(s, "- `{}`: {}", m.case, m.source);
        }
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

    pub fn run_all() {
        let mut files: Vec<_> = std::fs::read_dir("scenes")
            .map(|d| d.filter_map(|e| e.ok().map(|e| e.path())).collect())
            .unwrap_or_default();
        files.retain(|p| p.extension().is_some_and(|e| e == "toml"));
        files.sort();
        let mut s = String::new();
        let _ = writeln!(
            s,
            "# Validation from the scene files\n\nGenerated by `cargo run --release --features serde \
             --example validate -- --scenes`: every file of `scenes/` (the files `tests/scenes.rs` \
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
                let report = scene.run(&mut sim, |_, _| Ok(()))?;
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
        if let Err(e) = std::fs::write("docs/validation_scenes.md", s) {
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
