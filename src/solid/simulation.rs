//! [`Solid`]: the state of a solid body, explicit central-difference steps and dynamic
//! relaxation.

use std::ops::ControlFlow;

use nalgebra::{Matrix3, Vector3};

use crate::error::{Result, ShellError};
use crate::model::TimeFunction;
use crate::shell::SaintVenantKirchhoff;
use crate::solid::SolidCloud;
use crate::solid::forces::{
    Pairs, deformation_gradients, hourglass_stiffness, internal_forces, lame_lambda,
    material_stiffness,
};

/// One load reduced to nodal forces \[N\] at factor 1.
#[derive(Debug, Clone)]
pub(crate) struct NodalLoads {
    pub tf: TimeFunction,
    pub forces: Vec<(u32, Vector3<f64>)>,
}

/// Power iterations of the critical time step measurement.
const POWER_ITERATIONS: usize = 200;

/// Margin on the measured largest frequency: power iteration converges from below.
const POWER_MARGIN: f64 = 1.1;

/// A 3-D continuum Total-Lagrangian SPH body (see [`crate::solid`] for the equations),
/// made by [`crate::solid::SolidBuilder`].
///
/// Time integration is explicit central differences in velocity-Verlet form,
/// `v_{n+½} = v_n + Δt/2 a_n`, `u_{n+1} = u_n + Δt v_{n+½}`,
/// `v_{n+1} = v_{n+½} + Δt/2 a_{n+1}`, `a = M⁻¹ (λ(t) f_ext + f_int)`, with the
/// constrained components of `v` and `a` held at zero (or at a prescribed velocity).
/// The time step is `safety ×` the critical step `Δt_c = 2/ω_max`, `ω_max` measured on
/// the reference configuration by power iteration on `M⁻¹K` (200 iterations, 10 % margin);
/// [`Self::estimated_critical_time_step`] gives the a-priori `dp_min / c_p`.
#[derive(Debug, Clone)]
pub struct Solid {
    cloud: SolidCloud,
    material: SaintVenantKirchhoff,
    lambda: f64,
    h: f64,
    pairs: Pairs,
    mass: Vec<f64>,
    free: Vec<Option<Matrix3<f64>>>,
    prescribed: Vec<(u32, Vector3<f64>, TimeFunction)>,
    loads: Vec<NodalLoads>,
    u: Vec<Vector3<f64>>,
    v: Vec<Vector3<f64>>,
    a: Vec<Vector3<f64>>,
    f: Vec<Vector3<f64>>,
    scratch: Vec<Matrix3<f64>>,
    energy: f64,
    time: f64,
    steps: u64,
    dt: f64,
    critical: f64,
    /// load factor overriding the time functions (quasi-static), if any
    factor: Option<f64>,
}

/// Parameters of [`Solid::relax`] (FIRE, Bitzek et al. 2006, in mass-weighted form).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RelaxParams {
    /// Relative residual `|f_free| / |f_ext|` at which a level has converged \[-\]
    /// (default 1e-5, as the shell's quasi-static solver).
    pub tolerance: f64,
    /// Step budget per level (default 5,000,000).
    pub max_steps: u64,
    /// Largest time step over the critical step (default 0.9).
    pub max_time_step_factor: f64,
}

impl Default for RelaxParams {
    fn default() -> Self {
        Self {
            tolerance: 1e-5,
            max_steps: 5_000_000,
            max_time_step_factor: 0.9,
        }
    }
}

/// What one [`Solid::relax`] level cost.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RelaxReport {
    /// Steps (force evaluations) spent \[-\].
    pub steps: u64,
    /// Relative residual reached \[-\].
    pub residual: f64,
}

impl Solid {
    #[allow(clippy::too_many_arguments)]
    pub(crate) fn new(
        cloud: SolidCloud,
        material: SaintVenantKirchhoff,
        h: f64,
        pairs: Pairs,
        mass: Vec<f64>,
        free: Vec<Option<Matrix3<f64>>>,
        prescribed: Vec<(u32, Vector3<f64>, TimeFunction)>,
        loads: Vec<NodalLoads>,
        safety: f64,
    ) -> Result<Self> {
        let n = cloud.len();
        let mut s = Self {
            lambda: lame_lambda(&material),
            cloud,
            material,
            h,
            pairs,
            mass,
            free,
            prescribed,
            loads,
            u: vec![Vector3::zeros(); n],
            v: vec![Vector3::zeros(); n],
            a: vec![Vector3::zeros(); n],
            f: vec![Vector3::zeros(); n],
            scratch: vec![Matrix3::zeros(); n],
            energy: 0.0,
            time: 0.0,
            steps: 0,
            dt: 0.0,
            critical: 0.0,
            factor: None,
        };
        s.critical = s.measure_critical_step()?;
        s.dt = safety * s.critical;
        s.accelerations()?;
        Ok(s)
    }

