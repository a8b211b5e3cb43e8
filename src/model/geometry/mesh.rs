//! Particles from a triangulated mid-surface: one particle per mesh vertex.
//!
//! [`from_triangles`] places a particle at every vertex, lumps one third of each adjacent
//! triangle's area onto it (so the particle areas sum to the *mesh* area exactly; for a
//! mesh approximating a curved surface the difference to the true surface area is the
//! mesh's own discretisation error, `O(h²)` for vertices on the surface), and gives it the
//! area-weighted average of the adjacent triangle normals, normalised. The triangles must
//! form a consistently oriented 2-manifold (possibly with boundary); every violation is
//! reported as [`ShellError::Geometry`] naming the offending vertex, triangle or edge.
//!
//! With the cargo feature `obj`, `read_obj` reads a Wavefront OBJ file.

use std::cmp::Ordering;
use std::collections::BTreeMap;

use nalgebra::Vector3;

use super::{ParticleCloud, ParticleSet};
use crate::error::{Result, ShellError};

/// Builds a particle cloud from a triangle mesh: `vertices` \[m\] and `triangles` (vertex
/// indices, counter-clockwise seen from the side the normal points to).
///
/// Particles are the vertices, in order. Areas \[m²\] are `1/3` of each adjacent triangle's
/// area; normals are the area-weighted mean of the adjacent triangle normals
/// (`(b − a) × (c − a)` direction), normalised. `spacing` \[m\] is the mean length of the
/// mesh edges.
///
/// Named sets:
/// * `boundary`: the vertices on boundary edges (edges used by exactly one triangle),
///   ascending, with tributary lengths equal to half the length of each adjacent boundary
///   edge (summing to the total boundary length). Empty for a closed mesh.
/// * `boundary_0`, `boundary_1`, …: the same split into connected boundary curves (e.g. the
///   two rims of a tube), numbered by their smallest vertex index.
///
/// # Errors
///
/// [`ShellError::Geometry`] when:
/// * there are no vertices or no triangles;
/// * a vertex has a non-finite coordinate;
/// * a triangle refers to a vertex index out of range;
/// * a triangle repeats a vertex;
/// * a triangle is degenerate (zero area: twice its area is at most `1e-12` times the
///   square of its longest edge);
/// * an edge is shared by more than two triangles (non-manifold edge);
/// * two triangles traverse a shared edge in the same direction (inconsistent orientation);
/// * a vertex is used by no triangle (isolated vertex);
/// * the area-weighted normal at a vertex vanishes (the triangles around it fold back
///   onto each other).
///
/// ```
/// use shellsph::model::from_triangles;
/// // a unit square made of two triangles
/// let v = [[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [1.0, 1.0, 0.0], [0.0, 1.0, 0.0]];
/// let c = from_triangles(&v, &[[0, 1, 2], [0, 2, 3]])?;
/// assert!((c.total_area() - 1.0).abs() < 1e-15);
/// assert_eq!(c.indices("boundary")?.len(), 4);
/// # Ok::<(), shellsph::ShellError>(())
/// ```
pub fn from_triangles(vertices: &[[f64; 3]], triangles: &[[usize; 3]]) -> Result<ParticleCloud> {
    let geo = |m: String| Err(ShellError::Geometry(m));
    if vertices.is_empty() {
        return geo("the mesh has no vertices".into());
    }
    if triangles.is_empty() {
        return geo("the mesh has no triangles".into());
    }
    let nv = vertices.len();
    for (i, v) in vertices.iter().enumerate() {
        if !v.iter().all(|x| x.is_finite()) {
            return geo(format!("vertex {i} has a non-finite coordinate {v:?}"));
        }
    }
    let p: Vec<Vector3<f64>> = vertices
        .iter()
        .map(|v| Vector3::new(v[0], v[1], v[2]))
        .collect();

    // triangle checks and (b − a) × (c − a) = 2 A n
    let mut cross = Vec::with_capacity(triangles.len());
    for (t, tri) in triangles.iter().enumerate() {
        if let Some(&k) = tri.iter().find(|&&k| k >= nv) {
            return geo(format!(
                "triangle {t} {tri:?} refers to vertex {k}, but there are only {nv} vertices"
            ));
        }
        let [a, b, c] = *tri;
        if a == b || b == c || a == c {
            return geo(format!("triangle {t} {tri:?} repeats a vertex"));
        }
        let cr = (p[b] - p[a]).cross(&(p[c] - p[a]));
        let longest2 = (p[b] - p[a])
            .norm_squared()
            .max((p[c] - p[b]).norm_squared())
            .max((p[a] - p[c]).norm_squared());
        if cr.norm().partial_cmp(&(1e-12 * longest2)) != Some(Ordering::Greater) {
            return geo(format!(
                "triangle {t} {tri:?} is degenerate (zero area: its vertices are collinear)"
            ));
        }
        cross.push(cr);
    }

    // edge uses: (min, max) -> [(triangle, traversed min -> max)]
    let mut edges: BTreeMap<(usize, usize), Vec<(usize, bool)>> = BTreeMap::new();
    for (t, tri) in triangles.iter().enumerate() {
        for e in 0..3 {
            let (a, b) = (tri[e], tri[(e + 1) % 3]);
            edges
                .entry((a.min(b), a.max(b)))
                .or_default()
                .push((t, a < b));
        }
    }
    for (&(a, b), uses) in &edges {
        if uses.len() > 2 {
            let tris: Vec<usize> = uses.iter().map(|u| u.0).collect();
            return geo(format!(
                "non-manifold edge ({a}, {b}): shared by {} triangles {tris:?} (at most 2 allowed)",
                uses.len()
            ));
        }
    }
    for (&(a, b), uses) in &edges {
        if uses.len() == 2 && uses[0].1 == uses[1].1 {
            return geo(format!(
                "inconsistent orientation: triangles {} and {} both traverse edge ({a}, {b}) \
                 in the same direction (flip one of them)",
                uses[0].0, uses[1].0
            ));
        }
    }

    let mut areas = vec![0.0; nv];
    let mut normal_sum = vec![Vector3::zeros(); nv];
    let mut weight = vec![0.0; nv];
    for (tri, cr) in triangles.iter().zip(&cross) {
        let a2 = cr.norm();
        for &k in tri {
            areas[k] += a2 / 6.0;
            normal_sum[k] += cr;
            weight[k] += a2;
        }
    }
    if let Some(i) = weight.iter().position(|&w| w == 0.0) {
        return geo(format!(
            "vertex {i} is not used by any triangle (isolated vertex)"
        ));
    }
    let mut normals = Vec::with_capacity(nv);
    for (i, (n, w)) in normal_sum.iter().zip(&weight).enumerate() {
        let len = n.norm();
        if len.partial_cmp(&(1e-12 * w)) != Some(Ordering::Greater) {
            return geo(format!(
                "vertex {i}: the area-weighted normal vanishes (the triangles around it fold \
                 back onto each other)"
            ));
        }
        normals.push(n / len);
    }

    let total_edge: f64 = edges.keys().map(|&(a, b)| (p[b] - p[a]).norm()).sum();
    let spacing = total_edge / edges.len() as f64;

    // boundary: edges used once
    let mut trib: BTreeMap<usize, f64> = BTreeMap::new();
    let mut parent: BTreeMap<usize, usize> = BTreeMap::new();
    fn find(parent: &mut BTreeMap<usize, usize>, mut k: usize) -> usize {
        while parent[&k] != k {
            let up = parent[&parent[&k]];
            parent.insert(k, up);
            k = up;
        }
        k
    }
    for (&(a, b), uses) in &edges {
        if uses.len() == 1 {
            let half = 0.5 * (p[b] - p[a]).norm();
            *trib.entry(a).or_insert(0.0) += half;
            *trib.entry(b).or_insert(0.0) += half;
            parent.entry(a).or_insert(a);
            parent.entry(b).or_insert(b);
            let (ra, rb) = (find(&mut parent, a), find(&mut parent, b));
            if ra != rb {
                parent.insert(ra.max(rb), ra.min(rb));
            }
        }
    }
    let mut loops: BTreeMap<usize, (Vec<usize>, Vec<f64>)> = BTreeMap::new();
    let verts: Vec<usize> = trib.keys().copied().collect();
    for &k in &verts {
        let root = find(&mut parent, k);
        let e = loops.entry(root).or_default();
        e.0.push(k);
        e.1.push(trib[&k]);
    }

    let mut c = ParticleCloud {
        positions: p,
        normals,
        areas,
        spacing,
        triangles: triangles.to_vec(),
        ..Default::default()
    };
    c.insert_set(
        "boundary",
        ParticleSet::edge(verts, trib.values().copied().collect()),
    );
    // roots are the smallest index of each component (union keeps the smaller root), so
    // BTreeMap order numbers the curves by their smallest vertex
    for (n, (_, (ids, lens))) in loops.into_iter().enumerate() {
        c.insert_set(format!("boundary_{n}"), ParticleSet::edge(ids, lens));
    }
    Ok(c)
}

