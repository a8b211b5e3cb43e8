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

mod vtu_reader;

use std::path::{Path, PathBuf};
use std::process::ExitCode;

use clap::{Parser, Subcommand};
use indicatif::{ProgressBar, ProgressStyle};
use shellsph::output::CsvWriter;
use shellsph::output::SeriesWriter;
use shellsph::scene::{RunSpec, Scene};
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
        /// Output directory [default: out/<scene name>].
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
        /// The picture [default: <dir>/profile.svg].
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
    let report = scene.run(&mut sim, |s, ev| {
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
        let file = sanitize(&s.name);
        let mut csv = CsvWriter::create(
            out.join(format!("{file}.csv")),
            &["time", "load_factor", &s.name],
        )?;
        for k in 0..s.value.len() {
            csv.row(&[s.time[k], s.load_factor[k], s.value[k]])?;
        }
        csv.flush()?;
        let xs = if dynamic { &s.time } else { &s.load_factor };
        let mut pts: Vec<(f64, f64)> = xs.iter().copied().zip(s.value.iter().copied()).collect();
        if !dynamic {
            pts.insert(0, (0.0, 0.0));
        }
        let svg = svg_plot(
            &format!("{}: {}", scene.name, s.name),
            x_label,
            &s.name,
            &[(s.name.clone(), pts)],
            !dynamic,
            None,
        );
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

fn sanitize(s: &str) -> String {
    s.chars()
        .map(|c| {
            if c.is_ascii_alphanumeric() || c == '-' || c == '_' {
                c
            } else {
                '_'
            }
        })
        .collect()
}

fn write_text(path: &Path, s: &str) -> Result<()> {
    std::fs::write(path, s).map_err(|e| ShellError::Io {
        path: path.display().to_string(),
        message: e.to_string(),
    })
}

fn esc(s: &str) -> String {
    s.replace('&', "&amp;")
        .replace('<', "&lt;")
        .replace('>', "&gt;")
}

/// Most ticks one axis ever gets.
const MAX_TICKS: usize = 12;

/// "Nice" tick positions covering `[lo, hi]`: multiples `k × step` of a 1-2-5 step, at
/// most [`MAX_TICKS`] of them. Always terminates: the ticks are indexed by an integer,
/// never by repeated addition (which stops advancing once the step falls below half an
/// ulp of the value, e.g. on a series {1, 1 + 2⁻⁵²}); a range that no nice step resolves
/// in floating point, or a non-finite one, gets its two ends as ticks.
fn ticks(lo: f64, hi: f64) -> Vec<f64> {
    if !(lo.is_finite() && hi.is_finite()) {
        return Vec::new();
    }
    let ends = || if lo == hi { vec![lo] } else { vec![lo, hi] };
    let span = hi - lo;
    if span <= 0.0 {
        return ends();
    }
    let raw = span / 5.0;
    let mag = 10f64.powf(raw.log10().floor());
    let step = [1.0, 2.0, 5.0, 10.0]
        .iter()
        .map(|m| m * mag)
        .find(|s| span / s <= 6.0)
        .unwrap_or(10.0 * mag);
    let (k0, k1) = ((lo / step).ceil(), (hi / step + 1e-9).floor());
    // the step must be resolvable at the magnitude of the values
    let resolvable = step.is_finite()
        && step > 0.0
        && lo + step != lo
        && hi - step != hi
        && k0.is_finite()
        && k1.is_finite()
        && k1 - k0 < MAX_TICKS as f64
        && k0.abs() < 2f64.powi(52);
    if !resolvable {
        return ends();
    }
    let mut out: Vec<f64> = Vec::new();
    let count = (k1 - k0).max(-1.0) + 1.0;
    for i in 0..count as usize {
        let t = (k0 + i as f64) * step;
        let t = if t.abs() < 1e-12 * step { 0.0 } else { t };
        if out.last() != Some(&t) {
            out.push(t);
        }
    }
    out
}

/// A line plot as plain SVG (no font files needed: text is left to the viewer).
fn svg_plot(
    title: &str,
    xl: &str,
    yl: &str,
    series: &[(String, Vec<(f64, f64)>)],
    markers: bool,
    range: Option<[f64; 4]>,
) -> String {
    let (w, h, ml, mr, mt, mb) = (640.0, 420.0, 80.0, 20.0, 40.0, 50.0);
    let all = series.iter().flat_map(|s| s.1.iter());
    let (mut x0, mut x1, mut y0, mut y1) = (
        f64::INFINITY,
        f64::NEG_INFINITY,
        f64::INFINITY,
        f64::NEG_INFINITY,
    );
    for &(x, y) in all.filter(|p| p.0.is_finite() && p.1.is_finite()) {
        x0 = x0.min(x);
        x1 = x1.max(x);
        y0 = y0.min(y);
        y1 = y1.max(y);
    }
    if !x0.is_finite() {
        (x0, x1, y0, y1) = (0.0, 1.0, 0.0, 1.0);
    }
    if x1 - x0 <= 0.0 {
        x1 = x0 + 1.0;
    }
    if y1 - y0 <= 0.0 {
        let d = y0.abs().max(1.0) * 0.1;
        y0 -= d;
        y1 += d;
    }
    let pad = 0.05 * (y1 - y0);
    let (x0, x1, y0, y1) = match range {
        Some(r) => (r[0], r[1], r[2], r[3]),
        None => (x0, x1, y0 - pad, y1 + pad),
    };
    let px = |x: f64| ml + (x - x0) / (x1 - x0) * (w - ml - mr);
    let py = |y: f64| h - mb - (y - y0) / (y1 - y0) * (h - mt - mb);
    let mut s = format!(
        "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"{w}\" height=\"{h}\" viewBox=\"0 0 {w} {h}\" font-family=\"sans-serif\" font-size=\"12\">\n<rect width=\"100%\" height=\"100%\" fill=\"white\"/>\n"
    );
    s += &format!(
        "<text x=\"{}\" y=\"22\" text-anchor=\"middle\" font-size=\"14\">{}</text>\n",
        w / 2.0,
        esc(title)
    );
    s += &format!(
        "<rect x=\"{ml}\" y=\"{mt}\" width=\"{}\" height=\"{}\" fill=\"none\" stroke=\"black\"/>\n",
        w - ml - mr,
        h - mt - mb
    );
    for t in ticks(x0, x1) {
        let x = px(t);
        s += &format!(
            "<line x1=\"{x:.1}\" y1=\"{}\" x2=\"{x:.1}\" y2=\"{mt}\" stroke=\"#ddd\"/><text x=\"{x:.1}\" y=\"{}\" text-anchor=\"middle\">{}</text>\n",
            h - mb,
            h - mb + 16.0,
            fmt_tick(t)
        );
    }
    for t in ticks(y0, y1) {
        let y = py(t);
        s += &format!(
            "<line x1=\"{ml}\" y1=\"{y:.1}\" x2=\"{}\" y2=\"{y:.1}\" stroke=\"#ddd\"/><text x=\"{}\" y=\"{:.1}\" text-anchor=\"end\">{}</text>\n",
            w - mr,
            ml - 6.0,
            y + 4.0,
            fmt_tick(t)
        );
    }
    s += &format!(
        "<text x=\"{}\" y=\"{}\" text-anchor=\"middle\">{}</text>\n",
        (ml + w - mr) / 2.0,
        h - 10.0,
        esc(xl)
    );
    s += &format!(
        "<text x=\"18\" y=\"{}\" text-anchor=\"middle\" transform=\"rotate(-90 18 {})\">{}</text>\n",
        (mt + h - mb) / 2.0,
        (mt + h - mb) / 2.0,
        esc(yl)
    );
    let colours = [
        "#1f77b4", "#d62728", "#2ca02c", "#ff7f0e", "#9467bd", "#8c564b", "#e377c2", "#17becf",
    ];
    for (k, (name, pts)) in series.iter().enumerate() {
        let c = colours[k % colours.len()];
        let d: Vec<String> = pts
            .iter()
            .filter(|p| p.0.is_finite() && p.1.is_finite())
            .map(|&(x, y)| format!("{:.2},{:.2}", px(x), py(y)))
            .collect();
        s += &format!(
            "<polyline fill=\"none\" stroke=\"{c}\" stroke-width=\"1.8\" points=\"{}\"/>\n",
            d.join(" ")
        );
        if markers {
            for p in pts.iter().filter(|p| p.0.is_finite() && p.1.is_finite()) {
                s += &format!(
                    "<circle cx=\"{:.2}\" cy=\"{:.2}\" r=\"3\" fill=\"{c}\"/>\n",
                    px(p.0),
                    py(p.1)
                );
            }
        }
        if series.len() > 1 {
            let ly = mt + 16.0 + 16.0 * k as f64;
            s += &format!(
                "<line x1=\"{}\" y1=\"{ly}\" x2=\"{}\" y2=\"{ly}\" stroke=\"{c}\" stroke-width=\"2\"/><text x=\"{}\" y=\"{}\">{}</text>\n",
                w - mr - 120.0,
                w - mr - 100.0,
                w - mr - 95.0,
                ly + 4.0,
                esc(name)
            );
        }
    }
    s += "</svg>\n";
    s
}

fn fmt_tick(t: f64) -> String {
    if t == 0.0 || (t.abs() >= 1e-3 && t.abs() < 1e4) {
        format!("{}", (t * 1e6).round() / 1e6)
    } else {
        format!("{t:.1e}")
    }
}

/// Profile of the middle particle row (reference y closest to the mean y) in the x–z
/// plane, one polyline per frame of `<dir>/*.pvd`; equal axis scales.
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
    let svg = svg_equal(
        &format!(
            "{}: mid-row profile (x-z) per frame",
            pvd.file_stem().and_then(|s| s.to_str()).unwrap_or("")
        ),
        &series,
    );
    let out = out.unwrap_or_else(|| dir.join("profile.svg"));
    write_text(&out, &svg)?;
    println!("{} frames -> {}", frames.len(), out.display());
    Ok(true)
}

/// Like [`svg_plot`] with equal scales on both axes (shapes undistorted).
fn svg_equal(title: &str, series: &[(String, Vec<(f64, f64)>)]) -> String {
    let (mut x0, mut x1, mut y0, mut y1) = (
        f64::INFINITY,
        f64::NEG_INFINITY,
        f64::INFINITY,
        f64::NEG_INFINITY,
    );
    for &(x, y) in series.iter().flat_map(|s| s.1.iter()) {
        x0 = x0.min(x);
        x1 = x1.max(x);
        y0 = y0.min(y);
        y1 = y1.max(y);
    }
    // widen the narrower range so that 1 m is the same length on both axes of the
    // 540 × 330 plot area of svg_plot
    let (pw, ph) = (540.0, 330.0);
    let scale = 1.05 * ((x1 - x0) / pw).max((y1 - y0) / ph);
    let (cx, cy) = (0.5 * (x0 + x1), 0.5 * (y0 + y1));
    let range = [
        cx - 0.5 * pw * scale,
        cx + 0.5 * pw * scale,
        cy - 0.5 * ph * scale,
        cy + 0.5 * ph * scale,
    ];
    svg_plot(title, "x [m]", "z [m]", series, false, Some(range))
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The next representable value above `x` (finite `x`).
    fn next_up(x: f64) -> f64 {
        if x == 0.0 {
            f64::from_bits(1)
        } else if x > 0.0 {
            f64::from_bits(x.to_bits() + 1)
        } else {
            f64::from_bits(x.to_bits() - 1)
        }
    }

    /// Series spanning 0 to 3 ulps (and ranges far from the origin) get a finite, small
    /// set of finite ticks inside the range: the tick loop always ends.
    #[test]
    fn ticks_terminate_on_ranges_of_a_few_ulps() {
        for base in [
            1.0,
            -1.0,
            1e16,
            1.5e-13,
            1e300,
            -3.7e-200,
            0.0,
            f64::MIN_POSITIVE,
        ] {
            let mut hi = base;
            for _ulps in 0..=3 {
                let t = ticks(base, hi);
                assert!(!t.is_empty() && t.len() <= MAX_TICKS, "{base} {hi}: {t:?}");
                let slack = 1e-6 * (hi - base);
                assert!(
                    t.iter()
                        .all(|v| v.is_finite() && *v >= base - slack && *v <= hi + slack),
                    "{base} {hi}: {t:?}"
                );
                hi = next_up(hi);
            }
        }
        let t = ticks(1e16, 1e16 + 2.0);
        assert!(t.len() <= MAX_TICKS, "{t:?}");
        let t = ticks(0.0, 1.0);
        assert_eq!(t.len(), 6);
        assert!(
            t.iter()
                .enumerate()
                .all(|(k, v)| (v - 0.2 * k as f64).abs() < 1e-15)
        );
        assert!(ticks(f64::NAN, 1.0).is_empty());
        // the whole plot is built, small, on such series
        let svg = svg_plot(
            "t",
            "x",
            "y",
            &[("s".into(), vec![(1e16, 1.0), (1e16 + 2.0, next_up(1.0))])],
            true,
            None,
        );
        assert!(svg.len() < 20_000);
    }
}
