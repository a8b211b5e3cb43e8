//! VTK XML *UnstructuredGrid* snapshots (`.vtu`) and ParaView collections (`.pvd`).
//!
//! The writer produces ASCII files (`format="ascii"`, `Float64` point data) with one
//! `VTK_VERTEX` cell per point. Numbers are written with the shortest decimal form
//! that parses back to the bit-identical `f64`. Output is streamed in chunks of
//! about 64 KiB, so writing a million particles never builds the file in memory.
//!
//! The reader ([`read_vtu`], [`read_pvd`]) is a small hand-written XML scanner that
//! accepts what the writer writes (and reasonable variations of it: attribute order,
//! whitespace, comments, other value layouts) and validates it. It does not support
//! binary, appended or compressed data, multiple pieces, DOCTYPE or CDATA.

use std::fs;
use std::io::{self, BufRead, BufWriter, Read, Write};
use std::path::{Path, PathBuf};

use super::{io_error, parse_error, push_f64};
use crate::Result;
use crate::error::ShellError;

/// `VTK_VERTEX`, the VTK cell type of a single point.
const VTK_VERTEX: u8 = 1;

/// Size at which the streaming writer hands its text buffer to the output.
const CHUNK: usize = 1 << 16;

/// Path used in errors of [`read_vtu`].
const VTU_SOURCE: &str = "<vtu>";
/// Path used in errors of [`read_pvd`].
const PVD_SOURCE: &str = "<pvd>";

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

// ---------------------------------------------------------------------------------
// PVD collections
// ---------------------------------------------------------------------------------

/// Writes a time series of snapshots and the ParaView collection (`.pvd`) indexing
/// them.
///
/// Frame `k` (counting from 0) goes to `dir/basename_00000k.vtu` (six digits, more
/// if needed); [`finish`](Self::finish) writes `dir/basename.pvd`, which lists every
/// frame written so far with its time. Open the `.pvd` in ParaView.
///
/// ```no_run
/// # use shellsph::io::{PointField, PvdWriter};
/// # fn main() -> shellsph::Result<()> {
/// let mut pvd = PvdWriter::new("out", "run")?;
/// for step in 0..3 {
///     let t = step as f64 * 1e-3;
///     let points = vec![[0.0, 0.0, t]];
///     pvd.write_frame(t, &points, &[])?;
///     pvd.finish()?; // optional: keeps the .pvd current while the run goes on
/// }
/// pvd.finish()?;
/// # Ok(())
/// # }
/// ```
#[derive(Debug, Clone)]
pub struct PvdWriter {
    dir: PathBuf,
    basename: String,
    frames: Vec<(f64, String)>,
}

impl PvdWriter {
    /// Starts a series in `dir` (created, with its parents, if missing). `basename`
    /// must be a plain, non-empty file name stem: no path separators, no control
    /// characters, not `.` or `..`.
    ///
    /// # Errors
    ///
    /// [`ShellError::Io`] if `basename` is not acceptable or `dir` cannot be created.
    pub fn new(dir: impl AsRef<Path>, basename: &str) -> Result<Self> {
        let dir = dir.as_ref();
        if basename.is_empty()
            || basename == "."
            || basename == ".."
            || basename.contains(['/', '\\'])
            || basename.chars().any(char::is_control)
        {
            return Err(ShellError::Io {
                path: dir.join(basename).display().to_string(),
                message: format!(
                    "basename {basename:?} must be a plain, non-empty file name \
                     without path separators or control characters"
                ),
            });
        }
        fs::create_dir_all(dir).map_err(|e| io_error(dir, &e))?;
        Ok(Self {
            dir: dir.to_path_buf(),
            basename: basename.to_string(),
            frames: Vec::new(),
        })
    }

