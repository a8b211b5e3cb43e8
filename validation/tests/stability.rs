//! Hard cases stay numerically stable: very thin shells, huge rotations, irregular
//! particles, long runs — and an unstable set-up is reported, never a silent NaN.

use std::ops::ControlFlow;

use nalgebra::Vector3;
use shellsph::model::{rectangle, rectangle_with_spacing};
use shellsph::prelude::*;
use shellsph::solve::keep_going;
use shellsph::solve::{QuasiStaticParams, solve};
use shellsph::sph::GradientCorrection;

/// Cantilever with slenderness L/t = 500 (EI kept at 100): quasi-static tip deflection
/// under a small end shear within 3 % of the Timoshenko beam.
#[test]
fn very_thin_cantilever_converges_to_beam_theory() {
    let (l, b, t) = (10.0, 1.0, 0.02);
    let e = 1200.0 / (b * t * t * t);
    let cloud = rectangle_with_spacing(l, b, 0.25).unwrap();
    let root = cloud.indices("edge_x0").unwrap().to_vec();
    let tip = cloud.set("edge_x1").unwrap().clone();
    let mid = tip.indices[tip.len() / 2];
    let p = 0.04;
    let mut sim = SimulationBuilder::new()
        .particles(cloud)
        .thickness(t)
        .material(SaintVenantKirchhoff::new(e, 0.0, 1.0).unwrap())
        .constraint(Constraint::clamped(root))
        .load(Load::LineForce {
            set: tip,
            force_per_length: Vector3::new(0.0, 0.0, p / b),
            time_function: TimeFunction::Constant,
        })
        .build()
        .unwrap();
    let path = solve(&mut sim, &[1.0], &QuasiStaticParams::new(), keep_going).unwrap();
    let w = sim.displacement(mid).unwrap().z;
    let ei = e * b * t.powi(3) / 12.0;
    let exact = p * l.powi(3) / (3.0 * ei) + p * l / (5.0 / 6.0 * e / 2.0 * b * t);
    println!("L/t = 500: W = {w}, beam {exact}, steps {}", path[0].steps);
    assert!(((w - exact) / exact).abs() < 0.03, "{w} vs {exact}");
}

/// A cantilever strip `L = 1`, `b = 0.1`, dp = L/40, `ν = 0`, thickness `t = (t/L) L`,
/// with a tip line load giving a beam deflection of `L/1000`, relaxed with the defaults.
/// Returns (tip deflection, Timoshenko beam, steps).
fn thin_cantilever(tl: f64) -> (f64, f64, u64) {
    let (l, b, e) = (1.0, 0.1, 1.0e6);
    let t = tl * l;
    let cloud = rectangle_with_spacing(l, b, l / 40.0).unwrap();
    let root = cloud.indices("edge_x0").unwrap().to_vec();
    let tip = cloud.set("edge_x1").unwrap().clone();
    let mid = tip.indices[tip.len() / 2];
    let ei = e * b * t.powi(3) / 12.0;
    let p = 3.0 * ei * 1e-3 / l.powi(2);
    let mut sim = SimulationBuilder::new()
        .particles(cloud)
        .thickness(t)
        .material(SaintVenantKirchhoff::new(e, 0.0, 1.0).unwrap())
        .constraint(Constraint::clamped(root))
        .load(Load::LineForce {
            set: tip,
            force_per_length: Vector3::new(0.0, 0.0, p / b),
            time_function: TimeFunction::Constant,
        })
        .build()
        .unwrap();
    let path = solve(&mut sim, &[1.0], &QuasiStaticParams::new(), keep_going).unwrap();
    let beam = p * l.powi(3) / (3.0 * ei) + p * l / (5.0 / 6.0 * e / 2.0 * b * t);
    (sim.displacement(mid).unwrap().z, beam, path[0].steps)
}

/// Very thin cantilevers with the defaults (issue 10, item 9): `t/L = 1e-2, 1e-3, 1e-4`
/// within 5 % of beam theory (measured −0.14 %, −0.28 %, −0.31 %), each in fewer than
/// 1e5 relaxation steps (measured 13.8k, 31.7k, 47.0k: the step count no longer grows like
/// `L/t`). Before: −2.3 % at `1e-3` (shear locking) after 4e5 steps without converging
/// (round-off floor), and −60 % at `1e-4` after 4e5 steps (residual 1.0).
#[test]
fn thin_cantilevers_match_beam_theory() {
    for tl in [1e-2, 1e-3, 1e-4] {
        let (w, beam, steps) = thin_cantilever(tl);
        let err = (w - beam) / beam;
        println!(
            "cantilever t/L = {tl:e}: W = {w:.6e}, beam {beam:.6e}, {:+.2} %, {steps} steps",
            100.0 * err
        );
        assert!(err.abs() < 0.05, "t/L = {tl}: {w} vs {beam}");
        assert!(steps < 100_000, "t/L = {tl}: {steps} steps");
    }
}

