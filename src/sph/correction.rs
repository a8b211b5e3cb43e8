//! CSPM kernel-gradient correction (Chen & Beraun 1999), computed once per particle.
//!
//! For particle `i` with tangent frame `{e1, e2}` and neighbours `j` at tangential offsets
//! `ξ_j = (e1·(X_j - X_i), e2·(X_j - X_i))`,
//!
//! `A_i = Σ_j V0_j ξ_j ⊗ ∇W_ij`  (2 × 2),   `B_i = A_i^{-T}`,   `g_ij = B_i ∇W_ij`,
//!
//! so that `Σ_j V0_j ξ_j ⊗ g_ij = I`: the corrected gradient
//! `(∇f)_i = Σ_j V0_j (f_j - f_i) ⊗ g_ij` reproduces every linear field exactly, at edges
//! too. For a single sheet the 3-D moment matrix is singular along the normal, which is why
//! only the tangential 2 × 2 block is inverted.

use nalgebra::{DMatrix, Matrix2, Matrix3, SMatrix, SVector, Vector2};

use crate::error::{Result, ShellError};

/// How the kernel gradient is corrected on the reference configuration.
///
/// Every choice fills the same per-pair weights `V0_j g_ij` and every choice reproduces
/// every linear field exactly; they differ in what they do with curvature of the field,
/// and in where.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Hash)]
#[cfg_attr(
    feature = "serde",
    derive(serde::Serialize, serde::Deserialize),
    serde(rename_all = "snake_case")
)]
#[non_exhaustive]
pub enum GradientCorrection {
    /// First-order CSPM (Chen & Beraun 1999): `g_ij = A_i^{-T} ∇W_ij`. Exact for linear
    /// fields; near an edge the gradient of a *quadratic* field is off by `O(h)` (the
    /// one-sided neighbourhood), which is what makes in-plane bending of a narrow strip
    /// too flexible: the extreme fibres, which carry most of the bending energy, see too
    /// little strain (MacNeal–Harder in-plane shear +9.4 % at 8 intervals across,
    /// docs/theory.md §2).
    Cspm,
    /// Second-order CSPM at every particle: the CSPM weights plus the smallest correction
    /// that makes the gradient exact for every *quadratic* field too. With the scaled basis
    /// `p = (ξ1, ξ2, ξ1², ξ1ξ2, ξ2²)/h^{1,1,2,2,2}`, the weights `w_j = V0_j W_ij`, the
    /// moments `M_i = Σ_j w_j p_j p_jᵀ` (5 × 5) and the CSPM weights `γ_j = V0_j g⁰_ij`,
    /// `V0_j g_ij = γ_j + w_j R_i M_i⁻¹ p_j`, `R_i = [I/h | 0] − Σ_j γ_j p_jᵀ` (2 × 5),
    /// which minimises `Σ_j |g_ij − g⁰_ij|² V0_j² / w_j` subject to exactness for
    /// quadratics. Where the neighbourhood is point-symmetric (the interior of a regular
    /// grid) CSPM is already exact for quadratics, `R_i = 0` and nothing changes, so the
    /// interior keeps the kernel-gradient operator and its short-wave behaviour; at edges
    /// and on irregular sets the `O(h)` error is removed. Same run-time cost as
    /// [`GradientCorrection::Cspm`] (only the set-up differs). A particle whose `M_i` is
    /// ill-conditioned is an error ([`ShellError::IllConditioned`]). Measured
    /// (docs/theory.md §2): right at free edges, but at *constrained* edges it converges
    /// at first order and from the flexible side (clamped plate +11.4 / +6.1 / +4.1 /
    /// +2.4 % at 20 / 30 / 40 / 60 intervals, CSPM +3.0 / +2.0 / +1.6 / +1.2 %; the
    /// point-loaded pinched cylinder, whose symmetry edges are constrained, +7.5 % where
    /// CSPM reads −0.4 %; with mirror symmetry planes,
    /// [`crate::solve::SimulationBuilder::symmetry_plane`], the two corrections agree there
    /// to 0.05 %, docs/theory.md §10).
    Quadratic,
    /// The default: [`GradientCorrection::Quadratic`] in the band along edges and at the
    /// held particles, [`GradientCorrection::Cspm`] everywhere else. A particle gets the
    /// second-order weights when it, or one of its neighbours, lies on an edge (its
    /// Shepard sum `Σ_j V0_j W_ij`, own term included, is below
    /// [`crate::sph::EDGE_SHEPARD_SUM`]: the support is cut), unless it is itself free
    /// and one of its neighbours has a DOF fixed by a constraint (clamped, simply
    /// supported, symmetry, diaphragm, prescribed motion). So free and cut edges get the
    /// second-order band, which removes the `O(h)` error of a one-sided neighbourhood
    /// (MacNeal–Harder in-plane +9.4 % → −2.4 %, twisted beam in-plane +2.5 % → −0.2 %);
    /// a constrained edge gets it on its held row only, whose strains are what the
    /// boundary condition acts on: with CSPM the one-sided gradient of a quadratic
    /// field is off by `O(κ h)` there, which under a held rotation is a spurious
    /// transverse shear that locks the clamped row, and under a free one a spurious
    /// moment at a simple support (clamped plate +1.62 → +1.24 % converging to the
    /// reference instead of to +0.8 %, simply supported plate −1.03 → +0.78 %, the
    /// stabilisation's energy 2–3.5 times smaller; docs/theory.md §2); the rows beside
    /// the held one and the interior keep the kernel-gradient operator of CSPM, on
    /// irregular layouts too: there the second-order weights are not CSPM's, and they
    /// made a 25 % jittered pinched cylinder 0.7 points more flexible. On a regular
    /// grid's interior both weight sets are the same. A particle whose second-order
    /// moment matrix is ill-conditioned keeps its CSPM weights (exact for linear
    /// fields) instead of failing. Same run-time cost as the others.
    #[default]
    Adaptive,
}

