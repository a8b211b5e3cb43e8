//! Straight strips: BENCHMARKS.md 1.1, 1.2, 1.6.

use std::f64::consts::PI;
use std::ops::ControlFlow;

use nalgebra::Vector3;

use super::{CaseOptions, Measurement, timed};
use shellsph::error::{Result, ShellError};
use shellsph::model::Constraint;
use shellsph::model::{Load, TimeFunction};
use shellsph::model::{ParticleCloud, rectangle_with_spacing};
use shellsph::solve::Simulation;
use shellsph::solve::SimulationBuilder;
use shellsph::solve::solve;
use shellsph::solve::{Event, keep_going};
use shellsph::solve::{ModalParams, StaticSolver, natural_modes};

const E: f64 = 1.2e6;
const T: f64 = 0.1;
const B: f64 = 1.0;
/// EI = E b t³/12 = 100
const EI: f64 = E * B * T * T * T / 12.0;

fn strip(len: f64, opts: &CaseOptions) -> Result<(ParticleCloud, usize)> {
    let cloud = rectangle_with_spacing(len, B, 0.2 / opts.refinement)?;
    let tip = cloud.set("edge_x1")?;
    let mid = tip.indices[tip.len() / 2];
    Ok((cloud, mid))
}

fn builder(cloud: ParticleCloud, opts: &CaseOptions, density: f64) -> Result<SimulationBuilder> {
    let root = cloud.indices("edge_x0")?.to_vec();
    let b = SimulationBuilder::new()
        .params(opts.params.clone())
        .particles(cloud)
        .thickness(T)
        .material(opts.material(E, 0.0, density)?)
        .constraint(Constraint::clamped(root));
    Ok(b)
}

fn end_shear_model(opts: &CaseOptions, p: f64) -> Result<(Simulation, usize)> {
    let (cloud, mid) = strip(10.0, opts)?;
    let tip = cloud.set("edge_x1")?.clone();
    let sim = builder(cloud, opts, 1.0)?
        .load(Load::LineForce {
            set: tip,
            force_per_length: Vector3::new(0.0, 0.0, p / B),
            time_function: TimeFunction::Constant,
        })
        .build()?;
    Ok((sim, mid))
}

/// 1.1 with a small tip load `P = 0.01 Pmax`: tip deflection against the Timoshenko beam
/// `P L³/(3EI) + P L/(k G A)`.
pub fn cantilever_small_load(opts: &CaseOptions) -> Result<Vec<Measurement>> {
    let p = 0.04;
    let l: f64 = 10.0;
    let ((sim, path, mid), wall) = timed(|| {
        let (mut sim, mid) = end_shear_model(opts, p)?;
        let path = solve(&mut sim, &[1.0], &opts.quasi_static, keep_going)?;
        Ok((sim, path, mid))
    })?;
    let w = sim.displacement(mid)?.z;
    let g = E / 2.0;
    let reference = p * l.powi(3) / (3.0 * EI) + p * l / (5.0 / 6.0 * g * B * T);
    Ok(vec![Measurement {
        case: "cantilever_small_load".into(),
        quantity: "W_tip".into(),
        reference,
        measured: w,
        particles: sim.len(),
        steps: path[0].steps,
        wall_s: wall,
        stabilisation: sim.stabilisation_fraction(),
        source: "Timoshenko beam PL^3/3EI + PL/kGA",
        cost: path[0].cost,
    }])
}