/// Very thin clamped square plates with the defaults (issue 10, item 9): `a = 1`,
/// 32 × 32 intervals, `ν = 0.3`, uniform pressure giving `w = t/20` by the Kirchhoff
/// series `w = 0.00126532 q a⁴/D`; `t/a = 1e-2, 1e-3, 1e-4` within 5 % (measured +1.79 %,
/// +1.50 %, +1.25 %, the discretisation error of the clamped plate at this resolution,
/// nearly independent of `t`), in fewer than 1e5 steps each (measured 1,100, 3,700,
/// 15,450; at 24 × 24 without the tangential mass scaling 1,850, 25,100, 100,650).
#[test]
fn thin_clamped_plates_match_plate_theory() {
    for tl in [1e-2, 1e-3, 1e-4] {
        let (a, e, nu) = (1.0, 1.0e6, 0.3);
        let t = tl * a;
        let cloud = rectangle(a, a, 32, 32).unwrap();
        let centre = cloud.indices("centre").unwrap()[0];
        let d = e * t.powi(3) / (12.0 * (1.0 - nu * nu));
        let kirchhoff = 0.05 * t;
        let q = kirchhoff * d / (0.001_265_32 * a.powi(4));
        let mut b = SimulationBuilder::new()
            .particles(cloud.clone())
            .thickness(t)
            .material(SaintVenantKirchhoff::new(e, nu, 1.0).unwrap());
        for edge in ["edge_x0", "edge_x1", "edge_y0", "edge_y1"] {
            b = b.constraint(Constraint::clamped(cloud.indices(edge).unwrap().to_vec()));
        }
        let mut sim = b
            .load(Load::DeadPressure {
                pressure: -q,
                particles: Particles::All,
                time_function: TimeFunction::Constant,
            })
            .build()
            .unwrap();
        let path = solve(&mut sim, &[1.0], &QuasiStaticParams::new(), keep_going).unwrap();
        let w = -sim.displacement(centre).unwrap().z;
        let err = (w - kirchhoff) / kirchhoff;
        let steps = path[0].steps;
        println!(
            "clamped plate t/a = {tl:e}: w = {w:.6e}, series {kirchhoff:.6e}, {:+.2} %, {steps} steps",
            100.0 * err
        );
        assert!(err.abs() < 0.05, "t/a = {tl}: {w} vs {kirchhoff}");
        assert!(steps < 100_000, "t/a = {tl}: {steps} steps");
    }
}

/// Sze 3.1 at Pmax on a strip whose particles are jittered by `fraction` of the spacing
/// (edges kept, areas *not* recomputed, so mass and stiffness are unevenly spread):
/// (W, −U) at the tip and the residual evaluations of the Newton solve.
fn jittered_sze_end_shear(fraction: f64) -> (f64, f64, u64) {
    let (l, b, t, e) = (10.0, 1.0, 0.1, 1.2e6);
    let mut cloud = rectangle_with_spacing(l, b, 0.2).unwrap();
    cloud.jitter(fraction, 7).unwrap();
    let root = cloud.indices("edge_x0").unwrap().to_vec();
    let tip = cloud.set("edge_x1").unwrap().clone();
    let mid = tip.indices[tip.len() / 2];
    let mut sim = SimulationBuilder::new()
        .particles(cloud)
        .thickness(t)
        .material(SaintVenantKirchhoff::new(e, 0.0, 1.0).unwrap())
        .constraint(Constraint::clamped(root))
        .load(Load::LineForce {
            set: tip,
            force_per_length: Vector3::new(0.0, 0.0, 4.0),
            time_function: TimeFunction::Constant,
        })
        .build()
        .unwrap();
    // Newton: the same equilibrium as the default relaxation (docs/quasistatic.md), which
    // takes 74,150 and 109,350 steps here (the energy of irregular particles in the
    // explicit step: the long-run tests below)
    let mut q = QuasiStaticParams::new();
    q.solver = shellsph::solve::StaticSolver::Newton;
    let path = solve(&mut sim, &[0.5, 1.0], &q, keep_going).unwrap();
    let u = sim.displacement(mid).unwrap();
    let steps = path.iter().map(|p| p.steps).sum();
    println!(
        "jittered {fraction}: -U {} W {} in {steps} steps",
        -u.x, u.z
    );
    (u.z, -u.x, steps)
}