/// The largest condition number of `A_i` accepted by default.
pub const DEFAULT_MAX_CONDITION: f64 = 1.0e3;

/// 2-norm condition number `σ_max / σ_min` of a 2 × 2 matrix (`∞` if singular).
pub fn condition_number(a: &Matrix2<f64>) -> f64 {
    // singular values of a 2x2 from its Frobenius norm and determinant
    let f2 = a.norm_squared();
    let det = a.determinant().abs();
    let disc = (f2 * f2 - 4.0 * det * det).max(0.0).sqrt();
    let smax2 = 0.5 * (f2 + disc);
    let smin2 = 0.5 * (f2 - disc);
    if smin2 <= f2 * 1e-300 || det == 0.0 {
        f64::INFINITY
    } else {
        (smax2 / smin2).sqrt()
    }
}

/// 2-norm condition number `σ_max / σ_min` of a 3 × 3 matrix (`∞` if singular),
/// from the eigenvalues of `AᵀA`.
pub fn condition_number_3(a: &Matrix3<f64>) -> f64 {
    let eig = (a.transpose() * a).symmetric_eigenvalues();
    let (lo, hi) = (eig.min(), eig.max());
    if lo <= hi * 1e-300 || lo <= 0.0 {
        f64::INFINITY
    } else {
        (hi / lo).sqrt()
    }
}

/// A square moment matrix whose 2-norm condition number can be measured: the 2 × 2 of
/// the shell (closed form, [`condition_number`]) and the 3 × 3 of the solid
/// ([`condition_number_3`]).
pub trait MomentMatrix {
    /// `σ_max / σ_min` (`∞` if singular).
    fn condition(&self) -> f64;
}

impl MomentMatrix for Matrix2<f64> {
    fn condition(&self) -> f64 {
        condition_number(self)
    }
}

impl MomentMatrix for Matrix3<f64> {
    fn condition(&self) -> f64 {
        condition_number_3(self)
    }
}

/// Build the correction `B_i = A_i^{-T}` from `(ξ_j, V0_j, ∇W_ij)` triples, in `D = 2`
/// (the shell's tangent plane, `V0` an area) or `D = 3` (the solid, `V0` a volume)
/// dimensions: `A_i = Σ_j V0_j ξ_j ⊗ ∇W_ij` (D × D).
///
/// Returns [`ShellError::IllConditioned`] naming `particle` when `A_i` is singular or its
/// condition number exceeds `max_condition` (too few or collinear / coplanar neighbours).
pub fn correction_matrix<const D: usize>(
    particle: usize,
    pairs: impl Iterator<Item = (SVector<f64, D>, f64, SVector<f64, D>)>,
    max_condition: f64,
) -> Result<SMatrix<f64, D, D>>
where
    SMatrix<f64, D, D>: MomentMatrix,
{
    let mut a = SMatrix::<f64, D, D>::zeros();
    let mut n = 0;
    for (xi, v, gw) in pairs {
        a += v * xi * gw.transpose();
        n += 1;
    }
    let condition = a.condition();
    // written so that a NaN condition number is rejected too
    #[allow(clippy::neg_cmp_op_on_partial_ord)]
    let rejected = !(condition <= max_condition);
    if rejected {
        return Err(ShellError::IllConditioned {
            particle,
            neighbours: n,
            condition,
        });
    }
    // condition checked above, so the inverse exists
    let inv = a.try_inverse().ok_or(ShellError::IllConditioned {
        particle,
        neighbours: n,
        condition: f64::INFINITY,
    })?;
    Ok(inv.transpose())
}

