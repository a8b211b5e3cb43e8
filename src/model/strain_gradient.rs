//! The energy of the membrane strain's variation over each particle's cell: the term the
//! nodal sum `Σ_i V0_i Ψ(E_i)` leaves out (naturally stabilised nodal integration, after
//! Hillman & Chen 2016, here for the membrane strain of the shell).
//!
//! Expanding the Green–Lagrange membrane strain about the particle,
//! `E(X) ≈ E_i + (X − X_i)_γ ∂_γE_i`, and integrating the quadratic energy over a cell of
//! area `V0_i` whose second moment about the particle is `m_i I` (first moment zero),
//!
//! `∫_cell Ψ dA = V0_i Ψ(E_i) + ½ V0_i m_i Σ_γ ∂_γE_i : C_m : ∂_γE_i`.
//!
//! The second term is [`MembraneStrainGradient`]'s energy, with
//!
//! * `∂_γE_i = sym(F_iᵀ ∂_γF_i)`, less its reference value, where `F_i = ∂x/∂ξ` (3 × 2)
//!   and `∂_γF_i = ∂²x/∂ξ∂ξ_γ` come from one weighted least-squares quadratic fit per
//!   particle in its reference tangent axes `ξ`: `x_j − x_i ≈ F_i ξ_ij + ½ ξ_ijᵀ H_i ξ_ij`
//!   over the neighbours, weights `V0_j W(|ΔX_ij|, h_ij)`, so
//!   `[F_i | x_,11 | x_,12 | x_,22] = Σ_j (x_j − x_i) ⊗ c_ij` with five fixed weights
//!   `c_ij` per pair (computed once);
//! * `C_m : E = E t_i / (1 − ν²) ((1 − ν) E + ν tr(E) I)`, the plane-stress
//!   Saint-Venant–Kirchhoff membrane stiffness of the stress pass;
//! * `m_i = dp_i² / 12`, the second moment per direction of a square cell of the
//!   particle's spacing `dp_i = h_i / (h/dp)` — the same for a half cell on an edge or a
//!   quarter cell at a corner, about their particle. There is no coefficient to choose.
//!
//! It vanishes for every rigid motion and, on a flat reference, for every linear field
//! (the fit reproduces quadratics, so `∂_γF` of a linear field is zero); for a smooth
//! field it is `O(h²)` of the membrane energy and converges away, and on the particle
//! scale, where the nodal gradient is blind, it is the stiffness the cell really has.
//! Forces are its exact variation, `f = −∂Π/∂x` (no director dependence); the tangent is
//! its exact Hessian. docs/theory.md §6 gives what it measured as a default, and why it
//! is not one.

use nalgebra::{Matrix2, Matrix3, SMatrix, SVector, Vector3};

use crate::error::{Result, ShellError};
use crate::model::TangentSink;
use crate::model::{Effect, EnergyKind, SetupContext, StepContext};
use crate::parallel::{HaloExchange, for_each, for_each_from};

/// `[x_,1 | x_,2 | x_,11 | x_,12 | x_,22]` of a particle \[-, -, 1/m, 1/m, 1/m\].
type Fit = SMatrix<f64, 3, 5>;

/// Smallest ratio of the extreme eigenvalues of a particle's scaled fit matrix for which
/// it gets the term; below it (too few neighbours across a direction, as at the edge of a
/// strongly stretched grid) the particle has none.
pub const STRAIN_GRADIENT_MIN_RATIO: f64 = 1e-8;