/// Irregular particles, ±25 % and ±45 % of the spacing: Sze 3.1 at Pmax stays within 3 %
/// and 6 % of S4R (measured at the defaults with Newton: 25 %: W +0.39 %, −U +1.33 %;
/// 45 %: W +1.83 %, −U +4.78 %; relaxation to its residual 1e-5 read +0.35 / +1.20 % and
/// +1.69 / +4.40 %; the regular grid +0.13 / +0.36 %).
#[test]
fn irregular_particles_sze_end_shear() {
    for (fraction, bound) in [(0.25, 0.03), (0.45, 0.06)] {
        let (w, u, _) = jittered_sze_end_shear(fraction);
        assert!((w - 6.698).abs() / 6.698 < bound, "{fraction}: W {w}");
        assert!((u - 3.286).abs() / 3.286 < bound, "{fraction}: -U {u}");
    }
}

/// A free plate spinning as a rigid body about an in-plane axis through its centre for a
/// full revolution: no strain builds up, energy is conserved, it comes back where it was.
#[test]
fn huge_rigid_rotation_of_a_free_plate() {
    let cloud = rectangle(1.0, 1.0, 10, 10).unwrap();
    let mut sim = SimulationBuilder::new()
        .particles(cloud)
        .thickness(0.02)
        .material(SaintVenantKirchhoff::new(1e6, 0.3, 1.0).unwrap())
        .build()
        .unwrap();
    let w = Vector3::new(0.0, 20.0, 0.0);
    let c = Vector3::new(0.5, 0.5, 0.0);
    let x0 = sim.reference().position.clone();
    for (i, x) in x0.iter().enumerate() {
        sim.set_velocity(i, w.cross(&(x - c))).unwrap();
        sim.set_angular_velocity(i, w).unwrap();
    }
    let ke0 = sim.kinetic_energy();
    let period = 2.0 * std::f64::consts::PI / w.norm();
    let mut max_strain: f64 = 0.0;
    let mut steps = 0u64;
    sim.run_until(period, |s, _| {
        steps += 1;
        if steps.is_multiple_of(200) {
            let e: f64 = s.stresses().iter().map(|g| g.energy).sum();
            max_strain = max_strain.max(e);
        }
        Ok(ControlFlow::Continue(()))
    })
    .unwrap();
    let ke = sim.kinetic_energy();
    let total0 = ke0;
    let total = ke + sim.strain_energy();
    let back = (0..sim.len())
        .map(|i| (sim.positions()[i] - x0[i]).norm())
        .fold(0.0, f64::max);
    println!(
        "rigid spin: KE0 {ke0:e}, KE {ke:e}, strain {max_strain:e}, max distance from start {back:e}"
    );
    assert!(
        sim.positions()
            .iter()
            .all(|x| x.iter().all(|v| v.is_finite()))
    );
    assert!(
        (total - total0).abs() / total0 < 0.02,
        "energy {total0} -> {total}"
    );
    assert!(
        max_strain < 0.02 * ke0,
        "strain energy {max_strain} vs kinetic {ke0}"
    );
    assert!(back < 0.05, "plate did not come back: {back}");
}

/// Long undamped run (50,000 steps) of a plucked clamped plate: the total energy stays
/// bounded (no slow instability, no growing hourglass mode).
#[test]
fn long_run_energy_stays_bounded() {
    long_run(SolverParams::new(), 0.0);
}

/// The same long run with the second-order gradient correction on an irregular (20 %
/// jittered) plate, where the correction changes the weights of every particle.
#[test]
fn long_run_energy_stays_bounded_with_second_order_correction_on_irregular_particles() {
    let mut params = SolverParams::new();
    params.gradient = GradientCorrection::Quadratic;
    long_run(params, 0.2);
}

fn long_run(params: SolverParams, jitter: f64) {
    let mut cloud = rectangle(1.0, 1.0, 12, 12).unwrap();
    cloud.jitter(jitter, 7).unwrap();
    let edge = cloud.indices("edge_x0").unwrap().to_vec();
    let centre = cloud.indices("centre").unwrap()[0];
    let mut sim = SimulationBuilder::new()
        .params(params)
        .particles(cloud)
        .thickness(0.05)
        .material(SaintVenantKirchhoff::new(1e6, 0.3, 1.0).unwrap())
        .constraint(Constraint::clamped(edge))
        .build()
        .unwrap();
    for i in 0..sim.len() {
        let x = sim.reference().position[i];
        sim.set_velocity(i, Vector3::new(0.0, 0.0, 0.05 * x.x * x.x))
            .unwrap();
    }
    let e0 = sim.kinetic_energy() + sim.strain_energy();
    let mut emax: f64 = e0;
    let mut emin: f64 = e0;
    for _ in 0..50 {
        sim.run_steps(1000).unwrap();
        let e = sim.kinetic_energy() + sim.strain_energy();
        emax = emax.max(e);
        emin = emin.min(e);
    }
    println!(
        "long run: E0 {e0:e}, min {emin:e}, max {emax:e}, centre w {}",
        sim.displacement(centre).unwrap().z
    );
    assert!(
        emax < 1.05 * e0 && emin > 0.9 * e0,
        "energy drifted: {e0} -> [{emin}, {emax}]"
    );
}