    /// `ω_max` of `M⁻¹K` at the reference state by power iteration on the free DOFs,
    /// `K w ≈ -(f(ε w) - f(0))/ε`; returns `2 / (1.1 ω_max)` \[s\].
    fn measure_critical_step(&mut self) -> Result<f64> {
        let n = self.len();
        // a deterministic start with every short wave in it
        let mut w: Vec<Vector3<f64>> = (0..n)
            .map(|i| {
                let s = (i as f64 * 0.618_033_988_7).fract() - 0.5;
                let sign = if i % 2 == 0 { 1.0 } else { -1.0 };
                Vector3::new(sign + s, -sign * 0.7 + s, sign * 0.4 - s)
            })
            .collect();
        self.project(&mut w);
        let mut omega2 = 0.0;
        let mut u = vec![Vector3::zeros(); n];
        let mut f = vec![Vector3::zeros(); n];
        for _ in 0..POWER_ITERATIONS {
            let norm = w.iter().map(|x| x.amax()).fold(0.0, f64::max);
            if norm == 0.0 {
                // everything is fixed: nothing moves, any step is stable
                return Ok(f64::INFINITY);
            }
            // w normalised to a largest component of 1 (it grows by ω² per iteration)
            w.iter_mut().for_each(|x| *x /= norm);
            let eps = 1e-6 * self.cloud.min_spacing;
            for (ui, wi) in u.iter_mut().zip(&w) {
                *ui = wi * eps;
            }
            internal_forces(
                &self.pairs,
                &self.cloud.positions,
                &self.cloud.volumes,
                self.lambda,
                self.material.mu(),
                &u,
                &mut f,
                &mut self.scratch,
            );
            // K w = -f/ε; Rayleigh quotient wᵀKw / wᵀMw; next w = M⁻¹ K w
            let (mut num, mut den) = (0.0, 0.0);
            for i in 0..n {
                let kw = -f[i] / eps;
                num += w[i].dot(&kw);
                den += self.mass[i] * w[i].norm_squared();
                w[i] = kw / self.mass[i];
            }
            self.project(&mut w);
            omega2 = num / den;
        }
        if !(omega2.is_finite() && omega2 > 0.0) {
            return Err(ShellError::Geometry(format!(
                "the solid's critical time step could not be measured (omega^2 = {omega2:e})"
            )));
        }
        Ok(2.0 / (POWER_MARGIN * omega2.sqrt()))
    }

    /// Hold the constrained components of `w` at zero.
    fn project(&self, w: &mut [Vector3<f64>]) {
        for (wi, p) in w.iter_mut().zip(&self.free) {
            if let Some(p) = p {
                *wi = p * *wi;
            }
        }
    }

    /// The load factor at the current time (or the quasi-static factor).
    fn load_factor(&self, load: &NodalLoads) -> f64 {
        self.factor.unwrap_or_else(|| load.tf.at(self.time))
    }

    /// Total force `f = λ f_ext + f_int` into `self.f`, accelerations `f/m` (projected)
    /// into `self.a`.
    fn accelerations(&mut self) -> Result<()> {
        self.energy = internal_forces(
            &self.pairs,
            &self.cloud.positions,
            &self.cloud.volumes,
            self.lambda,
            self.material.mu(),
            &self.u,
            &mut self.f,
            &mut self.scratch,
        );
        for l in &self.loads {
            let c = self.factor.unwrap_or_else(|| l.tf.at(self.time));
            for (i, fe) in &l.forces {
                self.f[*i as usize] += fe * c;
            }
        }
        let mut f = std::mem::take(&mut self.f);
        self.project(&mut f);
        self.f = f;
        for (i, (a, fi)) in self.a.iter_mut().zip(&self.f).enumerate() {
            if !fi.iter().all(|c| c.is_finite()) {
                return Err(ShellError::Diverged {
                    step: self.steps,
                    time: self.time,
                    particle: i,
                });
            }
            *a = fi / self.mass[i];
        }
        Ok(())
    }