/// The largest condition number of the scaled quadratic moment matrix `M_i` accepted by
/// [`quadratic_weights`]: it is the square of the linear bound's scale, because `M_i`
/// holds second moments of the offsets.
pub fn quadratic_max_condition(max_condition: f64) -> f64 {
    max_condition * max_condition
}

/// Second-order correction of one particle's CSPM weights (see
/// [`GradientCorrection::Quadratic`]).
///
/// `pairs` yields `(ξ_j, w_j)`: tangential offset \[m\] and weight `V0_j W_ij` \[m²\];
/// `grad` holds the CSPM weights `V0_j g⁰_ij` \[m\] per pair (same order) on entry and the
/// second-order weights on return; `h` \[m\] scales the basis so that `M_i` is
/// dimensionless. Errors with [`ShellError::IllConditioned`] when `M_i` is singular or its
/// condition number exceeds `max_condition` (too few neighbours, or all of them on one
/// line or conic).
pub fn quadratic_weights(
    particle: usize,
    pairs: &[(Vector2<f64>, f64)],
    h: f64,
    max_condition: f64,
    grad: &mut [[f64; 2]],
) -> Result<()> {
    quadratic_weights_n::<2, 5>(particle, pairs, h, max_condition, grad)
}

/// [`quadratic_weights`] in `D` dimensions with `Q = D + D(D+1)/2` basis functions: the
/// shell's tangent plane (`D = 2`, `Q = 5`) and the solid (`D = 3`, `Q = 9`,
/// `p = (ξ1, ξ2, ξ3, ξ1², ξ1ξ2, ξ1ξ3, ξ2², ξ2ξ3, ξ3²)/h^{1,1,1,2,...}`, `V0` a volume).
/// The 2-D case performs exactly the operations of [`quadratic_weights`].
pub fn quadratic_weights_n<const D: usize, const Q: usize>(
    particle: usize,
    pairs: &[(SVector<f64, D>, f64)],
    h: f64,
    max_condition: f64,
    grad: &mut [[f64; D]],
) -> Result<()> {
    quadratic_weights_at::<D, Q>(particle, pairs, h, max_condition, &SVector::zeros(), grad)
}

