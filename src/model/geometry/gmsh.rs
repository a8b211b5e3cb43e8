//! Gmsh meshes (feature `gmsh`): the MSH 4.1 ASCII format, surface elements fed to
//! [`from_triangles`].

use std::collections::HashMap;
use std::path::Path;

use super::ParticleCloud;
use super::mesh::from_triangles;
use crate::error::{Result, ShellError};

/// Vertices and triangles of a surface mesh.
type Mesh = (Vec<[f64; 3]>, Vec<[usize; 3]>);

/// Reads a Gmsh MSH 4.1 ASCII mesh and builds the cloud from its surface elements with
/// [`from_triangles`]: 3-node triangles (element type 2) as they are, 4-node
/// quadrangles (type 3) split along their first diagonal. Nodes used by no surface
/// element (curve or volume meshes, geometry points) are dropped; elements of other
/// dimensions are ignored. Node coordinates keep full `f64` precision.
///
/// ```
/// # fn main() -> shellsph::Result<()> {
/// let dir = std::env::temp_dir().join(format!("shellsph_msh_doc_{}", std::process::id()));
/// std::fs::create_dir_all(&dir).unwrap();
/// let path = dir.join("square.msh");
/// std::fs::write(&path, "$MeshFormat
/// 4.1 0 8
/// $EndMeshFormat
/// $Nodes
/// 1 4 1 4
/// 2 1 0 4
/// 1
/// 2
/// 3
/// 4
/// 0 0 0
/// 1 0 0
/// 1 1 0
/// 0 1 0
/// $EndNodes
/// $Elements
/// 1 1 1 1
/// 2 1 3 1
/// 1 1 2 3 4
/// $EndElements
/// ").unwrap();
/// let cloud = shellsph::model::read_msh(&path)?;
/// assert_eq!(cloud.len(), 4);
/// assert_eq!(cloud.triangles.len(), 2);
/// # std::fs::remove_dir_all(&dir).ok();
/// # Ok(())
/// # }
/// ```
///
/// # Errors
///
/// [`ShellError::Io`] if the file cannot be read; [`ShellError::Parse`] with the line for
/// anything that is not MSH 4.1 ASCII (a binary or version 2 file, missing sections,
/// wrong counts, an element naming a node that does not exist); and every
/// [`ShellError::Geometry`] of [`from_triangles`] for the resulting mesh (e.g. a file
/// without surface elements).
pub fn read_msh(path: impl AsRef<Path>) -> Result<ParticleCloud> {
    let path = path.as_ref();
    let text = std::fs::read_to_string(path).map_err(|e| ShellError::Io {
        path: path.display().to_string(),
        message: e.to_string(),
    })?;
    let (v, t) = msh_triangles(&text, &path.display().to_string())?;
    from_triangles(&v, &t)
}

/// A line-numbered token stream over the file.
struct Tokens<'s> {
    name: &'s str,
    lines: std::iter::Peekable<std::iter::Enumerate<std::str::Lines<'s>>>,
    current: std::vec::IntoIter<&'s str>,
    line: usize,
}

impl<'s> Tokens<'s> {
    fn new(text: &'s str, name: &'s str) -> Self {
        Self {
            name,
            lines: text.lines().enumerate().peekable(),
            current: Vec::new().into_iter(),
            line: 0,
        }
    }

    fn err(&self, message: impl Into<String>) -> ShellError {
        ShellError::Parse {
            path: self.name.to_string(),
            line: self.line,
            message: message.into(),
        }
    }

    fn next(&mut self) -> Result<&'s str> {
        loop {
            if let Some(t) = self.current.next() {
                return Ok(t);
            }
            let Some((k, l)) = self.lines.next() else {
                return Err(self.err("unexpected end of file"));
            };
            self.line = k + 1;
            self.current = l.split_whitespace().collect::<Vec<_>>().into_iter();
        }
    }

    fn num<T: std::str::FromStr>(&mut self, what: &str) -> Result<T> {
        let t = self.next()?;
        t.parse()
            .map_err(|_| self.err(format!("expected {what}, found `{t}`")))
    }

    /// Skips to the line after `$End<section>`.
    fn skip_section(&mut self, section: &str) -> Result<()> {
        let end = format!("$End{section}");
        loop {
            if self.next()? == end {
                self.current = Vec::new().into_iter();
                return Ok(());
            }
        }
    }
}