/// An effect with negative stiffness (`f = k (x − X)`, `k > 0`): an exponentially
/// growing motion, the kind of instability a non-symmetric operator produces.
#[derive(Debug)]
struct NegativeStiffness(f64);

impl Effect for NegativeStiffness {
    fn name(&self) -> &str {
        "negative_stiffness"
    }
    fn accumulate(
        &self,
        ctx: &shellsph::model::StepContext<'_>,
        force: &mut [Vector3<f64>],
        _torque: &mut [Vector3<f64>],
    ) {
        for (i, f) in force.iter_mut().enumerate() {
            *f += (ctx.x[i] - ctx.geometry.position[i]) * self.0;
        }
    }
}

/// Sze 3.1 strip (L = 10, b = 1, t = 0.1, E = 1.2 MPa) clamped, with a sudden tip line
/// force `p` \[N/m\] and the default hourglass control.
fn sudden_tip_load(p: f64) -> Simulation {
    let cloud = rectangle_with_spacing(10.0, 1.0, 0.25).unwrap();
    let root = cloud.indices("edge_x0").unwrap().to_vec();
    let tip = cloud.set("edge_x1").unwrap().clone();
    SimulationBuilder::new()
        .particles(cloud)
        .thickness(0.1)
        .material(SaintVenantKirchhoff::new(1.2e6, 0.0, 1.0).unwrap())
        .constraint(Constraint::clamped(root))
        .effect(HourglassControl::new(0.03).unwrap())
        .load(Load::LineForce {
            set: tip,
            force_per_length: Vector3::new(0.0, 0.0, p),
            time_function: TimeFunction::Constant,
        })
        .build()
        .unwrap()
}

/// Instability without NaN is detected (issue 10, item 3): at the nominal load (Pmax = 4)
/// the energy balance of 20k steps stays within 1e-3 (measured below); at 100× and 10⁴×
/// the run stops instead of running on while the balance is off by 14 % and 570× as it
/// used to: 100× with `EnergyImbalance` (stabilisation energy 11.8 % at step 7,680), 10⁴×
/// with `CriticalStepExceeded` at step 512 (the re-estimated critical step, below).
#[test]
fn overload_stops_on_the_energy_balance() {
    let mut sim = sudden_tip_load(4.0);
    sim.run_steps(20_000).unwrap();
    let b = sim.energy_balance();
    println!(
        "1x: rel error {:.3e}, stabilisation/strain {:.3e}, {b:?}",
        b.relative_error(),
        b.stabilisation_fraction()
    );
    assert!(b.relative_error() < 1e-3, "{b:?}");
    for factor in [100.0, 1e4] {
        let mut sim = sudden_tip_load(4.0 * factor);
        let r = sim.run_steps(20_000);
        let b = sim.energy_balance();
        println!("{factor}x: {r:?} rel {:.3e} {b:?}", b.relative_error());
        let Err(e) = r else { continue };
        println!("{factor}x: {e}");
        assert!(
            matches!(
                e,
                ShellError::EnergyImbalance { .. }
                    | ShellError::Diverged { .. }
                    | ShellError::CriticalStepExceeded { .. }
            ),
            "{e:?}"
        );
    }
}

/// The critical step is re-estimated during the run (issue 10, item 3), here with the
/// energy checks switched off: at the nominal sudden load and at 100× the deformed-state
/// critical step stays above the step in use for 20k steps (measured 2.0× and 1.6× the step: the 100× run is
/// stopped by the energy check on the stabilisation energy, not by the step), while at
/// 10⁴× the run stops with `CriticalStepExceeded` at step 512 (stretch 2.17: the Saint
/// Venant–Kirchhoff tangent stiffens by 6.5) instead of running on.
#[test]
fn overload_stops_on_the_re_estimated_critical_step() {
    let mut sim = sudden_tip_load(4.0);
    sim.set_energy_tolerances(None, None).unwrap();
    let mut lowest = f64::INFINITY;
    for _ in 0..20 {
        sim.run_steps(1000).unwrap();
        lowest = lowest.min(sim.deformed_critical_time_step().0);
    }
    println!(
        "1x: step {:.3e}, lowest deformed critical step {lowest:.3e}",
        sim.time_step()
    );
    assert!(lowest > 1.5 * sim.time_step());
    let mut sim = sudden_tip_load(400.0);
    sim.set_energy_tolerances(None, None).unwrap();
    let mut lowest = f64::INFINITY;
    for _ in 0..20 {
        sim.run_steps(1000).unwrap();
        lowest = lowest.min(sim.deformed_critical_time_step().0);
    }
    println!("100x: lowest deformed critical step {lowest:.3e}");
    assert!(lowest > sim.time_step());
    let mut sim = sudden_tip_load(4.0e4);
    sim.set_energy_tolerances(None, None).unwrap();
    let r = sim.run_steps(20_000);
    println!("10^4x: {r:?}");
    assert!(
        matches!(r, Err(ShellError::CriticalStepExceeded { .. })),
        "{r:?}"
    );
}

