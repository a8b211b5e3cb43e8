//! Property tests: kernel normalisation and support, CSPM linear consistency on regular,
//! jittered and edge-truncated particle sets, objectivity of the strain measures.

use nalgebra::{Rotation3, Vector2, Vector3};
use proptest::prelude::*;
use shellsph::model::{Spacing, rectangle, twisted_strip};
use shellsph::prelude::*;
use shellsph::shell::{ReferenceGeometry, ReferenceInput};
use shellsph::sph::AllPairs;
use shellsph::sph::GradientCorrection;
use shellsph::sph::{Kernel, KernelKind};

fn kernel_strategy() -> impl Strategy<Value = KernelKind> {
    prop_oneof![Just(KernelKind::WendlandC2), Just(KernelKind::CubicSpline)]
}

fn gradient_strategy() -> impl Strategy<Value = GradientCorrection> {
    prop_oneof![
        Just(GradientCorrection::Cspm),
        Just(GradientCorrection::Quadratic),
        Just(GradientCorrection::Adaptive)
    ]
}

fn geometry(
    cloud: &ParticleCloud,
    h_over_dp: f64,
    kernel: KernelKind,
    gradient: GradientCorrection,
) -> ReferenceGeometry {
    geometry_with(cloud, h_over_dp, kernel, gradient, &[], true)
}

fn geometry_with(
    cloud: &ParticleCloud,
    h_over_dp: f64,
    kernel: KernelKind,
    gradient: GradientCorrection,
    constrained: &[bool],
    consistency: bool,
) -> ReferenceGeometry {
    let t = vec![0.01; cloud.len()];
    ReferenceGeometry::new(
        &ReferenceInput {
            positions: &cloud.positions,
            normals: &cloud.normals,
            areas: &cloud.areas,
            thickness: &t,
            smoothing: &vec![h_over_dp * cloud.spacing_of(0); cloud.len()],
            max_condition: 1e4,
            gradient,
            constrained,
            consistency,
            // the properties of the gradient corrections themselves, sampled at the
            // particles; the boundary rows' shifted sample point is checked in
            // tests/consistency.rs
            boundary_quadrature: false,
            planes: &[],
        },
        &kernel,
        &AllPairs,
    )
    .expect("valid particle set")
}

