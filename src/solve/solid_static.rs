//! Static equilibrium of the 3-D continuum solid ([`crate::solid::Solid`]) by
//! Newton–Raphson with the analytic tangent, load stepping and a backtracking line
//! search: the static answers dynamic relaxation ([`crate::solid::Solid::relax`]) needs
//! `ω_max/ω_1` (about 6e4 on a thin strip) times more steps for.
//!
//! The unknowns are the free translations `q` of the particles (each particle's free
//! subspace, the range of its constraint projector [`Solid::free_projector`], spanned by
//! an orthonormal basis `b_{i,a}`; the constrained components are eliminated and keep
//! their value). The residual is the total force `r(q) = λ f_ext + f_int(u(q))` on those
//! DOFs ([`Solid::force_at`]); the tangent `K = -∂r/∂q` is the Hessian of the stored
//! energy `Π = Σ_i V_i ψ(F_i) + Σ_pairs ½ k_ij |δ_ij|²`, whose `F_i - I` and `δ_ij` are
//! linear in `u`: `K = Σ_i V_i A_iᵀ C(F_i) A_i + Σ_pairs k_ij B_ijᵀ B_ij`
//! ([`Solid::material_stiffness`], [`Solid::hourglass_stiffness`], the second constant
//! and assembled once), projected onto the free bases,
//! `K[(s,b), (t,a)] = b_{s,b} · K_st b_{t,a}`. Each particle's stencil `{i} ∪ N(i)` gives
//! a dense block of 3 × 3s; two particles share a stencil only if they are within two
//! steps of the neighbour graph of [`Solid::neighbours`], so the block pattern is that
//! graph's square `P`. Measured against the central-difference tangent by distance-2
//! colouring this replaced (session 10, load average 1.9): 5.1× faster on the block of
//! the tests (99 particles, 81 colours), 9.0× on the strip of BENCHMARKS 1.1 at 3 layers
//! (3,333 particles, 249 colours: 1.2 s against 11.0 s), the entries agreeing to 1.6e-9
//! of the largest.
//!
//! The tangent is assembled on the block pattern `P` and solved by the implicit shell
//! solver's sparse factorisation (Cholesky of the symmetric part as the preconditioner of
//! GMRES, LU as the fallback). Each iteration solves `K Δq = r` and takes the largest
//! step `α Δq`, `α = 1, ½, ¼, …`, that lowers `|r|` or at which the slope of the energy
//! along the step, `s(α) = Δq · r(q + α Δq)`, is at most half of `|s(0)|` (Crisfield's
//! line search; the residual norm alone rejects the full step of a bent body, whose
//! linear predictor stretches the chord: on the block of tests/solid.rs it raises `|r|`
//! 25-fold and is still the right step, 4 iterations per increment against 17
//! with the norm alone); an increment has converged when
//! [`Solid::residual`]'s measure `|r| / |λ f_ext|` is below the tolerance, or when a full
//! Newton step was taken whose correction is below
//! [`SolidNewtonParams::displacement_tolerance`] of the free displacements: on a thin
//! body the residual has a round-off floor (the internal forces are differences of
//! stresses `(ω_max/ω_1)²` larger than the bending load's; measured 1.5e-6 of
//! `|λ f_ext|` on the 3-layer strip at 1/256 of its small load, where Newton then
//! iterated to its limit). The load goes
//! from the last converged factor to the target in equal increments; an increment that
//! fails is halved (and a later easy one doubled back up to the nominal increment).

use std::time::Instant;

use nalgebra::{SymmetricEigen, Vector3};

use super::newton::linear::{SparseSolver, gmres};
use crate::error::{Result, ShellError};
use crate::solid::Solid;

/// Krylov iterations of one linear solve (preconditioned by the exact factor, GMRES
/// takes one when the factor is accurate; more only reach the round-off floor).
const GMRES_ITERATIONS: usize = 20;