/// The vertices (surface nodes, in node-tag order) and triangles of an MSH 4.1 ASCII file.
pub(crate) fn msh_triangles(text: &str, name: &str) -> Result<Mesh> {
    let mut tk = Tokens::new(text, name);
    let mut nodes: HashMap<u64, [f64; 3]> = HashMap::new();
    let mut elems: Vec<[u64; 3]> = Vec::new();
    let (mut format, mut have_nodes, mut have_elements) = (false, false, false);
    loop {
        let head = match tk.next() {
            Ok(h) => h,
            Err(_) if format => break,
            Err(e) => return Err(e),
        };
        match head {
            "$MeshFormat" => {
                let version: String = tk.num("the format version")?;
                if version != "4.1" {
                    return Err(tk.err(format!("MSH version {version}; only 4.1 is read")));
                }
                let file_type: u32 = tk.num("the file type")?;
                if file_type != 0 {
                    return Err(tk.err("binary MSH; only ASCII (file type 0) is read"));
                }
                let _size: u32 = tk.num("the data size")?;
                tk.skip_section("MeshFormat")?;
                format = true;
            }
            "$Nodes" if format => {
                let blocks: usize = tk.num("the number of node blocks")?;
                let _total: usize = tk.num("the number of nodes")?;
                let _min: u64 = tk.num("the smallest node tag")?;
                let _max: u64 = tk.num("the largest node tag")?;
                for _ in 0..blocks {
                    let _dim: u32 = tk.num("an entity dimension")?;
                    let _tag: i64 = tk.num("an entity tag")?;
                    let parametric: u32 = tk.num("the parametric flag")?;
                    let n: usize = tk.num("the number of nodes in the block")?;
                    let mut tags = Vec::with_capacity(n);
                    for _ in 0..n {
                        tags.push(tk.num::<u64>("a node tag")?);
                    }
                    for &t in &tags {
                        let p = [tk.num("x")?, tk.num("y")?, tk.num("z")?];
                        if parametric == 1 {
                            return Err(tk.err("parametric node coordinates are not read"));
                        }
                        if nodes.insert(t, p).is_some() {
                            return Err(tk.err(format!("node tag {t} appears twice")));
                        }
                    }
                }
                if tk.next()? != "$EndNodes" {
                    return Err(tk.err("expected `$EndNodes` (wrong node count?)"));
                }
                have_nodes = true;
            }
            "$Elements" if format => {
                let blocks: usize = tk.num("the number of element blocks")?;
                let _total: usize = tk.num("the number of elements")?;
                let _min: u64 = tk.num("the smallest element tag")?;
                let _max: u64 = tk.num("the largest element tag")?;
                for _ in 0..blocks {
                    let dim: u32 = tk.num("an entity dimension")?;
                    let _tag: i64 = tk.num("an entity tag")?;
                    let kind: u32 = tk.num("an element type")?;
                    let n: usize = tk.num("the number of elements in the block")?;
                    let per = match kind {
                        15 => 1,
                        1 => 2,
                        2 => 3,
                        3 => 4,
                        4 => 4,
                        5 => 8,
                        6 => 6,
                        7 => 5,
                        _ => {
                            return Err(tk.err(format!(
                                "element type {kind} is not read (linear elements only)"
                            )));
                        }
                    };
                    for _ in 0..n {
                        let _etag: u64 = tk.num("an element tag")?;
                        let mut v = [0u64; 8];
                        for slot in v.iter_mut().take(per) {
                            *slot = tk.num("a node tag")?;
                        }
                        if dim == 2 && kind == 2 {
                            elems.push([v[0], v[1], v[2]]);
                        } else if dim == 2 && kind == 3 {
                            elems.push([v[0], v[1], v[2]]);
                            elems.push([v[0], v[2], v[3]]);
                        }
                    }
                }
                if tk.next()? != "$EndElements" {
                    return Err(tk.err("expected `$EndElements` (wrong element count?)"));
                }
                have_elements = true;
            }
            s if s.starts_with('$') && format => {
                let section = s.trim_start_matches('$').to_string();
                tk.skip_section(&section)?;
            }
            s => {
                return Err(tk.err(format!(
                    "expected a `$MeshFormat` section first, found `{s}`"
                )));
            }
        }
    }
    if !have_nodes || !have_elements {
        return Err(tk.err("an MSH file needs `$Nodes` and `$Elements`"));
    }
    // surface nodes, numbered in tag order
    let mut used: Vec<u64> = elems.iter().flatten().copied().collect();
    used.sort_unstable();
    used.dedup();
    let mut index = HashMap::with_capacity(used.len());
    let mut vertices = Vec::with_capacity(used.len());
    for &t in &used {
        let p = nodes
            .get(&t)
            .ok_or_else(|| tk.err(format!("an element names node {t}, which does not exist")))?;
        index.insert(t, vertices.len());
        vertices.push(*p);
    }
    let triangles = elems
        .iter()
        .map(|e| [index[&e[0]], index[&e[1]], index[&e[2]]])
        .collect();
    Ok((vertices, triangles))
}

