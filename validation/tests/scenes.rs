//! Scene files: every scene in scenes/ parses and builds, the fast ones meet their
//! expectations, a scene reproduces its shellsph-validation model exactly, bad files give typed
//! parse errors with the right line, and the `shellsph` runner's VTU output reads back.
#![cfg(feature = "serde")]

use std::path::PathBuf;

use shellsph::ShellError;
use shellsph::scene::Scene;
use shellsph::solve::keep_going;
use shellsph_validation::{CaseOptions, strips};

fn scenes_dir() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../scenes")
}

fn scene_files() -> Vec<PathBuf> {
    let mut v: Vec<PathBuf> = std::fs::read_dir(scenes_dir())
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|x| x == "toml"))
        .collect();
    v.sort();
    v
}

#[test]
fn every_scene_parses_and_builds() {
    let files = scene_files();
    // one per validation case of shellsph-validation (the curved cases twisted_beam,
    // macneal_harder_straight and sze_3_7_pinched_semicylinder have no scene yet)
    let names: Vec<&str> = shellsph_validation::all().iter().map(|c| c.name).collect();
    for case in [
        "cantilever_small_load",
        "sze_3_1_end_shear",
        "sze_3_2_roll_up",
        "cantilever_frequency",
        "plate_ssss_uniform",
        "plate_cccc_uniform",
        "plate_large_deflection",
        "scordelis_lo",
        "pinched_cylinder",
    ] {
        assert!(
            names.contains(&case),
            "{case} is no longer a case of shellsph-validation"
        );
        assert!(
            files.iter().any(|f| f.file_stem().unwrap() == case),
            "no scene for case {case}"
        );
    }
    for f in &files {
        let scene = Scene::from_file(f).unwrap_or_else(|e| panic!("{}: {e}", f.display()));
        assert_eq!(scene.name, f.file_stem().unwrap().to_str().unwrap());
        assert!(!scene.expect.is_empty(), "{}: no [[expect]]", f.display());
        let sim = scene
            .build()
            .unwrap_or_else(|e| panic!("{}: {e}", f.display()));
        assert!(sim.len() > 100);
        assert_eq!(
            scene.probe_particles(&sim).unwrap().len(),
            scene.probe.len()
        );
    }
}

/// The scene of 1.1 is the same model as `shellsph_validation::strips::cantilever_small_load`: the same
/// answer to the last digits, and it meets its expectation.
#[test]
fn cantilever_scene_matches_case_function_and_expectation() {
    let scene = Scene::from_file(scenes_dir().join("cantilever_small_load.toml")).unwrap();
    let mut sim = scene.build().unwrap();
    let report = scene.run(&mut sim, keep_going).unwrap();
    let w_scene = *report.probes[0].value.last().unwrap();
    let m = strips::cantilever_small_load(&CaseOptions::new()).unwrap();
    let w_case = m[0].measured;
    assert_eq!(m[0].particles, sim.len());
    assert!(
        ((w_scene - w_case) / w_case).abs() < 1e-12,
        "scene {w_scene:.15e} vs case {w_case:.15e}"
    );
    assert_eq!(report.checks.len(), 1);
    assert!(
        report.checks.iter().all(|c| c.passed),
        "{:?}",
        report.checks
    );
    // the expectation compares against the same reference as the case
    assert!((report.checks[0].reference - m[0].reference).abs() < 1e-15);
}

/// The fast scenes (a few seconds each in release) run and meet their expectations.
#[test]
fn fast_scenes_meet_their_expectations() {
    for name in ["plate_large_deflection"] {
        let scene = Scene::from_file(scenes_dir().join(format!("{name}.toml"))).unwrap();
        let mut sim = scene.build().unwrap();
        let report = scene.run(&mut sim, keep_going).unwrap();
        assert_eq!(report.checks.len(), scene.expect.len());
        for c in &report.checks {
            assert!(c.passed, "{name}: {c:?}");
        }
    }
}

fn parse_err(src: &str) -> (usize, String) {
    match Scene::from_toml_str(src, "bad.toml") {
        Err(ShellError::Parse {
            path,
            line,
            message,
        }) => {
            assert_eq!(path, "bad.toml");
            (line, message)
        }
        other => panic!("expected a parse error, got {other:?}"),
    }
}