/// Reads a Wavefront OBJ mid-surface mesh and builds the cloud with [`from_triangles`]
/// (feature `obj`).
///
/// Polygons are triangulated as fans (convex polygons only); point and line elements are
/// ignored; materials are not read. Objects and groups are merged into one surface:
/// vertices with bitwise-identical coordinates are merged into one particle (so groups
/// sharing `v` lines stay connected). Coordinates pass through `tobj`'s default `f32`
/// storage, i.e. they are rounded to about 7 significant digits.
///
/// # Errors
///
/// [`ShellError::Io`] if the file cannot be opened or read, [`ShellError::Parse`] (line 0:
/// `tobj` does not report line numbers) if it is not valid OBJ, and every
/// [`ShellError::Geometry`] of [`from_triangles`] for the resulting mesh.
#[cfg(feature = "obj")]
pub fn read_obj(path: impl AsRef<std::path::Path>) -> Result<ParticleCloud> {
    read_obj_capped(path, MAX_OBJ_BYTES)
}

/// Largest OBJ file [`read_obj`] reads \[bytes\]: 1 GiB (about 20 million triangles).
#[cfg(feature = "obj")]
pub const MAX_OBJ_BYTES: u64 = 1 << 30;

/// [`read_obj`] with a size cap: only a regular file (not a device, pipe or directory) of at
/// most `max_bytes` bytes is read; otherwise [`ShellError::Io`] before anything is read.
#[cfg(feature = "obj")]
pub fn read_obj_capped(path: impl AsRef<std::path::Path>, max_bytes: u64) -> Result<ParticleCloud> {
    use std::collections::HashMap;
    use std::io::Read;

    let path = path.as_ref();
    let shown = path.display().to_string();
    let io = |message: String| ShellError::Io {
        path: shown.clone(),
        message,
    };
    let file = std::fs::File::open(path).map_err(|e| io(e.to_string()))?;
    let meta = file.metadata().map_err(|e| io(e.to_string()))?;
    if !meta.is_file() {
        return Err(io("not a regular file".into()));
    }
    if meta.len() > max_bytes {
        return Err(io(format!(
            "{} bytes, above the limit of {max_bytes} bytes",
            meta.len()
        )));
    }
    // the cap also holds if the file grows while it is read
    let file = file.take(max_bytes);
    let mut reader = std::io::BufReader::new(file);
    let options = tobj::LoadOptions {
        triangulate: true,
        ignore_points: true,
        ignore_lines: true,
        ..Default::default()
    };
    let (models, _materials) = tobj::load_obj_buf(&mut reader, &options, |_| {
        Ok((Vec::new(), Default::default()))
    })
    .map_err(|e| match e {
        tobj::LoadError::OpenFileFailed | tobj::LoadError::ReadError => ShellError::Io {
            path: shown.clone(),
            message: e.to_string(),
        },
        _ => ShellError::Parse {
            path: shown.clone(),
            line: 0,
            message: format!("invalid OBJ: {e}"),
        },
    })?;

    let mut vertices: Vec<[f64; 3]> = Vec::new();
    let mut lookup: HashMap<[u64; 3], usize> = HashMap::new();
    let mut triangles: Vec<[usize; 3]> = Vec::new();
    for model in &models {
        let m = &model.mesh;
        let mut local = Vec::with_capacity(m.positions.len() / 3);
        for xyz in m.positions.chunks_exact(3) {
            // `+ 0.0` maps −0.0 to +0.0 so both merge
            let v = [0, 1, 2].map(|k| f64::from(xyz[k]) + 0.0);
            let key = v.map(f64::to_bits);
            let id = *lookup.entry(key).or_insert_with(|| {
                vertices.push(v);
                vertices.len() - 1
            });
            local.push(id);
        }
        if m.indices.len() % 3 != 0 {
            return Err(ShellError::Parse {
                path: shown,
                line: 0,
                message: format!("object `{}` has a face that is not a triangle", model.name),
            });
        }
        for f in m.indices.chunks_exact(3) {
            let mut tri = [0usize; 3];
            for (slot, &k) in tri.iter_mut().zip(f) {
                *slot = *local.get(k as usize).ok_or_else(|| ShellError::Parse {
                    path: shown.clone(),
                    line: 0,
                    message: format!("object `{}`: face vertex index out of range", model.name),
                })?;
            }
            triangles.push(tri);
        }
    }
    from_triangles(&vertices, &triangles)
}