/// Parameters of [`SolidNewton::solve`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SolidNewtonParams {
    /// Relative residual `|r| / |λ f_ext|` at which an increment has converged \[-\]
    /// (default 1e-8).
    pub tolerance: f64,
    /// Newton iterations per increment before it counts as failed (default 30).
    pub max_iterations: usize,
    /// Equal load increments from the last converged factor to the target (default 1).
    pub increments: usize,
    /// Halvings of a failing increment before [`ShellError::NotConverged`] (default 8).
    pub max_cutbacks: usize,
    /// Halvings of the step in the line search before the iteration fails (default 10).
    pub line_search_halvings: usize,
    /// Relative size `|Δq| / |q|` of a full Newton correction below which an increment
    /// has converged whatever its residual \[-\] (default 1e-9): the residual's
    /// round-off floor can lie above [`Self::tolerance`] on thin bodies, where the
    /// correction still shows that the iterate no longer moves.
    pub displacement_tolerance: f64,
}

impl Default for SolidNewtonParams {
    fn default() -> Self {
        Self {
            tolerance: 1e-8,
            max_iterations: 30,
            increments: 1,
            max_cutbacks: 8,
            line_search_halvings: 10,
            displacement_tolerance: 1e-9,
        }
    }
}

impl SolidNewtonParams {
    fn validate(&self) -> Result<()> {
        let bad = |name, value: f64, reason| {
            Err(ShellError::InvalidParameter {
                name,
                value,
                reason,
            })
        };
        #[allow(clippy::neg_cmp_op_on_partial_ord)]
        if !(self.tolerance > 0.0 && self.tolerance.is_finite()) {
            return bad("tolerance", self.tolerance, "must be finite and > 0");
        }
        #[allow(clippy::neg_cmp_op_on_partial_ord)]
        if !(self.displacement_tolerance >= 0.0 && self.displacement_tolerance < 1.0) {
            return bad(
                "displacement_tolerance",
                self.displacement_tolerance,
                "must be in [0, 1)",
            );
        }
        if self.max_iterations == 0 || self.increments == 0 {
            return bad("max_iterations / increments", 0.0, "must be at least 1");
        }
        Ok(())
    }
}

/// What one [`SolidNewton::solve`] cost and reached.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct SolidNewtonReport {
    /// The load factor reached \[-\].
    pub load_factor: f64,
    /// Converged load increments \[-\].
    pub increments: usize,
    /// Halved increments (failed attempts) \[-\].
    pub cutbacks: usize,
    /// Newton iterations, failed attempts included \[-\].
    pub iterations: usize,
    /// Tangent evaluations, each followed by one factorisation \[-\].
    pub factorisations: usize,
    /// Of those, Cholesky factorisations of the symmetric part (the rest are LU) \[-\].
    pub cholesky: usize,
    /// GMRES iterations over all linear solves \[-\].
    pub gmres_iterations: usize,
    /// Linear solves whose GMRES stopped above its 1e-10 tolerance (the best iterate
    /// is used; ill-conditioned thin bodies) \[-\].
    pub inexact_solves: usize,
    /// Force evaluations ([`Solid::force_at`]), the line search's included.
    pub force_evaluations: u64,
    /// Seconds spent assembling tangents.
    pub tangent_s: f64,
    /// Seconds spent factorising and solving.
    pub linear_s: f64,
    /// Final relative residual \[-\].
    pub residual: f64,
    /// Relative size `|Δq| / |q|` of the last Newton correction \[-\].
    pub correction: f64,
    /// Relative residual after every iteration of the last increment, its start first.
    pub history: Vec<f64>,
    /// Wall time of the solve \[s\].
    pub wall_s: f64,
}

/// The set-up of a static Newton solve of one [`Solid`]: the free DOFs, the tangent's
/// block pattern, its constant hourglass part and the symbolic factorisation (see the
/// module documentation of `solve::solid_static`).
pub struct SolidNewton {
    /// First reduced DOF of each particle, `len = n + 1`.
    dof_start: Vec<usize>,
    /// Orthonormal basis of each particle's free translations (first `ndof_i` used).
    basis: Vec<[Vector3<f64>; 3]>,
    /// Tangent pattern `P(k)` in CSR form (sorted, `k` itself included).
    pattern_offsets: Vec<usize>,
    pattern: Vec<u32>,
    /// Reduced DOFs of the rows before each pattern entry within its block column.
    pattern_dof: Vec<u32>,
    /// The constant hourglass part of the tangent, in the entry order.
    hourglass: Vec<f64>,
    /// First value of block column `k` in the entry order.
    col_offset: Vec<usize>,
    /// Reduced DOFs of the rows of block column `k` (`Σ_{j ∈ P(k)} ndof_j`).
    row_dofs: Vec<usize>,
    entries: Vec<(usize, usize)>,
    solver: Option<SparseSolver>,
    /// Load factor of the last converged state.
    current: f64,
}

