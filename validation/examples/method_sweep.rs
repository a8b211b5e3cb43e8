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

use shellsph::sph::GradientCorrection;
use shellsph_validation::{self as cases, CaseOptions};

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
    let shears = a
        .get(4)
        .map_or(vec![shellsph::solve::DEFAULT_SHEAR_STABILISATION], |s| {
            list(s)
        });
    for case in cases::all()
        .into_iter()
        .filter(|c| c.name.contains(a[0].as_str()))
    {
        for &(g, consistency) in &grads {
            for c in list(&a[2]) {
                for &alpha in &shears {
                    for r in list(&a[1]) {
                        let mut o = CaseOptions::new().refined(r);
                        o.params.hourglass = c;
                        o.params.gradient = g;
                        o.params.consistency = consistency;
                        o.params.shear_stabilisation = alpha;
                        match (case.run)(&o) {
                            Ok(ms) => {
                                for m in ms {
                                    println!(
                                        "{{\"refinement\":{r},\"c_hg\":{c},\"gradient\":\"{g:?}\",\"consistency\":{consistency},\"shear\":{alpha},\"m\":{}}}",
                                        m.to_json()
                                    );
                                }
                            }
                            Err(e) => println!(
                                "{{\"refinement\":{r},\"c_hg\":{c},\"gradient\":\"{g:?}\",\"consistency\":{consistency},\"shear\":{alpha},\"error\":\"{e}\"}}"
                            ),
                        }
                    }
                }
            }
        }
    }
}
