//! Optional physical and numerical effects, enabled one by one.
//!
//! An effect adds generalised forces to the step. Only effects a scene enables are in the
//! simulation's list, so an effect that is off costs nothing: no branch, no zero term.
//! Downstream crates add their own effects by implementing [`Effect`].

use std::fmt::Debug;

use nalgebra::Vector3;

use crate::error::{Result, ShellError};
use crate::model::TangentSink;
use crate::model::TimeFunction;
use crate::parallel::{HaloExchange, Parallelism, for_each, for_each_from, for_each2_from};
use crate::shell::GeneralisedStress;
use crate::shell::ReferenceGeometry;
use crate::shell::SaintVenantKirchhoff;
use crate::sph::Kernel;
use crate::sph::{DEFAULT_MAX_CONDITION, quadratic_max_condition, quadratic_weights};

/// Read-only view of the set-up handed to [`Effect::init`].
#[derive(Debug, Clone, Copy)]
pub struct SetupContext<'a> {
    /// Reference geometry and neighbours.
    pub geometry: &'a ReferenceGeometry,
    /// Material.
    pub material: &'a SaintVenantKirchhoff,
    /// The kernel used for the neighbour list.
    pub kernel: &'a dyn Kernel,
    /// The named particle sets of the cloud (to resolve a [`crate::model::Particles`]).
    pub sets: &'a std::collections::BTreeMap<String, crate::model::ParticleSet>,
}

/// Read-only view of the current state handed to [`Effect::accumulate`].
///
/// With symmetry planes ([`crate::solve::SimulationBuilder::symmetry_plane`]) `x`, `v`,
/// `d` and `omega` hold the `n` real particles followed by their mirror images
/// (`geometry.ghosts()`), so a neighbour index `j >= n` can be read like any other;
/// `stress` and the force arrays hold the real particles only.
#[derive(Debug, Clone, Copy)]
pub struct StepContext<'a> {
    /// Reference geometry and neighbours.
    pub geometry: &'a ReferenceGeometry,
    /// Material.
    pub material: &'a SaintVenantKirchhoff,
    /// Current positions \[m\].
    pub x: &'a [Vector3<f64>],
    /// Current velocities \[m/s\].
    pub v: &'a [Vector3<f64>],
    /// Current directors.
    pub d: &'a [Vector3<f64>],
    /// Current angular velocities \[rad/s\].
    pub omega: &'a [Vector3<f64>],
    /// Generalised stresses of this step (from the internal-force pass).
    pub stress: &'a [GeneralisedStress],
    /// Time \[s\].
    pub time: f64,
    /// The load factor `λ` \[-\] of a quasi-static solve
    /// ([`crate::solve::Simulation::set_load_factor`]): `Some(λ)` while it replaces
    /// the time functions of the loads, `None` in dynamic runs. Effects that apply an
    /// external load scale it with [`Self::load_scale`], so it follows the quasi-static
    /// load path like a [`crate::model::Load`].
    pub load_factor: Option<f64>,
    /// Parallelism for per-particle loops.
    pub parallelism: Parallelism,
}

impl StepContext<'_> {
    /// The factor an effect-borne external load with time dependence `tf` carries now
    /// \[-\]: the quasi-static load factor when one is set, else `tf(time)` — the same rule
    /// as for the [`crate::model::Load`]s.
    pub fn load_scale(&self, tf: &TimeFunction) -> f64 {
        match self.load_factor {
            Some(l) => l,
            None => tf.at(self.time),
        }
    }
}

/// What the work of an effect's forces counts as in the energy balance
/// ([`crate::solve::EnergyBalance`]).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
#[non_exhaustive]
pub enum EnergyKind {
    /// An external load carried by the effect (e.g. a follower pressure): its work is
    /// external work.
    External,
    /// A damping force: minus its work is dissipated energy.
    Damping,
    /// A numerical stabilisation (hourglass control): minus its work is the
    /// stabilisation energy.
    Stabilisation,
    /// Anything else: its work is reported apart.
    Other,
}

/// An optional contribution to the generalised forces.
pub trait Effect: Send + Sync + Debug {
    /// Short name for reports.
    fn name(&self) -> &str;
    /// Precompute whatever the effect needs from the reference configuration.
    fn init(&mut self, _ctx: &SetupContext<'_>) -> Result<()> {
        Ok(())
    }
    /// Add forces \[N\] and torques \[N·m\] (torques perpendicular to the director).
    fn accumulate(
        &self,
        ctx: &StepContext<'_>,
        force: &mut [Vector3<f64>],
        torque: &mut [Vector3<f64>],
    );
    /// What the work of this effect's forces counts as in the energy balance
    /// ([`crate::solve::EnergyBalance`]). Default [`EnergyKind::Other`] (reported apart).
    fn energy_kind(&self) -> EnergyKind {
        EnergyKind::Other
    }
    /// The energy \[J\] this effect stores at the state of `ctx` (a penalty's energy, to
    /// compare with the strain energy); `0` for effects that store none (the default).
    fn stored_energy(&self, _ctx: &StepContext<'_>) -> f64 {
        0.0
    }
    /// Add the part of this effect's contribution that is an *external load* (forces
    /// \[N\], torques \[N·m\]) — e.g. a follower pressure, not a damping or stabilisation
    /// force — at the state of `ctx`. Only used to normalise the equilibrium residual
    /// ([`crate::solve::Simulation::residual`]); the default adds nothing.
    fn external_load(
        &self,
        _ctx: &StepContext<'_>,
        _force: &mut [Vector3<f64>],
        _torque: &mut [Vector3<f64>],
    ) {
    }
    /// The exact Jacobian of what [`Self::accumulate`] adds *at rest* (all velocities
    /// zero) with respect to the translations and rotations of the particles, handed to
    /// `sink` block by block ([`TangentSink::add`]); used by the Newton and arc-length
    /// solvers ([`crate::solve::StaticSolver`]). Returns `false` (the default) if the
    /// effect cannot give one: those solvers then refuse the model with
    /// [`ShellError::NoTangent`] naming the effect, and dynamic relaxation must be used.
    /// An implementation can be checked against central differences of its own force
    /// with [`crate::solve::Implicit::tangent_times`].
    fn tangent(&self, _ctx: &StepContext<'_>, _sink: &mut dyn TangentSink) -> bool {
        false
    }
    /// [`Self::accumulate`] on one rank of a domain decomposition (the distributed driver
    /// of the feature `mpi`): add the forces and torques of the owned particles
    /// `halo.owned()` only, with the same floating-point operations per particle as
    /// [`Self::accumulate`]. `ctx` holds current `x`, `d` (and `stress`) for the owned
    /// particles and their halo; anything else a neighbour's slot needs is exchanged with
    /// [`HaloExchange::exchange`] (a collective call: every rank makes the same calls).
    /// Returns `false` (the default) if the effect cannot run distributed: the driver
    /// then refuses the model, naming the effect.
    fn accumulate_owned(
        &self,
        _ctx: &StepContext<'_>,
        _halo: &mut dyn HaloExchange,
        _force: &mut [Vector3<f64>],
        _torque: &mut [Vector3<f64>],
    ) -> bool {
        false
    }
}

