//! Validation against BENCHMARKS.md §1 (straight strips and flat plates), in release.
//!
//! Every number compared here is an external reference (closed form, series or ABAQUS
//! S4R); none of them is an input of the solver. Tolerances are those of the issue.

use shellsph_validation::{CaseOptions, Measurement, curved, plates, strips};

fn check(ms: &[Measurement], tol: f64) {
    assert!(!ms.is_empty());
    for m in ms {
        println!("{}", m.to_json());
        assert!(
            m.measured.is_finite(),
            "{} {}: not finite",
            m.case,
            m.quantity
        );
        assert!(
            m.rel_error().abs() <= tol,
            "{} {}: measured {} vs reference {} ({:+.2} %, tolerance {} %)",
            m.case,
            m.quantity,
            m.measured,
            m.reference,
            100.0 * m.rel_error(),
            100.0 * tol
        );
    }
}

#[test]
fn cantilever_small_load_matches_timoshenko_within_2_percent() {
    check(
        &strips::cantilever_small_load(&CaseOptions::new()).unwrap(),
        0.02,
    );
}

#[test]
fn sze_3_1_end_shear_within_3_percent() {
    let ms = strips::sze_end_shear(&CaseOptions::new()).unwrap();
    assert_eq!(ms.len(), 6, "-U and W at three load levels");
    check(&ms, 0.03);
}

#[test]
fn sze_3_2_roll_up_within_3_percent_and_closes_the_circle() {
    let ms = strips::sze_roll_up(&CaseOptions::new()).unwrap();
    assert_eq!(ms.len(), 5);
    // the last measurement is 1 + |tip - root|/L: within 0.03 L of the root
    check(&ms, 0.03);
}

/// The roll-up's half-circle deflection and full-circle closure are not monotone on the
/// validation row (−0.24 / −0.26 / −0.25 % and +0.75 / +0.96 / +0.83 % at refinement
/// 0.5 / 0.75 / 1: four to six particles across). Past refinement 1 they converge
/// (docs/validation.md, the continued rows): solved by Newton at 1 and 1.5 both errors
/// fall by more than a third (measured −0.23 → −0.13 % and +0.80 → +0.43 %).
#[test]
fn sze_3_2_roll_up_converges_past_refinement_1() {
    use shellsph::solve::StaticSolver;
    let run = |r: f64| {
        let mut opts = CaseOptions::new().refined(r);
        opts.quasi_static.solver = StaticSolver::Newton;
        strips::sze_roll_up(&opts).unwrap()
    };
    let (coarse, fine) = (run(1.0), run(1.5));
    for q in ["W_tip@M/Mmax=0.5", "1+|x_tip-x_root|/L@M/Mmax=1"] {
        let err = |ms: &[Measurement]| {
            ms.iter()
                .find(|m| m.quantity == q)
                .map(|m| m.rel_error().abs())
                .expect("the quantity is measured")
        };
        let (a, b) = (err(&coarse), err(&fine));
        println!("{q}: {:.3} % -> {:.3} %", 100.0 * a, 100.0 * b);
        assert!(
            b < 2.0 / 3.0 * a,
            "{q}: error {a} at refinement 1, {b} at 1.5"
        );
    }
}

/// The free vibration's frequency, and its modal counterpart (the lowest natural mode of
/// the same model, which the validation report continues the row with) agreeing with it:
/// measured 10.01867 Hz against 10.01938 Hz (7e-5), the explicit run's time integration
/// and the higher modes its initial shape excites.
#[test]
fn cantilever_first_frequency_within_2_percent() {
    let explicit = strips::cantilever_frequency(&CaseOptions::new()).unwrap();
    check(&explicit, 0.02);
    let mut opts = CaseOptions::new();
    opts.quasi_static.solver = shellsph::solve::StaticSolver::Newton;
    let modal = strips::cantilever_frequency(&opts).unwrap();
    check(&modal, 0.02);
    let (a, b) = (explicit[0].measured, modal[0].measured);
    assert!((b / a - 1.0).abs() < 5e-4, "explicit {a} Hz, modal {b} Hz");
}

