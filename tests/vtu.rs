//! The VTU/PVD writers: bit-identical round trips through the test reader, input
//! checks, and the reader's own validation of malformed files.

#[path = "../cli/src/vtu_reader.rs"]
mod vtu_reader;

use std::fs;
use std::io;
use std::path::PathBuf;

use shellsph::ShellError;
use shellsph::output::{PointField, PvdWriter, write_vtu, write_vtu_file};
use std::sync::atomic::{AtomicUsize, Ordering};
use vtu_reader::*;

/// A unique temporary path, removed (file or directory) on drop.
struct TempPath(PathBuf);

impl TempPath {
    fn new(tag: &str) -> Self {
        static COUNTER: AtomicUsize = AtomicUsize::new(0);
        let k = COUNTER.fetch_add(1, Ordering::Relaxed);
        Self(std::env::temp_dir().join(format!("shellsph_vtu_{}_{k}_{tag}", std::process::id())))
    }
}

impl Drop for TempPath {
    fn drop(&mut self) {
        let _ = fs::remove_dir_all(&self.0);
        let _ = fs::remove_file(&self.0);
    }
}

/// Deterministic pseudo-random finite doubles over the full bit range.
fn random_finite(n: usize, seed: u64) -> Vec<f64> {
    let mut s = seed;
    let mut out = Vec::with_capacity(n);
    while out.len() < n {
        s = s
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        let v = f64::from_bits(s ^ (s >> 29));
        if v.is_finite() {
            out.push(v);
        }
    }
    out
}

fn special_values() -> Vec<f64> {
    vec![
        0.0,
        -0.0,
        1.0,
        -1.0,
        0.1,
        1.0 / 3.0,
        std::f64::consts::PI,
        f64::MIN_POSITIVE,
        -f64::MIN_POSITIVE,
        5e-324,
        -5e-324,
        f64::MAX,
        f64::MIN,
        1e-300,
        1.234_567_890_123_456_7e200,
        9_999_999_999_999_998.0,
        1e16,
        1e-5,
        9.999_999_999_999_999e-6,
        123_456_789.123_456_78,
        f64::EPSILON,
    ]
}

fn bits(v: &[f64]) -> Vec<u64> {
    v.iter().map(|x| x.to_bits()).collect()
}