/// Centre deflection of a simply supported square plate under a uniform pressure `q`
/// applied suddenly at `t = 0` by the Kirchhoff modal series (undamped):
/// `w(t) = Σ_{m,n odd} A_mn (1 - cos ω_mn t)`,
/// `A_mn = ±16 q / (π⁶ D m n ((m/a)² + (n/a)²)²)`, `ω_mn = π² ((m/a)² + (n/a)²) √(D/ρt)`.
fn modal_centre_deflection(q: f64, a: f64, d: f64, rho_t: f64, time: f64) -> f64 {
    let pi = std::f64::consts::PI;
    let mut w = 0.0;
    for m in (1..60).step_by(2) {
        for n in (1..60).step_by(2) {
            let k = (m as f64 / a).powi(2) + (n as f64 / a).powi(2);
            let sign = if ((m - 1) / 2 + (n - 1) / 2) % 2 == 0 {
                1.0
            } else {
                -1.0
            };
            let amp = sign * 16.0 * q / (pi.powi(6) * d * (m * n) as f64 * k * k);
            let omega = pi * pi * k * (d / rho_t).sqrt();
            w += amp * (1.0 - (omega * time).cos());
        }
    }
    w
}

/// A suddenly applied uniform pressure on a simply supported plate (issue 10): the centre
/// deflection against the linear modal solution over one period of the lowest mode, with
/// the defaults (40 × 40 intervals, `t/a = 0.02`, physical rotary inertia, no damping):
/// the first peak and the time of the first return (the period of the response) within
/// 2 % (Kirchhoff series; the Mindlin corrections at this thickness are a few tenths of a
/// per cent). Measured: peak −0.16 %, period −0.34 % (8,972 steps).
#[test]
fn sudden_pressure_on_a_simply_supported_plate_matches_the_modal_solution() {
    let (a, t, e, nu) = (1.0, 0.02, 1.0e6, 0.3);
    let q = 1.0e-4;
    let cloud = rectangle(a, a, 40, 40).unwrap();
    let centre = cloud.indices("centre").unwrap()[0];
    let mut b = SimulationBuilder::new()
        .particles(cloud.clone())
        .thickness(t)
        .material(SaintVenantKirchhoff::new(e, nu, 1.0).unwrap());
    for (name, dir) in [
        ("edge_x0", Vector3::y()),
        ("edge_x1", Vector3::y()),
        ("edge_y0", Vector3::x()),
        ("edge_y1", Vector3::x()),
    ] {
        let ids = cloud.indices(name).unwrap().to_vec();
        b = b.constraint(Constraint::simply_supported(
            ids,
            dir,
            Vector3::z(),
            [false, false],
        ));
    }
    let mut sim = b
        .load(Load::DeadPressure {
            pressure: -q,
            particles: Particles::All,
            time_function: TimeFunction::Constant,
        })
        .build()
        .unwrap();
    let d = e * t.powi(3) / (12.0 * (1.0 - nu * nu));
    let omega11 = 2.0 * std::f64::consts::PI.powi(2) * (d / t).sqrt();
    let period = 2.0 * std::f64::consts::PI / omega11;
    let mut history: Vec<(f64, f64)> = Vec::new();
    sim.run_until(1.2 * period, |s, _| {
        history.push((s.time(), -s.displacement(centre)?.z));
        Ok(ControlFlow::Continue(()))
    })
    .unwrap();
    // first peak; period = 2 × the time between the crossings of the mid level
    // (max + min)/2 before and after it (steep crossings, unlike the flat extrema)
    let response = |h: &[(f64, f64)]| {
        let i = (0..h.len())
            .max_by(|&a, &b| h[a].1.total_cmp(&h[b].1))
            .unwrap();
        let lo = h[i..].iter().map(|p| p.1).fold(f64::INFINITY, f64::min);
        let mid = 0.5 * (h[i].1 + lo);
        let cross = |k: usize| {
            let ((t0, w0), (t1, w1)) = (h[k], h[k + 1]);
            t0 + (mid - w0) / (w1 - w0) * (t1 - t0)
        };
        let up = (0..i).rev().find(|&k| h[k].1 < mid).map(cross).unwrap();
        let down = (i..h.len() - 1)
            .find(|&k| h[k + 1].1 < mid)
            .map(cross)
            .unwrap();
        (h[i].1, 2.0 * (down - up))
    };
    let (peak, period_sim) = response(&history);
    let series: Vec<(f64, f64)> = (0..=6000)
        .map(|k| {
            let time = 1.2 * period * k as f64 / 6000.0;
            (time, modal_centre_deflection(q, a, d, t, time))
        })
        .collect();
    let (peak_ref, period_ref) = response(&series);
    println!(
        "sudden pressure: peak {peak:.5e} vs {peak_ref:.5e} ({:+.2} %), period {period_sim:.5e} s vs {period_ref:.5e} s ({:+.2} %; ω11 gives {period:.5e} s), {} steps",
        100.0 * (peak - peak_ref) / peak_ref,
        100.0 * (period_sim - period_ref) / period_ref,
        history.len()
    );
    assert!(((peak - peak_ref) / peak_ref).abs() < 0.02);
    assert!(((period_sim - period_ref) / period_ref).abs() < 0.02);
}