#[test]
fn ssss_plate_uniform_load_within_3_percent() {
    check(&plates::ssss_uniform(&CaseOptions::new()).unwrap(), 0.03);
}

#[test]
fn cccc_plate_uniform_load_within_3_percent() {
    check(&plates::cccc_uniform(&CaseOptions::new()).unwrap(), 0.03);
}

#[test]
fn large_deflection_plate_within_5_percent() {
    check(
        &plates::large_deflection(&CaseOptions::new()).unwrap(),
        0.05,
    );
}

/// A result at one resolution proves little: the SSSS plate error must shrink under
/// refinement (METHOD.md §8 shows a solver that stiffens instead).
#[test]
fn ssss_plate_converges_under_refinement() {
    let coarse = plates::ssss_uniform(&CaseOptions::new().refined(0.5)).unwrap()[0]
        .rel_error()
        .abs();
    let fine = plates::ssss_uniform(&CaseOptions::new()).unwrap()[0]
        .rel_error()
        .abs();
    println!("SSSS error: 20x20 {coarse:.4}, 40x40 {fine:.4}");
    assert!(
        fine < 0.5 * coarse,
        "error {coarse} -> {fine} does not converge"
    );
}

/// The hinged cylindrical roof (Sze et al. 2004, t = 12.7) followed by arc length through
/// its limit point: the limit load within 3 % of ABAQUS S4R, and the centre deflection at
/// the limit within 6 % of the S4R sample given as the first maximum. The path is flat
/// there and that sample lies past the maximum (docs/quasistatic.md): the converged limit
/// point itself is 4.86 % below it, so the bound is that gap plus a discretisation margin
/// (measured −5.01 % at refinement 1). The strict checks are against the limit point of
/// the converged shallow-shell solution (`curved::SHALLOW_SHELL_LIMIT`, an independent C1
/// finite-element solution): both within 3 % (measured −1.59 % and −0.16 %).
#[test]
fn hinged_roof_limit_load_within_3_percent() {
    let ms = curved::hinged_roof_snap_through(&CaseOptions::new()).unwrap();
    for m in &ms {
        println!("{}", m.to_json());
    }
    assert_eq!(
        ms.len(),
        4,
        "P and W at the limit, against S4R and the shallow shell"
    );
    check(&ms[..1], 0.03);
    check(&ms[1..2], 0.06);
    check(&ms[2..], 0.03);
}

/// The whole clamped plate under a central point load (no symmetry cut: the model of a
/// user who does not use symmetry planes; `unseen::clamped_plate_point_load_full`), at 32
/// intervals, Newton: the default smoothed point load reads within 1.5 % of the Kirchhoff
/// series, and the stabilisation coefficient moves it (`c_hg` 0.05 against 1) by less than
/// it moves the single pass (measured +0.26 %; 4.4 against 6.9 points; the single pass
/// reads +5.25 %, docs/theory.md §7).
#[test]
fn whole_clamped_plate_point_load_within_1_5_percent() {
    use shellsph::model::PointLoadDistribution;
    use shellsph::solve::StaticSolver;
    let run = |dist: PointLoadDistribution, c_hg: Option<f64>| {
        let mut opts = CaseOptions::new().refined(0.5);
        opts.quasi_static.solver = StaticSolver::Newton;
        opts.params.point_loads = dist;
        if let Some(c) = c_hg {
            opts.params.hourglass = c;
        }
        let ms = shellsph_validation::unseen::clamped_plate_point_load_full(&opts).unwrap();
        println!("{}", ms[0].to_json());
        ms[0].rel_error()
    };
    let default = CaseOptions::new().params.point_loads;
    assert_eq!(default, PointLoadDistribution::Smoothed);
    let e = run(default, None);
    assert!(e.abs() <= 0.015, "{:+.2} %", 100.0 * e);
    let grip = |dist| run(dist, Some(0.05)) - run(dist, Some(1.0));
    let (smoothed, single) = (grip(default), grip(PointLoadDistribution::Consistent));
    assert!(
        smoothed.abs() < single.abs(),
        "c_hg grip {:.2} points (smoothed) against {:.2} (single pass)",
        100.0 * smoothed,
        100.0 * single
    );
}
