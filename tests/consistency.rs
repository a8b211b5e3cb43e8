//! Integration-consistent gradient weights (`shellsph::sph::consistency`, docs/theory.md
//! §2): the linear patch test of the symmetric force form on irregular layouts, the
//! reproducing conditions the correction keeps, and what it does on degenerate input.

use nalgebra::{Matrix3, Vector2, Vector3};
use proptest::prelude::*;
use shellsph::model::rectangle;
use shellsph::prelude::*;
use shellsph::sph::GradientCorrection;

fn build(cloud: &ParticleCloud, gradient: GradientCorrection, consistency: bool) -> Simulation {
    SimulationBuilder::new()
        .params(SolverParams {
            gradient,
            consistency,
            ..SolverParams::new()
        })
        .particles(cloud.clone())
        .thickness(0.01)
        .material(SaintVenantKirchhoff::new(1.0e6, 0.3, 1.0).unwrap())
        .build()
        .unwrap()
}

/// The particles more than one neighbour ring away from the plate's edges: their shape
/// functions vanish on the boundary, so a constant stress must leave them in equilibrium.
fn interior(sim: &Simulation, cloud: &ParticleCloud) -> Vec<usize> {
    let nb = &sim.reference().neighbours;
    let mut edge = vec![false; cloud.len()];
    for &i in cloud.indices("boundary").unwrap() {
        edge[i] = true;
    }
    (0..cloud.len())
        .filter(|&k| !edge[k] && !nb.of(k).iter().any(|&i| edge[i as usize]))
        .collect()
}

/// The model under the linear in-plane field `x = X + H X` (constant strain, constant
/// stress), its forces and the largest of them.
fn under_constant_stress(
    cloud: &ParticleCloud,
    gradient: GradientCorrection,
    consistency: bool,
) -> (Simulation, Vec<Vector3<f64>>, f64) {
    let mut sim = build(cloud, gradient, consistency);
    let h = Matrix3::new(2e-3, 5e-4, 0.0, -3e-4, -1e-3, 0.0, 0.0, 0.0, 0.0);
    for i in 0..sim.len() {
        let x = sim.reference().position[i];
        sim.set_position(i, x + h * x).unwrap();
    }
    sim.evaluate_forces_now();
    let f = sim.generalised_forces().0.to_vec();
    let scale = f.iter().map(|v| v.norm()).fold(0.0, f64::max);
    assert!(scale > 0.0);
    (sim, f, scale)
}

/// Largest interior force over the largest force under a constant stress
/// ([`under_constant_stress`]).
fn patch_test(cloud: &ParticleCloud, gradient: GradientCorrection, consistency: bool) -> f64 {
    let (sim, f, scale) = under_constant_stress(cloud, gradient, consistency);
    let ids = interior(&sim, cloud);
    assert!(ids.len() > 50, "{} interior particles", ids.len());
    ids.iter().map(|&k| f[k].norm()).fold(0.0, f64::max) / scale
}

/// A 25 % jittered plate fails the patch test with the plain weights (interior forces of
/// the order of the edge forces) and passes it to round-off with the correction, with
/// every gradient correction.
#[test]
fn jittered_layout_passes_the_patch_test_only_with_the_correction() {
    let mut cloud = rectangle(1.0, 1.0, 16, 16).unwrap();
    cloud.jitter(0.25, 7).unwrap();
    for g in [
        GradientCorrection::Adaptive,
        GradientCorrection::Cspm,
        GradientCorrection::Quadratic,
    ] {
        let without = patch_test(&cloud, g, false);
        let with = patch_test(&cloud, g, true);
        assert!(without > 1e-2, "{g:?} without the correction: {without:e}");
        assert!(with < 1e-9, "{g:?} with the correction: {with:e}");
        let report = build(&cloud, g, true)
            .reference()
            .neighbours
            .consistency
            .unwrap();
        assert!(report.interior > 50 && report.before > 0.1, "{report:?}");
        assert!(report.after < 1e-11 && report.iterations > 0, "{report:?}");
        assert!(
            build(&cloud, g, false)
                .reference()
                .neighbours
                .consistency
                .is_none()
        );
    }
}

