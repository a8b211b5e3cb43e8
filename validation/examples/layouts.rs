//! Layout robustness (issue 14): every shell of [`shellsph_validation::layouts`] on every
//! layout, with the defaults of `CaseOptions::new()`; writes the section "Layout
//! robustness" of docs/validation.md at refinement 1 and its tables "The same layouts at
//! refinement 1.5 / 2" at refinements 1.5 and 2 (the rest of the file is left as it is).
//!
//! ```text
//! cargo run --release --example layouts              # refinement 1, write the section
//! cargo run --release --example layouts -- 1.5 --solver=newton  # the refinement-1.5 table (8 min)
//! cargo run --release --example layouts -- 2 --solver=newton  # write the refinement-2 table (15 min)
//! cargo run --release --example layouts -- 0.5 scordelis  # another refinement, some cases, print only
//! cargo run --release --example layouts -- 1 plate --no-consistency --hg=0.1  # other weights / c_hg
//! cargo run --release --example layouts -- 1 pinched --symmetry=condition --point=consistent
//!     # symmetry edges as conditions alone, the single-pass point load
//! cargo run --release --example layouts -- --solver=newton  # Newton instead of relaxation
//! cargo run --release --example layouts -- 1 scordelis --gradient=cspm  # one gradient correction
//! cargo run --release --example layouts -- --solver=newton --strain-gradient
//!     # with the membrane strain-gradient energy (prints only)
//! cargo run --release --example layouts -- --one-spacing  # also the graded layout with one
//!     # spacing for all, the largest (how it had to be run before per-particle h; slow)
//! ```

use std::fmt::Write as _;

use shellsph_validation::CaseOptions;
use shellsph_validation::layouts::{Layout, cases};

const BEGIN: &str = "<!-- layouts:begin (written by examples/layouts.rs) -->";
const END: &str = "<!-- layouts:end -->";
/// Markers of the refinement-2 table (`cargo run --release --example layouts -- 2
/// --solver=newton`), after the section of [`BEGIN`].
const FINE_BEGIN: &str =
    "<!-- layouts-fine:begin (written by examples/layouts.rs at refinement 2) -->";
const FINE_END: &str = "<!-- layouts-fine:end -->";
/// Markers of the refinement-1.5 table (`cargo run --release --example layouts -- 1.5
/// --solver=newton`), between the sections of [`BEGIN`] and [`FINE_BEGIN`].
const MID_BEGIN: &str =
    "<!-- layouts-mid:begin (written by examples/layouts.rs at refinement 1.5) -->";
const MID_END: &str = "<!-- layouts-mid:end -->";

/// One table row per measurement of `res` (also printed as JSON), the case and quantity
/// columns from `label`; a failed run is one row `failed` + the error.
fn measured_rows(
    s: &mut String,
    res: shellsph::error::Result<Vec<shellsph_validation::Measurement>>,
    label: impl Fn(&shellsph_validation::Measurement) -> (String, String),
    failed: &str,
) {
    match res {
        Ok(ms) => {
            for m in ms {
                println!("{}", m.to_json());
                let (case, quantity) = label(&m);
                let _ = writeln!(
                    s,
                    "| {case} | {quantity} | {} | {} | {:.6e} | {:+.2} % | {} | {:.1} |",
                    m.particles,
                    short(m.reference),
                    m.measured,
                    100.0 * m.rel_error(),
                    m.steps,
                    m.wall_s
                );
            }
        }
        Err(e) => {
            let _ = writeln!(s, "{failed} | failed: {e} | | | | | |");
        }
    }
}

/// A reference value as tabulated (`0.08734`), or with six significant digits when it is
/// computed (a closed form).
fn short(x: f64) -> String {
    let s = format!("{x}");
    if s.len() <= 8 { s } else { format!("{x:.5e}") }
}

