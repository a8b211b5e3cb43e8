//! Optional effects: energy behaviour, hourglass control, and "off costs nothing".

use nalgebra::Vector3;
use shellsph::model::Constraint;
use shellsph::model::rectangle;
use shellsph::model::{
    ArtificialViscosity, Effect, HourglassControl, KelvinVoigtDamping, SetupContext, StepContext,
};
use shellsph::shell::SaintVenantKirchhoff;
use shellsph::solve::Parallelism;
use shellsph::solve::Simulation;
use shellsph::solve::SimulationBuilder;
use shellsph::solve::SolverParams;
use shellsph::solve::keep_going;
use shellsph::solve::{QuasiStaticParams, solve};
use shellsph::sph::KernelKind;

const N: usize = 16;

/// A free 1 × 1 plate, t = 0.02, steel-like ratios, with optional effects.
/// The solver defaults without the default stabilisation: a bare plate for the effects
/// to be measured on one by one.
fn bare() -> SolverParams {
    SolverParams {
        hourglass: 0.0,
        ..SolverParams::new()
    }
}

fn plate(effects: Vec<Box<dyn FnOnce(SimulationBuilder) -> SimulationBuilder>>) -> Simulation {
    let mut b = SimulationBuilder::new()
        .params(bare())
        .particles(rectangle(1.0, 1.0, N, N).unwrap())
        .thickness(0.02)
        .material(SaintVenantKirchhoff::new(1.0e6, 0.3, 1.0).unwrap());
    for e in effects {
        b = e(b);
    }
    b.build().unwrap()
}

/// Smooth transverse initial velocity `v_z = A sin(πx) sin(πy)` plus a small in-plane part.
fn pluck(sim: &mut Simulation, a: f64) {
    use std::f64::consts::PI;
    for i in 0..sim.len() {
        let x = sim.reference().position[i];
        let s = (PI * x.x).sin() * (PI * x.y).sin();
        sim.set_velocity(i, Vector3::new(0.1 * a * s, 0.0, a * s))
            .unwrap();
    }
}

/// In-plane initial velocity `v_x = A sin(πx) sin(πy)` (membrane waves, where the
/// pairwise artificial viscosity acts).
fn stretch(sim: &mut Simulation, a: f64) {
    use std::f64::consts::PI;
    for i in 0..sim.len() {
        let x = sim.reference().position[i];
        sim.set_velocity(
            i,
            Vector3::new(a * (PI * x.x).sin() * (PI * x.y).sin(), 0.0, 0.0),
        )
        .unwrap();
    }
}

fn energy(sim: &mut Simulation) -> f64 {
    sim.kinetic_energy() + sim.strain_energy()
}

#[test]
fn undamped_free_plate_conserves_energy() {
    let mut sim = plate(vec![]);
    pluck(&mut sim, 1e-3);
    let e0 = energy(&mut sim);
    let mut worst: f64 = 0.0;
    for _ in 0..2000 {
        sim.step().unwrap();
        worst = worst.max((energy(&mut sim) - e0).abs() / e0);
    }
    assert!(
        worst < 1e-3,
        "relative energy drift {worst:e} over 2000 steps"
    );
    // and something did move: strain energy was exchanged with kinetic energy
    assert!(sim.strain_energy() > 1e-3 * e0);
}

fn assert_dissipates(mut sim: Simulation, name: &str, membrane: bool) -> f64 {
    if membrane {
        stretch(&mut sim, 1e-2);
    } else {
        pluck(&mut sim, 1e-2);
    }
    let e0 = energy(&mut sim);
    let mut prev = e0;
    // sampled every 100 steps: the central-difference energy of the positions and
    // half-step-free velocities fluctuates by O(Δt²) (~1e-6 relative here), far below
    // what the effect removes over 100 steps
    for k in 0..20 {
        sim.run_steps(100).unwrap();
        let e = energy(&mut sim);
        assert!(
            e <= prev * (1.0 + 1e-5),
            "{name}: energy rose at sample {k}: {prev:e} -> {e:e}"
        );
        prev = e;
    }
    assert!(
        prev < 0.997 * e0,
        "{name}: too little dissipation: {e0:e} -> {prev:e}"
    );
    prev / e0
}

