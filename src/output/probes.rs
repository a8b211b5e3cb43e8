//! Probes: named scalar measurements of a running simulation, recorded as time series.
//!
//! A [`ProbeRecorder`] is an observer for [`Simulation::run_until`]: it reads every probe
//! every `every` steps and keeps the series in memory; [`ProbeRecorder::write_csv`] writes
//! them with [`crate::output::CsvWriter`].
//!
//! ```
//! use shellsph::prelude::*;
//! use shellsph::output::{Probe, ProbeRecorder};
//! let plate = shellsph::model::rectangle(1.0, 1.0, 8, 8)?;
//! let centre = plate.indices("centre")?[0];
//! let mut sim = SimulationBuilder::new()
//!     .particles(plate)
//!     .thickness(0.02)
//!     .material(
//!         SaintVenantKirchhoff::builder()
//!             .youngs_modulus(1e6)
//!             .poisson_ratio(0.3)
//!             .density(1.0)
//!             .build()?,
//!     )
//!     .load(Load::Gravity { acceleration: Vector3::new(0.0, 0.0, -9.81), time_function: TimeFunction::Constant })
//!     .build()?;
//! let mut rec = ProbeRecorder::new(10);
//! rec.add("w_centre", Probe::Displacement { particle: centre, component: 2 }, &sim)?;
//! rec.add("kinetic", Probe::KineticEnergy, &sim)?;
//! sim.run_for(100.0 * sim.time_step(), |s, e| rec.observe(s, e))?;
//! assert_eq!(rec.len(), 10);
//! # Ok::<(), shellsph::ShellError>(())
//! ```

use std::ops::ControlFlow;
use std::path::Path;

use crate::error::{Result, ShellError};
use crate::output::CsvWriter;
use crate::solve::{Event, Flow, Simulation};

/// A scalar read off the simulation.
#[derive(Debug, Clone, Copy, PartialEq)]
#[non_exhaustive]
pub enum Probe {
    /// Component (0 = x, 1 = y, 2 = z) of the displacement `x - X` of a particle \[m\].
    Displacement {
        /// Particle index.
        particle: usize,
        /// 0, 1 or 2.
        component: usize,
    },
    /// Component of the interpolated displacement `u_h(x_p) = Σ_j W_j u_j` \[m\] at a point
    /// `x_p` of the reference surface, with the weights of the model's point-load
    /// distribution ([`crate::solve::Simulation::point_interpolant`]: the kernel
    /// interpolant [`crate::model::PointInterpolant`], `Σ W_j = I`, exact for linear fields,
    /// applied twice under the default [`crate::model::PointLoadDistribution::Smoothed`]
    /// where the neighbourhood is full): the displacement work-conjugate to a point load
    /// there (`Σ_j f_j·u_j = F·u_h(x_p)`). Under a point load it differs from the nodal
    /// displacement of the particle at `x_p` (docs/theory.md §7). Each read rebuilds the
    /// weights: one pass over the particles, or one per particle of the support (15–30)
    /// with two passes.
    PointDisplacement {
        /// The point \[m\] (reference configuration).
        point: nalgebra::Vector3<f64>,
        /// 0, 1 or 2.
        component: usize,
    },
    /// Length of the displacement of a particle \[m\].
    DisplacementNorm {
        /// Particle index.
        particle: usize,
    },
    /// Component of the director of a particle \[-\].
    Director {
        /// Particle index.
        particle: usize,
        /// 0, 1 or 2.
        component: usize,
    },
    /// Component of the velocity of a particle \[m/s\].
    Velocity {
        /// Particle index.
        particle: usize,
        /// 0, 1 or 2.
        component: usize,
    },
    /// Total kinetic energy \[J\].
    KineticEnergy,
    /// Total strain energy of the last force evaluation \[J\].
    StrainEnergy,
    /// Work of the external loads since the start \[J\].
    ExternalWork,
}

