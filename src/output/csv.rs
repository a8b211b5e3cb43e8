//! Comma-separated probe time series.
//!
//! A file starts with one header line of column names, followed by one line per
//! [`CsvWriter::row`] call with one number per column, e.g.
//!
//! ```text
//! t,u_z(tip),kinetic energy
//! 0,0,0
//! 0.001,-1.2345678901234567e-7,3.5e-9
//! ```
//!
//! Finite numbers are written with the shortest decimal form that parses back to the
//! bit-identical `f64` (`-0` included). Non-finite values are written as `NaN`,
//! `inf` and `-inf`, which Rust, NumPy, pandas and spreadsheet programs read back.
//! Column names containing a comma, a double quote or leading/trailing whitespace
//! are quoted as in RFC 4180. Lines end with `\n`.

use std::fs;
use std::io::{self, BufRead, BufWriter, Write};
use std::path::{Path, PathBuf};

use super::text::{io_error, parse_error, push_f64};
use crate::error::Result;
use crate::error::ShellError;

/// Path used in errors of [`read_csv`].
const CSV_SOURCE: &str = "<csv>";

/// Writes a probe time series as CSV with a fixed set of columns.
///
/// Output is buffered: call [`flush`](Self::flush) to make rows visible to other
/// programs while a run goes on, and once at the end to see write errors (dropping
/// the writer flushes too, but silently ignores errors).
///
/// ```no_run
/// # use shellsph::output::CsvWriter;
/// # fn main() -> shellsph::Result<()> {
/// let mut csv = CsvWriter::create("tip.csv", &["t", "u_z"])?;
/// csv.row(&[0.0, 0.0])?;
/// csv.row(&[1e-3, -2.5e-6])?;
/// csv.flush()?;
/// # Ok(())
/// # }
/// ```
#[derive(Debug)]
pub struct CsvWriter {
    out: BufWriter<fs::File>,
    path: PathBuf,
    columns: usize,
    rows: usize,
    line: String,
}

impl CsvWriter {
    /// Creates (or truncates) the file `path` and writes the header line.
    ///
    /// # Errors
    ///
    /// [`ShellError::InvalidParameter`] with `name = "header"` if `header` is empty
    /// (`value = 0`) or a column name is empty or contains a line break (`value` =
    /// index of that column); [`ShellError::Io`] if the file cannot be written.
    pub fn create(path: impl AsRef<Path>, header: &[&str]) -> Result<Self> {
        let path = path.as_ref();
        if header.is_empty() {
            return Err(ShellError::InvalidParameter {
                name: "header",
                value: 0.0,
                reason: "a CSV file needs at least one column",
            });
        }
        let mut line = String::new();
        for (i, name) in header.iter().enumerate() {
            if name.is_empty() || name.contains(['\n', '\r']) {
                return Err(ShellError::InvalidParameter {
                    name: "header",
                    value: i as f64,
                    reason: "CSV column names must be non-empty and free of line breaks",
                });
            }
            if i > 0 {
                line.push(',');
            }
            if name.contains([',', '"']) || name.trim() != *name {
                line.push('"');
                line.push_str(&name.replace('"', "\"\""));
                line.push('"');
            } else {
                line.push_str(name);
            }
        }
        line.push('\n');
        let file = fs::File::create(path).map_err(|e| io_error(path, &e))?;
        let mut out = BufWriter::new(file);
        out.write_all(line.as_bytes())
            .map_err(|e| io_error(path, &e))?;
        line.clear();
        Ok(Self {
            out,
            path: path.to_path_buf(),
            columns: header.len(),
            rows: 0,
            line,
        })
    }

    /// Appends one row; `values` must have one entry per header column.
    ///
    /// # Errors
    ///
    /// [`ShellError::InvalidParameter`] with `name = "row length"` and `value` = the
    /// number of values given if it differs from the number of columns (nothing is
    /// written then); [`ShellError::Io`] if writing fails.
    pub fn row(&mut self, values: &[f64]) -> Result<()> {
        if values.len() != self.columns {
            return Err(ShellError::InvalidParameter {
                name: "row length",
                value: values.len() as f64,
                reason: "must equal the number of CSV header columns",
            });
        }
        self.line.clear();
        for (i, &v) in values.iter().enumerate() {
            if i > 0 {
                self.line.push(',');
            }
            if v.is_finite() {
                push_f64(&mut self.line, v);
            } else if v.is_nan() {
                self.line.push_str("NaN");
            } else if v > 0.0 {
                self.line.push_str("inf");
            } else {
                self.line.push_str("-inf");
            }
        }
        self.line.push('\n');
        self.out
            .write_all(self.line.as_bytes())
            .map_err(|e| io_error(&self.path, &e))?;
        self.rows += 1;
        Ok(())
    }

    /// Writes buffered rows to the file.
    ///
    /// # Errors
    ///
    /// [`ShellError::Io`] if writing fails.
    pub fn flush(&mut self) -> Result<()> {
        self.out.flush().map_err(|e| io_error(&self.path, &e))
    }

    /// Number of columns (the header length).
    pub fn columns(&self) -> usize {
        self.columns
    }