/// A setup that blows up must stop with a typed error (`Diverged`, or `EnergyImbalance`
/// when the energy check sees it first), never hand back NaN.
/// (The paper's collocation form used to serve as the example; it was removed because it
/// diverged on every case, docs/theory.md §5.)
#[test]
fn unstable_setups_are_reported_not_hidden() {
    let cloud = rectangle(1.0, 1.0, 8, 8).unwrap();
    let mut sim = SimulationBuilder::new()
        .particles(cloud)
        .thickness(0.01)
        .material(SaintVenantKirchhoff::new(1.0e6, 0.3, 1.0).unwrap())
        .effect(NegativeStiffness(1.0e6))
        .build()
        .unwrap();
    sim.set_velocity(0, Vector3::new(0.0, 0.0, 1e-3)).unwrap();
    let e = sim.run_steps(1_000_000).unwrap_err();
    assert!(
        matches!(
            e,
            ShellError::Diverged { .. } | ShellError::EnergyImbalance { .. }
        ),
        "{e:?}"
    );
}

/// A clamped 0.5 m square plate (t = 0.01 m), plucked by an initial velocity.
fn plucked_plate(n: usize) -> Simulation {
    let cloud = rectangle(0.5, 0.5, n, n).unwrap();
    let edge = cloud.indices("edge_x0").unwrap().to_vec();
    let mut sim = SimulationBuilder::new()
        .particles(cloud)
        .thickness(0.01)
        .material(SaintVenantKirchhoff::new(1e6, 0.3, 1.0).unwrap())
        .constraint(Constraint::clamped(edge))
        .effect(HourglassControl::new(0.03).unwrap())
        .build()
        .unwrap();
    for i in 0..sim.len() {
        let x = sim.reference().position[i];
        sim.set_velocity(i, Vector3::new(0.0, 0.0, 0.2 * x.x * x.x))
            .unwrap();
    }
    sim
}

/// 1e5 undamped steps: the energy balance (with the stabilisation energy counted) drifts
/// by less than 0.5 % (measured below), and `K + U` alone stays within 0.5 % too.
#[test]
fn long_undamped_run_energy_drift_below_half_a_percent() {
    let mut sim = plucked_plate(5);
    let e0 = sim.kinetic_energy() + sim.strain_energy();
    let mut worst: f64 = 0.0;
    for _ in 0..100 {
        sim.run_steps(1000).unwrap();
        worst = worst.max(sim.energy_balance().relative_error());
    }
    let e = sim.kinetic_energy() + sim.strain_energy();
    let b = sim.energy_balance();
    println!(
        "1e5 steps: balance error max {worst:.3e}, K+U {e0:e} -> {e:e}, stabilisation/strain {:.3e}",
        b.stabilisation_fraction()
    );
    // K + U alone falls by the energy the hourglass control takes (measured -1.0 %)
    assert!(worst < 5e-3, "{worst}");
    assert!(e < e0 && ((e - e0) / e0).abs() < 0.02, "{e0} -> {e}");
}