    /// Hold the prescribed velocities.
    fn prescribe(&mut self) {
        for (i, vel, tf) in &self.prescribed {
            self.v[*i as usize] += vel * tf.at(self.time);
        }
    }

    /// One explicit central-difference step (see the type's documentation).
    ///
    /// Errors: [`ShellError::Diverged`] when a force becomes non-finite.
    pub fn step(&mut self) -> Result<()> {
        let dt = self.dt;
        for i in 0..self.len() {
            self.v[i] += 0.5 * dt * self.a[i];
        }
        let mut v = std::mem::take(&mut self.v);
        self.project(&mut v);
        self.v = v;
        self.prescribe();
        for i in 0..self.len() {
            self.u[i] += dt * self.v[i];
        }
        self.time += dt;
        self.steps += 1;
        self.accelerations()?;
        for i in 0..self.len() {
            self.v[i] += 0.5 * dt * self.a[i];
        }
        Ok(())
    }

    /// Step until `time() >= t_end` \[s\] or `observer` (called after every step)
    /// breaks.
    pub fn run_until(
        &mut self,
        t_end: f64,
        mut observer: impl FnMut(&Solid) -> ControlFlow<()>,
    ) -> Result<()> {
        while self.time < t_end {
            self.step()?;
            if observer(self).is_break() {
                break;
            }
        }
        Ok(())
    }

    /// Relative residual `|f| / |λ f_ext|` of the free DOFs \[-\] (`|f|` if there is no
    /// load).
    pub fn residual(&self) -> f64 {
        let f: f64 = self.f.iter().map(|f| f.norm_squared()).sum::<f64>().sqrt();
        let mut ext = vec![Vector3::zeros(); self.len()];
        for l in &self.loads {
            let c = self.load_factor(l);
            for (i, fe) in &l.forces {
                ext[*i as usize] += fe * c;
            }
        }
        let e: f64 = ext.iter().map(|f| f.norm_squared()).sum::<f64>().sqrt();
        if e > 0.0 { f / e } else { f }
    }

    /// Quasi-static equilibrium at load factor `factor` \[-\] (every load's time function
    /// replaced by `factor`), by dynamic relaxation with FIRE in mass-weighted form
    /// (`α₀ = 0.1`, `N_min = 5`, `f_inc = 1.1`, `f_dec = 0.5`, `f_α = 0.99`): with the
    /// power `P = f·v`, while `P > 0` the velocity is steered towards the force,
    /// `v ← (1 - α) v + α |v|_M f̂_M`, and after `N_min` such steps `Δt` grows by
    /// `f_inc` up to `max_time_step_factor × Δt_c` and `α` shrinks by `f_α`; when
    /// `P <= 0` the velocity is zeroed, `Δt` shrinks by `f_dec` and `α = α₀`. Converged
    /// when [`Self::residual`] `< tolerance`. Starts from the current state; the time is
    /// not advanced (statics) and the time step is restored after.
    ///
    /// Errors: [`ShellError::NotConverged`] after `max_steps`, [`ShellError::Diverged`],
    /// non-finite or invalid parameters ([`ShellError::InvalidParameter`]).
    pub fn relax(&mut self, factor: f64, params: &RelaxParams) -> Result<RelaxReport> {
        if !factor.is_finite() {
            return Err(ShellError::InvalidParameter {
                name: "load factor",
                value: factor,
                reason: "must be finite",
            });
        }
        #[allow(clippy::neg_cmp_op_on_partial_ord)]
        if !(params.tolerance > 0.0 && params.max_time_step_factor > 0.0)
            || params.max_time_step_factor > 1.0
        {
            return Err(ShellError::InvalidParameter {
                name: "relax params",
                value: params.tolerance,
                reason: "tolerance must be > 0 and max_time_step_factor in (0, 1]",
            });
        }
        let (dt_user, time) = (self.dt, self.time);
        let dt_max = params.max_time_step_factor * self.critical;
        self.factor = Some(factor);
        self.v.iter_mut().for_each(|v| *v = Vector3::zeros());
        let result = (|| {
            self.accelerations()?;
            let (a0, n_min, f_inc, f_dec, f_a) = (0.1, 5u64, 1.1, 0.5, 0.99);
            let mut alpha = a0;
            let mut positive = 0u64;
            self.dt = 0.5 * dt_max;
            for k in 0..params.max_steps {
                let r = self.residual();
                if r < params.tolerance {
                    return Ok(RelaxReport {
                        steps: k,
                        residual: r,
                    });
                }
                // mass-weighted power and norms: P = f·v, |v|_M, |f|_{M⁻¹}
                let (mut p, mut vv, mut ff) = (0.0, 0.0, 0.0);
                for i in 0..self.len() {
                    p += self.f[i].dot(&self.v[i]);
                    vv += self.mass[i] * self.v[i].norm_squared();
                    ff += self.f[i].norm_squared() / self.mass[i];
                }
                if p > 0.0 {
                    let s = if ff > 0.0 { (vv / ff).sqrt() } else { 0.0 };
                    for i in 0..self.len() {
                        self.v[i] = (1.0 - alpha) * self.v[i] + alpha * s * self.a[i];
                    }
                    positive += 1;
                    if positive > n_min {
                        self.dt = (self.dt * f_inc).min(dt_max);
                        alpha *= f_a;
                    }
                } else {
                    self.v.iter_mut().for_each(|v| *v = Vector3::zeros());
                    self.dt *= f_dec;
                    alpha = a0;
                    positive = 0;
                }
                self.step()?;
                self.time = time;
            }
            Err(ShellError::NotConverged {
                load_factor: factor,
                steps: params.max_steps,
                residual: self.residual(),
                tolerance: params.tolerance,
            })
        })();
        self.dt = dt_user;
        self.time = time;
        self.factor = None;
        self.v.iter_mut().for_each(|v| *v = Vector3::zeros());
        // the state reached stays; a diverged one reports the divergence
        let restored = self.accelerations();
        let report = result?;
        restored?;
        Ok(report)
    }

