//! Optional physical and numerical effects, enabled one by one.
//!
//! An effect adds generalised forces to the step. Only effects a scene enables are in the
//! simulation's list, so an effect that is off costs nothing: no branch, no zero term.
//! Downstream crates add their own effects by implementing [`Effect`].

use std::fmt::Debug;

use nalgebra::{Matrix3, Vector3};

use crate::error::{Result, ShellError};
use crate::forces::GeneralisedStress;
use crate::kernel::Kernel;
use crate::kinematics::ReferenceGeometry;
use crate::loads::TimeFunction;
use crate::material::SaintVenantKirchhoff;
use crate::parallel::{Parallelism, for_each};

/// Read-only view of the set-up handed to [`Effect::init`].
#[derive(Debug, Clone, Copy)]
pub struct SetupContext<'a> {
    /// Reference geometry and neighbours.
    pub geometry: &'a ReferenceGeometry,
    /// Material.
    pub material: &'a SaintVenantKirchhoff,
    /// The kernel used for the neighbour list.
    pub kernel: &'a dyn Kernel,
}

/// Read-only view of the current state handed to [`Effect::accumulate`].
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
    /// ([`crate::simulation::Simulation::set_load_factor`]): `Some(λ)` while it replaces
    /// the time functions of the loads, `None` in dynamic runs. Effects that apply an
    /// external load scale it with [`Self::load_scale`], so it follows the quasi-static
    /// load path like a [`crate::loads::Load`].
    pub load_factor: Option<f64>,
    /// Parallelism for per-particle loops.
    pub parallelism: Parallelism,
}

impl StepContext<'_> {
    /// The factor an effect-borne external load with time dependence `tf` carries now
    /// \[-\]: the quasi-static load factor when one is set, else `tf(time)` — the same rule
    /// as for the [`crate::loads::Load`]s.
    pub fn load_scale(&self, tf: &TimeFunction) -> f64 {
        match self.load_factor {
            Some(l) => l,
            None => tf.at(self.time),
        }
    }
}

/// Receives Jacobian blocks of generalised forces from [`Effect::tangent`] (the static
/// solvers assemble them into the tangent stiffness).
pub trait TangentSink {
    /// Add `block = ∂q_row / ∂u_col`: the row quantity `q` of particle `row` is its force
    /// \[N\] (`torque = false`) or torque \[N·m\] (`torque = true`); the column variable
    /// `u` of particle `col` is its translation \[m\] (`rotation = false`) or a rotation
    /// vector `θ` \[rad\] composed onto its orientation (`rotation = true`, so that the
    /// director moves by `δd = θ × d`: `∂/∂θ = ∂/∂d · (-[d]×)`).
    fn add(&mut self, row: usize, torque: bool, col: usize, rotation: bool, block: &Matrix3<f64>);
}

/// The cross-product matrix `[a]×` (`[a]× b = a × b`).
#[inline]
pub fn skew(a: &Vector3<f64>) -> Matrix3<f64> {
    Matrix3::new(0.0, -a.z, a.y, a.z, 0.0, -a.x, -a.y, a.x, 0.0)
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
    /// Add the part of this effect's contribution that is an *external load* (forces
    /// \[N\], torques \[N·m\]) — e.g. a follower pressure, not a damping or stabilisation
    /// force — at the state of `ctx`. Only used to normalise the equilibrium residual
    /// ([`crate::simulation::Simulation::residual`]); the default adds nothing.
    fn external_load(
        &self,
        _ctx: &StepContext<'_>,
        _force: &mut [Vector3<f64>],
        _torque: &mut [Vector3<f64>],
    ) {
    }
    /// The exact Jacobian of what [`Self::accumulate`] adds *at rest* (all velocities
    /// zero) with respect to the translations and rotations of the particles, given
    /// block by block to `sink` ([`TangentSink::add`]); used by the Newton and arc-length
    /// solvers ([`crate::newton`]). Returns `false` (the default) if the effect cannot
    /// give one: those solvers then refuse the model with [`ShellError::NoTangent`] and
    /// dynamic relaxation ([`crate::quasistatic`]) must be used.
    fn tangent(&self, _ctx: &StepContext<'_>, _sink: &mut dyn TangentSink) -> bool {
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
/// `μ_ij = h v_ij·x_ij / (|x_ij|² + 0.01 h²)`, `Π_ij = -α c μ_ij + β μ_ij²` [m²/s²], and
/// `f_i += Σ_j V0_i V0_j (ρ t̄)_ij Π_ij |W'(|X_i - X_j|)| x_ij / |x_ij|`, with `c` the plate
/// wave speed. Pairwise antisymmetric: conserves linear momentum.
#[derive(Debug, Clone)]
pub struct ArtificialViscosity {
    /// Linear coefficient `α` \[-\].
    pub alpha: f64,
    /// Quadratic coefficient `β` \[-\].
    pub beta: f64,
    coef: Vec<f64>,
    h: f64,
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
            h: 0.0,
            c: 0.0,
        })
    }
}