#[cfg(test)]
mod tests {
    use super::super::annulus::tests::check_cloud;
    use super::*;

    fn is_geo(r: Result<ParticleCloud>, needle: &str) -> bool {
        match r {
            Err(ShellError::Geometry(m)) => m.contains(needle),
            _ => false,
        }
    }

    /// A triangulated `nx × ny` grid on `[0, lx] × [0, ly]`, mapped through `f`.
    fn grid(
        nx: usize,
        ny: usize,
        f: impl Fn(f64, f64) -> [f64; 3],
    ) -> (Vec<[f64; 3]>, Vec<[usize; 3]>) {
        let mut v = Vec::new();
        for j in 0..=ny {
            for i in 0..=nx {
                v.push(f(i as f64 / nx as f64, j as f64 / ny as f64));
            }
        }
        let id = |i: usize, j: usize| j * (nx + 1) + i;
        let mut t = Vec::new();
        for j in 0..ny {
            for i in 0..nx {
                t.push([id(i, j), id(i + 1, j), id(i + 1, j + 1)]);
                t.push([id(i, j), id(i + 1, j + 1), id(i, j + 1)]);
            }
        }
        (v, t)
    }

    #[test]
    fn flat_plate_mesh() {
        let (v, t) = grid(6, 4, |u, w| [2.0 * u, w, 0.0]);
        let c = from_triangles(&v, &t).unwrap();
        check_cloud(&c);
        assert_eq!(c.len(), 35);
        assert!((c.total_area() - 2.0).abs() < 1e-14);
        assert!(c.normals.iter().all(|n| (n - Vector3::z()).norm() < 1e-15));
        let b = c.set("boundary").unwrap();
        assert_eq!(b.len(), 2 * 7 + 2 * 3);
        let l: f64 = b.tributary_lengths.as_ref().unwrap().iter().sum();
        assert!((l - 6.0).abs() < 1e-14);
        assert_eq!(c.set("boundary_0").unwrap().len(), b.len());
        assert!(c.set("boundary_1").is_err());
        // mean edge length: 6·5 + 7·4 axis edges plus 24 diagonals
        let (dx, dy) = (2.0 / 6.0, 0.25);
        let mean = (30.0 * dx + 28.0 * dy + 24.0 * f64::hypot(dx, dy)) / 82.0;
        assert!((c.spacing - mean).abs() < 1e-14);
    }