    /// Writes the next frame, at simulated time `time` (time unit of the simulation,
    /// e.g. seconds), and returns the path of the `.vtu` written. See [`write_vtu`]
    /// for `points`, `fields` and the treatment of non-finite values.
    ///
    /// # Errors
    ///
    /// [`ShellError::InvalidParameter`] (`name = "time"`) if `time` is not finite or
    /// is smaller than the previous frame's time (equal times are accepted);
    /// [`ShellError::Io`] if the fields are inconsistent or the file cannot be
    /// written. A failed frame is not recorded and its number is reused.
    pub fn write_frame(
        &mut self,
        time: f64,
        points: &[[f64; 3]],
        fields: &[PointField<'_>],
    ) -> Result<PathBuf> {
        if !time.is_finite() {
            return Err(ShellError::InvalidParameter {
                name: "time",
                value: time,
                reason: "frame times must be finite",
            });
        }
        if let Some(&(last, _)) = self.frames.last() {
            if time < last {
                return Err(ShellError::InvalidParameter {
                    name: "time",
                    value: time,
                    reason: "frame times must not decrease",
                });
            }
        }
        let file = format!("{}_{:06}.vtu", self.basename, self.frames.len());
        let path = self.dir.join(&file);
        write_vtu_file(&path, points, fields)?;
        self.frames.push((time, file));
        Ok(path)
    }

    /// Writes (or rewrites) `dir/basename.pvd` listing every frame written so far,
    /// in order, and returns its path. It may be called any number of times, e.g.
    /// after every frame so that a crashed run still leaves a usable index. The file
    /// is written to a temporary name and renamed, so ParaView never sees half of it.
    ///
    /// # Errors
    ///
    /// [`ShellError::Io`] if the file cannot be written.
    pub fn finish(&self) -> Result<PathBuf> {
        let path = self.pvd_path();
        let tmp = self.dir.join(format!("{}.pvd.tmp", self.basename));
        let mut text = String::with_capacity(200 + 80 * self.frames.len());
        text.push_str("<?xml version=\"1.0\"?>\n");
        text.push_str(
            "<VTKFile type=\"Collection\" version=\"0.1\" byte_order=\"LittleEndian\">\n  <Collection>\n",
        );
        for (time, file) in &self.frames {
            text.push_str("    <DataSet timestep=\"");
            push_f64(&mut text, *time);
            text.push_str("\" group=\"\" part=\"0\" file=\"");
            push_escaped(&mut text, file);
            text.push_str("\"/>\n");
        }
        text.push_str("  </Collection>\n</VTKFile>\n");
        fs::write(&tmp, text.as_bytes()).map_err(|e| io_error(&tmp, &e))?;
        fs::rename(&tmp, &path).map_err(|e| io_error(&path, &e))?;
        Ok(path)
    }

    /// The frames written so far: `(time, file name relative to dir)`, in order.
    pub fn frames(&self) -> &[(f64, String)] {
        &self.frames
    }

    /// The output directory.
    pub fn dir(&self) -> &Path {
        &self.dir
    }

    /// The path [`finish`](Self::finish) writes: `dir/basename.pvd`.
    pub fn pvd_path(&self) -> PathBuf {
        self.dir.join(format!("{}.pvd", self.basename))
    }
}

/// Appends `s` with XML special characters escaped.
fn push_escaped(buf: &mut String, s: &str) {
    for c in s.chars() {
        match c {
            '&' => buf.push_str("&amp;"),
            '<' => buf.push_str("&lt;"),
            '>' => buf.push_str("&gt;"),
            '"' => buf.push_str("&quot;"),
            '\'' => buf.push_str("&apos;"),
            c => buf.push(c),
        }
    }
}

// ---------------------------------------------------------------------------------
// Minimal XML scanner
// ---------------------------------------------------------------------------------

/// One XML element; text is kept as byte ranges into the source.
#[derive(Debug)]
struct Elem {
    name: String,
    attrs: Vec<(String, String)>,
    children: Vec<usize>,
    /// `(start, end, line of start)` of each non-blank text run.
    text: Vec<(usize, usize, usize)>,
    line: usize,
}

/// A parsed document; the root element is `elems[0]`.
struct Doc<'s> {
    src: &'s str,
    path: &'s str,
    elems: Vec<Elem>,
}

fn count_lines(s: &str) -> usize {
    s.bytes().filter(|&b| b == b'\n').count()
}