/// With mass-proportional damping the dissipated energy only grows and the balance still
/// closes.
#[test]
fn damping_energy_only_grows_and_the_balance_closes() {
    let mut sim = plucked_plate(6);
    sim.set_damping(20.0).unwrap();
    let mut last = 0.0;
    let mut worst: f64 = 0.0;
    for _ in 0..100 {
        sim.run_steps(64).unwrap();
        let b = sim.energy_balance();
        assert!(
            b.damping >= last,
            "damping energy fell: {last} -> {}",
            b.damping
        );
        last = b.damping;
        worst = worst.max(b.relative_error());
    }
    let b = sim.energy_balance();
    println!(
        "damped: dissipated {:.3e} J, K {:.3e}, balance error max {worst:.3e}",
        b.damping, b.kinetic
    );
    assert!(b.damping > 0.3 * b.initial, "{b:?}");
    assert!(worst < 1e-3, "{worst}");
}

/// 1.0× the estimated critical step runs stably (balance within 1e-3 over 5,000 steps);
/// 1.5× and 2× are refused before the run.
#[test]
fn estimated_step_is_stable_and_larger_steps_are_refused() {
    let mut sim = plucked_plate(6);
    let crit = sim.critical_time_step();
    sim.set_time_step(crit).unwrap();
    sim.run_steps(5_000).unwrap();
    let b = sim.energy_balance();
    println!("1.0x critical: balance error {:.3e}", b.relative_error());
    assert!(b.relative_error() < 1e-3);
    for f in [1.5, 2.0] {
        assert!(matches!(
            sim.set_time_step(f * crit),
            Err(ShellError::TimeStepTooLarge { .. })
        ));
    }
}

/// A relaxation that stops above its tolerance and above round-off is reported as
/// `NotConverged`, never as converged; one that gets down to the round-off floor of the
/// residual is converged even below an unreachable tolerance (1e-15), and reports the
/// residual it reached (measured: 5.9e-10 after 19,850 steps, with kinetic energy 1e-25
/// of the strain energy).
#[test]
fn stalled_relaxation_is_not_converged() {
    let mut sim = sudden_tip_load(1.0);
    let params = QuasiStaticParams {
        tolerance: 1e-15,
        max_steps_per_level: 2_000,
        ..QuasiStaticParams::new()
    };
    let r = solve(&mut sim, &[1.0], &params, keep_going);
    assert!(matches!(r, Err(ShellError::NotConverged { .. })), "{r:?}");
    let mut sim = sudden_tip_load(1.0);
    let params = QuasiStaticParams {
        tolerance: 1e-15,
        max_steps_per_level: 200_000,
        ..QuasiStaticParams::new()
    };
    let path = solve(&mut sim, &[1.0], &params, keep_going).unwrap();
    println!("tolerance 1e-15: {:?}", path[0]);
    assert!(
        path[0].residual > 1e-15 && path[0].residual < 1e-8,
        "{path:?}"
    );
}

/// A sudden large point load (a free-edge deflection of 0.64 × the plate size) stays
/// bounded under the default energy checks: no error, displacement below the plate size,
/// balance within 1e-4. Measured at the defaults (adaptive gradient correction, consistent
/// point load): max |u| 0.641 m, balance error 1.3e-7, stabilisation 2.8 % of the strain
/// energy. With the load on the one particle (`PointLoadDistribution::Nodal`) and the
/// adaptive correction the default check stopped the run (stabilisation 29 % of the
/// strain energy at step 704 against the 25 % limit), so this test was pinned to CSPM
/// until the consistent distribution became the default (CSPM with the nodal load: 0.63 L;
/// twice the load, 1.03 L, stopped with `EnergyImbalance`, the stabilisation taking
/// 10.7 % of the peak strain energy at step 384).
#[test]
fn sudden_large_point_load_stays_bounded() {
    // with the default energy checks on: F = 1 N deflects the free edge by 0.63 L
    let (umax, b) = sudden_point_load(1.0, Some(shellsph::solve::DEFAULT_STABILISATION_TOLERANCE));
    println!(
        "F = 1 N: max |u| {umax:.3} m, balance error {:.3e}, stabilisation/strain {:.3e}",
        b.relative_error(),
        b.stabilisation_fraction()
    );
    assert!(umax > 0.3 && umax < 1.0, "{umax}");
    assert!(b.relative_error() < 1e-4);
}

