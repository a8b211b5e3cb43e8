//! Running a scene: dynamics to the end time or the quasi-static load path, probes
//! recorded, the observer called after every step or level, expectations checked.

use super::expect::ExpectCheck;
use super::schema::*;
use std::path::Path;

use crate::error::{Result, ShellError};
use crate::output::CsvWriter;
use crate::solve::{Event, Flow, LoadPathPoint, Simulation, solve};

/// Most records of one probe a [`ProbeSeries`] keeps in memory in a dynamic run \[-\]:
/// when the kept records reach it, every other one is dropped and the stride between kept
/// records doubles, so a run of any length holds between half of it and it per probe (every
/// record still goes to the CSV stream of [`Scene::run_streaming`]). Quasi-static runs keep
/// their one record per level.
pub const MAX_KEPT_RECORDS: usize = 4096;

/// Recorded values of one probe: a bounded, evenly thinned copy of the records for plots
/// (every record if there are at most [`MAX_KEPT_RECORDS`]), and what the `[[expect]]`
/// entries read, accumulated record by record (the last value, the first two zero
/// crossings for a frequency), so no measure depends on what was thinned out.
#[derive(Debug, Clone, Default)]
pub struct ProbeSeries {
    /// Probe name.
    pub name: String,
    /// Particle read.
    pub particle: usize,
    /// Times of the kept records \[s\].
    pub time: Vec<f64>,
    /// Load factors of the kept records (quasi-static) or the time-function-free value 1
    /// (dynamic) \[-\].
    pub load_factor: Vec<f64>,
    /// Values of the kept records.
    pub value: Vec<f64>,
    /// Records taken, kept or not \[-\].
    pub records: u64,
    /// Every `stride`-th record is kept \[-\] (1 until [`MAX_KEPT_RECORDS`] is reached).
    pub stride: u64,
    /// The last record: time \[s\], load factor \[-\], value.
    pub last: Option<(f64, f64, f64)>,
    /// Times of the first two sign changes of the value after its first two records
    /// (linear interpolation between records) \[s\].
    pub crossings: Vec<f64>,
}

impl ProbeSeries {
    /// An empty series for probe `name` reading particle `particle`.
    pub fn new(name: impl Into<String>, particle: usize) -> Self {
        Self {
            name: name.into(),
            particle,
            stride: 1,
            ..Default::default()
        }
    }

    /// Take one record; `thin` lets the kept copy be thinned (dynamic runs).
    pub fn push(&mut self, time: f64, load_factor: f64, value: f64, thin: bool) {
        if self.records >= 2
            && let Some((t0, _, v0)) = self.last
            && self.crossings.len() < 2
            && (v0 > 0.0 && value <= 0.0 || v0 < 0.0 && value >= 0.0)
        {
            self.crossings
                .push(time - (time - t0) * value / (value - v0));
        }
        if !thin || self.records.is_multiple_of(self.stride.max(1)) {
            self.time.push(time);
            self.load_factor.push(load_factor);
            self.value.push(value);
            if thin && self.value.len() >= MAX_KEPT_RECORDS {
                for v in [&mut self.time, &mut self.load_factor, &mut self.value] {
                    let kept: Vec<f64> = v.iter().step_by(2).copied().collect();
                    *v = kept;
                }
                self.stride = self.stride.max(1) * 2;
            }
        }
        self.last = Some((time, load_factor, value));
        self.records += 1;
    }

    /// Frequency \[Hz\] from the first two [`Self::crossings`]: `f = 1 / (2 (t₂ − t₁))`;
    /// NaN if the value crossed zero fewer than twice.
    pub fn frequency(&self) -> f64 {
        match self.crossings[..] {
            [t1, t2] => 0.5 / (t2 - t1),
            _ => f64::NAN,
        }
    }

    /// The value recorded at load factor `lambda` (relative match 1e-12), if any.
    pub fn at_load_factor(&self, lambda: f64) -> Option<f64> {
        self.load_factor
            .iter()
            .position(|&l| (l - lambda).abs() <= 1e-12 * lambda.abs().max(1.0))
            .map(|k| self.value[k])
    }
}

/// What [`Scene::run`] returns.
#[derive(Debug, Clone)]
pub struct RunReport {
    /// Probe records.
    pub probes: Vec<ProbeSeries>,
    /// Quasi-static load path (empty for dynamic runs).
    pub path: Vec<LoadPathPoint>,
    /// Expectation outcomes.
    pub checks: Vec<ExpectCheck>,
    /// Steps taken.
    pub steps: u64,
    /// Wall time of the run \[s\] (set-up excluded).
    pub wall_s: f64,
}

