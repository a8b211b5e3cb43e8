//! `shellsph`: run or check a scene file (`shellsph --help`).
//!
//! ```text
//! shellsph run [--out DIR] <scene.toml>     run, writing VTU frames + PVD, probe CSVs and SVG plots
//! shellsph check <scene.toml>               parse and build the scene, print a summary
//! shellsph profile <DIR> [--out FILE.svg]   draw the x–z profile of the middle particle row
//!                                           of every frame of a run's PVD
//! ```
//!
//! Every frame is a `shellsph::output::SeriesWriter` frame: the fields of
//! `shellsph::output::ShellFields` (displacement, velocity, director, membrane forces,
//! moments and shear forces in the particle's current local frame, top and bottom von
//! Mises stresses), on surface triangles where the geometry has them.

mod plot;
mod vtu_reader;

use std::path::{Path, PathBuf};
use std::process::ExitCode;

use clap::{Parser, Subcommand};
use indicatif::{ProgressBar, ProgressStyle};
use shellsph::output::SeriesWriter;
use shellsph::scene::{RunSpec, Scene, probe_csv_stem};
use shellsph::solve::Event;
use shellsph::{Result, ShellError};
use vtu_reader::{read_pvd_file, read_vtu_file};

/// Run or check a shellsph scene file, or draw the profile of a finished run.
#[derive(Debug, Parser)]
#[command(name = "shellsph", version, about)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Debug, Subcommand)]
enum Command {
    /// Run a scene, writing VTU frames + PVD, probe CSVs and SVG plots.
    Run {
        /// The scene file (TOML).
        scene: PathBuf,
        /// Output directory [default: out/SCENE, the scene's name].
        #[arg(long)]
        out: Option<PathBuf>,
    },
    /// Parse and build a scene, print a summary.
    Check {
        /// The scene file (TOML).
        scene: PathBuf,
    },
    /// Draw the x–z profile of the middle particle row of every frame of a run's PVD.
    Profile {
        /// The run's output directory (holding one `.pvd`).
        dir: PathBuf,
        /// The picture [default: DIR/profile.svg, DIR the output directory].
        #[arg(long)]
        out: Option<PathBuf>,
    },
}

fn main() -> ExitCode {
    let cli = Cli::parse();
    let r = match cli.command {
        Command::Run { scene, out } => run(&scene, out),
        Command::Check { scene } => check(&scene),
        Command::Profile { dir, out } => profile(&dir, out),
    };
    match r {
        Ok(true) => ExitCode::SUCCESS,
        Ok(false) => ExitCode::from(1),
        Err(e) => {
            eprintln!("error: {e}");
            ExitCode::from(1)
        }
    }
}

fn check(path: &Path) -> Result<bool> {
    let scene = Scene::from_file(path)?;
    let sim = scene.build()?;
    let probes = scene.probe_particles(&sim)?;
    println!("{}: ok", path.display());
    println!(
        "  {} particles, h = {:.4e} m, dt = {:.4e} s (critical {:.4e} s)",
        sim.len(),
        sim.reference().h,
        sim.time_step(),
        sim.critical_time_step()
    );
    println!(
        "  {} constraint(s), {} load(s), {} effect(s), {} probe(s), {} expectation(s)",
        scene.constraint.len(),
        scene.load.len(),
        scene.effect.len(),
        probes.len(),
        scene.expect.len()
    );
    match &scene.run {
        RunSpec::Dynamic { end_time } => println!(
            "  dynamic to t = {end_time} s (~{:.0} steps)",
            end_time / sim.time_step()
        ),
        RunSpec::QuasiStatic { levels, .. } => println!("  quasi-static, load levels {levels:?}"),
        other => println!("  run {other:?}"),
    }
    Ok(true)
}

