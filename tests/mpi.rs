//! The distributed step (feature `mpi`) is bit-identical to the serial one: the plate of
//! `bin/mpi_plate.rs` stepped serially and on 1, 2 and 4 MPI ranks (`mpirun`, 4
//! oversubscribed on a small machine) gives the same displacements and directors to the
//! last bit, and so does the quasi-static relaxation. Needs `mpirun` on the `PATH`
//! (Debian: `openmpi-bin`).

use std::path::PathBuf;
use std::process::{Command, Output};
use std::sync::Mutex;
use std::sync::atomic::{AtomicUsize, Ordering};

const BIN: &str = env!("CARGO_BIN_EXE_mpi_plate");

fn out_dir() -> PathBuf {
    let d = PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join("mpi_plate");
    std::fs::create_dir_all(&d).unwrap();
    d
}

/// One `mpirun` at a time: the tests run on parallel threads, and concurrent Open MPI
/// launchers race on their shared session directory under `/tmp` (one removes
/// `/tmp/ompi.<host>.<uid>` while another creates its `pid.N` inside: `orte_init failed`).
static LAUNCH: Mutex<()> = Mutex::new(());

/// Run `cmd` (an `mpirun` launch or the serial binary) with the launch lock held.
fn output(mut cmd: Command) -> Output {
    // a test that failed while holding the lock does not fail the others
    let _one_at_a_time = LAUNCH
        .lock()
        .unwrap_or_else(|poisoned| poisoned.into_inner());
    let out = cmd.output().expect("the command starts");
    // the launch's own session directory (Open MPI has emptied it)
    if let Some((_, Some(tmp))) = cmd.get_envs().find(|(key, _)| *key == "TMPDIR") {
        let _ = std::fs::remove_dir_all(tmp);
    }
    out
}

/// Run `cmd`, fail the test with its output if it fails; return its standard output.
fn run(cmd: Command) -> String {
    let shown = format!("{cmd:?}");
    let out = output(cmd);
    let stdout = String::from_utf8_lossy(&out.stdout).into_owned();
    assert!(
        out.status.success(),
        "{shown} failed: {}\n{stdout}\n{}",
        out.status,
        String::from_utf8_lossy(&out.stderr)
    );
    stdout
}

fn mpirun(np: usize, args: &[&str]) -> String {
    run(mpirun_command(np, args))
}

/// `mpirun -np <np>` of the driver, with a session directory of its own (`TMPDIR`), so
/// that no launch shares one with another, with an earlier one or with another user's.
fn mpirun_command(np: usize, args: &[&str]) -> Command {
    static LAUNCHES: AtomicUsize = AtomicUsize::new(0);
    // (short and under the system's temporary directory: Open MPI's sockets live in it,
    // and a socket path has at most 107 bytes)
    let tmp = std::env::temp_dir().join(format!(
        "shellsph-mpi-{}-{}",
        std::process::id(),
        LAUNCHES.fetch_add(1, Ordering::Relaxed)
    ));
    std::fs::create_dir_all(&tmp).unwrap();
    let mut cmd = Command::new("mpirun");
    cmd.env("TMPDIR", &tmp);
    // Open MPI refuses root without these (CI runs as root); harmless otherwise
    cmd.env("OMPI_ALLOW_RUN_AS_ROOT", "1")
        .env("OMPI_ALLOW_RUN_AS_ROOT_CONFIRM", "1")
        .args(["-np", &np.to_string(), "--oversubscribe", BIN])
        .args(args);
    cmd
}

fn state(path: &PathBuf) -> Vec<String> {
    std::fs::read_to_string(path)
        .unwrap()
        .lines()
        .map(String::from)
        .collect()
}

/// The state file the serial driver writes to `path` with the options `common`.
fn serial_state(path: &PathBuf, common: &[&str]) -> Vec<String> {
    let mut cmd = Command::new(BIN);
    cmd.arg("--serial")
        .args(common)
        .args(["--out", path.to_str().unwrap()]);
    run(cmd);
    state(path)
}

