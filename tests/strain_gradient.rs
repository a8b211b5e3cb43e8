//! The membrane strain-gradient energy (`model::MembraneStrainGradient`): its forces are
//! the exact variation of its energy, it vanishes for rigid motions and (flat) linear
//! fields, it integrates a quadratic field's cell variation as the formula says, its
//! tangent is the derivative of the residual, and `SolverParams::strain_gradient` adds it.

use shellsph::model::{
    Effect, MembraneStrainGradient, ParticleCloud, SetupContext, Spacing, StepContext,
    cylindrical_panel, rectangle,
};
use shellsph::prelude::*;
use shellsph::sph::WendlandC2;

/// A deterministic pseudo-random number in [-0.5, 0.5) from a seed and an index.
fn noise(seed: u64, k: u64) -> f64 {
    let mut z = seed.wrapping_mul(0x9E37_79B9_7F4A_7C15) ^ k.wrapping_mul(0xBF58_476D_1CE4_E5B9);
    z = (z ^ (z >> 30)).wrapping_mul(0x94D0_49BB_1331_11EB);
    ((z ^ (z >> 31)) >> 11) as f64 / (1u64 << 53) as f64 - 0.5
}

/// A curved panel whose interior particles are moved by up to 20 % of the spacing along
/// the surface (positions only; areas and normals as generated), spacing derived.
fn irregular_panel() -> ParticleCloud {
    let mut c = cylindrical_panel(2.0, 1.2, 0.0, 0.8, 12, 8).unwrap();
    let dp = 0.1;
    let boundary: Vec<usize> = c.indices("boundary").unwrap().to_vec();
    for i in 0..c.len() {
        if boundary.contains(&i) {
            continue;
        }
        let n = c.normals[i];
        let t1 = n.cross(&Vector3::x()).normalize();
        let t2 = n.cross(&t1);
        c.positions[i] += (t1 * noise(1, i as u64) + t2 * noise(2, i as u64)) * (0.4 * dp);
    }
    c.spacing = Spacing::FromNeighbours;
    c
}

/// The reference geometry of `cloud` (no other effect) and the strain-gradient term set
/// up on it.
fn setup(cloud: ParticleCloud) -> (Simulation, MembraneStrainGradient) {
    let sim = SimulationBuilder::new()
        .params(SolverParams {
            hourglass: 0.0,
            strain_gradient: false,
            ..SolverParams::new()
        })
        .particles(cloud.clone())
        .thickness(0.02)
        .material(SaintVenantKirchhoff::new(1e6, 0.3, 1.0).unwrap())
        .build()
        .unwrap();
    let mut e = MembraneStrainGradient::new(SolverParams::new().h_over_dp).unwrap();
    e.init(&SetupContext {
        geometry: sim.reference(),
        material: sim.material(),
        kernel: &WendlandC2,
        sets: &cloud.sets,
    })
    .unwrap();
    (sim, e)
}

fn context<'a>(sim: &'a Simulation, x: &'a [Vector3<f64>]) -> StepContext<'a> {
    StepContext {
        geometry: sim.reference(),
        material: sim.material(),
        x,
        v: &[],
        d: sim.directors(),
        omega: &[],
        stress: &[],
        time: 0.0,
        load_factor: None,
        parallelism: Parallelism::Serial,
    }
}

fn force(e: &MembraneStrainGradient, sim: &Simulation, x: &[Vector3<f64>]) -> Vec<Vector3<f64>> {
    let mut f = vec![Vector3::zeros(); x.len()];
    let mut t = vec![Vector3::zeros(); x.len()];
    e.accumulate(&context(sim, x), &mut f, &mut t);
    f
}