/// [`quadratic_weights_n`] whose weights give the gradient of every quadratic field at
/// the point `X_i + s` instead of at the particle (`s` \[m\], in the same frame as the
/// offsets `ξ_j`): the conditions become `Σ_j V0_j g_ij ⊗ p(ξ_j) = ∇p(s)`, i.e.
/// `R_i = [I/h | ∇q(s)] − Σ_j γ_j p_jᵀ` with `∂(ξ_k ξ_l/h²)/∂ξ_a = (δ_ak s_l + δ_al s_k)/h²`.
/// With `s = 0` it performs exactly the operations of [`quadratic_weights_n`]. The
/// boundary rows of the shell sample their strain inward of the particle this way
/// (docs/theory.md §2, boundary quadrature).
pub fn quadratic_weights_at<const D: usize, const Q: usize>(
    particle: usize,
    pairs: &[(SVector<f64, D>, f64)],
    h: f64,
    max_condition: f64,
    shift: &SVector<f64, D>,
    grad: &mut [[f64; D]],
) -> Result<()> {
    const { assert!(Q == D + D * (D + 1) / 2) };
    let basis = |xi: &SVector<f64, D>| {
        let mut p = SVector::<f64, Q>::zeros();
        for k in 0..D {
            p[k] = xi[k] / h;
        }
        let mut m = D;
        for k in 0..D {
            for l in k..D {
                p[m] = (xi[k] / h) * (xi[l] / h);
                m += 1;
            }
        }
        p
    };
    let mut m = SMatrix::<f64, Q, Q>::zeros();
    // R = [I/h | 0] − Σ_j γ_j p_jᵀ
    let mut r = SMatrix::<f64, D, Q>::zeros();
    for k in 0..D {
        r[(k, k)] = 1.0 / h;
    }
    if shift.iter().any(|&c| c != 0.0) {
        let mut m = D;
        for k in 0..D {
            for l in k..D {
                r[(k, m)] += shift[l] / (h * h);
                r[(l, m)] += shift[k] / (h * h);
                m += 1;
            }
        }
    }
    for ((xi, w), g) in pairs.iter().zip(grad.iter()) {
        let p = basis(xi);
        m += p * p.transpose() * *w;
        r -= SVector::<f64, D>::from(*g) * p.transpose();
    }
    let ill = |condition| ShellError::IllConditioned {
        particle,
        neighbours: pairs.len(),
        condition,
    };
    // the eigenvalues of the generic size through a dynamic copy (the same algorithm)
    let eig = DMatrix::from_column_slice(Q, Q, m.as_slice()).symmetric_eigenvalues();
    let (lo, hi) = (eig.min(), eig.max());
    let condition = if lo > 0.0 { hi / lo } else { f64::INFINITY };
    // written so that a NaN condition number is rejected too
    #[allow(clippy::neg_cmp_op_on_partial_ord)]
    if !(condition <= max_condition) {
        return Err(ill(condition));
    }
    let chol = m.cholesky().ok_or(ill(f64::INFINITY))?;
    // Λ = R M⁻¹ (M symmetric): Λᵀ = M⁻¹ Rᵀ
    let lambda = chol.solve(&r.transpose()).transpose();
    for ((xi, w), g) in pairs.iter().zip(grad.iter_mut()) {
        let d = lambda * basis(xi) * *w;
        for k in 0..D {
            g[k] += d[k];
        }
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::sph::Kernel;

    #[test]
    fn condition_of_diagonal() {
        let a = Matrix2::new(4.0, 0.0, 0.0, 1.0);
        assert!((condition_number(&a) - 4.0).abs() < 1e-12);
        assert!(condition_number(&Matrix2::new(1.0, 2.0, 2.0, 4.0)).is_infinite());
    }

    /// The quadratic weights reproduce the gradient of every quadratic field exactly on a
    /// one-sided (edge) neighbourhood, where first-order CSPM does not.
    /// The one-sided neighbourhood of a particle on the edge of a unit grid (offsets
    /// `ξ` with `ξ2 ≤ 0` within `2h`) with Wendland-shaped weights.
    fn edge_pairs(h: f64) -> Vec<(Vector2<f64>, f64)> {
        let mut pairs = Vec::new();
        for a in -3i32..=3 {
            for b in -3i32..=0 {
                let xi = Vector2::new(a as f64, b as f64);
                let r = xi.norm();
                if r > 0.0 && r < 2.0 * h {
                    let q = r / (2.0 * h);
                    pairs.push((xi, (1.0 - q).powi(4) * (1.0 + 4.0 * q)));
                }
            }
        }
        pairs
    }

    #[test]
    fn quadratic_weights_are_exact_for_quadratics_at_an_edge() {
        let h = 1.3;
        let pairs = edge_pairs(h);
        // start from plain (uncorrected) kernel-gradient-like weights: the correction only
        // needs the result to be exact, whatever the starting weights
        let mut w: Vec<[f64; 2]> = pairs
            .iter()
            .map(|(xi, wj)| [-xi.x * wj, -xi.y * wj])
            .collect();
        quadratic_weights(0, &pairs, h, 1e6, &mut w).unwrap();
        let f = |x: &Vector2<f64>| {
            0.3 + 2.0 * x.x - x.y + 0.7 * x.x * x.x - 1.1 * x.x * x.y + 0.4 * x.y * x.y
        };
        let grad = pairs
            .iter()
            .zip(&w)
            .fold(Vector2::zeros(), |s, ((xi, _), g)| {
                s + Vector2::new(g[0], g[1]) * (f(xi) - f(&Vector2::zeros()))
            });
        assert!((grad - Vector2::new(2.0, -1.0)).norm() < 1e-12, "{grad}");
    }

    /// The shifted weights give the gradient of a quadratic at `X_i + s`, not at `X_i`
    /// (and the unshifted gradient differs there, so the test sees the shift).
    #[test]
    fn shifted_quadratic_weights_give_the_gradient_at_the_shifted_point() {
        let h = 1.3;
        let pairs = edge_pairs(h);
        let start: Vec<[f64; 2]> = pairs
            .iter()
            .map(|(xi, wj)| [-xi.x * wj, -xi.y * wj])
            .collect();
        let f = |x: &Vector2<f64>| {
            0.3 + 2.0 * x.x - x.y + 0.7 * x.x * x.x - 1.1 * x.x * x.y + 0.4 * x.y * x.y
        };
        let exact = |x: &Vector2<f64>| {
            Vector2::new(2.0 + 1.4 * x.x - 1.1 * x.y, -1.0 - 1.1 * x.x + 0.8 * x.y)
        };
        let s = Vector2::new(0.1, -0.17);
        let mut w = start.clone();
        quadratic_weights_at::<2, 5>(0, &pairs, h, 1e6, &s, &mut w).unwrap();
        let grad = pairs
            .iter()
            .zip(&w)
            .fold(Vector2::zeros(), |acc, ((xi, _), g)| {
                acc + Vector2::new(g[0], g[1]) * (f(xi) - f(&Vector2::zeros()))
            });
        assert!((grad - exact(&s)).norm() < 1e-12, "{grad} vs {}", exact(&s));
        assert!((exact(&s) - exact(&Vector2::zeros())).norm() > 0.1);
        // zero shift: bit for bit the unshifted weights
        let (mut a, mut b) = (start.clone(), start);
        quadratic_weights_at::<2, 5>(0, &pairs, h, 1e6, &Vector2::zeros(), &mut a).unwrap();
        quadratic_weights(0, &pairs, h, 1e6, &mut b).unwrap();
        assert_eq!(a, b);
    }

    #[test]
    fn quadratic_weights_reject_collinear_neighbours() {
        let pairs: Vec<_> = (1..6).map(|k| (Vector2::new(k as f64, 0.0), 1.0)).collect();
        let mut w = vec![[0.0; 2]; pairs.len()];
        let e = quadratic_weights(3, &pairs, 1.0, 1e6, &mut w).unwrap_err();
        assert!(matches!(e, ShellError::IllConditioned { particle: 3, .. }));
    }

    /// The 3 × 3 correction reproduces the gradient of every linear field exactly on a
    /// one-sided (corner) 3-D neighbourhood.
    #[test]
    fn cspm_3d_is_exact_for_linear_fields_at_a_corner() {
        use nalgebra::Vector3;
        let h = 1.3;
        let mut pairs = Vec::new();
        for a in 0i32..=3 {
            for b in 0i32..=3 {
                for c in -1i32..=2 {
                    let xi = Vector3::new(a as f64, b as f64, c as f64);
                    let r = xi.norm();
                    if r > 0.0 && r < 2.0 * h {
                        let dw =
                            crate::sph::WendlandC2.dw_dr_in(crate::sph::Dimension::Three, r, h);
                        // ∇_i W(|X_i - X_j|) = W'(r) (X_i - X_j)/r = -W'(r) ξ/r
                        pairs.push((xi, 0.8, -dw / r * xi));
                    }
                }
            }
        }
        let b = correction_matrix(5, pairs.iter().copied(), 1e4).unwrap();
        let grad = Vector3::new(0.7, -1.2, 2.5);
        let g = pairs.iter().fold(Vector3::zeros(), |s, (xi, v, gw)| {
            s + (b * gw) * (*v * grad.dot(xi))
        });
        assert!((g - grad).norm() < 1e-12, "{g}");
        let flat: Vec<_> = pairs.iter().filter(|p| p.0.z == 0.0).copied().collect();
        let e = correction_matrix(5, flat.into_iter(), 1e4).unwrap_err();
        assert!(matches!(e, ShellError::IllConditioned { particle: 5, .. }));
    }

    #[test]
    fn collinear_neighbours_are_rejected() {
        let pairs = (1..4).map(|k| {
            let xi = Vector2::new(k as f64, 0.0);
            (xi, 1.0, -xi)
        });
        let e = correction_matrix(7, pairs, DEFAULT_MAX_CONDITION).unwrap_err();
        assert!(matches!(
            e,
            ShellError::IllConditioned {
                particle: 7,
                neighbours: 3,
                ..
            }
        ));
    }
}