/// Replaces the five predefined entities and character references.
fn unescape(s: &str) -> std::result::Result<String, String> {
    if !s.contains('&') {
        return Ok(s.to_string());
    }
    let mut out = String::with_capacity(s.len());
    let mut rest = s;
    while let Some(i) = rest.find('&') {
        out.push_str(&rest[..i]);
        let after = &rest[i + 1..];
        let semi = after
            .find(';')
            .ok_or_else(|| format!("unterminated entity in {s:?}"))?;
        let ent = &after[..semi];
        let c = match ent {
            "amp" => '&',
            "lt" => '<',
            "gt" => '>',
            "quot" => '"',
            "apos" => '\'',
            _ => {
                let code = if let Some(hex) = ent.strip_prefix("#x") {
                    u32::from_str_radix(hex, 16).ok()
                } else if let Some(dec) = ent.strip_prefix('#') {
                    dec.parse::<u32>().ok()
                } else {
                    None
                };
                code.and_then(char::from_u32)
                    .ok_or_else(|| format!("unknown entity `&{ent};`"))?
            }
        };
        out.push(c);
        rest = &after[semi + 1..];
    }
    out.push_str(rest);
    Ok(out)
}

/// Element name and attributes of a start tag.
type TagParts = (String, Vec<(String, String)>);

/// Splits the inside of a start tag (without `<`, `>` and a trailing `/`) into the
/// element name and its attributes.
fn parse_tag(body: &str) -> std::result::Result<TagParts, String> {
    let b = body.as_bytes();
    let len = b.len();
    let mut i = 0;
    while i < len && !b[i].is_ascii_whitespace() {
        i += 1;
    }
    let name = &body[..i];
    if name.is_empty() || name.contains(['=', '"', '\'', '<', '&']) {
        return Err(format!("malformed tag name `{name}`"));
    }
    let mut attrs: Vec<(String, String)> = Vec::new();
    loop {
        while i < len && b[i].is_ascii_whitespace() {
            i += 1;
        }
        if i >= len {
            break;
        }
        let start = i;
        while i < len && !b[i].is_ascii_whitespace() && b[i] != b'=' {
            i += 1;
        }
        let key = &body[start..i];
        if key.contains(['"', '\'', '<', '&', '/']) {
            return Err(format!("malformed attribute name `{key}` in <{name}>"));
        }
        while i < len && b[i].is_ascii_whitespace() {
            i += 1;
        }
        if i >= len || b[i] != b'=' {
            return Err(format!("attribute `{key}` of <{name}> has no value"));
        }
        i += 1;
        while i < len && b[i].is_ascii_whitespace() {
            i += 1;
        }
        if i >= len || (b[i] != b'"' && b[i] != b'\'') {
            return Err(format!(
                "value of attribute `{key}` of <{name}> is not quoted"
            ));
        }
        let quote = b[i];
        i += 1;
        let vstart = i;
        while i < len && b[i] != quote {
            i += 1;
        }
        if i >= len {
            return Err(format!(
                "unterminated value of attribute `{key}` of <{name}>"
            ));
        }
        let raw = &body[vstart..i];
        i += 1;
        if raw.contains('<') {
            return Err(format!("`<` in the value of attribute `{key}` of <{name}>"));
        }
        let value = unescape(raw)?;
        if attrs.iter().any(|(k, _)| k == key) {
            return Err(format!("attribute `{key}` of <{name}> is given twice"));
        }
        attrs.push((key.to_string(), value));
    }
    Ok((name.to_string(), attrs))
}