fn run(path: &Path, out: Option<PathBuf>) -> Result<bool> {
    // everything checkable (names, probes, expectations, budgets) is checked before the
    // first file or directory is created
    let scene = Scene::from_file(path)?;
    let mut sim = scene.build()?;
    scene.check_run_budget(&sim)?;
    let out = out.unwrap_or_else(|| PathBuf::from("out").join(&scene.name));
    std::fs::create_dir_all(&out).map_err(|e| ShellError::Io {
        path: out.display().to_string(),
        message: e.to_string(),
    })?;
    let mut series = SeriesWriter::new(&out, &scene.name)?;
    let dynamic = matches!(scene.run, RunSpec::Dynamic { .. });
    let (total, unit) = match &scene.run {
        RunSpec::Dynamic { end_time } => ((end_time / sim.time_step()).ceil() as u64, "steps"),
        RunSpec::QuasiStatic { levels, .. } => (levels.len() as u64, "levels"),
        _ => (0, "steps"),
    };
    let bar = ProgressBar::new(total);
    bar.set_style(
        ProgressStyle::with_template(&format!(
            "{{bar:40}} {{pos}}/{{len}} {unit} {{msg}} [{{elapsed_precise}} < {{eta_precise}}]"
        ))
        .unwrap_or_else(|_| ProgressStyle::default_bar()),
    );
    println!(
        "{}: {} particles, dt = {:.3e} s -> {}",
        scene.name,
        sim.len(),
        sim.time_step(),
        out.display()
    );
    // the reference state: time 0, or load factor 0
    if dynamic || scene.output.vtu_per_level {
        let first = series.write_at(0.0, &sim)?;
        let bytes = std::fs::metadata(&first).map(|m| m.len()).unwrap_or(0);
        scene.check_output_budget(&sim, bytes)?;
    }
    let every = scene.output.vtu_every;
    let start = std::time::Instant::now();
    let report = scene.run_streaming(&mut sim, Some(&out), |s, ev| {
        let rate = s.steps() as f64 / start.elapsed().as_secs_f64().max(1e-9);
        match ev {
            Event::Step => {
                if s.steps() % 256 == 0 {
                    bar.set_position(s.steps());
                    bar.set_message(format!("t = {:.4e} s, {:.0} steps/s", s.time(), rate));
                }
                if every > 0 && s.steps() % every == 0 {
                    series.write(s)?;
                }
            }
            Event::Level(p) => {
                bar.inc(1);
                bar.set_message(format!(
                    "P = {}, step {}, {:.0} steps/s, residual {:.1e}",
                    p.load_factor,
                    s.steps(),
                    rate,
                    p.residual
                ));
                if scene.output.vtu_per_level {
                    series.write_at(p.load_factor, s)?;
                }
            }
            _ => {}
        }
        Ok(std::ops::ControlFlow::Continue(()))
    })?;
    if dynamic && (every == 0 || sim.steps() % every != 0) {
        series.write(&sim)?;
    }
    bar.finish();
    let pvd_path = series.pvd_path();
    println!(
        "{} steps in {:.2} s ({:.0} steps/s); {} frames -> {}",
        report.steps,
        report.wall_s,
        report.steps as f64 / report.wall_s.max(1e-9),
        series.frames().len(),
        pvd_path.display()
    );
    let x_label = if dynamic { "time [s]" } else { "load factor" };
    for s in &report.probes {
        // the CSV was streamed during the run; the plot shows the kept records
        let file = probe_csv_stem(&s.name);
        let xs = if dynamic { &s.time } else { &s.load_factor };
        let mut pts: Vec<(f64, f64)> = xs.iter().copied().zip(s.value.iter().copied()).collect();
        if !dynamic {
            pts.insert(0, (0.0, 0.0));
        }
        let svg = plot::line_plot(
            &format!("{}: {}", scene.name, s.name),
            x_label,
            &s.name,
            &[(s.name.clone(), pts)],
            !dynamic,
            None,
        )?;
        write_text(&out.join(format!("{file}.svg")), &svg)?;
    }
    let mut ok = true;
    for c in &report.checks {
        ok &= c.passed;
        println!(
            "  {} {} @ {}: measured {:.6e}, reference {:.6e}, error {:.3e} (tol {:.1e}) [{}]",
            if c.passed { "PASS" } else { "FAIL" },
            c.probe,
            c.at,
            c.measured,
            c.reference,
            c.error,
            c.tolerance,
            c.source
        );
    }
    Ok(ok)
}

fn write_text(path: &Path, s: &str) -> Result<()> {
    std::fs::write(path, s).map_err(|e| ShellError::Io {
        path: path.display().to_string(),
        message: e.to_string(),
    })
}

/// Profile of the middle particle row (reference y closest to the mean y) in the x–z
/// plane, one polyline per frame of `DIR/*.pvd`; equal axis scales.
fn profile(dir: &Path, out: Option<PathBuf>) -> Result<bool> {
    let pvd = std::fs::read_dir(dir)
        .map_err(|e| ShellError::Io {
            path: dir.display().to_string(),
            message: e.to_string(),
        })?
        .filter_map(|e| e.ok().map(|e| e.path()))
        .find(|p| p.extension().is_some_and(|x| x == "pvd"))
        .ok_or_else(|| ShellError::Io {
            path: dir.display().to_string(),
            message: "no .pvd file in this directory".into(),
        })?;
    let frames = read_pvd_file(&pvd)?;
    let mut series = Vec::new();
    for (key, file) in &frames {
        let v = read_vtu_file(dir.join(file))?;
        let (c, u) = v.field("displacement").ok_or_else(|| ShellError::Io {
            path: file.clone(),
            message: "no displacement field".into(),
        })?;
        if c != 3 {
            return Err(ShellError::Io {
                path: file.clone(),
                message: "displacement must have 3 components".into(),
            });
        }
        let reference: Vec<[f64; 3]> = v
            .points
            .iter()
            .enumerate()
            .map(|(i, p)| [p[0] - u[3 * i], p[1] - u[3 * i + 1], p[2] - u[3 * i + 2]])
            .collect();
        let ym = reference.iter().map(|p| p[1]).sum::<f64>() / reference.len().max(1) as f64;
        let yrow = reference
            .iter()
            .map(|p| p[1])
            .min_by(|a, b| (a - ym).abs().total_cmp(&(b - ym).abs()))
            .unwrap_or(0.0);
        let mut row: Vec<usize> = (0..reference.len())
            .filter(|&i| (reference[i][1] - yrow).abs() < 1e-9 * (1.0 + yrow.abs()))
            .collect();
        row.sort_by(|&a, &b| reference[a][0].total_cmp(&reference[b][0]));
        series.push((
            format!("P = {key}"),
            row.iter()
                .map(|&i| (v.points[i][0], v.points[i][2]))
                .collect::<Vec<_>>(),
        ));
    }
    let svg = plot::equal_axes_plot(
        &format!(
            "{}: mid-row profile (x-z) per frame",
            pvd.file_stem().and_then(|s| s.to_str()).unwrap_or("")
        ),
        &series,
    )?;
    let out = out.unwrap_or_else(|| dir.join("profile.svg"));
    write_text(&out, &svg)?;
    println!("{} frames -> {}", frames.len(), out.display());
    Ok(true)
}
