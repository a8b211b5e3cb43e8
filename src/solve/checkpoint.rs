//! Checkpoint and restart: the full evolving state of a simulation (time, step, every
//! particle field, the generalised forces of the last evaluation, the time step, damping,
//! rotary-inertia scale, load factor, external work and the energy account with each
//! effect's work), so that a run continued from a checkpoint is bit-identical to the
//! uninterrupted one. With the `serde` feature a [`Checkpoint`] serialises with any serde
//! format; the model itself (geometry, material, loads, effects) is not stored — a
//! checkpoint is restored into a simulation built the same way.

use nalgebra::{Quaternion, UnitQuaternion, Vector3};

use super::simulation::Simulation;
use crate::error::{Result, ShellError};

/// Version of the checkpoint layout; [`Simulation::restore`] rejects any other.
pub const CHECKPOINT_FORMAT: u32 = 1;

/// A saved state; see the module docs.
#[derive(Debug, Clone, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct Checkpoint {
    /// Layout version ([`CHECKPOINT_FORMAT`] when written).
    pub format: u32,
    /// Version of the crate that wrote it.
    pub crate_version: String,
    /// Number of particles of the model.
    pub particles: usize,
    /// Number of effects of the model.
    pub effects: usize,
    /// Simulated time \[s\].
    pub time: f64,
    /// Steps taken.
    pub step: u64,
    /// Positions \[m\].
    pub x: Vec<[f64; 3]>,
    /// Velocities \[m/s\].
    pub v: Vec<[f64; 3]>,
    /// Orientations as quaternions `[w, i, j, k]`.
    pub rotation: Vec<[f64; 4]>,
    /// Directors.
    pub d: Vec<[f64; 3]>,
    /// Angular velocities \[rad/s\].
    pub omega: Vec<[f64; 3]>,
    /// Generalised forces of the last evaluation \[N\] (velocity-dependent effects make
    /// them depend on the half-step velocity, so they are stored, not recomputed).
    pub force: Vec<[f64; 3]>,
    /// Generalised torques of the last evaluation \[N·m\].
    pub torque: Vec<[f64; 3]>,
    /// Whether the stored forces belong to the stored state.
    pub forces_ready: bool,
    /// Time step \[s\].
    pub dt: f64,
    /// Mass-proportional damping \[1/s\].
    pub damping: f64,
    /// Rotary-inertia scale `α` \[-\].
    pub rotary_inertia_scaling: f64,
    /// Quasi-static load factor, if one replaces the time functions.
    pub load_factor: Option<f64>,
    /// Work of the loads \[J\] and their power at the last evaluation \[W\].
    pub external_work: f64,
    /// Power of the loads at the last evaluation \[W\].
    pub external_power: f64,
    /// Energy removed by damping \[J\].
    pub damping_energy: f64,
    /// Work of each effect \[J\].
    pub effect_work: Vec<f64>,
    /// Power of each effect at the last evaluation \[W\].
    pub effect_power: Vec<f64>,
    /// Start value of the energy balance, if the account has started \[J\].
    pub energy_initial: Option<f64>,
    /// Largest strain energy seen by the energy checks \[J\].
    pub peak_strain: f64,
}

fn a3(v: &[Vector3<f64>]) -> Vec<[f64; 3]> {
    v.iter().map(|v| [v.x, v.y, v.z]).collect()
}

fn v3(a: &[[f64; 3]]) -> Vec<Vector3<f64>> {
    a.iter().map(|a| Vector3::new(a[0], a[1], a[2])).collect()
}

