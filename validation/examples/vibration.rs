//! Natural frequencies of square plates (BENCHMARKS.md 1.5), NAFEMS FV12 and the buckling
//! loads of the simply supported plate at the defaults, under refinement: the table "Natural frequencies" of docs/validation.md.
//!
//! ```text
//! cargo run --release --example vibration              # 16 / 24 / 32 / 48 intervals, write the table
//! cargo run --release --example vibration -- 16 24 32  # other interval counts (three or more), print only
//! ```
//!
//! The modes are [`shellsph::solve::natural_modes`] of the whole plate built by
//! `SimulationBuilder::new()` (no option set); the limit column is the Richardson
//! extrapolation of the three finest levels ([`shellsph_validation::richardson`]).

use std::fmt::Write as _;

use shellsph_validation::vibration::{
    InPlane, PlateEdges, nafems_fv12, plate_buckling, plate_layouts, square_plate,
};
use shellsph_validation::{CaseOptions, Measurement, richardson, write_doc_block};

const BEGIN: &str = "<!-- vibration:begin (written by examples/vibration.rs) -->";
const END: &str = "<!-- vibration:end -->";
/// The block follows the refinement-2 layout table.
const AFTER: &str = "<!-- layouts-fine:end -->";
const LEVELS: [usize; 4] = [16, 24, 32, 48];

/// One table row per mode: the errors at every level, whether they fall in size, the
/// limit of the three finest levels and its error.
fn rows(table: &mut String, levels: &[usize], results: &[Vec<Measurement>]) {
    let Some(finest) = results.last() else {
        return;
    };
    for (k, last) in finest.iter().enumerate() {
        let values: Vec<f64> = results.iter().map(|r| r[k].measured).collect();
        let errors: Vec<String> = results
            .iter()
            .map(|r| format!("{:+.2} %", 100.0 * r[k].rel_error()))
            .collect();
        let shrinking = results
            .windows(2)
            .all(|w| w[1][k].rel_error().abs() < w[0][k].rel_error().abs());
        let m = values.len();
        let h = [
            1.0 / levels[m - 3] as f64,
            1.0 / levels[m - 2] as f64,
            1.0 / levels[m - 1] as f64,
        ];
        let (limit, limit_err) = match richardson(h, [values[m - 3], values[m - 2], values[m - 1]])
        {
            Some((l, p)) => (
                format!("{l:.4} ({p:.2})"),
                format!("{:+.2} %", 100.0 * (l / last.reference - 1.0)),
            ),
            None => ("–".into(), "–".into()),
        };
        let name = last.quantity.split(' ').next().unwrap_or("");
        let _ = writeln!(
            table,
            "| {} | {name} | {} | {} | {} | {limit} | {limit_err} | {} | {} | {:.1} |",
            last.case,
            last.reference,
            errors.join(" / "),
            if shrinking { "yes" } else { "no" },
            last.particles,
            last.steps,
            last.wall_s,
        );
    }
}

