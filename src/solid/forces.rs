//! The 3-D Saint Venant–Kirchhoff law and the internal force pass of the solid.

use nalgebra::{Matrix3, SMatrix, Vector3};

use crate::shell::SaintVenantKirchhoff;

/// Lamé's first parameter in 3-D, `λ = E ν / ((1 + ν)(1 - 2ν))` \[Pa\] (the shell's
/// plane-stress `λ*` is [`SaintVenantKirchhoff::lambda_plane_stress`]).
pub fn lame_lambda(mat: &SaintVenantKirchhoff) -> f64 {
    let (e, nu) = (mat.youngs_modulus, mat.poisson_ratio);
    e * nu / ((1.0 + nu) * (1.0 - 2.0 * nu))
}

/// The 3-D Saint Venant–Kirchhoff law at deformation gradient `F`: with
/// `E = (FᵀF - I)/2`, `S = λ tr(E) I + 2μ E` (`λ` = [`lame_lambda`], `μ` =
/// [`SaintVenantKirchhoff::mu`]), returns the first Piola–Kirchhoff stress `P = F S`
/// \[Pa\] and the stored energy per reference volume `ψ = λ/2 tr(E)² + μ E:E` \[J/m³\].
/// The shell's transverse shear factor plays no part (there is no shell kinematics).
pub fn stress(mat: &SaintVenantKirchhoff, f: &Matrix3<f64>) -> (Matrix3<f64>, f64) {
    stress_with(lame_lambda(mat), mat.mu(), f)
}

/// [`stress`] with the Lamé constants given.
#[inline]
pub(crate) fn stress_with(lambda: f64, mu: f64, f: &Matrix3<f64>) -> (Matrix3<f64>, f64) {
    let (e, s) = green_strain_and_stress(lambda, mu, f);
    let tr = e.trace();
    (f * s, 0.5 * lambda * tr * tr + mu * e.norm_squared())
}

/// The Green–Lagrange strain `E = (FᵀF - I)/2` \[-\] and the second Piola–Kirchhoff
/// stress `S = λ tr(E) I + 2μ E` \[Pa\] at `F`, which the stress and both tangents use.
#[inline]
fn green_strain_and_stress(lambda: f64, mu: f64, f: &Matrix3<f64>) -> (Matrix3<f64>, Matrix3<f64>) {
    let e = 0.5 * (f.transpose() * f - Matrix3::identity());
    let s = Matrix3::from_diagonal_element(lambda * e.trace()) + 2.0 * mu * e;
    (e, s)
}

/// The stencil `{i} ∪ N(i)` of particle `i` into `nodes`, and its gradient weights into
/// `g`: `g_j = G_ij` for each neighbour, `g_i = -Σ_j G_ij` for `i` itself (first), so
/// that `∂F_i/∂u_s = e ⊗ g_s` for every `s` of the stencil.
fn stencil(pairs: &Pairs, i: usize, nodes: &mut Vec<usize>, g: &mut Vec<Vector3<f64>>) {
    nodes.clear();
    g.clear();
    nodes.push(i);
    g.push(Vector3::zeros());
    for p in pairs.offsets[i]..pairs.offsets[i + 1] {
        nodes.push(pairs.index[p] as usize);
        g.push(pairs.grad[p]);
        g[0] -= pairs.grad[p];
    }
}

/// The material tangent `C = ∂P/∂F` of the 3-D Saint Venant–Kirchhoff law of [`stress`]
/// at `F`, as a 9 × 9 matrix on the column-major vectorisation of 3 × 3 matrices
/// (`P_aA` at index `a + 3A`): `C[a + 3A, b + 3B] = ∂P_aA/∂F_bB` \[Pa\]. From
/// `dP = dF S + F (λ tr(dE) I + 2μ dE)`, `dE = sym(Fᵀ dF)`:
/// `C_aAbB = δ_ab S_AB + λ F_aA F_bB + μ (F Fᵀ)_ab δ_AB + μ F_aB F_bA`, which has the
/// major symmetry `C_aAbB = C_bBaA` (it is the Hessian of `ψ`).
pub fn material_tangent(mat: &SaintVenantKirchhoff, f: &Matrix3<f64>) -> SMatrix<f64, 9, 9> {
    material_tangent_with(lame_lambda(mat), mat.mu(), f)
}

