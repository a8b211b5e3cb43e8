//! The `shellsph` runner end to end: check, run (VTU frames, PVD, probe CSV and SVG
//! plots that read back with the expected fields), profile, and a bad scene file.

#[path = "../src/vtu_reader.rs"]
mod vtu_reader;

use vtu_reader::{read_pvd_file, read_vtu_file};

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

/// The runner writes VTU frames that read back with the expected fields.
#[test]
fn runner_output_reads_back() {
    let dir = std::env::temp_dir().join(format!("shellsph_runner_{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let scene = dir.join("tiny.toml");
    let src = GOOD.replace(
        "end_time = 1e-3",
        "end_time = 2e-3\n[output]\nvtu_every = 20",
    ) + "[[load]]\nkind = \"line_force\"\nset = \"edge_x1\"\nforce_per_length = [0.0, 0.0, 0.01]\n";
    std::fs::write(&scene, src).unwrap();
    let out = dir.join("out");
    let bin = env!("CARGO_BIN_EXE_shellsph");
    let st = std::process::Command::new(bin)
        .args(["check", scene.to_str().unwrap()])
        .status()
        .unwrap();
    assert!(st.success());
    let st = std::process::Command::new(bin)
        .args([
            "run",
            scene.to_str().unwrap(),
            "--out",
            out.to_str().unwrap(),
        ])
        .status()
        .unwrap();
    assert!(st.success());
    let frames = read_pvd_file(out.join("ok.pvd")).unwrap();
    assert!(frames.len() >= 2);
    let last = read_vtu_file(out.join(&frames.last().unwrap().1)).unwrap();
    for (name, comps) in [
        ("displacement", 3),
        ("velocity", 3),
        ("director", 3),
        ("membrane_force", 3),
        ("moment", 3),
        ("shear_force", 2),
        ("von_mises_top", 1),
        ("von_mises_bottom", 1),
    ] {
        let (c, v) = last
            .field(name)
            .unwrap_or_else(|| panic!("no field {name}"));
        assert_eq!(c, comps, "{name}");
        assert_eq!(v.len(), comps * last.points.len());
        assert!(v.iter().all(|x| x.is_finite()), "{name}");
    }
    let (_, vm) = last.field("von_mises_top").unwrap();
    assert!(vm.iter().any(|&s| s > 0.0));
    let (_, u) = last.field("displacement").unwrap();
    assert!(u.iter().any(|&x| x.abs() > 0.0));
    let (head, rows) = shellsph::output::read_csv_file(out.join("w.csv")).unwrap();
    assert_eq!(head, ["time", "load_factor", "w"]);
    assert!(rows.len() > 10);
    assert!(
        std::fs::read_to_string(out.join("w.svg"))
            .unwrap()
            .contains("<polyline")
    );
    let st = std::process::Command::new(bin)
        .args(["profile", out.to_str().unwrap()])
        .status()
        .unwrap();
    assert!(st.success());
    assert!(
        std::fs::read_to_string(out.join("profile.svg"))
            .unwrap()
            .contains("<polyline")
    );
    // a bad scene is a failure exit, not a panic
    std::fs::write(&scene, "name = 3\n").unwrap();
    let o = std::process::Command::new(bin)
        .args(["check", scene.to_str().unwrap()])
        .output()
        .unwrap();
    assert!(!o.status.success());
    assert!(String::from_utf8_lossy(&o.stderr).contains("tiny.toml:1"));
    std::fs::remove_dir_all(&dir).ok();
}