impl Simulation {
    /// The full evolving state (see [`crate::solve::Checkpoint`]).
    pub fn checkpoint(&self) -> Checkpoint {
        let s = &self.state;
        Checkpoint {
            format: CHECKPOINT_FORMAT,
            crate_version: env!("CARGO_PKG_VERSION").to_string(),
            particles: self.len(),
            effects: self.effects.len(),
            time: s.time,
            step: s.step,
            x: a3(&s.x),
            v: a3(&s.v),
            rotation: s.rotation.iter().map(|q| [q.w, q.i, q.j, q.k]).collect(),
            d: a3(&s.d),
            omega: a3(&s.omega),
            force: a3(&self.work.force),
            torque: a3(&self.work.torque),
            forces_ready: self.work.ready,
            dt: self.dt,
            damping: self.params.damping,
            rotary_inertia_scaling: self.params.rotary_inertia_scaling,
            load_factor: self.load_factor,
            external_work: self.external_work,
            external_power: self.external_power,
            damping_energy: self.energy.damping,
            effect_work: self.energy.effect_work.clone(),
            effect_power: self.energy.effect_power.clone(),
            energy_initial: self.energy.initial,
            peak_strain: self.energy.peak_strain,
        }
    }

    /// Put a [`Checkpoint`] of a simulation built the same way back into this one; the
    /// run then continues exactly as the saved one would have.
    ///
    /// Errors (the simulation is unchanged): [`ShellError::IncompatibleCheckpoint`] for
    /// another layout version, [`ShellError::LengthMismatch`] if the particle or effect
    /// count or an array length differs, [`ShellError::NonFinite`] for a non-finite
    /// position, and the errors of [`Self::set_rotary_scaling`] / [`Self::set_damping`].
    pub fn restore(&mut self, c: &Checkpoint) -> Result<()> {
        if c.format != CHECKPOINT_FORMAT {
            return Err(ShellError::IncompatibleCheckpoint {
                found: c.format,
                expected: CHECKPOINT_FORMAT,
                written_by: c.crate_version.chars().take(64).collect(),
            });
        }
        let n = self.len();
        let lengths = [
            ("checkpoint particles", c.particles),
            ("checkpoint x", c.x.len()),
            ("checkpoint v", c.v.len()),
            ("checkpoint rotation", c.rotation.len()),
            ("checkpoint d", c.d.len()),
            ("checkpoint omega", c.omega.len()),
            ("checkpoint force", c.force.len()),
            ("checkpoint torque", c.torque.len()),
        ];
        for (field, found) in lengths {
            if found != n {
                return Err(ShellError::LengthMismatch {
                    field,
                    found,
                    expected: n,
                });
            }
        }
        let m = self.effects.len();
        for (field, found) in [
            ("checkpoint effects", c.effects),
            ("checkpoint effect_work", c.effect_work.len()),
            ("checkpoint effect_power", c.effect_power.len()),
        ] {
            if found != m {
                return Err(ShellError::LengthMismatch {
                    field,
                    found,
                    expected: m,
                });
            }
        }
        for (i, x) in c.x.iter().enumerate() {
            if !x.iter().all(|v| v.is_finite()) {
                return Err(ShellError::NonFinite {
                    particle: i,
                    field: "checkpoint position",
                });
            }
        }
        if !(c.dt.is_finite() && c.dt > 0.0) {
            return Err(ShellError::InvalidParameter {
                name: "checkpoint dt",
                value: c.dt,
                reason: "must be finite and > 0",
            });
        }
        self.set_rotary_scaling(c.rotary_inertia_scaling)?;
        self.set_damping(c.damping)?;
        let s = &mut self.state;
        s.time = c.time;
        s.step = c.step;
        s.x = v3(&c.x);
        s.v = v3(&c.v);
        s.rotation = c
            .rotation
            .iter()
            .map(|q| UnitQuaternion::new_unchecked(Quaternion::new(q[0], q[1], q[2], q[3])))
            .collect();
        s.d = v3(&c.d);
        s.omega = v3(&c.omega);
        self.dt = c.dt;
        self.load_factor = c.load_factor;
        self.external_work = c.external_work;
        self.external_power = c.external_power;
        self.energy.damping = c.damping_energy;
        self.energy.effect_work.clone_from(&c.effect_work);
        self.energy.effect_power.clone_from(&c.effect_power);
        self.energy.initial = c.energy_initial;
        self.energy.peak_strain = c.peak_strain;
        // stresses are a function of the configuration; forces are stored (they may hold
        // velocity-dependent effect forces of the half step)
        self.run_stress_pass();
        self.work.force = v3(&c.force);
        self.work.torque = v3(&c.torque);
        self.work.ready = c.forces_ready;
        Ok(())
    }
}
