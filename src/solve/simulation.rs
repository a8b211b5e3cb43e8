//! The simulation: reference data, evolving state, and the explicit step.

use nalgebra::{UnitQuaternion, Vector3};

use super::energy::{ENERGY_CHECK_INTERVAL, EnergyBalance, Ledger};
use super::integrator::{self, critical_time_step};
use super::observer::{Event, Flow};
use super::params::SolverParams;
use super::state::{Mirrored, State, Work};
use crate::error::{Result, ShellError};
use crate::model::PointInterpolant;
use crate::model::{Effect, EnergyKind, NodalLoad, ResolvedConstraints, StepContext};
use crate::shell::{
    GeneralisedStress, Integration, ReferenceGeometry, Resultants, SaintVenantKirchhoff,
    force_pass, particle_resultants, stress_pass,
};

/// How far above the re-estimated critical step of the deformed state
/// ([`Simulation::deformed_critical_time_step`]) the step may be before the run stops
/// with [`ShellError::CriticalStepExceeded`] \[-\]: the a-priori estimate it scales is
/// conservative by about 25 % (measured against the power-iteration step on flat strips,
/// docs/performance.md), and a run at 1.0 × the estimate with a small stretch is stable.
pub const CRITICAL_STEP_MARGIN: f64 = 1.25;

/// A shell simulation built by [`crate::solve::SimulationBuilder`].
#[derive(Debug)]
pub struct Simulation {
    pub(crate) geo: ReferenceGeometry,
    pub(crate) material: SaintVenantKirchhoff,
    /// Transverse-shear factor of every particle under the shear stabilisation
    /// ([`SaintVenantKirchhoff::shear_stabilised`]).
    pub(crate) shear: Vec<f64>,
    pub(crate) params: SolverParams,
    pub(crate) integration: Integration,
    pub(crate) state: State,
    pub(crate) work: Work,
    pub(crate) loads: Vec<NodalLoad>,
    pub(crate) constraints: ResolvedConstraints,
    pub(crate) effects: Vec<Box<dyn Effect>>,
    pub(crate) inv_mass: Vec<f64>,
    pub(crate) inv_inertia: Vec<f64>,
    /// Scale `β` of the tangential translational mass (1 = physical; the quasi-static
    /// solver raises it, [`crate::solve::tangential_mass_scaling`]).
    pub(crate) tangential_mass: f64,
    pub(crate) dt: f64,
    pub(crate) load_factor: Option<f64>,
    pub(crate) external_work: f64,
    pub(crate) external_power: f64,
    pub(crate) energy: Ledger,
    pub(crate) sets: std::collections::BTreeMap<String, crate::model::ParticleSet>,
    pub(crate) triangles: Vec<[usize; 3]>,
}

