//! Number formatting and error helpers shared by the writers.

use std::fmt::Write as _;
use std::path::Path;

use crate::error::ShellError;

/// Appends `v` to `buf` in a decimal form that parses back (with Rust's `str::parse`
/// or C's `strtod`) to the bit-identical value, including `-0`. Plain notation is
/// used for moderate magnitudes, exponent notation otherwise. `v` must be finite.
pub(crate) fn push_f64(buf: &mut String, v: f64) {
    debug_assert!(v.is_finite());
    let a = v.abs();
    // Both `{}` and `{:e}` print the shortest round-trip digits; `{}` never uses an
    // exponent, so it is only chosen where it stays short.
    if a == 0.0 || (1e-5..1e16).contains(&a) {
        let _ = write!(buf, "{v}");
    } else {
        let _ = write!(buf, "{v:e}");
    }
}

/// Maps an operating-system error on `path` to [`ShellError::Io`].
pub(crate) fn io_error(path: &Path, e: &std::io::Error) -> ShellError {
    ShellError::Io {
        path: path.display().to_string(),
        message: e.to_string(),
    }
}

/// Builds a [`ShellError::Parse`].
pub(crate) fn parse_error(path: &str, line: usize, message: impl Into<String>) -> ShellError {
    ShellError::Parse {
        path: path.to_string(),
        line,
        message: message.into(),
    }
}

/// Appends `s` with XML special characters escaped.
pub(crate) fn push_escaped(buf: &mut String, s: &str) {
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