/// Sze 3.1: end shear up to `Pmax = 4`; `-U` and `W` at `P/Pmax = 0.25, 0.5, 1`
/// against ABAQUS S4R (Sze et al. 2004).
pub fn sze_end_shear(opts: &CaseOptions) -> Result<Vec<Measurement>> {
    let levels = [0.25, 0.5, 1.0];
    let reference = [(0.563, 3.015), (1.604, 4.933), (3.286, 6.698)];
    let start = std::time::Instant::now();
    let (mut sim, mid) = end_shear_model(opts, 4.0)?;
    let mut out = Vec::new();
    let mut last = start.elapsed().as_secs_f64();
    solve(&mut sim, &levels, &opts.quasi_static, |s, e| {
        let Event::Level(p) = e else {
            return keep_going(s, e);
        };
        let k = levels.iter().position(|&l| l == p.load_factor).unwrap_or(0);
        let u = s.displacement(mid).unwrap_or_default();
        let wall = last + p.wall_s;
        last = 0.0;
        for (q, r, m) in [
            ("-U_tip", reference[k].0, -u.x),
            ("W_tip", reference[k].1, u.z),
        ] {
            out.push(Measurement {
                case: "sze_3_1_end_shear".into(),
                quantity: format!("{q}@P/Pmax={}", p.load_factor),
                reference: r,
                measured: m,
                particles: s.len(),
                steps: p.steps,
                wall_s: wall,
                stabilisation: s.stabilisation_fraction(),
                source: "ABAQUS S4R 16x1 (Sze et al. 2004)",
                cost: p.cost,
            });
        }
        Ok(ControlFlow::Continue(()))
    })?;
    Ok(out)
}

/// Sze 3.2: end moment up to `Mmax = 2π EI/L` rolls the strip into a circle; `-U`, `W`
/// at `M/Mmax = 0.25, 0.5` against the exact solution, and at `M = Mmax` the tip's
/// distance from the root (exact: 0) relative to `L`.
pub fn sze_roll_up(opts: &CaseOptions) -> Result<Vec<Measurement>> {
    let l = 12.0;
    let m_max = 2.0 * PI * EI / l;
    let start = std::time::Instant::now();
    let (cloud, mid) = strip(l, opts)?;
    let tip = cloud.set("edge_x1")?.clone();
    let mut sim = builder(cloud, opts, 1.0)?
        .load(Load::LineMoment {
            set: tip,
            moment_per_length: Vector3::new(0.0, -m_max / B, 0.0),
            time_function: TimeFunction::Constant,
        })
        .build()?;
    let levels = [0.25, 0.5, 1.0];
    let mut out = Vec::new();
    let mut last = start.elapsed().as_secs_f64();
    solve(&mut sim, &levels, &opts.quasi_static, |s, e| {
        let Event::Level(p) = e else {
            return keep_going(s, e);
        };
        let u = s.displacement(mid).unwrap_or_default();
        let wall = last + p.wall_s;
        last = 0.0;
        let mut push = |q: String, r: f64, m: f64, source| {
            out.push(Measurement {
                case: "sze_3_2_roll_up".into(),
                quantity: q,
                reference: r,
                measured: m,
                particles: s.len(),
                steps: p.steps,
                wall_s: wall,
                stabilisation: s.stabilisation_fraction(),
                source,
                cost: p.cost,
            })
        };
        let th = 2.0 * PI * p.load_factor;
        if p.load_factor < 1.0 {
            push(
                format!("-U_tip@M/Mmax={}", p.load_factor),
                l * (1.0 - th.sin() / th),
                -u.x,
                "exact (elastica)",
            );
            push(
                format!("W_tip@M/Mmax={}", p.load_factor),
                l * (1.0 - th.cos()) / th,
                u.z,
                "exact (elastica)",
            );
        } else {
            let x = s.positions()[mid];
            let root = Vector3::new(0.0, x.y, 0.0);
            // reference 1.0 = the root itself: measured = 1 + distance/L, error = distance/L
            push(
                "1+|x_tip-x_root|/L@M/Mmax=1".into(),
                1.0,
                1.0 + (x - root).norm() / l,
                "exact: full circle",
            );
        }
        Ok(ControlFlow::Continue(()))
    })?;
    Ok(out)
}

