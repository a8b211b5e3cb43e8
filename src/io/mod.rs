//! Output: particle snapshots for ParaView, probe time series and (feature `plot`)
//! pictures of the deformed shape.
//!
//! # What is written
//!
//! * [`vtu`] — one snapshot of the particle set as a VTK XML *UnstructuredGrid*
//!   (`.vtu`, version 0.1, ASCII). Every particle is a point carrying one
//!   `VTK_VERTEX` cell, so ParaView shows it without any filter. Per-point data
//!   (displacement, velocity, stress resultants, ...) are `Float64` point arrays,
//!   written with the shortest decimal representation that parses back to the
//!   **bit-identical** `f64`. Non-finite values are written as `0` (ParaView's
//!   ASCII reader rejects `nan`/`inf`); see [`vtu::write_vtu`].
//! * [`vtu::PvdWriter`] — a series of `.vtu` frames plus a ParaView collection
//!   file (`.pvd`) that maps each frame to its simulated time, so the time slider
//!   in ParaView shows the physical time.
//! * [`csv`] — probe time series (time, displacement of a particle, energy, ...)
//!   as comma-separated values with a header line, again with round-trip
//!   precision.
//! * [`svg`] (cargo feature `plot`) — a picture of the deformed shell: an orthographic
//!   projection of the reference particles (grey) and the deformed ones coloured by
//!   displacement magnitude, with a colour bar and an optional magnification; see
//!   [`svg::render_deformed_svg`].
//!
//! The library works in consistent units and so does this module: values are
//! written exactly as given (with SI input: metres, seconds, pascals, newtons).
//!
//! Readers ([`vtu::read_vtu`], [`vtu::read_pvd`], [`csv::read_csv`]) parse back
//! what the writers produce and validate it; they are used by the tests and are
//! public for users who want to check or post-process output in Rust. They are not
//! general-purpose VTK or CSV parsers.
//!
//! # Opening the output in ParaView
//!
//! 1. *File → Open* the `.pvd` file (not the individual `.vtu` files) and press
//!    *Apply*; the time slider then steps through the frames at their simulated
//!    times.
//! 2. Particles are points, so switch the representation from *Surface* to
//!    **Point Gaussian** (set *Gaussian Radius* to about half the particle
//!    spacing), or use the **Glyph** filter (sphere glyphs scaled by a scalar,
//!    or arrow glyphs oriented by a vector field such as the normal or velocity).
//! 3. Colour by any point array; 3-component arrays can be shown by magnitude or
//!    component, and *Warp By Vector* on a displacement array shows the deformed
//!    shape relative to the positions written.
//!
//! # Example
//!
//! ```no_run
//! use shellsph::io::{PointField, PvdWriter};
//!
//! # fn main() -> shellsph::Result<()> {
//! let points = vec![[0.0, 0.0, 0.0], [1.0, 0.0, 0.0]];
//! let thickness = vec![0.01, 0.01];
//! let velocity = vec![[0.0, 0.0, 1.0], [0.0, 0.0, -1.0]];
//! let mut pvd = PvdWriter::new("out", "plate")?;
//! pvd.write_frame(
//!     0.0,
//!     &points,
//!     &[
//!         PointField::scalars("thickness", &thickness),
//!         PointField::vectors("velocity", &velocity),
//!     ],
//! )?;
//! pvd.finish()?; // writes out/plate.pvd
//! # Ok(())
//! # }
//! ```

pub mod csv;
#[cfg(feature = "plot")]
pub mod svg;
pub mod vtu;

pub use csv::{CsvWriter, read_csv, read_csv_file};
#[cfg(feature = "plot")]
pub use svg::{ShapeView, render_deformed_svg, write_deformed_svg};
pub use vtu::{
    PointField, PvdWriter, VtuData, read_pvd, read_pvd_file, read_vtu, read_vtu_file, write_vtu,
    write_vtu_file,
};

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