impl Scene {
    /// Run the scene on `sim` (from [`Self::build`]): dynamics to `end_time` or the
    /// quasi-static load path, recording the probes (every `probe_every` steps, or per
    /// level) and calling `observer` after each step / level; then compare the
    /// `[[expect]]` entries. An observer error stops the run and is returned. Memory for
    /// the probes is bounded ([`MAX_KEPT_RECORDS`] per probe); to keep every record use
    /// [`Self::run_streaming`].
    pub fn run(
        &self,
        sim: &mut Simulation,
        observer: impl FnMut(&Simulation, &Event<'_>) -> Flow,
    ) -> Result<RunReport> {
        self.run_streaming(sim, None, observer)
    }

    /// [`Self::run`], streaming every probe record as it is taken to
    /// `<probe_dir>/<stem>.csv` (columns `time`, `load_factor`, the probe's name; `stem`
    /// from [`probe_csv_stem`]) when `probe_dir` is given, so nothing of a long run is lost
    /// and memory stays bounded. The files are created before the first step.
    pub fn run_streaming(
        &self,
        sim: &mut Simulation,
        probe_dir: Option<&Path>,
        mut observer: impl FnMut(&Simulation, &Event<'_>) -> Flow,
    ) -> Result<RunReport> {
        self.check_run_budget(sim)?;
        let ids = self.probe_particles(sim)?;
        let mut series: Vec<ProbeSeries> = self
            .probe
            .iter()
            .zip(&ids)
            .map(|(p, &i)| ProbeSeries::new(p.name.clone(), i))
            .collect();
        let mut csv: Vec<CsvWriter> = match probe_dir {
            Some(dir) => self
                .probe
                .iter()
                .map(|p| {
                    CsvWriter::create(
                        dir.join(format!("{}.csv", probe_csv_stem(&p.name))),
                        &["time", "load_factor", &p.name],
                    )
                })
                .collect::<Result<_>>()?,
            None => Vec::new(),
        };
        let dynamic = matches!(self.run, RunSpec::Dynamic { .. });
        let mut record = |sim: &Simulation, series: &mut [ProbeSeries], lf: f64| -> Result<()> {
            for (k, s) in series.iter_mut().enumerate() {
                let v = self.probe_value(sim, k, s.particle);
                s.push(sim.time(), lf, v, dynamic);
                if let Some(w) = csv.get_mut(k) {
                    w.row(&[sim.time(), lf, v])?;
                }
            }
            Ok(())
        };
        let start = std::time::Instant::now();
        let steps0 = sim.steps();
        let mut path = Vec::new();
        match &self.run {
            RunSpec::Dynamic { end_time } => {
                if !(end_time.is_finite() && *end_time > 0.0) {
                    return Err(ShellError::InvalidParameter {
                        name: "end_time",
                        value: *end_time,
                        reason: "must be finite and > 0",
                    });
                }
                record(sim, &mut series, 1.0)?;
                let every = self.output.probe_every.max(1);
                sim.run_until(*end_time, |s, e| {
                    if s.steps() % every == 0 {
                        record(s, &mut series, 1.0)?;
                    }
                    observer(s, e)
                })?;
            }
            RunSpec::QuasiStatic { levels, .. } => {
                let q = self.quasi_static_params()?;
                path = solve(sim, levels, &q, |s, e| {
                    if let Event::Level(p) = e {
                        record(s, &mut series, p.load_factor)?;
                    }
                    observer(s, e)
                })?;
            }
        }
        for w in &mut csv {
            w.flush()?;
        }
        let checks = self.check(&series)?;
        Ok(RunReport {
            probes: series,
            path,
            checks,
            steps: sim.steps() - steps0,
            wall_s: start.elapsed().as_secs_f64(),
        })
    }
}

/// The file stem of a probe's CSV (and the CLI's SVG): characters other than
/// `A-Z a-z 0-9 - _` become `_` (case kept; [`super::probe_file_stem`] is the
/// case-folded form the scene checks for uniqueness).
pub fn probe_csv_stem(name: &str) -> String {
    name.chars()
        .map(|c| {
            if c.is_ascii_alphanumeric() || c == '-' || c == '_' {
                c
            } else {
                '_'
            }
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A million records of a sine: the kept copy stays within the bound and evenly
    /// spaced, the frequency and the last value are those of the full record.
    #[test]
    fn thinning_bounds_memory_and_keeps_the_measures() {
        let mut s = ProbeSeries::new("w", 0);
        let (f, dt, n) = (3.0, 1e-5, 1_000_000u64);
        for k in 0..n {
            let t = k as f64 * dt;
            s.push(
                t,
                1.0,
                (2.0 * std::f64::consts::PI * f * t + 0.3).cos(),
                true,
            );
        }
        assert_eq!(s.records, n);
        assert!(s.value.len() < MAX_KEPT_RECORDS && s.value.len() >= MAX_KEPT_RECORDS / 2);
        assert!(s.stride >= n / MAX_KEPT_RECORDS as u64);
        let gaps: Vec<f64> = s.time.windows(2).map(|w| w[1] - w[0]).collect();
        assert!(gaps.iter().all(|g| (g - gaps[0]).abs() < 1e-9));
        assert!((s.frequency() - f).abs() < 1e-6 * f, "{}", s.frequency());
        let t_end = (n - 1) as f64 * dt;
        let v_end = (2.0 * std::f64::consts::PI * f * t_end + 0.3).cos();
        assert_eq!(s.last, Some((t_end, 1.0, v_end)));
    }

    /// Quasi-static records (one per level) are all kept and read by load factor.
    #[test]
    fn levels_are_kept_and_found_by_load_factor() {
        let mut s = ProbeSeries::new("w", 0);
        for k in 0..=10_000 {
            s.push(0.0, k as f64 * 1e-4, k as f64, false);
        }
        assert_eq!(s.value.len(), 10_001);
        assert_eq!(s.at_load_factor(0.5), Some(5000.0));
        assert_eq!(s.at_load_factor(0.55555), None);
        assert!(s.frequency().is_nan());
    }
}
