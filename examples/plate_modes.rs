//! The natural modes of a free square plate, NAFEMS FV12 (L = 10 m, t = 0.05 m, steel),
//! from `solve::natural_modes`: the frequencies against the NAFEMS values and, with
//! `--features plot`, a picture of each of the first four flexural modes in
//! `out/plate_modes/` (the directory of `--svg-dir DIR`).
//!
//! Run: `cargo run --release --features plot --example plate_modes [intervals]`
//! (default 24 intervals each way, 625 particles, about 2 s).

use shellsph::model::rectangle;
use shellsph::prelude::*;
use shellsph::solve::{ModalParams, Mode, natural_modes};

/// NAFEMS FV12: the eight lowest non-zero frequencies \[Hz\].
const NAFEMS: [f64; 8] = [1.622, 2.360, 2.922, 4.190, 4.190, 7.356, 7.356, 7.668];

fn main() -> Result<()> {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let n: usize = args.iter().find_map(|a| a.parse().ok()).unwrap_or(24);
    let dir = args
        .iter()
        .position(|a| a == "--svg-dir")
        .and_then(|k| args.get(k + 1))
        .cloned()
        .unwrap_or_else(|| "out/plate_modes".to_string());
    let start = std::time::Instant::now();
    let (l, t) = (10.0, 0.05);
    let material = SaintVenantKirchhoff::builder()
        .youngs_modulus(200e9)
        .poisson_ratio(0.3)
        .density(8000.0)
        .build()?;
    // no constraint at all: the six rigid modes come first, at zero frequency
    let mut sim = SimulationBuilder::new()
        .particles(rectangle(l, l, n, n)?)
        .thickness(t)
        .material(material)
        .build()?;
    let found = natural_modes(&mut sim, &ModalParams::new().modes(6 + NAFEMS.len()))?;
    println!(
        "{} particles, {n} x {n} intervals: {} subspace iterations, {:.2} s",
        sim.len(),
        found.iterations,
        start.elapsed().as_secs_f64()
    );
    let (rigid, flexural) = found.modes.split_at(6);
    for (k, m) in rigid.iter().enumerate() {
        println!("rigid mode {}: {:.2e} Hz", k + 1, m.frequency);
    }
    println!("mode | f [Hz] | NAFEMS [Hz] | error");
    for (k, (m, r)) in flexural.iter().zip(NAFEMS).enumerate() {
        println!(
            "{:4} | {:6.4} | {r:11.3} | {:+.2} %",
            k + 1,
            m.frequency,
            100.0 * (m.frequency / r - 1.0)
        );
    }
    pictures(&sim, &flexural[..4], &dir)
}

/// The first flexural modes drawn at 10 % of the plate's size (feature `plot`).
#[cfg(feature = "plot")]
fn pictures(sim: &Simulation, modes: &[Mode], dir: &str) -> Result<()> {
    use shellsph::output::{ShapeView, write_deformed_svg};
    std::fs::create_dir_all(dir).map_err(|e| ShellError::Io {
        path: dir.into(),
        message: e.to_string(),
    })?;
    let reference: Vec<[f64; 3]> = sim.positions().iter().map(|x| [x.x, x.y, x.z]).collect();
    for (k, m) in modes.iter().enumerate() {
        let umax = m.translation.iter().map(|u| u.norm()).fold(0.0, f64::max);
        let s = 1.0 / umax;
        let shape: Vec<[f64; 3]> = reference
            .iter()
            .zip(&m.translation)
            .map(|(x, u)| [x[0] + s * u.x, x[1] + s * u.y, x[2] + s * u.z])
            .collect();
        let view = ShapeView::new([-1.0, -0.6, -0.7])
            .size(600, 420)
            .point_radius(2)
            .title(format!(
                "FV12 mode {}: {:.3} Hz (NAFEMS {:.3}), largest |u| 1 m",
                k + 1,
                m.frequency,
                NAFEMS[k]
            ));
        let path = format!("{dir}/plate_mode_{}.svg", k + 1);
        write_deformed_svg(&path, &reference, &shape, &view)?;
        println!("wrote {path}");
    }
    Ok(())
}

/// Without the `plot` feature there are no pictures.
#[cfg(not(feature = "plot"))]
fn pictures(_: &Simulation, _: &[Mode], dir: &str) -> Result<()> {
    println!("the pictures of the modes ({dir}/) need `--features plot`");
    Ok(())
}