/// Parses a whole document without recursion (deep nesting cannot overflow the stack).
fn parse_xml<'s>(src: &'s str, path: &'s str) -> Result<Doc<'s>> {
    let err = |line: usize, m: String| parse_error(path, line, m);
    let b = src.as_bytes();
    let mut pos = 0usize;
    let mut line = 1usize;
    let mut stack: Vec<usize> = Vec::new();
    let mut elems: Vec<Elem> = Vec::new();
    let mut root_closed = false;
    loop {
        let lt = b[pos..]
            .iter()
            .position(|&c| c == b'<')
            .map_or(b.len(), |i| pos + i);
        let text = &src[pos..lt];
        if !text.trim().is_empty() {
            match stack.last() {
                Some(&top) => elems[top].text.push((pos, lt, line)),
                None => return Err(err(line, "text outside the root element".into())),
            }
        }
        line += count_lines(text);
        if lt == b.len() {
            break;
        }
        let rest = &src[lt..];
        if let Some(pi) = rest.strip_prefix("<?") {
            let end = pi
                .find("?>")
                .ok_or_else(|| err(line, "unterminated processing instruction".into()))?;
            line += count_lines(&pi[..end]);
            pos = lt + 2 + end + 2;
            continue;
        }
        if let Some(comment) = rest.strip_prefix("<!--") {
            let end = comment
                .find("-->")
                .ok_or_else(|| err(line, "unterminated comment".into()))?;
            line += count_lines(&comment[..end]);
            pos = lt + 4 + end + 3;
            continue;
        }
        if rest.starts_with("<!") {
            return Err(err(
                line,
                "DOCTYPE and CDATA sections are not supported".into(),
            ));
        }
        // Find the closing `>` outside quoted attribute values.
        let rb = rest.as_bytes();
        let mut quote: Option<u8> = None;
        let mut end = None;
        for (i, &c) in rb.iter().enumerate().skip(1) {
            match quote {
                Some(q) if c == q => quote = None,
                Some(_) => {}
                None if c == b'"' || c == b'\'' => quote = Some(c),
                None if c == b'<' => {
                    return Err(err(line, "`<` inside a tag (truncated tag?)".into()));
                }
                None if c == b'>' => {
                    end = Some(i);
                    break;
                }
                None => {}
            }
        }
        let end = end.ok_or_else(|| err(line, "unterminated tag (truncated input?)".into()))?;
        let tag = &rest[1..end];
        let tag_line = line;
        line += count_lines(tag);
        pos = lt + end + 1;
        if let Some(name) = tag.strip_prefix('/') {
            let name = name.trim();
            match stack.pop() {
                Some(top) if elems[top].name == name => {}
                Some(top) => {
                    return Err(err(
                        tag_line,
                        format!(
                            "closing tag </{name}> does not match <{}> opened on line {}",
                            elems[top].name, elems[top].line
                        ),
                    ));
                }
                None => {
                    return Err(err(tag_line, format!("unexpected closing tag </{name}>")));
                }
            }
            if stack.is_empty() {
                root_closed = true;
            }
            continue;
        }
        let (body, self_closing) = match tag.strip_suffix('/') {
            Some(body) => (body, true),
            None => (tag, false),
        };
        let (name, attrs) = parse_tag(body).map_err(|m| err(tag_line, m))?;
        if stack.is_empty() && (root_closed || !elems.is_empty()) {
            return Err(err(tag_line, format!("second root element <{name}>")));
        }
        let idx = elems.len();
        elems.push(Elem {
            name,
            attrs,
            children: Vec::new(),
            text: Vec::new(),
            line: tag_line,
        });
        if let Some(&top) = stack.last() {
            elems[top].children.push(idx);
        }
        if self_closing {
            if stack.is_empty() {
                root_closed = true;
            }
        } else {
            stack.push(idx);
        }
    }
    if let Some(&top) = stack.last() {
        return Err(err(
            line,
            format!(
                "unexpected end of input: <{}> opened on line {} is not closed",
                elems[top].name, elems[top].line
            ),
        ));
    }
    if elems.is_empty() {
        return Err(err(line, "no XML element found".into()));
    }
    Ok(Doc { src, path, elems })
}