/// Cases the suite was not built against (`shellsph_validation::unseen`) and the
/// latitude–longitude hemisphere under refinement, as a markdown table.
fn unseen(opts: &CaseOptions) -> String {
    let mut s = String::new();
    let _ = writeln!(
        s,
        "| case | quantity | particles | reference | measured | error | steps | wall [s] |\n|---|---|---|---|---|---|---|---|"
    );
    for across in [4, 6, 8, 12, 16] {
        measured_rows(
            &mut s,
            shellsph_validation::unseen::curved_beam(opts, across),
            |m| (m.case.clone(), m.quantity.clone()),
            &format!("| macneal_harder_curved | {across} across"),
        );
    }
    // the whole clamped plate under a central point load: no symmetry cut, the load on a
    // full neighbourhood (the quarter model's sits at the corner of two symmetry edges)
    for r in [0.25, 0.5, 1.0] {
        measured_rows(
            &mut s,
            shellsph_validation::unseen::clamped_plate_point_load_full(&opts.refined(r)),
            |m| {
                (
                    "clamped plate, central point load".into(),
                    format!("{}, {} intervals", m.quantity, (64.0 * r).round()),
                )
            },
            &format!("| clamped plate, central point load | whole plate at {r}"),
        );
    }
    // a doubly curved shell through its limit point, from the user's triangle mesh, against
    // the shallow-shell solution (Kirchhoff); then with the shear stiffness ×100, the
    // same discretisation near its Kirchhoff limit, for the share of the transverse shear
    for (n, shear) in [
        (16, 1.0),
        (24, 1.0),
        (32, 1.0),
        (48, 1.0),
        (24, 100.0),
        (32, 100.0),
    ] {
        let mut o = opts.clone();
        o.shear_factor_scale = shear;
        let tag = if shear == 1.0 {
            ""
        } else {
            ", shear stiffness ×100"
        };
        measured_rows(
            &mut s,
            shellsph_validation::unseen::spherical_panel_point_load(&o, n),
            |m| (m.case.clone(), format!("{}{tag}", m.quantity)),
            &format!("| hinged spherical panel | {n} intervals{tag}"),
        );
    }
    // the pinched hemisphere on the latitude–longitude grid against the near-uniform
    // generator, against the classic 0.094 (thin-shell value, F = 2)
    let dome = cases().into_iter().find(|c| c.name == "dome");
    for case in dome.iter() {
        for r in [2.0 / 3.0, 1.0, 4.0 / 3.0] {
            for layout in [Layout::Generator, Layout::Stretched] {
                let start = std::time::Instant::now();
                let res = case.cloud(layout, r).and_then(|c| {
                    let n = c.len();
                    case.run(c, opts).map(|(v, st)| (n, v, st))
                });
                let wall = start.elapsed().as_secs_f64();
                let what = if layout == Layout::Generator {
                    "near-uniform generator"
                } else {
                    "latitude-longitude grid"
                };
                let m = (case.intervals as f64 * r).round();
                match res {
                    Ok((n, v, st)) => {
                        println!("dome {what} {m} intervals: n={n} v={v:.6e} steps {st}");
                        let _ = writeln!(
                            s,
                            "| pinched hemisphere (18° hole) | u_x at the load, {what}, {m} meridian intervals | {n} | 0.094 | {v:.6e} | {:+.2} % | {st} | {wall:.1} |",
                            100.0 * (v / 0.094 - 1.0)
                        );
                    }
                    Err(e) => {
                        let _ = writeln!(
                            s,
                            "| pinched hemisphere | {what}, {m} intervals | failed: {e} | | | | | |"
                        );
                    }
                }
            }
        }
    }
    s
}

