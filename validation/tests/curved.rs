//! Curved shells: validation cases (BENCHMARKS.md 2.1–2.5), rest-state and rigid-motion
//! checks on irregular curved particle sets, and the slit filter. Run in release.

use std::f64::consts::{FRAC_PI_2, TAU};

use nalgebra::{Rotation3, Unit, Vector3};
use shellsph::model::annulus_uniform;
use shellsph::model::cylindrical_panel;
use shellsph::model::spherical_zone;
use shellsph::prelude::*;
use shellsph::solve::{StaticSolver, keep_going};
use shellsph::sph::Cut;
use shellsph::sph::GradientCorrection;
use shellsph_validation::{CaseOptions, Measurement, curved};

fn check(ms: &[Measurement], tol: f64) {
    for m in ms {
        println!("{}", m.to_json());
    }
    for m in ms {
        assert!(
            m.rel_error().abs() <= tol,
            "{} {}: {} vs {} ({:+.2} %)",
            m.case,
            m.quantity,
            m.measured,
            m.reference,
            100.0 * m.rel_error()
        );
    }
}

#[test]
fn scordelis_lo_within_2_percent() {
    check(&curved::scordelis_lo(&CaseOptions::new()).unwrap(), 0.02);
}

/// Within the 2 % of the linear cases at refinement 1 (60 arc intervals per quarter,
/// 2,379 particles: −1.03 %), solved with Newton (one linear solve). The row converges
/// from below at order 1.9 (limit ≈ +0.9 %); at 48 arc intervals it reads −2.03 %.
#[test]
fn pinched_cylinder_within_2_percent() {
    let mut opts = CaseOptions::new();
    opts.quasi_static.solver = StaticSolver::Newton;
    check(&curved::pinched_cylinder(&opts).unwrap(), 0.02);
}

/// Both loads within 3 %, solved with Newton (one linear solve each; the relaxation
/// answer agrees within 0.1 %, docs/quasistatic.md, and takes 65,000 steps).
#[test]
fn twisted_beam_within_3_percent() {
    let mut opts = CaseOptions::new();
    opts.quasi_static.solver = StaticSolver::Newton;
    check(&curved::twisted_beam(&opts).unwrap(), 0.03);
}

/// Extension, in-plane and out-of-plane shear at the defaults (the adaptive gradient
/// correction: second order at the free edges; in-plane at 10 intervals across the width,
/// the others at 4; see the case's documentation), within the 2 % of the linear cases.
/// Solved with Newton (the relaxation answer agrees within 0.1 %, docs/quasistatic.md;
/// relaxation needs about 10⁵ steps for the in-plane load).
#[test]
fn macneal_harder_straight_within_2_percent() {
    let mut opts = CaseOptions::new();
    opts.quasi_static.solver = StaticSolver::Newton;
    check(&curved::macneal_harder_straight(&opts).unwrap(), 0.02);
}

/// With first-order CSPM everywhere the in-plane shear is far too flexible (the edge
/// fibres' strain is under-read): the reason the default is adaptive.
#[test]
fn macneal_harder_in_plane_shear_is_too_flexible_with_first_order_cspm() {
    let mut opts = CaseOptions::new().refined(0.5);
    opts.params.gradient = GradientCorrection::Cspm;
    let ms = curved::macneal_harder_straight(&opts).unwrap();
    let m = ms.iter().find(|m| m.quantity.contains("in-plane")).unwrap();
    println!("{} ({:+.2} %)", m.to_json(), 100.0 * m.rel_error());
    assert!(m.rel_error() > 0.2, "{:+.2} %", 100.0 * m.rel_error());
}

/// A curved strip four intervals wide bent in its plane (the MacNeal–Harder curved beam,
/// not in the suite's table): within 2 % at the defaults, because the free-edge rows
/// sample their strain inward (boundary quadrature, docs/theory.md §2). Sampled at the
/// particles, the trapezoidal edge areas overstate the in-plane bending energy by about
/// `2/n²` and the strip is far too stiff, which the second half checks.
#[test]
fn curved_strip_four_across_in_plane_within_2_percent() {
    let mut opts = CaseOptions::new();
    opts.quasi_static.solver = StaticSolver::Newton;
    let in_plane = |opts: &CaseOptions| {
        let ms = shellsph_validation::unseen::curved_beam(opts, 4).unwrap();
        ms.into_iter()
            .find(|m| m.quantity.contains("in-plane"))
            .unwrap()
    };
    let m = in_plane(&opts);
    check(std::slice::from_ref(&m), 0.02);
    opts.params.boundary_quadrature = false;
    let m = in_plane(&opts);
    println!("{} ({:+.2} %)", m.to_json(), 100.0 * m.rel_error());
    assert!(m.rel_error() < -0.05, "{:+.2} %", 100.0 * m.rel_error());
}

