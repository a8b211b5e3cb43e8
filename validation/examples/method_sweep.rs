//! Sweep of the numerical method on the validation cases: every combination of the
//! refinements, hourglass coefficients and gradient corrections given, one JSON line per
//! measured quantity (with the options in front).
//!
//! ```text
//! cargo run --release --example method_sweep -- CASE REFS CHG GRAD [SHEAR]
//! cargo run --release --example method_sweep -- scordelis 0.25,0.5,1 0.01,0.03,0.1 cspm
//! ```
//! `GRAD` is `adaptive`, `cspm`, `quadratic` or several separated by commas, each with
//! `-raw` appended for the weights without the integration-consistency correction
//! (`SolverParams::consistency = false`, e.g. `adaptive,adaptive-raw`); `SHEAR` the shear
//! stabilisation values `α` (`SolverParams::shear_stabilisation`, default: the default).
//! Flags after them: `--point smoothed,consistent,nodal` (`SolverParams::point_loads`,
//! default: the default), `--mirror` (`CaseOptions::mirror_planes`), `--nodal-readout`
//! (`CaseOptions::nodal_readout`), `--shear-factor 1,4` (`CaseOptions::shear_factor_scale`,
//! the diagnostic that separates the shear share of a deflection), `--newton` (Newton–Raphson
//! instead of relaxation: the same equilibrium in seconds, with `--mirror` too). Besides the validation cases, `CASE` may name
//! `clamped_plate_point_load` (`unseen::clamped_plate_point_load`),
//! `clamped_plate_point_load_full` (`unseen::clamped_plate_point_load_full`) and
//! `macneal_harder_curved_4` / `_6` (`unseen::curved_beam` with 4 / 6 intervals across).

use shellsph::model::PointLoadDistribution;
use shellsph::sph::GradientCorrection;
use shellsph_validation::{self as cases, Case, CaseKind, CaseOptions};

fn list(s: &str) -> Vec<f64> {
    s.split(',').filter_map(|x| x.parse().ok()).collect()
}

fn main() {
    let a: Vec<String> = std::env::args().skip(1).collect();
    if a.len() < 4 {
        eprintln!("usage: method_sweep CASE REFS CHG GRAD [SHEAR]");
        std::process::exit(2);
    }
    let grads: Vec<(GradientCorrection, bool)> = a[3]
        .split(',')
        .map(|g| {
            let (name, consistency) = match g.strip_suffix("-raw") {
                Some(n) => (n, false),
                None => (g, true),
            };
            let kind = match name {
                "quadratic" => GradientCorrection::Quadratic,
                "adaptive" => GradientCorrection::Adaptive,
                _ => GradientCorrection::Cspm,
            };
            (kind, consistency)
        })
        .collect();
    let flag = |f: &str| a.iter().any(|x| x == f);
    // positional arguments: neither a flag nor the value of one
    let pos: Vec<&String> = a
        .iter()
        .enumerate()
        .filter(|(k, x)| {
            !x.starts_with("--")
                && !(*k > 0 && (a[k - 1] == "--point" || a[k - 1] == "--shear-factor"))
        })
        .map(|(_, x)| x)
        .collect();
    let points: Vec<PointLoadDistribution> = a
        .iter()
        .position(|x| x == "--point")
        .and_then(|k| a.get(k + 1))
        .map_or(vec![PointLoadDistribution::default()], |s| {
            s.split(',')
                .map(|p| match p {
                    "nodal" => PointLoadDistribution::Nodal,
                    "consistent" => PointLoadDistribution::Consistent,
                    _ => PointLoadDistribution::Smoothed,
                })
                .collect()
        });
    let shears = pos
        .get(4)
        .filter(|s| !s.contains("consistent") && !s.contains("nodal"))
        .map_or(vec![shellsph::solve::DEFAULT_SHEAR_STABILISATION], |s| {
            list(s)
        });
    let scales: Vec<f64> = a
        .iter()
        .position(|x| x == "--shear-factor")
        .and_then(|k| a.get(k + 1))
        .map_or(vec![1.0], |s| list(s));
    let mut all = cases::all();
    all.push(Case {
        name: "clamped_plate_point_load",
        description: "clamped square plate, central point load (unseen)",
        run: cases::unseen::clamped_plate_point_load,
        kind: CaseKind::Static,
    });
    all.push(Case {
        name: "clamped_plate_point_load_full",
        description: "clamped square plate, central point load, whole plate (unseen)",
        run: cases::unseen::clamped_plate_point_load_full,
        kind: CaseKind::Static,
    });
    all.push(Case {
        name: "macneal_harder_curved_4",
        description: "MacNeal-Harder curved beam, 4 intervals across (unseen)",
        run: |o| cases::unseen::curved_beam(o, 4),
        kind: CaseKind::Static,
    });
    all.push(Case {
        name: "macneal_harder_curved_6",
        description: "MacNeal-Harder curved beam, 6 intervals across (unseen)",
        run: |o| cases::unseen::curved_beam(o, 6),
        kind: CaseKind::Static,
    });
    for case in all.into_iter().filter(|c| c.name.contains(a[0].as_str())) {
        for &pt in &points {
            for &(g, consistency) in &grads {
                for c in list(&a[2]) {
                    for &alpha in &shears {
                        for (&scale, r) in scales
                            .iter()
                            .flat_map(|k| list(&a[1]).into_iter().map(move |r| (k, r)))
                        {
                            let mut o = CaseOptions::new().refined(r);
                            o.params.point_loads = pt;
                            o.mirror_planes = flag("--mirror");
                            o.nodal_readout = flag("--nodal-readout");
                            o.params.hourglass = c;
                            o.params.gradient = g;
                            o.params.consistency = consistency;
                            o.params.shear_stabilisation = alpha;
                            o.shear_factor_scale = scale;
                            if flag("--newton") {
                                o.quasi_static.solver = shellsph::solve::StaticSolver::Newton;
                            }
                            match (case.run)(&o) {
                                Ok(ms) => {
                                    for m in ms {
                                        println!(
                                            "{{\"point\":\"{pt:?}\",\"mirror\":{},\"nodal_readout\":{},\"refinement\":{r},\"c_hg\":{c},\"gradient\":\"{g:?}\",\"consistency\":{consistency},\"shear\":{alpha},\"shear_factor_scale\":{scale},\"m\":{}}}",
                                            o.mirror_planes,
                                            o.nodal_readout,
                                            m.to_json()
                                        );
                                    }
                                }
                                Err(e) => println!(
                                    "{{\"point\":\"{pt:?}\",\"mirror\":{},\"refinement\":{r},\"c_hg\":{c},\"gradient\":\"{g:?}\",\"shear\":{alpha},\"shear_factor_scale\":{scale},\"error\":\"{e}\"}}",
                                    o.mirror_planes
                                ),
                            }
                        }
                    }
                }
            }
        }
    }
}