fn write_to_vec(points: &[[f64; 3]], fields: &[PointField<'_>]) -> Vec<u8> {
    let mut v = Vec::new();
    write_vtu(&mut v, points, fields).unwrap();
    v
}

fn sample() -> (Vec<[f64; 3]>, Vec<f64>, Vec<[f64; 3]>) {
    let points = vec![
        [0.0, 1.0, -0.0],
        [1e-300, -2.5, 3.0],
        [f64::MAX, 5e-324, 0.1],
    ];
    let s = vec![1.0, -0.0, 1e300];
    let v = vec![[1.5, 2.0, 3.0], [-1.0, -2.0, -3.0], [0.5, 0.25, 0.125]];
    (points, s, v)
}

#[test]
fn round_trip_is_bit_identical() {
    let mut vals = special_values();
    vals.extend(random_finite(3000, 7));
    while !vals.len().is_multiple_of(9) {
        vals.push(-0.0);
    }
    let n = vals.len() / 3;
    let points: Vec<[f64; 3]> = vals.chunks_exact(3).map(|c| [c[0], c[1], c[2]]).collect();
    let scal: Vec<f64> = vals.iter().rev().take(n).copied().collect();
    let vecs: Vec<[f64; 3]> = points.iter().map(|p| [p[2], p[0], p[1]]).collect();
    let tens: Vec<[[f64; 3]; 3]> = (0..n)
        .map(|i| {
            let a = &vals[(i * 9) % (vals.len() - 9)..];
            [[a[0], a[1], a[2]], [a[3], a[4], a[5]], [a[6], a[7], a[8]]]
        })
        .collect();
    let sym: Vec<[f64; 6]> = (0..n).map(|i| [vals[i]; 6]).collect();
    let fields = [
        PointField::scalars("s", &scal),
        PointField::vectors("σ <&> \"q\" 'x'", &vecs),
        PointField::tensors("T", &tens),
        PointField::tuples("sym", &sym),
    ];
    let bytes = write_to_vec(&points, &fields);
    let back = read_vtu(&bytes[..]).unwrap();
    assert_eq!(back.cell_count, n);
    assert_eq!(back.points.len(), n);
    assert_eq!(
        bits(back.points.as_flattened()),
        bits(points.as_flattened())
    );
    assert_eq!(back.fields.len(), fields.len());
    for (f, (name, comps, data)) in fields.iter().zip(&back.fields) {
        assert_eq!(f.name, name);
        assert_eq!(f.components, *comps);
        assert_eq!(bits(f.data), bits(data));
    }
    assert_eq!(back.field("T").unwrap().0, 9);
    assert!(back.field("missing").is_none());
    // Negative zero survives explicitly.
    assert_eq!(back.points[0][1].to_bits(), (-0.0f64).to_bits());
}

#[test]
fn file_round_trip_and_header() {
    let (points, s, v) = sample();
    let tmp = TempPath::new("one.vtu");
    write_vtu_file(
        &tmp.0,
        &points,
        &[PointField::scalars("s", &s), PointField::vectors("v", &v)],
    )
    .unwrap();
    let text = fs::read_to_string(&tmp.0).unwrap();
    assert!(text.starts_with("<?xml version=\"1.0\"?>\n<VTKFile type=\"UnstructuredGrid\" version=\"0.1\" byte_order=\"LittleEndian\">"));
    assert!(
        text.contains(
            "<DataArray type=\"UInt8\" Name=\"types\" format=\"ascii\">\n          1 1 1\n"
        )
    );
    assert!(text.contains("Name=\"offsets\" format=\"ascii\">\n          1 2 3\n"));
    let back = read_vtu_file(&tmp.0).unwrap();
    assert_eq!(
        bits(back.points.as_flattened()),
        bits(points.as_flattened())
    );
    assert_eq!(back.field("s").unwrap(), (1, &s[..]));
    assert_eq!(bits(back.field("v").unwrap().1), bits(v.as_flattened()));
}

#[test]
fn empty_and_large_snapshots() {
    let back = read_vtu(&write_to_vec(&[], &[PointField::scalars("e", &[])])[..]).unwrap();
    assert!(back.points.is_empty());
    assert_eq!(back.cell_count, 0);
    assert_eq!(back.fields, vec![("e".to_string(), 1, vec![])]);

    // Larger than several chunks: checks the streaming path.
    let n = 20_000;
    let points: Vec<[f64; 3]> = (0..n)
        .map(|i| [i as f64 * 0.1, -(i as f64), 1e-7])
        .collect();
    let s = random_finite(n, 3);
    let back = read_vtu(&write_to_vec(&points, &[PointField::scalars("s", &s)])[..]).unwrap();
    assert_eq!(
        bits(back.points.as_flattened()),
        bits(points.as_flattened())
    );
    assert_eq!(bits(&back.fields[0].2), bits(&s));
}

#[test]
fn non_finite_values_are_kept() {
    let points = [[f64::NAN, f64::INFINITY, f64::NEG_INFINITY]];
    let s = [f64::NAN];
    let bytes = write_to_vec(&points, &[PointField::scalars("s", &s)]);
    let text = String::from_utf8(bytes.clone()).unwrap();
    assert!(text.contains(" nan inf -inf\n"), "{text}");
    let back = read_vtu(&bytes[..]).unwrap();
    assert!(back.points[0][0].is_nan());
    assert_eq!(back.points[0][1..], [f64::INFINITY, f64::NEG_INFINITY]);
    assert!(back.fields[0].2[0].is_nan());
}

#[test]
fn inconsistent_fields_are_rejected_before_writing() {
    let (points, s, _) = sample();
    let short = &s[..2];
    let cases: Vec<Vec<PointField<'_>>> = vec![
        vec![PointField::scalars("s", short)],
        vec![PointField::new("s", 0, &[])],
        vec![PointField::scalars("", &s)],
        vec![PointField::scalars("a\nb", &s)],
        vec![PointField::scalars("s", &s), PointField::scalars("s", &s)],
    ];
    for fields in &cases {
        let mut v = Vec::new();
        let e = write_vtu(&mut v, &points, fields).unwrap_err();
        assert_eq!(e.kind(), io::ErrorKind::InvalidInput);
        assert!(v.is_empty());
        let tmp = TempPath::new("bad.vtu");
        let e = write_vtu_file(&tmp.0, &points, fields).unwrap_err();
        assert!(matches!(e, ShellError::Io { .. }), "{e:?}");
        assert!(!tmp.0.exists());
    }
}