fn main() {
    let args: Vec<String> = std::env::args().skip(1).collect();
    if args.iter().any(|a| a == "--unseen") {
        print!("{}", unseen(&CaseOptions::new()));
        return;
    }
    let refinement: f64 = args.iter().find_map(|a| a.parse().ok()).unwrap_or(1.0);
    let filters: Vec<&String> = args
        .iter()
        .filter(|a| a.parse::<f64>().is_err() && !a.starts_with("--"))
        .collect();
    let mut opts = CaseOptions::new();
    // `--no-consistency`: the weights without the integration-consistency correction
    if args.iter().any(|a| a == "--no-consistency") {
        opts.params.consistency = false;
    }
    // `--hg=C`: another stabilisation coefficient c_hg
    if let Some(c) = args
        .iter()
        .find_map(|a| a.strip_prefix("--hg=").and_then(|v| v.parse().ok()))
    {
        opts.params.hourglass = c;
    }
    // `--gradient=cspm` / `--gradient=quadratic`: one gradient correction everywhere
    // instead of the adaptive default
    match args.iter().find_map(|a| a.strip_prefix("--gradient=")) {
        Some("cspm") => opts.params.gradient = shellsph::sph::GradientCorrection::Cspm,
        Some("quadratic") => opts.params.gradient = shellsph::sph::GradientCorrection::Quadratic,
        _ => {}
    }
    // `--symmetry=condition`: symmetry edges as conditions alone, no mirror particles;
    // `--point=consistent`: the single-pass point load
    if args.iter().any(|a| a == "--symmetry=condition") {
        opts.params.boundary_symmetry = shellsph::solve::BoundarySymmetry::Condition;
    }
    if args.iter().any(|a| a == "--point=consistent") {
        opts.params.point_loads = shellsph::model::PointLoadDistribution::Consistent;
    }
    // `--strain-gradient`: with the membrane strain-gradient energy (not the default;
    // docs/theory.md §6)
    if args.iter().any(|a| a == "--strain-gradient") {
        opts.params.strain_gradient = true;
    }
    // `--solver=newton`: the same discrete equilibrium by Newton–Raphson (docs/quasistatic.md:
    // it agrees with relaxation to 0.1 % on every validation case, in a fraction of the
    // time on these linear levels); `steps` then counts residual evaluations
    let newton = args.iter().any(|a| a == "--solver=newton");
    // `--one-spacing`: also the graded layout with one spacing for all (before per-particle h)
    let one_spacing = args.iter().any(|a| a == "--one-spacing");
    if newton {
        opts.quasi_static.solver = shellsph::solve::StaticSolver::Newton;
    }
    // the document is written only at the defaults of `CaseOptions::new()` (the solver
    // aside: it reaches the same equilibrium)
    let defaults = opts.params == CaseOptions::new().params;
    let solver_note = if newton {
        "solved by Newton–Raphson (`--solver=newton`: the same discrete equations as the default dynamic relaxation, which it matches to 0.1 % on every validation case, docs/quasistatic.md; *steps* counts residual evaluations)"
    } else {
        "solved by the default dynamic relaxation (*steps* counts explicit steps)"
    };
    let mut table = String::new();
    let _ = writeln!(
        table,
        "| case | layout | particles | measured | vs reference | vs generator | steps | wall [s] |\n|---|---|---|---|---|---|---|---|"
    );
    let mut summary = Vec::new();
    for case in cases() {
        if !filters.is_empty() && !filters.iter().any(|f| case.name.contains(f.as_str())) {
            continue;
        }
        let mut values = Vec::new();
        let mut gen_value = None;
        for layout in Layout::ALL {
            let start = std::time::Instant::now();
            let res = case.cloud(layout, refinement).and_then(|c| {
                let n = c.len();
                case.run(c, &opts).map(|(v, s)| (n, v, s))
            });
            let wall = start.elapsed().as_secs_f64();
            match res {
                Ok((n, v, steps)) => {
                    if layout == Layout::Generator {
                        gen_value = Some(v);
                    }
                    let rf = case.reference.map_or("–".to_string(), |r| {
                        format!("{:+.2} %", 100.0 * (v / r - 1.0))
                    });
                    let rg = gen_value.map_or("–".to_string(), |g| {
                        format!("{:+.2} %", 100.0 * (v / g - 1.0))
                    });
                    println!(
                        "{} {:14} n={n:5} value={v:.6e} ref {rf} gen {rg} steps {steps} {wall:.1}s",
                        case.name,
                        layout.name()
                    );
                    let _ = writeln!(
                        table,
                        "| {} | {} | {n} | {v:.6e} | {rf} | {rg} | {steps} | {wall:.1} |",
                        case.name,
                        layout.name()
                    );
                    values.push(v);
                }
                Err(e) => {
                    println!("{} {:14} failed: {e}", case.name, layout.name());
                    let _ = writeln!(
                        table,
                        "| {} | {} | – | failed: {e} | | | | |",
                        case.name,
                        layout.name()
                    );
                }
            }
        }
        // the graded layout as it had to be run before per-particle spacing: one spacing
        // for all, the largest (a smaller one leaves the coarse particles without
        // neighbours); not counted in the spread; only with `--one-spacing` (its large
        // supports make it the slowest run by far: over half an hour on the Scordelis–Lo
        // roof by Newton with mirror planes)
        if one_spacing {
            let start = std::time::Instant::now();
            let before = case.cloud(Layout::Graded, refinement).and_then(|mut c| {
                let s = shellsph::sph::local_spacing(&c.positions, &c.areas)?;
                c.spacing =
                    shellsph::model::Spacing::Uniform(s.iter().copied().fold(0.0, f64::max));
                let n = c.len();
                case.run(c, &opts).map(|(v, st)| (n, v, st))
            });
            let wall = start.elapsed().as_secs_f64();
            if let Ok((n, v, steps)) = before {
                let rf = case.reference.map_or("–".to_string(), |r| {
                    format!("{:+.2} %", 100.0 * (v / r - 1.0))
                });
                let rg = gen_value.map_or("–".to_string(), |g| {
                    format!("{:+.2} %", 100.0 * (v / g - 1.0))
                });
                println!(
                    "{} graded, one spacing: n={n} value={v:.6e} ref {rf} gen {rg}",
                    case.name
                );
                let _ = writeln!(
                    table,
                    "| {} | (graded 1:3 with one spacing, the largest: before per-particle h) | {n} | {v:.6e} | {rf} | {rg} | {steps} | {wall:.1} |",
                    case.name
                );
            }
        }
        if !values.is_empty() {
            let lo = values.iter().copied().fold(f64::INFINITY, f64::min);
            let hi = values.iter().copied().fold(f64::NEG_INFINITY, f64::max);
            let mean = values.iter().sum::<f64>() / values.len() as f64;
            let spread = 100.0 * (hi - lo) / mean.abs();
            println!("{}: spread (max - min)/mean = {spread:.2} %", case.name);
            summary.push(format!(
                "| {} | {} | {spread:.2} % |",
                case.name,
                values.len()
            ));
        }
    }
    let finer = match refinement {
        1.5 => Some((
            MID_BEGIN,
            MID_END,
            "1.5 times the intervals each way, about 2.25 times",
        )),
        2.0 => Some((
            FINE_BEGIN,
            FINE_END,
            "twice the intervals each way, about four times",
        )),
        _ => None,
    };
    if let (true, true, Some((begin, end, what))) = (filters.is_empty(), defaults, finer) {
        let mut fine = String::new();
        let _ = writeln!(
            fine,
            "{begin}\n### The same layouts at refinement {refinement}\n\n\
             Generated by `cargo run --release --example layouts -- {refinement}{}` ({what} \
             the particles; defaults of `CaseOptions::new()`, {solver_note}).\n",
            if newton { " --solver=newton" } else { "" }
        );
        fine.push_str(&results(&table, &summary));
        let _ = writeln!(fine, "\n{end}");
        write_block(begin, end, Some(END), &fine);
        return;
    }
    let mut section = String::new();
    let _ = writeln!(section, "{BEGIN}\n## Layout robustness\n");
    let _ = writeln!(
        section,
        "Generated by `cargo run --release --example layouts{}` (refinement {refinement}, defaults of `CaseOptions::new()`, {solver_note}). \
         Each shell on five particle layouts at comparable particle counts (`shellsph_validation::layouts`): the library's generator; \
         graded rows (spacing growing 1:3 across the surface); a 3:1 stretched tensor grid (on the hemisphere the latitude–longitude grid, 3.2:1 at the hole); \
         the near-uniform layout jittered by 25 % with areas from its triangulation; an equilateral triangle mesh through `from_triangles`. \
         All but the generator go through the user's path with no spacing given: the builder derives the per-particle spacing (docs/geometry.md §9). \
         The dome (examples/dome.rs, quarter model, F = 2 scaled to a linear level) has no published value here: only the spread counts. \
         Where the jittered layouts' gaps come from (the rows along the roof's free edge, the layout under the pinched cylinder's load) \
         is measured in docs/geometry.md §9 (`examples/jitter_zones.rs`).\n",
        if newton { " -- --solver=newton" } else { "" }
    );
    section.push_str(&results(&table, &summary));
    if filters.is_empty() || filters.iter().any(|f| "plate".contains(f.as_str())) {
        let _ = writeln!(
            section,
            "\n### Integration consistency of the layouts\n\n`shellsph_validation::layouts::divergence_residual` on the clamped plate's layouts: the force that a constant stress \
             puts on an interior particle, `e_j = Σ_i V0_i V0_j g_ij − V0_j σ_j` (zero in the continuum: the linear patch test of the symmetric form), \
             in units of one term of the sum, at the defaults: round-off on every layout, since the integration-consistent weights \
             (docs/theory.md §2) make it vanish at every interior particle. Without them it vanishes only on point-symmetric \
             neighbourhoods: on the 25 % jittered layout it is about two terms on average and eight at most, at every refinement.\n\n| layout | refinement | particles | mean | max |\n|---|---|---|---|---|"
        );
        if let Some(plate) = cases().into_iter().find(|c| c.name == "plate_cccc_uniform") {
            for (layout, r) in Layout::ALL
                .iter()
                .map(|&l| (l, refinement))
                .chain([(Layout::Jittered, 2.0 * refinement)])
            {
                if let Ok(c) = plate.cloud(layout, r) {
                    let n = c.len();
                    if let Ok((mean, max)) = shellsph_validation::layouts::divergence_residual(&c) {
                        let _ = writeln!(
                            section,
                            "| {} | {r} | {n} | {mean:.2e} | {max:.2e} |",
                            layout.name()
                        );
                    }
                }
            }
        }
    }
    if filters.is_empty() && refinement == 1.0 {
        let _ = writeln!(
            section,
            "\n### Cases not in the suite\n\nMeasured with the same defaults; never tuned to. The MacNeal–Harder curved beam \
             (`shellsph_validation::unseen::curved_beam`, polar grid of `annulus`) is a curved strip a few particles wide bent in and out of its plane; \
             its in-plane rows are also compared with the plane-stress elasticity solution of the curved bar (Timoshenko & Goodier §31, \
             `unseen::curved_bar_tip_deflection`: 0.08857 for these dimensions, the Euler–Bernoulli curved beam 0.08854), \
             which they approach under refinement while they move away from the tabulated 0.08734, 1.4 % below it; \
             the whole clamped plate (`unseen::clamped_plate_point_load_full`) is the model of a user who does not cut at symmetry planes, its point load on a full neighbourhood; \
             the hinged spherical panel (`unseen::spherical_panel_point_load`: the hinged roof's material, thickness and plan curved as a sphere, all four edges hinged, \
             a central point load, built from a triangle mesh) is a doubly curved shell under large deflection through its limit point, compared with the converged \
             shallow-shell solution of `validation/scripts/shallow_shell.py panel` (Kirchhoff, so without the transverse shear the shell has: the rows with the shear \
             stiffness ×100 are the same discretisation near its Kirchhoff limit); \
             the hemisphere rows compare the near-uniform generator with the latitude–longitude grid under refinement (the classic 0.094 is a thin-shell value, \
             printed for orientation).\n"
        );
        section.push_str(&unseen(&opts));
    }
    let _ = writeln!(section, "\n{END}");
    if filters.is_empty() && refinement == 1.0 && defaults {
        write_block(BEGIN, END, None, &section);
    } else {
        print!("{section}");
    }
}

/// The layout table followed by the table of spreads (one row per case in `summary`).
fn results(table: &str, summary: &[String]) -> String {
    let mut s = table.to_string();
    let _ = writeln!(
        s,
        "\nSpread between layouts, (max − min)/mean:\n\n| case | layouts | spread |\n|---|---|---|"
    );
    for row in summary {
        let _ = writeln!(s, "{row}");
    }
    s
}

/// [`shellsph_validation::write_doc_block`], exiting on an error.
fn write_block(begin: &str, end: &str, after: Option<&str>, block: &str) {
    match shellsph_validation::write_doc_block(begin, end, after, block) {
        Ok(path) => eprintln!("wrote {begin} of {path}"),
        Err(e) => {
            eprintln!("could not write docs/validation.md: {e}");
            std::process::exit(1);
        }
    }
}