/// The energy of the membrane strain's variation over each particle's cell (see the
/// module docs): `Π = ½ Σ_i V0_i m_i Σ_γ ΔE_γ,i : C_m : ΔE_γ,i`,
/// `ΔE_γ,i = sym(F_iᵀ ∂_γF_i) − sym(F0_iᵀ ∂_γF0_i)`, `m_i = dp_i²/12`.
/// Off by default; [`crate::solve::SolverParams::strain_gradient`] switches it on
/// (docs/theory.md §6 gives the measurements).
#[derive(Debug)]
pub struct MembraneStrainGradient {
    /// `h/dp` of the model, to turn the smoothing length into the spacing \[-\].
    h_over_dp: f64,
    /// per pair `(i, j)`, the fit weights `c_ij` (`∂/∂ξ_1, ∂/∂ξ_2, ∂²/∂ξ_1², ∂²/∂ξ_1∂ξ_2,
    /// ∂²/∂ξ_2²`) \[1/m, 1/m, 1/m², 1/m², 1/m²\]
    weight: Vec<SVector<f64, 5>>,
    /// per pair `(i, j)`, the reverse pair's weights (`j`'s row at `i`; for a mirror
    /// particle `j = T(s)`, `s`'s row at `T(i)`)
    weight_rev: Vec<SVector<f64, 5>>,
    /// per particle, `Σ_j c_ij`
    weight_sum: Vec<SVector<f64, 5>>,
    /// per particle, the reference `∂_γE` (γ = 1, 2) \[1/m\]
    reference: Vec<[Matrix2<f64>; 2]>,
    /// per particle, `V0_i m_i E t_i / (1 − ν²)` \[N·m\]
    stiffness: Vec<f64>,
    /// Poisson's ratio \[-\]
    nu: f64,
    /// particles without the term (ill-conditioned fit)
    skipped: usize,
    scratch: std::sync::Mutex<Vec<Fit>>,
}

impl Clone for MembraneStrainGradient {
    fn clone(&self) -> Self {
        Self {
            h_over_dp: self.h_over_dp,
            weight: self.weight.clone(),
            weight_rev: self.weight_rev.clone(),
            weight_sum: self.weight_sum.clone(),
            reference: self.reference.clone(),
            stiffness: self.stiffness.clone(),
            nu: self.nu,
            skipped: self.skipped,
            scratch: std::sync::Mutex::new(Vec::new()),
        }
    }
}

impl MembraneStrainGradient {
    /// The term for a model whose smoothing lengths are `h_over_dp` times the spacing
    /// (finite, > 0; [`crate::solve::SolverParams::h_over_dp`]).
    pub fn new(h_over_dp: f64) -> Result<Self> {
        if !(h_over_dp.is_finite() && h_over_dp > 0.0) {
            return Err(ShellError::InvalidParameter {
                name: "h_over_dp",
                value: h_over_dp,
                reason: "must be finite and > 0",
            });
        }
        Ok(Self {
            h_over_dp,
            weight: Vec::new(),
            weight_rev: Vec::new(),
            weight_sum: Vec::new(),
            reference: Vec::new(),
            stiffness: Vec::new(),
            nu: 0.0,
            skipped: 0,
            scratch: std::sync::Mutex::new(Vec::new()),
        })
    }

    /// Number of particles whose fit was too ill-conditioned to carry the term (set up by
    /// [`Effect::init`]).
    pub fn skipped(&self) -> usize {
        self.skipped
    }

    /// `[x_,1 | x_,2 | x_,11 | x_,12 | x_,22]` of particle `i` at positions `x`.
    #[inline]
    fn fit(&self, nb: &crate::sph::Neighbours, x: &[Vector3<f64>], i: usize) -> Fit {
        let mut g = Fit::zeros();
        for p in nb.range(i) {
            let u = x[nb.index[p] as usize] - x[i];
            g += u * self.weight[p].transpose();
        }
        g
    }

    /// `∂_γE = sym(Fᵀ ∂_γF)`, γ = 1, 2, of a fit.
    #[inline]
    fn strain_gradient(g: &Fit) -> [Matrix2<f64>; 2] {
        let f = g.fixed_columns::<2>(0);
        let k1 = g.fixed_columns::<2>(2);
        let k2 = g.fixed_columns::<2>(3);
        let a = f.transpose() * k1;
        let b = f.transpose() * k2;
        [(a + a.transpose()) * 0.5, (b + b.transpose()) * 0.5]
    }

    /// `C̃ : e = (1 − ν) e + ν tr(e) I` (the stiffness without `E t/(1 − ν²)`).
    #[inline]
    fn law(&self, e: &Matrix2<f64>) -> Matrix2<f64> {
        e * (1.0 - self.nu) + Matrix2::identity() * (self.nu * e.trace())
    }

