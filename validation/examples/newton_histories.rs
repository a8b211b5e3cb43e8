//! Newton–Raphson's convergence histories as a plot (issue 11): each scene given (a file
//! of `scenes/`, by name without `.toml`) is solved with `[solver] static = "newton"`
//! (every other setting as the scene states it), and the relative residual before each
//! iteration and at the end of every load level (`LoadPathPoint::residual_history`: the
//! increment that reached the level) is drawn against the iteration count, the levels
//! one after the other (log scale): the quadratic tails are the steep drops, the jumps
//! the start of the next level. Prints a markdown row per scene (levels, iterations,
//! factorisations, last residual, wall) and writes the SVG to `out/newton_histories.svg`,
//! or with `--write` to `docs/img/newton_histories.svg` (docs/quasistatic.md).
//!
//! ```text
//! cargo run --release --features full --example newton_histories -- --write \
//!     cantilever_small_load sze_3_1_end_shear sze_3_2_roll_up plate_large_deflection \
//!     scordelis_lo twisted_beam_z pinched_cylinder
//! ```

use plotters::prelude::*;
use shellsph::prelude::*;
use shellsph::scene::Scene;

/// One scene's histories: (cumulative iteration, relative residual) per level.
struct Curve {
    name: String,
    levels: Vec<Vec<(f64, f64)>>,
}

fn main() -> std::result::Result<(), Box<dyn std::error::Error>> {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let write = args.iter().any(|a| a == "--write");
    let names: Vec<&String> = args.iter().filter(|a| !a.starts_with("--")).collect();
    if names.is_empty() {
        return Err("give scene names, e.g. cantilever_small_load sze_3_1_end_shear".into());
    }
    let root = shellsph_validation::workspace_path("");
    println!(
        "| scene | particles | levels | Newton iterations | factorisations | last relative residual | wall [s] |"
    );
    println!("|---|---:|---:|---:|---:|---:|---:|");
    let mut curves = Vec::new();
    for name in names {
        let mut scene = Scene::from_file(format!("{root}/scenes/{name}.toml"))?;
        scene.solver.static_solver = Some("newton".into());
        let mut sim = scene.build()?;
        let report = scene.run(&mut sim, keep_going)?;
        let mut at = 0.0;
        let mut levels = Vec::new();
        let (mut iterations, mut factorisations) = (0, 0);
        for p in &report.path {
            let pts: Vec<(f64, f64)> = p
                .residual_history
                .iter()
                .enumerate()
                .map(|(k, r)| (at + k as f64, r.max(1e-16)))
                .collect();
            at += p.residual_history.len().saturating_sub(1) as f64;
            iterations += p.cost.iterations;
            factorisations += p.cost.factorisations;
            levels.push(pts);
        }
        let last = report.path.last().map_or(f64::NAN, |p| p.residual);
        println!(
            "| {name} | {} | {} | {iterations} | {factorisations} | {last:.1e} | {:.2} |",
            sim.len(),
            report.path.len(),
            report.wall_s
        );
        curves.push(Curve {
            name: name.clone(),
            levels,
        });
    }
    let path = if write {
        format!("{root}/docs/img/newton_histories.svg")
    } else {
        std::fs::create_dir_all("out")?;
        "out/newton_histories.svg".to_string()
    };
    plot(&path, &curves)?;
    println!("\nwrote {path}");
    Ok(())
}

const COLOURS: [RGBColor; 8] = [
    RGBColor(31, 119, 180),
    RGBColor(255, 127, 14),
    RGBColor(44, 160, 44),
    RGBColor(214, 39, 40),
    RGBColor(148, 103, 189),
    RGBColor(140, 86, 75),
    RGBColor(227, 119, 194),
    RGBColor(127, 127, 127),
];

/// Relative residual against the summed iteration count, log scale, a colour per scene.
fn plot(path: &str, curves: &[Curve]) -> std::result::Result<(), Box<dyn std::error::Error>> {
    let e = |x: &dyn std::fmt::Display| x.to_string();
    let x1 = curves
        .iter()
        .flat_map(|c| c.levels.iter().flatten())
        .map(|p| p.0)
        .fold(1.0, f64::max);
    let y1 = curves
        .iter()
        .flat_map(|c| c.levels.iter().flatten())
        .map(|p| p.1)
        .fold(1.0, f64::max);
    let y1 = 10f64.powf(y1.log10().ceil() + 0.5);
    let root = SVGBackend::new(path, (860, 520)).into_drawing_area();
    root.fill(&WHITE).map_err(|x| e(&x))?;
    let mut chart = ChartBuilder::on(&root)
        .caption(
            "Newton–Raphson: relative residual per iteration (all load levels)",
            ("sans-serif", 18),
        )
        .margin(12)
        .x_label_area_size(42)
        .y_label_area_size(64)
        .build_cartesian_2d(0.0..x1 * 1.02, (1e-16..y1).log_scale())
        .map_err(|x| e(&x))?;
    chart
        .configure_mesh()
        .x_desc("Newton iteration (the levels' residual histories, one after the other)")
        .y_desc("relative residual [-]")
        .y_label_formatter(&|v| format!("{v:.0e}"))
        .draw()
        .map_err(|x| e(&x))?;
    for (k, c) in curves.iter().enumerate() {
        let colour = COLOURS[k % COLOURS.len()];
        for (l, pts) in c.levels.iter().enumerate() {
            let s = chart
                .draw_series(LineSeries::new(pts.clone(), colour.stroke_width(2)))
                .map_err(|x| e(&x))?;
            if l == 0 {
                s.label(c.name.clone()).legend(move |(x, y)| {
                    PathElement::new(vec![(x - 8, y), (x + 8, y)], colour.stroke_width(2))
                });
            }
        }
    }
    chart
        .configure_series_labels()
        .position(SeriesLabelPosition::LowerLeft)
        .background_style(WHITE.mix(0.85))
        .border_style(BLACK)
        .draw()
        .map_err(|x| e(&x))?;
    root.present().map_err(|x| e(&x))?;
    Ok(())
}
