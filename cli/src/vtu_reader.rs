//! Reads back the `.vtu` and `.pvd` files that `shellsph::output` writes: used by the
//! `profile` command and, through `#[path]`, by the library's VTU tests.
//!
//! A small hand-written XML scanner that accepts what the writer writes (and reasonable
//! variations of it: attribute order, whitespace, comments, other value layouts) and
//! validates it. It does not support binary, appended or compressed data, multiple
//! pieces, DOCTYPE or CDATA. Not part of the library.
#![allow(dead_code)]

use std::fs;
use std::io::{self, BufRead, Read};
use std::path::Path;

use shellsph::{Result, ShellError};

/// `VTK_VERTEX`, the VTK cell type of a single point.
const VTK_VERTEX: u8 = 1;

/// Path used in errors of [`read_vtu`].
const VTU_SOURCE: &str = "<vtu>";
/// Path used in errors of [`read_pvd`].
const PVD_SOURCE: &str = "<pvd>";

fn io_error(path: &Path, e: &std::io::Error) -> ShellError {
    ShellError::Io {
        path: path.display().to_string(),
        message: e.to_string(),
    }
}

fn parse_error(path: &str, line: usize, message: impl Into<String>) -> ShellError {
    ShellError::Parse {
        path: path.to_string(),
        line,
        message: message.into(),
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
    /// [`shellsph::output::write_vtu`]).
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

/// Parses a `.vtu` produced by [`shellsph::output::write_vtu`] (or any single-piece ASCII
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

/// Parses a `.pvd` collection written by [`shellsph::output::PvdWriter::finish`] and returns its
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