#[test]
fn artificial_viscosity_and_kelvin_voigt_dissipate() {
    // η = 20 % of the critical step (stable at the default safety 0.5): damps the
    // grid-scale modes strongly, the smooth ones a little (ζ = η ω / 2)
    let eta = 0.2 * plate(vec![]).critical_time_step();
    let av = plate(vec![Box::new(|b| {
        b.effect(ArtificialViscosity::new(1.0, 1.0).unwrap())
    })]);
    let kv = plate(vec![Box::new(move |b| {
        b.effect(KelvinVoigtDamping::new(eta).unwrap())
    })]);
    let r_av = assert_dissipates(av, "artificial viscosity", true);
    let r_kv = assert_dissipates(kv, "Kelvin-Voigt", false);
    let kv2 = plate(vec![Box::new(move |b| {
        b.effect(KelvinVoigtDamping::new(eta).unwrap())
    })]);
    let r_kv2 = assert_dissipates(kv2, "Kelvin-Voigt (membrane)", true);
    eprintln!(
        "energy left after 2000 steps: AV (membrane) {r_av:.4}, KV (bending) {r_kv:.4}, KV (membrane) {r_kv2:.4}"
    );
}

/// The Kelvin–Voigt forces are `-∂ℛ/∂(v, ω)`: their power is exactly `-2ℛ ≤ 0`, and they
/// vanish for rigid velocity fields, on a deformed state.
#[test]
fn kelvin_voigt_is_exactly_dissipative_and_objective() {
    let mut sim = plate(vec![]);
    pluck(&mut sim, 1e-1);
    sim.run_steps(300).unwrap();
    let _ = sim.strain_energy();
    let mut kv = KelvinVoigtDamping::new(1e-4).unwrap();
    let kernel = KernelKind::WendlandC2;
    kv.init(&SetupContext {
        geometry: sim.reference(),
        material: sim.material(),
        kernel: &kernel,
        sets: &Default::default(),
    })
    .unwrap();
    let n = sim.len();
    let d = sim.directors().to_vec();
    // pseudo-random velocities, angular velocities perpendicular to d
    let mut seed = 12345u64;
    let mut rnd = || {
        seed = seed
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        ((seed >> 11) as f64 / (1u64 << 53) as f64) - 0.5
    };
    let v: Vec<Vector3<f64>> = (0..n).map(|_| Vector3::new(rnd(), rnd(), rnd())).collect();
    let om: Vec<Vector3<f64>> = (0..n)
        .map(|i| {
            let w = Vector3::new(rnd(), rnd(), rnd());
            w - d[i] * d[i].dot(&w)
        })
        .collect();
    let power = |v: &[Vector3<f64>], om: &[Vector3<f64>]| {
        let ctx = StepContext {
            geometry: sim.reference(),
            material: sim.material(),
            x: sim.positions(),
            v,
            d: &d,
            omega: om,
            stress: sim.stresses(),
            time: 0.0,
            load_factor: None,
            parallelism: Parallelism::Serial,
        };
        let (mut f, mut t) = (vec![Vector3::zeros(); n], vec![Vector3::zeros(); n]);
        kv.accumulate(&ctx, &mut f, &mut t);
        let p: f64 = (0..n).map(|i| f[i].dot(&v[i]) + t[i].dot(&om[i])).sum();
        let fmax = f.iter().map(|x| x.norm()).fold(0.0, f64::max);
        (p, kv.dissipation(&ctx), fmax)
    };
    let (p, diss, _) = power(&v, &om);
    assert!(diss > 0.0);
    assert!(p < 0.0);
    assert!(
        (p + diss).abs() <= 1e-10 * diss,
        "power {p:e} vs -2R {:e}",
        -diss
    );
    // rigid motion: v = c + w × x, director rate w × d (ω = w minus its drilling part)
    let (c, w) = (Vector3::new(0.3, -0.2, 0.1), Vector3::new(0.5, 0.7, -0.4));
    let vr: Vec<Vector3<f64>> = sim.positions().iter().map(|x| c + w.cross(x)).collect();
    let omr: Vec<Vector3<f64>> = d.iter().map(|di| w - di * di.dot(&w)).collect();
    let (pr, dr, fr) = power(&vr, &omr);
    let (_, _, fref) = power(&v, &om);
    assert!(
        dr <= 1e-20 * diss.max(1.0) + 1e-24,
        "rigid dissipation {dr:e}"
    );
    assert!(
        pr.abs() < 1e-12 * diss.max(1e-30) + 1e-18,
        "rigid power {pr:e}"
    );
    assert!(fr <= 1e-9 * fref, "rigid-motion force {fr:e} vs {fref:e}");
}