    /// Number of rows written so far (header excluded).
    pub fn rows(&self) -> usize {
        self.rows
    }

    /// The file being written.
    pub fn path(&self) -> &Path {
        &self.path
    }
}

/// Splits a header line into column names (RFC 4180 quoting, unquoted names trimmed).
fn split_header(line: &str) -> std::result::Result<Vec<String>, String> {
    let mut names = Vec::new();
    let mut chars = line.chars().peekable();
    loop {
        // One field.
        while chars.peek().is_some_and(|c| *c == ' ' || *c == '\t') {
            chars.next();
        }
        let mut name = String::new();
        if chars.peek() == Some(&'"') {
            chars.next();
            loop {
                match chars.next() {
                    None => return Err("unterminated quoted column name".into()),
                    Some('"') if chars.peek() == Some(&'"') => {
                        chars.next();
                        name.push('"');
                    }
                    Some('"') => break,
                    Some(c) => name.push(c),
                }
            }
            while chars.peek().is_some_and(|c| *c == ' ' || *c == '\t') {
                chars.next();
            }
            match chars.next() {
                None => {
                    names.push(name);
                    return Ok(names);
                }
                Some(',') => names.push(name),
                Some(c) => return Err(format!("unexpected `{c}` after a quoted column name")),
            }
        } else {
            loop {
                match chars.next() {
                    None => {
                        names.push(name.trim().to_string());
                        return Ok(names);
                    }
                    Some(',') => break,
                    Some('"') => return Err("stray `\"` in an unquoted column name".into()),
                    Some(c) => name.push(c),
                }
            }
            names.push(name.trim().to_string());
        }
    }
}

/// Parses a CSV file as written by [`CsvWriter`]: a header line and rows of numbers.
/// Blank lines are skipped, `\r\n` line ends accepted, values may be surrounded by
/// spaces; `NaN`, `inf` and `-inf` are accepted.
///
/// # Errors
///
/// [`ShellError::Parse`] with path `"<csv>"` and the 1-based line if the input is
/// empty, the header is malformed, a value is not a number or a row has a different
/// number of values than the header; [`ShellError::Io`] if reading fails.
pub fn read_csv(r: impl BufRead) -> Result<(Vec<String>, Vec<Vec<f64>>)> {
    csv_from_reader(r, CSV_SOURCE)
}

/// [`read_csv`] on the file `path`; errors name the file.
///
/// # Errors
///
/// As [`read_csv`], with [`ShellError::Io`] if the file cannot be opened.
pub fn read_csv_file(path: impl AsRef<Path>) -> Result<(Vec<String>, Vec<Vec<f64>>)> {
    let path = path.as_ref();
    let file = fs::File::open(path).map_err(|e| io_error(path, &e))?;
    csv_from_reader(io::BufReader::new(file), &path.display().to_string())
}