    /// The total force `f = λ f_ext + f_int(u)` \[N\] on every particle at the given
    /// displacements `u` \[m\] and load factor `λ = factor` \[-\] (every load's time
    /// function replaced by `factor`), constrained components removed (as
    /// [`Self::forces`]), into `f`; returns the stored energy `Σ V_i ψ_i + Π_hg` \[J\].
    /// The state of the solid is not touched: this is the residual a static solver
    /// drives to zero (`crate::solve::SolidNewton`).
    ///
    /// Errors: [`ShellError::LengthMismatch`] for `u` or `f` of the wrong length,
    /// [`ShellError::NonFinite`] for a non-finite displacement or resulting force.
    pub fn force_at(&self, u: &[Vector3<f64>], factor: f64, f: &mut [Vector3<f64>]) -> Result<f64> {
        let n = self.len();
        for (field, len) in [("displacements", u.len()), ("forces", f.len())] {
            if len != n {
                return Err(ShellError::LengthMismatch {
                    field,
                    found: len,
                    expected: n,
                });
            }
        }
        if !factor.is_finite() {
            return Err(ShellError::InvalidParameter {
                name: "load factor",
                value: factor,
                reason: "must be finite",
            });
        }
        let mut scratch = vec![Matrix3::zeros(); n];
        let energy = internal_forces(
            &self.pairs,
            &self.cloud.positions,
            &self.cloud.volumes,
            self.lambda,
            self.material.mu(),
            u,
            f,
            &mut scratch,
        );
        for l in &self.loads {
            for (i, fe) in &l.forces {
                f[*i as usize] += fe * factor;
            }
        }
        self.project(f);
        if let Some(i) = f.iter().position(|x| !x.iter().all(|c| c.is_finite())) {
            return Err(ShellError::NonFinite {
                particle: i,
                field: "force",
            });
        }
        Ok(energy)
    }