/// `(∇f)_i = Σ_j V0_j (f_j − f_i) g_ij` with the stored weights, along `i`'s tangent axes.
fn corrected_gradient(
    geo: &ReferenceGeometry,
    f: &impl Fn(&Vector3<f64>) -> f64,
    i: usize,
) -> Vector2<f64> {
    let nb = &geo.neighbours;
    nb.range(i).fold(Vector2::zeros(), |g, p| {
        let j = nb.index[p] as usize;
        g + (f(&geo.position[j]) - f(&geo.position[i])) * Vector2::new(nb.grad[p][0], nb.grad[p][1])
    })
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(48))]

    /// Σ_j W(|x_j - x_i|) dp² = 1 on a fine lattice (any offset of the point), to the
    /// lattice-quadrature error of a smooth kernel: largest at the coarse end of the
    /// range, 1.21e-3 for Wendland C2 at `h = 2 dp` on a lattice point (4.3e-4 for the
    /// cubic spline, at `h = 2.53 dp`; computed on a 0.01 × 0.25 grid of `h/dp` and
    /// offsets), so the bound is 1.5e-3 (it was 1e-3, which that corner of the range
    /// breaks: a random case found it in CI).
    #[test]
    fn kernel_is_normalised_on_a_lattice(kernel in kernel_strategy(), hdp in 2.0f64..4.0, ox in 0.0f64..1.0, oy in 0.0f64..1.0) {
        let dp = 1.0;
        let h = hdp * dp;
        let n = 9;
        let mut s = 0.0;
        for i in -n..=n {
            for j in -n..=n {
                let r = ((i as f64 - ox).powi(2) + (j as f64 - oy).powi(2)).sqrt() * dp;
                s += kernel.w(r, h) * dp * dp;
            }
        }
        prop_assert!((s - 1.0).abs() < 1.5e-3, "sum {}", s);
    }

    /// Compact support, positivity, monotone decay.
    #[test]
    fn kernel_support_and_sign(kernel in kernel_strategy(), h in 0.01f64..10.0, q in 0.0f64..3.0) {
        let r = q * h;
        let w = kernel.w(r, h);
        prop_assert!(w >= 0.0);
        prop_assert!(kernel.dw_dr(r, h) <= 0.0);
        if q >= 2.0 {
            prop_assert_eq!(w, 0.0);
            prop_assert_eq!(kernel.dw_dr(r, h), 0.0);
        }
        prop_assert!(kernel.w(r, h) >= kernel.w(r + 0.01 * h, h));
    }

    /// Both corrected gradients reproduce every linear field to round-off, on regular,
    /// jittered and edge-truncated (every particle of a small plate, corners included) sets.
    #[test]
    fn corrected_gradients_reproduce_linear_fields(
        kernel in kernel_strategy(),
        gradient in gradient_strategy(),
        hdp in 1.1f64..2.0,
        jitter in 0.0f64..0.3,
        seed in 0u64..1000,
        a in prop::array::uniform3(-5.0f64..5.0),
        c in -3.0f64..3.0,
    ) {
        let mut cloud = rectangle(1.0, 0.7, 10, 7).unwrap();
        cloud.jitter(jitter, seed).unwrap();
        let geo = geometry(&cloud, hdp, kernel, gradient);
        let a = Vector3::from(a);
        let f = |x: &Vector3<f64>| a.dot(x) + c;
        for i in 0..geo.len() {
            let g = corrected_gradient(&geo, &f, i);
            let exact = Vector2::new(a.dot(&geo.e1[i]), a.dot(&geo.e2[i]));
            prop_assert!((g - exact).norm() <= 1e-9 * (1.0 + a.norm()), "particle {}: {} vs {}", i, g, exact);
        }
    }

    /// The quadratic correction reproduces the gradient of every quadratic field of a flat
    /// sheet, at every particle (edges and corners included), also on jittered sets; this
    /// is what keeps in-plane bending of a narrow strip from reading too soft.
    #[test]
    fn quadratic_correction_reproduces_quadratic_fields(
        kernel in kernel_strategy(),
        hdp in 1.2f64..2.0,
        jitter in 0.0f64..0.3,
        seed in 0u64..1000,
        q in prop::array::uniform3(-5.0f64..5.0),
        a in prop::array::uniform2(-5.0f64..5.0),
    ) {
        let mut cloud = rectangle(1.0, 0.7, 10, 7).unwrap();
        cloud.jitter(jitter, seed).unwrap();
        let geo = geometry(&cloud, hdp, kernel, GradientCorrection::Quadratic);
        let f = |x: &Vector3<f64>| a[0] * x.x + a[1] * x.y + q[0] * x.x * x.x + q[1] * x.x * x.y + q[2] * x.y * x.y;
        for i in 0..geo.len() {
            let g = corrected_gradient(&geo, &f, i);
            let x = geo.position[i];
            let grad = Vector3::new(a[0] + 2.0 * q[0] * x.x + q[1] * x.y, a[1] + q[1] * x.x + 2.0 * q[2] * x.y, 0.0);
            let exact = Vector2::new(grad.dot(&geo.e1[i]), grad.dot(&geo.e2[i]));
            prop_assert!((g - exact).norm() <= 1e-8 * (1.0 + grad.norm()), "particle {}: {} vs {}", i, g, exact);
        }
    }

    /// A rigid translation plus an arbitrary large rotation of the whole shell gives zero
    /// strain energy and zero internal force (objectivity), also on a jittered set.
    #[test]
    fn rigid_motion_is_strain_free(
        axis in prop::array::uniform3(-1.0f64..1.0),
        angle in -3.1f64..3.1,
        shift in prop::array::uniform3(-10.0f64..10.0),
        jitter in 0.0f64..0.25,
        seed in 0u64..1000,
    ) {
        let axis = Vector3::from(axis);
        prop_assume!(axis.norm() > 1e-3);
        let rot = Rotation3::from_axis_angle(&nalgebra::Unit::new_normalize(axis), angle);
        let mut cloud = rectangle(1.0, 0.5, 10, 5).unwrap();
        cloud.jitter(jitter, seed).unwrap();
        let mut sim = SimulationBuilder::new()
            .particles(cloud)
            .thickness(0.02)
            .material(SaintVenantKirchhoff::new(1e6, 0.3, 1.0).unwrap())
            .build()
            .unwrap();
        let x0: Vec<Vector3<f64>> = sim.reference().position.clone();
        for (i, x) in x0.iter().enumerate() {
            sim.set_position(i, rot * x + Vector3::from(shift)).unwrap();
            sim.rotate_particle(i, rot.scaled_axis()).unwrap();
        }
        let e = sim.strain_energy();
        prop_assert!(e.abs() < 1e-18, "strain energy {}", e);
        let (f, t) = sim.generalised_forces();
        // force scale: E t dp ~ 1e6 * 0.02 * 0.1
        let fmax = f.iter().map(|v| v.norm()).fold(0.0, f64::max);
        let tmax = t.iter().map(|v| v.norm()).fold(0.0, f64::max);
        prop_assert!(fmax < 1e-8 * 2e3, "force {}", fmax);
        prop_assert!(tmax < 1e-8 * 2e3 * 0.1, "torque {}", tmax);
    }
}