#[cfg(test)]
mod tests {
    use super::*;

    const SQUARE: &str = "$MeshFormat\n4.1 0 8\n$EndMeshFormat\n$Entities\n1 0 0 0\n1 0 0 0\n$EndEntities\n$Nodes\n2 5 1 5\n0 1 0 1\n5\n9 9 9\n2 1 0 4\n1\n2\n3\n4\n0 0 0\n1 0 0\n1 1 0\n0 1 0\n$EndNodes\n$Elements\n2 3 1 3\n1 1 1 1\n7 1 2\n2 1 2 2\n1 1 2 3\n2 3 4 1\n$EndElements\n";

    #[test]
    fn surface_triangles_of_a_msh_file() {
        let (v, t) = msh_triangles(SQUARE, "sq.msh").unwrap();
        // node 5 (a geometry point) and the line element are dropped
        assert_eq!(
            v,
            vec![
                [0.0, 0.0, 0.0],
                [1.0, 0.0, 0.0],
                [1.0, 1.0, 0.0],
                [0.0, 1.0, 0.0]
            ]
        );
        assert_eq!(t, vec![[0, 1, 2], [2, 3, 0]]);
        let c = from_triangles(&v, &t).unwrap();
        assert!((c.total_area() - 1.0).abs() < 1e-15);
    }

    #[test]
    fn quadrangles_are_split_in_two() {
        let quad = SQUARE.replace("2 1 2 2\n1 1 2 3\n2 3 4 1\n", "2 1 3 1\n1 1 2 3 4\n");
        let quad = quad.replace("2 3 1 3", "2 2 1 2");
        let (_, t) = msh_triangles(&quad, "q.msh").unwrap();
        assert_eq!(t, vec![[0, 1, 2], [0, 2, 3]]);
    }

    #[test]
    fn bad_files_are_parse_errors_with_lines() {
        let err = |s: &str| match msh_triangles(s, "x.msh") {
            Err(ShellError::Parse { line, message, .. }) => (line, message),
            other => panic!("{other:?}"),
        };
        let (line, m) = err(&SQUARE.replace("4.1 0 8", "2.2 0 8"));
        assert_eq!(line, 2);
        assert!(m.contains("2.2"), "{m}");
        assert!(
            err(&SQUARE.replace("4.1 0 8", "4.1 1 8"))
                .1
                .contains("binary")
        );
        let (line, m) = err(&SQUARE.replace("1 0 0\n1 1 0", "1 0 0\n1 x 0"));
        assert_eq!(line, 20, "{m}");
        let (_, m) = err(&SQUARE.replace("2 3 4 1", "2 3 4 99"));
        assert!(m.contains("99"), "{m}");
        let (_, m) = err("hello\n");
        assert!(m.contains("$MeshFormat"), "{m}");
        let (_, m) = err(&SQUARE[..SQUARE.find("$Elements").unwrap()]);
        assert!(m.contains("$Elements"), "{m}");
    }
}
