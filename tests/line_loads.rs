//! Line loads through the discrete boundary (docs/theory.md §7, `model::line_load_weights`):
//! a uniform traction on an edge is balanced by a uniform stress (the traction patch test),
//! the weights sum to the edge's discrete length, and a set that is not a whole edge, or
//! one next to a mirror plane, keeps its tributary weights.

use nalgebra::Vector3;
use proptest::prelude::*;
use shellsph::model::rectangle;
use shellsph::model::{
    LineLoadDistribution, MAX_LENGTH_DEFECT, ParticleCloud, ParticleSet, line_load_weights,
};
use shellsph::prelude::*;
use shellsph::solve::{QuasiStaticParams, StaticSolver};

const E: f64 = 1.0e6;
const NU: f64 = 0.3;
const T: f64 = 0.01;
/// End traction \[N/m\]: membrane strain `q / (E t) = 1e-4`.
const Q: f64 = 1.0;

fn params(line_loads: LineLoadDistribution) -> SolverParams {
    let mut p = SolverParams::new();
    p.line_loads = line_loads;
    p.kinematics = Kinematics::Linear;
    p
}

/// The DOFs `held` (translations along x, y, z) at the particles at the given reference
/// points: the rigid motions, held where the uniform stretch does not move them.
fn held(cloud: &ParticleCloud, at: &[(Vector3<f64>, [bool; 3])]) -> Vec<Constraint> {
    at.iter()
        .map(|(p, dofs)| {
            let i = (0..cloud.len())
                .find(|&i| (cloud.positions[i] - p).norm() < 1e-9)
                .unwrap();
            Constraint::new(
                vec![i],
                Dofs {
                    translation: *dofs,
                    rotation: [false; 3],
                },
            )
        })
        .collect()
}

/// Pull the edges `ends` of `cloud` with the traction `Q` along `∓axis`, the rigid motions
/// held at `at`, solved by Newton.
fn pulled(
    cloud: ParticleCloud,
    line_loads: LineLoadDistribution,
    (ends, axis): ([&str; 2], Vector3<f64>),
    at: &[(Vector3<f64>, [bool; 3])],
    mirror: Option<(Vector3<f64>, Vector3<f64>)>,
) -> Simulation {
    let mut b = SimulationBuilder::new()
        .params(params(line_loads))
        .thickness(T)
        .material(SaintVenantKirchhoff::new(E, NU, 1.0).unwrap());
    for (end, sign) in ends.into_iter().zip([-1.0, 1.0]) {
        b = b.load(Load::LineForce {
            set: cloud.set(end).unwrap().clone(),
            force_per_length: axis * (sign * Q),
            time_function: TimeFunction::Constant,
        });
    }
    for c in held(&cloud, at) {
        b = b.constraint(c);
    }
    if let Some((p, m)) = mirror {
        b = b.symmetry_plane(p, m);
    }
    let mut sim = b.particles(cloud).build().unwrap();
    let mut qs = QuasiStaticParams::new();
    qs.solver = StaticSolver::Newton;
    solve(&mut sim, &[1.0], &qs, keep_going).unwrap();
    sim
}

/// The rigid motions of a `lx × ly` plate, held at three corners.
fn corners(lx: f64, ly: f64) -> [(Vector3<f64>, [bool; 3]); 3] {
    [
        (Vector3::zeros(), [true, true, true]),
        (Vector3::new(lx, 0.0, 0.0), [false, true, true]),
        (Vector3::new(0.0, ly, 0.0), [false, false, true]),
    ]
}

/// Largest distance of the displacement from the uniform stretch along `x`,
/// `u_x = ε x`, `u_y = −ν ε (y − y0)`, over `ε lx`.
fn off_uniform(sim: &Simulation, lx: f64, y0: f64) -> f64 {
    let eps = Q / (E * T);
    let x = sim.reference().position.clone();
    (0..sim.len())
        .map(|i| {
            let u = sim.displacement(i).unwrap();
            let exact = Vector3::new(eps * x[i].x, -NU * eps * (x[i].y - y0), 0.0);
            (u - exact).norm()
        })
        .fold(0.0, f64::max)
        / (eps * lx)
}

/// A plate built without loads or constraints, and its boundary vectors.
fn bare(cloud: &ParticleCloud, params: SolverParams) -> (Simulation, Vec<Vector3<f64>>) {
    let sim = SimulationBuilder::new()
        .params(params)
        .thickness(T)
        .material(SaintVenantKirchhoff::new(E, NU, 1.0).unwrap())
        .particles(cloud.clone())
        .build()
        .unwrap();
    let g = sim.reference();
    let b = g.neighbours.boundary_vectors(&g.area, &g.e1, &g.e2);
    (sim, b)
}