fn csv_from_reader(mut r: impl BufRead, path: &str) -> Result<(Vec<String>, Vec<Vec<f64>>)> {
    let mut header: Option<Vec<String>> = None;
    let mut rows = Vec::new();
    let mut buf = Vec::new();
    let mut line_no = 0usize;
    loop {
        buf.clear();
        let n = r.read_until(b'\n', &mut buf).map_err(|e| ShellError::Io {
            path: path.to_string(),
            message: e.to_string(),
        })?;
        if n == 0 {
            break;
        }
        line_no += 1;
        let line = std::str::from_utf8(&buf)
            .map_err(|_| parse_error(path, line_no, "line is not valid UTF-8"))?;
        let line = line.strip_suffix('\n').unwrap_or(line);
        let line = line.strip_suffix('\r').unwrap_or(line);
        let Some(names) = &header else {
            let names = split_header(line).map_err(|m| parse_error(path, line_no, m))?;
            header = Some(names);
            continue;
        };
        if line.trim().is_empty() {
            continue;
        }
        let mut row = Vec::with_capacity(names.len());
        for (k, tok) in line.split(',').enumerate() {
            let tok = tok.trim();
            let v = tok.parse::<f64>().map_err(|_| {
                parse_error(
                    path,
                    line_no,
                    format!(
                        "column {} (`{}`): `{tok}` is not a number",
                        k + 1,
                        names.get(k).map_or("?", |s| s.as_str())
                    ),
                )
            })?;
            row.push(v);
        }
        if row.len() != names.len() {
            return Err(parse_error(
                path,
                line_no,
                format!(
                    "row has {} values, the header has {} columns",
                    row.len(),
                    names.len()
                ),
            ));
        }
        rows.push(row);
    }
    match header {
        Some(names) => Ok((names, rows)),
        None => Err(parse_error(path, 1, "empty input: missing header line")),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::sync::atomic::{AtomicUsize, Ordering};

    /// A unique temporary file path, removed on drop.
    struct TempFile(PathBuf);

    impl TempFile {
        fn new(tag: &str) -> Self {
            static COUNTER: AtomicUsize = AtomicUsize::new(0);
            let k = COUNTER.fetch_add(1, Ordering::Relaxed);
            Self(
                std::env::temp_dir().join(format!("shellsph_csv_{}_{k}_{tag}", std::process::id())),
            )
        }
    }

    impl Drop for TempFile {
        fn drop(&mut self) {
            let _ = fs::remove_file(&self.0);
        }
    }

    #[test]
    fn round_trip_is_bit_identical() {
        let tmp = TempFile::new("probe.csv");
        let header = ["t", "u_z(tip), m", "say \"hi\"", " padded "];
        let rows = vec![
            vec![0.0, -0.0, 1.0, -1.0],
            vec![1e-3, 5e-324, f64::MAX, f64::MIN_POSITIVE],
            vec![
                1.0 / 3.0,
                -1.234_567_890_123_456_7e-200,
                1e16,
                9_999_999_999_999_998.0,
            ],
            vec![
                f64::NAN,
                f64::INFINITY,
                f64::NEG_INFINITY,
                std::f64::consts::E,
            ],
        ];
        let mut w = CsvWriter::create(&tmp.0, &header).unwrap();
        assert_eq!(w.columns(), 4);
        for r in &rows {
            w.row(r).unwrap();
        }
        assert_eq!(w.rows(), rows.len());
        assert_eq!(w.path(), tmp.0.as_path());
        w.flush().unwrap();
        drop(w);

        let text = fs::read_to_string(&tmp.0).unwrap();
        assert!(text.starts_with("t,\"u_z(tip), m\",\"say \"\"hi\"\"\",\" padded \"\n0,-0,1,-1\n"));
        let (names, back) = read_csv_file(&tmp.0).unwrap();
        assert_eq!(names, header);
        assert_eq!(back.len(), rows.len());
        for (a, b) in rows.iter().zip(&back) {
            let a: Vec<u64> = a.iter().map(|v| v.to_bits()).collect();
            let b: Vec<u64> = b.iter().map(|v| v.to_bits()).collect();
            assert_eq!(a.len(), b.len());
            for (x, y) in a.iter().zip(&b) {
                // NaN payloads are not preserved, only NaN-ness.
                let (fx, fy) = (f64::from_bits(*x), f64::from_bits(*y));
                assert!(x == y || (fx.is_nan() && fy.is_nan()), "{fx} vs {fy}");
            }
        }
    }

    #[test]
    fn wrong_row_length_is_an_error() {
        let tmp = TempFile::new("short.csv");
        let mut w = CsvWriter::create(&tmp.0, &["a", "b"]).unwrap();
        w.row(&[1.0, 2.0]).unwrap();
        for bad in [&[][..], &[1.0][..], &[1.0, 2.0, 3.0][..]] {
            match w.row(bad) {
                Err(ShellError::InvalidParameter { name, value, .. }) => {
                    assert_eq!(name, "row length");
                    assert_eq!(value, bad.len() as f64);
                }
                other => panic!("{other:?}"),
            }
        }
        w.row(&[3.0, 4.0]).unwrap();
        w.flush().unwrap();
        let (_, rows) = read_csv_file(&tmp.0).unwrap();
        assert_eq!(rows, vec![vec![1.0, 2.0], vec![3.0, 4.0]]);
    }

    #[test]
    fn bad_headers_are_rejected() {
        let tmp = TempFile::new("hdr.csv");
        for bad in [&[][..], &["a", ""][..], &["a\nb"][..], &["x", "y\r"][..]] {
            assert!(
                matches!(
                    CsvWriter::create(&tmp.0, bad),
                    Err(ShellError::InvalidParameter { name: "header", .. })
                ),
                "{bad:?}"
            );
        }
        let dir = TempFile::new("missing_dir");
        assert!(matches!(
            CsvWriter::create(dir.0.join("x.csv"), &["a"]),
            Err(ShellError::Io { .. })
        ));
    }

    #[test]
    fn malformed_csv_is_an_error() {
        let ok = "a, b\r\n1, 2\r\n\n3,4\n";
        let (names, rows) = read_csv(ok.as_bytes()).unwrap();
        assert_eq!(names, ["a", "b"]);
        assert_eq!(rows, vec![vec![1.0, 2.0], vec![3.0, 4.0]]);
        for (bad, want_line) in [
            ("", 1),
            ("a,b\n1\n", 2),
            ("a,b\n1,2,3\n", 2),
            ("a,b\n1,2\n1,x\n", 3),
            ("a,b\n1,,\n", 2),
            ("a,\"b\n", 1),
            ("a,\"b\"c\n", 1),
            ("a,b\"\n", 1),
            ("a\n\u{ff}\n", 2),
        ] {
            match read_csv(bad.as_bytes()) {
                Err(ShellError::Parse { path, line, .. }) => {
                    assert_eq!(path, "<csv>");
                    assert_eq!(line, want_line, "{bad:?}");
                }
                other => panic!("{bad:?}: {other:?}"),
            }
        }
        let mut invalid = b"a\n1".to_vec();
        invalid.push(0xff);
        assert!(matches!(
            read_csv(&invalid[..]),
            Err(ShellError::Parse { line: 2, .. })
        ));
    }
}
