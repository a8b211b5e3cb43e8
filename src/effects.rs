//! Optional physical and numerical effects, enabled one by one.
//!
//! An effect adds generalised forces to the step. Only effects a scene enables are in the
//! simulation's list, so an effect that is off costs nothing: no branch, no zero term.
//! Downstream crates add their own effects by implementing [`Effect`].

use std::fmt::Debug;

use nalgebra::Vector3;

use crate::error::{Result, ShellError};
use crate::forces::GeneralisedStress;
use crate::kernel::Kernel;
use crate::kinematics::ReferenceGeometry;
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
    /// Current positions [m].
    pub x: &'a [Vector3<f64>],
    /// Current velocities [m/s].
    pub v: &'a [Vector3<f64>],
    /// Current directors.
    pub d: &'a [Vector3<f64>],
    /// Current angular velocities [rad/s].
    pub omega: &'a [Vector3<f64>],
    /// Generalised stresses of this step (from the internal-force pass).
    pub stress: &'a [GeneralisedStress],
    /// Time [s].
    pub time: f64,
    /// Parallelism for per-particle loops.
    pub parallelism: Parallelism,
}

/// An optional contribution to the generalised forces.
pub trait Effect: Send + Sync + Debug {
    /// Short name for reports.
    fn name(&self) -> &str;
    /// Precompute whatever the effect needs from the reference configuration.
    fn init(&mut self, _ctx: &SetupContext<'_>) -> Result<()> {
        Ok(())
    }
    /// Add forces [N] and torques [N·m] (torques perpendicular to the director).
    fn accumulate(&self, ctx: &StepContext<'_>, force: &mut [Vector3<f64>], torque: &mut [Vector3<f64>]);
}

/// Monaghan artificial viscosity in Total Lagrangian form.
///
/// For an approaching pair (`v_ij · x_ij < 0`, `x_ij = x_i - x_j`):
/// `μ_ij = h v_ij·x_ij / (|x_ij|² + 0.01 h²)`, `Π_ij = -α c μ_ij + β μ_ij²` [m²/s²], and
/// `f_i += Σ_j V0_i V0_j (ρ t̄)_ij Π_ij |W'(|X_i - X_j|)| x_ij / |x_ij|`, with `c` the plate
/// wave speed. Pairwise antisymmetric: conserves linear momentum.
#[derive(Debug, Clone)]
pub struct ArtificialViscosity {
    /// Linear coefficient `α` [-].
    pub alpha: f64,
    /// Quadratic coefficient `β` [-].
    pub beta: f64,
    coef: Vec<f64>,
    h: f64,
    c: f64,
}

impl ArtificialViscosity {
    /// Coefficients `α`, `β` (both ≥ 0, finite).
    pub fn new(alpha: f64, beta: f64) -> Result<Self> {
        for (name, v) in [("alpha", alpha), ("beta", beta)] {
            if !(v.is_finite() && v >= 0.0) {
                return Err(ShellError::InvalidParameter { name, value: v, reason: "must be finite and >= 0" });
            }
        }
        Ok(Self { alpha, beta, coef: Vec::new(), h: 0.0, c: 0.0 })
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
                g.area[i] * g.area[j] * rho * t * ctx.kernel.dw_dr(nb.distance[p], g.h).abs()
            })
            .collect();
        Ok(())
    }
    fn accumulate(&self, ctx: &StepContext<'_>, force: &mut [Vector3<f64>], _torque: &mut [Vector3<f64>]) {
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
    /// Dimensionless coefficient `c_hg` [-].
    pub coefficient: f64,
    coef: Vec<[f64; 2]>,
}

impl HourglassControl {
    /// A penalty of strength `c_hg` (finite, ≥ 0; see docs/theory.md for the measured choice).
    pub fn new(coefficient: f64) -> Result<Self> {
        if !(coefficient.is_finite() && coefficient >= 0.0) {
            return Err(ShellError::InvalidParameter {
                name: "hourglass coefficient",
                value: coefficient,
                reason: "must be finite and >= 0",
            });
        }
        Ok(Self { coefficient, coef: Vec::new() })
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
                let r = nb.distance[p];
                let k = c * e * t * g.area[i] * g.area[j] * ctx.kernel.w(r, g.h) / (r * r);
                [k, k * (t / g.h) * (t / g.h)]
            })
            .collect();
        Ok(())
    }
    fn accumulate(&self, ctx: &StepContext<'_>, force: &mut [Vector3<f64>], _torque: &mut [Vector3<f64>]) {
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
}