impl std::fmt::Debug for SolidNewton {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("SolidNewton")
            .field("dofs", &self.dofs())
            .field("entries", &self.entries.len())
            .finish()
    }
}

/// An orthonormal basis of the range of the projector `p` (`None`: all three axes).
fn free_basis(p: Option<nalgebra::Matrix3<f64>>) -> ([Vector3<f64>; 3], usize) {
    let Some(p) = p else {
        return ([Vector3::x(), Vector3::y(), Vector3::z()], 3);
    };
    let sym = 0.5 * (p + p.transpose());
    let eig = SymmetricEigen::new(sym);
    let mut b = [Vector3::zeros(); 3];
    let mut k = 0;
    for c in 0..3 {
        if eig.eigenvalues[c] > 0.5 {
            b[k] = eig.eigenvectors.column(c).into_owned().normalize();
            k += 1;
        }
    }
    (b, k)
}

impl SolidNewton {
    /// The set-up for `solid`: free DOFs from its constraints, the tangent pattern (the
    /// square of the symmetrised neighbour graph), the hourglass part of the tangent and
    /// the symbolic analysis of the sparse factorisation. The solid's current
    /// displacements are taken as the equilibrium at load factor 0.
    ///
    /// Errors: [`ShellError::SingularTangent`] when a rigid translation is held by no
    /// constraint (every particle free along a global axis), the factorisation's errors.
    pub fn new(solid: &Solid) -> Result<Self> {
        let n = solid.len();
        // free DOFs
        let mut dof_start = Vec::with_capacity(n + 1);
        let mut basis = Vec::with_capacity(n);
        let mut ndof = 0usize;
        for i in 0..n {
            dof_start.push(ndof);
            let (b, k) = free_basis(solid.free_projector(i));
            basis.push(b);
            ndof += k;
        }
        dof_start.push(ndof);
        // an unheld rigid translation: no particle constrains that axis
        for (axis, name) in [(0, "x"), (1, "y"), (2, "z")] {
            let e = Vector3::ith(axis, 1.0);
            let held = (0..n).any(|i| {
                solid
                    .free_projector(i)
                    .is_some_and(|p| (p * e - e).norm() > 1e-9)
            });
            if !held && n > 0 {
                let shown = n.min(5);
                return Err(ShellError::SingularTangent {
                    mode: format!("translation along {name}"),
                    particles: (0..shown).collect(),
                    more: if n > shown {
                        format!(" and {} more", n - shown)
                    } else {
                        String::new()
                    },
                });
            }
        }
        // symmetrised neighbour graph A (self excluded)
        let mut adj: Vec<Vec<u32>> = (0..n).map(|i| solid.neighbours(i).to_vec()).collect();
        for i in 0..n {
            for &j in solid.neighbours(i) {
                if solid
                    .neighbours(j as usize)
                    .binary_search(&(i as u32))
                    .is_err()
                {
                    adj[j as usize].push(i as u32);
                }
            }
        }
        for a in &mut adj {
            a.sort_unstable();
            a.dedup();
        }
        // P(k) = ∪_{i ∈ A(k) ∪ {k}} A(i) ∪ {i}
        let mut pattern_offsets = Vec::with_capacity(n + 1);
        let mut pattern = Vec::new();
        let mut mark = vec![usize::MAX; n];
        pattern_offsets.push(0);
        for k in 0..n {
            let start = pattern.len();
            for i in std::iter::once(k as u32).chain(adj[k].iter().copied()) {
                for j in std::iter::once(i).chain(adj[i as usize].iter().copied()) {
                    if mark[j as usize] != k {
                        mark[j as usize] = k;
                        pattern.push(j);
                    }
                }
            }
            pattern[start..].sort_unstable();
            pattern_offsets.push(pattern.len());
        }
        let ndof_of = |i: usize| dof_start[i + 1] - dof_start[i];
        // entries: block column k, its DOF a, rows j ∈ P(k), their DOF b
        let mut col_offset = Vec::with_capacity(n);
        let mut row_dofs = Vec::with_capacity(n);
        let mut entries = Vec::new();
        for k in 0..n {
            col_offset.push(entries.len());
            let row = &pattern[pattern_offsets[k]..pattern_offsets[k + 1]];
            row_dofs.push(row.iter().map(|&j| ndof_of(j as usize)).sum());
            for a in 0..ndof_of(k) {
                for &j in row {
                    for b in 0..ndof_of(j as usize) {
                        entries.push((dof_start[j as usize] + b, dof_start[k] + a));
                    }
                }
            }
        }
        let solver = if ndof > 0 {
            Some(SparseSolver::new(ndof, &entries)?)
        } else {
            None
        };
        let mut pattern_dof = Vec::with_capacity(pattern.len());
        for k in 0..n {
            let mut acc = 0u32;
            for &j in &pattern[pattern_offsets[k]..pattern_offsets[k + 1]] {
                pattern_dof.push(acc);
                acc += ndof_of(j as usize) as u32;
            }
        }
        let mut newton = Self {
            dof_start,
            basis,
            pattern_offsets,
            pattern,
            pattern_dof,
            hourglass: Vec::new(),
            col_offset,
            row_dofs,
            entries,
            solver,
            current: 0.0,
        };
        let mut hourglass = vec![0.0; newton.entries.len()];
        solid.hourglass_stiffness(|s, t, k| newton.add_block(&mut hourglass, s, t, k));
        newton.hourglass = hourglass;
        Ok(newton)
    }