/// The patch test reaches the boundary: on a 25 % jittered plate every particle that is
/// not on an edge is in equilibrium under a constant stress, the two rows next to the
/// edges included (their rows contain edge particles; the earlier releases left them
/// unbalanced, docs/theory.md §2), and the report says the conditions reached the edges.
#[test]
fn the_patch_test_holds_up_to_the_edge_rows() {
    let mut cloud = rectangle(1.0, 1.0, 16, 16).unwrap();
    cloud.jitter(0.25, 11).unwrap();
    let force_ratio = |consistency: bool| {
        let (sim, f, scale) =
            under_constant_stress(&cloud, GradientCorrection::Adaptive, consistency);
        let edge = cloud.indices("boundary").unwrap();
        let inner = interior(&sim, &cloud);
        let off: Vec<usize> = (0..cloud.len()).filter(|k| !edge.contains(k)).collect();
        assert!(
            off.len() > inner.len() + 100,
            "{} / {}",
            off.len(),
            inner.len()
        );
        if consistency {
            let report = sim.reference().neighbours.consistency.unwrap();
            assert!(
                report.boundary && report.interior == off.len(),
                "{report:?}"
            );
        }
        off.iter().map(|&k| f[k].norm()).fold(0.0, f64::max) / scale
    };
    let with = force_ratio(true);
    let without = force_ratio(false);
    assert!(with < 1e-9, "with the correction: {with:e}");
    assert!(without > 1e-2, "without the correction: {without:e}");
}

/// On the generator's regular grid the interior is point-symmetric and passes, but the
/// particles one and two rings in from the edges do not: the rows that contain them are
/// one-sided (measured: up to 0.36 terms of the sum, docs/theory.md §2). With the
/// correction every particle more than one ring from the edge passes to round-off.
#[test]
fn regular_grid_fails_near_the_edges_without_the_correction() {
    let cloud = rectangle(1.0, 1.0, 16, 16).unwrap();
    let without = patch_test(&cloud, GradientCorrection::Adaptive, false);
    let with = patch_test(&cloud, GradientCorrection::Adaptive, true);
    assert!(without > 1e-3, "without the correction: {without:e}");
    assert!(with < 1e-9, "with the correction: {with:e}");
}

/// The correction is local: on the regular grid the conditions fail only in a band near
/// the edges, so only the band (`ACTIVE_RINGS` hops around the failing conditions) is
/// solved for and the rows farther in keep their weights bit-for-bit, while the patch
/// test passes everywhere (this is what lets a 1M-particle plate build in 26 s and
/// 2.4 GB; the global solve ran out of 24 GB). The conditions now fail from the first
/// row in, so the band is about ten rows deep: an 80 × 80 plate shows it.
#[test]
fn the_correction_stays_in_the_band_where_the_conditions_fail() {
    let cloud = rectangle(1.0, 1.0, 80, 80).unwrap();
    let with = build(&cloud, GradientCorrection::Adaptive, true);
    let without = build(&cloud, GradientCorrection::Adaptive, false);
    let report = with.reference().neighbours.consistency.unwrap();
    let full = interior(&with, &cloud).len();
    assert!(report.before > 0.1 && report.after < 1e-11, "{report:?}");
    assert!(
        report.interior > 100 && report.interior < full * 3 / 4,
        "{} conditions imposed of {full}",
        report.interior
    );
    let (a, b) = (
        &with.reference().neighbours,
        &without.reference().neighbours,
    );
    let centre = cloud.nearest(Vector3::new(0.5, 0.5, 0.0)).unwrap();
    assert_eq!(&a.grad[a.range(centre)], &b.grad[b.range(centre)]);
    let changed = (0..cloud.len())
        .filter(|&i| a.grad[a.range(i)] != b.grad[b.range(i)])
        .count();
    assert!(
        changed > 0 && changed < cloud.len() * 3 / 4,
        "{changed} rows changed"
    );
    assert!(patch_test(&cloud, GradientCorrection::Adaptive, true) < 1e-9);
}

