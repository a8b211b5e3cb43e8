//! Checks made before anything runs: the scene's resource budgets (`[limits]`), the
//! static validation of names, probes, expectations and run control, and capped reads
//! of input files. An untrusted scene file can exhaust neither memory, time nor disk, and
//! no mistake is found only after the run.

use std::path::Path;

use serde::Deserialize;

use super::schema::{GeometrySpec, Measure, ProbeQuantity, RunSpec, Scene};
use crate::error::{Result, ShellError};
use crate::solve::Simulation;

/// Resource budgets of a scene, so that an untrusted scene file cannot exhaust memory,
/// time or disk. Each is checked against an estimate *before* the resource is used; raise
/// one in the scene's `[limits]` table when a large run is intended.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct LimitsSpec {
    /// Largest number of particles, estimated from the geometry before it is generated.
    /// Default 1,000,000.
    pub max_particles: u64,
    /// Largest number of steps: `end_time / Δt` of a dynamic run, `levels ×
    /// max_steps_per_level` of a quasi-static one. Default 100,000,000.
    pub max_steps: u64,
    /// Largest number of VTU frames the runner writes. Default 1,000.
    pub max_frames: u64,
    /// Largest total output the runner writes \[bytes\] (frames, estimated from the size
    /// of the first, plus probe CSVs). Default 2 GiB.
    pub max_output_bytes: u64,
    /// Largest input file read (the scene file itself and an OBJ mesh) \[bytes\]; only
    /// regular files are read. Default 256 MiB.
    pub max_input_bytes: u64,
    /// Largest number of probe values a run records (`probes × records`), each streamed to
    /// the probe's CSV by the runner (about 25 bytes a value; memory keeps at most
    /// [`super::MAX_KEPT_RECORDS`] per probe). Default 20,000,000 (about 500 MB of CSV).
    pub max_probe_values: u64,
}

/// Largest scene file [`Scene::from_file`] reads \[bytes\] (the file's own `[limits]` are not
/// known before it is read): 256 MiB.
pub const MAX_SCENE_FILE_BYTES: u64 = 256 << 20;

impl Default for LimitsSpec {
    fn default() -> Self {
        Self {
            max_particles: 1_000_000,
            max_steps: 100_000_000,
            max_frames: 1_000,
            max_output_bytes: 2 << 30,
            max_input_bytes: MAX_SCENE_FILE_BYTES,
            max_probe_values: 20_000_000,
        }
    }
}

/// `Err(ShellError::ResourceLimit)` when `estimate > limit`.
pub(super) fn within(
    what: &'static str,
    estimate: f64,
    limit: u64,
    field: &'static str,
) -> Result<()> {
    if estimate.is_nan() || estimate > limit as f64 {
        Err(ShellError::ResourceLimit {
            what,
            estimate,
            limit,
            field,
        })
    } else {
        Ok(())
    }
}

/// Longest accepted scene or probe name \[characters\].
const MAX_NAME: usize = 100;