/// `Ok(())` for a finite coefficient `>= 0`, else [`ShellError::InvalidParameter`].
fn non_negative(name: &'static str, value: f64) -> Result<()> {
    if value.is_finite() && value >= 0.0 {
        Ok(())
    } else {
        Err(ShellError::InvalidParameter {
            name,
            value,
            reason: "must be finite and >= 0",
        })
    }
}

/// Monaghan artificial viscosity in Total Lagrangian form.
///
/// For an approaching pair (`v_ij · x_ij < 0`, `x_ij = x_i - x_j`):
/// `μ_ij = h_ij v_ij·x_ij / (|x_ij|² + 0.01 h_ij²)` (`h_ij` the pair smoothing length), `Π_ij = -α c μ_ij + β μ_ij²` [m²/s²], and
/// `f_i += Σ_j V0_i V0_j (ρ t̄)_ij Π_ij |W'(|X_i - X_j|)| x_ij / |x_ij|`, with `c` the plate
/// wave speed. Pairwise antisymmetric: conserves linear momentum.
#[derive(Debug, Clone)]
pub struct ArtificialViscosity {
    /// Linear coefficient `α` \[-\].
    pub alpha: f64,
    /// Quadratic coefficient `β` \[-\].
    pub beta: f64,
    coef: Vec<f64>,
    c: f64,
}

impl ArtificialViscosity {
    /// Coefficients `α`, `β` (both ≥ 0, finite).
    pub fn new(alpha: f64, beta: f64) -> Result<Self> {
        non_negative("alpha", alpha)?;
        non_negative("beta", beta)?;
        Ok(Self {
            alpha,
            beta,
            coef: Vec::new(),
            c: 0.0,
        })
    }
}

impl Effect for ArtificialViscosity {
    fn energy_kind(&self) -> EnergyKind {
        EnergyKind::Damping
    }
    fn name(&self) -> &str {
        "artificial_viscosity"
    }
    fn init(&mut self, ctx: &SetupContext<'_>) -> Result<()> {
        let g = ctx.geometry;
        let nb = &g.neighbours;
        let rho = ctx.material.density;
        self.c = ctx.material.wave_speed();
        self.coef = (0..g.len())
            .flat_map(|i| nb.range(i).map(move |p| (i, p)))
            .map(|(i, p)| {
                let j = nb.index[p] as usize;
                let t = 0.5 * (g.thickness[i] + g.thickness[j]);
                let r = g.pair_distance(i, p);
                let h = g.pair_smoothing(i, j);
                g.area[i] * g.area[j] * rho * t * ctx.kernel.dw_dr(r, h).abs()
            })
            .collect();
        Ok(())
    }
    fn accumulate(
        &self,
        ctx: &StepContext<'_>,
        force: &mut [Vector3<f64>],
        _torque: &mut [Vector3<f64>],
    ) {
        let g = ctx.geometry;
        let nb = &g.neighbours;
        let (c, a, b) = (self.c, self.alpha, self.beta);
        for_each(ctx.parallelism, force, |i, f| {
            let mut acc = Vector3::zeros();
            for p in nb.range(i) {
                let j = nb.index[p] as usize;
                let xij = ctx.x[i] - ctx.x[j];
                let vx = (ctx.v[i] - ctx.v[j]).dot(&xij);
                if vx < 0.0 {
                    let h = g.pair_smoothing(i, j);
                    let r2 = xij.norm_squared();
                    let mu = h * vx / (r2 + 0.01 * h * h);
                    let pi = -a * c * mu + b * mu * mu;
                    acc += xij * (self.coef[p] * pi / r2.sqrt());
                }
            }
            *f += acc;
        });
    }
    /// The viscous force vanishes at rest, and so does its derivative with respect to
    /// the positions: no static stiffness.
    fn tangent(&self, _ctx: &StepContext<'_>, _sink: &mut dyn TangentSink) -> bool {
        true
    }
}

