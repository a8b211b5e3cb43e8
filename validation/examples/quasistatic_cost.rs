//! Cost of the quasi-static solver: steps and wall time to reach Sze 3.1 (end shear) at
//! `Pmax` and Sze 3.2 (roll-up) at `Mmax` with plain viscous dynamic relaxation, each
//! improvement alone and the combined default, all at the same stop rule (relative
//! residual 1e-5, kinetic energy 1e-8 × strain energy). See docs/quasistatic.md.
//!
//! ```text
//! cargo run --release --example quasistatic_cost -- [--case 31|32] [--only a,b,...]
//! ```
//!
//! Prints one markdown row per (case, scheme): steps over the whole load path, wall time
//! (noisy on a shared machine; compare within one run), the error against the reference at
//! the top level and the step ratio against the `plain` row (plain viscous relaxation on the
//! three-level path; only when that row ran in the same invocation).
//! The models are those of `shellsph_validation::strips` (306 and 366 particles, dp = 0.2,
//! hourglass control 0.03).

use std::f64::consts::PI;
use std::time::Instant;

use shellsph::prelude::*;
use shellsph::solve::keep_going;
use shellsph::solve::{FireParams, QuasiStaticParams, Relaxation, solve};

const E: f64 = 1.2e6;
const T: f64 = 0.1;
const EI: f64 = E * T * T * T / 12.0;

/// The strip of `shellsph_validation::strips`: `len × 1` m, dp = 0.2, clamped at x = 0,
/// tip load `load` on the edge x = len. Returns the model and the mid-tip particle.
fn strip(len: f64, load: Load) -> Result<(Simulation, usize)> {
    let cloud = shellsph::model::rectangle_with_spacing(len, 1.0, 0.2)?;
    let tip = cloud.set("edge_x1")?;
    let mid = tip.indices[tip.len() / 2];
    let root = cloud.indices("edge_x0")?.to_vec();
    let sim = SimulationBuilder::new()
        .particles(cloud)
        .thickness(T)
        .material(
            SaintVenantKirchhoff::builder()
                .youngs_modulus(E)
                .poisson_ratio(0.0)
                .density(1.0)
                .build()?,
        )
        .constraint(Constraint::clamped(root))
        .load(load)
        .build()?;
    Ok((sim, mid))
}

struct Case {
    name: &'static str,
    /// Lowest bending frequency of the strip as a cantilever beam [rad/s], for the plain
    /// scheme's `c = 2 ω₁` only.
    omega1: f64,
    build: fn() -> Result<(Simulation, usize)>,
    /// Largest relative error at the top level against the reference.
    error: fn(&Simulation, usize) -> f64,
}

fn sze31() -> Result<(Simulation, usize)> {
    let c = shellsph::model::rectangle_with_spacing(10.0, 1.0, 0.2)?;
    let tip = c.set("edge_x1")?.clone();
    strip(
        10.0,
        Load::LineForce {
            set: tip,
            force_per_length: Vector3::new(0.0, 0.0, 4.0),
            time_function: TimeFunction::Constant,
        },
    )
}

fn sze32() -> Result<(Simulation, usize)> {
    let l = 12.0;
    let c = shellsph::model::rectangle_with_spacing(l, 1.0, 0.2)?;
    let tip = c.set("edge_x1")?.clone();
    strip(
        l,
        Load::LineMoment {
            set: tip,
            moment_per_length: Vector3::new(0.0, -2.0 * PI * EI / l, 0.0),
            time_function: TimeFunction::Constant,
        },
    )
}

/// Sze 3.1 at Pmax against ABAQUS S4R: -U = 3.286, W = 6.698.
fn err31(s: &Simulation, mid: usize) -> f64 {
    let u = s.displacement(mid).unwrap_or_default();
    ((-u.x - 3.286).abs() / 3.286).max((u.z - 6.698).abs() / 6.698)
}

/// Sze 3.2 at Mmax: the tip closes the circle onto the root (exact distance 0), error =
/// distance / L.
fn err32(s: &Simulation, mid: usize) -> f64 {
    let x = s.positions()[mid];
    (x - Vector3::new(0.0, x.y, 0.0)).norm() / 12.0
}