/// [`material_tangent`] with the Lamé constants given.
pub(crate) fn material_tangent_with(lambda: f64, mu: f64, f: &Matrix3<f64>) -> SMatrix<f64, 9, 9> {
    let (_, s) = green_strain_and_stress(lambda, mu, f);
    let fft = f * f.transpose();
    let mut c = SMatrix::<f64, 9, 9>::zeros();
    for a in 0..3 {
        for aa in 0..3 {
            for b in 0..3 {
                for bb in 0..3 {
                    let mut v = lambda * f[(a, aa)] * f[(b, bb)] + mu * f[(a, bb)] * f[(b, aa)];
                    if a == b {
                        v += s[(aa, bb)];
                    }
                    if aa == bb {
                        v += mu * fft[(a, b)];
                    }
                    c[(a + 3 * aa, b + 3 * bb)] = v;
                }
            }
        }
    }
    c
}

/// The 3 × 3 block `Σ_{A,B} g_s[A] C_aAbB g_t[B]` of [`material_tangent`] contracted
/// with two gradient weights, in closed form:
/// `(g_s · S g_t) I + λ (F g_s)(F g_t)ᵀ + μ (g_s · g_t) F Fᵀ + μ (F g_t)(F g_s)ᵀ`;
/// `fg_s = F g_s`, `sg_t = S g_t`, `fg_t = F g_t`, `ff_t = F Fᵀ` precomputed.
#[inline]
#[allow(clippy::too_many_arguments)]
fn material_block(
    lambda: f64,
    mu: f64,
    gs: &Vector3<f64>,
    gt: &Vector3<f64>,
    fgs: &Vector3<f64>,
    fgt: &Vector3<f64>,
    sgt: &Vector3<f64>,
    fft: &Matrix3<f64>,
) -> Matrix3<f64> {
    Matrix3::from_diagonal_element(gs.dot(sgt))
        + (lambda * fgs) * fgt.transpose()
        + (mu * fgt) * fgs.transpose()
        + fft * (mu * gs.dot(gt))
}

/// The material part of the tangent stiffness `K = ∂(-f_int)/∂u` \[N/m\] at
/// displacements `u` \[m\], the Hessian of `Σ_i V_i ψ(F_i)`: with the stencil
/// `{i} ∪ N(i)` of particle `i` and its weights `g_j = G_ij`, `g_i = -Σ_j G_ij`
/// (`∂F_i/∂u_s = e ⊗ g_s`), particle `i` adds
/// `K_st += V_i Σ_{A,B} g_s[A] C_aAbB(F_i) g_t[B]` for every pair `s, t` of its stencil
/// ([`material_tangent`]; the closed form of `material_block`). Every block is given
/// to `add(s, t, K_st)` (row particle `s`, column particle `t`); the blocks of one
/// stencil are computed for `s ≤ t` and given twice, `K_ts = K_stᵀ`, so the sum is
/// symmetric by construction. Blocks of the same `(s, t)` from different stencils are
/// to be summed.
pub(crate) fn material_stiffness(
    pairs: &Pairs,
    vol: &[f64],
    lambda: f64,
    mu: f64,
    u: &[Vector3<f64>],
    mut add: impl FnMut(usize, usize, &Matrix3<f64>),
) {
    let n = vol.len();
    let mut nodes: Vec<usize> = Vec::new();
    let mut g: Vec<Vector3<f64>> = Vec::new();
    let mut fg: Vec<Vector3<f64>> = Vec::new();
    let mut sg: Vec<Vector3<f64>> = Vec::new();
    for i in 0..n {
        stencil(pairs, i, &mut nodes, &mut g);
        let mut h = Matrix3::zeros();
        for p in pairs.offsets[i]..pairs.offsets[i + 1] {
            h += (u[pairs.index[p] as usize] - u[i]) * pairs.grad[p].transpose();
        }
        let f = h + Matrix3::identity();
        let (_, s) = green_strain_and_stress(lambda, mu, &f);
        let fft = f * f.transpose();
        let v = vol[i];
        fg.clear();
        sg.clear();
        for gt in &g {
            fg.push(f * gt);
            sg.push(s * gt);
        }
        for t in 0..nodes.len() {
            for s_ in 0..=t {
                let k =
                    v * material_block(lambda, mu, &g[s_], &g[t], &fg[s_], &fg[t], &sg[t], &fft);
                add(nodes[s_], nodes[t], &k);
                if s_ != t {
                    add(nodes[t], nodes[s_], &k.transpose());
                }
            }
        }
    }
}

