//! Running a scene: dynamics to the end time or the quasi-static load path, probes
//! recorded, the observer called after every step or level, expectations checked.

use super::expect::ExpectCheck;
use super::schema::*;
use crate::error::{Result, ShellError};
use crate::solve::{Event, Flow, LoadPathPoint, Simulation, solve};

/// Recorded values of one probe.
#[derive(Debug, Clone, Default)]
pub struct ProbeSeries {
    /// Probe name.
    pub name: String,
    /// Particle read.
    pub particle: usize,
    /// Times \[s\].
    pub time: Vec<f64>,
    /// Load factors (quasi-static) or the time-function-free value 1 (dynamic).
    pub load_factor: Vec<f64>,
    /// Values.
    pub value: Vec<f64>,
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
    /// `[[expect]]` entries. An observer error stops the run and is returned.
    pub fn run(
        &self,
        sim: &mut Simulation,
        mut observer: impl FnMut(&Simulation, &Event<'_>) -> Flow,
    ) -> Result<RunReport> {
        self.check_run_budget(sim)?;
        let ids = self.probe_particles(sim)?;
        let mut series: Vec<ProbeSeries> = self
            .probe
            .iter()
            .zip(&ids)
            .map(|(p, &i)| ProbeSeries {
                name: p.name.clone(),
                particle: i,
                ..Default::default()
            })
            .collect();
        let record = |sim: &Simulation, series: &mut [ProbeSeries], lf: f64| {
            for (k, s) in series.iter_mut().enumerate() {
                s.time.push(sim.time());
                s.load_factor.push(lf);
                s.value.push(self.probe_value(sim, k, s.particle));
            }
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
                record(sim, &mut series, 1.0);
                let every = self.output.probe_every.max(1);
                sim.run_until(*end_time, |s, e| {
                    if s.steps() % every == 0 {
                        record(s, &mut series, 1.0);
                    }
                    observer(s, e)
                })?;
            }
            RunSpec::QuasiStatic { levels, .. } => {
                let q = self.quasi_static_params()?;
                path = solve(sim, levels, &q, |s, e| {
                    if let Event::Level(p) = e {
                        record(s, &mut series, p.load_factor);
                    }
                    observer(s, e)
                })?;
            }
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
