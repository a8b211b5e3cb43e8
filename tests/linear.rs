//! Small-deformation (linear) kinematics, `[solver] kinematics = "linear"`: the same
//! answer as the finite law at a tiny load (first-order agreement), a very different one
//! at a large load (it really is linear), and typed errors for bad input.
#![cfg(feature = "serde")]

use shellsph::prelude::*;
use shellsph::scene::Scene;
use shellsph::solve::keep_going;

const SZE: &str = include_str!("../scenes/sze_3_1_end_shear.toml");

/// Sze 3.1 (cantilever strip, end shear) at the load factors `levels` of `Pmax = 4`,
/// solved by Newton (`static = "newton"`: the equilibrium of the default relaxation, in
/// seconds instead of a minute) to the relative residual `tol`; returns `(-U, W)` of the
/// tip at the last.
fn sze(kinematics: &str, levels: &str, tol: f64) -> (f64, f64) {
    sze_with(kinematics, "", levels, tol)
}

/// [`sze`] with further `[solver]` lines.
fn sze_with(kinematics: &str, solver: &str, levels: &str, tol: f64) -> (f64, f64) {
    let src = SZE
        .replace(
            "[geometry]",
            &format!(
                "[solver]\nkinematics = \"{kinematics}\"\nstatic = \"newton\"\n{solver}\n[geometry]"
            ),
        )
        .replace(
            "levels = [0.25, 0.5, 1.0]",
            &format!("levels = {levels}\ntolerance = {tol:e}\nmax_steps_per_level = 400000"),
        );
    // drop the S4R expectations: they hold only for the finite law at the listed levels
    let src = &src[..src.find("[[expect]]").expect("scene has expectations")];
    let scene = Scene::from_toml_str(src, "sze_linear.toml").expect("scene");
    let mut sim = scene.build().expect("build");
    assert_eq!(
        sim.params().kinematics,
        match kinematics {
            "linear" => Kinematics::Linear,
            _ => Kinematics::Finite,
        }
    );
    let r = scene.run(&mut sim, keep_going).expect("run");
    (
        *r.probes[0].value.last().expect("-U record"),
        *r.probes[1].value.last().expect("W record"),
    )
}

/// At `P = 1e-3 Pmax` (tip deflection 1.3e-3 L) the linear and finite tip deflections
/// agree to 1e-4 relative.
#[test]
fn linear_matches_finite_at_a_tiny_load() {
    let fin = sze("finite", "[1e-3]", 1e-6);
    let lin = sze("linear", "[1e-3]", 1e-6);
    let (wf, wl) = (fin.1, lin.1);
    println!("W_tip finite {wf:e} linear {wl:e} ({:+e})", wl / wf - 1.0);
    assert!(wf > 1e-2 && wf < 2e-2, "finite W_tip {wf}");
    assert!(
        (wl / wf - 1.0).abs() < 1e-4,
        "finite {wf:e} vs linear {wl:e}"
    );
}

/// At `Pmax` the linear answer is far from the S4R large-deflection reference
/// (`W = 6.698`, `-U = 3.286`): no shortening at all, and `W` more than 5 % off. It is not
/// 1000 × the tiny-load deflection either: the strains are linear in `x` and `d`, but the
/// director `d = R n0` still follows the finite rotation `R` (docs/theory.md §4), so the
/// tip rotation of ≈ 1.3 rad stiffens the response (`W` ≈ 0.54 × the beam-linear value).
/// Measured with first-order CSPM: with the default adaptive correction (second order at
/// the free edges) the linear law at this rotation has no equilibrium that relaxation
/// finds — it diverges (relative residual 1e10 after 4e5 steps at half the time step,
/// reported as `NotConverged`), one more sign that linear strains do not belong at
/// large rotations.
#[test]
fn linear_is_far_off_at_the_sze_3_1_maximum_load() {
    let small = sze("linear", "[1e-3]", 1e-6).1;
    let (u, w) = sze_with("linear", "gradient = \"cspm\"\n", "[1.0]", 1e-6);
    println!(
        "linear at Pmax: W_tip {w}, -U_tip {u} (S4R 6.698, 3.286), 1000 x tiny-load W {}",
        1e3 * small
    );
    assert!(u.abs() < 1e-3 * 3.286, "-U {u}");
    assert!((w / 6.698 - 1.0).abs() > 0.05, "W {w}");
    assert!(
        w < 0.7 * 1e3 * small && w > 0.4 * 1e3 * small,
        "W {w} vs 1000 x {small}"
    );
}

#[test]
fn bad_kinematics_are_typed_errors() {
    let with = |line: &str| SZE.replace("[geometry]", &format!("[solver]\n{line}\n\n[geometry]"));
    let s = Scene::from_toml_str(&with("kinematics = \"small\""), "x.toml").unwrap();
    match s.solver_params() {
        Err(ShellError::InvalidParameter { name, .. }) => assert!(name.contains("kinematics")),
        other => panic!("{other:?}"),
    }
    let s =
        Scene::from_toml_str(&with("kinematics = \"linear\"\ngauss_points = 2"), "x.toml").unwrap();
    match s.build() {
        Err(ShellError::InvalidParameter { name, .. }) => assert_eq!(name, "gauss_points"),
        other => panic!("{other:?}"),
    }
    // a wrong type names its line (the [solver] table opens on line 5)
    match Scene::from_toml_str(&with("kinematics = 1"), "x.toml") {
        Err(ShellError::Parse { line, message, .. }) => assert_eq!(line, 6, "{message}"),
        other => panic!("{:?}", other.err()),
    }
    let p = SolverParams {
        kinematics: Kinematics::Linear,
        gauss_points: 3,
        ..SolverParams::new()
    };
    assert!(p.validate().is_err());
}