/// Hourglass control: a penalty on the part of the relative position of two neighbours
/// that the particles' own deformation gradients do not explain (after Ganzenmüller 2015,
/// here on the full vector so that transverse checkerboard modes of a flat sheet are
/// controlled too), applied as the *exact* variation of its energy.
///
/// For a pair with reference offset `ΔX_ij = X_j - X_i` and current `x_ij = x_j - x_i`,
/// `δ_ij = ½ (F_i + F_j) ΔX_ij - x_ij`, with `F_i = [A_i | d_i] G0_i⁻¹` the mid-surface
/// deformation gradient (global → global) of the stress pass (first-order CSPM by
/// default). By the trapezoidal rule `δ_ij` vanishes for every field `F` is exact for
/// and for the quadratic part of a smooth field on point-symmetric neighbourhoods;
/// zero-energy (odd–even) modes, to which the nodal gradient is blind, keep an `O(1)`
/// penalty.
///
/// The penalty is split along the pair's mean director `n̄ = (d_i + d_j)/|d_i + d_j|`:
/// the tangential part is weighted by the membrane stiffness `E t`, the transverse part
/// by the bending stiffness scale `E t³/h²`, so that each competes with the physics it
/// can pollute:
/// `Π_hg = ½ Σ_{pairs} (k_t |δ_t|² + k_n |δ_n|²)` ([`HourglassControl::energy`]), with
/// `k_t = c_hg E t̄ V0_i V0_j W(|ΔX_ij|, h_ij)/|ΔX_ij|²`, `k_n = (t̄/h_ij)² k_t`
/// (`h_ij` the pair smoothing length, [`ReferenceGeometry::pair_smoothing`]).
///
/// The generalised forces are `f = -∂Π_hg/∂x`, `G = -∂Π_hg/∂d`, `τ = d × G`, with every
/// dependence taken: with `r_ij = k_t δ_t + k_n δ_n`,
///
/// * directly through `x_ij`: `f_i ← -Σ_j r_ij`;
/// * through the gradients: the conjugate `Ψ_i = ∂Π_hg/∂F_i = ½ Σ_j r_ij ⊗ ΔX_ij`
///   becomes `P_i = Ψ_i G0_i⁻ᵀ`, whose first two columns are conjugate to `A_i` and
///   whose third is conjugate to `d_i`; they go through the transpose of the gradient
///   like the shell's stresses ([`crate::shell`] pass 2):
///   `f_i ← P_i σ_i - Σ_j P_j w_ji`, `G_i ← -P_i[:, 2]` (`w_ij` the gradient weights
///   `V0_j g_ij`, `σ_i = Σ_j w_ij`);
/// * through `n̄`: `G_i ← -Σ_j (k_n - k_t)(n̄·δ_ij) δ_t,ij / |d_i + d_j|`.
///
/// So the stabilisation is conservative (its work is exactly `-ΔΠ_hg`), pairwise
/// momentum conserving, zero for rigid motions, and — because `Π_hg = O(h⁴)` per unit
/// area for smooth fields — its force vanishes under refinement: the converged answer
/// does not depend on `c_hg` (docs/theory.md §6). Dropping the middle term (`F` held
/// fixed, the force of the previous release) leaves an `O(1)` biharmonic force of order
/// `c_hg E t³ w''''` that stiffens bending at every resolution.
///
/// [`with_second_order_gradient`](Self::with_second_order_gradient) builds `F_i` from the
/// effect's own second-order weights instead (`A_i = Σ_j (x_j - x_i) ⊗ q_ij`,
/// `G0_i = [Σ_j ΔX_ij ⊗ q_ij | n0_i]`, the weights of
/// [`crate::sph::GradientCorrection::Quadratic`], computed once), so that
/// `δ_ij = O(|ΔX|³)` at edges too, at the cost of one more neighbour loop per step.
#[derive(Debug)]
pub struct HourglassControl {
    /// Dimensionless coefficient `c_hg` \[-\].
    pub coefficient: f64,
    first_order: bool,
    /// per pair, `[k_t, k_n]` \[N/m\]
    coef: Vec<[f64; 2]>,
    /// second-order option: its own gradient weights (empty otherwise)
    own: Option<OwnGradient>,
    scratch: std::sync::Mutex<HourglassScratch>,
}

/// The second-order gradient of [`HourglassControl::with_second_order_gradient`].
#[derive(Debug, Clone)]
struct OwnGradient {
    /// per pair, `V0_j q_ij` (local tangent axes) \[m\]
    weight: Vec<[f64; 2]>,
    /// per pair `(i, j)`, the reverse pair's weight `V0_i q_ji` \[m\]
    weight_rev: Vec<[f64; 2]>,
    /// per particle, `Σ_j V0_j q_ij` \[m\]
    weight_sum: Vec<nalgebra::Vector2<f64>>,
    /// per particle, `G0⁻¹ = [a_i | n0_i]⁻¹` (global → local axes)
    metric: Vec<nalgebra::Matrix3<f64>>,
}

/// Per-particle terms of the hourglass force of one evaluation.
#[derive(Debug, Clone, Copy)]
struct HourglassConjugate {
    /// `P_i = Ψ_i G0_i⁻ᵀ` \[N·m\]
    p: nalgebra::Matrix3<f64>,
    /// `-Σ_j r_ij` \[N\]
    direct: Vector3<f64>,
    /// `Σ_j (k_n - k_t)(n̄·δ) δ_t / |d_i + d_j|` \[N\]
    director: Vector3<f64>,
}

impl Default for HourglassConjugate {
    fn default() -> Self {
        Self {
            p: nalgebra::Matrix3::zeros(),
            direct: Vector3::zeros(),
            director: Vector3::zeros(),
        }
    }
}

/// Scratch of [`HourglassControl`], rebuilt every evaluation.
#[derive(Debug, Default)]
struct HourglassScratch {
    f: Vec<nalgebra::Matrix3<f64>>,
    conj: Vec<HourglassConjugate>,
}

impl Clone for HourglassControl {
    fn clone(&self) -> Self {
        Self {
            coefficient: self.coefficient,
            first_order: self.first_order,
            coef: self.coef.clone(),
            own: self.own.clone(),
            scratch: std::sync::Mutex::new(HourglassScratch::default()),
        }
    }
}

/// The coefficient `c_hg` of the default stabilisation \[-\] (docs/theory.md §6).
pub const DEFAULT_HOURGLASS: f64 = 0.2;

/// The terms of pair `(i, j)`: `δ_ij`, `n̄`, `n̄·δ` and `|d_i + d_j|`.
#[inline(always)]
fn hourglass_pair(
    fsum: &nalgebra::Matrix3<f64>,
    dx0: &Vector3<f64>,
    xij: &Vector3<f64>,
    dsum: &Vector3<f64>,
) -> (Vector3<f64>, Vector3<f64>, f64, f64) {
    let delta = fsum * dx0 * 0.5 - xij;
    let len = dsum.norm();
    let nbar = dsum / len;
    (delta, nbar, nbar.dot(&delta), len)
}

impl HourglassControl {
    /// A penalty of strength `c_hg` (finite, ≥ 0; see docs/theory.md for the measured choice).
    pub fn new(coefficient: f64) -> Result<Self> {
        non_negative("hourglass coefficient", coefficient)?;
        Ok(Self {
            coefficient,
            first_order: true,
            coef: Vec::new(),
            own: None,
            scratch: std::sync::Mutex::new(HourglassScratch::default()),
        })
    }

    /// `F` in `δ` from the effect's own second-order weights instead of the stress pass's
    /// gradient (measured in docs/theory.md §6; not the default).
    #[must_use]
    pub fn with_second_order_gradient(mut self) -> Self {
        self.first_order = false;
        self
    }