fn schemes(omega1: f64) -> Vec<(&'static str, &'static str, Vec<f64>, QuasiStaticParams)> {
    let three = vec![0.25, 0.5, 1.0];
    let one = vec![1.0];
    let plain = QuasiStaticParams::plain_viscous(2.0 * omega1);
    let d = QuasiStaticParams::new();
    // the previous default: FIRE + balanced rotary inertia, a-priori step
    let old = QuasiStaticParams {
        measured_critical_step: false,
        ..d.clone()
    };
    vec![
        (
            "plain",
            "plain viscous DR, c = 2 ω₁",
            three.clone(),
            plain.clone(),
        ),
        (
            "plain_1",
            "plain viscous DR, c = 2 ω₁, one level",
            one.clone(),
            plain.clone(),
        ),
        (
            "plain_balanced",
            "viscous c = 2 ω₁ + balanced rotary inertia",
            three.clone(),
            QuasiStaticParams {
                balance_rotary_inertia: true,
                ..plain.clone()
            },
        ),
        (
            "adaptive",
            "adaptive viscous (Rayleigh c) + balanced + measured Δt",
            three.clone(),
            QuasiStaticParams {
                relaxation: Relaxation::AdaptiveViscous,
                ..d.clone()
            },
        ),
        (
            "kinetic",
            "kinetic damping + balanced + measured Δt",
            three.clone(),
            QuasiStaticParams {
                relaxation: Relaxation::Kinetic,
                ..d.clone()
            },
        ),
        (
            "fire_old",
            "FIRE + balanced (previous default)",
            three.clone(),
            old.clone(),
        ),
        (
            "fire2",
            "FIRE 2.0 parameters + balanced + measured Δt",
            three.clone(),
            QuasiStaticParams {
                fire: FireParams::fire2(),
                ..d.clone()
            },
        ),
        (
            "rotary4",
            "FIRE + 4× balanced rotary inertia + measured Δt",
            three.clone(),
            QuasiStaticParams {
                rotary_inertia_factor: 4.0,
                ..d.clone()
            },
        ),
        (
            "predictor",
            "FIRE + balanced + measured Δt + predictor",
            three.clone(),
            QuasiStaticParams {
                predictor: true,
                ..d.clone()
            },
        ),
        (
            "default",
            "default: FIRE + balanced + measured Δt",
            three.clone(),
            d.clone(),
        ),
        ("default_1", "default, one level", one.clone(), d.clone()),
        (
            "fire2_1",
            "FIRE 2.0 + balanced + measured Δt, one level",
            one.clone(),
            QuasiStaticParams {
                fire: FireParams::fire2(),
                ..d.clone()
            },
        ),
        (
            "rotary05_1",
            "FIRE + 0.5× balanced rotary inertia + measured Δt, one level",
            one.clone(),
            QuasiStaticParams {
                rotary_inertia_factor: 0.5,
                ..d.clone()
            },
        ),
        (
            "dt1_1",
            "FIRE + balanced + measured Δt at factor 1.0, one level",
            one.clone(),
            QuasiStaticParams {
                max_time_step_factor: 1.0,
                ..d.clone()
            },
        ),
        (
            "plain_balanced_1",
            "viscous c = 2 ω₁ + balanced rotary inertia, one level",
            one.clone(),
            QuasiStaticParams {
                balance_rotary_inertia: true,
                ..plain.clone()
            },
        ),
    ]
}

fn main() -> Result<()> {
    let args: Vec<String> = std::env::args().collect();
    let opt = |flag: &str| {
        args.iter()
            .position(|a| a == flag)
            .and_then(|i| args.get(i + 1).cloned())
    };
    let only: Option<Vec<String>> =
        opt("--only").map(|s| s.split(',').map(str::to_string).collect());
    let which = opt("--case");
    let cases = [
        Case {
            name: "Sze 3.1 at Pmax",
            omega1: 1.875_f64.powi(2) * (EI / (0.1 * 10.0_f64.powi(4))).sqrt(),
            build: sze31,
            error: err31,
        },
        Case {
            name: "Sze 3.2 at Mmax",
            omega1: 1.875_f64.powi(2) * (EI / (0.1 * 12.0_f64.powi(4))).sqrt(),
            build: sze32,
            error: err32,
        },
    ];
    println!("| case | scheme | levels | steps | wall [s] | error | steps: plain / this |");
    println!("|---|---|---|---:|---:|---:|---:|");
    for (k, case) in cases.iter().enumerate() {
        if which.as_deref().is_some_and(|w| w != ["31", "32"][k]) {
            continue;
        }
        let mut plain_steps: Option<u64> = None;
        for (key, label, levels, params) in schemes(case.omega1) {
            if let Some(o) = &only
                && !o.iter().any(|x| x == key)
            {
                continue;
            }
            let params = QuasiStaticParams {
                max_steps_per_level: 3_000_000,
                ..params
            };
            let (mut sim, mid) = (case.build)()?;
            let t0 = Instant::now();
            let row = solve(&mut sim, &levels, &params, keep_going);
            let wall = t0.elapsed().as_secs_f64();
            let lv = levels
                .iter()
                .map(|l| l.to_string())
                .collect::<Vec<_>>()
                .join(", ");
            match row {
                Ok(path) => {
                    let steps: u64 = path.iter().map(|p| p.steps).sum();
                    if key == "plain" {
                        plain_steps = Some(steps);
                    }
                    let ratio = plain_steps
                        .map(|p| format!("{:.1}", p as f64 / steps as f64))
                        .unwrap_or_else(|| "–".into());
                    println!(
                        "| {} | {label} (`{key}`) | {lv} | {steps} | {wall:.1} | {:.3} % | {ratio} |",
                        case.name,
                        100.0 * (case.error)(&sim, mid)
                    );
                }
                Err(e) => println!(
                    "| {} | {label} (`{key}`) | {lv} | failed: {e} | {wall:.1} | – | – |",
                    case.name
                ),
            }
        }
    }
    Ok(())
}