const GOOD: &str = r#"name = "ok"
thickness = 0.1
[geometry]
kind = "rectangle"
lx = 1.0
ly = 0.2
spacing = 0.1
[material]
youngs_modulus = 1.2e6
poisson_ratio = 0.0
density = 1.0
[[constraint]]
kind = "clamped"
set = "edge_x0"
[[probe]]
name = "w"
set = "edge_x1"
[run]
kind = "dynamic"
end_time = 1e-3
"#;

#[test]
fn bad_scene_files_give_parse_errors_with_lines() {
    assert!(Scene::from_toml_str(GOOD, "good.toml").is_ok());
    // unknown field on line 11
    let (line, msg) = parse_err(&GOOD.replace("density = 1.0", "density = 1.0\ncolour = \"red\""));
    assert_eq!(line, 12, "{msg}");
    assert!(msg.contains("colour"), "{msg}");
    // wrong type on line 2
    let (line, msg) = parse_err(&GOOD.replace("thickness = 0.1", "thickness = \"thin\""));
    assert_eq!(line, 2, "{msg}");
    // missing material
    let no_mat = GOOD.replace(
        "[material]\nyoungs_modulus = 1.2e6\npoisson_ratio = 0.0\ndensity = 1.0\n",
        "",
    );
    let (_, msg) = parse_err(&no_mat);
    assert!(msg.contains("material"), "{msg}");
    // a syntax error names its line
    let (line, _) = parse_err(&GOOD.replace("lx = 1.0", "lx = = 1.0"));
    assert_eq!(line, 5);
    // semantic errors at build time are typed too
    let s = Scene::from_toml_str(
        &GOOD.replace("set = \"edge_x0\"", "set = \"edge_x9\""),
        "x.toml",
    )
    .unwrap();
    assert!(matches!(s.build(), Err(ShellError::NoSuchSet { .. })));
    let s = Scene::from_toml_str(&GOOD.replace("lx = 1.0", "lx = 1.0\nnx = 4"), "x.toml").unwrap();
    assert!(matches!(
        s.build(),
        Err(ShellError::InvalidParameter { .. })
    ));
}

#[test]
fn tiny_dynamic_scene_runs_with_every_load_and_effect_kind() {
    let src = format!(
        "{GOOD}{}",
        r#"
[[load]]
kind = "gravity"
acceleration = [0.0, 0.0, -9.81]
time_function = { kind = "smooth_ramp", duration = 1e-3 }
[[load]]
kind = "dead_pressure"
pressure = 10.0
time_function = { kind = "table", times = [0.0, 1e-3], values = [0.0, 1.0] }
[[load]]
kind = "point_force"
set = "edge_x1"
force = [0.0, 0.0, 1e-3]
[[load]]
kind = "line_moment"
set = "edge_x1"
moment_per_length = [0.0, -1e-3, 0.0]
[[effect]]
kind = "hourglass"
[[effect]]
kind = "artificial_viscosity"
[[effect]]
kind = "kelvin_voigt"
retardation_time = 1e-7
[[expect]]
probe = "w"
reference = 0.0
tolerance = 1.0
absolute = true
"#
    );
    let scene = Scene::from_toml_str(&src, "tiny.toml").unwrap();
    let mut sim = scene.build().unwrap();
    let mut events = 0;
    let r = scene
        .run(&mut sim, |_, _| {
            events += 1;
            Ok(std::ops::ControlFlow::Continue(()))
        })
        .unwrap();
    assert_eq!(events as u64, r.steps);
    assert_eq!(r.probes[0].value.len() as u64, r.steps + 1);
    assert!(r.probes[0].value.last().unwrap().abs() > 0.0);
    assert!(r.checks[0].passed);
}