    /// `G0_i⁻¹` of the gradient `F_i = [A_i | d_i] G0_i⁻¹` the penalty uses.
    #[inline(always)]
    fn inverse_metric(&self, g: &ReferenceGeometry, i: usize) -> nalgebra::Matrix3<f64> {
        match &self.own {
            Some(own) => own.metric[i],
            // G0⁻¹ = H Q0ᵀ
            None => {
                let q0 = nalgebra::Matrix3::from_columns(&[g.e1[i], g.e2[i], g.normal[i]]);
                g.metric[i] * q0.transpose()
            }
        }
    }

    /// The deformation gradients `F_i` (global → global) the penalty uses, for the real
    /// particles and then (`out` longer than `n`) their mirror images, `F_g = T F_s T`.
    fn gradients(&self, ctx: &StepContext<'_>, out: &mut [nalgebra::Matrix3<f64>]) {
        let g = ctx.geometry;
        let n = g.len();
        let (real, ghost) = out.split_at_mut(n);
        match &self.own {
            None => {
                for (f, s) in real.iter_mut().zip(ctx.stress) {
                    *f = s.fm;
                }
            }
            Some(own) => self.own_gradients(ctx, own, real),
        }
        let gh = g.ghosts();
        for (k, f) in ghost.iter_mut().enumerate() {
            let (s, im) = gh.of(n + k);
            *f = im.matrix * real[s] * im.matrix;
        }
    }

    /// `F_i` from the option's own second-order weights.
    fn own_gradients(
        &self,
        ctx: &StepContext<'_>,
        own: &OwnGradient,
        out: &mut [nalgebra::Matrix3<f64>],
    ) {
        let nb = &ctx.geometry.neighbours;
        for_each(ctx.parallelism, out, |i, f| {
            let xi = ctx.x[i];
            let mut a = nalgebra::Matrix3::zeros();
            for p in nb.range(i) {
                let j = nb.index[p] as usize;
                let u = ctx.x[j] - xi;
                let q = own.weight[p];
                for r in 0..3 {
                    a[(r, 0)] += u[r] * q[0];
                    a[(r, 1)] += u[r] * q[1];
                }
            }
            a.set_column(2, &ctx.d[i]);
            *f = a * own.metric[i];
        });
    }

    /// Pass A of [`Effect::accumulate`] for particle `i`: the direct force, `P_i` and the
    /// `n̄` term, with `F_j = f_of(j)`.
    #[inline(always)]
    fn conjugate_of(
        &self,
        ctx: &StepContext<'_>,
        f_of: &impl Fn(usize) -> nalgebra::Matrix3<f64>,
        i: usize,
    ) -> HourglassConjugate {
        let g = ctx.geometry;
        let nb = &g.neighbours;
        let fi = f_of(i);
        let mut psi = nalgebra::Matrix3::zeros();
        let mut direct = Vector3::zeros();
        let mut director = Vector3::zeros();
        for p in nb.range(i) {
            let j = nb.index[p] as usize;
            let dx0 = g.position[j] - g.position[i];
            let (delta, nbar, dn, len) = hourglass_pair(
                &(fi + f_of(j)),
                &dx0,
                &(ctx.x[j] - ctx.x[i]),
                &(ctx.d[i] + ctx.d[j]),
            );
            let dt = delta - nbar * dn;
            let [kt, kn] = self.coef[p];
            let r = dt * kt + nbar * (dn * kn);
            direct -= r;
            psi += r * (dx0 * 0.5).transpose();
            director += dt * ((kn - kt) * dn / len);
        }
        HourglassConjugate {
            p: psi * self.inverse_metric(g, i).transpose(),
            direct,
            director,
        }
    }

    /// Pass B of [`Effect::accumulate`]: `P` through the transpose of the gradient, added
    /// to the slots `range` of `force` and `torque` (`conj` current for those particles'
    /// neighbours).
    fn apply_conjugates(
        &self,
        ctx: &StepContext<'_>,
        conj: &[HourglassConjugate],
        range: std::ops::Range<usize>,
        force: &mut [Vector3<f64>],
        torque: &mut [Vector3<f64>],
    ) {
        let g = ctx.geometry;
        let nb = &g.neighbours;
        let (rev, sum): (&[[f64; 2]], &[nalgebra::Vector2<f64>]) = match &self.own {
            Some(own) => (&own.weight_rev, &own.weight_sum),
            None => (&nb.grad_rev, &g.grad_sum),
        };
        let lo = range.start;
        let (force, torque) = (&mut force[range.clone()], &mut torque[range]);
        for_each2_from(ctx.parallelism, lo, force, torque, |i, f, t| {
            let c = &conj[i];
            let mut acc = c.direct + c.p.column(0) * sum[i].x + c.p.column(1) * sum[i].y;
            for p in nb.range(i) {
                let pj = &conj[nb.index[p] as usize].p;
                acc -= pj.column(0) * rev[p][0] + pj.column(1) * rev[p][1];
            }
            *f += acc;
            *t += ctx.d[i].cross(&(-(c.p.column(2) + c.director)));
        });
    }

    /// The penalty energy `Π_hg` \[J\] of the current state (to compare with the strain
    /// energy; also [`Effect::stored_energy`]).
    pub fn energy(&self, ctx: &StepContext<'_>) -> f64 {
        let g = ctx.geometry;
        let nb = &g.neighbours;
        let mut f = vec![nalgebra::Matrix3::identity(); g.ghosts().total()];
        self.gradients(ctx, &mut f);
        let mut e = 0.0;
        for i in 0..g.len() {
            for p in nb.range(i) {
                let j = nb.index[p] as usize;
                let (delta, _, dn, _) = hourglass_pair(
                    &(f[i] + f[j]),
                    &(g.position[j] - g.position[i]),
                    &(ctx.x[j] - ctx.x[i]),
                    &(ctx.d[i] + ctx.d[j]),
                );
                let [kt, kn] = self.coef[p];
                // every pair is met twice
                e += 0.25 * (kt * (delta.norm_squared() - dn * dn) + kn * dn * dn);
            }
        }
        e
    }

