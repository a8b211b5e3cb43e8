//! VTK XML *UnstructuredGrid* snapshots (`.vtu`).
//!
//! The writer produces ASCII files (`format="ascii"`, `Float64` point data) with one
//! `VTK_VERTEX` cell per point. Numbers are written with the shortest decimal form
//! that parses back to the bit-identical `f64`. Output is streamed in chunks of
//! about 64 KiB, so writing a million particles never builds the file in memory.

use std::fs;
use std::io::{self, BufWriter, Write};
use std::path::Path;

use super::text::{io_error, push_escaped, push_f64};
use crate::error::{Result, ShellError};

/// `VTK_VERTEX`, the VTK cell type of a single point.
const VTK_VERTEX: u8 = 1;

/// Size at which the streaming writer hands its text buffer to the output.
const CHUNK: usize = 1 << 16;
// ---------------------------------------------------------------------------------
// Point fields
// ---------------------------------------------------------------------------------

/// One per-point data array of a snapshot (a VTK `DataArray` in `PointData`).
///
/// `data` holds `components × number of points` values, interleaved per point:
/// `[p0c0, p0c1, p0c2, p1c0, ...]`. The constructors borrow the caller's arrays
/// without copying. ParaView interprets 1 component as a scalar, 3 as a vector,
/// 6 as a symmetric tensor (`xx, yy, zz, xy, yz, xz`) and 9 as a full tensor
/// (row-major).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PointField<'a> {
    /// Array name shown in ParaView. Must be non-empty, unique within a snapshot
    /// and free of control characters; XML special characters are escaped.
    pub name: &'a str,
    /// Number of components per point (at least 1).
    pub components: usize,
    /// The values, `components` per point, interleaved.
    pub data: &'a [f64],
}

impl<'a> PointField<'a> {
    /// A field with `components` interleaved values per point.
    pub fn new(name: &'a str, components: usize, data: &'a [f64]) -> Self {
        Self {
            name,
            components,
            data,
        }
    }

    /// A scalar field: one value per point.
    pub fn scalars(name: &'a str, data: &'a [f64]) -> Self {
        Self::new(name, 1, data)
    }

    /// A vector field: one `[x, y, z]` per point.
    pub fn vectors(name: &'a str, data: &'a [[f64; 3]]) -> Self {
        Self::new(name, 3, data.as_flattened())
    }

    /// A full 3 × 3 tensor field, one `t[row][column]` per point, written row-major
    /// (`xx, xy, xz, yx, ...`) as ParaView expects for 9-component arrays.
    pub fn tensors(name: &'a str, data: &'a [[[f64; 3]; 3]]) -> Self {
        Self::new(name, 9, data.as_flattened().as_flattened())
    }

    /// A field with `N` components per point, e.g. `N = 6` for symmetric tensors in
    /// ParaView's order `xx, yy, zz, xy, yz, xz`, or `N = 2` for in-plane vectors.
    pub fn tuples<const N: usize>(name: &'a str, data: &'a [[f64; N]]) -> Self {
        Self::new(name, N, data.as_flattened())
    }
}

/// Checks the fields against the number of points; returns a message on failure.
fn check_fields(points: usize, fields: &[PointField<'_>]) -> std::result::Result<(), String> {
    for (i, f) in fields.iter().enumerate() {
        if f.name.is_empty() {
            return Err(format!("point field #{i} has an empty name"));
        }
        if f.name.chars().any(char::is_control) {
            return Err(format!(
                "point field name {:?} contains a control character",
                f.name
            ));
        }
        if fields[..i].iter().any(|g| g.name == f.name) {
            return Err(format!("point field name `{}` is used twice", f.name));
        }
        if f.components == 0 {
            return Err(format!("point field `{}` has 0 components", f.name));
        }
        let expected = f.components.checked_mul(points);
        if expected != Some(f.data.len()) {
            return Err(format!(
                "point field `{}` has {} values, expected {} components × {} points",
                f.name,
                f.data.len(),
                f.components,
                points
            ));
        }
    }
    Ok(())
}

// ---------------------------------------------------------------------------------
// Streaming text output
// ---------------------------------------------------------------------------------

/// Collects text in a bounded buffer and hands it to the writer in large chunks.
struct Chunked<'w, W: Write + ?Sized> {
    w: &'w mut W,
    buf: String,
}

impl<'w, W: Write + ?Sized> Chunked<'w, W> {
    fn new(w: &'w mut W) -> Self {
        Self {
            w,
            buf: String::with_capacity(CHUNK + 1024),
        }
    }

    fn s(&mut self, s: &str) {
        self.buf.push_str(s);
    }

    /// Appends `s` with the XML special characters escaped.
    fn escaped(&mut self, s: &str) {
        push_escaped(&mut self.buf, s);
    }

    /// Appends a value; non-finite values become `0`.
    fn f64(&mut self, v: f64) {
        push_f64(&mut self.buf, if v.is_finite() { v } else { 0.0 });
    }

    fn int(&mut self, v: usize) {
        use std::fmt::Write as _;
        let _ = write!(self.buf, "{v}");
    }

    /// Hands the buffer over once it is large.
    fn maybe_flush(&mut self) -> io::Result<()> {
        if self.buf.len() >= CHUNK {
            self.w.write_all(self.buf.as_bytes())?;
            self.buf.clear();
        }
        Ok(())
    }