/// More than half the particles of a state file (displacements as f64 bits, hex) moved by
/// more than `tol` in some component.
fn assert_most_moved(state: &[String], tol: f64) {
    let moved = state
        .iter()
        .filter(|l| {
            l.split(' ')
                .take(3)
                .any(|h| f64::from_bits(u64::from_str_radix(h, 16).unwrap()).abs() > tol)
        })
        .count();
    assert!(moved > state.len() / 2, "{moved} particles moved");
}

#[test]
fn one_two_and_four_ranks_are_bit_identical_to_serial() {
    let dir = out_dir();
    let common = ["--side", "20", "--steps", "150"];
    let reference = serial_state(&dir.join("serial.txt"), &common);
    assert_eq!(reference.len(), 21 * 21);
    // the plate has moved (a test that cannot fail would compare zeros)
    assert_most_moved(&reference, 1e-6);
    for np in [1, 2, 4] {
        let path = dir.join(format!("ranks{np}.txt"));
        let vtu = dir.join(format!("vtu{np}"));
        let _ = std::fs::remove_dir_all(&vtu);
        let extra = [
            "--out",
            path.to_str().unwrap(),
            "--vtu",
            vtu.to_str().unwrap(),
        ];
        let args = [&common[..], &extra[..]].concat();
        let log = mpirun(np, &args);
        let got = state(&path);
        assert_eq!(got.len(), reference.len(), "{np} ranks");
        let differ = got.iter().zip(&reference).filter(|(a, b)| a != b).count();
        assert_eq!(differ, 0, "{np} ranks: {differ} particles differ\n{log}");
        if np > 1 {
            // every rank exchanged a halo, three times per step
            assert_eq!(log.matches("in 3 exchanges").count(), np, "{log}");
        }
        // the per-rank pieces, read through their .pvtu index by an independent reader,
        // hold the same displacements
        let u = pvtu_displacements(&vtu.join("plate.pvtu"), np);
        let serial_u: Vec<u64> = reference
            .iter()
            .flat_map(|l| {
                l.split(' ')
                    .take(3)
                    .map(|h| u64::from_str_radix(h, 16).unwrap())
                    .collect::<Vec<_>>()
            })
            .collect();
        let u_bits: Vec<u64> = u.iter().map(|x| x.to_bits()).collect();
        assert!(u_bits == serial_u, "{np} ranks: the .pvtu pieces differ");
    }
}

/// The membrane strain-gradient energy distributed: its conjugates are one more halo
/// exchange per step, and 2 ranks give the serial run's bits.
#[test]
fn strain_gradient_on_two_ranks_is_bit_identical_to_serial() {
    let dir = out_dir();
    let common = ["--side", "12", "--steps", "60", "--strain-gradient"];
    let reference = serial_state(&dir.join("serial_sg.txt"), &common);
    assert_eq!(reference.len(), 13 * 13);
    assert_most_moved(&reference, 1e-9);
    let path = dir.join("ranks2_sg.txt");
    let args = [&common[..], &["--out", path.to_str().unwrap()][..]].concat();
    let log = mpirun(2, &args);
    let got = state(&path);
    let differ = got.iter().zip(&reference).filter(|(a, b)| a != b).count();
    assert_eq!(differ, 0, "{differ} particles differ\n{log}");
    assert_eq!(log.matches("in 4 exchanges").count(), 2, "{log}");
}

/// The `displacement` arrays of the pieces of a `.pvtu` index, read by vtkio, in piece
/// order.
fn pvtu_displacements(index: &std::path::Path, pieces_expected: usize) -> Vec<f64> {
    use vtkio::model::{Attribute, DataSet};
    let vtk = vtkio::Vtk::import(index).unwrap_or_else(|e| panic!("{}: {e:?}", index.display()));
    let DataSet::UnstructuredGrid { pieces, .. } = vtk.data else {
        panic!("not an unstructured grid");
    };
    assert_eq!(pieces.len(), pieces_expected);
    let mut u = Vec::new();
    for p in &pieces {
        let piece = p
            .load_piece_data(vtk.file_path.as_deref())
            .unwrap_or_else(|e| panic!("a piece of {}: {e:?}", index.display()));
        let a = piece
            .data
            .point
            .iter()
            .find_map(|a| match a {
                Attribute::DataArray(d) if d.name == "displacement" => Some(d),
                _ => None,
            })
            .expect("a displacement array");
        u.extend(a.data.clone().into_vec::<f64>().expect("Float64 data"));
    }
    u
}