    /// Number of free DOFs \[-\].
    pub fn dofs(&self) -> usize {
        self.dof_start.last().copied().unwrap_or(0)
    }
    /// Stored values of the tangent (block pattern, before duplicates are summed) \[-\].
    pub fn tangent_entries(&self) -> usize {
        self.entries.len()
    }
    /// Nonzeros of the assembled tangent \[-\].
    pub fn tangent_nonzeros(&self) -> usize {
        self.solver.as_ref().map_or(0, |s| s.nnz)
    }
    /// Bytes held by the pattern, the entry list, the hourglass values (the factor's own
    /// storage is not counted).
    pub fn memory_bytes(&self) -> usize {
        self.pattern.len() * 8
            + self.entries.len() * 24
            + (self.dof_start.len() + self.pattern_offsets.len() + 2 * self.col_offset.len()) * 8
            + self.basis.len() * 72
    }

    fn ndof(&self, i: usize) -> usize {
        self.dof_start[i + 1] - self.dof_start[i]
    }

    fn row(&self, k: usize) -> &[u32] {
        &self.pattern[self.pattern_offsets[k]..self.pattern_offsets[k + 1]]
    }

    /// The reduced residual `r_{i,a} = b_{i,a} · f_i`.
    fn reduce(&self, f: &[Vector3<f64>]) -> Vec<f64> {
        let mut r = vec![0.0; self.dofs()];
        for (i, fi) in f.iter().enumerate() {
            for a in 0..self.ndof(i) {
                r[self.dof_start[i] + a] = self.basis[i][a].dot(fi);
            }
        }
        r
    }

    /// `u + α Σ q_{i,a} b_{i,a}`.
    fn expand_add(&self, u: &[Vector3<f64>], q: &[f64], alpha: f64) -> Vec<Vector3<f64>> {
        let mut out = u.to_vec();
        for (i, o) in out.iter_mut().enumerate() {
            for a in 0..self.ndof(i) {
                *o += self.basis[i][a] * (alpha * q[self.dof_start[i] + a]);
            }
        }
        out
    }