    /// The material part of the tangent stiffness `K = ∂(-f_int)/∂u` \[N/m\] at
    /// displacements `u` \[m\] (the Hessian of `Σ_i V_i ψ(F_i)`, geometric stiffness
    /// included), as 3 × 3 blocks: `add(s, t, K_st)` for row particle `s` and column
    /// particle `t`, each stencil `{i} ∪ N(i)` giving all its pairs; blocks of the same
    /// `(s, t)` are to be summed (see [`crate::solid`]; `K_st += V_i Σ g_s C(F_i) g_t`
    /// with `C` = [`crate::solid::material_tangent`]). The blocks pair up as
    /// `K_ts = K_stᵀ`: the sum is symmetric. Constraints are not applied (the caller
    /// projects onto [`Self::free_projector`]); the loads are dead and add no stiffness.
    /// With [`Self::hourglass_stiffness`] this is the exact derivative of
    /// [`Self::force_at`] (its negative).
    ///
    /// Errors: [`ShellError::LengthMismatch`] for `u` of the wrong length,
    /// [`ShellError::NonFinite`] for a non-finite displacement.
    pub fn material_stiffness(
        &self,
        u: &[Vector3<f64>],
        add: impl FnMut(usize, usize, &Matrix3<f64>),
    ) -> Result<()> {
        self.check_displacements(u)?;
        material_stiffness(
            &self.pairs,
            &self.cloud.volumes,
            self.lambda,
            self.material.mu(),
            u,
            add,
        );
        Ok(())
    }

    /// The hourglass part of the tangent stiffness \[N/m\], the Hessian of the
    /// hourglass energy `Σ_pairs ½ k_ij |δ_ij|²`: `δ_ij` is linear in `u`, so the part
    /// is constant, `K_st += k_ij c_s c_t I` with `δ_ij = Σ_s c_s u_s`. Given as blocks
    /// to `add(s, t, K_st)` as [`Self::material_stiffness`] does.
    pub fn hourglass_stiffness(&self, add: impl FnMut(usize, usize, &Matrix3<f64>)) {
        hourglass_stiffness(&self.pairs, &self.cloud.positions, add);
    }

    /// The external forces `λ f_ext` \[N\] at load factor `factor` \[-\], constrained
    /// components kept: `|λ f_ext|` is the scale of [`Self::residual`].
    pub fn external_forces(&self, factor: f64) -> Vec<Vector3<f64>> {
        let mut ext = vec![Vector3::zeros(); self.len()];
        for l in &self.loads {
            for (i, fe) in &l.forces {
                ext[*i as usize] += fe * factor;
            }
        }
        ext
    }

    /// The neighbours `j` of particle `i` (sorted; the pairs `G_ij` of the force pass),
    /// empty out of range. The internal force on `j` depends on the displacements of the
    /// neighbours of its neighbours: the block pattern of the tangent is the square of
    /// this graph.
    pub fn neighbours(&self, i: usize) -> &[u32] {
        if i >= self.len() {
            return &[];
        }
        &self.pairs.index[self.pairs.offsets[i]..self.pairs.offsets[i + 1]]
    }

    /// The projector `P_i` onto the free translations of particle `i` (`u_i` may change
    /// by `P_i Δu` only), `None` if the particle is free (`P_i = I`) or out of range.
    pub fn free_projector(&self, i: usize) -> Option<Matrix3<f64>> {
        self.free.get(i).copied().flatten()
    }

    /// A displacement field \[m\] given by the caller has one finite vector per particle
    /// ([`ShellError::LengthMismatch`], [`ShellError::NonFinite`]).
    fn check_displacements(&self, u: &[Vector3<f64>]) -> Result<()> {
        if u.len() != self.len() {
            return Err(ShellError::LengthMismatch {
                field: "displacements",
                found: u.len(),
                expected: self.len(),
            });
        }
        if let Some(i) = u.iter().position(|x| !x.iter().all(|c| c.is_finite())) {
            return Err(ShellError::NonFinite {
                particle: i,
                field: "displacement",
            });
        }
        Ok(())
    }