/// A quasi-static answer does not depend on the Kelvin–Voigt damping (it vanishes at rest).
#[test]
fn kelvin_voigt_leaves_static_answer_unchanged() {
    let solve_with = |kv: bool| {
        let cloud = shellsph::model::rectangle_with_spacing(10.0, 1.0, 0.25).unwrap();
        let root = cloud.indices("edge_x0").unwrap().to_vec();
        let tip = cloud.set("edge_x1").unwrap().clone();
        let mid = tip.indices[tip.len() / 2];
        let mut b = SimulationBuilder::new()
            .particles(cloud)
            .thickness(0.1)
            .material(SaintVenantKirchhoff::new(1.2e6, 0.0, 1.0).unwrap())
            .constraint(Constraint::clamped(root))
            .load(shellsph::model::Load::LineForce {
                set: tip,
                force_per_length: Vector3::new(0.0, 0.0, 0.04),
                time_function: shellsph::model::TimeFunction::Constant,
            });
        if kv {
            b = b.effect(KelvinVoigtDamping::new(3.5e-6).unwrap());
        }
        let mut sim = b.build().unwrap();
        let q = QuasiStaticParams {
            tolerance: 1e-7,
            ..QuasiStaticParams::new()
        };
        solve(&mut sim, &[1.0], &q, keep_going).unwrap();
        sim.displacement(mid).unwrap().z
    };
    let (w0, w1) = (solve_with(false), solve_with(true));
    assert!(
        ((w1 - w0) / w0).abs() < 1e-4,
        "static tip deflection {w0} vs {w1} with Kelvin-Voigt"
    );
}

/// Amplitude of the odd–even (checkerboard) transverse mode and the largest |z|.
fn checkerboard(sim: &Simulation) -> (f64, f64) {
    let mut c = 0.0;
    let mut zmax: f64 = 0.0;
    for (k, x) in sim.positions().iter().enumerate() {
        let (i, j) = (k % (N + 1), k / (N + 1));
        let s = if (i + j) % 2 == 0 { 1.0 } else { -1.0 };
        c += s * x.z;
        zmax = zmax.max(x.z.abs());
    }
    (c / sim.len() as f64, zmax)
}

fn run_checkerboard(hourglass: bool) -> (f64, f64, f64) {
    // with: the builder's default stabilisation; without: switched off
    let params = if hourglass {
        SolverParams::new()
    } else {
        bare()
    };
    let mut sim = SimulationBuilder::new()
        .params(params)
        .particles(rectangle(1.0, 1.0, N, N).unwrap())
        .thickness(0.02)
        .material(SaintVenantKirchhoff::new(1.0e6, 0.3, 1.0).unwrap())
        .build()
        .unwrap();
    let eps = 1e-5;
    for k in 0..sim.len() {
        let (i, j) = (k % (N + 1), k / (N + 1));
        let s = if (i + j) % 2 == 0 { 1.0 } else { -1.0 };
        let x = sim.reference().position[k] + Vector3::new(0.0, 0.0, s * eps);
        sim.set_position(k, x).unwrap();
    }
    let (c0, _) = checkerboard(&sim);
    let mut peak: f64 = 0.0;
    let mut zpeak: f64 = 0.0;
    for _ in 0..100 {
        sim.run_steps(100).unwrap();
        let (c, z) = checkerboard(&sim);
        peak = peak.max(c.abs());
        zpeak = zpeak.max(z);
    }
    (c0.abs(), peak, zpeak)
}