const ALONG_X: ([&str; 2], Vector3<f64>) = (["edge_x0", "edge_x1"], Vector3::new(1.0, 0.0, 0.0));

proptest! {
    #![proptest_config(ProptestConfig::with_cases(12))]

    /// The traction patch test on regular and stretched grids (2 to 7 intervals across,
    /// spacing ratios up to 2:1), pulled at both ends: with the consistent weights every
    /// particle moves with the uniform stretch to 1e-7 (measured 5e-13); with the tributary
    /// ones the end rows zig-zag. Where the divergence conditions do not reach the edge rows
    /// (`ConsistencyReport::boundary` false: 10 × 4, 15 × 6, 18 × 3, 18 × 7 and 19 × 3 of the
    /// 77 grids here, where the support reaches just past the second row in the coarse
    /// direction: docs/theory.md §2)
    /// the boundary vectors are not the boundary's and the patch test cannot hold.
    #[test]
    fn a_uniform_end_traction_gives_a_uniform_stress(nx in 8usize..24, ny in 2usize..8) {
        prop_assume!((0.5..=2.0).contains(&((1.0 / nx as f64) / (0.25 / ny as f64))));
        let cloud = rectangle(1.0, 0.25, nx, ny).unwrap();
        let at = corners(1.0, 0.25);
        let sim = pulled(cloud.clone(), LineLoadDistribution::Consistent, ALONG_X, &at, None);
        prop_assume!(sim.reference().neighbours.consistency.is_some_and(|c| c.boundary));
        let e = off_uniform(&sim, 1.0, 0.0);
        prop_assert!(e < 1e-7, "consistent: {e:e}");
        let sim = pulled(cloud, LineLoadDistribution::Tributary, ALONG_X, &at, None);
        let e = off_uniform(&sim, 1.0, 0.0);
        prop_assert!(e > 1e-4, "tributary: {e:e}");
    }
}

/// A plate 16 × 4 intervals pulled across its long edges: with the consistent weights it
/// stretches uniformly (to 1e-7 of the stretch); with the tributary ones, whose resultant is
/// the geometric `Q L`, it stretches 3.98 % too much on average, its loaded rows from −3.7 to
/// +15.6 %. The consistent resultant is `Q` times the discrete length, 4.0 % short here.
#[test]
fn a_plate_pulled_across_its_long_edges() {
    let w = 0.25;
    let cloud = rectangle(1.0, w, 16, 4).unwrap();
    let at = [
        (Vector3::zeros(), [true, true, true]),
        (Vector3::new(0.0, w, 0.0), [true, false, true]),
        (Vector3::new(1.0, 0.0, 0.0), [false, false, true]),
    ];
    let across = (["edge_y0", "edge_y1"], Vector3::y());
    let stretch = |d| {
        let sim = pulled(cloud.clone(), d, across, &at, None);
        let eps = Q / (E * T);
        let mean = |s: &str| {
            let ids = cloud.indices(s).unwrap();
            ids.iter()
                .map(|&i| sim.displacement(i).unwrap().y)
                .sum::<f64>()
                / ids.len() as f64
        };
        let top = cloud.indices("edge_y1").unwrap();
        let spread = top
            .iter()
            .map(|&i| sim.displacement(i).unwrap().y / (eps * w))
            .fold((f64::MAX, f64::MIN), |a, v| (a.0.min(v), a.1.max(v)));
        (
            (mean("edge_y1") - mean("edge_y0")) / (eps * w) - 1.0,
            spread,
        )
    };
    let (consistent, (lo, hi)) = stretch(LineLoadDistribution::Consistent);
    assert!(consistent.abs() < 1e-7, "consistent: {consistent:e}");
    assert!(hi - lo < 1e-7, "consistent edge row {lo} .. {hi}");
    let (tributary, (lo, hi)) = stretch(LineLoadDistribution::Tributary);
    assert!(tributary > 0.03, "tributary: {tributary:e}");
    assert!(hi - lo > 0.1, "tributary edge row {lo} .. {hi}");
}

/// The default is the consistent distribution.
#[test]
fn the_default_is_consistent() {
    assert_eq!(
        SolverParams::new().line_loads,
        LineLoadDistribution::Consistent
    );
}

