//! Per-particle spacing and layout robustness (issue 14).
//!
//! The spacing tests are cheap; the layout comparison runs the clamped plate on every
//! layout of `shellsph_validation::layouts` at a cheap resolution (docs/validation.md,
//! "Layout robustness", has the full table).

use nalgebra::{Vector2, Vector3};
use shellsph::model::{Spacing, rectangle};
use shellsph::prelude::*;
use shellsph::sph::local_spacing;
use shellsph_validation::CaseOptions;
use shellsph_validation::layouts::{Layout, cases};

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

/// On a grid stretched 3:1 the derived spacing is the geometric mean `sqrt(dx dy)` at every
/// particle, on the edges along the fine direction too (whose four nearest neighbours lie
/// on the edge, all with half areas: with four neighbours those rows took `sqrt(1/2)` of
/// it), so a quarter model with mirror planes is its whole model.
#[test]
fn derived_spacing_of_a_stretched_grid_is_the_mean_spacing_at_its_edges_too() {
    let c = rectangle(1.0, 1.0, 48, 16).unwrap();
    let s = local_spacing(&c.positions, &c.areas).unwrap();
    let mean = (1.0f64 / 48.0 * (1.0 / 16.0)).sqrt();
    assert!(s.iter().all(|v| (v - mean).abs() < 1e-12 * mean), "{s:?}");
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

/// Run `case` on every layout at `refinement`: (layout, particles, value).
fn run_layouts(name: &str, refinement: f64) -> Vec<(Layout, usize, f64)> {
    run_layouts_with(name, refinement, CaseOptions::new())
}

/// [`run_layouts`] with other case options. The layouts are independent runs, each on a
/// thread of its own (the machine's cores shared among them and the other tests).
fn run_layouts_with(name: &str, refinement: f64, opts: CaseOptions) -> Vec<(Layout, usize, f64)> {
    let case = cases().into_iter().find(|c| c.name == name).unwrap();
    let (case, opts) = (&case, &opts);
    std::thread::scope(|scope| {
        let runs: Vec<_> = Layout::ALL
            .iter()
            .map(|&l| {
                scope.spawn(move || {
                    let c = case.cloud(l, refinement).unwrap();
                    let n = c.len();
                    let (v, _) = case.run(c, opts).unwrap();
                    (l, n, v)
                })
            })
            .collect();
        runs.into_iter().map(|r| r.join().unwrap()).collect()
    })
}

fn spread(values: &[(Layout, usize, f64)]) -> f64 {
    let v: Vec<f64> = values.iter().map(|x| x.2).collect();
    let (lo, hi) = v.iter().fold((f64::INFINITY, f64::NEG_INFINITY), |a, &x| {
        (a.0.min(x), a.1.max(x))
    });
    (hi - lo) / (v.iter().sum::<f64>() / v.len() as f64)
}

/// `case` on every layout at `refinement` by Newton (the same equilibrium as relaxation,
/// which needs up to 360k steps on the stretched layouts), each within the case's
/// tolerance of its published value; returns the runs.
fn layouts_within_tolerance(name: &str, refinement: f64) -> Vec<(Layout, usize, f64)> {
    let case = cases().into_iter().find(|c| c.name == name).unwrap();
    let mut opts = CaseOptions::new();
    opts.quasi_static.solver = shellsph::solve::StaticSolver::Newton;
    let r = run_layouts_with(name, refinement, opts);
    assert_eq!(r.len(), Layout::ALL.len());
    if let Some(reference) = case.reference {
        for (l, n, v) in &r {
            let e = v / reference - 1.0;
            assert!(
                e.abs() < case.tolerance,
                "{name} {l:?} ({n} particles): {:+.2} %",
                100.0 * e
            );
        }
    }
    r
}

/// Issue 14 at the layouts' stated resolution (refinement 1, 1,500 to 2,400 particles per
/// layout): every layout of the roof, the pinched cylinder and the clamped plate within
/// its case's tolerance, 2 %, of the published value, and the roof's and the plate's five
/// layouts within 1.5 % of each other. Measured at the defaults (docs/validation.md,
/// "Layout robustness"; generator / graded / stretched / jittered / mesh):
///
/// - roof −0.22 / +0.20 / −0.05 / +0.32 / −0.02 % (spread 0.54 %);
/// - pinched cylinder −1.11 / +0.32 / −1.76 / −0.36 / −0.91 % (2.10 %);
/// - clamped plate +0.94 / +1.45 / +0.17 / +0.89 / +0.76 % (1.27 %).
///
/// The pinched cylinder's spread is above the 1.5 % asked: at this resolution its graded
/// and stretched layouts resolve the point load's field that differently. At refinement 2
/// it is within it ([`layouts_agree_within_one_and_a_half_percent`]).
#[test]
fn every_layout_within_its_case_tolerance() {
    for name in ["scordelis_lo", "pinched_cylinder", "plate_cccc_uniform"] {
        let r = layouts_within_tolerance(name, 1.0);
        println!("{name}: spread {:.2} %", 100.0 * spread(&r));
        if name != "pinched_cylinder" {
            assert!(
                spread(&r) < 0.015,
                "{name}: spread {:.2} % ({r:?})",
                100.0 * spread(&r)
            );
        }
    }
}

/// The goal of issue 14 in full, at refinement 2 (twice the intervals each way: 5,000 to
/// 9,400 particles per layout): every layout within its case's tolerance and the five
/// layouts of each shell within 1.5 % of each other, the dome's too. Measured at the
/// defaults (docs/validation.md, "The same layouts at refinement 2"): spreads roof 0.26,
/// pinched cylinder 1.00, clamped plate 0.38, dome 0.21 %; the largest error the pinched
/// cylinder's graded layout, +0.77 %. Ignored for its cost (20 Newton solves of 5,000 to 9,400
/// particles: 520 s on two cores); run it with `--ignored`.
#[test]
#[ignore = "20 Newton solves of up to 9,400 particles, about 9 minutes on two cores: run with --ignored"]
fn layouts_agree_within_one_and_a_half_percent() {
    for name in [
        "scordelis_lo",
        "pinched_cylinder",
        "plate_cccc_uniform",
        "dome",
    ] {
        let r = layouts_within_tolerance(name, 2.0);
        assert!(
            spread(&r) < 0.015,
            "{name}: spread {:.2} % ({r:?})",
            100.0 * spread(&r)
        );
    }
}

/// What holds today, at a cheap resolution (the clamped plate at 30 intervals, about 1,000
/// particles per layout): every layout builds and converges; the graded layout, whose
/// spacing varies 1:3, agrees with the generator within 2 % because each particle gets
/// its own smoothing length (with one spacing for all, the largest, it reads 9 % too
/// flexible at 40 intervals); all layouts lie within 10 % of the series value and within
/// 5 % of each other. Measured at the defaults (Newton): generator +2.34 %, graded +3.34 %
/// (0.98 % apart), stretched +0.21 %, jittered +3.38 %, mesh +1.79 % (spread 3.1 %). At 20
/// intervals, since the held rows take the second-order weights (docs/theory.md §2), the
/// generator reads +5.64 % and the graded layout, whose coarse end has the spacing of 13
/// intervals, +8.59 % (2.8 % apart; before: +2.89 / +4.04 %).
#[test]
fn layouts_of_the_clamped_plate_at_a_cheap_resolution() {
    let reference = 0.001_265_32;
    let r = run_layouts("plate_cccc_uniform", 0.75);
    let generator = r[0].2;
    for (l, n, v) in &r {
        let e = v / reference - 1.0;
        assert!(e.abs() < 0.10, "{l:?} ({n} particles): {e:+.4}");
    }
    let graded = r.iter().find(|x| x.0 == Layout::Graded).unwrap().2;
    assert!(
        (graded / generator - 1.0).abs() < 0.02,
        "graded {graded:e} vs generator {generator:e}"
    );
    assert!(spread(&r) < 0.05, "spread {:.4}", spread(&r));
}

/// The part of the goal of issue 14 that the defaults meet: the dome of examples/dome.rs
/// (quarter hemisphere with an 18° hole, point loads at the equator on its symmetry
/// edges; no published value) on all five layouts at about 1,300 particles agrees within
/// 1.5 % (measured 1.01 %: graded 1:3 −1.00 %, stretched (latitude–longitude) −0.19 %,
/// jittered −0.08 %, triangle mesh −0.13 % from the generator; docs/validation.md). Solved
/// by Newton, the same equilibrium as relaxation (which needs up to 360k steps on the
/// latitude–longitude grid).
#[test]
fn dome_layouts_agree_within_one_and_a_half_percent() {
    // no published value: only the runs and their spread are checked
    let r = layouts_within_tolerance("dome", 1.0);
    assert_eq!(r.len(), 5);
    assert!(r.iter().all(|x| x.2.is_finite() && x.2 > 0.0), "{r:?}");
    assert!(spread(&r) < 0.015, "dome: spread {:.4} ({r:?})", spread(&r));
}

/// Centre deflection `w D/(P a²)` of the whole clamped square plate (`t/a` = 0.01) under a
/// central point force on an `nx × ny` grid given through the user's path (no spacing: the
/// builder derives it), solved by Newton.
fn clamped_plate_centre(nx: usize, ny: usize) -> f64 {
    let mut cloud = rectangle(1.0, 1.0, nx, ny).unwrap();
    cloud.spacing = Spacing::FromNeighbours;
    let mut opts = CaseOptions::new();
    opts.quasi_static.solver = shellsph::solve::StaticSolver::Newton;
    shellsph_validation::unseen::clamped_plate_point_load_on(&opts, cloud, "grid").unwrap()[0]
        .measured
}

/// A point load on a grid stretched 3:1 reads what it reads on a square grid of about the
/// same particle count: the load's support follows the cell of the layout
/// (`PointInterpolant::stretch`, docs/theory.md §7), spanning as many particle rows in the
/// coarse direction as in the fine one. With an isotropic support of the mean spacing it
/// spanned 1.5 coarse spacings, and the load drove the coarse direction's odd–even mode:
/// +13.1 % on 48 × 16 against +0.26 % on 32 × 32 (Kirchhoff series 0.005612). Measured at
/// the defaults: +0.12 % on 48 × 48, −1.78 % on 72 × 24 and on 24 × 72. On 48 × 16 the
/// stretched grid reads −3.67 % against +0.06 % on 32 × 32 (before the held rows took
/// the second-order weights, docs/theory.md §2: −1.70 against +0.26 %): 16 intervals in
/// the coarse direction are too few under a point load for the 2 % asked here.
#[test]
fn a_point_load_on_a_stretched_grid_reads_as_on_a_square_grid() {
    let reference = 0.005_612;
    let square = clamped_plate_centre(48, 48);
    let stretched = clamped_plate_centre(72, 24);
    let turned = clamped_plate_centre(24, 72);
    println!(
        "square {:+.3} %, stretched {:+.3} %, turned {:+.3} %",
        100.0 * (square / reference - 1.0),
        100.0 * (stretched / reference - 1.0),
        100.0 * (turned / reference - 1.0)
    );
    assert!((square / reference - 1.0).abs() < 0.02, "square {square}");
    assert!(
        (stretched / square - 1.0).abs() < 0.02,
        "stretched {stretched} vs square {square}"
    );
    assert!(
        (turned / stretched - 1.0).abs() < 1e-6,
        "turned {turned} vs stretched {stretched}"
    );
}

/// A zone-limited jitter moves exactly the particles of its zone, each to where the whole
/// jittered layout puts it: inside and near the edges partition the moved particles, and
/// a zone along the free edge (`v1`) moves only the rows next to it.
#[test]
fn jitter_zones_move_their_particles_as_the_whole_layout_does() {
    use shellsph_validation::layouts::{Edge, JitterZone};
    let roof = cases()[0];
    let rows = roof.cloud_jittered_in(0.5, 0.0, JitterZone::All).unwrap();
    let all = roof.cloud_jittered(0.5, 0.25).unwrap();
    let moved = |c: &ParticleCloud| -> Vec<usize> {
        (0..rows.positions.len())
            .filter(|&i| (c.positions[i] - rows.positions[i]).norm() > 0.0)
            .collect()
    };
    let every = moved(&all);
    assert!(every.len() > rows.positions.len() / 2, "{}", every.len());
    let inside = roof
        .cloud_jittered_in(0.5, 0.25, JitterZone::Inside(3))
        .unwrap();
    let near = roof
        .cloud_jittered_in(0.5, 0.25, JitterZone::NearEdges(3))
        .unwrap();
    let (mi, mn) = (moved(&inside), moved(&near));
    assert!(!mi.is_empty() && !mn.is_empty());
    let mut union: Vec<usize> = mi.iter().chain(&mn).copied().collect();
    union.sort_unstable();
    assert_eq!(
        union, every,
        "inside and near the edges partition the moved particles"
    );
    for (c, ids) in [(&inside, &mi), (&near, &mn)] {
        for &i in ids {
            assert_eq!(c.positions[i], all.positions[i], "particle {i}");
        }
    }
    // near the free edge (depth < 3): only the two rows next to it move (depth 1 and 2;
    // the edge row itself stays), all closer to the edge (largest θ) than the third
    let theta = |p: &Vector3<f64>| p.y.atan2(p.z);
    let free = roof
        .cloud_jittered_in(0.5, 0.25, JitterZone::NearEdge(Edge::V1, 3))
        .unwrap();
    let mf = moved(&free);
    assert!(!mf.is_empty());
    let v1 = rows.indices("v1").unwrap();
    let edge_theta = theta(&rows.positions[v1[0]]);
    let mut row_thetas: Vec<f64> = rows.positions.iter().map(theta).collect();
    row_thetas.sort_by(|a, b| b.total_cmp(a));
    row_thetas.dedup_by(|a, b| (*a - *b).abs() < 1e-9);
    let third = row_thetas[3];
    for &i in &mf {
        assert!(
            theta(&rows.positions[i]) > third - 1e-9,
            "particle {i} is deeper"
        );
        assert!(
            theta(&rows.positions[i]) < edge_theta - 1e-9,
            "the edge row stays"
        );
    }
}