#[test]
fn io_errors_name_the_path() {
    let tmp = TempPath::new("no_such_dir");
    let path = tmp.0.join("x.vtu");
    match write_vtu_file(&path, &[], &[]).unwrap_err() {
        ShellError::Io { path: p, .. } => assert_eq!(p, path.display().to_string()),
        e => panic!("unexpected {e:?}"),
    }
    assert!(matches!(read_vtu_file(&path), Err(ShellError::Io { .. })));
}

#[test]
fn pvd_lists_frames_in_order() {
    let tmp = TempPath::new("series");
    let dir = tmp.0.join("nested").join("out");
    let mut pvd = PvdWriter::new(&dir, "run").unwrap();
    assert!(dir.is_dir());
    let times = [0.0, 1e-3, 1e-3, 2.5e-3, 1.0 / 3.0];
    for (k, &t) in times.iter().enumerate() {
        let points = [[t, k as f64, 0.0]];
        let p = pvd
            .write_frame(t, &points, &[PointField::scalars("k", &[k as f64])])
            .unwrap();
        assert_eq!(p, dir.join(format!("run_{k:06}.vtu")));
    }
    // Rejected frames are not recorded.
    assert!(matches!(
        pvd.write_frame(0.0, &[], &[]),
        Err(ShellError::InvalidParameter { name: "time", .. })
    ));
    assert!(matches!(
        pvd.write_frame(f64::NAN, &[], &[]),
        Err(ShellError::InvalidParameter { name: "time", .. })
    ));
    assert!(
        pvd.write_frame(1.0, &[], &[PointField::scalars("x", &[1.0])])
            .is_err()
    );
    assert_eq!(pvd.frames().len(), times.len());

    let path = pvd.finish().unwrap();
    assert_eq!(path, dir.join("run.pvd"));
    let first = fs::read(&path).unwrap();
    assert_eq!(pvd.finish().unwrap(), path);
    assert_eq!(fs::read(&path).unwrap(), first);
    assert!(!dir.join("run.pvd.tmp").exists());

    let text = String::from_utf8(first).unwrap();
    assert!(text.contains("<VTKFile type=\"Collection\""));
    assert!(
        text.contains(
            "<DataSet timestep=\"0.001\" group=\"\" part=\"0\" file=\"run_000001.vtu\"/>"
        )
    );
    let entries = read_pvd_file(&path).unwrap();
    assert_eq!(entries.len(), times.len());
    for (k, ((t, f), &want)) in entries.iter().zip(&times).enumerate() {
        assert_eq!(t.to_bits(), want.to_bits());
        assert_eq!(f, &format!("run_{k:06}.vtu"));
        let data = read_vtu_file(dir.join(f)).unwrap();
        assert_eq!(data.points[0][0].to_bits(), want.to_bits());
        assert_eq!(data.fields[0].2, vec![k as f64]);
    }
    assert_eq!(pvd.frames(), &entries[..]);
}

