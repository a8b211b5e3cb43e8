//! Expectations: the `[[expect]]` entries compared with the recorded probe series after
//! the run (they never enter the model).

use super::run::ProbeSeries;
use super::schema::*;
use crate::error::{Result, ShellError};

/// Outcome of one `[[expect]]`.
#[derive(Debug, Clone)]
pub struct ExpectCheck {
    /// Probe name.
    pub probe: String,
    /// Where it was read (`"P=0.5"`, `"end"`, `"frequency"`).
    pub at: String,
    /// Reference.
    pub reference: f64,
    /// Measured.
    pub measured: f64,
    /// Error (relative or absolute, as specified).
    pub error: f64,
    /// Tolerance.
    pub tolerance: f64,
    /// Whether `error ≤ tolerance`.
    pub passed: bool,
    /// Source of the reference.
    pub source: String,
}

impl Scene {
    /// Compare the `[[expect]]` entries with recorded probe series.
    pub fn check(&self, series: &[ProbeSeries]) -> Result<Vec<ExpectCheck>> {
        self.expect
            .iter()
            .map(|e| {
                let s = series.iter().find(|s| s.name == e.probe).ok_or(
                    ShellError::InvalidParameter {
                        name: "expect.probe",
                        value: f64::NAN,
                        reason: "names no probe of the scene",
                    },
                )?;
                let (at, measured) = match (e.measure, e.at_load_factor) {
                    (Measure::Frequency, _) => ("frequency".to_string(), frequency(s)),
                    (Measure::Value, Some(lf)) => {
                        let k = s
                            .load_factor
                            .iter()
                            .position(|&l| (l - lf).abs() <= 1e-12 * lf.abs().max(1.0));
                        (format!("P={lf}"), k.map(|k| s.value[k]).unwrap_or(f64::NAN))
                    }
                    (Measure::Value, None) => (
                        "end".to_string(),
                        s.value.last().copied().unwrap_or(f64::NAN),
                    ),
                };
                let error = if e.absolute {
                    (measured - e.reference).abs()
                } else {
                    (measured - e.reference).abs() / e.reference.abs()
                };
                Ok(ExpectCheck {
                    probe: e.probe.clone(),
                    at,
                    reference: e.reference,
                    measured,
                    error,
                    tolerance: e.tolerance,
                    passed: error <= e.tolerance,
                    source: e.source.clone(),
                })
            })
            .collect()
    }
}

/// Frequency \[Hz\] from the first two sign changes of a record after its first two
/// samples (linear interpolation of each crossing): `f = 1 / (2 (t₂ - t₁))`. NaN if the
/// record crosses zero fewer than twice.
pub fn frequency(s: &ProbeSeries) -> f64 {
    let mut crossings = Vec::new();
    for k in 2..s.value.len() {
        let (prev, w) = (s.value[k - 1], s.value[k]);
        if prev > 0.0 && w <= 0.0 || prev < 0.0 && w >= 0.0 {
            let dt = s.time[k] - s.time[k - 1];
            crossings.push(s.time[k] - dt * w / (w - prev));
            if crossings.len() == 2 {
                return 0.5 / (crossings[1] - crossings[0]);
            }
        }
    }
    f64::NAN
}
