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

use nalgebra::{Matrix2, Vector2};

use crate::error::{Result, ShellError};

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

/// Build the correction `B_i = A_i^{-T}` from `(ξ_j, V0_j, ∇W_ij)` triples.
///
/// Returns [`ShellError::IllConditioned`] naming `particle` when `A_i` is singular or its
/// condition number exceeds `max_condition` (too few or collinear neighbours).
pub fn correction_matrix(
    particle: usize,
    pairs: impl Iterator<Item = (Vector2<f64>, f64, Vector2<f64>)>,
    max_condition: f64,
) -> Result<Matrix2<f64>> {
    let mut a = Matrix2::zeros();
    let mut n = 0;
    for (xi, v, gw) in pairs {
        a += v * xi * gw.transpose();
        n += 1;
    }
    let condition = condition_number(&a);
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

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn condition_of_diagonal() {
        let a = Matrix2::new(4.0, 0.0, 0.0, 1.0);
        assert!((condition_number(&a) - 4.0).abs() < 1e-12);
        assert!(condition_number(&Matrix2::new(1.0, 2.0, 2.0, 4.0)).is_infinite());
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
