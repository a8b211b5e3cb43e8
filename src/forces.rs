//! Internal forces and moments: the two discretisations of the equations of motion.
//!
//! Pass 1 computes, per particle, the deformation gradient, the resultants and from them
//! the *generalised stresses* conjugate to the gradients `A = ∇x` and `D = ∇d`
//! (see [`crate::kinematics`]): with `Ñ = N̂ Hᵀ`, `M̃ = M̂ Hᵀ` (3 × 3) and `K` split into its
//! first two rows `K₁₂` and third row `k₃`,
//!
//! `Pa = Ñ₁₂ - M̃₁₂ K₁₂ᵀ`, `Pd = M̃₁₂`, `s = ñ₃ - M̃₁₂ k₃ᵀ`,
//!
//! so that the stored energy `Π = Σ_i V0_i Ψ_i` varies as
//! `δΠ = Σ_i V0_i (Pa_i : δA_i + Pd_i : δD_i + s_i · δd_i)`.
//!
//! Pass 2 forms the nodal force `f` and the director force `G` (torque `τ = d × G`):
//!
//! * [`ForceForm::Symmetric`] — the exact variation of `Π` (Total Lagrangian symmetric
//!   sum, Bonet–Lok / SPHinXsys): `f_i = V0_i (Pa_i σ_i - Σ_j V0_j Pa_j g_ji)`,
//!   `G_i = V0_i (Pd_i σ_i - Σ_j V0_j Pd_j g_ji - s_i)`. Conserves linear and angular
//!   momentum and energy (up to time integration); stiffness is symmetric.
//! * [`ForceForm::Collocation`] — the paper's strong form with CSPM divergence,
//!   `f_i = V0_i Σ_j V0_j (Pa_j R_ji - Pa_i) g_ij`, `G_i = V0_i (Σ_j V0_j (Pd_j R_ji - Pd_i) g_ij - s_i)`,
//!   `R_ji = [e1_j e2_j]ᵀ [e1_i e2_i]` carrying `j`'s tangent axes into `i`'s. First-order
//!   consistent, not momentum conserving; see docs/theory.md for its stability.

use nalgebra::{Matrix3, Matrix3x2, Vector2, Vector3};

use crate::kinematics::ReferenceGeometry;
use crate::material::{SaintVenantKirchhoff, resultants};
use crate::parallel::{Parallelism, for_each, for_each2};

/// Which discretisation of the divergence the internal forces use.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Hash)]
pub enum ForceForm {
    /// Variationally consistent symmetric sum (the default: stable, conserving).
    #[default]
    Symmetric,
    /// The paper's strong-form CSPM collocation.
    Collocation,
}

/// Generalised stress of one particle (output of pass 1).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct GeneralisedStress {
    /// `Pa`, conjugate to `A = ∇x` \[N/m\].
    pub pa: Matrix3x2<f64>,
    /// `Pd`, conjugate to `D = ∇d` \[N\].
    pub pd: Matrix3x2<f64>,
    /// `s`, conjugate to `d` itself (transverse shear and curvature terms) \[N/m\].
    pub s: Vector3<f64>,
    /// Stored energy `V0 Ψ` of the particle \[J\].
    pub energy: f64,
    /// Force resultant `N̂ = ∫ P dz` (current global basis × local reference axes) \[N/m\].
    pub n: Matrix3<f64>,
    /// Moment resultant `M̂ = ∫ z P dz` \[N\].
    pub m: Matrix3<f64>,
    /// Mid-surface deformation gradient `F_m = [A | d] G0⁻¹` (global → global) \[-\].
    pub fm: Matrix3<f64>,
}

impl Default for GeneralisedStress {
    fn default() -> Self {
        Self {
            pa: Matrix3x2::zeros(),
            pd: Matrix3x2::zeros(),
            s: Vector3::zeros(),
            energy: 0.0,
            n: Matrix3::zeros(),
            m: Matrix3::zeros(),
            fm: Matrix3::identity(),
        }
    }
}