impl Doc<'_> {
    fn err(&self, line: usize, m: impl Into<String>) -> ShellError {
        parse_error(self.path, line, m)
    }

    fn attr<'e>(&self, e: &'e Elem, key: &str) -> Option<&'e str> {
        e.attrs
            .iter()
            .find(|(k, _)| k == key)
            .map(|(_, v)| v.as_str())
    }

    fn req_attr<'e>(&self, e: &'e Elem, key: &str) -> Result<&'e str> {
        self.attr(e, key)
            .ok_or_else(|| self.err(e.line, format!("<{}> has no `{key}` attribute", e.name)))
    }

    fn usize_attr(&self, e: &Elem, key: &str) -> Result<usize> {
        let v = self.req_attr(e, key)?;
        v.trim().parse::<usize>().map_err(|_| {
            self.err(
                e.line,
                format!("<{}> {key}=\"{v}\" is not a non-negative integer", e.name),
            )
        })
    }

    /// Children of `e` named `name`.
    fn children<'d>(&'d self, e: &'d Elem, name: &'d str) -> impl Iterator<Item = &'d Elem> + 'd {
        e.children
            .iter()
            .map(|&i| &self.elems[i])
            .filter(move |c| c.name == name)
    }

    /// The only child of `e` named `name`, if any; an error if there are several.
    fn opt_child<'d>(&'d self, e: &'d Elem, name: &'d str) -> Result<Option<&'d Elem>> {
        let mut it = self.children(e, name);
        let first = it.next();
        if let Some(second) = it.next() {
            return Err(self.err(
                second.line,
                format!("more than one <{name}> in <{}>", e.name),
            ));
        }
        Ok(first)
    }

    fn child<'d>(&'d self, e: &'d Elem, name: &'d str) -> Result<&'d Elem> {
        self.opt_child(e, name)?
            .ok_or_else(|| self.err(e.line, format!("<{}> has no <{name}> element", e.name)))
    }

    /// Calls `f(token, line)` for every whitespace-separated token of `e`'s text.
    fn tokens(&self, e: &Elem, mut f: impl FnMut(&str, usize) -> Result<()>) -> Result<()> {
        for &(start, end, first_line) in &e.text {
            let seg = &self.src[start..end];
            let b = seg.as_bytes();
            let mut line = first_line;
            let mut i = 0;
            while i < b.len() {
                if b[i] == b'\n' {
                    line += 1;
                    i += 1;
                } else if b[i].is_ascii_whitespace() {
                    i += 1;
                } else {
                    let s = i;
                    while i < b.len() && !b[i].is_ascii_whitespace() {
                        i += 1;
                    }
                    f(&seg[s..i], line)?;
                }
            }
        }
        Ok(())
    }

    /// A descriptive name of a data array for messages.
    fn what(&self, e: &Elem) -> String {
        match self.attr(e, "Name") {
            Some(n) => format!("DataArray `{n}`"),
            None => "DataArray".to_string(),
        }
    }

    /// Checks that `e` is an ASCII `<DataArray>`.
    fn check_ascii(&self, e: &Elem) -> Result<()> {
        match self.attr(e, "format") {
            Some("ascii") => Ok(()),
            Some(f) => Err(self.err(
                e.line,
                format!(
                    "{} has format=\"{f}\"; only format=\"ascii\" is supported",
                    self.what(e)
                ),
            )),
            None => Err(self.err(
                e.line,
                format!("{} has no `format` attribute", self.what(e)),
            )),
        }
    }

    /// Upper bound on the number of tokens in the document (for preallocation).
    fn max_tokens(&self) -> usize {
        self.src.len() / 2 + 1
    }

    /// Reads exactly `expected` numbers from `e` with `parse`.
    fn numbers<T>(
        &self,
        e: &Elem,
        expected: usize,
        kind: &str,
        parse: impl Fn(&str) -> Option<T>,
    ) -> Result<Vec<T>> {
        self.check_ascii(e)?;
        let what = self.what(e);
        let mut out = Vec::with_capacity(expected.min(self.max_tokens()));
        self.tokens(e, |tok, line| {
            if out.len() == expected {
                return Err(self.err(
                    line,
                    format!("{what} has more than the expected {expected} values"),
                ));
            }
            let v = parse(tok)
                .ok_or_else(|| self.err(line, format!("{what}: `{tok}` is not {kind}")))?;
            out.push(v);
            Ok(())
        })?;
        if out.len() != expected {
            return Err(self.err(
                e.line,
                format!("{what} has {} values, expected {expected}", out.len()),
            ));
        }
        Ok(out)
    }

    fn f64s(&self, e: &Elem, expected: usize) -> Result<Vec<f64>> {
        self.numbers(e, expected, "a number", |t| t.parse::<f64>().ok())
    }

    fn ints(&self, e: &Elem, expected: usize) -> Result<Vec<i64>> {
        self.numbers(e, expected, "an integer", |t| t.parse::<i64>().ok())
    }

    fn components(&self, e: &Elem) -> Result<usize> {
        let c = match self.attr(e, "NumberOfComponents") {
            None => 1,
            Some(_) => self.usize_attr(e, "NumberOfComponents")?,
        };
        if c == 0 {
            return Err(self.err(
                e.line,
                format!("{} has NumberOfComponents=\"0\"", self.what(e)),
            ));
        }
        Ok(c)
    }

    fn count(&self, e: &Elem, components: usize, points: usize) -> Result<usize> {
        components
            .checked_mul(points)
            .ok_or_else(|| self.err(e.line, format!("{} is too large", self.what(e))))
    }

    /// The `<DataArray Name="name">` among the children of `e`.
    fn named_array<'d>(&'d self, e: &'d Elem, name: &str) -> Result<&'d Elem> {
        let mut found = None;
        for a in self.children(e, "DataArray") {
            if self.attr(a, "Name") == Some(name) {
                if found.is_some() {
                    return Err(self.err(a.line, format!("two DataArrays named `{name}`")));
                }
                found = Some(a);
            }
        }
        found.ok_or_else(|| {
            self.err(
                e.line,
                format!("<{}> has no DataArray named `{name}`", e.name),
            )
        })
    }
}