    /// The second-order gradient weights of the option, with their reverse pairs, sums
    /// and metric.
    fn own_gradient(ctx: &SetupContext<'_>) -> Result<OwnGradient> {
        use nalgebra::{Matrix3, Vector2};
        let g = ctx.geometry;
        let nb = &g.neighbours;
        let mut weight = nb.grad.clone();
        let mut metric = Vec::with_capacity(g.len());
        let mut fit: Vec<(Vector2<f64>, f64)> = Vec::new();
        for i in 0..g.len() {
            let rg = nb.range(i);
            fit.clear();
            fit.extend(rg.clone().map(|p| {
                let j = nb.index[p] as usize;
                let dx = g.position[j] - g.position[i];
                let r = g.pair_distance(i, p);
                (
                    Vector2::new(g.e1[i].dot(&dx), g.e2[i].dot(&dx)),
                    g.area[j] * ctx.kernel.w(r, g.pair_smoothing(i, j)),
                )
            }));
            let mut q = weight[rg.clone()].to_vec();
            let limit = quadratic_max_condition(DEFAULT_MAX_CONDITION);
            // an ill-conditioned fit keeps the first-order weights of this particle
            if quadratic_weights(i, &fit, g.smoothing[i], limit, &mut q).is_ok() {
                weight[rg.clone()].copy_from_slice(&q);
            }
            // a_i = Σ_j ΔX_ij ⊗ q_ij (local axes), G0_i = [a_i | n0_i]
            let mut a = Matrix3::zeros();
            for p in rg {
                let j = nb.index[p] as usize;
                let dx = g.position[j] - g.position[i];
                let q = weight[p];
                for r in 0..3 {
                    a[(r, 0)] += dx[r] * q[0];
                    a[(r, 1)] += dx[r] * q[1];
                }
            }
            a.set_column(2, &g.normal[i]);
            metric.push(a.try_inverse().ok_or_else(|| {
                ShellError::Geometry(format!(
                    "hourglass control: singular reference metric at particle {i}"
                ))
            })?);
        }
        let weight_rev = nb.reversed(&weight, "hourglass control: pairs")?;
        let weight_sum = (0..g.len())
            .map(|i| {
                nb.range(i).fold(Vector2::zeros(), |s, p| {
                    s + Vector2::new(weight[p][0], weight[p][1])
                })
            })
            .collect();
        Ok(OwnGradient {
            weight,
            weight_rev,
            weight_sum,
            metric,
        })
    }
}