/// Pass 1: deformation gradient → resultants → generalised stresses, per particle.
pub fn stress_pass(
    geo: &ReferenceGeometry,
    mat: &SaintVenantKirchhoff,
    rule: &[(f64, f64)],
    x: &[Vector3<f64>],
    d: &[Vector3<f64>],
    out: &mut [GeneralisedStress],
    par: Parallelism,
) {
    for_each(par, out, |i, o| {
        let (fm, fb) = geo.deformation_gradient(i, x, d);
        let r = resultants(mat, &fm, &fb, geo.thickness[i], rule);
        let ht = geo.metric[i].transpose();
        let nt = r.n * ht;
        let mt = r.m * ht;
        let m12: Matrix3x2<f64> = mt.fixed_columns::<2>(0).into();
        let mut pa: Matrix3x2<f64> = nt.fixed_columns::<2>(0).into();
        let mut s: Vector3<f64> = nt.column(2).into();
        if !geo.flat {
            let k = &geo.curvature[i];
            let k12 = k.fixed_rows::<2>(0);
            let k3 = k.row(2);
            pa -= m12 * k12.transpose();
            s -= m12 * k3.transpose();
        }
        // F_m (global → global) = F̂_m Q0ᵀ
        let q0 = nalgebra::Matrix3::from_columns(&[geo.e1[i], geo.e2[i], geo.normal[i]]);
        let fm_global = fm * q0.transpose();
        *o = GeneralisedStress {
            pa,
            pd: m12,
            s,
            energy: r.energy * geo.area[i],
            n: r.n,
            m: r.m,
            fm: fm_global,
        };
    });
}

/// Pass 2: nodal forces `f` \[N\] and torques `τ` \[N·m\] from the generalised stresses.
/// Overwrites `force` and `torque`.
pub fn force_pass(
    geo: &ReferenceGeometry,
    form: ForceForm,
    stress: &[GeneralisedStress],
    d: &[Vector3<f64>],
    force: &mut [Vector3<f64>],
    torque: &mut [Vector3<f64>],
    par: Parallelism,
) {
    let nb = &geo.neighbours;
    match form {
        ForceForm::Symmetric => for_each2(par, force, torque, |i, f, t| {
            let si = &stress[i];
            let sig = geo.grad_sum[i];
            let mut fa = si.pa * sig;
            let mut gd = si.pd * sig - si.s;
            for p in nb.range(i) {
                let j = nb.index[p] as usize;
                let r = Vector2::new(nb.grad_rev[p][0], nb.grad_rev[p][1]);
                fa -= stress[j].pa * r;
                gd -= stress[j].pd * r;
            }
            let v = geo.area[i];
            *f = fa * v;
            *t = d[i].cross(&(gd * v));
        }),
        ForceForm::Collocation => for_each2(par, force, torque, |i, f, t| {
            let si = &stress[i];
            let sig = geo.grad_sum[i];
            let mut fa = -(si.pa * sig);
            let mut gd = -(si.pd * sig) - si.s;
            let (e1i, e2i) = (geo.e1[i], geo.e2[i]);
            for p in nb.range(i) {
                let j = nb.index[p] as usize;
                let g = Vector2::new(nb.grad[p][0], nb.grad[p][1]);
                // g expressed along j's tangent axes: R_ji g
                let gj = Vector2::new(
                    geo.e1[j].dot(&e1i) * g.x + geo.e1[j].dot(&e2i) * g.y,
                    geo.e2[j].dot(&e1i) * g.x + geo.e2[j].dot(&e2i) * g.y,
                );
                fa += stress[j].pa * gj;
                gd += stress[j].pd * gj;
            }
            let v = geo.area[i];
            *f = fa * v;
            *t = d[i].cross(&(gd * v));
        }),
    }
}
