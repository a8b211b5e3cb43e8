//! The held row of a constrained edge: its strains are what the boundary condition acts
//! on, so the default (adaptive) gradient correction gives it the second-order weights.
//! On an exact Kirchhoff bending field that satisfies the boundary condition, the held
//! particles then store the energy of the field (a clamp: `½ D κ²`, no transverse shear;
//! a simple support: nothing, the moment vanishes there). With CSPM weights the one-sided
//! gradient of the quadratic part is off by `O(κ h)`, which is a spurious transverse
//! shear under the held rotation of a clamp and a spurious moment at a simple support
//! (docs/theory.md §2, "The default: adaptive").

use nalgebra::Vector3;
use shellsph::model::rectangle;
use shellsph::prelude::*;
use shellsph::shell::{Kinematics, Resultants};
use shellsph::sph::GradientCorrection;

const E: f64 = 1.0e6;
const NU: f64 = 0.3;
const T: f64 = 0.01;

/// Per held particle of the edge `x = 0` of a 1 × 0.5 plate (`nx × ny` intervals) with the
/// constraint `c`, the resultants when the plate is moved to the cylindrical Kirchhoff
/// field `w(x)` with slope `dw(x)` (directors along the deformed normal), linear
/// kinematics, no stabilisation.
fn held_resultants(
    (nx, ny): (usize, usize),
    gradient: GradientCorrection,
    constraint: fn(Vec<usize>) -> Constraint,
    w: impl Fn(f64) -> f64,
    dw: impl Fn(f64) -> f64,
) -> Vec<Resultants> {
    let cloud = rectangle(1.0, 0.5, nx, ny).unwrap();
    let edge: Vec<usize> = cloud.indices("edge_x0").unwrap().to_vec();
    let mut params = SolverParams::new();
    params.gradient = gradient;
    params.kinematics = Kinematics::Linear;
    params.hourglass = 0.0;
    let mut sim = SimulationBuilder::new()
        .particles(cloud)
        .thickness(T)
        .material(SaintVenantKirchhoff::new(E, NU, 1.0).unwrap())
        .params(params)
        .constraint(constraint(edge.clone()))
        .build()
        .unwrap();
    let x0: Vec<Vector3<f64>> = sim.reference().position.clone();
    for (i, x) in x0.iter().enumerate() {
        sim.set_position(i, x + Vector3::new(0.0, 0.0, w(x.x)))
            .unwrap();
        // the director along the deformed normal (−w', 0, 1)/|·|: a rotation about y
        sim.rotate_particle(i, Vector3::new(0.0, -dw(x.x).atan(), 0.0))
            .unwrap();
    }
    let r = sim.resultants();
    edge.iter().map(|&k| r[k]).collect()
}

fn bending_stiffness() -> f64 {
    E * T.powi(3) / (12.0 * (1.0 - NU * NU))
}

/// The largest relative error of the clamped row's energy on the grid `nx × ny` under
/// `w = ½ κ x²` (zero deflection and slope at the clamp, uniform curvature κ).
fn clamped_row_error((nx, ny): (usize, usize), g: GradientCorrection) -> f64 {
    let kappa = 1.0e-3;
    let exact = 0.5 * bending_stiffness() * kappa * kappa;
    held_resultants(
        (nx, ny),
        g,
        Constraint::clamped,
        |x| 0.5 * kappa * x * x,
        |x| kappa * x,
    )
    .iter()
    .map(|r| (r.energy / exact - 1.0).abs())
    .fold(0.0, f64::max)
}

#[test]
fn clamped_row_stores_the_bending_energy_without_spurious_shear() {
    let adaptive = clamped_row_error((40, 20), GradientCorrection::Adaptive);
    assert!(
        adaptive < 1e-6,
        "adaptive: held-row energy off by {adaptive:e} of ½Dκ²"
    );
    // the same row with CSPM weights: the one-sided slope of ½κx² is O(κh), a shear
    // strain that the held rotation cannot follow (an energy many times the bending one)
    let cspm = clamped_row_error((40, 20), GradientCorrection::Cspm);
    assert!(
        cspm > 1.0,
        "CSPM: held-row energy off by only {cspm:e} of ½Dκ²"
    );
}

#[test]
fn simply_supported_row_carries_no_spurious_moment() {
    // w = ε (x − x³/3): zero deflection and curvature at the support, slope ε there
    let eps = 1.0e-3;
    // scale: the largest bending moment of the field (x = 1, curvature 2ε) [N]
    let scale = bending_stiffness() * 2.0 * eps;
    let support = |edge: Vec<usize>| Constraint::new(edge, Dofs::PINNED);
    // the in-plane block of the moment resultant M̂ (the plate's frame is the global one)
    let run = |g| -> Vec<f64> {
        held_resultants(
            (40, 20),
            g,
            support,
            |x| eps * (x - x * x * x / 3.0),
            |x| eps * (1.0 - x * x),
        )
        .iter()
        .map(|r| r.m.fixed_view::<2, 2>(0, 0).norm())
        .collect()
    };
    let worst = |m: &[f64]| m.iter().map(|&m| m / scale).fold(0.0, f64::max);
    let adaptive = run(GradientCorrection::Adaptive);
    assert!(
        worst(&adaptive) < 1e-6,
        "adaptive: held-row moment {:e} of the largest moment",
        worst(&adaptive)
    );
    // CSPM: the one-sided gradient of the quadratic rotation field is off by O(h θ″)
    let cspm = run(GradientCorrection::Cspm);
    assert!(
        worst(&cspm) > 1e-3,
        "CSPM: held-row moment only {:e} of the largest moment",
        worst(&cspm)
    );
}

/// The same clamped row on a grid of 4 : 3 cells, the coarse interval across the held edge
/// (30 × 20 intervals, `dx = 1/30`, `dy = 1/40`): `rectangle` gives the geometric mean
/// `sqrt(dx dy)` as the spacing, so the support reaches two rows inward and the row's
/// quadratic fit holds, as on square cells. With the smaller interval as the spacing (the
/// releases before) the support reached a single row inward below `dy/dx = 0.77`, the fit
/// was singular and the row kept its CSPM weights: a simply supported plate 40 × 30 read
/// −2.1 % where 40 × 32 read +0.9 % (now +1.19 / +1.11 %, docs/geometry.md §9).
#[test]
fn a_grid_of_oblong_cells_keeps_the_second_order_held_row() {
    let e = clamped_row_error((30, 20), GradientCorrection::Adaptive);
    assert!(e < 1e-6, "held-row energy off by {e:e} of ½Dκ²");
}