/// The adaptive correction gives the second-order weights to the band along the edges
/// (a particle on an edge or with a neighbour on one) except to the free particles
/// beside a constrained one, which keep CSPM as the interior does: on a plate clamped
/// along `x = 0` the clamped column itself and the band along the free edges match a
/// second-order build (which differs from CSPM there), the two columns beside the clamp
/// and the interior a CSPM build.
#[test]
fn adaptive_correction_is_second_order_on_edges_and_held_rows_and_cspm_beside_them() {
    let cloud = rectangle(1.0, 0.5, 20, 10).unwrap();
    let n = cloud.len();
    let mut constrained = vec![false; n];
    for &k in cloud.indices("edge_x0").unwrap() {
        constrained[k] = true;
    }
    let mut edge = vec![false; n];
    for set in ["edge_x0", "edge_x1", "edge_y0", "edge_y1"] {
        for &k in cloud.indices(set).unwrap() {
            edge[k] = true;
        }
    }
    let kind = KernelKind::WendlandC2;
    // the rule itself, without the integration-consistency correction (which changes the
    // weights of both kinds of row near the edges)
    let build = |g, c: &[bool]| geometry_with(&cloud, 1.3, kind, g, c, false);
    let (ad, cs, qu) = (
        build(GradientCorrection::Adaptive, &constrained),
        build(GradientCorrection::Cspm, &constrained),
        build(GradientCorrection::Quadratic, &constrained),
    );
    let free = build(GradientCorrection::Adaptive, &[]);
    let nb = &ad.neighbours;
    let (mut held, mut near, mut band, mut inside) = (0, 0, 0, 0);
    for i in 0..n {
        let any = |f: &[bool]| f[i] || nb.of(i).iter().any(|&j| f[j as usize]);
        let (touches, at_edge) = (any(&constrained), any(&edge));
        let beside = touches && !constrained[i];
        let expect = if at_edge && !beside { &qu } else { &cs };
        let row = nb.range(i);
        assert_eq!(
            ad.neighbours.grad[row.clone()],
            expect.neighbours.grad[row.clone()],
            "particle {i}"
        );
        // without constraints only the edge band decides
        let expect = if at_edge { &qu } else { &cs };
        assert_eq!(
            free.neighbours.grad[row.clone()],
            expect.neighbours.grad[row.clone()],
            "free, particle {i}"
        );
        if constrained[i] {
            assert_ne!(
                cs.neighbours.grad[row.clone()],
                qu.neighbours.grad[row],
                "held particle {i}"
            );
            held += 1;
        } else if beside {
            near += 1;
        } else if at_edge {
            assert_ne!(
                cs.neighbours.grad[row.clone()],
                qu.neighbours.grad[row],
                "particle {i}"
            );
            band += 1;
        } else {
            inside += 1;
        }
    }
    // the clamped column, the two beside it; three rows along each free edge; the rest
    assert_eq!((held, near), (11, 2 * 11));
    assert!(band > 0 && inside > 0, "band {band}, inside {inside}");
}