impl Effect for HourglassControl {
    fn energy_kind(&self) -> EnergyKind {
        EnergyKind::Stabilisation
    }
    fn name(&self) -> &str {
        "hourglass_control"
    }
    fn stored_energy(&self, ctx: &StepContext<'_>) -> f64 {
        self.energy(ctx)
    }
    fn init(&mut self, ctx: &SetupContext<'_>) -> Result<()> {
        let g = ctx.geometry;
        let nb = &g.neighbours;
        let e = ctx.material.youngs_modulus;
        let c = self.coefficient;
        self.coef = (0..g.len())
            .flat_map(|i| nb.range(i).map(move |p| (i, p)))
            .map(|(i, p)| {
                let j = nb.index[p] as usize;
                let t = 0.5 * (g.thickness[i] + g.thickness[j]);
                let r = g.pair_distance(i, p);
                let h = g.pair_smoothing(i, j);
                let k = c * e * t * g.area[i] * g.area[j] * ctx.kernel.w(r, h) / (r * r);
                [k, k * (t / h) * (t / h)]
            })
            .collect();
        self.own = if self.first_order {
            None
        } else {
            Some(Self::own_gradient(ctx)?)
        };
        Ok(())
    }
    fn accumulate(
        &self,
        ctx: &StepContext<'_>,
        force: &mut [Vector3<f64>],
        torque: &mut [Vector3<f64>],
    ) {
        let g = ctx.geometry;
        let n = g.len();
        let total = g.ghosts().total();
        // a poisoned lock only means another step panicked; the scratch is rebuilt anyway
        let mut scratch = self.scratch.lock().unwrap_or_else(|e| e.into_inner());
        let HourglassScratch { f, conj } = &mut *scratch;
        conj.resize(total, HourglassConjugate::default());
        // F_j: with the first-order default the stress pass's F_m read in place (only the
        // mirror images are formed, not a 72 B copy per particle), else the option's own
        let own = self.own.is_some();
        if own {
            f.resize(total, nalgebra::Matrix3::identity());
            self.gradients(ctx, f);
        } else {
            f.resize(total - n, nalgebra::Matrix3::identity());
            let gh = g.ghosts();
            for (k, fg) in f.iter_mut().enumerate() {
                let (s, im) = gh.of(n + k);
                *fg = im.matrix * ctx.stress[s].fm * im.matrix;
            }
        }
        let fs: &[nalgebra::Matrix3<f64>] = f;
        let f_of = |j: usize| {
            if own {
                fs[j]
            } else if j < n {
                ctx.stress[j].fm
            } else {
                fs[j - n]
            }
        };
        // pass A: per particle, the direct force, Ψ_i (→ P_i) and the n̄ term; a mirror
        // particle's P is the image of its source's, `P_g = T P_s` (as for the stresses,
        // `shell::mirror_conjugates`)
        let (real_conj, ghost_conj) = conj.split_at_mut(n);
        for_each(ctx.parallelism, real_conj, |i, c| {
            *c = self.conjugate_of(ctx, &f_of, i)
        });
        let gh = g.ghosts();
        for (k, c) in ghost_conj.iter_mut().enumerate() {
            let (s, im) = gh.of(n + k);
            c.p = im.matrix * real_conj[s].p;
        }
        // pass B: P through the transpose of the gradient
        self.apply_conjugates(ctx, conj, 0..n, force, torque);
    }
    fn accumulate_owned(
        &self,
        ctx: &StepContext<'_>,
        halo: &mut dyn HaloExchange,
        force: &mut [Vector3<f64>],
        torque: &mut [Vector3<f64>],
    ) -> bool {
        let g = ctx.geometry;
        // the option's own gradient of a halo particle needs positions two rings out, and
        // mirror particles need their sources: neither is distributed
        if self.own.is_some() || g.has_ghosts() {
            return false;
        }
        let n = g.len();
        let owned = halo.owned();
        let mut scratch = self.scratch.lock().unwrap_or_else(|e| e.into_inner());
        let conj = &mut scratch.conj;
        conj.resize(n, HourglassConjugate::default());
        let f_of = |j: usize| ctx.stress[j].fm;
        let lo = owned.start;
        for_each_from(ctx.parallelism, lo, &mut conj[owned.clone()], |i, c| {
            *c = self.conjugate_of(ctx, &f_of, i)
        });
        // the neighbours' P_j (pass B reads only P of the neighbours)
        let (halo_particles, values) = halo.exchange(9, &|i, buf| {
            buf.copy_from_slice(conj[i].p.as_slice());
        });
        for (&j, v) in halo_particles.iter().zip(values.chunks_exact(9)) {
            conj[j as usize].p = nalgebra::Matrix3::from_column_slice(v);
        }
        self.apply_conjugates(ctx, conj, owned, force, torque);
        true
    }
    /// The exact tangent: the Hessian of `Π_hg`. Per pair (`φ = ½ (k_t |δ|² + c s²)`,
    /// `c = k_n - k_t`, `s = n̄·δ`; the neighbour list holds it twice), `δ` is linear,
    /// `δ = Σ_k c_k x_k + e_i d_i + e_j d_j`, with `c_k` from
    /// `½ (F_i + F_j) ΔX - (x_j - x_i)` through the gradient weights (`F_i ΔX =
    /// A_i v_i[0..2] + d_i v_i[2]`, `v_i = G0_i⁻¹ ΔX`, `e_i = ½ v_i[2]`). With
    /// `P = k_t I + c n̄n̄ᵀ`, `P_n = I - n̄n̄ᵀ`, `L = |d_i + d_j|` and
    /// `g_a = ∂s/∂d_a = e_a n̄ + P_n δ/L`:
    ///
    /// * `∂²φ/∂x_k∂x_l = c_k c_l P`;
    /// * `∂²φ/∂x_k∂d_a = c_k (k_t e_a I + c (n̄ g_aᵀ + s P_n/L))`;
    /// * `∂²φ/∂d_a∂d_b = k_t e_a e_b I + c (g_a g_bᵀ + s ((e_a + e_b) P_n/L + H_n))`,
    ///   `H_n = (3 s n̄n̄ᵀ - s I - δn̄ᵀ - n̄δᵀ)/L²` (the Hessian of `δ·n̄` in `d_i + d_j`).
    ///
    /// Forces and torques follow from `f = -∂Π/∂x`, `τ = d × G`, `G = -∂Π/∂d`, with the
    /// director rotated by `δd = θ × d` (so `∂τ_a/∂θ_a` also carries `[G_a]× [d_a]×`).
    /// The pair couples the neighbourhoods of `i` and `j` (three neighbour hops apart).
    fn tangent(&self, ctx: &StepContext<'_>, sink: &mut dyn TangentSink) -> bool {
        use crate::model::skew;
        use nalgebra::Matrix3;
        let g = ctx.geometry;
        let nb = &g.neighbours;
        let n = g.len();
        let (w, sum): (&[[f64; 2]], &[nalgebra::Vector2<f64>]) = match &self.own {
            Some(own) => (&own.weight, &own.weight_sum),
            None => (&nb.grad, &g.grad_sum),
        };
        // with symmetry planes the pairs reach mirror particles (indices n.., their sources'
        // images, which the sink folds back) and, through a ghost's `F_g = T F_s T`, the
        // images of its source's whole row (`Ghosts::virtual_index`)
        let gh = g.ghosts();
        let total = n + gh.len();
        // a ghost of a ghost is the composition of the two images (exclusive or of their
        // planes); a model whose images do not close under it has no tangent here
        let closed = gh.images.iter().all(|a| {
            gh.images.iter().all(|b| {
                a.planes == b.planes || gh.image_with_planes(a.planes ^ b.planes).is_some()
            })
        });
        if !closed {
            return false;
        }
        let mut f = vec![Matrix3::identity(); total];
        self.gradients(ctx, &mut f);
        let minv: Vec<Matrix3<f64>> = (0..n).map(|i| self.inverse_metric(g, i)).collect();
        let id = Matrix3::identity();
        // G_a = -∂Π/∂d_a, for the rotation's geometric term
        let mut gdir = vec![Vector3::zeros(); total];
        let mut coef: Vec<(usize, f64)> = Vec::new();
        // the coefficients of x in ½ F_a ΔX (v = G0_a⁻¹ ΔX): -½ σ_a·v for a, ½ w_ak·v for
        // its neighbours; a ghost a = T(s) reads its source's row at v = G0_s⁻¹ T ΔX, each
        // member under a's image. Returns `e_a = ½ v[2]`, the coefficient of `d_a`.
        let spread = |a: usize, dx0: &Vector3<f64>, out: &mut Vec<(usize, f64)>| -> f64 {
            let (s, image) = if a < n { (a, None) } else { gh.resolve(a) };
            let v = minv[s] * image.map_or(*dx0, |im| im.matrix * dx0);
            out.push((a, -0.5 * (sum[s].x * v.x + sum[s].y * v.y)));
            for q in nb.range(s) {
                let k = nb.index[q] as usize;
                let c = 0.5 * (w[q][0] * v.x + w[q][1] * v.y);
                let Some(im) = image else {
                    out.push((k, c));
                    continue;
                };
                let (sk, imk) = if k < n { (k, None) } else { gh.resolve(k) };
                let planes = im.planes ^ imk.map_or(0, |x| x.planes);
                let at = match gh.image_with_planes(planes) {
                    Some(m) => gh.virtual_index(sk, m),
                    None => sk,
                };
                out.push((at, c));
            }
            0.5 * v.z
        };
        for i in 0..n {
            for p in nb.range(i) {
                let j = nb.index[p] as usize;
                // the pair met from j gives the same φ (δ_ji = -δ_ij): once, twice over;
                // a pair with a mirror particle and its mirror pair (s, T(i)) are both in
                // rows of real particles and are met once each
                if j < i {
                    continue;
                }
                let twice = if j < n { 2.0 } else { 1.0 };
                let dx0 = g.position[j] - g.position[i];
                let (delta, nbar, s, len) = hourglass_pair(
                    &(f[i] + f[j]),
                    &dx0,
                    &(ctx.x[j] - ctx.x[i]),
                    &(ctx.d[i] + ctx.d[j]),
                );
                let [kt, kn] = self.coef[p];
                let (kt, kn) = (twice * kt, twice * kn);
                let c = kn - kt;
                coef.clear();
                let ei = spread(i, &dx0, &mut coef);
                let ej = spread(j, &dx0, &mut coef);
                coef.push((i, 1.0));
                coef.push((j, -1.0));
                coef.sort_unstable_by_key(|e| e.0);
                coef.dedup_by(|b, a| {
                    if a.0 == b.0 {
                        a.1 += b.1;
                        true
                    } else {
                        false
                    }
                });
                let nn = nbar * nbar.transpose();
                let pm = id * kt + nn * c;
                let pn = id - nn;
                let pnd = pn * delta / len;
                let dir = [(i, ei, nbar * ei + pnd), (j, ej, nbar * ej + pnd)];
                for (a, e, ga) in &dir {
                    gdir[*a] -= (delta * (kt * e) + ga * (c * s)) * 0.5;
                }
                sink.add_outer(&coef, &(pm * -0.5));
                for &(k, ck) in &coef {
                    for (a, e, ga) in &dir {
                        let hxd = (id * (kt * e) + (nbar * ga.transpose() + pn * (s / len)) * c)
                            * (0.5 * ck);
                        let da = skew(&ctx.d[*a]);
                        sink.add(k, false, *a, true, &(hxd * da));
                        sink.add(*a, true, k, false, &(-(da * hxd.transpose())));
                    }
                }
                let hn =
                    (nn * (3.0 * s) - id * s - delta * nbar.transpose() - nbar * delta.transpose())
                        / (len * len);
                for (a, ea, ga) in &dir {
                    for (b, eb, gb) in &dir {
                        let hdd = (id * (kt * ea * eb)
                            + (ga * gb.transpose() + (pn * ((ea + eb) / len) + hn) * s) * c)
                            * 0.5;
                        let m = skew(&ctx.d[*a]) * hdd * skew(&ctx.d[*b]);
                        sink.add(*a, true, *b, true, &m);
                    }
                }
            }
        }
        for (a, ga) in gdir.iter().enumerate() {
            sink.add(a, true, a, true, &(skew(ga) * skew(&ctx.d[a])));
        }
        true
    }
}