/// Reads the whole input as UTF-8.
fn read_all(mut r: impl Read, path: &str) -> Result<String> {
    let mut bytes = Vec::new();
    r.read_to_end(&mut bytes).map_err(|e| ShellError::Io {
        path: path.to_string(),
        message: e.to_string(),
    })?;
    String::from_utf8(bytes).map_err(|e| {
        let valid = &e.as_bytes()[..e.utf8_error().valid_up_to()];
        let line = 1 + valid.iter().filter(|&&b| b == b'\n').count();
        parse_error(path, line, "input is not valid UTF-8")
    })
}

// ---------------------------------------------------------------------------------
// VTU reader
// ---------------------------------------------------------------------------------

/// The content of a `.vtu` file as read back by [`read_vtu`].
#[derive(Debug, Clone, PartialEq)]
pub struct VtuData {
    /// Point coordinates, in file order.
    pub points: Vec<[f64; 3]>,
    /// Point data arrays, in file order: `(name, components, values)` with
    /// `components × points.len()` interleaved values.
    pub fields: Vec<(String, usize, Vec<f64>)>,
    /// Number of cells (equal to the number of points for files written by
    /// [`write_vtu`]).
    pub cell_count: usize,
}

impl VtuData {
    /// The field called `name`: `(components, values)`.
    pub fn field(&self, name: &str) -> Option<(usize, &[f64])> {
        self.fields
            .iter()
            .find(|(n, _, _)| n == name)
            .map(|(_, c, v)| (*c, v.as_slice()))
    }
}

/// Parses a `.vtu` produced by [`write_vtu`] (or any single-piece ASCII
/// *UnstructuredGrid*) and validates it.
///
/// Checked: the root is `<VTKFile type="UnstructuredGrid">` with exactly one
/// `<Piece>`; `NumberOfPoints`/`NumberOfCells` are present; the `Points` array has
/// 3 components and `3 × NumberOfPoints` values; every `PointData` array has a
/// unique `Name` and `NumberOfComponents × NumberOfPoints` values; `offsets` and
/// `types` have `NumberOfCells` entries, offsets do not decrease and end at the
/// length of `connectivity`, connectivity entries are valid point indices, types are
/// in `0..=255` and `VTK_VERTEX` cells have exactly one point. `CellData` and
/// `FieldData` are ignored. Numbers are parsed with Rust's `f64` parser (which also
/// accepts `nan`/`inf`; the writer never produces them).
///
/// # Errors
///
/// [`ShellError::Parse`] with path `"<vtu>"` and the 1-based line for anything
/// malformed (truncated input, wrong counts, non-numeric values, unsupported
/// binary/appended data, ...); [`ShellError::Io`] if reading fails. Never panics.
pub fn read_vtu(r: impl BufRead) -> Result<VtuData> {
    let src = read_all(r, VTU_SOURCE)?;
    vtu_from_str(&src, VTU_SOURCE)
}

/// [`read_vtu`] on the file `path`; errors name the file.
///
/// # Errors
///
/// As [`read_vtu`], with [`ShellError::Io`] if the file cannot be opened.
pub fn read_vtu_file(path: impl AsRef<Path>) -> Result<VtuData> {
    let path = path.as_ref();
    let file = fs::File::open(path).map_err(|e| io_error(path, &e))?;
    let name = path.display().to_string();
    let src = read_all(io::BufReader::new(file), &name)?;
    vtu_from_str(&src, &name)
}