    /// Add the block `K_st` (row particle `s`, column particle `t`, global axes) to the
    /// reduced tangent `values` (entry order): `K[(s,b), (t,a)] += b_{s,b} · K_st b_{t,a}`.
    fn add_block(&self, values: &mut [f64], s: usize, t: usize, k: &nalgebra::Matrix3<f64>) {
        let (ns, nt) = (self.ndof(s), self.ndof(t));
        if ns == 0 || nt == 0 {
            return;
        }
        let start = self.pattern_offsets[t];
        let p = self
            .row(t)
            .binary_search(&(s as u32))
            .expect("every stencil pair is in the pattern");
        let off = self.pattern_dof[start + p] as usize;
        for a in 0..nt {
            let kb = k * self.basis[t][a];
            let base = self.col_offset[t] + a * self.row_dofs[t] + off;
            for b in 0..ns {
                values[base + b] += self.basis[s][b].dot(&kb);
            }
        }
    }

    /// The analytic tangent values (entry order) at `u`: the constant hourglass part
    /// (assembled once, [`Solid::hourglass_stiffness`]) plus the material part
    /// ([`Solid::material_stiffness`]), projected onto the free DOFs.
    fn analytic_tangent(&self, solid: &Solid, u: &[Vector3<f64>]) -> Result<Vec<f64>> {
        let mut values = self.hourglass.clone();
        solid.material_stiffness(u, |s, t, k| self.add_block(&mut values, s, t, k))?;
        Ok(values)
    }

    /// Static equilibrium of `solid` at load factor `factor` \[-\] (every load's time
    /// function replaced by it), from the last converged state (the solid's displacements
    /// at [`Self::new`], taken as the equilibrium at factor 0) in
    /// [`SolidNewtonParams::increments`] equal increments; the solid is left at the
    /// answer ([`Solid::set_displacements`]).
    ///
    /// Errors: [`ShellError::SingularTangent`] when the first tangent cannot be factorised
    /// or solved (a mode the constraints do not hold), [`ShellError::NotConverged`] when
    /// an increment still fails after [`SolidNewtonParams::max_cutbacks`] halvings,
    /// invalid parameters ([`ShellError::InvalidParameter`]), the force's errors.
    pub fn solve(
        &mut self,
        solid: &mut Solid,
        factor: f64,
        params: &SolidNewtonParams,
    ) -> Result<SolidNewtonReport> {
        params.validate()?;
        if !factor.is_finite() {
            return Err(ShellError::InvalidParameter {
                name: "load factor",
                value: factor,
                reason: "must be finite",
            });
        }
        let start = Instant::now();
        let mut report = SolidNewtonReport {
            load_factor: self.current,
            ..SolidNewtonReport::default()
        };
        let mut u = solid.displacements().to_vec();
        let nominal = (factor - self.current) / params.increments as f64;
        let mut step = nominal;
        let mut lam0 = self.current;
        let mut cuts = 0usize;
        loop {
            let lam =
                if step == 0.0 || (lam0 + step - factor) * step.signum() >= -1e-12 * step.abs() {
                    factor
                } else {
                    lam0 + step
                };
            let mut trial = u.clone();
            match self.iterate(solid, &mut trial, lam, params, &mut report) {
                Ok(true) => {
                    u = trial;
                    report.increments += 1;
                    report.load_factor = lam;
                    lam0 = lam;
                    if lam == factor {
                        break;
                    }
                    cuts = 0;
                    if report.history.len() <= 6 {
                        step = (2.0 * step).clamp(-nominal.abs(), nominal.abs());
                    }
                }
                Ok(false) => {
                    cuts += 1;
                    report.cutbacks += 1;
                    if cuts > params.max_cutbacks {
                        solid.set_displacements(&u)?;
                        self.current = lam0;
                        return Err(ShellError::NotConverged {
                            load_factor: lam,
                            steps: report.iterations as u64,
                            residual: report.history.last().copied().unwrap_or(f64::NAN),
                            tolerance: params.tolerance,
                        });
                    }
                    step *= 0.5;
                }
                Err(e) => return Err(e),
            }
        }
        solid.set_displacements(&u)?;
        self.current = factor;
        report.wall_s = start.elapsed().as_secs_f64();
        Ok(report)
    }