    #[test]
    fn tube_mesh_has_two_boundary_curves_and_radial_normals() {
        // closed tube of radius 1, length 2, around x; discretisation error in area
        let n = 64;
        let (mut v, mut t) = grid(8, n, |u, w| {
            let th = std::f64::consts::TAU * w;
            [2.0 * u, th.sin(), th.cos()]
        });
        // close the seam: map the last ring of vertices onto the first
        let nx = 8;
        let seam = |k: usize| {
            if k >= n * (nx + 1) {
                k - n * (nx + 1)
            } else {
                k
            }
        };
        for tri in &mut t {
            *tri = tri.map(seam);
        }
        v.truncate(n * (nx + 1));
        let c = from_triangles(&v, &t).unwrap();
        check_cloud(&c);
        let exact = std::f64::consts::TAU * 2.0;
        // planar rectangles of width 2 sin(π/n) and length 2
        let polygon = 4.0 * n as f64 * (std::f64::consts::PI / n as f64).sin();
        assert!((c.total_area() - polygon).abs() < 1e-12);
        assert!((c.total_area() - exact).abs() / exact < 2e-3); // O(h²) discretisation
        assert_eq!(c.set("boundary").unwrap().len(), 2 * n);
        assert_eq!(c.set("boundary_0").unwrap().len(), n);
        assert_eq!(c.set("boundary_1").unwrap().len(), n);
        for (p, nn) in c.positions.iter().zip(&c.normals) {
            let radial = Vector3::new(0.0, p.y, p.z).normalize();
            // orientation follows the triangle winding: outward here
            assert!((nn.dot(&radial) - 1.0).abs() < 2e-3);
        }
    }