/// Sze 3.7 along its 5-level load path at refinement 0.75 (36 arc intervals, 2,590
/// particles): within 3.5 % at every level (measured +3.06 / +1.22 / +1.31 % at 0.25 /
/// 0.5 / 1 Pmax). The row converges from above; the stated resolution (4,557 particles,
/// +2.40 / +0.84 / +0.79 %, within the 3 % of the nonlinear paths) is validate's: eight
/// minutes of relaxation on CI's two cores, more than half this suite's budget alone.
#[test]
fn sze_3_7_within_3_5_percent_at_refinement_0_75() {
    check(
        &curved::sze_pinched_semicylinder(&CaseOptions::new().refined(0.75)).unwrap(),
        0.035,
    );
}

/// Largest |force| and |torque|/h over all particles after one force evaluation.
fn max_forces(sim: &mut Simulation) -> (f64, f64) {
    let _ = sim.strain_energy();
    let h = sim.reference().h;
    let (f, t) = sim.generalised_forces();
    let fm = f.iter().map(|v| v.norm()).fold(0.0, f64::max);
    let tm = t.iter().map(|v| v.norm() / h).fold(0.0, f64::max);
    (fm, tm)
}

fn free_model(cloud: ParticleCloud, t: f64, e: f64) -> Simulation {
    SimulationBuilder::new()
        .particles(cloud)
        .thickness(t)
        .material(SaintVenantKirchhoff::new(e, 0.3, 1.0).unwrap())
        .build()
        .unwrap()
}

/// At rest: zero internal force; after 500 steps nothing has moved. Then a rigid large
/// rotation + translation of every particle: internal forces stay at round-off.
fn rest_and_rigid_motion(cloud: ParticleCloud, t: f64) {
    let e = 1e7;
    let scale = e * t * cloud.spacing_of(0); // a force of unit strain over one particle
    let n = cloud.len();
    let mut sim = free_model(cloud, t, e);
    let (f0, t0) = max_forces(&mut sim);
    assert!(
        f0 < 1e-9 * scale && t0 < 1e-9 * scale,
        "rest state: |f| {f0:e}, |t|/h {t0:e} vs {scale:e}"
    );
    sim.run_steps(500).unwrap();
    let umax = (0..n)
        .map(|i| sim.displacement(i).unwrap().norm())
        .fold(0.0, f64::max);
    assert!(umax < 1e-12 * sim.reference().h, "moved by {umax:e}");
    let axis = Vector3::new(0.3, -1.0, 0.7).normalize();
    let angle = 2.0; // rad, about 115 degrees
    let r = Rotation3::from_axis_angle(&Unit::new_normalize(axis), angle);
    let shift = Vector3::new(1.0, 2.0, -3.0);
    for i in 0..n {
        let x0 = sim.reference().position[i];
        sim.set_position(i, r * x0 + shift).unwrap();
        sim.rotate_particle(i, axis * angle).unwrap();
    }
    let (f1, t1) = max_forces(&mut sim);
    assert!(
        f1 < 1e-8 * scale && t1 < 1e-8 * scale,
        "rigid motion: |f| {f1:e}, |t|/h {t1:e} vs {scale:e}"
    );
}

#[test]
fn hemisphere_lat_long_grid_at_rest_and_under_rigid_motion() {
    // lat/long grid: ring spacing shrinks towards the pole, neighbourhoods are irregular
    let c = spherical_zone(10.0, 0.0, FRAC_PI_2, 0.0, TAU, 12, 40).unwrap();
    rest_and_rigid_motion(c, 0.1);
}

#[test]
fn jittered_cylinder_panel_at_rest_and_under_rigid_motion() {
    let mut c = cylindrical_panel(5.0, 6.0, -0.6, 0.6, 20, 20).unwrap();
    c.jitter(0.25, 7).unwrap();
    rest_and_rigid_motion(c, 0.05);
}

