//! How an effect hands the Jacobian of its generalised forces to the implicit static
//! solvers ([`crate::solve::NewtonParams`]): block by block, through a [`TangentSink`].

use nalgebra::{Matrix3, Vector3};

/// Receives Jacobian blocks of generalised forces from
/// [`Effect::tangent`](crate::model::Effect::tangent); the static solvers assemble them
/// into the tangent stiffness `K = -∂r/∂q`.
pub trait TangentSink {
    /// Add `block = ∂q_row / ∂u_col` (3 × 3): the row quantity `q` of particle `row` is
    /// its force \[N\] (`torque = false`) or its torque \[N·m\] (`torque = true`); the
    /// column variable `u` of particle `col` is its translation \[m\]
    /// (`rotation = false`) or a rotation vector `θ` \[rad\] composed onto its
    /// orientation (`rotation = true`), so that the director moves by `δd = θ × d`:
    /// `∂/∂θ = ∂/∂d · (-[d]×)` ([`skew`]). Blocks of one `(row, col)` pair add up.
    fn add(&mut self, row: usize, torque: bool, col: usize, rotation: bool, block: &Matrix3<f64>);

    /// Add `c_k c_l block` as the force–translation block `∂f_k/∂x_l` for every pair of
    /// entries `(k, c_k)`, `(l, c_l)` of `coef` (particles sorted ascending, each once):
    /// the Jacobian of a force `f_k = -c_k ∂E/∂y` through a combination `y = Σ_l c_l x_l`
    /// of positions, as a stabilisation pair gives. The default calls [`Self::add`] for
    /// every pair; the solvers' sink does it with one block search per row.
    fn add_outer(&mut self, coef: &[(usize, f64)], block: &Matrix3<f64>) {
        for &(k, ck) in coef {
            for &(l, cl) in coef {
                self.add(k, false, l, false, &(block * (ck * cl)));
            }
        }
    }
}

/// The cross-product matrix `[a]×` of `a`, with `[a]× b = a × b`.
#[inline]
pub fn skew(a: &Vector3<f64>) -> Matrix3<f64> {
    Matrix3::new(0.0, -a.z, a.y, a.z, 0.0, -a.x, -a.y, a.x, 0.0)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn skew_is_the_cross_product() {
        let a = Vector3::new(0.3, -1.2, 2.0);
        let b = Vector3::new(-0.7, 0.4, 1.1);
        assert!((skew(&a) * b - a.cross(&b)).norm() < 1e-15);
    }
}
