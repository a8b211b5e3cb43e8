//! The VTU writer checked by an independent reader (the `vtkio` crate): ASCII and base64
//! binary files with vertex or triangle cells read back bit for bit, non-finite values
//! included, and a whole simulation frame from the series writer.

use std::path::PathBuf;

use shellsph::output::{
    PointField, SeriesWriter, ShellFields, VtuFormat, VtuOptions, write_vtu_file_with,
};
use shellsph::prelude::*;
use vtkio::model::{Attribute, DataSet, Piece, VertexNumbers};

/// A unique temporary directory, removed on drop.
struct TempDir(PathBuf);

impl TempDir {
    fn new(tag: &str) -> Self {
        let p = std::env::temp_dir().join(format!("shellsph_vtkio_{}_{tag}", std::process::id()));
        std::fs::create_dir_all(&p).unwrap();
        Self(p)
    }
}

impl Drop for TempDir {
    fn drop(&mut self) {
        let _ = std::fs::remove_dir_all(&self.0);
    }
}

/// What vtkio reads from a `.vtu`: points, point arrays `(name, components, values)`,
/// connectivity, offsets and cell types.
struct Read {
    points: Vec<f64>,
    fields: Vec<(String, usize, Vec<f64>)>,
    connectivity: Vec<u64>,
    offsets: Vec<u64>,
    types: Vec<u8>,
}

fn read(path: &std::path::Path) -> Read {
    let vtk = vtkio::Vtk::import(path).unwrap_or_else(|e| panic!("{}: {e:?}", path.display()));
    let DataSet::UnstructuredGrid { pieces, .. } = vtk.data else {
        panic!("not an unstructured grid");
    };
    assert_eq!(pieces.len(), 1);
    let piece = match &pieces[0] {
        Piece::Inline(p) => p.as_ref().clone(),
        other => other.load_piece_data(None).unwrap(),
    };
    let fields = piece
        .data
        .point
        .iter()
        .map(|a| match a {
            Attribute::DataArray(d) => (
                d.name.clone(),
                d.num_comp(),
                d.data.clone().into_vec::<f64>().expect("Float64 data"),
            ),
            Attribute::Field { name, .. } => panic!("unexpected field data {name}"),
        })
        .collect();
    let (connectivity, offsets) = match piece.cells.cell_verts {
        VertexNumbers::XML {
            connectivity,
            offsets,
        } => (connectivity, offsets),
        VertexNumbers::Legacy { .. } => panic!("legacy cells in an XML file"),
    };
    Read {
        points: piece.points.into_vec::<f64>().expect("Float64 points"),
        fields,
        connectivity,
        offsets,
        types: piece.cells.types.iter().map(|t| *t as u8).collect(),
    }
}

fn bits(v: &[f64]) -> Vec<u64> {
    v.iter().map(|x| x.to_bits()).collect()
}

/// Values that stress a writer: signed zeros, subnormals, extremes, non-finite values.
fn awkward() -> Vec<f64> {
    let mut v = vec![
        0.0,
        -0.0,
        1.0 / 3.0,
        -std::f64::consts::PI,
        f64::MIN_POSITIVE,
        5e-324,
        f64::MAX,
        f64::MIN,
        1e-300,
        9_999_999_999_999_998.0,
        f64::EPSILON,
        f64::NAN,
        f64::INFINITY,
        f64::NEG_INFINITY,
    ];
    let mut s: u64 = 12345;
    while v.len() < 4 * 3 * 50 {
        s = s
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        let x = f64::from_bits(s ^ (s >> 29));
        if x.is_finite() {
            v.push(x);
        }
    }
    v
}

