//! A simulation as a ParaView time series, one call per frame.

use std::path::{Path, PathBuf};

use super::fields::ShellFields;
use super::pvd::PvdWriter;
use super::vtu::{VtuFormat, VtuOptions};
use crate::error::Result;
use crate::solve::Simulation;

/// Writes whole frames of a [`Simulation`]: the current positions, every
/// [`ShellFields`] array, and the surface triangles where the particles came with them
/// ([`Simulation::triangles`]); the `.pvd` index is rewritten after every frame, so a run
/// that stops early still leaves a series ParaView opens.
///
/// ```no_run
/// use shellsph::output::SeriesWriter;
/// use shellsph::prelude::*;
/// # fn main() -> shellsph::Result<()> {
/// let plate = shellsph::model::rectangle(1.0, 1.0, 10, 10)?;
/// let mut sim = SimulationBuilder::new()
///     .particles(plate)
///     .thickness(0.01)
///     .material(
///         SaintVenantKirchhoff::builder()
///             .youngs_modulus(2.0e11)
///             .poisson_ratio(0.3)
///             .density(7800.0)
///             .build()?,
///     )
///     .build()?;
/// let mut out = SeriesWriter::new("out", "plate")?;
/// for _ in 0..10 {
///     sim.run_steps(100)?;
///     out.write(&sim)?; // out/plate_00000k.vtu, out/plate.pvd
/// }
/// # Ok(())
/// # }
/// ```
#[derive(Debug, Clone)]
pub struct SeriesWriter {
    pvd: PvdWriter,
    format: VtuFormat,
}

impl SeriesWriter {
    /// A series `dir/basename_00000k.vtu` with the index `dir/basename.pvd`; `dir` is
    /// created if missing. ASCII numbers; see [`Self::format`].
    ///
    /// # Errors
    ///
    /// As [`PvdWriter::new`].
    pub fn new(dir: impl AsRef<Path>, basename: &str) -> Result<Self> {
        Ok(Self {
            pvd: PvdWriter::new(dir, basename)?,
            format: VtuFormat::default(),
        })
    }

    /// The same writer with number format `format` for the frames still to come.
    #[must_use]
    pub fn format(mut self, format: VtuFormat) -> Self {
        self.format = format;
        self
    }

    /// Writes a frame at the simulated time [`Simulation::time`] and returns its path.
    ///
    /// # Errors
    ///
    /// As [`Self::write_at`].
    pub fn write(&mut self, sim: &Simulation) -> Result<PathBuf> {
        self.write_at(sim.time(), sim)
    }

    /// Writes a frame under the key `key` (the time slider's value: a time, or the load
    /// factor of a quasi-static level) and returns its path.
    ///
    /// # Errors
    ///
    /// As [`PvdWriter::write_frame`] (keys must be finite and must not decrease) and
    /// [`PvdWriter::finish`].
    pub fn write_at(&mut self, key: f64, sim: &Simulation) -> Result<PathBuf> {
        let fields = ShellFields::of(sim);
        let points: Vec<[f64; 3]> = sim.positions().iter().map(|x| [x.x, x.y, x.z]).collect();
        let options = VtuOptions::new()
            .format(self.format)
            .triangles(sim.triangles());
        let path = self
            .pvd
            .write_frame_with(key, &points, &fields.point_fields(), &options)?;
        self.pvd.finish()?;
        Ok(path)
    }

    /// The collection file, `dir/basename.pvd`.
    pub fn pvd_path(&self) -> PathBuf {
        self.pvd.pvd_path()
    }

    /// The frames written so far: `(key, file name relative to the directory)`.
    pub fn frames(&self) -> &[(f64, String)] {
        self.pvd.frames()
    }
}
