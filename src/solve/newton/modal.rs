//! Natural modes of vibration about the current state: the lowest eigenpairs of
//! `K φ = ω² M φ`.
//!
//! `K` is the tangent stiffness of the Newton solver (the exact Hessian of the stored
//! energy and of the effects that give a tangent, at the current state and load factor:
//! about the reference it is the small-vibration stiffness, about a loaded equilibrium it
//! includes the geometric stiffness), on the free DOFs that constraints leave
//! ([`crate::solve::Implicit`]). `M` is the lumped mass of the explicit step: the
//! particle mass `m_i = ρ t_i V0_i` on each free translation and the rotary inertia
//! `I_i = ρ t_i³/12 V0_i` on each free rotation of the director (physical, without the
//! explicit step's rotary-inertia scale `α`).
//!
//! The eigenpairs come from subspace iteration with shift-invert (Bathe): a block of
//! `p = max(2k, k + 8)` vectors is multiplied by `(K − σM)⁻¹ M` (one sparse Cholesky
//! factorisation, `p` solves per iteration) and projected (Rayleigh–Ritz) until the `k`
//! lowest eigenvalues change by less than the tolerance. The shift `σ < 0` makes
//! `K − σM` positive definite even when rigid modes are free (a free plate's six zero
//! frequencies are returned as modes like the others). Each mode's residual
//! `|K_s φ − ω² M φ| / |K_s φ|` (`K_s` the symmetric part) is checked.

use nalgebra::{DMatrix, Vector3};

use super::linear::matvec;
use super::solver::Implicit;
use crate::error::{Result, ShellError};
use crate::solve::Simulation;

/// Parameters of [`natural_modes`].
#[derive(Debug, Clone, PartialEq)]
pub struct ModalParams {
    /// Number of modes wanted, lowest first \[-\] (≥ 1; default 6).
    pub modes: usize,
    /// Relative change of every wanted eigenvalue between two iterations below which the
    /// residuals are checked \[-\] (default 1e-12).
    pub tolerance: f64,
    /// Most subspace iterations \[-\] (default 300).
    pub max_iterations: usize,
    /// Largest accepted residual `|K_s φ − ω² M φ| / |K_s φ|` of a returned mode \[-\]
    /// (default 1e-6).
    pub max_residual: f64,
}

impl ModalParams {
    /// Six modes, tolerance 1e-12, at most 300 iterations, residuals below 1e-6.
    pub fn new() -> Self {
        Self {
            modes: 6,
            tolerance: 1e-12,
            max_iterations: 300,
            max_residual: 1e-6,
        }
    }

    /// The same with `modes` modes.
    #[must_use]
    pub fn modes(mut self, modes: usize) -> Self {
        self.modes = modes;
        self
    }

    fn validate(&self) -> Result<()> {
        let bad = |name: &'static str, value: f64, reason: &'static str| {
            Err(ShellError::InvalidParameter {
                name,
                value,
                reason,
            })
        };
        if self.modes == 0 {
            return bad("modes", 0.0, "at least one mode must be asked for");
        }
        if !(self.tolerance.is_finite() && self.tolerance > 0.0) {
            return bad("modal tolerance", self.tolerance, "must be finite and > 0");
        }
        if self.max_iterations == 0 {
            return bad("modal max_iterations", 0.0, "must be at least 1");
        }
        if !(self.max_residual.is_finite() && self.max_residual > 0.0) {
            return bad(
                "modal max_residual",
                self.max_residual,
                "must be finite and > 0",
            );
        }
        Ok(())
    }
}

impl Default for ModalParams {
    fn default() -> Self {
        Self::new()
    }
}

/// One natural mode.
#[derive(Debug, Clone)]
pub struct Mode {
    /// Eigenvalue `ω²` \[rad²/s²\] (about zero for a rigid mode; negative about an
    /// unstable state).
    pub eigenvalue: f64,
    /// Circular frequency `ω = √max(ω², 0)` \[rad/s\].
    pub omega: f64,
    /// Frequency `ω / 2π` \[Hz\].
    pub frequency: f64,
    /// Residual `|K_s φ − ω² M φ| / |K_s φ|` of the returned vector \[-\].
    pub residual: f64,
    /// Translation of every particle \[m per unit modal mass\], `φᵀ M φ = 1`.
    pub translation: Vec<Vector3<f64>>,
    /// Rotation vector of every particle's director \[rad per unit modal mass\].
    pub rotation: Vec<Vector3<f64>>,
}

/// What [`natural_modes`] found.
#[derive(Debug, Clone)]
pub struct Modes {
    /// The modes, lowest eigenvalue first.
    pub modes: Vec<Mode>,
    /// Subspace iterations taken \[-\].
    pub iterations: usize,
    /// The shift `σ` used \[rad²/s²\] (negative).
    pub shift: f64,
    /// Size `p` of the iterated block \[-\].
    pub block: usize,
}