/// The weights sum to the edge's discrete length, within [`MAX_LENGTH_DEFECT`] of its
/// tributary length: on a strip 4 × 40 intervals within 0.2 % on the ends (measured
/// 0.00 %), on a square plate 12 × 12 within 2 % on every edge (measured −1.26 %). They
/// reach the boundary particles of the edges that meet the loaded one at its corners.
#[test]
fn weights_sum_to_the_discrete_edge_length() {
    for (lx, ly, nx, ny, ends, tol) in [
        (2.0, 0.2, 40, 4, &["edge_x0", "edge_x1"][..], 0.002f64),
        (
            1.0,
            1.0,
            12,
            12,
            &["edge_x0", "edge_x1", "edge_y0", "edge_y1"][..],
            0.02,
        ),
    ] {
        let cloud = rectangle(lx, ly, nx, ny).unwrap();
        let (sim, b) = bare(&cloud, SolverParams::new());
        let g = sim.reference();
        assert!(g.neighbours.consistency.unwrap().boundary);
        for &name in ends {
            let set = cloud.set(name).unwrap();
            let w = line_load_weights(LineLoadDistribution::Consistent, g, &b, set).unwrap();
            let l: f64 = set.tributary_lengths.as_ref().unwrap().iter().sum();
            let s: f64 = w.iter().map(|x| x.1).sum();
            assert!(
                (s / l - 1.0).abs() < tol.min(MAX_LENGTH_DEFECT),
                "{name}: {s} against {l}"
            );
            assert!(w.len() > set.len(), "{name}: {} weights", w.len());
            let t = line_load_weights(LineLoadDistribution::Tributary, g, &b, set).unwrap();
            assert_eq!(t.len(), set.len());
        }
    }
}

/// A set that is not a whole edge keeps the tributary weights: the middle half of an edge
/// (the edge goes on past it), a line across the interior, and any edge when the
/// integration-consistency correction is off.
#[test]
fn parts_of_edges_and_interior_lines_keep_the_tributary_weights() {
    let cloud = rectangle(1.0, 0.5, 16, 8).unwrap();
    let (sim, b) = bare(&cloud, SolverParams::new());
    let g = sim.reference();
    let dp = 1.0 / 16.0;
    let line = |pick: &dyn Fn(&Vector3<f64>) -> bool| {
        let ids: Vec<usize> = (0..cloud.len())
            .filter(|&i| pick(&cloud.positions[i]))
            .collect();
        let mut l = vec![dp; ids.len()];
        l[0] *= 0.5;
        *l.last_mut().unwrap() *= 0.5;
        ParticleSet::edge(ids, l)
    };
    let part = line(&|x| x.y.abs() < 1e-9 && x.x > 0.24 && x.x < 0.76);
    let across = line(&|x| (x.x - 0.5).abs() < 1e-9);
    for set in [part, across] {
        let c = line_load_weights(LineLoadDistribution::Consistent, g, &b, &set).unwrap();
        let t = line_load_weights(LineLoadDistribution::Tributary, g, &b, &set).unwrap();
        assert_eq!(c, t);
    }
    let mut off = SolverParams::new();
    off.consistency = false;
    let (sim, b) = bare(&cloud, off);
    let set = cloud.set("edge_x1").unwrap();
    let c = line_load_weights(LineLoadDistribution::Consistent, sim.reference(), &b, set).unwrap();
    let t = line_load_weights(LineLoadDistribution::Tributary, sim.reference(), &b, set).unwrap();
    assert_eq!(c, t);
}

/// An edge that crosses a mirror plane: the half of a plate 16 × 16 intervals pulled at
/// both ends, mirrored at `y = 0.5`, stretches uniformly as the whole plate does (the
/// divergence conditions are the full model's beside and on the plane, and so are the
/// boundary vectors, folded through the mirror particles); with the tributary weights it
/// does not.
#[test]
fn an_edge_across_a_mirror_plane_is_loaded_as_the_whole_plate() {
    let (a, b) = (Vector3::new(0.0, 0.5, 0.0), Vector3::new(1.0, 0.5, 0.0));
    let full = pulled(
        rectangle(1.0, 1.0, 16, 16).unwrap(),
        LineLoadDistribution::Consistent,
        ALONG_X,
        &[
            (a, [true, true, true]),
            (b, [false, true, true]),
            (Vector3::zeros(), [false, false, true]),
        ],
        None,
    );
    assert!(off_uniform(&full, 1.0, 0.5) < 1e-7);
    let half = |w| {
        pulled(
            rectangle(1.0, 0.5, 16, 8).unwrap(),
            w,
            ALONG_X,
            &[(a, [true, false, true]), (b, [false, false, true])],
            Some((a, Vector3::y())),
        )
    };
    let consistent = off_uniform(&half(LineLoadDistribution::Consistent), 1.0, 0.5);
    let tributary = off_uniform(&half(LineLoadDistribution::Tributary), 1.0, 0.5);
    println!(
        "half plate off the uniform stretch: consistent {consistent:e}, tributary {tributary:e}"
    );
    assert!(consistent < 1e-7, "{consistent:e}");
    assert!(tributary > 1e-3, "{tributary:e}");
}