impl Probe {
    /// Check the probe against the simulation (particle and component exist).
    pub fn validate(&self, sim: &Simulation) -> Result<()> {
        let n = sim.len();
        let (p, c) = match *self {
            Probe::Displacement {
                particle,
                component,
            }
            | Probe::Director {
                particle,
                component,
            }
            | Probe::Velocity {
                particle,
                component,
            } => (Some(particle), component),
            Probe::DisplacementNorm { particle } => (Some(particle), 0),
            Probe::PointDisplacement { point, component } => {
                sim.point_interpolant(point)?;
                (None, component)
            }
            _ => (None, 0),
        };
        if let Some(p) = p
            && p >= n
        {
            return Err(ShellError::NoSuchParticle {
                what: "probe",
                particle: p,
                count: n,
            });
        }
        if c > 2 {
            return Err(ShellError::InvalidParameter {
                name: "probe component",
                value: c as f64,
                reason: "must be 0, 1 or 2",
            });
        }
        Ok(())
    }

    /// The probe's current value (call [`Probe::validate`] first; an invalid probe reads NaN).
    pub fn read(&self, sim: &Simulation) -> f64 {
        let get = |p: usize, c: usize, v: &[nalgebra::Vector3<f64>]| {
            v.get(p).map_or(f64::NAN, |x| x[c.min(2)])
        };
        match *self {
            Probe::Displacement {
                particle,
                component,
            } => sim
                .displacement(particle)
                .map_or(f64::NAN, |u| u[component.min(2)]),
            Probe::PointDisplacement { point, component } => {
                sim.point_interpolant(point).map_or(f64::NAN, |ip| {
                    sim.interpolated_displacement(&ip)[component.min(2)]
                })
            }
            Probe::DisplacementNorm { particle } => {
                sim.displacement(particle).map_or(f64::NAN, |u| u.norm())
            }
            Probe::Director {
                particle,
                component,
            } => get(particle, component, sim.directors()),
            Probe::Velocity {
                particle,
                component,
            } => get(particle, component, sim.velocities()),
            Probe::KineticEnergy => sim.kinetic_energy(),
            Probe::StrainEnergy => sim.stresses().iter().map(|s| s.energy).sum(),
            Probe::ExternalWork => sim.external_work(),
        }
    }
}

/// Records named probes every `every` steps (an observer for `run_until`).
#[derive(Debug, Clone)]
pub struct ProbeRecorder {
    every: u64,
    names: Vec<String>,
    probes: Vec<Probe>,
    /// Times of the records \[s\].
    pub times: Vec<f64>,
    /// One row per record, one value per probe.
    pub values: Vec<Vec<f64>>,
}

impl ProbeRecorder {
    /// Record every `every` steps (at least 1).
    pub fn new(every: u64) -> Self {
        Self {
            every: every.max(1),
            names: Vec::new(),
            probes: Vec::new(),
            times: Vec::new(),
            values: Vec::new(),
        }
    }
    /// Add a probe (checked against `sim`).
    pub fn add(&mut self, name: impl Into<String>, probe: Probe, sim: &Simulation) -> Result<()> {
        probe.validate(sim)?;
        self.names.push(name.into());
        self.probes.push(probe);
        Ok(())
    }
    /// Number of records.
    pub fn len(&self) -> usize {
        self.times.len()
    }
    /// Whether nothing was recorded.
    pub fn is_empty(&self) -> bool {
        self.times.is_empty()
    }
    /// Record now, regardless of the interval.
    pub fn record(&mut self, sim: &Simulation) {
        self.times.push(sim.time());
        self.values
            .push(self.probes.iter().map(|p| p.read(sim)).collect());
    }
    /// The observer ([`Flow`]): records when the step count is a multiple of the
    /// interval; never stops the run.
    pub fn observe(&mut self, sim: &Simulation, _: &Event<'_>) -> Flow {
        if sim.steps().is_multiple_of(self.every) {
            self.record(sim);
        }
        Ok(ControlFlow::Continue(()))
    }
    /// The series of probe `name`, if it exists.
    pub fn series(&self, name: &str) -> Option<Vec<f64>> {
        let k = self.names.iter().position(|n| n == name)?;
        Some(self.values.iter().map(|r| r[k]).collect())
    }
    /// Write `time` and every probe as CSV columns.
    pub fn write_csv(&self, path: impl AsRef<Path>) -> Result<()> {
        let mut header: Vec<&str> = vec!["time"];
        header.extend(self.names.iter().map(|s| s.as_str()));
        let mut w = CsvWriter::create(path, &header)?;
        for (t, row) in self.times.iter().zip(&self.values) {
            let mut r = vec![*t];
            r.extend_from_slice(row);
            w.row(&r)?;
        }
        w.flush()
    }
}