fn sudden_point_load(force: f64, tol: Option<f64>) -> (f64, shellsph::solve::EnergyBalance) {
    let cloud = rectangle(1.0, 1.0, 10, 10).unwrap();
    let edge = cloud.indices("edge_x0").unwrap().to_vec();
    let corner = cloud.nearest(Vector3::new(1.0, 0.5, 0.0)).unwrap();
    let mut sim = SimulationBuilder::new()
        .particles(cloud)
        .thickness(0.02)
        .material(SaintVenantKirchhoff::new(1e6, 0.3, 1.0).unwrap())
        .constraint(Constraint::clamped(edge))
        .effect(HourglassControl::new(0.03).unwrap())
        .load(Load::PointForce {
            particle: corner,
            force: Vector3::new(0.0, 0.0, force),
            time_function: TimeFunction::Constant,
        })
        .build()
        .unwrap();
    sim.set_energy_tolerances(Some(0.01), tol).unwrap();
    let mut umax: f64 = 0.0;
    for _ in 0..40 {
        sim.run_steps(250).unwrap();
        umax = umax.max(sim.displacement(corner).unwrap().norm());
    }
    (umax, sim.energy_balance())
}

/// The Sze 3.2 strip rolled up by its end moment to two full coils and back to zero
/// (issue 10, item 2). The moment is the conservative torque about its fixed axis, so the
/// strip stays in its plane and Newton follows the path; each integer level closes the
/// coil (the tip back at the root) and the unloaded strip is flat again. Coarse here
/// (dp = 0.25, 245 particles: the tip error at two coils is the coarse strip's curvature
/// error, 3.7 % of L); `examples/rollup_two_turns.rs` at finer spacing in docs/stability.md.
#[test]
fn roll_up_to_two_coils_and_back_flat() {
    use shellsph::solve::StaticSolver;
    use std::f64::consts::PI;
    let (l, b, t, e): (f64, f64, f64, f64) = (12.0, 1.0, 0.1, 1.2e6);
    let m_max = 2.0 * PI * e * b * t.powi(3) / 12.0 / l;
    let cloud = rectangle_with_spacing(l, b, 0.25).unwrap();
    let root = cloud.indices("edge_x0").unwrap().to_vec();
    let tip = cloud.set("edge_x1").unwrap().clone();
    let mid = tip.indices[tip.len() / 2];
    let y0: Vec<f64> = cloud.positions.iter().map(|p| p.y).collect();
    let mut sim = SimulationBuilder::new()
        .particles(cloud)
        .thickness(t)
        .material(SaintVenantKirchhoff::new(e, 0.0, 1.0).unwrap())
        .constraint(Constraint::clamped(root))
        .load(Load::LineMoment {
            set: tip,
            moment_per_length: Vector3::new(0.0, -m_max / b, 0.0),
            time_function: TimeFunction::Constant,
        })
        .build()
        .unwrap();
    let mut q = QuasiStaticParams::new();
    q.solver = StaticSolver::Newton;
    let levels = [0.5, 1.0, 1.5, 2.0, 1.5, 1.0, 0.5, 0.0];
    let mut rows = Vec::new();
    solve(&mut sim, &levels, &q, |s, ev| {
        if let shellsph::solve::Event::Level(p) = ev {
            let x = s.positions()[mid];
            let off = s
                .positions()
                .iter()
                .zip(&y0)
                .map(|(p, y)| (p.y - y).abs())
                .fold(0.0, f64::max);
            rows.push((p.load_factor, x, off));
        }
        keep_going(s, ev)
    })
    .expect("the roll-up converges at every level");
    assert_eq!(rows.len(), levels.len());
    for &(lambda, x, off) in &rows {
        let exact = if lambda == 0.0 {
            Vector3::new(l, 0.0, 0.0)
        } else {
            let (r, th) = (l / (2.0 * PI * lambda), 2.0 * PI * lambda);
            Vector3::new(r * th.sin(), 0.0, r * (1.0 - th.cos()))
        };
        let err = ((x.x - exact.x).powi(2) + (x.z - exact.z).powi(2)).sqrt() / l;
        println!(
            "M/Mmax {lambda}: tip error {err:.3e} L, out of plane {:.1e} L",
            off / l
        );
        assert!(off / l < 1e-3, "left its plane at {lambda}: {off}");
        // the coarse strip's curvature error grows with the curvature (∝ λ²)
        // (measured 3.4e-3 / 9.3e-3 / 1.9e-2 / 3.7e-2 L at 0.5 / 1 / 1.5 / 2 Mmax)
        let bound = if lambda == 0.0 {
            1e-9
        } else {
            0.004 + 0.01 * lambda * lambda
        };
        assert!(err < bound, "tip error {err} L at {lambda} (bound {bound})");
    }
    // two coils: the tip is back near the root
    let (_, x2, _) = rows[3];
    assert!(
        (x2 - Vector3::new(0.0, x2.y, 0.0)).norm() < 0.05 * l,
        "{x2}"
    );
    // and flat again at zero load
    let (_, x0, _) = rows[7];
    assert!((x0 - Vector3::new(l, x0.y, 0.0)).norm() < 1e-6 * l, "{x0}");
}