#[test]
fn checkerboard_mode_does_not_grow() {
    let (c0, peak_off, z_off) = run_checkerboard(false);
    let (_, peak_on, z_on) = run_checkerboard(true);
    eprintln!(
        "checkerboard amplitude: start {c0:e}; 10,000 steps peak without HG {peak_off:e} (max |z| {z_off:e}), with HG {peak_on:e} (max |z| {z_on:e})"
    );
    // energy conservation bounds the mode without control; it must not grow. The largest
    // single |z| may exceed the initial amplitude where the conserved energy focuses
    // locally (measured 3.0x with either gradient correction); an unstable mode would grow
    // exponentially past any such bound within 10,000 steps
    assert!(
        peak_off <= 1.05 * c0 && z_off < 5.0 * c0,
        "without hourglass control: {peak_off:e} from {c0:e}"
    );
    assert!(
        peak_on <= 1.05 * c0 && z_on < 5.0 * c0,
        "with hourglass control: {peak_on:e} from {c0:e}"
    );
}

/// Effects that are present but zero change nothing, bit for bit, compared with a build
/// without effect objects (so "off" = "absent" costs nothing and changes nothing).
#[test]
fn zero_effects_are_bit_identical_to_no_effects() {
    let run = |with: bool| {
        let mut b = SimulationBuilder::new()
            .params(bare())
            .particles(rectangle(1.0, 1.0, N, N).unwrap())
            .thickness(0.02)
            .material(SaintVenantKirchhoff::new(1.0e6, 0.3, 1.0).unwrap());
        if with {
            b = b
                .effect(ArtificialViscosity::new(0.0, 0.0).unwrap())
                .effect(HourglassControl::new(0.0).unwrap())
                .effect(KelvinVoigtDamping::new(0.0).unwrap());
        }
        let mut sim = b.build().unwrap();
        pluck(&mut sim, 1e-2);
        sim.run_steps(300).unwrap();
        sim.positions().to_vec()
    };
    let (a, b) = (run(false), run(true));
    assert!(a.iter().zip(&b).all(|(p, q)| p.x.to_bits() == q.x.to_bits()
        && p.y.to_bits() == q.y.to_bits()
        && p.z.to_bits() == q.z.to_bits()));
}

/// The builder's defaults carry the stabilisation (opt out with `hourglass = 0`); one the
/// user gives replaces it rather than adding a second.
#[test]
fn the_default_stabilisation_is_on_and_replaceable() {
    let build = |p: SolverParams, extra: bool| {
        let mut b = SimulationBuilder::new()
            .params(p)
            .particles(rectangle(1.0, 1.0, N, N).unwrap())
            .thickness(0.02)
            .material(SaintVenantKirchhoff::new(1.0e6, 0.3, 1.0).unwrap());
        if extra {
            b = b.effect(HourglassControl::new(0.1).unwrap());
        }
        b.build().unwrap()
    };
    assert_eq!(
        build(SolverParams::new(), false).effect_names(),
        ["hourglass_control"]
    );
    assert_eq!(
        build(SolverParams::new(), true).effect_names(),
        ["hourglass_control"]
    );
    assert!(build(bare(), false).effect_names().is_empty());
    let bad = SolverParams {
        hourglass: -1.0,
        ..SolverParams::new()
    };
    assert!(
        SimulationBuilder::new()
            .params(bad)
            .particles(rectangle(1.0, 1.0, N, N).unwrap())
            .thickness(0.02)
            .material(SaintVenantKirchhoff::new(1.0e6, 0.3, 1.0).unwrap())
            .build()
            .is_err()
    );
}

#[test]
fn bad_effect_parameters_are_errors() {
    assert!(KelvinVoigtDamping::new(-1.0).is_err());
    assert!(KelvinVoigtDamping::new(f64::NAN).is_err());
    assert!(HourglassControl::new(f64::INFINITY).is_err());
    assert!(ArtificialViscosity::new(-0.1, 0.0).is_err());
}

#[test]
fn effect_names_list_the_enabled_effects_in_order() {
    let none = plate(vec![]);
    assert!(none.effect_names().is_empty());
    let sim = plate(vec![
        Box::new(|b| b.effect(KelvinVoigtDamping::new(1e-4).unwrap())),
        Box::new(|b| b.effect(HourglassControl::new(0.03).unwrap())),
        Box::new(|b| b.effect(ArtificialViscosity::new(1.0, 1.0).unwrap())),
    ]);
    assert_eq!(
        sim.effect_names(),
        ["kelvin_voigt", "hourglass_control", "artificial_viscosity"]
    );
}