/// Per-particle conjugates of the Kelvin–Voigt dissipation function, scaled by the
/// particle area `V0` like [`crate::shell::Conjugates`] (scratch of [`KelvinVoigtDamping`]).
#[derive(Debug, Clone, Copy, Default)]
struct RateStress {
    /// `V0 ∂r/∂Ȧ` \[N·m\].
    pa: nalgebra::Matrix3x2<f64>,
    /// `V0 ∂r/∂Ḋ` \[N·m²\].
    pd: nalgebra::Matrix3x2<f64>,
    /// `V0 ∂r/∂ḋ` \[N·m\].
    s: Vector3<f64>,
}

/// Kelvin–Voigt numerical damping: a viscous stress proportional to the rate of the
/// generalised (objective) strains, applied in the symmetric (variational) form as the
/// derivative of a Rayleigh dissipation function, so it is exactly dissipative and
/// vanishes at rest (a static answer is unchanged).
///
/// Rates at particle `i` with the corrected gradients of [`crate::shell`]:
/// `Ȧ_i = Σ_j V0_j (v_j - v_i) ⊗ g_ij`, `ḋ_i = ω_i × d_i`,
/// `Ḋ_i = Σ_j V0_j (ḋ_j - ḋ_i) ⊗ g_ij`, hence
/// `Ḟ̂_m = [Ȧ | ḋ] H`, `Ḟ̂_b = [Ḋ - [Ȧ | ḋ] K | 0] H`. The objective strain rates are
///
/// * membrane + transverse shear `Ė = sym(F̂_mᵀ Ḟ̂_m)` \[1/s\],
/// * bending `κ̇ = sym(F̂_mᵀ Ḟ̂_b + Ḟ̂_mᵀ F̂_b)` \[1/(m s)\],
///
/// both zero for any rigid motion (`Ḟ̂ = W F̂`, `W` skew). The dissipation function is
/// `ℛ = Σ_i V0_i ½ η E t_i (|Ė_i|² + t_i²/12 |κ̇_i|²)` \[W\] with the retardation time
/// `η` \[s\]. With `S_m = η E t Ė`, `S_b = η E t³/12 κ̇`, `Ñ = (F̂_m S_m + F̂_b S_b) Hᵀ` and
/// `M̃ = F̂_m S_b Hᵀ`, the conjugates are `P_A = Ñ₁₂ - M̃₁₂ K₁₂ᵀ`, `P_D = M̃₁₂`,
/// `s = ñ₃ - M̃₁₂ k₃ᵀ` (the same structure as [`crate::shell`]), and the generalised
/// forces are `f = -∂ℛ/∂v`, `G = -∂ℛ/∂ḋ`, `τ = d × G`:
/// `f_i = V0_i (P_A,i σ_i - Σ_j V0_j P_A,j g_ji)`,
/// `G_i = V0_i (P_D,i σ_i - Σ_j V0_j P_D,j g_ji - s_i)` (the internal-force pass of
/// [`crate::shell`] with the rate conjugates in place of the stresses).
/// Their power is `Σ f·v + τ·ω = -2ℛ ≤ 0`.
///
/// A mode of circular frequency `ω` gets a damping ratio of about `ζ = η ω / 2`, so high
/// (grid-scale) modes are damped most. The term is explicit: with `Δt_c` the critical
/// step, it reduces the stable step by a factor of about `√(1 + ζ²) - ζ` at
/// `ζ ≈ η/Δt_c`; keep `η` below about `0.1 Δt_c` ([`crate::solve::Simulation::critical_time_step`]).
#[derive(Debug)]
pub struct KelvinVoigtDamping {
    /// Retardation time `η` \[s\].
    pub retardation_time: f64,
    /// `η E t` per particle \[N·s/m\].
    coef: Vec<f64>,
    scratch: std::sync::Mutex<Vec<RateStress>>,
}

impl KelvinVoigtDamping {
    /// Damping with retardation time `η` \[s\] (finite, ≥ 0).
    pub fn new(retardation_time: f64) -> Result<Self> {
        non_negative("retardation_time", retardation_time)?;
        Ok(Self {
            retardation_time,
            coef: Vec::new(),
            scratch: std::sync::Mutex::new(Vec::new()),
        })
    }