/// The hourglass part of the tangent stiffness \[N/m\], the Hessian of
/// `Π_hg = Σ_pairs ½ k_ij |δ_ij|²`: `δ_ij = Σ_s c_s u_s` is linear in `u` with
/// `c_s = [s = j] - [s = i] - g_s · ΔX_ij` over the stencil of `i` (the weights `g_s` of
/// [`material_stiffness`]), so the part is constant: `K_st += k_ij c_s c_t I` for every
/// pair, given to `add(s, t, K_st)` as [`material_stiffness`] does (`s ≤ t` computed,
/// both orders given).
pub(crate) fn hourglass_stiffness(
    pairs: &Pairs,
    x0: &[Vector3<f64>],
    mut add: impl FnMut(usize, usize, &Matrix3<f64>),
) {
    let n = x0.len();
    let mut nodes: Vec<usize> = Vec::new();
    let mut g: Vec<Vector3<f64>> = Vec::new();
    let mut c: Vec<f64> = Vec::new();
    let mut hk: Vec<f64> = Vec::new();
    for i in 0..n {
        let rg = pairs.offsets[i]..pairs.offsets[i + 1];
        if rg.clone().all(|p| pairs.stiffness[p] == 0.0) {
            continue;
        }
        stencil(pairs, i, &mut nodes, &mut g);
        let m = nodes.len();
        hk.clear();
        hk.resize(m * m, 0.0);
        for (q, p) in rg.enumerate() {
            let k = pairs.stiffness[p];
            if k == 0.0 {
                continue;
            }
            let dx = x0[pairs.index[p] as usize] - x0[i];
            c.clear();
            c.extend(g.iter().map(|gs| -gs.dot(&dx)));
            c[0] -= 1.0;
            c[q + 1] += 1.0;
            for t in 0..m {
                let kt = k * c[t];
                for s in 0..=t {
                    hk[s + m * t] += kt * c[s];
                }
            }
        }
        for t in 0..m {
            for s in 0..=t {
                let k = Matrix3::from_diagonal_element(hk[s + m * t]);
                add(nodes[s], nodes[t], &k);
                if s != t {
                    add(nodes[t], nodes[s], &k);
                }
            }
        }
    }
}

/// Per-pair set-up data of the force pass, in CSR order (`offsets`, `index` as
/// [`crate::sph::Neighbours`]).
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct Pairs {
    /// Row offsets, `len = n + 1`.
    pub offsets: Vec<usize>,
    /// Neighbour indices, sorted within each row.
    pub index: Vec<u32>,
    /// `G_ij = V_j B_i ∇W_ij` \[m⁰\] (3-D).
    pub grad: Vec<Vector3<f64>>,
    /// Hourglass stiffness `k_ij = c_hg E V_i V_j W_ij / |ΔX_ij|²` \[N/m\].
    pub stiffness: Vec<f64>,
}

/// Internal forces `f` \[N\] (overwritten) at displacements `u` \[m\]; returns the stored
/// energy `Σ V_i ψ_i + Π_hg` \[J\]. `x0` are the reference positions, `vol` the volumes.
/// `scratch` holds one `T_i` per particle.
#[allow(clippy::too_many_arguments)]
pub(crate) fn internal_forces(
    pairs: &Pairs,
    x0: &[Vector3<f64>],
    vol: &[f64],
    lambda: f64,
    mu: f64,
    u: &[Vector3<f64>],
    f: &mut [Vector3<f64>],
    scratch: &mut [Matrix3<f64>],
) -> f64 {
    let n = x0.len();
    f.iter_mut().for_each(|v| *v = Vector3::zeros());
    let mut energy = 0.0;
    for i in 0..n {
        let rg = pairs.offsets[i]..pairs.offsets[i + 1];
        // F_i - I = Σ_j (u_j - u_i) ⊗ G_ij
        let mut h = Matrix3::zeros();
        for p in rg.clone() {
            let j = pairs.index[p] as usize;
            h += (u[j] - u[i]) * pairs.grad[p].transpose();
        }
        let fi = h + Matrix3::identity();
        let (mut t, psi) = stress_with(lambda, mu, &fi);
        energy += vol[i] * psi;
        // hourglass: δ_ij = (u_j - u_i) - (F_i - I) ΔX_ij, r_ij = k_ij δ_ij,
        // H_i = -(1/V_i) Σ_j r_ij ⊗ ΔX_ij, direct force f_i += r_ij, f_j -= r_ij
        let mut psi_hg = Matrix3::zeros();
        for p in rg {
            let k = pairs.stiffness[p];
            if k == 0.0 {
                continue;
            }
            let j = pairs.index[p] as usize;
            let dx = x0[j] - x0[i];
            let d = (u[j] - u[i]) - h * dx;
            let r = k * d;
            energy += 0.5 * k * d.norm_squared();
            psi_hg -= r * dx.transpose();
            f[i] += r;
            f[j] -= r;
        }
        t += psi_hg / vol[i];
        scratch[i] = t;
    }
    // stress forces: f_i += V_i T_i G_ij, f_j -= V_i T_i G_ij
    for i in 0..n {
        let vt = scratch[i] * vol[i];
        for p in pairs.offsets[i]..pairs.offsets[i + 1] {
            let j = pairs.index[p] as usize;
            let c = vt * pairs.grad[p];
            f[i] += c;
            f[j] -= c;
        }
    }
    energy
}