/// A dynamic run longer than the kept records: every record is streamed to the probe's
/// CSV, memory holds a thinned copy, and the expectations read the full record (issue 10,
/// item 4: probe records used to grow in memory until the run ended).
#[test]
fn long_runs_stream_every_probe_record() {
    use shellsph::output::read_csv_file;
    use shellsph::scene::MAX_KEPT_RECORDS;
    let src = format!(
        "{}{}",
        GOOD.replace("end_time = 1e-3", "end_time = 0.3"),
        r#"
[initial_velocity]
kind = "cantilever_mode"
length = 1.0
beta = 1.8751041
amplitude = 1.0e-3
direction = [0.0, 0.0, 1.0]
[[expect]]
probe = "w"
measure = "frequency"
reference = 1.0
tolerance = 1e9
"#
    );
    let scene = Scene::from_toml_str(&src, "long.toml").unwrap();
    let mut sim = scene.build().unwrap();
    let dir = std::env::temp_dir().join(format!("shellsph-stream-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let r = scene
        .run_streaming(&mut sim, Some(&dir), |_, _| {
            Ok(std::ops::ControlFlow::Continue(()))
        })
        .unwrap();
    let (header, rows) = read_csv_file(dir.join("w.csv")).unwrap();
    std::fs::remove_dir_all(&dir).ok();
    assert_eq!(header, ["time", "load_factor", "w"]);
    let p = &r.probes[0];
    assert!(r.steps as usize > MAX_KEPT_RECORDS, "{} steps", r.steps);
    assert_eq!(rows.len() as u64, r.steps + 1);
    assert_eq!(p.records, r.steps + 1);
    assert!(p.value.len() <= MAX_KEPT_RECORDS);
    assert_eq!(p.last.unwrap().2, rows.last().unwrap()[2]);
    // the frequency from the whole streamed record, as the check computed it
    let mut crossings = Vec::new();
    for k in 2..rows.len() {
        let (v0, v1) = (rows[k - 1][2], rows[k][2]);
        if (v0 > 0.0 && v1 <= 0.0 || v0 < 0.0 && v1 >= 0.0) && crossings.len() < 2 {
            let (t0, t1) = (rows[k - 1][0], rows[k][0]);
            crossings.push(t1 - (t1 - t0) * v1 / (v1 - v0));
        }
    }
    assert_eq!(crossings.len(), 2, "the probe oscillates");
    let f = 0.5 / (crossings[1] - crossings[0]);
    assert_eq!(r.checks[0].measured, f);
}

/// Run scene `name` and its shellsph-validation function; every case measurement must be matched
/// by an `[[expect]]` check with the same signed error `measured - reference` (the
/// roll-up's closing measure is stated as `1 + d/L` against 1 in the case and as `d/L`
/// against 0 in the scene).
fn scene_matches_case(name: &str) {
    scenes_match_case(name, &[name], &CaseOptions::new());
}

/// Like [`scene_matches_case`] for a case that several scene files split between them
/// (one per load direction, say): every case measurement must be matched by a check of
/// one of the scenes.
fn scenes_match_case(name: &str, scenes: &[&str], opts: &CaseOptions) {
    let case = shellsph_validation::all()
        .into_iter()
        .find(|c| c.name == name)
        .unwrap();
    let measurements = (case.run)(opts).unwrap();
    let mut checks = Vec::new();
    for file in scenes {
        let scene = Scene::from_file(scenes_dir().join(format!("{file}.toml"))).unwrap();
        let mut sim = scene.build().unwrap();
        checks.extend(scene.run(&mut sim, keep_going).unwrap().checks);
    }
    for m in &measurements {
        let e = m.measured - m.reference;
        // the roll-up's closing measure: the case takes the root at the tip's *current* y,
        // the scene at its reference y = 0.6 (the strip's width drift, ~1e-8, separates them)
        let tol = if m.quantity.starts_with("1+|x_tip") {
            1e-7
        } else {
            1e-9 * m.reference.abs() + 1e-13
        };
        let hit = checks
            .iter()
            .any(|c| ((c.measured - c.reference) - e).abs() <= tol);
        assert!(
            hit,
            "{name}: case {} = {:.12e} (ref {}) has no matching scene check in {:?}",
            m.quantity, m.measured, m.reference, checks
        );
    }
}

/// Heavy (706 s in release on two busy cores): the curved scenes reproduce their case
/// functions.
#[test]
#[ignore = "heavy: run with --ignored"]
fn curved_scenes_match_case_functions() {
    for name in [
        "scordelis_lo",
        "pinched_cylinder",
        "sze_3_7_pinched_semicylinder",
    ] {
        scene_matches_case(name);
    }
    scenes_match_case(
        "twisted_beam",
        &["twisted_beam_z", "twisted_beam_y"],
        &CaseOptions::new(),
    );
    scenes_match_case(
        "macneal_harder_straight",
        &[
            "macneal_harder_extension",
            "macneal_harder_in_plane_shear",
            "macneal_harder_out_of_plane_shear",
        ],
        &CaseOptions::new(),
    );
}

/// Heavy (about 3 min in release): the strip and plate scenes reproduce their case
/// functions.
#[test]
#[ignore = "heavy: run with --ignored"]
fn strip_and_plate_scenes_match_case_functions() {
    for name in [
        "plate_large_deflection",
        "plate_ssss_uniform",
        "plate_cccc_uniform",
        "sze_3_1_end_shear",
        "sze_3_2_roll_up",
        "cantilever_frequency",
    ] {
        scene_matches_case(name);
    }
}

/// A follower pressure in a quasi-static scene is scaled by the load factor; in the
/// small-deflection regime it gives the dead-pressure answer.
#[test]
fn follower_pressure_scene_follows_the_load_factor() {
    let base = r#"name = "fp"
thickness = 0.05
[geometry]
kind = "rectangle"
lx = 1.0
ly = 1.0
nx = 10
ny = 10
[material]
youngs_modulus = 1.0e6
poisson_ratio = 0.3
density = 1.0
[[constraint]]
kind = "clamped"
set = "edge_x0"
[[constraint]]
kind = "clamped"
set = "edge_x1"
[[constraint]]
kind = "clamped"
set = "edge_y0"
[[constraint]]
kind = "clamped"
set = "edge_y1"
[[effect]]
kind = "hourglass"
[[probe]]
name = "w"
set = "centre"
"#;
    let run = |extra: &str| {
        let scene = Scene::from_toml_str(&format!("{base}{extra}"), "fp.toml").unwrap();
        let mut sim = scene.build().unwrap();
        let r = scene.run(&mut sim, keep_going).unwrap();
        r.probes[0].value.clone()
    };
    let dead = run(
        "[[load]]\nkind = \"dead_pressure\"\npressure = -1.0\n[run]\nkind = \"quasi_static\"\nlevels = [0.5, 1.0]\ntolerance = 1e-7\n",
    );
    // follower pressure only: the residual is absolute, so the tolerance is too
    let follower = run(
        "[[effect]]\nkind = \"follower_pressure\"\npressure = -1.0\n[run]\nkind = \"quasi_static\"\nlevels = [0.5, 1.0]\ntolerance = 1e-9\n",
    );
    assert!(dead[1] < 0.0 && follower[1] < 0.0);
    assert!(
        ((follower[0] / follower[1]) - 0.5).abs() < 1e-3,
        "not scaled by the load factor: {follower:?}"
    );
    assert!(
        ((follower[1] - dead[1]) / dead[1]).abs() < 1e-2,
        "follower {follower:?} vs dead {dead:?}"
    );
}

/// Everything checkable is checked when the scene is read, before anything runs or any
/// file is written (issue 10, items 4, 7, 8): a mistyped `[[expect]]` probe, an empty
/// probe name, probe names that collide as file names, a NaN `nearest`, a scene name that
/// is a path, a level not on the load path, and the resource budgets (particles estimated
/// before generation, steps, frames, probe values).
#[test]
fn scene_mistakes_are_found_before_the_run() {
    let expect = "[[expect]]\nprobe = \"W\"\nreference = 1.0\ntolerance = 0.1\n";
    for (bad, what) in [
        (format!("{GOOD}{expect}"), "expect.probe"),
        (GOOD.replace("name = \"w\"", "name = \"\""), "probe.name"),
        (
            format!("{GOOD}[[probe]]\nname = \"W\"\nset = \"edge_x1\"\n"),
            "probe.name",
        ),
        (
            GOOD.replace("name = \"w\"", "name = \"a/b\"")
                + "[[probe]]\nname = \"a_b\"\nset = \"edge_x1\"\n",
            "probe.name",
        ),
        (
            GOOD.replace("set = \"edge_x1\"", "nearest = [nan, 0.0, 0.0]"),
            "probe nearest",
        ),
        (GOOD.replace("name = \"ok\"", "name = \"../x\""), "name"),
        (
            GOOD.replace("end_time = 1e-3", "end_time = inf"),
            "end_time",
        ),
        (GOOD.replace("spacing = 0.1", "spacing = 1e-6"), "particles"),
        (
            GOOD.replace("spacing = 0.1", "spacing = 1e-300"),
            "particles",
        ),
        (
            GOOD.replace("spacing = 0.1", "nx = 1000000\nny = 1000000"),
            "particles",
        ),
    ] {
        let e = Scene::from_toml_str(&bad, "bad.toml").expect_err(what);
        let msg = e.to_string();
        assert!(msg.contains(what), "{what}: {msg}");
        assert!(msg.len() < 1200, "{msg}");
    }
    // a level not on the path
    let qs = GOOD.replace(
        "kind = \"dynamic\"\nend_time = 1e-3",
        "kind = \"quasi_static\"\nlevels = [0.5, 1.0]",
    );
    let bad = format!(
        "{qs}[[expect]]\nprobe = \"w\"\nat_load_factor = 0.7\nreference = 1.0\ntolerance = 0.1\n"
    );
    let e = Scene::from_toml_str(&bad, "bad.toml").expect_err("level");
    assert!(e.to_string().contains("at_load_factor"), "{e}");
    // budgets of the built model: steps and frames, raised by `[limits]`
    let long = GOOD.replace("end_time = 1e-3", "end_time = 1e7");
    let s = Scene::from_toml_str(&long, "x.toml").unwrap();
    let sim = s.build().unwrap();
    assert!(matches!(
        s.check_run_budget(&sim),
        Err(ShellError::ResourceLimit { what: "steps", .. })
    ));
    let frames = format!(
        "{}[output]\nvtu_every = 1\n",
        GOOD.replace("end_time = 1e-3", "end_time = 0.1")
    );
    let s = Scene::from_toml_str(&frames, "x.toml").unwrap();
    let sim = s.build().unwrap();
    let e = s.check_run_budget(&sim).expect_err("frames");
    assert!(
        matches!(e, ShellError::ResourceLimit { what: "frames", .. }),
        "{e}"
    );
    assert!(e.to_string().contains("limits.max_frames"), "{e}");
    let raised = format!(
        "{}[output]\nvtu_every = 1\n[limits]\nmax_frames = 100000\n",
        GOOD.replace("end_time = 1e-3", "end_time = 0.1")
    );
    let s = Scene::from_toml_str(&raised, "x.toml").unwrap();
    let sim = s.build().unwrap();
    s.check_run_budget(&sim).unwrap();
    // a huge error message is cut
    let huge = GOOD.replace("name = \"ok\"", &format!("name = {}", "x".repeat(100_000)));
    let e = Scene::from_toml_str(&huge, "bad.toml").expect_err("huge");
    assert!(e.to_string().len() < 1200, "{}", e.to_string().len());
}

/// Only regular files are read (a device file used to abort the runner), and the scene
/// runner refuses a scene whose name is a path before it creates anything.
#[cfg(unix)]
#[test]
fn device_files_are_not_read() {
    let e = Scene::from_file("/dev/zero").expect_err("device");
    assert!(e.to_string().contains("not a regular file"), "{e}");
    let obj = GOOD.replace(
        "kind = \"rectangle\"\nlx = 1.0\nly = 0.2\nspacing = 0.1",
        "kind = \"obj\"\npath = \"/dev/zero\"",
    );
    let s = Scene::from_toml_str(&obj, "x.toml").unwrap();
    let e = s.build().expect_err("device");
    assert!(e.to_string().contains("not a regular file"), "{e}");
}
