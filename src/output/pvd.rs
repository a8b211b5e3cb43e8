//! ParaView collections (`.pvd`): a time series of `.vtu` snapshots.

use std::fs;
use std::path::{Path, PathBuf};

use super::text::{io_error, push_escaped, push_f64};
use super::vtu::{PointField, VtuOptions, write_vtu_file_with};
use crate::error::{Result, ShellError};

/// Writes a time series of snapshots and the ParaView collection (`.pvd`) indexing
/// them.
///
/// Frame `k` (counting from 0) goes to `dir/basename_00000k.vtu` (six digits, more
/// if needed); [`finish`](Self::finish) writes `dir/basename.pvd`, which lists every
/// frame written so far with its time. Open the `.pvd` in ParaView.
///
/// ```no_run
/// # use shellsph::output::{PointField, PvdWriter};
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
    /// e.g. seconds), and returns the path of the `.vtu` written (ASCII, vertex cells). See
    /// [`write_vtu`](super::write_vtu)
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
        self.write_frame_with(time, points, fields, &VtuOptions::default())
    }

    /// [`write_frame`](Self::write_frame) with the number format and surface cells of
    /// `options` (see [`write_vtu_with`](super::write_vtu_with)).
    ///
    /// # Errors
    ///
    /// As [`write_frame`](Self::write_frame); also [`ShellError::Io`] if a triangle
    /// refers to a point that does not exist.
    pub fn write_frame_with(
        &mut self,
        time: f64,
        points: &[[f64; 3]],
        fields: &[PointField<'_>],
        options: &VtuOptions<'_>,
    ) -> Result<PathBuf> {
        if !time.is_finite() {
            return Err(ShellError::InvalidParameter {
                name: "time",
                value: time,
                reason: "frame times must be finite",
            });
        }
        if let Some(&(last, _)) = self.frames.last()
            && time < last
        {
            return Err(ShellError::InvalidParameter {
                name: "time",
                value: time,
                reason: "frame times must not decrease",
            });
        }
        let file = format!("{}_{:06}.vtu", self.basename, self.frames.len());
        let path = self.dir.join(&file);
        write_vtu_file_with(&path, points, fields, options)?;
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