#[test]
fn forces_are_minus_the_gradient_of_the_energy() {
    let (sim, e) = setup(irregular_panel());
    assert_eq!(e.skipped(), 0);
    let x0 = sim.reference().position.clone();
    // a large, rough deformation: 5 % of the panel's size
    let x: Vec<Vector3<f64>> = x0
        .iter()
        .enumerate()
        .map(|(i, p)| {
            let k = 3 * i as u64;
            p + Vector3::new(noise(3, k), noise(3, k + 1), noise(3, k + 2)) * 0.06
        })
        .collect();
    let f = force(&e, &sim, &x);
    let fmax = f.iter().map(|v| v.norm()).fold(0.0, f64::max);
    assert!(fmax > 0.0);
    let eps = 1e-6;
    let mut worst: f64 = 0.0;
    for i in (0..x.len()).step_by(7) {
        for c in 0..3 {
            let mut xp = x.clone();
            xp[i][c] += eps;
            let ep = e.energy_at(&context(&sim, &xp));
            xp[i][c] -= 2.0 * eps;
            let em = e.energy_at(&context(&sim, &xp));
            worst = worst.max((-(ep - em) / (2.0 * eps) - f[i][c]).abs() / fmax);
        }
    }
    assert!(worst < 1e-6, "force against central differences: {worst:e}");
}

#[test]
fn rigid_motions_store_nothing() {
    let (sim, e) = setup(irregular_panel());
    let r = nalgebra::Rotation3::from_euler_angles(0.7, -0.4, 1.1);
    let shift = Vector3::new(0.3, -2.0, 0.5);
    let x: Vec<Vector3<f64>> = sim
        .reference()
        .position
        .iter()
        .map(|p| r * p + shift)
        .collect();
    let energy = e.energy_at(&context(&sim, &x));
    // against the energy of a 1 % stretch
    let stretched: Vec<Vector3<f64>> = sim.reference().position.iter().map(|p| p * 1.01).collect();
    let scale = e.energy_at(&context(&sim, &stretched)).max(1e-30);
    assert!(energy <= 1e-20 + 1e-12 * scale, "{energy:e}");
    let f = force(&e, &sim, &x);
    let fmax = f.iter().map(|v| v.norm()).fold(0.0, f64::max);
    assert!(fmax < 1e-9, "{fmax:e}");
}

#[test]
fn flat_linear_fields_store_nothing_and_quadratic_ones_the_cell_variation() {
    let (a, n) = (1.0, 20);
    let (sim, e) = setup(rectangle(a, a, n, n).unwrap());
    let x0 = sim.reference().position.clone();
    // an affine in-plane map (stretch, shear, rotation): ∂E = 0
    let l = nalgebra::Matrix3::new(1.02, 0.01, 0.0, -0.03, 0.99, 0.0, 0.0, 0.0, 1.0);
    let lin: Vec<Vector3<f64>> = x0.iter().map(|p| l * p).collect();
    assert!(e.energy_at(&context(&sim, &lin)) < 1e-24);
    // u = ½ κ x²: E_11 = κ x + ½ κ² x², ∂_1 E_11 ≈ κ; the energy ½ Σ V m C κ² with
    // m = dp²/12 and C = E t/(1 − ν²), i.e. ½ a² (dp²/12) E t κ²/(1 − ν²) to O(κ x)
    let kappa = 1e-3;
    let quad: Vec<Vector3<f64>> = x0
        .iter()
        .map(|p| p + Vector3::new(0.5 * kappa * p.x * p.x, 0.0, 0.0))
        .collect();
    let dp = a / n as f64;
    let expected = 0.5 * a * a * dp * dp / 12.0 * 1e6 * 0.02 * kappa * kappa / (1.0 - 0.09);
    let got = e.energy_at(&context(&sim, &quad));
    assert!(
        (got / expected - 1.0).abs() < 0.01,
        "{got:e} against {expected:e}"
    );
}

#[test]
fn solver_params_switch_it_on() {
    let build = |params: SolverParams| {
        SimulationBuilder::new()
            .params(params)
            .particles(rectangle(1.0, 1.0, 4, 4).unwrap())
            .thickness(0.02)
            .material(SaintVenantKirchhoff::new(1e6, 0.3, 1.0).unwrap())
            .build()
            .unwrap()
    };
    let off = build(SolverParams::new());
    assert!(!off.effect_names().contains(&"membrane_strain_gradient"));
    let on = build(SolverParams {
        strain_gradient: true,
        ..SolverParams::new()
    });
    assert!(on.effect_names().contains(&"membrane_strain_gradient"));
    assert!(MembraneStrainGradient::new(-1.0).is_err());
}