impl Scene {
    /// Everything that can be checked without building the model, so that no mistake is
    /// found only after the run (called by [`Self::from_toml_str`]): the scene name is a
    /// plain file name (it names output files), probe names are non-empty, unique and
    /// stay unique as file names, each probe has exactly one finite locator,
    /// expectations name existing probes, with finite references and tolerances and a
    /// load level that is on the path, run parameters are finite, and the particle
    /// estimate is within `[limits]`.
    pub fn validate(&self) -> Result<()> {
        let bad = |name: &'static str, value: f64, reason: &'static str| {
            Err(ShellError::InvalidParameter {
                name,
                value,
                reason,
            })
        };
        if !valid_file_stem(&self.name) {
            return bad(
                "name",
                f64::NAN,
                "must be 1-100 characters of A-Z a-z 0-9 _ - . not starting with `.` \
                 (it names the output files)",
            );
        }
        let mut stems = std::collections::BTreeSet::new();
        for p in &self.probe {
            if p.name.is_empty() || p.name.chars().count() > MAX_NAME {
                return bad("probe.name", f64::NAN, "must be 1-100 characters");
            }
            if !stems.insert(probe_file_stem(&p.name)) {
                return bad(
                    "probe.name",
                    f64::NAN,
                    "two probes have the same name, or names that give the same file name \
                     (characters other than A-Z a-z 0-9 - _ become `_`, case is ignored)",
                );
            }
            let locators = [p.particle.is_some(), p.set.is_some(), p.nearest.is_some()];
            if locators.iter().filter(|&&b| b).count() != 1 {
                return bad(
                    "probe",
                    f64::NAN,
                    "needs exactly one of `particle`, `set`, `nearest`",
                );
            }
            for v in p.nearest.iter().chain(p.point.iter()).flatten() {
                if !v.is_finite() {
                    return bad("probe nearest/point", *v, "coordinates must be finite");
                }
            }
            if !p.scale.is_finite() {
                return bad("probe.scale", p.scale, "must be finite");
            }
            if !matches!(p.component.as_str(), "x" | "y" | "z" | "norm") {
                return bad(
                    "probe component (x | y | z | norm)",
                    f64::NAN,
                    "unknown name",
                );
            }
            if p.quantity == ProbeQuantity::DistanceTo && p.point.is_none() {
                return bad("probe point", f64::NAN, "distance_to needs `point`");
            }
        }
        let levels: &[f64] = match &self.run {
            RunSpec::Dynamic { end_time } => {
                if !(end_time.is_finite() && *end_time > 0.0) {
                    return bad("end_time", *end_time, "must be finite and > 0");
                }
                &[]
            }
            RunSpec::QuasiStatic { levels, .. } => {
                if levels.is_empty() {
                    return bad("levels", f64::NAN, "needs at least one load level");
                }
                if let Some(&l) = levels.iter().find(|l| !l.is_finite()) {
                    return bad("levels", l, "load levels must be finite");
                }
                levels
            }
        };
        for e in &self.expect {
            if !self.probe.iter().any(|p| p.name == e.probe) {
                return bad("expect.probe", f64::NAN, "names no probe of the scene");
            }
            if !e.reference.is_finite() {
                return bad("expect.reference", e.reference, "must be finite");
            }
            if !(e.tolerance.is_finite() && e.tolerance >= 0.0) {
                return bad("expect.tolerance", e.tolerance, "must be finite and >= 0");
            }
            if !e.absolute && e.reference == 0.0 {
                return bad(
                    "expect.reference",
                    0.0,
                    "a relative tolerance needs a non-zero reference (set `absolute = true`)",
                );
            }
            match (&self.run, e.at_load_factor, e.measure) {
                (RunSpec::Dynamic { .. }, Some(l), _) => {
                    return bad("expect.at_load_factor", l, "only for quasi-static runs");
                }
                (RunSpec::QuasiStatic { .. }, _, Measure::Frequency) => {
                    return bad("expect.measure", f64::NAN, "frequency needs a dynamic run");
                }
                (RunSpec::QuasiStatic { .. }, Some(l), _)
                    if !levels
                        .iter()
                        .any(|&v| (v - l).abs() <= 1e-12 * l.abs().max(1.0)) =>
                {
                    return bad("expect.at_load_factor", l, "is not one of the run's levels");
                }
                _ => {}
            }
        }
        within(
            "particles",
            self.particle_estimate()?,
            self.limits.max_particles,
            "max_particles",
        )?;
        if let RunSpec::QuasiStatic { .. } = &self.run {
            let q = self.quasi_static_params()?;
            within(
                "steps",
                levels.len() as f64 * q.max_steps_per_level as f64,
                self.limits.max_steps,
                "max_steps",
            )?;
        }
        Ok(())
    }

    /// An upper estimate of the number of particles `[geometry]` generates, computed
    /// without generating them.
    pub fn particle_estimate(&self) -> Result<f64> {
        use GeometrySpec as G;
        let grid = |a: Option<usize>, b: Option<usize>| match (a, b) {
            (Some(a), Some(b)) => Some((a as f64 + 1.0) * (b as f64 + 1.0)),
            _ => None,
        };
        // (length_a / s + 2)(length_b / s + 2): a grid of spacing s over a × b
        let by_spacing = |a: f64, b: f64, s: Option<f64>| {
            let s = s.unwrap_or(f64::NAN);
            (a.abs() / s + 2.0) * (b.abs() / s + 2.0)
        };
        let e = match &self.geometry {
            G::Rectangle {
                lx,
                ly,
                nx,
                ny,
                spacing,
            } => grid(*nx, *ny).unwrap_or_else(|| by_spacing(*lx, *ly, *spacing)),
            G::CylindricalPanel {
                radius,
                length,
                theta0,
                theta1,
                n_axial,
                n_arc,
                spacing,
            } => grid(*n_axial, *n_arc)
                .unwrap_or_else(|| by_spacing(*length, radius * (theta1 - theta0), *spacing)),
            G::Cylinder {
                n_axial, n_circ, ..
            } => (*n_axial as f64 + 1.0) * (*n_circ as f64 + 1.0),
            G::SphericalZone {
                radius,
                phi0,
                phi1,
                lon0,
                lon1,
                n_lat,
                n_lon,
                spacing,
            } => grid(*n_lat, *n_lon).unwrap_or_else(|| {
                by_spacing(radius * (phi1 - phi0), radius * (lon1 - lon0), *spacing)
            }),
            G::Annulus {
                r0,
                r1,
                angle0,
                angle1,
                n_radial,
                n_angle,
                spacing,
            } => grid(*n_radial, *n_angle).unwrap_or_else(|| {
                by_spacing(
                    r1 - r0,
                    r0.abs().max(r1.abs()) * (angle1 - angle0),
                    *spacing,
                )
            }),
            G::TwistedStrip {
                length,
                width,
                n_len,
                n_width,
                spacing,
                ..
            } => grid(*n_len, *n_width).unwrap_or_else(|| by_spacing(*length, *width, *spacing)),
            G::Mesh { vertices, .. } => vertices.len() as f64,
            // bounded by the size cap of the read; counted once read (see `cloud`)
            G::Obj { .. } => 0.0,
        };
        // a NaN from bad dimensions is left to the generator's own, more precise error
        Ok(if e.is_nan() { 0.0 } else { e })
    }