#[test]
fn pvd_empty_and_bad_basenames() {
    let tmp = TempPath::new("empty");
    let pvd = PvdWriter::new(&tmp.0, "a&b").unwrap();
    let path = pvd.finish().unwrap();
    assert!(read_pvd_file(&path).unwrap().is_empty());
    for bad in ["", ".", "..", "a/b", "a\\b", "a\nb"] {
        assert!(
            matches!(PvdWriter::new(&tmp.0, bad), Err(ShellError::Io { .. })),
            "{bad:?}"
        );
    }
    let mut pvd = PvdWriter::new(&tmp.0, "a&b").unwrap();
    pvd.write_frame(2.0, &[], &[]).unwrap();
    let entries = read_pvd_file(pvd.finish().unwrap()).unwrap();
    assert_eq!(entries, vec![(2.0, "a&b_000000.vtu".to_string())]);
}

fn expect_parse_error(text: &str) -> (usize, String) {
    match read_vtu(text.as_bytes()) {
        Err(ShellError::Parse {
            path,
            line,
            message,
        }) => {
            assert_eq!(path, "<vtu>");
            (line, message)
        }
        other => panic!("expected a parse error, got {other:?}"),
    }
}

fn sample_text() -> String {
    let (points, s, v) = sample();
    String::from_utf8(write_to_vec(
        &points,
        &[PointField::scalars("s", &s), PointField::vectors("v", &v)],
    ))
    .unwrap()
}

#[test]
fn truncated_input_is_an_error() {
    let text = sample_text();
    let end = text.trim_end().len();
    for cut in 0..end {
        if !text.is_char_boundary(cut) {
            continue;
        }
        assert!(read_vtu(&text.as_bytes()[..cut]).is_err(), "cut at {cut}");
    }
    assert!(read_vtu(&text.as_bytes()[..end]).is_ok());
}

#[test]
fn wrong_counts_are_errors() {
    let text = sample_text();
    let cases = [
        ("NumberOfPoints=\"3\"", "NumberOfPoints=\"4\""),
        ("NumberOfPoints=\"3\"", "NumberOfPoints=\"2\""),
        ("NumberOfPoints=\"3\"", "NumberOfPoints=\"-3\""),
        (
            "NumberOfPoints=\"3\"",
            "NumberOfPoints=\"99999999999999999999999\"",
        ),
        ("NumberOfCells=\"3\"", "NumberOfCells=\"4\""),
        (
            "Name=\"v\" NumberOfComponents=\"3\"",
            "Name=\"v\" NumberOfComponents=\"2\"",
        ),
        (
            "Name=\"v\" NumberOfComponents=\"3\"",
            "Name=\"v\" NumberOfComponents=\"0\"",
        ),
        (
            "Name=\"Points\" NumberOfComponents=\"3\"",
            "Name=\"Points\" NumberOfComponents=\"1\"",
        ),
        ("Name=\"s\"", "Name=\"v\""),
        ("          1 2 3\n", "          1 1 3\n"),
        ("          1 2 3\n", "          1 2 4\n"),
        ("          1 2 3\n", "          1 2\n"),
        ("          0 1 2\n", "          0 1 3\n"),
        ("          0 1 2\n", "          0 -1 2\n"),
        ("          1 1 1\n", "          1 1 256\n"),
        ("format=\"ascii\"", "format=\"binary\""),
        ("type=\"UnstructuredGrid\"", "type=\"PolyData\""),
        ("<Cells>", "<Cellz>"),
    ];
    for (from, to) in cases {
        assert!(text.contains(from), "{from}");
        let bad = text.replacen(from, to, 1);
        let (line, message) = expect_parse_error(&bad);
        assert!(line > 0, "{to}: {message}");
    }
}