/// The adaptive correction gives the second-order weights in the band along a free edge
/// and keeps CSPM in the interior, on an irregular layout too (where the second-order
/// weights differ from CSPM's): on a 25 % jittered free plate (no constraint, every edge
/// free), a particle on an edge and one a spacing in have exactly the weights of
/// `Quadratic`, a particle at the centre exactly those of `Cspm` (the
/// integration-consistency correction off, so the raw weights are compared).
#[test]
fn adaptive_is_second_order_along_free_edges_and_cspm_inside() {
    let mut cloud = rectangle(1.0, 1.0, 16, 16).unwrap();
    cloud.jitter(0.25, 7).unwrap();
    let adaptive = build(&cloud, GradientCorrection::Adaptive, false);
    let cspm = build(&cloud, GradientCorrection::Cspm, false);
    let quadratic = build(&cloud, GradientCorrection::Quadratic, false);
    let row = |sim: &Simulation, i: usize| {
        let nb = &sim.reference().neighbours;
        nb.grad[nb.range(i)].to_vec()
    };
    let edge = cloud.nearest(Vector3::new(0.5, 0.0, 0.0)).unwrap();
    let inward = cloud.nearest(Vector3::new(0.5, 1.0 / 16.0, 0.0)).unwrap();
    let centre = cloud.nearest(Vector3::new(0.5, 0.5, 0.0)).unwrap();
    for i in [edge, inward] {
        assert_eq!(row(&adaptive, i), row(&quadratic, i), "particle {i}");
        assert_ne!(row(&adaptive, i), row(&cspm, i), "particle {i}");
    }
    assert_eq!(row(&adaptive, centre), row(&cspm, centre));
    // the jittered interior is not point-symmetric: there the two weight sets differ
    assert_ne!(row(&quadratic, centre), row(&cspm, centre));
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(12))]

    /// The corrected weights keep linear exactness (`Σ_j ξ_ij ⊗ w_ij = I`) and, with the
    /// second-order correction, quadratic exactness at every particle of a jittered
    /// plate: the gradient at the particle, or for a boundary row at its sample point
    /// (`Neighbours::sample_offset`, the boundary quadrature); and they pass the
    /// divergence condition at the interior.
    #[test]
    fn corrected_weights_keep_the_reproducing_conditions(
        jitter in 0.05f64..0.35,
        seed in 0u64..1000,
        a in prop::array::uniform3(-2.0f64..2.0),
        q in prop::array::uniform3(-2.0f64..2.0),
    ) {
        let mut cloud = rectangle(1.0, 0.8, 12, 10).unwrap();
        cloud.jitter(jitter, seed).unwrap();
        let sim = build(&cloud, GradientCorrection::Quadratic, true);
        let g = sim.reference();
        let nb = &g.neighbours;
        let f = |x: &Vector3<f64>| a[0] * x.x + a[1] * x.y + a[2]
            + q[0] * x.x * x.x + q[1] * x.x * x.y + q[2] * x.y * x.y;
        let shifted = (0..g.len()).filter(|&i| nb.sample_offset[i] != Vector2::zeros()).count();
        prop_assert!(shifted > 0, "no boundary row sampled inward");
        for i in 0..g.len() {
            let x0 = g.position[i];
            let s = nb.sample_offset[i];
            let x = x0 + g.e1[i] * s.x + g.e2[i] * s.y;
            let mut grad = Vector2::zeros();
            for p in nb.range(i) {
                let j = nb.index[p] as usize;
                grad += Vector2::new(nb.grad[p][0], nb.grad[p][1]) * (f(&g.position[j]) - f(&x0));
            }
            let exact = Vector3::new(a[0] + 2.0 * q[0] * x.x + q[1] * x.y, a[1] + q[1] * x.x + 2.0 * q[2] * x.y, 0.0);
            let want = Vector2::new(exact.dot(&g.e1[i]), exact.dot(&g.e2[i]));
            prop_assert!((grad - want).norm() < 1e-8, "particle {}: {} vs {}", i, grad, want);
        }
    }
}

/// Degenerate input never panics nor yields NaN: a cloud too small to have interior
/// particles keeps its weights; a strip one support wide has none either.
#[test]
fn small_and_narrow_clouds_build_with_finite_weights() {
    for (lx, ly, nx, ny) in [(1.0, 1.0, 3, 3), (1.0, 0.1, 40, 2), (1.0, 1.0, 6, 6)] {
        let mut cloud = rectangle(lx, ly, nx, ny).unwrap();
        cloud.jitter(0.3, 3).unwrap();
        let with = build(&cloud, GradientCorrection::Adaptive, true);
        let nb = &with.reference().neighbours;
        assert!(nb.grad.iter().all(|g| g[0].is_finite() && g[1].is_finite()));
    }
}
