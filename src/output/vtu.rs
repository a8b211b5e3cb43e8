//! VTK XML *UnstructuredGrid* snapshots (`.vtu`).
//!
//! `Float64` point data, and either one `VTK_VERTEX` cell per point or, where the
//! connectivity is known, `VTK_TRIANGLE` surface cells ([`VtuOptions::triangles`]). The
//! numbers are ASCII ([`VtuFormat::Ascii`], the shortest decimal form that parses back to
//! the bit-identical `f64`) or base64-encoded little-endian binary
//! ([`VtuFormat::Base64`]). Output is streamed in chunks of about 64 KiB, so writing a
//! million particles never builds the file in memory.

use std::fs;
use std::io::{self, BufWriter, Write};
use std::path::Path;

use super::text::{io_error, push_escaped, push_f64};
use crate::error::{Result, ShellError};

/// `VTK_VERTEX`, the VTK cell type of a single point.
const VTK_VERTEX: u8 = 1;
/// `VTK_TRIANGLE`, the VTK cell type of a linear triangle.
const VTK_TRIANGLE: u8 = 5;

/// Size at which the streaming writer hands its text buffer to the output.
const CHUNK: usize = 1 << 16;

/// How the numbers of a `.vtu` are stored.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
#[non_exhaustive]
pub enum VtuFormat {
    /// Decimal text (`format="ascii"`), the shortest form that parses back to the
    /// bit-identical `f64`. Non-finite values are written as `nan`, `inf` and `-inf`
    /// (readers built on C++ streams, such as ParaView's ASCII path, may reject them:
    /// use [`VtuFormat::Base64`] for data that can hold them).
    #[default]
    Ascii,
    /// Little-endian binary, base64-encoded inline (`format="binary"`,
    /// `header_type="UInt64"`, no compression): exact, non-finite values bit for bit,
    /// about half the size of ASCII and much faster to write and read.
    Base64,
}

/// How [`write_vtu_with`] writes a snapshot: the number format and the cells.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct VtuOptions<'a> {
    /// ASCII or base64 binary.
    pub format: VtuFormat,
    /// Surface triangles (point indices, counter-clockwise about the normal), written as
    /// `VTK_TRIANGLE` cells, so ParaView shows a surface. Empty: one `VTK_VERTEX` cell
    /// per point (render as *Point Gaussian* or with glyphs).
    pub triangles: &'a [[usize; 3]],
}

impl<'a> VtuOptions<'a> {
    /// ASCII, vertex cells.
    pub fn new() -> Self {
        Self::default()
    }

    /// The same options with number format `format`.
    #[must_use]
    pub fn format(mut self, format: VtuFormat) -> Self {
        self.format = format;
        self
    }

    /// The same options with surface triangles `triangles`.
    #[must_use]
    pub fn triangles(mut self, triangles: &'a [[usize; 3]]) -> Self {
        self.triangles = triangles;
        self
    }
}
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