    /// The stresses `S_γ = k_i C̃ : ΔE_γ` of particle `i` for its fit `g`.
    #[inline]
    fn stresses(&self, g: &Fit, i: usize) -> [Matrix2<f64>; 2] {
        let de = Self::strain_gradient(g);
        let k = self.stiffness[i];
        [
            self.law(&(de[0] - self.reference[i][0])) * k,
            self.law(&(de[1] - self.reference[i][1])) * k,
        ]
    }

    /// The conjugate `C_i` (3 × 5) of particle `i`: `∂Π_i/∂x_j = C_i c_ij` for a
    /// neighbour `j` (and `−C_i Σ_j c_ij` for `i`), from `dΠ_i = Σ_γ S_γ : sym(δFᵀ ∂_γF +
    /// Fᵀ δ∂_γF)`: `[Σ_γ ∂_γF S_γ | (F S_1)_1 | (F S_1)_2 + (F S_2)_1 | (F S_2)_2]`.
    #[inline]
    fn conjugate(&self, g: &Fit, i: usize) -> Fit {
        let s = self.stresses(g, i);
        let f = g.fixed_columns::<2>(0).into_owned();
        let k1 = g.fixed_columns::<2>(2).into_owned();
        let k2 = g.fixed_columns::<2>(3).into_owned();
        let p = k1 * s[0] + k2 * s[1];
        let q1 = f * s[0];
        let q2 = f * s[1];
        let mut c = Fit::zeros();
        c.set_column(0, &p.column(0));
        c.set_column(1, &p.column(1));
        c.set_column(2, &q1.column(0));
        c.set_column(3, &(q1.column(1) + q2.column(0)));
        c.set_column(4, &q2.column(1));
        c
    }

    /// The energy `Π` \[J\] at positions `x` (ghosts included).
    pub fn energy_at(&self, ctx: &StepContext<'_>) -> f64 {
        let nb = &ctx.geometry.neighbours;
        (0..ctx.geometry.len())
            .map(|i| {
                let de = Self::strain_gradient(&self.fit(nb, ctx.x, i));
                (0..2)
                    .map(|a| {
                        let e = de[a] - self.reference[i][a];
                        0.5 * self.stiffness[i] * self.law(&e).component_mul(&e).sum()
                    })
                    .sum::<f64>()
            })
            .sum()
    }

    /// Pass B: `f_k = C_k Σ_j c_kj − Σ_j C_j c_rev(k, j)` into the slots `range`.
    fn apply(
        &self,
        ctx: &StepContext<'_>,
        conj: &[Fit],
        range: std::ops::Range<usize>,
        force: &mut [Vector3<f64>],
    ) {
        let nb = &ctx.geometry.neighbours;
        let lo = range.start;
        for_each_from(ctx.parallelism, lo, &mut force[range], |k, f| {
            let mut acc = conj[k] * self.weight_sum[k];
            for p in nb.range(k) {
                acc -= conj[nb.index[p] as usize] * self.weight_rev[p];
            }
            *f += acc;
        });
    }
}

