//! STL mid-surface meshes (feature `stl`), ASCII or binary, fed to [`from_triangles`].

use std::collections::HashMap;
use std::path::Path;

use super::ParticleCloud;
use super::mesh::from_triangles;
use crate::error::{Result, ShellError};

/// Vertices and triangles of a surface mesh.
type Mesh = (Vec<[f64; 3]>, Vec<[usize; 3]>);

/// Reads an STL mid-surface mesh (ASCII `solid … endsolid` or binary, told apart by
/// content) and builds the cloud with [`from_triangles`].
///
/// STL stores each triangle with its own three vertices; vertices with bitwise-identical
/// coordinates are merged into one particle, so a closed or connected surface stays
/// connected. The facet normals of the file are ignored: the orientation is that of the
/// vertex order (counter-clockwise about the outward normal, as STL prescribes). Binary
/// coordinates are `f32`, i.e. rounded to about 7 significant digits.
///
/// ```
/// # fn main() -> shellsph::Result<()> {
/// let dir = std::env::temp_dir().join(format!("shellsph_stl_doc_{}", std::process::id()));
/// std::fs::create_dir_all(&dir).unwrap();
/// let path = dir.join("square.stl");
/// std::fs::write(&path, "solid sq
///   facet normal 0 0 1
///     outer loop
///       vertex 0 0 0
///       vertex 1 0 0
///       vertex 1 1 0
///     endloop
///   endfacet
///   facet normal 0 0 1
///     outer loop
///       vertex 0 0 0
///       vertex 1 1 0
///       vertex 0 1 0
///     endloop
///   endfacet
/// endsolid sq
/// ").unwrap();
/// let cloud = shellsph::model::read_stl(&path)?;
/// assert_eq!(cloud.len(), 4);
/// assert!((cloud.total_area() - 1.0).abs() < 1e-15);
/// # std::fs::remove_dir_all(&dir).ok();
/// # Ok(())
/// # }
/// ```
///
/// # Errors
///
/// [`ShellError::Io`] if the file cannot be read; [`ShellError::Parse`] (with the line
/// for ASCII files) if it is not valid STL (truncated binary data, a facet without three
/// vertices, a non-numeric coordinate); and every [`ShellError::Geometry`] of
/// [`from_triangles`] for the resulting mesh.
pub fn read_stl(path: impl AsRef<Path>) -> Result<ParticleCloud> {
    let path = path.as_ref();
    let bytes = std::fs::read(path).map_err(|e| ShellError::Io {
        path: path.display().to_string(),
        message: e.to_string(),
    })?;
    let (v, t) = stl_triangles(&bytes, &path.display().to_string())?;
    from_triangles(&v, &t)
}

/// The merged vertices and the triangles of an STL file's content; `name` names the
/// source in errors.
pub(crate) fn stl_triangles(bytes: &[u8], name: &str) -> Result<Mesh> {
    let corners = if is_binary(bytes) {
        binary_corners(bytes, name)?
    } else {
        ascii_corners(bytes, name)?
    };
    let mut index: HashMap<[u64; 3], usize> = HashMap::new();
    let mut vertices = Vec::new();
    let mut triangles = Vec::with_capacity(corners.len() / 3);
    for tri in corners.chunks_exact(3) {
        let mut t = [0usize; 3];
        for (k, p) in tri.iter().enumerate() {
            let key = [p[0].to_bits(), p[1].to_bits(), p[2].to_bits()];
            t[k] = *index.entry(key).or_insert_with(|| {
                vertices.push(*p);
                vertices.len() - 1
            });
        }
        triangles.push(t);
    }
    Ok((vertices, triangles))
}

/// Binary STL: 80-byte header, `u32` count, 50 bytes per facet, and exactly that length.
/// (An ASCII file starts with `solid` too, so the length decides.)
fn is_binary(bytes: &[u8]) -> bool {
    if bytes.len() < 84 {
        return false;
    }
    let n = u32::from_le_bytes([bytes[80], bytes[81], bytes[82], bytes[83]]) as usize;
    n.checked_mul(50).and_then(|b| b.checked_add(84)) == Some(bytes.len())
        || !bytes.trim_ascii_start().starts_with(b"solid")
}

fn parse_err(name: &str, line: usize, message: impl Into<String>) -> ShellError {
    ShellError::Parse {
        path: name.to_string(),
        line,
        message: message.into(),
    }
}

fn binary_corners(bytes: &[u8], name: &str) -> Result<Vec<[f64; 3]>> {
    if bytes.len() < 84 {
        return Err(parse_err(
            name,
            0,
            "binary STL shorter than its 84-byte header",
        ));
    }
    let n = u32::from_le_bytes([bytes[80], bytes[81], bytes[82], bytes[83]]) as usize;
    let need = n.checked_mul(50).and_then(|b| b.checked_add(84));
    if need != Some(bytes.len()) {
        return Err(parse_err(
            name,
            0,
            format!(
                "binary STL announces {n} facets ({} bytes) but has {} bytes",
                need.map_or("too many".to_string(), |b| b.to_string()),
                bytes.len()
            ),
        ));
    }
    let f = |o: usize| {
        f64::from(f32::from_le_bytes([
            bytes[o],
            bytes[o + 1],
            bytes[o + 2],
            bytes[o + 3],
        ]))
    };
    let mut out = Vec::with_capacity(3 * n);
    for k in 0..n {
        let base = 84 + 50 * k + 12; // skip the facet normal
        for v in 0..3 {
            let o = base + 12 * v;
            out.push([f(o), f(o + 4), f(o + 8)]);
        }
    }
    Ok(out)
}