/// The deformation gradient `F_i` of every particle at displacements `u` \[m\].
pub(crate) fn deformation_gradients(pairs: &Pairs, u: &[Vector3<f64>]) -> Vec<Matrix3<f64>> {
    (0..u.len())
        .map(|i| {
            let mut h = Matrix3::identity();
            for p in pairs.offsets[i]..pairs.offsets[i + 1] {
                let j = pairs.index[p] as usize;
                h += (u[j] - u[i]) * pairs.grad[p].transpose();
            }
            h
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A rigid rotation gives zero Green–Lagrange strain, zero stress and zero energy.
    #[test]
    fn rigid_rotation_is_stress_free() {
        let mat = SaintVenantKirchhoff::new(2.1e11, 0.3, 7850.0).unwrap();
        let r = nalgebra::Rotation3::from_euler_angles(0.9, -1.3, 2.2);
        let (p, psi) = stress(&mat, r.matrix());
        // the strain of a rotation matrix is ½(RᵀR − I) = O(ε): the stress is E ε-sized
        assert!(p.norm() < 1e-14 * 2.1e11, "{p}");
        assert!(psi.abs() < 1e-3);
    }

    /// Uniaxial stretch with `ν = 0` gives `S_11 = E E_11`.
    #[test]
    fn uniaxial_stretch_with_zero_poisson() {
        let mat = SaintVenantKirchhoff::new(1.0e6, 0.0, 1.0).unwrap();
        let f = Matrix3::from_diagonal(&Vector3::new(1.1, 1.0, 1.0));
        let (p, _) = stress(&mat, &f);
        let e11 = 0.5 * (1.21 - 1.0);
        assert!((p[(0, 0)] - 1.1 * 1.0e6 * e11).abs() < 1e-6);
        assert!(p[(1, 1)].abs() < 1e-9 && p[(2, 2)].abs() < 1e-9);
    }

    /// `C = ∂P/∂F` against central differences of [`stress_with`] at a finite,
    /// unsymmetric `F` (stretch, shear and rotation): every one of the 81 entries.
    #[test]
    fn material_tangent_matches_differences_of_the_stress() {
        let (lambda, mu) = (1.7e6, 0.9e6);
        let f = Matrix3::new(1.12, 0.07, -0.21, -0.15, 0.93, 0.11, 0.05, 0.32, 1.04);
        let c = material_tangent_with(lambda, mu, &f);
        let h = 1e-6;
        let mut worst: f64 = 0.0;
        for b in 0..3 {
            for bb in 0..3 {
                let mut fp = f;
                let mut fm = f;
                fp[(b, bb)] += h;
                fm[(b, bb)] -= h;
                let dp =
                    (stress_with(lambda, mu, &fp).0 - stress_with(lambda, mu, &fm).0) / (2.0 * h);
                for a in 0..3 {
                    for aa in 0..3 {
                        worst = worst.max((c[(a + 3 * aa, b + 3 * bb)] - dp[(a, aa)]).abs());
                    }
                }
            }
        }
        let scale = c.amax();
        assert!(scale > lambda);
        assert!(worst < 1e-7 * scale, "{worst:e} against {scale:e}");
        // the Hessian of ψ: major symmetry
        assert!((c - c.transpose()).amax() < 1e-12 * scale);
    }

    /// The closed-form block of the assembly equals the contraction of
    /// [`material_tangent_with`] with the two gradient weights.
    #[test]
    fn material_block_is_the_contracted_tangent() {
        let (lambda, mu) = (1.7e6, 0.9e6);
        let f = Matrix3::new(1.12, 0.07, -0.21, -0.15, 0.93, 0.11, 0.05, 0.32, 1.04);
        let c = material_tangent_with(lambda, mu, &f);
        let (_, s) = green_strain_and_stress(lambda, mu, &f);
        let (gs, gt) = (Vector3::new(0.3, -1.2, 0.7), Vector3::new(-0.8, 0.4, 2.1));
        let k = material_block(
            lambda,
            mu,
            &gs,
            &gt,
            &(f * gs),
            &(f * gt),
            &(s * gt),
            &(f * f.transpose()),
        );
        let mut reference = Matrix3::zeros();
        for a in 0..3 {
            for b in 0..3 {
                for aa in 0..3 {
                    for bb in 0..3 {
                        reference[(a, b)] += gs[aa] * c[(a + 3 * aa, b + 3 * bb)] * gt[bb];
                    }
                }
            }
        }
        assert!(
            (k - reference).amax() < 1e-12 * reference.amax(),
            "{k} {reference}"
        );
    }
}