    fn finish(mut self) -> io::Result<()> {
        self.w.write_all(self.buf.as_bytes())?;
        self.buf.clear();
        self.w.flush()
    }
}

/// Writes `<DataArray ...>` with one tuple of `components` values per line.
fn write_f64_array<W: Write + ?Sized>(
    out: &mut Chunked<'_, W>,
    name: &str,
    components: usize,
    data: &[f64],
) -> io::Result<()> {
    out.s("        <DataArray type=\"Float64\" Name=\"");
    out.escaped(name);
    out.s("\" NumberOfComponents=\"");
    out.int(components);
    out.s("\" format=\"ascii\">\n");
    for tuple in data.chunks_exact(components) {
        out.s("         ");
        for &v in tuple {
            out.s(" ");
            out.f64(v);
        }
        out.s("\n");
        out.maybe_flush()?;
    }
    out.s("        </DataArray>\n");
    Ok(())
}

/// Writes an integer `<DataArray>` whose `i`-th value is `value(i)`, 16 per line.
fn write_int_array<W: Write + ?Sized>(
    out: &mut Chunked<'_, W>,
    vtk_type: &str,
    name: &str,
    len: usize,
    value: impl Fn(usize) -> usize,
) -> io::Result<()> {
    out.s("        <DataArray type=\"");
    out.s(vtk_type);
    out.s("\" Name=\"");
    out.s(name);
    out.s("\" format=\"ascii\">\n");
    for start in (0..len).step_by(16) {
        out.s("         ");
        for i in start..(start + 16).min(len) {
            out.s(" ");
            out.int(value(i));
        }
        out.s("\n");
        out.maybe_flush()?;
    }
    out.s("        </DataArray>\n");
    Ok(())
}

/// Writes one snapshot as a VTK XML *UnstructuredGrid* (`.vtu`) to `w`.
///
/// * `points` — particle positions (length unit of the simulation), one
///   `VTK_VERTEX` cell per point.
/// * `fields` — per-point arrays, written as `Float64` `PointData` in the given order.
///
/// The file is ASCII (`version="0.1"`, `byte_order="LittleEndian"`); every finite
/// value is written so that parsing it back gives the bit-identical `f64`
/// (including `-0` and subnormals). **Non-finite values (NaN, ±∞) in `points` or
/// `fields` are written as `0`**, because ParaView's ASCII reader cannot read them;
/// check your data beforehand if that matters.
///
/// The text is produced in chunks of about 64 KiB and `w` is flushed at the end;
/// there is no need to wrap `w` in a [`BufWriter`].
///
/// # Errors
///
/// An error of kind [`io::ErrorKind::InvalidInput`] (before anything is written)
/// if a field has an empty, duplicate or control-character name, zero components,
/// or not `components × points.len()` values; otherwise any error of `w`.
pub fn write_vtu<W: Write + ?Sized>(
    w: &mut W,
    points: &[[f64; 3]],
    fields: &[PointField<'_>],
) -> io::Result<()> {
    check_fields(points.len(), fields)
        .map_err(|m| io::Error::new(io::ErrorKind::InvalidInput, m))?;
    let n = points.len();
    let mut out = Chunked::new(w);
    out.s("<?xml version=\"1.0\"?>\n");
    out.s(
        "<VTKFile type=\"UnstructuredGrid\" version=\"0.1\" byte_order=\"LittleEndian\">\n  <UnstructuredGrid>\n",
    );
    out.s("    <Piece NumberOfPoints=\"");
    out.int(n);
    out.s("\" NumberOfCells=\"");
    out.int(n);
    out.s("\">\n      <PointData>\n");
    for f in fields {
        write_f64_array(&mut out, f.name, f.components, f.data)?;
    }
    out.s("      </PointData>\n      <Points>\n");
    write_f64_array(&mut out, "Points", 3, points.as_flattened())?;
    out.s("      </Points>\n      <Cells>\n");
    write_int_array(&mut out, "Int64", "connectivity", n, |i| i)?;
    write_int_array(&mut out, "Int64", "offsets", n, |i| i + 1)?;
    write_int_array(&mut out, "UInt8", "types", n, |_| usize::from(VTK_VERTEX))?;
    out.s("      </Cells>\n    </Piece>\n  </UnstructuredGrid>\n</VTKFile>\n");
    out.finish()
}

/// Writes one snapshot to the file `path` (created or truncated); see [`write_vtu`]
/// for the format and the treatment of non-finite values.
///
/// # Errors
///
/// [`ShellError::Io`] naming `path` if the fields are inconsistent with the points
/// (checked before the file is created) or if the file cannot be written.
pub fn write_vtu_file(
    path: impl AsRef<Path>,
    points: &[[f64; 3]],
    fields: &[PointField<'_>],
) -> Result<()> {
    let path = path.as_ref();
    check_fields(points.len(), fields).map_err(|message| ShellError::Io {
        path: path.display().to_string(),
        message,
    })?;
    let file = fs::File::create(path).map_err(|e| io_error(path, &e))?;
    let mut w = BufWriter::new(file);
    write_vtu(&mut w, points, fields).map_err(|e| io_error(path, &e))?;
    w.flush().map_err(|e| io_error(path, &e))
}