    /// Newton iterations at `lam` from `u` (updated in place); `Ok(false)` when the
    /// increment fails (no convergence, no descent, an unsolvable tangent after the
    /// first).
    fn iterate(
        &mut self,
        solid: &Solid,
        u: &mut Vec<Vector3<f64>>,
        lam: f64,
        params: &SolidNewtonParams,
        report: &mut SolidNewtonReport,
    ) -> Result<bool> {
        let n = u.len();
        let ext: f64 = solid
            .external_forces(lam)
            .iter()
            .map(|f| f.norm_squared())
            .sum::<f64>()
            .sqrt();
        let scale = if ext > 0.0 { ext } else { 1.0 };
        let norm = |f: &[Vector3<f64>]| f.iter().map(|x| x.norm_squared()).sum::<f64>().sqrt();
        let mut f = vec![Vector3::zeros(); n];
        solid.force_at(u, lam, &mut f)?;
        report.force_evaluations += 1;
        let mut res = norm(&f);
        report.history = vec![res / scale];
        report.residual = res / scale;
        if self.dofs() == 0 {
            return Ok(true);
        }
        for _ in 0..params.max_iterations {
            if res / scale < params.tolerance {
                return Ok(true);
            }
            report.iterations += 1;
            let t0 = Instant::now();
            let values = self.analytic_tangent(solid, u)?;
            report.tangent_s += t0.elapsed().as_secs_f64();
            let t1 = Instant::now();
            let first = report.factorisations == 0;
            let mut dq = self.reduce(&f);
            let solver = self.solver.as_mut().expect("dofs > 0");
            let k = solver.matrix(&values)?;
            report.factorisations += 1;
            // GMRES to 1e-10 or, when that is below what the factor can reach in double
            // precision (a relative residual of about 1e-16 × cond(K): 4e-7 on the
            // 3-layer strip), its best iterate after 20 iterations; the line search
            // judges the step. The tangent is symmetric by construction, so when its
            // Cholesky factor exists an LU of it is no better; LU only when Cholesky
            // fails (an indefinite tangent past a limit point)
            let solved = match solver.factor(&k) {
                Ok(m) => {
                    if m.is_cholesky() {
                        report.cholesky += 1;
                    }
                    match gmres(&m, &k, &mut dq, GMRES_ITERATIONS) {
                        Some(it) => report.gmres_iterations += it,
                        None => {
                            report.gmres_iterations += GMRES_ITERATIONS;
                            report.inexact_solves += 1;
                        }
                    }
                    true
                }
                Err(_) => false,
            };
            report.linear_s += t1.elapsed().as_secs_f64();
            let solved = solved && dq.iter().all(|x| x.is_finite());
            if !solved {
                if first {
                    return Err(ShellError::SingularTangent {
                        mode: "a mode the constraints do not hold (the tangent cannot be \
                               factorised)"
                            .into(),
                        particles: Vec::new(),
                        more: String::new(),
                    });
                }
                return Ok(false);
            }
            // backtracking: the first α = 1, ½, ¼, … at which |r| fell, or the slope of
            // the energy along the step, s(α) = Δq · r(q + α Δq), fell to half of s(0)
            // in magnitude (a full Newton step that moves a bent body onto its arc
            // raises |r| through the membrane forces of its chord first). When halving
            // jumps from an overshoot (s < 0: past the energy's minimum along the step)
            // to an α still short of the criterion, the zero of s between the two is
            // found by regula falsi (Illinois): the membrane stiffness of a thin body
            // makes s fall so steeply past the minimum that the window |s| ≤ |s(0)|/2
            // is narrower than a halving (Sze 3.1 on the 3-layer solid).
            let s0: f64 = dq.iter().zip(self.reduce(&f)).map(|(a, b)| a * b).sum();
            let mut alpha = 1.0;
            let mut accepted = false;
            let mut ft = vec![Vector3::zeros(); n];
            // try α: Some((|r|, s/s0)) or None for a failed force evaluation
            let trial =
                |u: &[Vector3<f64>], alpha: f64, ft: &mut Vec<Vector3<f64>>, evals: &mut u64| {
                    let ut = self.expand_add(u, &dq, alpha);
                    *evals += 1;
                    solid.force_at(&ut, lam, ft).ok().map(|_| {
                        let st: f64 = dq.iter().zip(self.reduce(ft)).map(|(a, b)| a * b).sum();
                        (norm(ft), st / s0, ut)
                    })
                };
            let mut over: Option<(f64, f64)> = None;
            let mut bracket: Option<((f64, f64), (f64, f64))> = None;
            for _ in 0..=params.line_search_halvings {
                if let Some((rt, t, ut)) = trial(u, alpha, &mut ft, &mut report.force_evaluations) {
                    if rt < res || t.abs() <= 0.5 {
                        *u = ut;
                        std::mem::swap(&mut f, &mut ft);
                        res = rt;
                        accepted = true;
                        break;
                    }
                    if t < 0.0 {
                        over = Some((alpha, t));
                    } else if let Some(o) = over {
                        bracket = Some(((alpha, t), o));
                        break;
                    }
                }
                alpha *= 0.5;
            }
            if let (false, Some(((mut a_lo, mut t_lo), (mut a_hi, mut t_hi)))) = (accepted, bracket)
            {
                let mut side = 0i32;
                for _ in 0..=params.line_search_halvings {
                    alpha = a_lo + (a_hi - a_lo) * t_lo / (t_lo - t_hi);
                    let Some((rt, t, ut)) = trial(u, alpha, &mut ft, &mut report.force_evaluations)
                    else {
                        break;
                    };
                    if rt < res || t.abs() <= 0.5 {
                        *u = ut;
                        std::mem::swap(&mut f, &mut ft);
                        res = rt;
                        accepted = true;
                        break;
                    }
                    if t > 0.0 {
                        (a_lo, t_lo) = (alpha, t);
                        if side == 1 {
                            t_hi *= 0.5;
                        }
                        side = 1;
                    } else {
                        (a_hi, t_hi) = (alpha, t);
                        if side == -1 {
                            t_lo *= 0.5;
                        }
                        side = -1;
                    }
                }
            }
            report.history.push(res / scale);
            report.residual = res / scale;
            if accepted {
                let dq_norm = dq.iter().map(|x| x * x).sum::<f64>().sqrt();
                let q_norm = self.reduce(u).iter().map(|x| x * x).sum::<f64>().sqrt();
                report.correction = alpha * dq_norm / q_norm.max(f64::MIN_POSITIVE);
                if alpha == 1.0 && dq_norm <= params.displacement_tolerance * q_norm {
                    return Ok(true);
                }
            }
            if !accepted {
                if first && report.cholesky == 0 {
                    // the first solve, by LU (the symmetric tangent is not positive
                    // definite), gives no descent: a (nearly) singular tangent
                    return Err(ShellError::SingularTangent {
                        mode: "a mode the constraints do not hold (the first tangent \
                               solve gives no descent)"
                            .into(),
                        particles: Vec::new(),
                        more: String::new(),
                    });
                }
                return Ok(false);
            }
        }
        Ok(res / scale < params.tolerance)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::{Constraint, Load, TimeFunction};
    use crate::shell::SaintVenantKirchhoff;
    use crate::solid::{SolidBuilder, solid_plate_with_counts};

    fn block() -> Solid {
        let cloud = solid_plate_with_counts(1.0, 0.2, 0.2, 10, 2, 3).unwrap();
        let tip = cloud.sets["edge_x1"].clone();
        SolidBuilder::new()
            .particles(cloud)
            .material(SaintVenantKirchhoff::new(1.0e6, 0.3, 1000.0).unwrap())
            .constraint(Constraint::clamped("edge_x0"))
            .load(Load::LineForce {
                set: tip,
                force_per_length: Vector3::new(0.0, 0.0, -20.0),
                time_function: TimeFunction::Constant,
            })
            .build()
            .unwrap()
    }

    /// The analytic tangent times a direction equals the central difference of the
    /// force along that direction, at a deformed state (geometric stiffness included),
    /// with a clamp (the projection onto free DOFs) and hourglass control; each of the
    /// material and the hourglass parts matters far beyond the tolerance, so a wrong sign
    /// or a missing term fails.
    #[test]
    fn analytic_tangent_matches_a_directional_difference() {
        let solid = block();
        let newton = SolidNewton::new(&solid).unwrap();
        let n = solid.len();
        // a deformed state: a bending-like field plus a twist
        let u: Vec<Vector3<f64>> = (0..n)
            .map(|i| {
                let x = solid.cloud().positions[i];
                let v = Vector3::new(-0.05 * x.x * x.z, 0.02 * x.x * x.z, 0.04 * x.x * x.x);
                solid.free_projector(i).map_or(v, |p| p * v)
            })
            .collect();
        let values = newton.analytic_tangent(&solid, &u).unwrap();
        // a direction with every short wave in it
        let q: Vec<f64> = (0..newton.dofs())
            .map(|c| ((c as f64) * 0.618_034).fract() - 0.5)
            .collect();
        let times = |values: &[f64]| {
            let mut kq = vec![0.0; newton.dofs()];
            super::super::newton::linear::matvec(&newton.entries, values, &q, &mut kq);
            kq
        };
        let kq = times(&values);
        let h = 1e-6;
        let (mut fp, mut fm) = (vec![Vector3::zeros(); n], vec![Vector3::zeros(); n]);
        solid
            .force_at(&newton.expand_add(&u, &q, h), 0.7, &mut fp)
            .unwrap();
        solid
            .force_at(&newton.expand_add(&u, &q, -h), 0.7, &mut fm)
            .unwrap();
        let diff: Vec<Vector3<f64>> = fp
            .iter()
            .zip(&fm)
            .map(|(a, b)| -(a - b) / (2.0 * h))
            .collect();
        let d = newton.reduce(&diff);
        let err = kq
            .iter()
            .zip(&d)
            .map(|(a, b)| (a - b).powi(2))
            .sum::<f64>()
            .sqrt();
        let scale = d.iter().map(|a| a * a).sum::<f64>().sqrt();
        assert!(scale > 0.0);
        assert!(err < 1e-6 * scale, "|Kq - dF| = {err:e}, |dF| = {scale:e}");
        // each part on its own is far from the difference: both terms are tested
        let hg = times(&newton.hourglass);
        let hg_norm = hg.iter().map(|a| a * a).sum::<f64>().sqrt();
        assert!(hg_norm > 1e3 * err, "|K_hg q| = {hg_norm:e}, error {err:e}");
        // symmetric by construction
        let mut qk = vec![0.0; newton.dofs()];
        let transposed: Vec<(usize, usize)> = newton.entries.iter().map(|&(r, c)| (c, r)).collect();
        super::super::newton::linear::matvec(&transposed, &values, &q, &mut qk);
        let asym = kq
            .iter()
            .zip(&qk)
            .map(|(a, b)| (a - b).abs())
            .fold(0.0, f64::max);
        assert!(asym < 1e-12 * scale, "|Kq - Kᵀq| = {asym:e}");
    }

    /// A loaded body without constraints is refused with the translation it leaves free.
    #[test]
    fn unconstrained_body_is_singular() {
        let cloud = solid_plate_with_counts(1.0, 0.2, 0.2, 10, 2, 3).unwrap();
        let solid = SolidBuilder::new()
            .particles(cloud)
            .material(SaintVenantKirchhoff::new(1.0e6, 0.3, 1000.0).unwrap())
            .load(Load::Gravity {
                acceleration: Vector3::new(0.0, 0.0, -9.81),
                time_function: TimeFunction::Constant,
            })
            .build()
            .unwrap();
        match SolidNewton::new(&solid) {
            Err(ShellError::SingularTangent { mode, .. }) => assert!(mode.contains("along x")),
            other => panic!("{other:?}"),
        }
    }

    /// An increment that cannot converge in the iterations allowed is halved until the
    /// cut-backs run out: a typed error, and the solid stays at the last converged state.
    #[test]
    fn non_convergence_is_an_error() {
        let mut solid = block();
        let mut newton = SolidNewton::new(&solid).unwrap();
        let params = SolidNewtonParams {
            max_iterations: 1,
            max_cutbacks: 1,
            tolerance: 1e-14,
            ..SolidNewtonParams::default()
        };
        match newton.solve(&mut solid, 1.0, &params) {
            Err(ShellError::NotConverged { .. }) => {}
            other => panic!("{other:?}"),
        }
        assert!(solid.displacements().iter().all(|u| u.norm() == 0.0));
    }
}
