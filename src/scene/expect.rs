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
                    (Measure::Frequency, _) => ("frequency".to_string(), s.frequency()),
                    (Measure::Value, Some(lf)) => {
                        (format!("P={lf}"), s.at_load_factor(lf).unwrap_or(f64::NAN))
                    }
                    (Measure::Value, None) => (
                        "end".to_string(),
                        s.last.map(|(_, _, v)| v).unwrap_or(f64::NAN),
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