impl Effect for MembraneStrainGradient {
    fn name(&self) -> &str {
        "membrane_strain_gradient"
    }
    fn energy_kind(&self) -> EnergyKind {
        EnergyKind::Stabilisation
    }
    fn stored_energy(&self, ctx: &StepContext<'_>) -> f64 {
        self.energy_at(ctx)
    }
    fn init(&mut self, ctx: &SetupContext<'_>) -> Result<()> {
        let g = ctx.geometry;
        let nb = &g.neighbours;
        let n = g.len();
        let m = ctx.material;
        self.nu = m.poisson_ratio;
        self.weight = vec![SVector::zeros(); nb.index.len()];
        self.skipped = 0;
        // particles without the term
        let mut held = Vec::with_capacity(n);
        // pair p of row i: the basis (ξ1, ξ2, ½ξ1², ξ1ξ2, ½ξ2²) divided by `scale`
        // (powers of h, for the conditioning) and the weight V0_j W_ij
        let basis = |i: usize, p: usize, scale: &SVector<f64, 5>| {
            let j = nb.index[p] as usize;
            let d = g.position[j] - g.position[i];
            let (a, b) = (g.e1[i].dot(&d), g.e2[i].dot(&d));
            let w = g.area[j] * ctx.kernel.w(d.norm(), g.pair_smoothing(i, j));
            let q = SVector::<f64, 5>::new(a, b, 0.5 * a * a, a * b, 0.5 * b * b);
            (q.component_div(scale), w)
        };
        for i in 0..n {
            let hi = g.smoothing[i];
            let scale = SVector::<f64, 5>::new(hi, hi, hi * hi, hi * hi, hi * hi);
            let mut mm = SMatrix::<f64, 5, 5>::zeros();
            for p in nb.range(i) {
                let (q, w) = basis(i, p, &scale);
                mm += q * q.transpose() * w;
            }
            let ev = mm.symmetric_eigenvalues();
            let (lo, hi_ev) = (ev.min(), ev.max());
            let inv = if lo > STRAIN_GRADIENT_MIN_RATIO * hi_ev {
                mm.try_inverse()
            } else {
                None
            };
            held.push(inv.is_none());
            let Some(inv) = inv else {
                self.skipped += 1;
                continue;
            };
            for p in nb.range(i) {
                let (q, w) = basis(i, p, &scale);
                self.weight[p] = (inv * q * w).component_div(&scale);
            }
        }
        self.weight_rev = nb.reversed(&self.weight, "membrane strain gradient: pairs")?;
        self.weight_sum = (0..n)
            .map(|i| {
                nb.range(i)
                    .fold(SVector::zeros(), |s, p| s + self.weight[p])
            })
            .collect();
        self.reference = (0..n)
            .map(|i| Self::strain_gradient(&self.fit(nb, &g.position, i)))
            .collect();
        let c = m.youngs_modulus / (1.0 - self.nu * self.nu);
        self.stiffness = (0..n)
            .map(|i| {
                let dp = g.smoothing[i] / self.h_over_dp;
                if held[i] {
                    0.0
                } else {
                    g.area[i] * dp * dp / 12.0 * c * g.thickness[i]
                }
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
        let n = g.len();
        let gh = g.ghosts();
        let total = gh.total();
        // a poisoned lock only means another step panicked; the scratch is rebuilt anyway
        let mut conj = self.scratch.lock().unwrap_or_else(|e| e.into_inner());
        conj.resize(total, Fit::zeros());
        // pass A: the conjugates; a mirror particle's is its source's image, `C_g = T C_s`
        let (real, ghost) = conj.split_at_mut(n);
        for_each(ctx.parallelism, real, |i, c| {
            *c = self.conjugate(&self.fit(nb, ctx.x, i), i)
        });
        for (k, c) in ghost.iter_mut().enumerate() {
            let (s, im) = gh.of(n + k);
            *c = im.matrix * real[s];
        }
        // pass B: gathered per particle
        self.apply(ctx, &conj, 0..n, force);
    }
    fn accumulate_owned(
        &self,
        ctx: &StepContext<'_>,
        halo: &mut dyn HaloExchange,
        force: &mut [Vector3<f64>],
        _torque: &mut [Vector3<f64>],
    ) -> bool {
        let g = ctx.geometry;
        // mirror particles need their sources' conjugates: not distributed
        if g.has_ghosts() {
            return false;
        }
        let nb = &g.neighbours;
        let owned = halo.owned();
        let mut conj = self.scratch.lock().unwrap_or_else(|e| e.into_inner());
        conj.resize(g.len(), Fit::zeros());
        let lo = owned.start;
        for_each_from(ctx.parallelism, lo, &mut conj[owned.clone()], |i, c| {
            *c = self.conjugate(&self.fit(nb, ctx.x, i), i)
        });
        let (halo_particles, values) = halo.exchange(15, &|i, buf| {
            buf.copy_from_slice(conj[i].as_slice());
        });
        for (&j, v) in halo_particles.iter().zip(values.chunks_exact(15)) {
            conj[j as usize] = Fit::from_column_slice(v);
        }
        self.apply(ctx, &conj, owned, force);
        true
    }
    /// The exact Hessian. Per particle `i`, with `c_a` the weight of particle `a` in its
    /// fit (`c_ij` for a neighbour, `−Σ_j c_ij` for `i`), `δe_γ = Σ_a B_γ,a δx_a`,
    /// `(B_γ,a δx)_αβ = ½ (c_a,α ∂_γF_β + c_a,β ∂_γF_α + h^γ_a,β F_α + h^γ_a,α F_β)·δx`
    /// (`h^1_a = (c_a,3, c_a,4)`, `h^2_a = (c_a,4, c_a,5)`), and
    /// `∂²Π_i/∂x_a∂x_b = k_i Σ_γ B_γ,aᵀ C̃ B_γ,b + Σ_γ (c_aᵀ S_γ h^γ_b + c_bᵀ S_γ h^γ_a) I`.
    /// The force block is its negative; pairs with mirror particles are handed over with
    /// the mirror index (the sink folds them onto their sources).
    fn tangent(&self, ctx: &StepContext<'_>, sink: &mut dyn TangentSink) -> bool {
        let g = ctx.geometry;
        let nb = &g.neighbours;
        let n = g.len();
        let id = Matrix3::identity();
        let mut rows: Vec<(usize, SVector<f64, 5>)> = Vec::new();
        // per member a and γ: B rows (11, 22, 12) as the columns of a 3 × 3 matrix
        let mut bmat: Vec<[Matrix3<f64>; 2]> = Vec::new();
        for i in 0..n {
            if self.stiffness[i] == 0.0 {
                continue;
            }
            let fit = self.fit(nb, ctx.x, i);
            let s = self.stresses(&fit, i);
            rows.clear();
            rows.push((i, -self.weight_sum[i]));
            rows.extend(nb.range(i).map(|p| (nb.index[p] as usize, self.weight[p])));
            let f = [fit.column(0).into_owned(), fit.column(1).into_owned()];
            let kc = [
                [fit.column(2).into_owned(), fit.column(3).into_owned()],
                [fit.column(3).into_owned(), fit.column(4).into_owned()],
            ];
            bmat.clear();
            for (_, c) in &rows {
                let h = [[c[2], c[3]], [c[3], c[4]]];
                let b = [0, 1].map(|gm| {
                    let e = |al: usize, be: usize| -> Vector3<f64> {
                        (kc[gm][be] * c[al]
                            + kc[gm][al] * c[be]
                            + f[al] * h[gm][be]
                            + f[be] * h[gm][al])
                            * 0.5
                    };
                    Matrix3::from_columns(&[e(0, 0), e(1, 1), e(0, 1)])
                });
                bmat.push(b);
            }
            let k = self.stiffness[i];
            let nu = self.nu;
            for (ia, (a, ca)) in rows.iter().enumerate() {
                for (ib, (b, cb)) in rows.iter().enumerate() {
                    let mut blk = Matrix3::zeros();
                    for gm in 0..2 {
                        let (ba, bb) = (&bmat[ia][gm], &bmat[ib][gm]);
                        // e:C̃:e' = (1 − ν)(e11 e11' + e22 e22' + 2 e12 e12') + ν tr e tr e'
                        let (a11, a22, a12) = (ba.column(0), ba.column(1), ba.column(2));
                        let (b11, b22, b12) = (bb.column(0), bb.column(1), bb.column(2));
                        blk += (a11 * b11.transpose()
                            + a22 * b22.transpose()
                            + a12 * b12.transpose() * 2.0)
                            * ((1.0 - nu) * k)
                            + (a11 + a22) * (b11 + b22).transpose() * (nu * k);
                        let ha = nalgebra::Vector2::new(ca[2 + gm], ca[3 + gm]);
                        let hb = nalgebra::Vector2::new(cb[2 + gm], cb[3 + gm]);
                        let ga = nalgebra::Vector2::new(ca[0], ca[1]);
                        let gb = nalgebra::Vector2::new(cb[0], cb[1]);
                        blk += id * (ga.dot(&(s[gm] * hb)) + gb.dot(&(s[gm] * ha)));
                    }
                    sink.add(*a, false, *b, false, &(-blk));
                }
            }
        }
        true
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn new_rejects_a_bad_ratio() {
        assert!(MembraneStrainGradient::new(0.0).is_err());
        assert!(MembraneStrainGradient::new(f64::NAN).is_err());
        assert!(MembraneStrainGradient::new(1.3).is_ok());
    }
}