#[test]
fn slit_annulus_builds_and_no_pair_crosses_the_slit() {
    let g = 1e-3;
    let c = annulus_uniform(6.0, 10.0, g, TAU - g, 0.5).unwrap();
    let cut = Cut::slit(
        Vector3::new(5.0, 0.0, 0.0),
        Vector3::new(11.0, 0.0, 0.0),
        Vector3::z(),
        1.0,
    )
    .unwrap();
    let x = c.positions.clone();
    let sim = SimulationBuilder::new()
        .particles(c)
        .thickness(0.03)
        .material(SaintVenantKirchhoff::new(21e6, 0.0, 1.0).unwrap())
        .pair_filter(cut)
        .build()
        .unwrap();
    let nb = &sim.reference().neighbours;
    let mut kept_across_other_side = 0;
    for i in 0..x.len() {
        for &j in nb.of(i) {
            let j = j as usize;
            let straddles = (x[i].y > 0.0) != (x[j].y > 0.0);
            if straddles {
                assert!(
                    x[i].x < 0.0 && x[j].x < 0.0,
                    "pair {i}-{j} crosses the slit"
                );
                kept_across_other_side += 1;
            }
        }
    }
    assert!(
        kept_across_other_side > 0,
        "pairs across y = 0 away from the slit must be kept"
    );
}

#[test]
fn follower_and_dead_pressure_agree_at_small_load() {
    use shellsph::model::FollowerPressure;
    use shellsph::model::rectangle;
    use shellsph::solve::{QuasiStaticParams, solve};
    let p = 1e-3; // tiny: the clamped plate (L/t = 50) deflects ~1e-4 t
    let build = |follower: bool| {
        let c = rectangle(1.0, 1.0, 12, 12).unwrap();
        let centre = c.indices("centre").unwrap()[0];
        let mut b = SimulationBuilder::new()
            .thickness(0.02)
            .material(SaintVenantKirchhoff::new(1e7, 0.3, 1.0).unwrap())
            .constraint(Constraint::clamped(c.indices("boundary").unwrap().to_vec()));
        let area_norm = c.areas.iter().map(|a| a * a).sum::<f64>().sqrt();
        b = if follower {
            b.effect(FollowerPressure::new(p, None, TimeFunction::Constant).unwrap())
        } else {
            b.load(Load::DeadPressure {
                pressure: p,
                particles: Particles::All,
                time_function: TimeFunction::Constant,
            })
        };
        (b.particles(c).build().unwrap(), centre, area_norm)
    };
    let (mut dead, centre, _) = build(false);
    solve(&mut dead, &[1.0], &QuasiStaticParams::new(), keep_going).unwrap();
    let (mut fol, _, _) = build(true);
    // the follower pressure counts as an external load in the residual: same relative
    // tolerance as for the dead pressure
    solve(&mut fol, &[1.0], &QuasiStaticParams::new(), keep_going).unwrap();
    let (wd, wf) = (
        dead.displacement(centre).unwrap().z,
        fol.displacement(centre).unwrap().z,
    );
    assert!(
        wd > 0.0,
        "dead pressure along +z must lift the plate: {wd:e}"
    );
    assert!(
        ((wf - wd) / wd).abs() < 1e-3,
        "follower {wf:e} vs dead {wd:e}"
    );
}

/// The hinged spherical panel (`unseen::spherical_panel_point_load`, a case the suite was
/// not built on: a doubly curved shell from a triangle mesh, through its limit point),
/// Newton: at 16 and 24 intervals the path passes its first maximum, and the limit load
/// and the deflection at 3,000 N (74 % of it) come nearer the converged shallow-shell
/// solution (measured −5.74 → −3.44 % and +5.24 → +3.79 %; at 48 intervals −2.13 and
/// +3.24 %, of which about 1 and 2 points are the transverse shear the Kirchhoff solution
/// lacks: docs/validation.md, cases not in the suite).
#[test]
fn spherical_panel_approaches_its_limit_load_under_refinement() {
    let mut opts = CaseOptions::new();
    opts.quasi_static.solver = StaticSolver::Newton;
    let err = |n: usize| {
        let ms = shellsph_validation::unseen::spherical_panel_point_load(&opts, n).unwrap();
        for m in &ms {
            println!("{}", m.to_json());
        }
        assert_eq!(ms.len(), 4, "three deflections and the limit load");
        assert!(
            ms.iter()
                .all(|m| m.measured.is_finite() && m.measured > 0.0)
        );
        (ms[2].rel_error(), ms[3].rel_error())
    };
    let ((w16, p16), (w24, p24)) = (err(16), err(24));
    assert!(
        p16 < 0.0 && p24.abs() < p16.abs(),
        "limit load {p16} -> {p24}"
    );
    assert!(w24.abs() < w16.abs(), "deflection at 3000 N {w16} -> {w24}");
}

