//! Integration consistency of the gradient weights on the clamped plate's layouts
//! (`shellsph_validation::layouts::divergence_residual_with`), with and without the
//! correction of `shellsph::sph::consistency`, and the set-up time it costs.
//!
//! ```text
//! cargo run --release --example consistency            # refinements 1 and 2
//! cargo run --release --example consistency -- 0.5 1   # other refinements
//! ```

use shellsph::solve::SolverParams;
use shellsph_validation::layouts::{Layout, cases, divergence_residual_with};

fn main() {
    let args: Vec<f64> = std::env::args()
        .skip(1)
        .filter_map(|a| a.parse().ok())
        .collect();
    let refinements = if args.is_empty() {
        vec![1.0, 2.0]
    } else {
        args
    };
    let plate = cases()
        .into_iter()
        .find(|c| c.name == "plate_cccc_uniform")
        .expect("the clamped plate case");
    println!(
        "| layout | refinement | particles | correction | interior ≥ 1 ring: mean / max | ≥ 2 rings: mean / max | set-up [s] |\n|---|---|---|---|---|---|---|"
    );
    for &r in &refinements {
        for layout in Layout::ALL {
            let Ok(c) = plate.cloud(layout, r) else {
                continue;
            };
            for on in [false, true] {
                let params = SolverParams {
                    consistency: on,
                    ..SolverParams::new()
                };
                let start = std::time::Instant::now();
                let one = divergence_residual_with(&c, &params, 1);
                let wall = start.elapsed().as_secs_f64();
                let two = divergence_residual_with(&c, &params, 2);
                let fmt = |x: shellsph::Result<(f64, f64)>| match x {
                    Ok((a, b)) => format!("{a:.2e} / {b:.2e}"),
                    Err(e) => format!("failed: {e}"),
                };
                println!(
                    "| {} | {r} | {} | {} | {} | {} | {wall:.2} |",
                    layout.name(),
                    c.len(),
                    if on { "on" } else { "off" },
                    fmt(one),
                    fmt(two)
                );
            }
        }
    }
}