impl Effect for ArtificialViscosity {
    fn name(&self) -> &str {
        "artificial_viscosity"
    }
    fn init(&mut self, ctx: &SetupContext<'_>) -> Result<()> {
        let g = ctx.geometry;
        let nb = &g.neighbours;
        let rho = ctx.material.density;
        self.h = g.h;
        self.c = ctx.material.wave_speed();
        self.coef = (0..g.len())
            .flat_map(|i| nb.range(i).map(move |p| (i, p)))
            .map(|(i, p)| {
                let j = nb.index[p] as usize;
                let t = 0.5 * (g.thickness[i] + g.thickness[j]);
                let r = g.pair_distance(i, p);
                g.area[i] * g.area[j] * rho * t * ctx.kernel.dw_dr(r, g.h).abs()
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
        let nb = &ctx.geometry.neighbours;
        let (h, c, a, b) = (self.h, self.c, self.alpha, self.beta);
        for_each(ctx.parallelism, force, |i, f| {
            let mut acc = Vector3::zeros();
            for p in nb.range(i) {
                let j = nb.index[p] as usize;
                let xij = ctx.x[i] - ctx.x[j];
                let vx = (ctx.v[i] - ctx.v[j]).dot(&xij);
                if vx < 0.0 {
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
/// controlled too).
///
/// For a pair with reference offset `ΔX_ij = X_j - X_i` and current `x_ij = x_j - x_i`,
/// `δ_ij = ½ (F_i + F_j) ΔX_ij - x_ij` (with `F = F_m` the mid-surface deformation
/// gradient) vanishes for every linear field and, because of the average, for every
/// quadratic one too, so smooth deformations are barely stiffened; zero-energy
/// (odd–even) modes of the nodal gradient, to which `∇` is blind, are not.
///
/// The penalty is split along the pair's mean director `n̄ = (d_i + d_j)/|d_i + d_j|`:
/// the tangential part is weighted by the membrane stiffness `E t`, the transverse part
/// by the bending stiffness scale `E t³/h²`, so that each competes with the physics it
/// can pollute (a transverse penalty at membrane strength would stiffen bending by tens
/// of per cent):
/// `f_i = -c_hg Σ_j V0_i V0_j W(|ΔX_ij|)/|ΔX_ij|² E t̄ (δ_t + (t̄/h)² δ_n)`.
/// Pairwise antisymmetric (momentum conserving) and zero for rigid motions.
#[derive(Debug, Clone)]
pub struct HourglassControl {
    /// Dimensionless coefficient `c_hg` \[-\].
    pub coefficient: f64,
    coef: Vec<[f64; 2]>,
}

impl HourglassControl {
    /// A penalty of strength `c_hg` (finite, ≥ 0; see docs/theory.md for the measured choice).
    pub fn new(coefficient: f64) -> Result<Self> {
        non_negative("hourglass coefficient", coefficient)?;
        Ok(Self {
            coefficient,
            coef: Vec::new(),
        })
    }
}

impl Effect for HourglassControl {
    fn name(&self) -> &str {
        "hourglass_control"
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
                let k = c * e * t * g.area[i] * g.area[j] * ctx.kernel.w(r, g.h) / (r * r);
                [k, k * (t / g.h) * (t / g.h)]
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
        for_each(ctx.parallelism, force, |i, f| {
            let fi = ctx.stress[i].fm;
            let mut acc = Vector3::zeros();
            for p in nb.range(i) {
                let j = nb.index[p] as usize;
                let dx0 = g.position[j] - g.position[i];
                let delta = (fi + ctx.stress[j].fm) * dx0 * 0.5 - (ctx.x[j] - ctx.x[i]);
                let nbar = (ctx.d[i] + ctx.d[j]).normalize();
                let dn = nbar * nbar.dot(&delta);
                let [kt, kn] = self.coef[p];
                acc -= (delta - dn) * kt + dn * kn;
            }
            *f += acc;
        });
    }
    /// Exact Jacobian of `f_i = -Σ_j P_ij δ_ij`, `P_ij = k_t I + (k_n - k_t) n̄ n̄ᵀ`:
    /// `δ_ij = ½ (F_i + F_j) ΔX_ij - (x_j - x_i)` with `F_i ΔX = A_i v_i + d_i v_i3`,
    /// `v_i = H_i Q0_iᵀ ΔX_ij` (so `δ` is linear in the positions of both
    /// neighbourhoods and in `d_i`, `d_j`), and `∂n̄/∂d_{i,j} = (I - n̄n̄ᵀ)/|d_i + d_j|`.
    fn tangent(&self, ctx: &StepContext<'_>, sink: &mut dyn TangentSink) -> bool {
        let g = ctx.geometry;
        let nb = &g.neighbours;
        // v = H Q0ᵀ ΔX for particle `i` and offset `dx`
        let local = |i: usize, dx: &Vector3<f64>| -> Vector3<f64> {
            let q = Vector3::new(g.e1[i].dot(dx), g.e2[i].dot(dx), g.normal[i].dot(dx));
            g.metric[i] * q
        };
        // Σ_k c_k x_k of F_a ΔX: (particle, coefficient) over a's neighbourhood and a
        let spread = |a: usize, v: &Vector3<f64>, scale: f64, out: &mut Vec<(usize, f64)>| {
            let sig = g.grad_sum[a];
            out.push((a, -scale * (sig.x * v.x + sig.y * v.y)));
            for p in nb.range(a) {
                let w = nb.grad[p];
                out.push((nb.index[p] as usize, scale * (w[0] * v.x + w[1] * v.y)));
            }
        };
        let mut coef: Vec<(usize, f64)> = Vec::new();
        for i in 0..g.len() {
            let fi = ctx.stress[i].fm;
            for p in nb.range(i) {
                let j = nb.index[p] as usize;
                let dx0 = g.position[j] - g.position[i];
                let delta = (fi + ctx.stress[j].fm) * dx0 * 0.5 - (ctx.x[j] - ctx.x[i]);
                let sum = ctx.d[i] + ctx.d[j];
                let len = sum.norm();
                let nbar = sum / len;
                let [kt, kn] = self.coef[p];
                let pm = Matrix3::identity() * kt + nbar * nbar.transpose() * (kn - kt);
                let (vi, vj) = (local(i, &dx0), local(j, &dx0));
                coef.clear();
                spread(i, &vi, 0.5, &mut coef);
                spread(j, &vj, 0.5, &mut coef);
                coef.push((i, 1.0));
                coef.push((j, -1.0));
                for &(k, c) in &coef {
                    sink.add(i, false, k, false, &(pm * (-c)));
                }
                // d-dependence: through F (v3 terms) and through n̄
                let dn = (Matrix3::identity() * nbar.dot(&delta) + nbar * delta.transpose())
                    * (Matrix3::identity() - nbar * nbar.transpose())
                    * ((kn - kt) / len);
                for (k, v3) in [(i, vi.z), (j, vj.z)] {
                    let dfd = -(pm * (0.5 * v3) + dn);
                    sink.add(i, false, k, true, &(dfd * (-skew(&ctx.d[k]))));
                }
            }
        }
        true
    }
}

/// Per-particle conjugates of the Kelvin–Voigt dissipation function, scaled by the
/// particle area `V0` like [`crate::forces::Conjugates`] (scratch of [`KelvinVoigtDamping`]).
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
/// Rates at particle `i` with the corrected gradients of [`crate::kinematics`]:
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
/// `s = ñ₃ - M̃₁₂ k₃ᵀ` (the same structure as [`crate::forces`]), and the generalised
/// forces are `f = -∂ℛ/∂v`, `G = -∂ℛ/∂ḋ`, `τ = d × G`:
/// `f_i = V0_i (P_A,i σ_i - Σ_j V0_j P_A,j g_ji)`,
/// `G_i = V0_i (P_D,i σ_i - Σ_j V0_j P_D,j g_ji - s_i)` (the internal-force pass of
/// [`crate::forces`] with the rate conjugates in place of the stresses).
/// Their power is `Σ f·v + τ·ω = -2ℛ ≤ 0`.
///
/// A mode of circular frequency `ω` gets a damping ratio of about `ζ = η ω / 2`, so high
/// (grid-scale) modes are damped most. The term is explicit: with `Δt_c` the critical
/// step, it reduces the stable step by a factor of about `√(1 + ζ²) - ζ` at
/// `ζ ≈ η/Δt_c`; keep `η` below about `0.1 Δt_c` ([`crate::simulation::Simulation::critical_time_step`]).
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
        scratch.resize(n, RateStress::default());
        for_each(ctx.parallelism, &mut scratch, |i, o| {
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
    /// The viscous stress vanishes at rest with its derivative with respect to the
    /// positions (it is linear in the rates): no static stiffness.
    fn tangent(&self, _ctx: &StepContext<'_>, _sink: &mut dyn TangentSink) -> bool {
        true
    }
}