fn vtu_from_str(src: &str, path: &str) -> Result<VtuData> {
    let doc = parse_xml(src, path)?;
    let root = &doc.elems[0];
    if root.name != "VTKFile" {
        return Err(doc.err(
            root.line,
            format!("root element is <{}>, expected <VTKFile>", root.name),
        ));
    }
    let ty = doc.req_attr(root, "type")?;
    if ty != "UnstructuredGrid" {
        return Err(doc.err(
            root.line,
            format!("VTKFile type=\"{ty}\", expected \"UnstructuredGrid\""),
        ));
    }
    let grid = doc.child(root, "UnstructuredGrid")?;
    let piece = doc.child(grid, "Piece")?;
    let n = doc.usize_attr(piece, "NumberOfPoints")?;
    let nc = doc.usize_attr(piece, "NumberOfCells")?;

    // Points.
    let pts_el = doc.child(piece, "Points")?;
    let arr = doc.child(pts_el, "DataArray")?;
    if doc.components(arr)? != 3 {
        return Err(doc.err(
            arr.line,
            "the Points array must have NumberOfComponents=\"3\"",
        ));
    }
    let count = doc.count(arr, 3, n)?;
    let flat = doc.f64s(arr, count)?;
    let points: Vec<[f64; 3]> = flat.chunks_exact(3).map(|c| [c[0], c[1], c[2]]).collect();

    // Cells.
    match doc.opt_child(piece, "Cells")? {
        None if nc == 0 => {}
        None => {
            return Err(doc.err(
                piece.line,
                format!("<Piece> has NumberOfCells=\"{nc}\" but no <Cells>"),
            ));
        }
        Some(cells) => {
            let offsets_el = doc.named_array(cells, "offsets")?;
            let types_el = doc.named_array(cells, "types")?;
            let conn_el = doc.named_array(cells, "connectivity")?;
            let offsets = doc.ints(offsets_el, nc)?;
            let types = doc.ints(types_el, nc)?;
            let total = offsets.last().copied().unwrap_or(0);
            let total = usize::try_from(total).map_err(|_| {
                doc.err(
                    offsets_el.line,
                    format!("offsets: last offset {total} is negative"),
                )
            })?;
            let conn = doc.ints(conn_el, total)?;
            let mut prev = 0i64;
            for (c, (&o, &t)) in offsets.iter().zip(&types).enumerate() {
                if o < prev {
                    return Err(doc.err(
                        offsets_el.line,
                        format!(
                            "offsets: entry {c} = {o} is smaller than the previous offset {prev}"
                        ),
                    ));
                }
                if !(0..=255).contains(&t) {
                    return Err(doc.err(
                        types_el.line,
                        format!("types: entry {c} = {t} is not a VTK cell type (0..=255)"),
                    ));
                }
                if t == i64::from(VTK_VERTEX) && o - prev != 1 {
                    return Err(doc.err(
                        offsets_el.line,
                        format!("cell {c} is a VTK_VERTEX but has {} points", o - prev),
                    ));
                }
                prev = o;
            }
            for (k, &p) in conn.iter().enumerate() {
                if usize::try_from(p).map_or(true, |p| p >= n) {
                    return Err(doc.err(
                        conn_el.line,
                        format!("connectivity: entry {k} = {p} is not a point index (0..{n})"),
                    ));
                }
            }
        }
    }

    // Point data.
    let mut fields: Vec<(String, usize, Vec<f64>)> = Vec::new();
    if let Some(pd) = doc.opt_child(piece, "PointData")? {
        for arr in doc.children(pd, "DataArray") {
            let name = doc.req_attr(arr, "Name")?;
            if fields.iter().any(|(f, _, _)| f == name) {
                return Err(doc.err(arr.line, format!("two point arrays named `{name}`")));
            }
            let comps = doc.components(arr)?;
            let count = doc.count(arr, comps, n)?;
            let values = doc.f64s(arr, count)?;
            fields.push((name.to_string(), comps, values));
        }
    }
    Ok(VtuData {
        points,
        fields,
        cell_count: nc,
    })
}