    /// Number of particles.
    pub fn len(&self) -> usize {
        self.cloud.len()
    }
    /// Whether there are no particles (never true for a built solid).
    pub fn is_empty(&self) -> bool {
        self.cloud.is_empty()
    }
    /// The reference particles.
    pub fn cloud(&self) -> &SolidCloud {
        &self.cloud
    }
    /// The material.
    pub fn material(&self) -> &SaintVenantKirchhoff {
        &self.material
    }
    /// The smoothing length `h` \[m\].
    pub fn smoothing_length(&self) -> f64 {
        self.h
    }
    /// Time `t` \[s\].
    pub fn time(&self) -> f64 {
        self.time
    }
    /// Steps taken by [`Self::step`] (relaxation steps included).
    pub fn steps(&self) -> u64 {
        self.steps
    }
    /// The time step `Δt` \[s\].
    pub fn time_step(&self) -> f64 {
        self.dt
    }
    /// Set the time step \[s\]; [`ShellError::TimeStepTooLarge`] above the critical step.
    pub fn set_time_step(&mut self, dt: f64) -> Result<()> {
        #[allow(clippy::neg_cmp_op_on_partial_ord)]
        if !(dt > 0.0 && dt <= self.critical) {
            return Err(ShellError::TimeStepTooLarge {
                requested: dt,
                stable: self.critical,
            });
        }
        self.dt = dt;
        Ok(())
    }
    /// The measured critical time step `Δt_c = 2/ω_max` \[s\] (with the 10 % margin).
    pub fn critical_time_step(&self) -> f64 {
        self.critical
    }
    /// The a-priori estimate `dp_min / c_p` \[s\], `c_p = sqrt((λ + 2μ)/ρ)` the 3-D
    /// dilatational wave speed and `dp_min` the smallest spacing (for a plate, the
    /// thickness over the layers): the bound that makes the solid's step follow its
    /// thickness.
    pub fn estimated_critical_time_step(&self) -> f64 {
        let cp = ((self.lambda + 2.0 * self.material.mu()) / self.material.density).sqrt();
        self.cloud.min_spacing / cp
    }
    /// Displacements `u = x - X` \[m\].
    pub fn displacements(&self) -> &[Vector3<f64>] {
        &self.u
    }
    /// Displacement of particle `i` \[m\]; [`ShellError::NoSuchParticle`] out of range.
    pub fn displacement(&self, i: usize) -> Result<Vector3<f64>> {
        self.u.get(i).copied().ok_or(ShellError::NoSuchParticle {
            what: "displacement",
            particle: i,
            count: self.len(),
        })
    }
    /// Velocities \[m/s\].
    pub fn velocities(&self) -> &[Vector3<f64>] {
        &self.v
    }
    /// Set particle `i`'s velocity \[m/s\] (its constrained components are dropped).
    ///
    /// Errors: [`ShellError::NoSuchParticle`], [`ShellError::NonFinite`].
    pub fn set_velocity(&mut self, i: usize, v: Vector3<f64>) -> Result<()> {
        if i >= self.len() {
            return Err(ShellError::NoSuchParticle {
                what: "velocity",
                particle: i,
                count: self.len(),
            });
        }
        if !v.iter().all(|c| c.is_finite()) {
            return Err(ShellError::NonFinite {
                particle: i,
                field: "velocity",
            });
        }
        self.v[i] = self.free[i].map_or(v, |p| p * v);
        Ok(())
    }
    /// Set every displacement \[m\] (constrained components kept as given) and
    /// recompute the forces; for tests and for starting from a known state.
    ///
    /// Errors: [`ShellError::LengthMismatch`], [`ShellError::NonFinite`].
    pub fn set_displacements(&mut self, u: &[Vector3<f64>]) -> Result<()> {
        self.check_displacements(u)?;
        self.u.copy_from_slice(u);
        self.accelerations()
    }
    /// The deformation gradient `F_i` of every particle \[-\].
    pub fn deformation_gradients(&self) -> Vec<Matrix3<f64>> {
        deformation_gradients(&self.pairs, &self.u)
    }
    /// The total force on every particle \[N\] (external plus internal, constrained
    /// components removed) at the current state.
    pub fn forces(&self) -> &[Vector3<f64>] {
        &self.f
    }
    /// Stored energy `Σ V_i ψ_i + Π_hg` \[J\] at the current state.
    pub fn strain_energy(&self) -> f64 {
        self.energy
    }
    /// Kinetic energy `½ Σ m_i |v_i|²` \[J\].
    pub fn kinetic_energy(&self) -> f64 {
        0.5 * self
            .mass
            .iter()
            .zip(&self.v)
            .map(|(m, v)| m * v.norm_squared())
            .sum::<f64>()
    }
    /// Number of (directed) neighbour pairs \[-\].
    pub fn pair_count(&self) -> usize {
        self.pairs.index.len()
    }
    /// Bytes held by the solid's arrays (pairs, state, reference).
    pub fn memory_bytes(&self) -> usize {
        let n = self.len();
        let pairs = self.pairs.index.len();
        (n + 1) * 8
            + pairs * (4 + 24 + 8)
            + n * (24 * 4 + 72 + 8)
            + n * (24 + 8 + 8 + 24)
            + self.free.len() * std::mem::size_of::<Option<Matrix3<f64>>>()
    }
}