    /// Check the step, frame and probe-record budgets of a built simulation before the
    /// run (the runner calls this before it writes anything).
    pub fn check_run_budget(&self, sim: &Simulation) -> Result<()> {
        let steps = match &self.run {
            RunSpec::Dynamic { end_time } => (end_time / sim.time_step()).ceil(),
            RunSpec::QuasiStatic { levels, .. } => {
                levels.len() as f64 * self.quasi_static_params()?.max_steps_per_level as f64
            }
        };
        within("steps", steps, self.limits.max_steps, "max_steps")?;
        let (frames, records) = match &self.run {
            RunSpec::Dynamic { .. } => (
                match self.output.vtu_every {
                    0 => 2.0,
                    k => (steps / k as f64).floor() + 2.0,
                },
                (steps / self.output.probe_every.max(1) as f64).floor() + 1.0,
            ),
            RunSpec::QuasiStatic { levels, .. } => (
                if self.output.vtu_per_level {
                    levels.len() as f64 + 1.0
                } else {
                    0.0
                },
                levels.len() as f64,
            ),
        };
        within("frames", frames, self.limits.max_frames, "max_frames")?;
        within(
            "probe values",
            records * self.probe.len() as f64,
            self.limits.max_probe_values,
            "max_probe_values",
        )
    }

    /// The VTU frames the runner will write \[-\] (see [`Self::check_run_budget`]).
    pub fn planned_frames(&self, sim: &Simulation) -> f64 {
        match &self.run {
            RunSpec::Dynamic { end_time } => match self.output.vtu_every {
                0 => 2.0,
                k => ((end_time / sim.time_step()).ceil() / k as f64).floor() + 2.0,
            },
            RunSpec::QuasiStatic { levels, .. } => {
                if self.output.vtu_per_level {
                    levels.len() as f64 + 1.0
                } else {
                    0.0
                }
            }
        }
    }

    /// Check the output budget from the size of the first frame \[bytes\].
    pub fn check_output_budget(&self, sim: &Simulation, first_frame_bytes: u64) -> Result<()> {
        let frames = self.planned_frames(sim);
        within(
            "output bytes",
            frames * first_frame_bytes as f64,
            self.limits.max_output_bytes,
            "max_output_bytes",
        )
    }
}

/// Whether `s` is a plain file name stem: 1-100 characters of `A-Z a-z 0-9 _ - .`, not
/// starting with `.` (so never `.`, `..` or a hidden file, never a path).
pub fn valid_file_stem(s: &str) -> bool {
    !s.is_empty()
        && s.chars().count() <= MAX_NAME
        && !s.starts_with('.')
        && s.chars()
            .all(|c| c.is_ascii_alphanumeric() || matches!(c, '_' | '-' | '.'))
}

/// The file stem the runner gives a probe's CSV and SVG: characters other than
/// `A-Z a-z 0-9 - _` become `_`, lower-cased for comparison (case-insensitive file
/// systems).
pub fn probe_file_stem(name: &str) -> String {
    super::probe_csv_stem(name).to_ascii_lowercase()
}

/// Longest message an error carries \[bytes\]; longer ones are cut (a parser may quote a
/// whole huge line).
pub const MAX_MESSAGE: usize = 1000;

/// `s` cut to at most [`MAX_MESSAGE`] bytes (at a character boundary), saying how much
/// was cut.
pub fn bounded(s: String) -> String {
    if s.len() <= MAX_MESSAGE {
        return s;
    }
    let mut end = MAX_MESSAGE;
    while !s.is_char_boundary(end) {
        end -= 1;
    }
    format!("{} … ({} more bytes)", &s[..end], s.len() - end)
}

/// Read a regular file of at most `max_bytes` bytes as UTF-8 text.
pub(super) fn read_capped(path: &Path, max_bytes: u64) -> Result<String> {
    use std::io::Read;
    let io = |message: String| ShellError::Io {
        path: bounded(path.display().to_string()),
        message,
    };
    let file = std::fs::File::open(path).map_err(|e| io(e.to_string()))?;
    let meta = file.metadata().map_err(|e| io(e.to_string()))?;
    if !meta.is_file() {
        return Err(io("not a regular file".into()));
    }
    if meta.len() > max_bytes {
        return Err(io(format!(
            "{} bytes, above the limit of {max_bytes} bytes",
            meta.len()
        )));
    }
    let mut src = String::new();
    file.take(max_bytes)
        .read_to_string(&mut src)
        .map_err(|e| io(e.to_string()))?;
    Ok(src)
}
