//! Per-particle spacing and layout robustness (issue 14).
//!
//! The spacing tests are cheap; the layout comparison runs the clamped plate on every
//! layout of `shellsph::cases::layouts` at a cheap resolution (docs/validation.md,
//! "Layout robustness", has the full table).

use nalgebra::{Vector2, Vector3};
use shellsph::cases::CaseOptions;
use shellsph::cases::layouts::{Layout, cases};
use shellsph::geometry::{Spacing, rectangle};
use shellsph::neighbours::local_spacing;
use shellsph::prelude::*;

fn build(cloud: ParticleCloud) -> Simulation {
    SimulationBuilder::new()
        .particles(cloud)
        .thickness(0.01)
        .material(SaintVenantKirchhoff::new(1e6, 0.3, 1.0).unwrap())
        .build()
        .unwrap()
}

/// On a regular square grid the derived spacing is the grid spacing at every particle,
/// edges and corners included, and the model is the generator's, bit for bit.
#[test]
fn derived_spacing_of_a_regular_grid_is_the_grid_spacing() {
    let c = rectangle(1.0, 1.0, 10, 10).unwrap();
    let s = local_spacing(&c.positions, &c.areas).unwrap();
    assert!(s.iter().all(|v| (v - 0.1).abs() < 1e-15), "{s:?}");
    let uniform = build(c.clone());
    let mut per = c.clone();
    per.spacing = Spacing::PerParticle(vec![0.1; c.len()]);
    let per = build(per);
    assert_eq!(uniform.reference().neighbours, per.reference().neighbours);
    assert_eq!(uniform.reference().smoothing, per.reference().smoothing);
}

/// On a graded layout the smoothing length follows the grading, pairs are symmetric and
/// exactly those within `2 h_ij`, and the corrected gradient still reproduces every
/// linear field.
#[test]
fn graded_layout_pairs_are_symmetric_and_linear_fields_exact() {
    let case = cases()
        .into_iter()
        .find(|c| c.name == "plate_cccc_uniform")
        .unwrap();
    let c = case.cloud(Layout::Graded, 0.4).unwrap();
    let sim = build(c.clone());
    let g = sim.reference();
    let h = &g.smoothing;
    let (lo, hi) = h
        .iter()
        .fold((f64::INFINITY, 0.0f64), |a, &v| (a.0.min(v), a.1.max(v)));
    assert!(hi / lo > 2.0, "h from {lo} to {hi}: not graded");
    let nb = &g.neighbours;
    let x = &c.positions;
    for i in 0..c.len() {
        for j in 0..c.len() {
            if i == j {
                continue;
            }
            let inside = (x[j] - x[i]).norm() < 2.0 * g.pair_smoothing(i, j);
            assert_eq!(
                nb.of(i).binary_search(&(j as u32)).is_ok(),
                inside,
                "{i}-{j}"
            );
        }
    }
    // (∇f)_i = Σ_j V0_j (f_j − f_i) g_ij for f = 0.3 + 2 x − 1.5 y (local frame = x, y)
    let f = |p: &Vector3<f64>| 0.3 + 2.0 * p.x - 1.5 * p.y;
    for i in 0..c.len() {
        let mut grad = Vector2::zeros();
        for p in nb.range(i) {
            let j = nb.index[p] as usize;
            grad += Vector2::new(nb.grad[p][0], nb.grad[p][1]) * (f(&x[j]) - f(&x[i]));
        }
        let e1 = g.e1[i];
        let want = Vector2::new(2.0 * e1.x - 1.5 * e1.y, 2.0 * g.e2[i].x - 1.5 * g.e2[i].y);
        assert!(
            (grad - want).norm() < 1e-9,
            "particle {i}: {grad} vs {want}"
        );
    }
}