impl Simulation {
    /// Number of particles.
    pub fn len(&self) -> usize {
        self.geo.len()
    }
    /// Whether there are no particles (never true for a built simulation).
    pub fn is_empty(&self) -> bool {
        self.geo.is_empty()
    }
    /// Reference geometry (never changes).
    pub fn reference(&self) -> &ReferenceGeometry {
        &self.geo
    }
    /// The material.
    pub fn material(&self) -> &SaintVenantKirchhoff {
        &self.material
    }
    /// Solver parameters in force.
    pub fn params(&self) -> &SolverParams {
        &self.params
    }
    /// Names ([`Effect::name`]) of the enabled effects, in the order they were added to the
    /// builder, which is the order in which they act every step. Empty when none is on.
    pub fn effect_names(&self) -> Vec<&str> {
        self.effects.iter().map(|e| e.name()).collect()
    }
    /// The surface triangles of the particles ([`crate::model::ParticleCloud::triangles`]),
    /// for output; empty where the particles came without them.
    pub fn triangles(&self) -> &[[usize; 3]] {
        &self.triangles
    }
    /// Names of the loads, in the order they were added to the builder.
    pub fn load_names(&self) -> Vec<&str> {
        self.loads.iter().map(|l| l.name.as_str()).collect()
    }
    /// The current state.
    pub fn state(&self) -> &State {
        &self.state
    }
    /// Simulated time \[s\].
    pub fn time(&self) -> f64 {
        self.state.time
    }
    /// Steps taken.
    pub fn steps(&self) -> u64 {
        self.state.step
    }
    /// Time step in use \[s\].
    pub fn time_step(&self) -> f64 {
        self.dt
    }
    /// The named particle set carried over from the geometry.
    ///
    /// # Errors
    ///
    /// [`ShellError::NoSuchSet`] (listing the known sets) if there is none of that name.
    pub fn particle_set(&self, name: &str) -> Result<&crate::model::ParticleSet> {
        self.sets.get(name).ok_or_else(|| ShellError::NoSuchSet {
            name: name.to_string(),
            known: self.sets.keys().cloned().collect(),
        })
    }
    /// Thinnest particle \[m\].
    fn min_thickness(&self) -> f64 {
        self.geo
            .thickness
            .iter()
            .cloned()
            .fold(f64::INFINITY, f64::min)
    }
    /// Critical time-step estimate `min(Δt_m, Δt_b)` \[s\] of METHOD.md §7 for the current
    /// rotary-inertia scaling; the stable limit a user step is checked against.
    pub fn critical_time_step(&self) -> f64 {
        critical_time_step(
            self.geo.h,
            self.min_thickness(),
            &self.material,
            self.rotary_scaling(),
        )
    }
    /// The rotary-inertia scale `α` currently in force.
    pub fn rotary_scaling(&self) -> f64 {
        let i = 0;
        let phys = self.material.density * self.geo.thickness[i].powi(3) / 12.0 * self.geo.area[i];
        1.0 / (self.inv_inertia[i] * phys)
    }
    /// Set the time step \[s\]; [`ShellError::TimeStepTooLarge`] above the critical estimate.
    pub fn set_time_step(&mut self, dt: f64) -> Result<()> {
        let stable = self.critical_time_step();
        if !(dt.is_finite() && dt > 0.0) {
            return Err(ShellError::InvalidParameter {
                name: "time_step",
                value: dt,
                reason: "must be finite and > 0",
            });
        }
        if dt > stable {
            return Err(ShellError::TimeStepTooLarge {
                requested: dt,
                stable,
            });
        }
        self.dt = dt;
        trace_event!(dt, stable, "time step set");
        Ok(())
    }
    /// Set the mass-proportional damping coefficient \[1/s\].
    pub fn set_damping(&mut self, c: f64) -> Result<()> {
        if !(c.is_finite() && c >= 0.0) {
            return Err(ShellError::InvalidParameter {
                name: "damping",
                value: c,
                reason: "must be finite and >= 0",
            });
        }
        self.params.damping = c;
        Ok(())
    }
    /// Set the rotary-inertia scale `α ≥ 1` (rotary inertia `α ρ t³/12 V0`); the time step
    /// is reset to `safety ×` the new critical estimate.
    pub fn set_rotary_scaling(&mut self, alpha: f64) -> Result<()> {
        if !(alpha.is_finite() && alpha >= 1.0) {
            return Err(ShellError::InvalidParameter {
                name: "rotary_inertia_scaling",
                value: alpha,
                reason: "must be finite and >= 1",
            });
        }
        let rho = self.material.density;
        for i in 0..self.len() {
            let t = self.geo.thickness[i];
            self.inv_inertia[i] = 1.0 / (alpha * rho * t * t * t / 12.0 * self.geo.area[i]);
        }
        self.params.rotary_inertia_scaling = alpha;
        self.restart_energy();
        self.dt = self.params.time_step_safety * self.critical_time_step();
        Ok(())
    }
    /// Override every load's time function by a fixed load factor (quasi-static solves);
    /// `None` restores the time functions.
    pub fn set_load_factor(&mut self, factor: Option<f64>) {
        self.load_factor = factor;
        self.work.ready = false;
    }
    /// Current positions \[m\].
    pub fn positions(&self) -> &[Vector3<f64>] {
        &self.state.x
    }
    /// Current velocities \[m/s\].
    pub fn velocities(&self) -> &[Vector3<f64>] {
        &self.state.v
    }
    /// Current directors.
    pub fn directors(&self) -> &[Vector3<f64>] {
        &self.state.d
    }
    /// Displacement `x - X` of particle `i` \[m\].
    pub fn displacement(&self, i: usize) -> Result<Vector3<f64>> {
        if i >= self.len() {
            return Err(ShellError::NoSuchParticle {
                what: "probe",
                particle: i,
                count: self.len(),
            });
        }
        Ok(self.state.x[i] - self.geo.position[i])
    }
    /// Displacements `u = x - X` \[m\] of every particle, in particle order.
    pub fn displacements(&self) -> Vec<Vector3<f64>> {
        let (x, x0) = (&self.state.x, &self.geo.position[..self.len()]);
        x.iter().zip(x0).map(|(x, x0)| x - x0).collect()
    }
    /// The kernel interpolant at the point `point` \[m\] of the reference surface
    /// ([`PointInterpolant::at_point`], with this model's kernel, smoothing lengths and
    /// symmetry planes) under the model's [`SolverParams::point_loads`]
    /// ([`crate::model::PointLoadDistribution::at_point`]): the weights of a point load there and of its
    /// work-conjugate displacement ([`Self::interpolated_displacement`]).
    pub fn point_interpolant(&self, point: Vector3<f64>) -> Result<PointInterpolant> {
        self.params
            .point_loads
            .at_point(&self.geo, &self.params.kernel, point)
    }
    /// The interpolated displacement `u_h(x_p) = Σ_s W_s (x_s − X_s)` \[m\] at the point of
    /// `interpolant`: under a consistent point load at `x_p`
    /// ([`crate::model::PointLoadDistribution::Consistent`]) the displacement conjugate to
    /// it (`Σ_j f_j·u_j = F·u_h(x_p)`). Cost: one pass over its 15–30 particles.
    pub fn interpolated_displacement(&self, interpolant: &PointInterpolant) -> Vector3<f64> {
        let (x, x0) = (&self.state.x, &self.geo.position);
        interpolant
            .particles
            .iter()
            .zip(&interpolant.translation)
            .filter(|(s, _)| (**s as usize) < x.len())
            .map(|(&s, w)| w * (x[s as usize] - x0[s as usize]))
            .sum()
    }
    /// The displacement conjugate to a point load at real particle `i` \[m\] under the
    /// model's [`SolverParams::point_loads`]: the interpolated `u_h(X_i)` of the
    /// distribution's interpolant for `Consistent` and `Smoothed`
    /// ([`crate::model::PointLoadDistribution::at_particle`]), the particle's own `x_i − X_i` for
    /// `Nodal`.
    pub fn point_load_displacement(&self, i: usize) -> Result<Vector3<f64>> {
        match self
            .params
            .point_loads
            .at_particle(&self.geo, &self.params.kernel, i)?
        {
            None => self.displacement(i),
            Some(ip) => Ok(self.interpolated_displacement(&ip)),
        }
    }
    /// Generalised stresses of the last force evaluation (`s`, energy, `F_m`).
    pub fn stresses(&self) -> &[GeneralisedStress] {
        &self.work.stress
    }
    /// Resultants `N̂` \[N/m\], `M̂` \[N\] and energy `Ψ` \[J/m²\] of every particle at
    /// the current state (see [`crate::shell::Resultants`]), computed on demand (the
    /// step does not store them).
    pub fn resultants(&self) -> Vec<Resultants> {
        let s = &self.state;
        let m = self.mirrored(s);
        let (x, d) = match &m {
            Some(m) => (&m.x, &m.d),
            None => (&s.x, &s.d),
        };
        (0..self.len())
            .map(|i| {
                particle_resultants(
                    &self.geo,
                    &self.material,
                    &self.shear,
                    &self.integration,
                    self.params.kinematics,
                    x,
                    d,
                    i,
                )
            })
            .collect()
    }
    /// The through-thickness integration in force.
    pub fn integration(&self) -> &Integration {
        &self.integration
    }
    /// Total generalised force (internal + external + effects) of the last evaluation:
    /// forces \[N\] and torques \[N·m\].
    pub fn generalised_forces(&self) -> (&[Vector3<f64>], &[Vector3<f64>]) {
        (&self.work.force, &self.work.torque)
    }
    /// Kinetic energy `Σ ½ m v² + ½ I ω²` \[J\] (with the mass in force: during a
    /// quasi-static solve the tangential mass is scaled, `½ v·M v`).
    pub fn kinetic_energy(&self) -> f64 {
        super::quasistatic::kinetic_energy_of(self)
    }
    /// `M_i v` \[kg·(units of v)\]: the translational mass of particle `i` in force times `v`
    /// (`m v`, or `m (d dᵀ + β (I - d dᵀ)) v` with a tangential mass scale `β`).
    #[inline]
    pub(crate) fn mass_times(&self, i: usize, v: Vector3<f64>) -> Vector3<f64> {
        let m = 1.0 / self.inv_mass[i];
        if self.tangential_mass == 1.0 {
            v * m
        } else {
            integrator::tangential_times(v, self.state.d[i], self.tangential_mass) * m
        }
    }
    /// `M_i⁻¹ f`: the inverse of [`Self::mass_times`].
    #[inline]
    pub(crate) fn inv_mass_times(&self, i: usize, f: Vector3<f64>) -> Vector3<f64> {
        if self.tangential_mass == 1.0 {
            f * self.inv_mass[i]
        } else {
            integrator::tangential_inverse(f, self.state.d[i], self.tangential_mass)
                * self.inv_mass[i]
        }
    }
    /// Stored strain energy `Σ V0 Ψ` \[J\] of the last force evaluation.
    pub fn strain_energy(&mut self) -> f64 {
        let Ok(e) = super::quasistatic::strain_energy_of(self);
        e
    }
    /// Energy \[J\] stored by the effects (e.g. the hourglass penalty,
    /// [`crate::model::Effect::stored_energy`]) at the last force evaluation: compare it
    /// with [`Self::strain_energy`] to see how much of the answer the stabilisation carries.
    pub fn effect_energy(&mut self) -> f64 {
        self.ensure_forces();
        self.effect_energy_last()
    }
    /// [`Self::effect_energy`] over [`Self::strain_energy`] at the last force evaluation
    /// \[-\] (`0` when nothing is strained): the share of the answer a stabilisation
    /// carries. Does not re-evaluate forces, so it can be read from a solver observer.
    pub fn stabilisation_fraction(&self) -> f64 {
        let strain: f64 = self.work.stress.iter().map(|s| s.energy).sum();
        if strain > 0.0 {
            self.effect_energy_last() / strain
        } else {
            0.0
        }
    }
    fn effect_energy_last(&self) -> f64 {
        let m = self.mirrored(&self.state);
        let ctx = self.context_for(&self.state, m.as_ref());
        self.effects.iter().map(|e| e.stored_energy(&ctx)).sum()
    }
    /// The state `s` extended by the mirror particles (`None` without symmetry planes).
    pub(super) fn mirrored(&self, s: &State) -> Option<Mirrored> {
        self.geo
            .has_ghosts()
            .then(|| Mirrored::of(self.geo.ghosts(), s))
    }
    /// The view the effects get of state `s` (extended by the mirror particles `m`, from
    /// [`Self::mirrored`], when the model has symmetry planes) with this simulation's
    /// set-up, the stresses of the last evaluation and the current load factor.
    pub(super) fn context_for<'a>(
        &'a self,
        s: &'a State,
        m: Option<&'a Mirrored>,
    ) -> StepContext<'a> {
        let (x, v, d, omega) = match m {
            Some(m) => (&m.x, &m.v, &m.d, &m.omega),
            None => (&s.x, &s.v, &s.d, &s.omega),
        };
        StepContext {
            geometry: &self.geo,
            material: &self.material,
            x,
            v,
            d,
            omega,
            stress: &self.work.stress,
            time: s.time,
            load_factor: self.load_factor,
            parallelism: self.params.parallelism,
        }
    }
    /// Work done by the external loads since the start \[J\] (trapezoidal in time).
    pub fn external_work(&self) -> f64 {
        self.external_work
    }

    /// The energy account now ([`crate::solve::EnergyBalance`]): kinetic, strain, external work,
    /// damping and stabilisation energy, and the balance's start value.
    pub fn energy_balance(&mut self) -> EnergyBalance {
        self.ensure_forces();
        let (mut f, mut t) = (self.work.force.clone(), self.work.torque.clone());
        self.constraints
            .project_forces(&mut f, &mut t, &self.state.d);
        let integration = self.integration_term(&f, &t, 0..self.len());
        let strain = self.work.stress.iter().map(|s| s.energy).sum();
        self.balance_with(self.kinetic_energy(), integration, strain)
    }

    /// The integration term `-Δt²/8 Σ (|f|²/m + |τ|²/I)` \[J\] of the energy balance over
    /// the particles `range`, from the projected forces `f`, `t`.
    pub(super) fn integration_term(
        &self,
        f: &[Vector3<f64>],
        t: &[Vector3<f64>],
        range: std::ops::Range<usize>,
    ) -> f64 {
        -self.dt * self.dt / 8.0
            * range
                .map(|i| {
                    f[i].norm_squared() * self.inv_mass[i]
                        + t[i].norm_squared() * self.inv_inertia[i]
                })
                .sum::<f64>()
    }

    /// The energy balance from its kinetic, integration and strain terms \[J\] and the
    /// ledger's work and damping.
    pub(super) fn balance_with(
        &self,
        kinetic: f64,
        integration: f64,
        strain: f64,
    ) -> EnergyBalance {
        let mut b = EnergyBalance {
            kinetic,
            integration,
            strain,
            external_work: self.external_work,
            damping: self.energy.damping,
            ..EnergyBalance::default()
        };
        for (e, w) in self.effects.iter().zip(&self.energy.effect_work) {
            match e.energy_kind() {
                EnergyKind::External => b.effect_external_work += w,
                EnergyKind::Damping => b.damping -= w,
                EnergyKind::Stabilisation => b.stabilisation -= w,
                EnergyKind::Other => b.other_work += w,
            }
        }
        b.initial = match self.energy.initial {
            Some(e0) => e0,
            None => b.error(), // the account starts now
        };
        b
    }

    /// Tolerances of the energy checks of a dynamic run, made every
    /// [`ENERGY_CHECK_INTERVAL`] steps ([`ShellError::EnergyImbalance`]): the largest
    /// relative balance error [`EnergyBalance::relative_error`] (default
    /// [`crate::solve::DEFAULT_ENERGY_TOLERANCE`]) and the largest stabilisation over
    /// strain energy (default [`crate::solve::DEFAULT_STABILISATION_TOLERANCE`]); `None`
    /// turns a check off. The balance is not checked with prescribed motions (their work
    /// is not accounted); neither check runs during quasi-static solves.
    pub fn set_energy_tolerances(
        &mut self,
        balance: Option<f64>,
        stabilisation: Option<f64>,
    ) -> Result<()> {
        for t in [balance, stabilisation].into_iter().flatten() {
            if !(t.is_finite() && t > 0.0) {
                return Err(ShellError::InvalidParameter {
                    name: "energy tolerance",
                    value: t,
                    reason: "must be finite and > 0",
                });
            }
        }
        self.energy.tolerance = balance;
        self.energy.stabilisation_tolerance = stabilisation;
        Ok(())
    }

    /// Restart the energy account at the next step (after a change of the state by hand).
    pub(crate) fn restart_energy(&mut self) {
        self.energy.initial = None;
    }

    pub(super) fn ensure_forces(&mut self) {
        if !self.work.ready {
            self.evaluate_forces();
            self.external_power = self.load_power();
            self.energy_powers();
        }
    }

    /// Power of each effect's forces of the last evaluation at the current velocities.
    fn energy_powers(&mut self) {
        let s = &self.state;
        for k in 0..self.effects.len() {
            let (f, t) = (&self.energy.effect_force[k], &self.energy.effect_torque[k]);
            self.energy.effect_power[k] = (0..s.v.len())
                .map(|i| f[i].dot(&s.v[i]) + t[i].dot(&s.omega[i]))
                .sum();
        }
    }

    pub(super) fn load_scale(&self, load: &NodalLoad) -> f64 {
        scale_of(self.load_factor, self.state.time, load)
    }

    /// Add every load, at its current scale ([`Self::load_scale`]), into the work arrays.
    pub(super) fn accumulate_loads(&mut self) {
        let (s, w) = (&self.state, &mut self.work);
        for l in &self.loads {
            let f = scale_of(self.load_factor, s.time, l);
            l.accumulate(f, &s.d, &mut w.force, &mut w.torque);
        }
    }

    fn load_power(&self) -> f64 {
        self.loads
            .iter()
            .map(|l| self.load_scale(l) * l.power(&self.state.v, &self.state.omega, &self.state.d))
            .sum()
    }

    /// Evaluate all generalised forces at the current state into the work arrays.
    /// Pass 1 of [`crate::shell`] at the current state, into the work arrays.
    pub(super) fn run_stress_pass(&mut self) {
        let s = &self.state;
        let (x, d) = if self.geo.has_ghosts() {
            self.work.mirrored.refresh(self.geo.ghosts(), s);
            (&self.work.mirrored.x, &self.work.mirrored.d)
        } else {
            (&s.x, &s.d)
        };
        stress_pass(
            &self.geo,
            &self.material,
            &self.shear,
            &self.integration,
            self.params.kinematics,
            x,
            d,
            &mut self.work.conj,
            &mut self.work.stress,
            self.params.parallelism,
        );
    }

    /// Pass 2 of [`crate::shell`] from the stored conjugates, into the work arrays.
    fn run_force_pass(&mut self) {
        force_pass(
            &self.geo,
            &self.work.conj,
            &self.work.stress,
            &self.state.d,
            &mut self.work.force,
            &mut self.work.torque,
            self.params.parallelism,
        );
    }

    pub(crate) fn evaluate_forces(&mut self) {
        self.run_stress_pass();
        self.run_force_pass();
        self.accumulate_loads();
        let par = self.params.parallelism;
        let s = &self.state;
        if !self.effects.is_empty() {
            // the mirrored state was refreshed by the stress pass
            let (x, v, d, omega) = if self.geo.has_ghosts() {
                let m = &self.work.mirrored;
                (&m.x, &m.v, &m.d, &m.omega)
            } else {
                (&s.x, &s.v, &s.d, &s.omega)
            };
            let ctx = StepContext {
                geometry: &self.geo,
                material: &self.material,
                x,
                v,
                d,
                omega,
                stress: &self.work.stress,
                time: s.time,
                load_factor: self.load_factor,
                parallelism: par,
            };
            // each effect into its own array (for its work), then into the total
            let led = &mut self.energy;
            for (k, e) in self.effects.iter().enumerate() {
                let (f, t) = (&mut led.effect_force[k], &mut led.effect_torque[k]);
                f.iter_mut().for_each(|v| *v = Vector3::zeros());
                t.iter_mut().for_each(|v| *v = Vector3::zeros());
                e.accumulate(&ctx, f, t);
                for i in 0..f.len() {
                    self.work.force[i] += f[i];
                    self.work.torque[i] += t[i];
                }
            }
        }
        self.work.ready = true;
    }

    /// Re-evaluate all generalised forces (stress pass, force pass, loads, effects) at the
    /// current state, without stepping. For benchmarks and diagnostics; the result is what
    /// [`Self::generalised_forces`] returns.
    #[cfg(feature = "bench-internals")]
    #[doc(hidden)]
    pub fn evaluate_forces_now(&mut self) {
        self.evaluate_forces();
    }

    /// Only the stress pass (pass 1 of [`crate::shell`]) at the current state, into the
    /// work arrays. For benchmarks; leaves the forces stale until the next evaluation.
    #[cfg(feature = "bench-internals")]
    #[doc(hidden)]
    pub fn stress_pass_now(&mut self) {
        self.run_stress_pass();
        self.work.ready = false;
    }

    /// Only the force pass (pass 2 of [`crate::shell`]) from the stored generalised
    /// stresses, into the work arrays. For benchmarks.
    #[cfg(feature = "bench-internals")]
    #[doc(hidden)]
    pub fn force_pass_now(&mut self) {
        self.run_force_pass();
        self.work.ready = false;
    }

    /// Only the integrator: half kick, drift and half kick of one step of size
    /// [`Self::time_step`] with the stored forces (no force evaluation, time not advanced).
    /// For benchmarks.
    #[cfg(feature = "bench-internals")]
    #[doc(hidden)]
    pub fn integrate_now(&mut self) {
        self.ensure_forces();
        let dt = self.dt;
        self.kick(0.5 * dt);
        self.drift(dt);
        self.kick(0.5 * dt);
    }

    /// Project a velocity-like field `(u, w)` onto the free DOFs: the linear part of the
    /// constraint map (prescribed motions removed).
    pub(super) fn project_free(&self, u: &mut [Vector3<f64>], w: &mut [Vector3<f64>]) {
        let n = self.len();
        let (mut zu, mut zw) = (vec![Vector3::zeros(); n], vec![Vector3::zeros(); n]);
        let (t, d) = (self.state.time, &self.state.d);
        self.constraints.apply(t, u, w, d);
        self.constraints.apply(t, &mut zu, &mut zw, d);
        for i in 0..n {
            u[i] -= zu[i];
            w[i] -= zw[i];
            w[i] -= d[i] * d[i].dot(&w[i]);
        }
    }

    /// Largest natural angular frequency `ω_max` \[rad/s\] of the constrained, discretised
    /// model linearised about the current state, by power iteration on `M⁻¹K`:
    ///
    /// `K u ≈ -(f(q + ε u) - f(q)) / ε` (a directional difference of the total generalised
    /// force: internal forces, loads and effects; velocities are held fixed), with `u` a
    /// field of translations and rotation vectors, `M` the lumped translational masses and
    /// (scaled) rotary inertias in force, projected onto the free DOFs after every product.
    /// The estimate is the Rayleigh quotient `ω² = uᵀKu / uᵀMu` of the last iterate, a
    /// lower bound of the true `ω_max²` that converges from below; `iterations` (≥ 1,
    /// e.g. 60) products are taken. The state is restored afterwards. The explicit central
    /// difference scheme is stable for `Δt < 2/ω_max` (undamped), so
    /// `2 / estimate_max_frequency()` is a measured critical step to compare with
    /// [`Self::critical_time_step`].
    ///
    /// Errors: [`ShellError::InvalidParameter`] for `iterations == 0`, and
    /// [`ShellError::Diverged`] if a force evaluation turns non-finite.
    pub fn estimate_max_frequency(&mut self, iterations: usize) -> Result<f64> {
        super::quasistatic::max_frequency_of(self, iterations)
    }

    /// `v += h f/m`, `ω += h τ/I` with damping decay, drilling removed, constraints applied
    /// ([`integrator::kick`]).
    fn kick(&mut self, h: f64) {
        let decay = (-self.params.damping * h).exp();
        if decay != 1.0 {
            // energy removed by the decay part of the split kick
            self.energy.damping += (1.0 - decay * decay) * self.kinetic_energy();
        }
        self.kick_particles(h, 0..self.len());
        let s = &mut self.state;
        self.constraints.apply(s.time, &mut s.v, &mut s.omega, &s.d);
    }

    /// The integrator's part of [`Self::kick`] for the particles `range` (no damping
    /// ledger, no constraints).
    pub(super) fn kick_particles(&mut self, h: f64, range: std::ops::Range<usize>) {
        let s = &mut self.state;
        if self.tangential_mass == 1.0 {
            integrator::kick(
                self.params.parallelism,
                self.params.damping,
                h,
                s,
                (&self.work.force, &self.work.torque),
                (&self.inv_mass, &self.inv_inertia),
                range,
            );
        } else {
            integrator::kick_tangential(
                self.params.parallelism,
                self.params.damping,
                h,
                self.tangential_mass,
                s,
                (&self.work.force, &self.work.torque),
                (&self.inv_mass, &self.inv_inertia),
                range,
            );
        }
    }

    /// `x += Δt v`, `R = exp(Δt ω) R`, `d = R n0` ([`integrator::drift`]).
    fn drift(&mut self, dt: f64) {
        self.drift_particles(dt, 0..self.len());
    }

    /// [`Self::drift`] of the particles `range`.
    pub(super) fn drift_particles(&mut self, dt: f64, range: std::ops::Range<usize>) {
        integrator::drift(
            self.params.parallelism,
            dt,
            &mut self.state,
            &self.geo.normal,
            range,
        );
    }

    /// One explicit central-difference step of size [`Self::time_step`].
    ///
    /// Returns [`ShellError::Diverged`] (and leaves the state as it is) if any position
    /// became non-finite.
    pub fn step(&mut self) -> Result<()> {
        self.ensure_forces();
        if self.energy.initial.is_none() {
            self.energy.initial = Some(self.energy_balance().initial);
        }
        let dt = self.dt;
        let p0 = self.external_power;
        self.kick(0.5 * dt);
        self.drift(dt);
        self.state.time += dt;
        self.state.step += 1;
        self.evaluate_forces();
        self.kick(0.5 * dt);
        if !self.loads.is_empty() {
            self.external_power = self.load_power();
            self.external_work += 0.5 * dt * (p0 + self.external_power);
            self.check_moments()?;
        }
        if !self.effects.is_empty() {
            let before = self.energy.effect_power.clone();
            self.energy_powers();
            for (k, p) in before.iter().enumerate() {
                self.energy.effect_work[k] += 0.5 * dt * (p + self.energy.effect_power[k]);
            }
        }
        self.check_finite()?;
        if self.state.step.is_multiple_of(ENERGY_CHECK_INTERVAL) {
            self.check_critical_step()?;
            self.check_energy()?;
        }
        Ok(())
    }

    /// The critical time step \[s\] re-estimated at the current (deformed) state, and the
    /// particle and stretch that set it.
    ///
    /// Total Lagrangian: the stable step is bounded by the *tangent* stiffness against the
    /// reference mass. For Saint Venant–Kirchhoff the tangent modulus along a principal
    /// stretch `λ` is `E (3λ² - 1)/2` (uniaxial, `∂P/∂λ` of `P = E λ (λ² - 1)/2`), so with
    /// `λ_max` the largest principal stretch of any particle's membrane gradient `F_m`
    /// (`√` of the largest eigenvalue of `F_mᵀF_m`) the estimate is
    /// `Δt_c = Δt_c,0 / sqrt(max(1, (3λ_max² - 1)/2))`, `Δt_c,0` =
    /// [`Self::critical_time_step`]. A growing instability stretches some particle without
    /// bound long before a value turns non-finite, so a step above this estimate is
    /// reported (`CriticalStepExceeded`) instead of running on.
    pub fn deformed_critical_time_step(&mut self) -> (f64, f64, usize) {
        self.ensure_forces();
        let (mut worst, mut particle) = (1.0f64, 0usize);
        for (i, s) in self.work.stress.iter().enumerate() {
            let c = s.fm.transpose() * s.fm;
            let l2 = c.symmetric_eigenvalues().max();
            if l2 > worst {
                worst = l2;
                particle = i;
            }
        }
        let factor = (1.5 * worst - 0.5).max(1.0);
        (
            self.critical_time_step() / factor.sqrt(),
            worst.sqrt(),
            particle,
        )
    }

    /// [`ShellError::CriticalStepExceeded`] if the step is above [`CRITICAL_STEP_MARGIN`] ×
    /// [`Self::deformed_critical_time_step`] (dynamic runs; off while a quasi-static solve
    /// switches the checks off).
    fn check_critical_step(&mut self) -> Result<()> {
        if !self.energy.checking {
            return Ok(());
        }
        let (critical, stretch, particle) = self.deformed_critical_time_step();
        if self.dt > CRITICAL_STEP_MARGIN * critical || !critical.is_finite() {
            return Err(ShellError::CriticalStepExceeded {
                step: self.state.step,
                time: self.state.time,
                time_step: self.dt,
                critical,
                stretch,
                particle,
            });
        }
        Ok(())
    }

    /// [`ShellError::EnergyImbalance`] if the balance is off by more than the tolerance.
    fn check_energy(&mut self) -> Result<()> {
        let led = &self.energy;
        if !led.checking || (led.tolerance.is_none() && led.stabilisation_tolerance.is_none()) {
            return Ok(());
        }
        let b = self.energy_balance();
        let prescribed = !self.constraints.prescribed.is_empty();
        let Some((what, relative_error, tolerance)) = self.energy_failure(&b, prescribed) else {
            return Ok(());
        };
        let (s, h) = (&self.state, self.geo.h);
        let particle = (0..self.len())
            .max_by(|&a, &b| {
                let speed = |i: usize| s.v[i].norm() + h * s.omega[i].norm();
                speed(a).total_cmp(&speed(b))
            })
            .unwrap_or(0);
        Err(ShellError::EnergyImbalance {
            step: s.step,
            time: s.time,
            what,
            relative_error,
            tolerance,
            particle,
        })
    }

    /// Which energy check the balance `b` fails, if any: what, the value and the tolerance
    /// (the peak strain energy of the account is updated); the balance itself is not
    /// checked with `prescribed` motions.
    pub(super) fn energy_failure(
        &mut self,
        b: &EnergyBalance,
        prescribed: bool,
    ) -> Option<(&'static str, f64, f64)> {
        if b.scale() <= self.energy.noise {
            return None;
        }
        let mut failed = None;
        if let Some(tol) = self.energy.tolerance
            && !prescribed
            && b.relative_error() > tol
        {
            failed = Some((
                "the balance error over the largest energy",
                b.relative_error(),
                tol,
            ));
        }
        self.energy.peak_strain = self.energy.peak_strain.max(b.strain);
        if let Some(tol) = self.energy.stabilisation_tolerance {
            let f = EnergyBalance {
                strain: self.energy.peak_strain,
                ..*b
            }
            .stabilisation_fraction();
            if failed.is_none() && b.stabilisation > 1e-3 * b.scale() && f > tol {
                failed = Some(("the stabilisation energy over the strain energy", f, tol));
            }
        }
        failed
    }

    /// [`ShellError::DrillingMoment`] if a loaded director has come closer to its moment's
    /// axis than [`crate::model::MAX_DRILLING_FRACTION`] allows (`|d·ê|` above it).
    pub(crate) fn check_moments(&self) -> Result<()> {
        for l in self.loads.iter().filter(|l| !l.torque.is_empty()) {
            let fraction = l.drilling_fraction(&self.state.d);
            if fraction > crate::model::MAX_DRILLING_FRACTION && self.load_scale(l) != 0.0 {
                return Err(ShellError::DrillingMoment {
                    load: l.name.clone(),
                    step: self.state.step,
                    time: self.state.time,
                    fraction,
                    limit: crate::model::MAX_DRILLING_FRACTION,
                });
            }
        }
        Ok(())
    }

    fn check_finite(&self) -> Result<()> {
        let s = &self.state;
        let sum: f64 = s.x.iter().map(|x| x.x + x.y + x.z).sum::<f64>()
            + s.omega.iter().map(|w| w.x + w.y + w.z).sum::<f64>();
        if sum.is_finite() {
            return Ok(());
        }
        // a non-finite value spreads by a kernel support per force pass: the particles whose
        // position is already non-finite (else those with a non-finite rotation rate) lie
        // around the origin; name the one nearest to their centroid
        let finite = |v: &Vector3<f64>| v.iter().all(|c| c.is_finite());
        let mut bad: Vec<usize> = (0..self.len()).filter(|&i| !finite(&s.x[i])).collect();
        if bad.is_empty() {
            bad = (0..self.len())
                .filter(|&i| !finite(&s.omega[i]) || !finite(&s.v[i]))
                .collect();
        }
        let p = &self.geo.position;
        let centre = bad.iter().map(|&i| p[i]).sum::<Vector3<f64>>() / bad.len().max(1) as f64;
        let particle = bad
            .iter()
            .copied()
            .min_by(|&a, &b| (p[a] - centre).norm().total_cmp(&(p[b] - centre).norm()))
            .unwrap_or(0);
        Err(ShellError::Diverged {
            step: s.step,
            time: s.time,
            particle,
        })
    }

    /// Take `n` steps.
    pub fn run_steps(&mut self, n: u64) -> Result<()> {
        for _ in 0..n {
            self.step()?;
        }
        Ok(())
    }

    /// Step until the time reaches `t_end` \[s\] (the last step is not shortened), calling
    /// `observer` with [`Event::Step`] after every step; the observer may stop the run
    /// early with `Ok(ControlFlow::Break(()))` or fail it with an error (see [`Flow`]).
    ///
    /// ```
    /// use std::ops::ControlFlow;
    /// use shellsph::prelude::*;
    /// let strip = shellsph::model::rectangle(1.0, 0.1, 20, 2)?;
    /// let root = strip.indices("edge_x0")?.to_vec();
    /// let mut sim = SimulationBuilder::new()
    ///     .particles(strip)
    ///     .thickness(0.01)
    ///     .material(
    ///         SaintVenantKirchhoff::builder()
    ///             .youngs_modulus(2.0e11)
    ///             .poisson_ratio(0.3)
    ///             .density(7800.0)
    ///             .build()?,
    ///     )
    ///     .constraint(Constraint::clamped(root))
    ///     .load(Load::Gravity { acceleration: -9.81 * Vector3::z(), time_function: TimeFunction::Constant })
    ///     .build()?;
    /// let mut lowest = 0.0f64;
    /// sim.run_until(1e-3, |s, _| {
    ///     lowest = lowest.min(s.positions().iter().map(|x| x.z).fold(0.0, f64::min));
    ///     Ok(ControlFlow::Continue(()))
    /// })?;
    /// assert!(lowest < 0.0);
    /// # Ok::<(), shellsph::ShellError>(())
    /// ```
    ///
    /// # Errors
    ///
    /// [`ShellError::Diverged`] if the state blows up, and any error of the observer.
    pub fn run_until(
        &mut self,
        t_end: f64,
        mut observer: impl FnMut(&Simulation, &Event<'_>) -> Flow,
    ) -> Result<()> {
        while self.state.time < t_end - 1e-12 * self.dt {
            self.step()?;
            if observer(self, &Event::Step)?.is_break() {
                break;
            }
        }
        Ok(())
    }

    /// Step for `duration` \[s\] of simulated time; see [`Self::run_until`].
    ///
    /// # Errors
    ///
    /// As [`Self::run_until`].
    pub fn run_for(
        &mut self,
        duration: f64,
        observer: impl FnMut(&Simulation, &Event<'_>) -> Flow,
    ) -> Result<()> {
        let t = self.state.time + duration;
        self.run_until(t, observer)
    }

    /// Check that particle `i` exists and that the vector given for it is finite.
    fn check_particle_input(
        &self,
        i: usize,
        value: &Vector3<f64>,
        what: &'static str,
    ) -> Result<()> {
        if i >= self.len() {
            return Err(ShellError::NoSuchParticle {
                what,
                particle: i,
                count: self.len(),
            });
        }
        if !value.iter().all(|c| c.is_finite()) {
            return Err(ShellError::NonFinite {
                particle: i,
                field: what,
            });
        }
        Ok(())
    }

    /// Set the velocity of particle `i` \[m/s\] (initial conditions); constraints apply at the
    /// next step.
    pub fn set_velocity(&mut self, i: usize, v: Vector3<f64>) -> Result<()> {
        self.check_particle_input(i, &v, "velocity")?;
        self.state.v[i] = v;
        self.work.ready = false;
        self.restart_energy();
        Ok(())
    }

    /// Set the angular velocity of particle `i`'s director \[rad/s\] (initial conditions);
    /// the component along the director (drilling) is dropped.
    pub fn set_angular_velocity(&mut self, i: usize, w: Vector3<f64>) -> Result<()> {
        self.check_particle_input(i, &w, "angular velocity")?;
        let d = self.state.d[i];
        self.state.omega[i] = w - d * d.dot(&w);
        self.work.ready = false;
        self.restart_energy();
        Ok(())
    }

    /// Move particle `i` to `x` \[m\] (initial perturbations); forces are re-evaluated.
    pub fn set_position(&mut self, i: usize, x: Vector3<f64>) -> Result<()> {
        self.check_particle_input(i, &x, "position")?;
        self.state.x[i] = x;
        self.work.ready = false;
        self.restart_energy();
        Ok(())
    }

    /// Rotate particle `i`'s orientation by the rotation vector `theta` \[rad\] (initial
    /// perturbations); forces are re-evaluated.
    pub fn rotate_particle(&mut self, i: usize, theta: Vector3<f64>) -> Result<()> {
        self.check_particle_input(i, &theta, "rotation")?;
        let q = UnitQuaternion::from_scaled_axis(theta) * self.state.rotation[i];
        self.state.rotation[i] = q;
        self.state.d[i] = q * self.geo.normal[i];
        self.work.ready = false;
        self.restart_energy();
        Ok(())
    }

    /// Zero all velocities and angular velocities.
    pub fn stop_motion(&mut self) {
        self.restart_energy();
        self.state.v.iter_mut().for_each(|v| *v = Vector3::zeros());
        self.state
            .omega
            .iter_mut()
            .for_each(|w| *w = Vector3::zeros());
    }

    /// Relative residual of static equilibrium on the free DOFs:
    /// `sqrt(Σ|f|² + Σ|τ/h|²) / sqrt(Σ|f_ext|² + Σ|τ_ext/h|²)` with `h` the smoothing
    /// length (torques over a kernel length have the units of force) and `f_ext`, `τ_ext`
    /// the loads plus the external loads of the effects ([`Effect::external_load`], e.g. a
    /// follower pressure) at the current state and load factor. Returns the absolute
    /// residual when no load acts.
    pub fn residual(&mut self) -> f64 {
        let (r, e) = self.residual_norms();
        if e > 0.0 { r / e } else { r }
    }

    /// The two norms of [`Self::residual`]: out-of-balance `sqrt(Σ|f|² + Σ|τ/h|²)` and load
    /// `sqrt(Σ|f_ext|² + Σ|τ_ext/h|²)` on the free DOFs \[N\].
    pub(crate) fn residual_norms(&mut self) -> (f64, f64) {
        let Ok(norms) = super::quasistatic::residual_norms_of(self);
        norms
    }

    /// The out-of-balance force \[N\] (norm as in [`Self::residual`]) that rounding the
    /// state to `f64` produces by itself, *measured*: every position coordinate `c` is
    /// moved to `c (1 ± ε)` and every orientation by a rotation of `± ε` about each axis
    /// (signs from a fixed hash), the forces are evaluated, and the norm of the change of
    /// the free generalised forces is returned; the state is restored. No configuration
    /// stored in `f64` can be closer to equilibrium than about this: a thin shell under a
    /// small load has a residual floor far above a usual tolerance (measured: a cantilever
    /// at `t/L = 1e-3` loaded to `w = L/1000` stalls at a relative residual of 2e-5).
    pub(crate) fn roundoff_residual(&mut self) -> f64 {
        let Ok(floor) = super::quasistatic::roundoff_residual_of(self);
        floor
    }
}

/// The factor of `load` now: the fixed `load_factor` of a quasi-static solve, else its
/// time function at `time` \[s\].
fn scale_of(load_factor: Option<f64>, time: f64, load: &NodalLoad) -> f64 {
    match load_factor {
        Some(f) => f,
        None => load.time_function.at(time),
    }
}

#[cfg(test)]
mod tests {
    use crate::prelude::*;

    /// The on-demand resultants reproduce the step's energies, with every integration.
    #[test]
    fn resultants_on_demand_match_the_step() {
        for g in [0, 2, 3] {
            let cloud = crate::model::rectangle(1.0, 0.2, 20, 4).unwrap();
            let root = cloud.indices("edge_x0").unwrap().to_vec();
            let params = SolverParams {
                gauss_points: g,
                ..SolverParams::new()
            };
            let mut sim = SimulationBuilder::new()
                .params(params)
                .particles(cloud)
                .thickness(0.02)
                .material(
                    SaintVenantKirchhoff::builder()
                        .youngs_modulus(1e6)
                        .poisson_ratio(0.3)
                        .density(1.0)
                        .build()
                        .unwrap(),
                )
                .constraint(Constraint::clamped(root))
                .load(Load::DeadPressure {
                    pressure: -5.0,
                    particles: Particles::All,
                    time_function: TimeFunction::Constant,
                })
                .build()
                .unwrap();
            sim.run_steps(50).unwrap();
            let total = sim.strain_energy();
            assert!(total > 0.0);
            let r = sim.resultants();
            let from: f64 = (0..sim.len())
                .map(|i| r[i].energy * sim.reference().area[i])
                .sum();
            assert!((from - total).abs() <= 1e-12 * total, "gauss {g}");
        }
    }
}