/// The `params.modes` lowest natural modes of `sim` about its current state, lowest
/// first (module docs: `K φ = ω² M φ` by shift-invert subspace iteration). Velocities
/// are zeroed; the state is not changed.
///
/// Errors: [`ShellError::InvalidParameter`] for bad parameters or more modes than free
/// DOFs; [`ShellError::NoTangent`] for a model without a tangent (an effect without one,
/// prescribed motions); [`ShellError::ModesNotConverged`] when the iteration or a mode's
/// residual misses its tolerance within `params.max_iterations`.
pub fn natural_modes(sim: &mut Simulation, params: &ModalParams) -> Result<Modes> {
    params.validate()?;
    let mut imp = Implicit::new(sim)?;
    let ndof = imp.ndof();
    let k = params.modes;
    if k > ndof {
        return Err(ShellError::InvalidParameter {
            name: "modes",
            value: k as f64,
            reason: "more modes than free degrees of freedom",
        });
    }
    let p = (2 * k).max(k + 8).min(ndof);
    let values = imp.assemble(sim)?;
    let entries = imp.entries().to_vec();
    let mass = dof_mass(sim, &imp);
    // the symmetric part of K times v
    let transposed: Vec<(usize, usize)> = entries.iter().map(|&(r, c)| (c, r)).collect();
    let stiffness_times = |v: &[f64], y: &mut [f64]| {
        let mut yt = vec![0.0; v.len()];
        matvec(&entries, &values, v, y);
        matvec(&transposed, &values, v, &mut yt);
        for (a, b) in y.iter_mut().zip(&yt) {
            *a = 0.5 * (*a + b);
        }
    };
    // shift: a small fraction of the largest diagonal ratio, raised until K − σM is
    // positive definite (round-off can leave a free rigid mode slightly negative)
    let ratio = entries
        .iter()
        .zip(&values)
        .filter(|((r, c), _)| r == c)
        .map(|(&(r, _), v)| v.abs() / mass[r])
        .fold(0.0, f64::max)
        .max(f64::MIN_POSITIVE);
    let mut sigma = -1e-9 * ratio;
    let factor = loop {
        let shift: Vec<f64> = mass.iter().map(|m| -sigma * m).collect();
        if let Some(f) = imp.shifted_cholesky(&values, &shift)? {
            break f;
        }
        sigma *= 10.0;
        if sigma < -1e-2 * ratio {
            return Err(ShellError::NoTangent {
                what: "natural modes: the shifted tangent K - σM is not positive definite \
                       (the state is unstable: past a limit or bifurcation point)"
                    .into(),
            });
        }
    };
    // deterministic start: a pseudo-random block (a linear congruential sequence), so
    // that every mode has a part in it
    let mut x = DMatrix::<f64>::zeros(ndof, p);
    let mut seed: u64 = 0x9E37_79B9_7F4A_7C15;
    for c in 0..p {
        for r in 0..ndof {
            seed = seed
                .wrapping_mul(6_364_136_223_846_793_005)
                .wrapping_add(1_442_695_040_888_963_407);
            x[(r, c)] = ((seed >> 11) as f64 / (1u64 << 53) as f64) - 0.5;
        }
    }
    let mut lambda = vec![f64::INFINITY; p];
    let mut residuals = vec![f64::INFINITY; k];
    let mut converged = false;
    let mut iterations = 0usize;
    let mut change = f64::INFINITY;
    let mut kx = vec![0.0; ndof];
    while iterations < params.max_iterations {
        iterations += 1;
        // Y = M X, Z = (K − σM)⁻¹ Y
        let mut y = x.clone();
        for (r, m) in mass.iter().enumerate() {
            y.row_mut(r).scale_mut(*m);
        }
        let mut z = y.clone();
        for mut col in z.column_iter_mut() {
            factor.apply(col.as_mut_slice());
        }
        // projections: (K − σM) ↦ Zᵀ Y, M ↦ Zᵀ M Z
        let kr = z.transpose() * &y;
        let mut mz = z.clone();
        for (r, m) in mass.iter().enumerate() {
            mz.row_mut(r).scale_mut(*m);
        }
        let mr = z.transpose() * &mz;
        let (mu, q) = projected_eigen(kr, mr)?;
        x = &z * q;
        let next: Vec<f64> = mu.iter().map(|m| m + sigma).collect();
        change = (0..k)
            .map(|i| (next[i] - lambda[i]).abs() / next[i].abs().max(-sigma))
            .fold(0.0, f64::max);
        lambda = next;
        if change <= params.tolerance {
            for (i, res) in residuals.iter_mut().enumerate() {
                let phi: Vec<f64> = x.column(i).iter().copied().collect();
                stiffness_times(&phi, &mut kx);
                *res = relative_residual(&kx, &phi, &mass, lambda[i], sigma);
            }
            if residuals.iter().all(|&r| r <= params.max_residual) {
                converged = true;
                break;
            }
        }
    }
    if !converged {
        let settled = residuals.iter().all(|r| r.is_finite());
        let (residual, tolerance) = if settled {
            (
                residuals.iter().copied().fold(0.0, f64::max),
                params.max_residual,
            )
        } else {
            (change, params.tolerance)
        };
        return Err(ShellError::ModesNotConverged {
            iterations,
            residual,
            tolerance,
        });
    }
    let dofs = imp.dofs();
    let n = sim.len();
    let mut out = Vec::with_capacity(k);
    for i in 0..k {
        let phi: Vec<f64> = x.column(i).iter().copied().collect();
        let (l, residual) = (lambda[i], residuals[i]);
        let mut translation = vec![Vector3::zeros(); n];
        let mut rotation = vec![Vector3::zeros(); n];
        for m in 0..n {
            for (g, v, rot) in dofs.local(m) {
                if rot {
                    rotation[m] += v * phi[g];
                } else {
                    translation[m] += v * phi[g];
                }
            }
        }
        let omega = l.max(0.0).sqrt();
        out.push(Mode {
            eigenvalue: l,
            omega,
            frequency: omega / (2.0 * std::f64::consts::PI),
            residual,
            translation,
            rotation,
        });
    }
    Ok(Modes {
        modes: out,
        iterations,
        shift: sigma,
        block: p,
    })
}