/// 1.6: cantilever strip of 1.1 with `ρ = 3.1314e-4`, plucked in its first mode shape
/// (static tip-load shape), free vibration; frequency from the zero crossings of the tip
/// deflection against `ω1 = (1.8751/L)² sqrt(EI/(ρA))` = 10 Hz.
///
/// With an implicit solver in [`CaseOptions::quasi_static`] (the case is
/// [`crate::CaseKind::Vibration`]) the frequency is instead the lowest natural mode of the
/// same model ([`shellsph::solve::natural_modes`]: the tangent and the explicit step's
/// lumped mass): the explicit run's answer without its time integration and the other
/// modes its initial shape excites, which the validation report uses to continue the row
/// past refinement 1.
pub fn cantilever_frequency(opts: &CaseOptions) -> Result<Vec<Measurement>> {
    let rho = 3.1314e-4;
    let l = 10.0;
    let beta = 1.875_104_1_f64;
    let reference = (beta / l).powi(2) * (EI / (rho * B * T)).sqrt() / (2.0 * PI);
    let measurement = |measured, particles, steps, wall_s| Measurement {
        case: "cantilever_frequency".into(),
        quantity: "f1 [Hz]".into(),
        reference,
        measured,
        particles,
        steps,
        wall_s,
        stabilisation: 0.0,
        source: "Euler-Bernoulli beam, beta1 L = 1.8751",
        cost: Default::default(),
    };
    // the clamped strip and its tip-centre particle, for either reading
    let model = || -> Result<(Simulation, usize)> {
        let (cloud, mid) = strip(l, opts)?;
        Ok((builder(cloud, opts, rho)?.build()?, mid))
    };
    if opts.quasi_static.solver != StaticSolver::Relaxation {
        let ((n, iterations, f), wall) = timed(|| {
            let (mut sim, mid) = model()?;
            let found = natural_modes(&mut sim, &ModalParams::new().modes(3))?;
            // the lowest mode that moves the tip across the strip (the first bending mode;
            // in-plane bending and torsion lie far above it)
            let bending = found
                .modes
                .iter()
                .find(|m| {
                    let u = m.translation[mid];
                    u.z.abs() > u.x.abs().max(u.y.abs())
                })
                .ok_or_else(|| {
                    ShellError::Geometry(
                        "cantilever strip: no out-of-plane bending mode among the three \
                         lowest"
                            .into(),
                    )
                })?;
            Ok((sim.len(), found.iterations, bending.frequency))
        })?;
        return Ok(vec![measurement(f, n, iterations as u64, wall)]);
    }
    let ((n, steps, f), wall) = timed(|| {
        let (mut sim, mid) = model()?;
        let n = sim.len();
        // initial velocity in the first cantilever mode shape (Euler–Bernoulli)
        let sig = (beta.cosh() + beta.cos()) / (beta.sinh() + beta.sin());
        for i in 0..n {
            let s = beta * sim.reference().position[i].x / l;
            let phi = (s.cosh() - s.cos()) - sig * (s.sinh() - s.sin());
            sim.set_velocity(i, Vector3::new(0.0, 0.0, 1e-3 * phi / 2.0))?;
        }
        // the tip deflection w = A sin(ωt) crosses zero every half period; run until the
        // second crossing after t = 0 (about one period)
        let mut crossings = Vec::new();
        let mut prev = 0.0;
        let t_end = 1.5 / reference;
        sim.run_until(t_end, |s, _| {
            let w = s.positions()[mid].z;
            if s.steps() > 1 && (prev > 0.0 && w <= 0.0 || prev < 0.0 && w >= 0.0) {
                // linear interpolation of the crossing time
                let dt = s.time_step();
                crossings.push(s.time() - dt * w / (w - prev));
            }
            prev = w;
            if crossings.len() >= 2 {
                Ok(ControlFlow::Break(()))
            } else {
                Ok(ControlFlow::Continue(()))
            }
        })?;
        let f = if crossings.len() >= 2 {
            0.5 / (crossings[1] - crossings[0])
        } else {
            f64::NAN
        };
        Ok((n, sim.steps(), f))
    })?;
    Ok(vec![measurement(f, n, steps, wall)])
}