#[test]
fn ascii_and_binary_read_back_bit_for_bit_with_an_independent_reader() {
    let dir = TempDir::new("formats");
    let vals = awkward();
    let n = vals.len() / 12;
    let points: Vec<[f64; 3]> = (0..n)
        .map(|i| [vals[3 * i], vals[3 * i + 1], 1.0])
        .collect();
    let scal: Vec<f64> = vals[..n].to_vec();
    let vecs: Vec<[f64; 3]> = vals
        .chunks_exact(3)
        .take(n)
        .map(|c| [c[0], c[1], c[2]])
        .collect();
    let pairs: Vec<[f64; 2]> = vals
        .chunks_exact(2)
        .skip(7)
        .take(n)
        .map(|c| [c[0], c[1]])
        .collect();
    let fields = [
        PointField::scalars("s <&>", &scal),
        PointField::vectors("v", &vecs),
        PointField::tuples("q", &pairs),
    ];
    let tris: Vec<[usize; 3]> = (0..n - 2).map(|i| [i, i + 1, i + 2]).collect();
    for format in [VtuFormat::Ascii, VtuFormat::Base64] {
        for triangles in [&[][..], &tris[..]] {
            let path = dir.0.join(format!("{format:?}_{}.vtu", triangles.len()));
            let opts = VtuOptions::new().format(format).triangles(triangles);
            write_vtu_file_with(&path, &points, &fields, &opts).unwrap();
            let back = read(&path);
            assert_eq!(
                bits(&back.points),
                bits(points.as_flattened()),
                "{format:?}"
            );
            assert_eq!(back.fields.len(), 3);
            for (f, (name, comps, data)) in fields.iter().zip(&back.fields) {
                assert_eq!((f.name, f.components), (name.as_str(), *comps));
                assert_eq!(bits(data), bits(f.data), "{format:?} {name}");
            }
            if triangles.is_empty() {
                assert_eq!(back.types, vec![1; n]); // VTK_VERTEX
                assert_eq!(back.connectivity, (0..n as u64).collect::<Vec<_>>());
                assert_eq!(back.offsets, (1..=n as u64).collect::<Vec<_>>());
            } else {
                assert_eq!(back.types, vec![5; triangles.len()]); // VTK_TRIANGLE
                let conn: Vec<u64> = triangles.as_flattened().iter().map(|&k| k as u64).collect();
                assert_eq!(back.connectivity, conn);
                let offs: Vec<u64> = (1..=triangles.len() as u64).map(|k| 3 * k).collect();
                assert_eq!(back.offsets, offs);
            }
        }
    }
    // binary is the smaller file
    let size = |name: &str| std::fs::metadata(dir.0.join(name)).unwrap().len();
    assert!(size("Base64_0.vtu") < size("Ascii_0.vtu"));
}

#[test]
fn a_triangle_beyond_the_points_is_rejected_before_writing() {
    let dir = TempDir::new("badtri");
    let path = dir.0.join("x.vtu");
    let opts = VtuOptions::new().triangles(&[[0, 1, 3]]);
    let e = write_vtu_file_with(&path, &[[0.0; 3]; 3], &[], &opts).unwrap_err();
    assert!(matches!(e, ShellError::Io { .. }), "{e:?}");
    assert!(!path.exists());
}

#[test]
fn a_series_frame_holds_every_shell_field_on_the_plate_surface() {
    let dir = TempDir::new("series");
    let plate = shellsph::model::rectangle(1.0, 0.5, 6, 3).unwrap();
    let edge = plate.indices("edge_x0").unwrap().to_vec();
    let mut sim = SimulationBuilder::new()
        .particles(plate)
        .thickness(0.02)
        .material(SaintVenantKirchhoff::new(1.0e7, 0.3, 1000.0).unwrap())
        .constraint(Constraint::clamped(edge))
        .load(Load::Gravity {
            acceleration: Vector3::new(0.0, 0.0, -9.81),
            time_function: TimeFunction::Constant,
        })
        .build()
        .unwrap();
    assert_eq!(sim.triangles().len(), 2 * 6 * 3);
    let mut out = SeriesWriter::new(&dir.0, "plate")
        .unwrap()
        .format(VtuFormat::Base64);
    out.write(&sim).unwrap();
    sim.run_steps(50).unwrap();
    let path = out.write(&sim).unwrap();
    assert_eq!(out.frames().len(), 2);
    assert!(out.pvd_path().is_file());
    let back = read(&path);
    let fields = ShellFields::of(&sim);
    let want = fields.point_fields();
    assert_eq!(back.fields.len(), want.len());
    for (w, (name, comps, data)) in want.iter().zip(&back.fields) {
        assert_eq!((w.name, w.components), (name.as_str(), *comps));
        assert_eq!(bits(data), bits(w.data), "{name}");
    }
    let x: Vec<f64> = sim
        .positions()
        .iter()
        .flat_map(|p| [p.x, p.y, p.z])
        .collect();
    assert_eq!(bits(&back.points), bits(&x));
    assert_eq!(back.types, vec![5; sim.triangles().len()]);
    let u = fields
        .displacement
        .iter()
        .map(|u| u[2])
        .fold(0.0f64, f64::min);
    assert!(u < 0.0, "the plate sags: {u}");
}