    /// The dissipation rate `2ℛ = -(Σ f·v + τ·ω)` \[W\] of the current state.
    pub fn dissipation(&self, ctx: &StepContext<'_>) -> f64 {
        let g = ctx.geometry;
        (0..g.len())
            .map(|i| {
                let (e, k) = self.rates(ctx, i);
                let t = g.thickness[i];
                g.area[i] * self.coef[i] * (e.norm_squared() + t * t / 12.0 * k.norm_squared())
            })
            .sum()
    }

    /// `ḋ_i = ω_i × d_i`.
    #[inline]
    fn ddot(ctx: &StepContext<'_>, i: usize) -> Vector3<f64> {
        ctx.omega[i].cross(&ctx.d[i])
    }

    /// `(Ḟ̂_m, Ḟ̂_b)` of particle `i`.
    fn rate_gradients(
        ctx: &StepContext<'_>,
        i: usize,
    ) -> (nalgebra::Matrix3<f64>, nalgebra::Matrix3<f64>) {
        use nalgebra::{Matrix3, Matrix3x2};
        let g = ctx.geometry;
        let nb = &g.neighbours;
        let (vi, di) = (ctx.v[i], Self::ddot(ctx, i));
        let mut a = Matrix3x2::zeros();
        let mut dd = Matrix3x2::zeros();
        for p in nb.range(i) {
            let j = nb.index[p] as usize;
            let gr = nb.grad[p];
            let dv = ctx.v[j] - vi;
            let dn = Self::ddot(ctx, j) - di;
            for r in 0..3 {
                a[(r, 0)] += dv[r] * gr[0];
                a[(r, 1)] += dv[r] * gr[1];
                dd[(r, 0)] += dn[r] * gr[0];
                dd[(r, 1)] += dn[r] * gr[1];
            }
        }
        let h = &g.metric[i];
        let ad = Matrix3::from_columns(&[a.column(0).into(), a.column(1).into(), di]);
        let bend = if g.flat { dd } else { dd - ad * g.curvature[i] };
        let b3 = Matrix3::from_columns(&[
            bend.column(0).into(),
            bend.column(1).into(),
            Vector3::zeros(),
        ]);
        (ad * h, b3 * h)
    }

    /// Objective strain rates `(Ė, κ̇)` of particle `i`, plus the gradients used.
    fn rates(
        &self,
        ctx: &StepContext<'_>,
        i: usize,
    ) -> (nalgebra::Matrix3<f64>, nalgebra::Matrix3<f64>) {
        let (fm, fb) = ctx.geometry.deformation_gradient(i, ctx.x, ctx.d);
        let (rm, rb) = Self::rate_gradients(ctx, i);
        let sym = |m: nalgebra::Matrix3<f64>| (m + m.transpose()) * 0.5;
        (
            sym(fm.transpose() * rm),
            sym(fm.transpose() * rb + rm.transpose() * fb),
        )
    }
}

impl Effect for KelvinVoigtDamping {
    fn energy_kind(&self) -> EnergyKind {
        EnergyKind::Damping
    }
    fn name(&self) -> &str {
        "kelvin_voigt"
    }
    fn init(&mut self, ctx: &SetupContext<'_>) -> Result<()> {
        let e = ctx.material.youngs_modulus;
        self.coef = ctx
            .geometry
            .thickness
            .iter()
            .map(|t| self.retardation_time * e * t)
            .collect();
        Ok(())
    }
    fn accumulate(
        &self,
        ctx: &StepContext<'_>,
        force: &mut [Vector3<f64>],
        torque: &mut [Vector3<f64>],
    ) {
        use nalgebra::Matrix3x2;
        let g = ctx.geometry;
        let n = g.len();
        // a poisoned lock only means another step panicked; the scratch is rebuilt anyway
        let mut scratch = self.scratch.lock().unwrap_or_else(|e| e.into_inner());
        let gh = g.ghosts();
        scratch.resize(gh.total(), RateStress::default());
        let (real, ghost) = scratch.split_at_mut(n);
        for_each(ctx.parallelism, real, |i, o| {
            let (fm, fb) = g.deformation_gradient(i, ctx.x, ctx.d);
            let (rm, rb) = Self::rate_gradients(ctx, i);
            let sym = |m: nalgebra::Matrix3<f64>| (m + m.transpose()) * 0.5;
            let t = g.thickness[i];
            let sm = sym(fm.transpose() * rm) * self.coef[i];
            let sb = sym(fm.transpose() * rb + rm.transpose() * fb) * (self.coef[i] * t * t / 12.0);
            let ht = g.metric[i].transpose();
            let nt = (fm * sm + fb * sb) * ht;
            let mt = fm * sb * ht;
            let m12: Matrix3x2<f64> = mt.fixed_columns::<2>(0).into();
            let mut pa: Matrix3x2<f64> = nt.fixed_columns::<2>(0).into();
            let mut s: Vector3<f64> = nt.column(2).into();
            if !g.flat {
                let k = &g.curvature[i];
                pa -= m12 * k.fixed_rows::<2>(0).transpose();
                s -= m12 * k.row(2).transpose();
            }
            let v = g.area[i];
            *o = RateStress {
                pa: pa * v,
                pd: m12 * v,
                s: s * v,
            };
        });
        // mirror particles: the images of their sources' conjugates (`T P_s`)
        for (k, o) in ghost.iter_mut().enumerate() {
            let (s, im) = gh.of(n + k);
            o.pa = im.matrix * real[s].pa;
            o.pd = im.matrix * real[s].pd;
        }
        let st: &[RateStress] = &scratch;
        let nb = &g.neighbours;
        crate::parallel::for_each2(ctx.parallelism, force, torque, |i, f, tq| {
            let si = &st[i];
            let sig = g.grad_sum[i];
            let mut fa = si.pa * sig;
            let mut gd = si.pd * sig - si.s;
            for p in nb.range(i) {
                let j = nb.index[p] as usize;
                let gr = nb.grad_rev[p];
                let r = nalgebra::Vector2::new(gr[0], gr[1]);
                fa -= st[j].pa * r;
                gd -= st[j].pd * r;
            }
            *f += fa;
            *tq += ctx.d[i].cross(&gd);
        });
    }
    /// The viscous stress is linear in the rates and vanishes at rest with its
    /// derivative with respect to the positions: no static stiffness.
    fn tangent(&self, _ctx: &StepContext<'_>, _sink: &mut dyn TangentSink) -> bool {
        true
    }
}