fn main() {
    let args: Vec<usize> = std::env::args()
        .skip(1)
        .filter_map(|a| a.parse().ok())
        .collect();
    let write = args.is_empty();
    let levels: Vec<usize> = if write { LEVELS.to_vec() } else { args };
    if levels.len() < 3 {
        eprintln!("give three or more interval counts");
        std::process::exit(2);
    }
    let opts = CaseOptions::new();
    let head = format!(
        "| case | mode | reference | error at {} intervals | error falls | limit (order) | limit error | particles (finest) | iterations (finest) | wall [s] (finest) |\n|---|---|---|---|---|---|---|---|---|---|",
        levels
            .iter()
            .map(|n| n.to_string())
            .collect::<Vec<_>>()
            .join(" / ")
    );
    let mut table = format!("{head}\n");
    let mut failed = false;
    let mut run = |name: &str, f: &dyn Fn(usize) -> shellsph::error::Result<Vec<Measurement>>| {
        let mut results = Vec::new();
        for &n in &levels {
            match f(n) {
                Ok(r) => {
                    let errs: Vec<String> = r
                        .iter()
                        .map(|m| format!("{:+.2}", 100.0 * m.rel_error()))
                        .collect();
                    println!(
                        "{name} {n} intervals: {} particles, {} iterations, {:.2} s, errors % [{}]",
                        r[0].particles,
                        r[0].steps,
                        r[0].wall_s,
                        errs.join(", ")
                    );
                    results.push(r);
                }
                Err(e) => {
                    println!("{name} {n} intervals failed: {e}");
                    let _ = writeln!(
                        table,
                        "| {name} | {n} intervals | failed: {e} | | | | | | | |"
                    );
                    failed = true;
                    return;
                }
            }
        }
        rows(&mut table, &levels, &results);
    };
    for edges in PlateEdges::ALL {
        run(edges.name(), &|n| square_plate(edges, n, &opts));
    }
    run("FV12", &|n| nafems_fv12(n, &opts));
    for loading in [InPlane::Uniaxial, InPlane::Biaxial] {
        run(loading.name(), &|n| plate_buckling(loading, n, &opts));
    }
    // the clamped and the free plate on the five layouts of the layout table
    let mut lay = String::from(
        "| plate | layout | particles | error of λ1 / λ2 / λ3 / λ4 / λ5 / λ6 | wall [s] |\n|---|---|---|---|---|\n",
    );
    let mut spreads = String::new();
    for edges in [PlateEdges::Cccc, PlateEdges::Ffff] {
        match plate_layouts(edges, 1.0, &opts) {
            Ok(rows) => {
                for (layout, ms) in &rows {
                    let errs: Vec<String> = ms
                        .iter()
                        .map(|m| format!("{:+.2} %", 100.0 * m.rel_error()))
                        .collect();
                    println!("{} {}: {}", edges.name(), layout.name(), errs.join(" "));
                    let _ = writeln!(
                        lay,
                        "| {} | {} | {} | {} | {:.1} |",
                        edges.name(),
                        layout.name(),
                        ms[0].particles,
                        errs.join(" / "),
                        ms[0].wall_s
                    );
                }
                let spread: Vec<String> = (0..6)
                    .map(|k| {
                        let v: Vec<f64> = rows.iter().map(|(_, ms)| ms[k].measured).collect();
                        let lo = v.iter().copied().fold(f64::INFINITY, f64::min);
                        let hi = v.iter().copied().fold(f64::NEG_INFINITY, f64::max);
                        let mean = v.iter().sum::<f64>() / v.len() as f64;
                        format!("{:.2} %", 100.0 * (hi - lo) / mean)
                    })
                    .collect();
                let _ = writeln!(spreads, "| {} | {} |", edges.name(), spread.join(" / "));
            }
            Err(e) => {
                println!("{} layouts failed: {e}", edges.name());
                let _ = writeln!(lay, "| {} | failed: {e} | | | |", edges.name());
                failed = true;
            }
        }
    }
    if !write {
        println!("{table}\n{lay}\n{spreads}");
        return;
    }
    let mut block = String::new();
    let _ = writeln!(
        block,
        "{BEGIN}\n## Natural frequencies of square plates (cases not in the suite)\n\n\
         Generated by `cargo run --release --example vibration` at the defaults of \
         `SimulationBuilder::new()`. The modes are `solve::natural_modes` (the tangent \
         stiffness about the undeformed plate, the lumped mass of the explicit step, \
         shift-invert subspace iteration; docs/quasistatic.md) of the whole plate on \
         `n × n` intervals, `t/a = 0.01` (`shellsph_validation::vibration`). The \
         frequency parameters `λ = ω a² √(ρt/D)` are compared in sorted order with the \
         sorted Ritz values of BENCHMARKS.md 1.5 (thin plate, ν = 0.3; SSSS exact), so the \
         repeated frequencies of the symmetric plates are found as pairs, and a spurious \
         mode below a tabulated one would show as an error rather than be skipped: the \
         only modes left out are the rigid ones (λ < 0.1). NAFEMS FV12 is the free \
         plate again (L = 10 m, t = 0.05 m, steel) in hertz, with its eight lowest \
         frequencies. The buckling rows are the simply supported plate under in-plane \
         edge compression, uniaxial and equal biaxial, its buckling coefficient \
         `N_cr a²/(π² D)` from the lowest flexural `ω²` about the undeformed plate and \
         about its equilibrium under `N₀ = D/a²` (the geometric stiffness of the flat \
         membrane state is linear in `N`: `N_cr = N₀ ω²(0)/(ω²(0) − ω²(N₀))`, \
         `shellsph_validation::vibration::plate_buckling`), against the thin-plate \
         values 4 and 2 (Timoshenko & Gere §9.2); their *iterations* include the Newton \
         solve's residual evaluations. *Limit* is the Richardson extrapolation of the three finest levels \
         in the spacing `1/n` (with its observed order); *iterations* counts subspace \
         iterations, and the wall time is the whole model (set-up, one factorisation, the \
         iterations).\n"
    );
    block.push_str(&table);
    let _ = writeln!(
        block,
        "\n### The same plates on other particle layouts\n\n\
         The clamped and the free plate on the five layouts of the layout table (refinement \
         1, 40 intervals: `shellsph_validation::layouts`, the clamped plate's clouds; \
         `vibration::plate_layouts`), their six lowest frequency parameters against \
         BENCHMARKS.md 1.5. The free plate exposes every layout's edge.\n"
    );
    block.push_str(&lay);
    let _ = writeln!(
        block,
        "\nSpread between the five layouts, (max − min)/mean, per mode:\n\n\
         | plate | λ1 / λ2 / λ3 / λ4 / λ5 / λ6 |\n|---|---|"
    );
    block.push_str(&spreads);
    let _ = writeln!(block, "\n{END}");
    match write_doc_block(BEGIN, END, Some(AFTER), &block) {
        Ok(path) => eprintln!("wrote the natural frequencies of {path}"),
        Err(e) => {
            eprintln!("could not write docs/validation.md: {e}");
            std::process::exit(1);
        }
    }
    if failed {
        std::process::exit(1);
    }
}