/// Convergence table (not part of the suite): `CURVED_CASE=<name> CURVED_REFINEMENTS=1,2
/// cargo test --release --test curved convergence -- --ignored --nocapture`.
#[test]
#[ignore = "sweep: run on demand"]
fn convergence() {
    let name = std::env::var("CURVED_CASE").unwrap_or_else(|_| "scordelis_lo".into());
    let refs = std::env::var("CURVED_REFINEMENTS").unwrap_or_else(|_| "1,2".into());
    let case = shellsph_validation::all()
        .into_iter()
        .find(|c| c.name == name)
        .expect("no such case");
    for r in refs.split(',').filter_map(|s| s.trim().parse::<f64>().ok()) {
        for m in (case.run)(&CaseOptions::new().refined(r)).unwrap() {
            println!(
                "refinement {r}: {} ({:+.2} %)",
                m.to_json(),
                100.0 * m.rel_error()
            );
        }
    }
}

/// The hinged roof's lowest `ω²` (`solve::natural_modes` about each equilibrium of the
/// arc-length path, restored from a checkpoint) is positive up to the limit load and
/// negative after it: the tangent becomes singular where the load peaks, with no
/// bifurcation before, and the modal solve handles the unstable states. Refinement 0.5.
#[test]
fn hinged_roof_lowest_frequency_vanishes_at_its_limit_point() {
    use shellsph::solve::{Event, ModalParams, follow, natural_modes};
    use std::ops::ControlFlow;
    let opts = CaseOptions::new().refined(0.5);
    let (mut sim, centre) = curved::hinged_roof_model(&opts).unwrap();
    let mut path: Vec<(f64, shellsph::solve::Checkpoint)> = Vec::new();
    let mut w: Vec<(f64, f64)> = vec![(0.0, 0.0)];
    follow(&mut sim, &curved::hinged_roof_arc_length(), |s, e| {
        if let Event::PathStep(p) = e {
            path.push((p.load_factor, s.checkpoint()));
            let wc = -shellsph_validation::load_point_displacement(s, centre, &opts).z;
            w.push((wc, p.load_factor));
            let top = path.iter().map(|q| q.0).fold(f64::MIN, f64::max);
            if p.load_factor < 0.9 * top {
                return Ok(ControlFlow::Break(()));
            }
        }
        Ok(ControlFlow::Continue(()))
    })
    .unwrap();
    let k = (0..path.len())
        .max_by(|&a, &b| path[a].0.total_cmp(&path[b].0))
        .unwrap();
    assert!(k >= 2 && k + 1 < path.len(), "the path passes its maximum");
    let lowest: Vec<f64> = path
        .iter()
        .map(|(_, c)| {
            let (mut s, _) = curved::hinged_roof_model(&opts).unwrap();
            s.restore(c).unwrap();
            natural_modes(&mut s, &ModalParams::new().modes(1))
                .unwrap()
                .modes[0]
                .eigenvalue
        })
        .collect();
    for (i, (&(lf, _), w2)) in path.iter().zip(&lowest).enumerate() {
        println!("step {i}: load factor {lf:.5}, lowest ω² {w2:e}");
    }
    // stable before the maximum, unstable after it
    assert!(lowest[..k].iter().all(|&w2| w2 > 0.0), "{lowest:?}");
    assert!(lowest[k + 1..].iter().all(|&w2| w2 < 0.0), "{lowest:?}");
    // where ω² crosses zero (linear in the centre deflection between the two samples
    // around it) is the limit point the load path gives (`curved::path_maximum`, the
    // maximum of the polynomial through the highest points)
    let j = (0..lowest.len() - 1)
        .find(|&i| lowest[i] > 0.0 && lowest[i + 1] <= 0.0)
        .unwrap();
    let (wa, wb) = (w[j + 1].0, w[j + 2].0);
    let cross = wa + (wb - wa) * lowest[j] / (lowest[j] - lowest[j + 1]);
    let (w_max, _) = curved::path_maximum(&w, k + 1);
    println!("ω² = 0 at -W = {cross:.4}, the load's maximum at -W = {w_max:.4}");
    assert!(
        (cross / w_max - 1.0).abs() < 0.005,
        "ω² = 0 at -W = {cross}, the maximum at {w_max}"
    );
}