// ---------------------------------------------------------------------------------
// PVD reader
// ---------------------------------------------------------------------------------

/// Parses a `.pvd` collection written by [`PvdWriter::finish`] and returns its
/// entries `(timestep, file)` in file order (`file` as written, relative to the
/// `.pvd`'s directory).
///
/// # Errors
///
/// [`ShellError::Parse`] with path `"<pvd>"` if the document is malformed, the root
/// is not `<VTKFile type="Collection">` with a `<Collection>`, or a `<DataSet>` lacks
/// a numeric `timestep` or a `file`; [`ShellError::Io`] if reading fails.
pub fn read_pvd(r: impl BufRead) -> Result<Vec<(f64, String)>> {
    let src = read_all(r, PVD_SOURCE)?;
    pvd_from_str(&src, PVD_SOURCE)
}

/// [`read_pvd`] on the file `path`; errors name the file.
///
/// # Errors
///
/// As [`read_pvd`], with [`ShellError::Io`] if the file cannot be opened.
pub fn read_pvd_file(path: impl AsRef<Path>) -> Result<Vec<(f64, String)>> {
    let path = path.as_ref();
    let file = fs::File::open(path).map_err(|e| io_error(path, &e))?;
    let name = path.display().to_string();
    let src = read_all(io::BufReader::new(file), &name)?;
    pvd_from_str(&src, &name)
}

fn pvd_from_str(src: &str, path: &str) -> Result<Vec<(f64, String)>> {
    let doc = parse_xml(src, path)?;
    let root = &doc.elems[0];
    if root.name != "VTKFile" {
        return Err(doc.err(
            root.line,
            format!("root element is <{}>, expected <VTKFile>", root.name),
        ));
    }
    let ty = doc.req_attr(root, "type")?;
    if ty != "Collection" {
        return Err(doc.err(
            root.line,
            format!("VTKFile type=\"{ty}\", expected \"Collection\""),
        ));
    }
    let coll = doc.child(root, "Collection")?;
    let mut out = Vec::new();
    for ds in doc.children(coll, "DataSet") {
        let t = doc.req_attr(ds, "timestep")?;
        let time = t
            .trim()
            .parse::<f64>()
            .map_err(|_| doc.err(ds.line, format!("timestep=\"{t}\" is not a number")))?;
        let file = doc.req_attr(ds, "file")?;
        out.push((time, file.to_string()));
    }
    Ok(out)
}

// ---------------------------------------------------------------------------------
// Tests
// ---------------------------------------------------------------------------------

#[cfg(test)]
mod tests {
    use super::*;
    use std::sync::atomic::{AtomicUsize, Ordering};

    /// A unique temporary path, removed (file or directory) on drop.
    struct TempPath(PathBuf);

    impl TempPath {
        fn new(tag: &str) -> Self {
            static COUNTER: AtomicUsize = AtomicUsize::new(0);
            let k = COUNTER.fetch_add(1, Ordering::Relaxed);
            Self(
                std::env::temp_dir().join(format!("shellsph_vtu_{}_{k}_{tag}", std::process::id())),
            )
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
        while vals.len() % 9 != 0 {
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
        assert!(text.contains(
            "<DataArray type=\"UInt8\" Name=\"types\" format=\"ascii\">\n          1 1 1\n"
        ));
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
    fn non_finite_values_are_written_as_zero() {
        let points = [[f64::NAN, f64::INFINITY, f64::NEG_INFINITY]];
        let s = [f64::NAN];
        let bytes = write_to_vec(&points, &[PointField::scalars("s", &s)]);
        let text = String::from_utf8(bytes.clone()).unwrap().to_lowercase();
        assert!(!text.contains("nan") && !text.contains("inf"));
        let back = read_vtu(&bytes[..]).unwrap();
        assert_eq!(bits(&back.points[0]), bits(&[0.0; 3]));
        assert_eq!(bits(&back.fields[0].2), bits(&[0.0]));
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
        assert!(text.contains(
            "<DataSet timestep=\"0.001\" group=\"\" part=\"0\" file=\"run_000001.vtu\"/>"
        ));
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
        let (_, m) =
            expect_parse_error(&text.replacen("          1 2 3\n", "          1 2 x\n", 1));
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
}