/// What the driver does not distribute it refuses with a clear error (every rank fails;
/// instead of running something else).
#[test]
fn models_that_are_not_distributed_are_refused() {
    for (flag, expect) in [
        (
            "--viscosity",
            "not supported in a distributed run: the effect `artificial_viscosity`",
        ),
        (
            "--symmetry",
            "not supported in a distributed run: symmetry planes",
        ),
    ] {
        let out = output(mpirun_command(2, &["--side", "8", "--steps", "2", flag]));
        let stderr = String::from_utf8_lossy(&out.stderr);
        assert!(!out.status.success(), "{flag}: ran");
        // mpirun may end the other rank before it prints
        assert!(stderr.contains(expect), "{flag}: {stderr}");
    }
}

/// The `static steps N residual R` of the summary lines of a quasi-static run: the
/// serial line, or one line per rank.
fn static_summaries(log: &str) -> Vec<(u64, f64)> {
    log.lines()
        .filter(|l| l.starts_with("serial ") || l.starts_with("rank "))
        .map(|l| {
            let words: Vec<&str> = l.split(' ').collect();
            let after = |key: &str| {
                let k = words.iter().position(|w| *w == key).expect(key);
                words[k + 1]
            };
            let steps = after("steps").parse().unwrap();
            let residual = after("residual").parse().unwrap();
            (steps, residual)
        })
        .collect()
}

/// The quasi-static relaxation (FIRE, the default) of a small plate on 2 and 4 ranks
/// reaches the serial equilibrium to the last bit, in the serial number of steps, with
/// every rank's final residual below the tolerance (the sums it decides on are the
/// serial sums: src/solve/distributed.rs).
#[test]
fn quasi_static_relaxation_on_two_and_four_ranks_is_bit_identical_to_serial() {
    let dir = out_dir();
    let tolerance = 1e-4;
    let common = [
        "--side",
        "8",
        "--static",
        "0.01",
        "--tolerance",
        &tolerance.to_string(),
    ];
    let serial = dir.join("static_serial.txt");
    let mut cmd = Command::new(BIN);
    cmd.arg("--serial")
        .args(common)
        .args(["--out", serial.to_str().unwrap()]);
    let log = run(cmd);
    let reference = state(&serial);
    assert_eq!(reference.len(), 81);
    let [(steps, residual)] = static_summaries(&log)[..] else {
        panic!("no summary line: {log}");
    };
    assert!(steps > 0 && residual < tolerance, "{log}");
    // the plate has deflected (up to ~1.5 cm; a test that cannot fail would compare zeros)
    let deflected = reference
        .iter()
        .filter(|l| {
            let w = l.split(' ').nth(2).unwrap();
            f64::from_bits(u64::from_str_radix(w, 16).unwrap()).abs() > 1e-3
        })
        .count();
    assert!(
        deflected > reference.len() / 2,
        "{deflected} particles deflected"
    );
    for np in [2, 4] {
        let path = dir.join(format!("static_ranks{np}.txt"));
        let args = [&common[..], &["--out", path.to_str().unwrap()]].concat();
        let log = mpirun(np, &args);
        let got = state(&path);
        let differ = got.iter().zip(&reference).filter(|(a, b)| a != b).count();
        assert!(
            got.len() == reference.len() && differ == 0,
            "{np} ranks: {differ} particles differ\n{log}"
        );
        let ranks = static_summaries(&log);
        assert_eq!(ranks.len(), np, "{log}");
        for (s, r) in ranks {
            assert_eq!(s, steps, "{np} ranks: steps\n{log}");
            assert!(r < tolerance, "{np} ranks: residual {r}\n{log}");
        }
    }
}

/// The implicit static solvers need the tangent of the whole model on one process: the
/// distributed solve refuses them with `NotDistributed` on every rank.
#[test]
fn newton_is_refused_distributed() {
    let out = output(mpirun_command(
        2,
        &["--side", "6", "--static", "0.01", "--newton"],
    ));
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(!out.status.success(), "Newton ran distributed");
    assert!(
        stderr.contains("not supported in a distributed run: the `newton` static solver"),
        "{stderr}"
    );
}