/// `|K_s φ − λ M φ| / max(|K_s φ|, |σ| |M φ|)` with `kx = K_s φ`.
fn relative_residual(kx: &[f64], phi: &[f64], mass: &[f64], lambda: f64, sigma: f64) -> f64 {
    let res: f64 = kx
        .iter()
        .zip(phi)
        .zip(mass)
        .map(|((a, f), m)| (a - lambda * m * f).powi(2))
        .sum::<f64>()
        .sqrt();
    let kn = kx.iter().map(|a| a * a).sum::<f64>().sqrt();
    let mn = phi
        .iter()
        .zip(mass)
        .map(|(f, m)| (m * f).powi(2))
        .sum::<f64>()
        .sqrt();
    res / kn.max(-sigma * mn)
}

/// The lumped mass of every free DOF: `m_i` per translation, `ρ t³/12 V0` per rotation,
/// summed over the members of a linked DOF.
fn dof_mass(sim: &Simulation, imp: &Implicit) -> Vec<f64> {
    let dofs = imp.dofs();
    let rho = sim.material.density;
    let mut mass = vec![0.0; imp.ndof()];
    for m in 0..sim.len() {
        let (t, a) = (sim.geo.thickness[m], sim.geo.area[m]);
        for (g, _, rot) in dofs.local(m) {
            mass[g] += if rot {
                rho * t * t * t / 12.0 * a
            } else {
                rho * t * a
            };
        }
    }
    mass
}

/// Eigenpairs of the projected pencil `kr q = μ mr q`, ascending, with `qᵀ mr q = I`.
fn projected_eigen(kr: DMatrix<f64>, mr: DMatrix<f64>) -> Result<(Vec<f64>, DMatrix<f64>)> {
    let sym = |a: DMatrix<f64>| (&a + a.transpose()) * 0.5;
    let (kr, mr) = (sym(kr), sym(mr));
    let chol = mr.cholesky().ok_or_else(|| ShellError::NoTangent {
        what: "natural modes: the iterated block lost its rank (fewer free DOFs than the \
               subspace, or a zero mass)"
            .into(),
    })?;
    let l = chol.l();
    let linv = l
        .clone()
        .try_inverse()
        .ok_or_else(|| ShellError::NoTangent {
            what: "natural modes: a singular projected mass".into(),
        })?;
    let c = sym(&linv * kr * linv.transpose());
    let rows = c.nrows();
    let eig = c.symmetric_eigen();
    let mut order: Vec<usize> = (0..eig.eigenvalues.len()).collect();
    // μ are eigenvalues of (K − σM)⁻¹'s projection inverted: Zᵀ Y = Zᵀ (K − σM) Z, so
    // they are (λ − σ) directly
    order.sort_by(|&a, &b| eig.eigenvalues[a].total_cmp(&eig.eigenvalues[b]));
    let mu: Vec<f64> = order.iter().map(|&i| eig.eigenvalues[i]).collect();
    let v = DMatrix::from_fn(rows, order.len(), |r, j| eig.eigenvectors[(r, order[j])]);
    Ok((mu, linv.transpose() * v))
}