    #[test]
    fn closed_octahedron_has_empty_boundary() {
        let v = [
            [1.0, 0.0, 0.0],
            [-1.0, 0.0, 0.0],
            [0.0, 1.0, 0.0],
            [0.0, -1.0, 0.0],
            [0.0, 0.0, 1.0],
            [0.0, 0.0, -1.0],
        ];
        let t = [
            [0, 2, 4],
            [2, 1, 4],
            [1, 3, 4],
            [3, 0, 4],
            [2, 0, 5],
            [1, 2, 5],
            [3, 1, 5],
            [0, 3, 5],
        ];
        let c = from_triangles(&v, &t).unwrap();
        check_cloud(&c);
        assert!((c.total_area() - 8.0 * 3f64.sqrt() / 2.0).abs() < 1e-14);
        assert!(c.set("boundary").unwrap().is_empty());
        for (p, n) in c.positions.iter().zip(&c.normals) {
            assert!((n - p).norm() < 1e-14); // outward
        }
    }

    #[test]
    fn every_mesh_error_is_reported() {
        let sq = [
            [0.0, 0.0, 0.0],
            [1.0, 0.0, 0.0],
            [1.0, 1.0, 0.0],
            [0.0, 1.0, 0.0],
        ];
        assert!(is_geo(from_triangles(&[], &[[0, 1, 2]]), "no vertices"));
        assert!(is_geo(from_triangles(&sq, &[]), "no triangles"));
        let mut bad = sq;
        bad[2][1] = f64::NAN;
        assert!(is_geo(from_triangles(&bad, &[[0, 1, 2]]), "non-finite"));
        assert!(is_geo(
            from_triangles(&sq, &[[0, 1, 2], [0, 2, 4]]),
            "only 4 vertices"
        ));
        assert!(is_geo(
            from_triangles(&sq, &[[0, 1, 2], [0, 2, 2]]),
            "repeats a vertex"
        ));
        let line = [[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [2.0, 0.0, 0.0]];
        assert!(is_geo(from_triangles(&line, &[[0, 1, 2]]), "degenerate"));
        let fin = [
            [0.0, 0.0, 0.0],
            [1.0, 0.0, 0.0],
            [0.0, 1.0, 0.0],
            [0.0, -1.0, 0.0],
            [0.0, 0.0, 1.0],
        ];
        assert!(is_geo(
            from_triangles(&fin, &[[0, 1, 2], [1, 0, 3], [0, 1, 4]]),
            "non-manifold edge (0, 1)"
        ));
        assert!(is_geo(
            from_triangles(&sq, &[[0, 1, 2], [0, 3, 2]]),
            "inconsistent orientation"
        ));
        let mut extra = sq.to_vec();
        extra.push([5.0, 5.0, 5.0]);
        assert!(is_geo(
            from_triangles(&extra, &[[0, 1, 2], [0, 2, 3]]),
            "vertex 4 is not used"
        ));
        // two copies of one triangle with opposite winding: manifold and consistently
        // oriented, but the normals cancel
        let tri = &sq[..3];
        assert!(is_geo(
            from_triangles(tri, &[[0, 1, 2], [0, 2, 1]]),
            "normal vanishes"
        ));
    }

    #[cfg(feature = "obj")]
    #[test]
    fn reads_an_obj_file() {
        let dir = std::env::temp_dir().join(format!(
            "shellsph-obj-test-{}-{:?}",
            std::process::id(),
            std::thread::current().id()
        ));
        std::fs::create_dir_all(&dir).unwrap();
        // a unit square as one quad in object `a` and a triangle sharing an edge in `b`
        let good = dir.join("plate.obj");
        std::fs::write(
            &good,
            "# test\nv 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nv 2 0 0\n\
             o a\nf 1 2 3 4\no b\nf 2 5 3\n",
        )
        .unwrap();
        let c = read_obj(&good).unwrap();
        check_cloud(&c);
        assert_eq!(c.len(), 5);
        assert!((c.total_area() - 1.5).abs() < 1e-7);
        assert!(c.normals.iter().all(|n| (n - Vector3::z()).norm() < 1e-7));
        assert_eq!(c.set("boundary").unwrap().len(), 5);

        let missing = dir.join("missing.obj");
        assert!(matches!(read_obj(&missing), Err(ShellError::Io { .. })));
        let garbage = dir.join("garbage.obj");
        std::fs::write(&garbage, "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 9\n").unwrap();
        assert!(matches!(read_obj(&garbage), Err(ShellError::Parse { .. })));
        let empty = dir.join("empty.obj");
        std::fs::write(&empty, "# nothing\n").unwrap();
        assert!(matches!(read_obj(&empty), Err(ShellError::Geometry(_))));
        std::fs::remove_dir_all(&dir).unwrap();
    }
}