fn ascii_corners(bytes: &[u8], name: &str) -> Result<Vec<[f64; 3]>> {
    let text = std::str::from_utf8(bytes)
        .map_err(|_| parse_err(name, 0, "ASCII STL is not valid UTF-8"))?;
    let mut out = Vec::new();
    let mut in_loop: Option<(usize, usize)> = None; // (line of `outer loop`, vertices so far)
    for (k, line) in text.lines().enumerate() {
        let line_no = k + 1;
        let mut w = line.split_whitespace();
        match w.next() {
            Some("outer") => in_loop = Some((line_no, 0)),
            Some("vertex") => {
                let Some((_, count)) = in_loop.as_mut() else {
                    return Err(parse_err(name, line_no, "`vertex` outside `outer loop`"));
                };
                let mut p = [0.0; 3];
                for c in &mut p {
                    let s = w
                        .next()
                        .ok_or_else(|| parse_err(name, line_no, "a vertex needs 3 coordinates"))?;
                    *c = s
                        .parse()
                        .map_err(|_| parse_err(name, line_no, format!("`{s}` is not a number")))?;
                }
                if w.next().is_some() {
                    return Err(parse_err(
                        name,
                        line_no,
                        "a vertex has 3 coordinates, found more",
                    ));
                }
                *count += 1;
                out.push(p);
            }
            Some("endloop") => match in_loop.take() {
                Some((_, 3)) => {}
                Some((start, n)) => {
                    return Err(parse_err(
                        name,
                        start,
                        format!("a facet needs 3 vertices, this one has {n}"),
                    ));
                }
                None => return Err(parse_err(name, line_no, "`endloop` without `outer loop`")),
            },
            _ => {}
        }
    }
    if let Some((start, _)) = in_loop {
        return Err(parse_err(name, start, "unterminated `outer loop`"));
    }
    if out.is_empty() {
        return Err(parse_err(name, 0, "no facets"));
    }
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn binary(tris: &[[[f32; 3]; 3]]) -> Vec<u8> {
        let mut b = vec![0u8; 80];
        b.extend_from_slice(&(tris.len() as u32).to_le_bytes());
        for t in tris {
            b.extend_from_slice(&[0u8; 12]);
            for v in t {
                for c in v {
                    b.extend_from_slice(&c.to_le_bytes());
                }
            }
            b.extend_from_slice(&[0u8; 2]);
        }
        b
    }

    #[test]
    fn binary_and_ascii_give_the_same_mesh() {
        let sq = [
            [[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [1.0, 1.0, 0.0]],
            [[0.0, 0.0, 0.0], [1.0, 1.0, 0.0], [0.0, 1.0, 0.0]],
        ];
        let (vb, tb) = stl_triangles(&binary(&sq), "b").unwrap();
        let ascii = "solid s\nfacet normal 0 0 1\nouter loop\nvertex 0 0 0\nvertex 1 0 0\nvertex 1 1 0\nendloop\nendfacet\nfacet normal 0 0 1\nouter loop\nvertex 0 0 0\nvertex 1 1 0\nvertex 0 1 0\nendloop\nendfacet\nendsolid s\n";
        let (va, ta) = stl_triangles(ascii.as_bytes(), "a").unwrap();
        assert_eq!((vb.len(), tb.clone()), (4, vec![[0, 1, 2], [0, 2, 3]]));
        assert_eq!((va, ta), (vb, tb));
        // a binary file whose header starts with "solid" is still binary
        let mut b = binary(&sq);
        b[..5].copy_from_slice(b"solid");
        assert_eq!(stl_triangles(&b, "b").unwrap().1.len(), 2);
    }

    #[test]
    fn malformed_files_are_parse_errors_with_lines() {
        let bad = |s: &str| match stl_triangles(s.as_bytes(), "x.stl") {
            Err(ShellError::Parse { line, message, .. }) => (line, message),
            other => panic!("{other:?}"),
        };
        let (line, _) = bad("solid\nouter loop\nvertex 0 0 0\nvertex 1 0\nendloop\n");
        assert_eq!(line, 4);
        let (line, m) = bad("solid\nouter loop\nvertex 0 0 0\nvertex 1 0 0\nendloop\n");
        assert_eq!(line, 2, "{m}");
        let (_, m) = bad("solid\nouter loop\nvertex 0 0 x\n");
        assert!(m.contains("`x`"), "{m}");
        assert_eq!(bad("solid empty\nendsolid\n").1, "no facets");
        let mut b = binary(&[[[0.0; 3]; 3]]);
        b.pop();
        b[0] = b'x';
        assert!(matches!(
            stl_triangles(&b, "b"),
            Err(ShellError::Parse { .. })
        ));
    }
}