/// The smoothing lengths `h_i` [m] of the model built from `cloud` with default parameters.
fn smoothing_of(cloud: ParticleCloud) -> Vec<f64> {
    SimulationBuilder::new()
        .particles(cloud)
        .thickness(0.01)
        .material(SaintVenantKirchhoff::new(1.0e6, 0.3, 1.0).unwrap())
        .build()
        .unwrap()
        .reference()
        .smoothing
        .clone()
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(24))]

    /// A rectangle of oblong cells builds the model its points give as plain arrays: the
    /// generator's spacing is the geometric mean `sqrt(dx dy)`, which is what the builder
    /// derives from the areas (`Spacing::FromNeighbours`), to round-off. (It was the smaller
    /// interval, which left the coarse direction a single row of support below 1 : 0.77.)
    #[test]
    fn a_rectangle_builds_the_model_of_its_plain_arrays(
        nx in 2usize..40,
        ny in 2usize..40,
        (lx, ly) in (0.2f64..3.0, 0.2f64..3.0),
    ) {
        let ratio = (lx / nx as f64) / (ly / ny as f64);
        prop_assume!((0.5..=2.0).contains(&ratio));
        let cloud = rectangle(lx, ly, nx, ny).unwrap();
        let mut plain = cloud.clone();
        plain.spacing = Spacing::FromNeighbours;
        let (a, b) = (smoothing_of(cloud), smoothing_of(plain));
        let worst = a.iter().zip(&b).map(|(x, y)| (x / y - 1.0).abs()).fold(0.0, f64::max);
        prop_assert!(worst < 1e-12, "h differs by {worst:e} (ratio {ratio})");
    }

    /// The twisted strip's generator and its points as plain arrays agree the same way: the
    /// generator's `sqrt(dx ds)` against the builder's largest neighbouring `sqrt(V0)`, which
    /// the helicoid's metric `sqrt(1 + κ² s²) ≥ 1` raises by at most `(1 + κ² w²/4)^¼`. (With
    /// the smaller interval, which it gave before, an oblong cell missed by the cell ratio.)
    #[test]
    fn a_twisted_strip_builds_the_model_of_its_plain_arrays(
        n_len in 2usize..40,
        n_width in 2usize..12,
        length in 1.0f64..12.0,
        ratio in 0.5f64..2.0,
        turn in -1.0f64..1.0,
    ) {
        // cells `dx : ds = ratio`; the twist turns the section by `turn` radians over one
        // half-width's length (the MacNeal–Harder beam: 0.07): beyond a radian the edges
        // wind away so fast that a coarse grid's corner particles lose their neighbours
        let width = n_width as f64 * (length / n_len as f64) / ratio;
        let twist = turn * 2.0 * length / width;
        let cloud = twisted_strip(length, width, twist, n_len, n_width).unwrap();
        let mut plain = cloud.clone();
        plain.spacing = Spacing::FromNeighbours;
        let (a, b) = (smoothing_of(cloud), smoothing_of(plain));
        // (1 + κ² w²/4)^¼ with κ w/2 = turn
        let metric = (1.0 + turn * turn).powf(0.25);
        for (x, y) in a.iter().zip(&b) {
            let r = y / x;
            prop_assert!(
                (1.0 - 1e-12..=metric + 1e-12).contains(&r),
                "h ratio {r} outside [1, {metric}] (cell ratio {ratio})"
            );
        }
    }
}