/// Checks the triangles against the number of points; returns a message on failure.
fn check_triangles(points: usize, triangles: &[[usize; 3]]) -> std::result::Result<(), String> {
    match triangles
        .iter()
        .position(|t| t.iter().any(|&k| k >= points))
    {
        Some(k) => Err(format!(
            "triangle #{k} {:?} refers to a point beyond the {points} points",
            triangles[k]
        )),
        None => Ok(()),
    }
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

    /// Appends a value in round-trip form; non-finite values as `nan`, `inf`, `-inf`.
    fn f64(&mut self, v: f64) {
        if v.is_finite() {
            push_f64(&mut self.buf, v);
        } else if v.is_nan() {
            self.buf.push_str("nan");
        } else if v > 0.0 {
            self.buf.push_str("inf");
        } else {
            self.buf.push_str("-inf");
        }
    }

    /// Appends `bytes` base64-encoded (standard alphabet, `=` padding), flushing as it
    /// goes.
    fn base64(&mut self, bytes: &[u8]) -> io::Result<()> {
        const ABC: &[u8; 64] = b"ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
        for block in bytes.chunks(3 * 1024) {
            for g in block.chunks(3) {
                let b = [g[0], *g.get(1).unwrap_or(&0), *g.get(2).unwrap_or(&0)];
                let n = (u32::from(b[0]) << 16) | (u32::from(b[1]) << 8) | u32::from(b[2]);
                let sextet = |k: u32| char::from(ABC[((n >> (18 - 6 * k)) & 63) as usize]);
                self.buf.push(sextet(0));
                self.buf.push(sextet(1));
                self.buf.push(if g.len() > 1 { sextet(2) } else { '=' });
                self.buf.push(if g.len() > 2 { sextet(3) } else { '=' });
            }
            self.maybe_flush()?;
        }
        Ok(())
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

/// Writes the base64 body of a binary `<DataArray>`: the `UInt64` byte count, then the
/// little-endian values, encoded as one stream.
fn write_binary_body<W: Write + ?Sized, const B: usize>(
    out: &mut Chunked<'_, W>,
    values: impl ExactSizeIterator<Item = [u8; B]>,
) -> io::Result<()> {
    out.s("          ");
    let len = values.len();
    let mut bytes = Vec::with_capacity(8 + B * len.min(1 << 16));
    bytes.extend_from_slice(&((B * len) as u64).to_le_bytes());
    for v in values {
        bytes.extend_from_slice(&v);
        // flush whole 3-byte groups only, so the stream stays one base64 encoding
        if bytes.len() >= 3 * (1 << 16) {
            let keep = bytes.len() % 3;
            let cut = bytes.len() - keep;
            out.base64(&bytes[..cut])?;
            bytes.drain(..cut);
        }
    }
    out.base64(&bytes)?;
    out.s("\n");
    Ok(())
}

/// Writes `<DataArray ...>`: ASCII with one tuple of `components` values per line, or
/// base64 binary.
fn write_f64_array<W: Write + ?Sized>(
    out: &mut Chunked<'_, W>,
    name: &str,
    components: usize,
    data: &[f64],
    format: VtuFormat,
) -> io::Result<()> {
    out.s("        <DataArray type=\"Float64\" Name=\"");
    out.escaped(name);
    out.s("\" NumberOfComponents=\"");
    out.int(components);
    if format == VtuFormat::Base64 {
        out.s("\" format=\"binary\">\n");
        write_binary_body(out, data.iter().map(|v| v.to_le_bytes()))?;
        out.s("        </DataArray>\n");
        return Ok(());
    }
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

/// Integer types of the cell arrays.
#[derive(Clone, Copy, PartialEq, Eq)]
enum IntType {
    Int64,
    UInt8,
}

/// Writes an integer `<DataArray>` whose `i`-th value is `value(i)`: ASCII, 16 per line,
/// or base64 binary.
fn write_int_array<W: Write + ?Sized>(
    out: &mut Chunked<'_, W>,
    vtk_type: IntType,
    name: &str,
    len: usize,
    value: impl Fn(usize) -> usize,
    format: VtuFormat,
) -> io::Result<()> {
    out.s("        <DataArray type=\"");
    out.s(match vtk_type {
        IntType::Int64 => "Int64",
        IntType::UInt8 => "UInt8",
    });
    out.s("\" Name=\"");
    out.s(name);
    if format == VtuFormat::Base64 {
        out.s("\" format=\"binary\">\n");
        match vtk_type {
            IntType::Int64 => {
                write_binary_body(out, (0..len).map(|i| (value(i) as i64).to_le_bytes()))?
            }
            IntType::UInt8 => write_binary_body(out, (0..len).map(|i| [value(i) as u8]))?,
        }
        out.s("        </DataArray>\n");
        return Ok(());
    }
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

/// Writes one snapshot as a VTK XML *UnstructuredGrid* (`.vtu`) to `w`: ASCII, one
/// `VTK_VERTEX` cell per point; [`write_vtu_with`] with the default [`VtuOptions`].
///
/// # Errors
///
/// As [`write_vtu_with`].
pub fn write_vtu<W: Write + ?Sized>(
    w: &mut W,
    points: &[[f64; 3]],
    fields: &[PointField<'_>],
) -> io::Result<()> {
    write_vtu_with(w, points, fields, &VtuOptions::default())
}

/// Writes one snapshot as a VTK XML *UnstructuredGrid* (`.vtu`, little-endian) to `w`.
///
/// * `points` — particle positions (length unit of the simulation).
/// * `fields` — per-point arrays, written as `Float64` `PointData` in the given order.
/// * `options` — [`VtuFormat`] and the cells: the surface triangles if given, else one
///   `VTK_VERTEX` cell per point.
///
/// Every value is written so that reading it back gives the bit-identical `f64`
/// (including `-0` and subnormals); non-finite values are kept (see [`VtuFormat`]).
///
/// The text is produced in chunks of about 64 KiB and `w` is flushed at the end;
/// there is no need to wrap `w` in a [`BufWriter`].
///
/// # Errors
///
/// An error of kind [`io::ErrorKind::InvalidInput`] (before anything is written)
/// if a field has an empty, duplicate or control-character name, zero components,
/// or not `components × points.len()` values, or a triangle refers to a point that does
/// not exist; otherwise any error of `w`.
pub fn write_vtu_with<W: Write + ?Sized>(
    w: &mut W,
    points: &[[f64; 3]],
    fields: &[PointField<'_>],
    options: &VtuOptions<'_>,
) -> io::Result<()> {
    check_fields(points.len(), fields)
        .and_then(|()| check_triangles(points.len(), options.triangles))
        .map_err(|m| io::Error::new(io::ErrorKind::InvalidInput, m))?;
    let n = points.len();
    let tris = options.triangles;
    let format = options.format;
    let mut out = Chunked::new(w);
    out.s("<?xml version=\"1.0\"?>\n");
    out.s(match format {
        // version 1.0 is the one with a header type; 0.1 has 32-bit headers
        VtuFormat::Base64 => "<VTKFile type=\"UnstructuredGrid\" version=\"1.0\" byte_order=\"LittleEndian\" header_type=\"UInt64\">\n",
        VtuFormat::Ascii => "<VTKFile type=\"UnstructuredGrid\" version=\"0.1\" byte_order=\"LittleEndian\">\n",
    });
    out.s("  <UnstructuredGrid>\n");
    out.s("    <Piece NumberOfPoints=\"");
    out.int(n);
    out.s("\" NumberOfCells=\"");
    out.int(if tris.is_empty() { n } else { tris.len() });
    out.s("\">\n      <PointData>\n");
    for f in fields {
        write_f64_array(&mut out, f.name, f.components, f.data, format)?;
    }
    out.s("      </PointData>\n      <Points>\n");
    write_f64_array(&mut out, "Points", 3, points.as_flattened(), format)?;
    out.s("      </Points>\n      <Cells>\n");
    use IntType::{Int64, UInt8};
    if tris.is_empty() {
        write_int_array(&mut out, Int64, "connectivity", n, |i| i, format)?;
        write_int_array(&mut out, Int64, "offsets", n, |i| i + 1, format)?;
        let vertex = usize::from(VTK_VERTEX);
        write_int_array(&mut out, UInt8, "types", n, |_| vertex, format)?;
    } else {
        let m = tris.len();
        let conn = |k: usize| tris[k / 3][k % 3];
        write_int_array(&mut out, Int64, "connectivity", 3 * m, conn, format)?;
        write_int_array(&mut out, Int64, "offsets", m, |k| 3 * k + 3, format)?;
        let tri = usize::from(VTK_TRIANGLE);
        write_int_array(&mut out, UInt8, "types", m, |_| tri, format)?;
    }
    out.s("      </Cells>\n    </Piece>\n  </UnstructuredGrid>\n</VTKFile>\n");
    out.finish()
}

/// Writes one snapshot to the file `path` (created or truncated): ASCII, vertex cells;
/// see [`write_vtu_with`].
///
/// # Errors
///
/// As [`write_vtu_file_with`].
pub fn write_vtu_file(
    path: impl AsRef<Path>,
    points: &[[f64; 3]],
    fields: &[PointField<'_>],
) -> Result<()> {
    write_vtu_file_with(path, points, fields, &VtuOptions::default())
}

/// Writes one snapshot to the file `path` (created or truncated) with `options`; see
/// [`write_vtu_with`] for the format.
///
/// # Errors
///
/// [`ShellError::Io`] naming `path` if the fields or triangles are inconsistent with the
/// points (checked before the file is created) or if the file cannot be written.
pub fn write_vtu_file_with(
    path: impl AsRef<Path>,
    points: &[[f64; 3]],
    fields: &[PointField<'_>],
    options: &VtuOptions<'_>,
) -> Result<()> {
    let path = path.as_ref();
    check_fields(points.len(), fields)
        .and_then(|()| check_triangles(points.len(), options.triangles))
        .map_err(|message| ShellError::Io {
            path: path.display().to_string(),
            message,
        })?;
    let file = fs::File::create(path).map_err(|e| io_error(path, &e))?;
    let mut w = BufWriter::new(file);
    write_vtu_with(&mut w, points, fields, options).map_err(|e| io_error(path, &e))?;
    w.flush().map_err(|e| io_error(path, &e))
}