#[test]
fn garbage_numbers_are_errors_with_line() {
    let text = sample_text();
    // Line 7 holds the first value of the first point field.
    let lines: Vec<&str> = text.lines().collect();
    assert_eq!(lines[6].trim(), "1");
    for garbage in ["1.0x", "--1", "0x10", "1,5", "1e", "\u{3c0}"] {
        let mut l = lines.clone();
        let replaced = format!("          {garbage}");
        l[6] = &replaced;
        let (line, message) = expect_parse_error(&l.join("\n"));
        assert_eq!(line, 7, "{garbage}: {message}");
    }
    let (_, m) = expect_parse_error(&text.replacen("          1 2 3\n", "          1 2 x\n", 1));
    assert!(m.contains("offsets"), "{m}");
    for bad in [
        "",
        "   ",
        "not xml",
        "<VTKFile>",
        "<VTKFile type=\"UnstructuredGrid\"/>",
        "<a></b>",
        "<a/><b/>",
        "<a x=1/>",
        "<a x=\"1\" x=\"2\"/>",
        "<a x=\"&bogus;\"/>",
        "<!DOCTYPE a><a/>",
        "<!-- unterminated",
        "<?xml",
    ] {
        expect_parse_error(bad);
    }
    // Invalid UTF-8.
    let mut bytes = text.clone().into_bytes();
    bytes[100] = 0xff;
    assert!(matches!(
        read_vtu(&bytes[..]),
        Err(ShellError::Parse { .. })
    ));
    // Deep nesting does not overflow the stack.
    let deep = "<a>".repeat(200_000);
    expect_parse_error(&deep);
}

#[test]
fn random_mutations_never_panic() {
    let text = sample_text().into_bytes();
    let replacements = b"<>/\"'=& \n0-9.eE-x";
    let mut s = 12345u64;
    for _ in 0..3000 {
        let mut t = text.clone();
        for _ in 0..3 {
            s = s
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            let pos = (s >> 33) as usize % t.len();
            let c = replacements[(s >> 20) as usize % replacements.len()];
            match (s >> 10) % 3 {
                0 => t[pos] = c,
                1 => t.insert(pos, c),
                _ => {
                    t.remove(pos);
                }
            }
        }
        let _ = read_vtu(&t[..]);
    }
}

#[test]
fn reader_accepts_layout_variations() {
    let text = "<?xml version='1.0'?>\n<!-- a comment -->\n<VTKFile byte_order='LittleEndian' type='UnstructuredGrid'>\n<UnstructuredGrid><Piece NumberOfCells='1' NumberOfPoints='2'>\n<Points><DataArray format='ascii' NumberOfComponents='3' type='Float32'>0 0 0\n1 1 1</DataArray></Points>\n<Cells><DataArray Name='types' format='ascii' type='UInt8'>2</DataArray>\n<DataArray Name='offsets' format='ascii' type='Int32'>2</DataArray><DataArray Name='connectivity' format='ascii' type='Int32'>1 0</DataArray></Cells>\n<PointData><DataArray Name='a&amp;b&#x3c0;' format='ascii' type='Float64'>4\n5</DataArray></PointData><CellData/></Piece></UnstructuredGrid></VTKFile>\n";
    let d = read_vtu(text.as_bytes()).unwrap();
    assert_eq!(d.points, vec![[0.0; 3], [1.0; 3]]);
    assert_eq!(d.cell_count, 1);
    assert_eq!(
        d.fields,
        vec![("a&b\u{3c0}".to_string(), 1, vec![4.0, 5.0])]
    );
}

#[test]
fn malformed_pvd_is_an_error() {
    let ok = "<VTKFile type=\"Collection\"><Collection><DataSet timestep=\"1.5\" file=\"a.vtu\"/></Collection></VTKFile>";
    assert_eq!(
        read_pvd(ok.as_bytes()).unwrap(),
        vec![(1.5, "a.vtu".to_string())]
    );
    for bad in [
        ok.replace("1.5", "abc"),
        ok.replace("timestep=\"1.5\"", ""),
        ok.replace("file=\"a.vtu\"", ""),
        ok.replace("Collection\"", "UnstructuredGrid\""),
        ok[..ok.len() - 3].to_string(),
    ] {
        match read_pvd(bad.as_bytes()) {
            Err(ShellError::Parse { path, .. }) => assert_eq!(path, "<pvd>"),
            other => panic!("{bad}: {other:?}"),
        }
    }
}
