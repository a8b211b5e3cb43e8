//! The implicit static solver: workspace, tangent and Newton–Raphson iterations at one
//! load factor, shared by load stepping and arc-length continuation.

use std::time::Instant;

use nalgebra::{UnitQuaternion, Vector3};

use super::dofs::DofMap;
use super::linear::{Factor, SparseSolver, Tangent, gmres, gmres_with};
use super::tangent::{Assembly, BlockPattern, Model, assemble_internal};
use crate::error::{Result, ShellError};
use crate::model::TangentSink;
use crate::model::moment::axial_torque_jacobian;
use crate::solve::Simulation;

/// Work counters of an implicit solve, or of one of its load levels or path steps (for
/// dynamic relaxation only `residual_evaluations`, one per explicit step, is counted).
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct ImplicitCost {
    /// Newton iterations (tangent solves).
    pub iterations: u64,
    /// Residual (force) evaluations, line search included.
    pub residual_evaluations: u64,
    /// Tangent assemblies.
    pub tangent_evaluations: u64,
    /// Sparse factorisations (a factor is reused while it preconditions well).
    pub factorisations: u64,
    /// GMRES iterations (one per factor application).
    pub krylov_iterations: u64,
    /// Time spent assembling tangents \[s\].
    pub assembly_s: f64,
    /// Time spent factorising \[s\].
    pub factor_s: f64,
}

impl std::ops::AddAssign for ImplicitCost {
    /// Counter by counter.
    fn add_assign(&mut self, o: ImplicitCost) {
        self.iterations += o.iterations;
        self.residual_evaluations += o.residual_evaluations;
        self.tangent_evaluations += o.tangent_evaluations;
        self.factorisations += o.factorisations;
        self.krylov_iterations += o.krylov_iterations;
        self.assembly_s += o.assembly_s;
        self.factor_s += o.factor_s;
    }
}

impl ImplicitCost {
    /// `self - earlier`, counter by counter.
    pub fn since(&self, earlier: &ImplicitCost) -> ImplicitCost {
        ImplicitCost {
            iterations: self.iterations - earlier.iterations,
            residual_evaluations: self.residual_evaluations - earlier.residual_evaluations,
            tangent_evaluations: self.tangent_evaluations - earlier.tangent_evaluations,
            factorisations: self.factorisations - earlier.factorisations,
            krylov_iterations: self.krylov_iterations - earlier.krylov_iterations,
            assembly_s: self.assembly_s - earlier.assembly_s,
            factor_s: self.factor_s - earlier.factor_s,
        }
    }
}

/// A saved configuration (positions, orientations, directors).
#[derive(Debug, Clone)]
pub(crate) struct Config {
    x: Vec<Vector3<f64>>,
    rotation: Vec<UnitQuaternion<f64>>,
    d: Vec<Vector3<f64>>,
}

impl Config {
    pub(crate) fn of(sim: &Simulation) -> Self {
        Self {
            x: sim.state.x.clone(),
            rotation: sim.state.rotation.clone(),
            d: sim.state.d.clone(),
        }
    }
    pub(crate) fn restore(&self, sim: &mut Simulation) {
        sim.state.x.clone_from(&self.x);
        sim.state.rotation.clone_from(&self.rotation);
        sim.state.d.clone_from(&self.d);
        sim.work.ready = false;
    }
}

/// The implicit solver's workspace for one model: the free DOFs `q` (translations along
/// the unconstrained directions, rotation vectors about axes perpendicular to the
/// director and to any fixed rotation axis; linked translations as one DOF), the block
/// pattern of the tangent and its symbolic factorisation, built once by [`Self::new`].
/// [`crate::solve::solve`] and [`crate::solve::follow`] build one themselves; it is
/// public so that a custom [`crate::model::Effect::tangent`] can be checked against
/// central differences of the residual ([`Self::residual`] at the base state, then
/// [`Self::residual_at_fixed_axes`] after [`Self::apply`], against
/// [`Self::tangent_times`]).
pub struct Implicit {
    dofs: DofMap,
    pattern: BlockPattern,
    entries: Vec<(usize, usize)>,
    solver: SparseSolver,
    /// Counters so far.
    pub cost: ImplicitCost,
    /// Wall time of the symbolic analysis \[s\].
    pub symbolic_s: f64,
    /// DOFs pinned to remove force-free rigid modes (see `factor`).
    pub pinned: Vec<usize>,
    /// Value positions in the rows and columns of pinned DOFs: `(position, diagonal)`.
    pinned_entries: Vec<(usize, bool)>,
    /// Largest diagonal entry of the first tangent (the scale of pinned diagonals).
    diag_scale: f64,
    /// The factor kept from an earlier iteration.
    cache: Option<Factor>,
    /// Set once the symmetric part failed as a preconditioner: LU from then on.
    lu_only: bool,
    /// The last load increment Newton converged in (load stepping starts from it).
    pub(crate) last_increment: Option<f64>,
    /// How the tangent systems are solved.
    linear: LinearSolver,
    /// Diagonal shift `α` of the last incomplete factorisation (iterative solver).
    pub ic_shift: f64,
}

/// How each Newton step's linear system `K Δq = r` is solved.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum LinearSolver {
    /// Sparse direct factorisation: faer's supernodal Cholesky of the symmetric part
    /// (approximate minimum degree) as the preconditioner of GMRES, sparse LU when the
    /// symmetric part is not positive definite. Exact to round-off; time `∝ N^1.9` and
    /// memory ≈ 0.5 MB per particle on a plate (docs/quasistatic.md). The default.
    Direct,
    /// GMRES restarted every 60 iterations, preconditioned by an incomplete Cholesky
    /// factor without fill, IC(0), of the symmetric part on the tangent's own pattern
    /// (`linear::SparseSolver::incomplete`): memory linear in `N` (the tangent and one
    /// factor of half its size), no symbolic factorisation. Each Newton step is solved
    /// to `|r − K Δq| ≤ tolerance |r|`; a step that does not get there within
    /// `max_iterations` Krylov iterations is taken as it is (inexact Newton: the
    /// iterations' own residual check decides). The factor is kept from one Newton
    /// iteration to the next while it converges within the budget.
    Iterative {
        /// Relative residual of each linear solve \[-\] (e.g. 1e-8).
        tolerance: f64,
        /// Krylov iterations per linear solve at most (e.g. 2,000).
        max_iterations: usize,
    },
}

impl LinearSolver {
    /// The iterative solver with tolerance 1e-8 and at most 2,000 Krylov iterations.
    pub fn iterative() -> Self {
        Self::Iterative {
            tolerance: 1e-8,
            max_iterations: 2000,
        }
    }

    pub(crate) fn validate(&self) -> Result<()> {
        if let Self::Iterative {
            tolerance,
            max_iterations,
        } = *self
            && (!(tolerance > 0.0 && tolerance < 1.0) || max_iterations == 0)
        {
            return Err(ShellError::InvalidParameter {
                name: "newton.linear_solver",
                value: tolerance,
                reason: "the iterative tolerance must be in (0, 1) and max_iterations > 0",
            });
        }
        Ok(())
    }
}

impl Implicit {
    /// Check that the model has a tangent and analyse its pattern.
    ///
    /// Errors: [`ShellError::NoTangent`] for prescribed motions and an effect without
    /// [`crate::model::Effect::tangent`] (named). Symmetry planes by mirror particles
    /// ([`crate::solve::SimulationBuilder::symmetry_plane`]) are folded into the tangent:
    /// every block of a ghost goes to its source (the tangent's `Assembly`).
    pub fn new(sim: &mut Simulation) -> Result<Self> {
        let start = Instant::now();
        sim.stop_motion();
        sim.evaluate_forces();
        {
            let mut probe = NullSink;
            let s = &sim.state;
            let m = sim.mirrored(s);
            let ctx = sim.context_for(s, m.as_ref());
            for e in &sim.effects {
                if !e.tangent(&ctx, &mut probe) {
                    return Err(ShellError::NoTangent {
                        what: format!("the effect `{}`", e.name()),
                    });
                }
            }
        }
        let dofs = DofMap::new(&sim.constraints, &sim.state.d)?;
        let pattern = BlockPattern::new(&sim.geo, &dofs);
        let entries = pattern.entries(&dofs);
        let solver = SparseSolver::new(dofs.ndof, &entries)?;
        let mut me = Self {
            dofs,
            pattern,
            entries,
            solver,
            cost: ImplicitCost::default(),
            symbolic_s: 0.0,
            pinned: Vec::new(),
            pinned_entries: Vec::new(),
            diag_scale: 1.0,
            cache: None,
            lu_only: false,
            last_increment: None,
            linear: LinearSolver::Direct,
            ic_shift: 0.0,
        };
        me.symbolic_s = start.elapsed().as_secs_f64();
        Ok(me)
    }

    /// Whether a level whose relative residual `rel` has stopped falling (more than half
    /// the previous one, `prev`, yet below the level's first, `first`: a first iterate
    /// that overshoots is not stagnation) has reached the round-off floor and is
    /// accepted: below `floor_tolerance`, or with an out-of-balance `|r|` \[N\] within
    /// [`ROUNDOFF_FACTOR`] × the force that rounding the state to `f64` produces by
    /// itself (measured: `Simulation::roundoff_residual`, one force evaluation, only when
    /// the residual stagnates). The forces are current again on return.
    pub(crate) fn at_floor(
        &mut self,
        sim: &mut Simulation,
        rel: f64,
        [first, prev]: [f64; 2],
        floor_tolerance: f64,
    ) -> bool {
        if !rel.is_finite() || rel <= 0.5 * prev || rel >= first {
            return false;
        }
        if rel < floor_tolerance {
            return true;
        }
        let (r_abs, _) = sim.residual_norms();
        let floor = sim.roundoff_residual();
        sim.evaluate_forces();
        self.cost.residual_evaluations += 2;
        r_abs <= ROUNDOFF_FACTOR * floor
    }

    /// Solve the tangent systems from now on with `linear` (the default is
    /// [`LinearSolver::Direct`]); a kept factor is dropped.
    pub fn set_linear_solver(&mut self, linear: LinearSolver) {
        if self.linear != linear {
            self.cache = None;
        }
        self.linear = linear;
    }

    /// Number of free DOFs.
    pub fn ndof(&self) -> usize {
        self.dofs.ndof
    }
    /// Nonzeros of the tangent.
    pub fn nnz(&self) -> usize {
        self.solver.nnz
    }

    /// Evaluate the generalised forces at the current state, rebuild the rotation DOFs'
    /// axes perpendicular to the current directors, and reduce the forces onto the free
    /// DOFs: `r` receives `r_g = b_g · f` (translations) and `t_g · τ` (rotations); the
    /// relative residual ([`Simulation::residual`]) is returned. The tangent assembled
    /// next ([`Self::tangent_times`]) uses the same axes.
    pub fn residual(&mut self, sim: &mut Simulation, r: &mut [f64]) -> f64 {
        sim.evaluate_forces();
        self.cost.residual_evaluations += 1;
        self.dofs.update_rotations(&sim.state.d);
        self.dofs.reduce(&sim.work.force, &sim.work.torque, r);
        sim.residual()
    }

    /// [`Self::residual`] with the rotation axes kept as they are (for central differences
    /// of `r` along an increment, at fixed axes, against [`Self::tangent_times`]).
    pub fn residual_at_fixed_axes(&mut self, sim: &mut Simulation, r: &mut [f64]) -> f64 {
        sim.evaluate_forces();
        self.cost.residual_evaluations += 1;
        self.dofs.reduce(&sim.work.force, &sim.work.torque, r);
        sim.residual()
    }

    /// Assemble the tangent stiffness `K = -∂r/∂q` at the current state (forces must be
    /// current) and return its values. An effect block outside the pattern (an effect
    /// coupling particles further apart than two neighbour hops) extends the pattern and
    /// redoes the symbolic analysis once.
    pub(crate) fn assemble(&mut self, sim: &Simulation) -> Result<Vec<f64>> {
        let start = Instant::now();
        loop {
            let mut asm = Assembly::new(&self.pattern, &self.dofs, sim.geo.ghosts());
            let model = Model {
                geo: &sim.geo,
                mat: &sim.material,
                shear: &sim.shear,
                integ: &sim.integration,
                kin: sim.params.kinematics,
            };
            let s = &sim.state;
            // with symmetry planes the state extended by the mirror particles, whose
            // blocks the assembly folds onto their sources
            let m = sim.mirrored(s);
            let (x, d) = m.as_ref().map_or((&s.x, &s.d), |m| (&m.x, &m.d));
            assemble_internal(&model, x, d, &mut asm);
            for l in &sim.loads {
                if l.torque.is_empty() {
                    continue;
                }
                let f = match sim.load_factor {
                    Some(f) => f,
                    None => l.time_function.at(s.time),
                };
                for (k, &p) in l.particles.iter().enumerate() {
                    let i = p as usize;
                    let j = axial_torque_jacobian(&s.d[i], &(l.torque[k] * f));
                    asm.add(i, true, i, true, &j);
                }
            }
            let ctx = sim.context_for(s, m.as_ref());
            for e in &sim.effects {
                if !e.tangent(&ctx, &mut asm) {
                    return Err(ShellError::NoTangent {
                        what: format!("the effect `{}`", e.name()),
                    });
                }
            }
            if asm.missing.is_empty() {
                self.cost.assembly_s += start.elapsed().as_secs_f64();
                return Ok(asm.values);
            }
            let extra = std::mem::take(&mut asm.missing);
            self.extend_pattern(sim, &extra)?;
        }
    }

    /// Add the block pairs `extra` (and their transposes) to the pattern and redo the
    /// symbolic analysis.
    fn extend_pattern(&mut self, sim: &Simulation, extra: &[(usize, usize)]) -> Result<()> {
        let start = Instant::now();
        self.pattern = self.pattern.extended(&sim.geo, &self.dofs, extra);
        self.entries = self.pattern.entries(&self.dofs);
        self.solver = SparseSolver::new(self.dofs.ndof, &self.entries)?;
        self.cache = None;
        self.pin_entries();
        self.symbolic_s += start.elapsed().as_secs_f64();
        Ok(())
    }

    /// The value positions in the rows and columns of the pinned DOFs.
    fn pin_entries(&mut self) {
        self.pinned_entries = self
            .entries
            .iter()
            .enumerate()
            .filter(|(_, (r, c))| self.pinned.contains(r) || self.pinned.contains(c))
            .map(|(p, (r, c))| (p, r == c))
            .collect();
    }

    /// Whether each free DOF is a rotation (else a translation), in DOF order.
    pub fn rotation_dofs(&self) -> Vec<bool> {
        let mut out = vec![false; self.dofs.ndof];
        for m in 0..self.dofs.count.len() {
            for (g, _, rot) in self.dofs.local(m) {
                out[g] = rot;
            }
        }
        out
    }

    /// The free DOFs.
    pub(crate) fn dofs(&self) -> &DofMap {
        &self.dofs
    }

    /// The `(row, column)` of every value [`Self::assemble`] returns.
    pub(crate) fn entries(&self) -> &[(usize, usize)] {
        &self.entries
    }

    /// Factorise `K + diag(shift)` for tangent values `values` (from [`Self::assemble`])
    /// and one diagonal shift per DOF: Cholesky of its symmetric part, or `None` when
    /// that part is not positive definite. No DOF is pinned.
    pub(crate) fn shifted_cholesky(
        &mut self,
        values: &[f64],
        shift: &[f64],
    ) -> Result<Option<Factor>> {
        let mut v = values.to_vec();
        let mut done = vec![false; self.dofs.ndof];
        for (p, &(r, c)) in self.entries.iter().enumerate() {
            if r == c && !done[r] {
                done[r] = true;
                v[p] += shift[r];
            }
        }
        let t = self.solver.matrix(&v)?;
        self.cost.factorisations += 1;
        self.solver.cholesky(&t)
    }

    /// Assemble the tangent matrix at the current state. The first time, look
    /// for rigid modes of the particle graph's pieces that no constraint holds: one that
    /// the loads push on is a [`ShellError::SingularTangent`]; one they do not (e.g. the
    /// in-plane translation of a plate with free in-plane edges) is removed by pinning
    /// the DOF it moves most (the residual of a pinned DOF vanishes with the others,
    /// since the mode is force-free), so the answer is the relaxation's, whose rigid
    /// motion stays zero.
    pub(crate) fn factor(&mut self, sim: &mut Simulation) -> Result<Tangent> {
        let mut values = self.assemble(sim)?;
        if self.cost.tangent_evaluations == 0 {
            self.diag_scale = self
                .entries
                .iter()
                .zip(&values)
                .filter(|((r, c), _)| r == c)
                .map(|(_, v)| v.abs())
                .fold(0.0, f64::max)
                .max(f64::MIN_POSITIVE);
            self.check_rigid_modes(sim, &values)?;
            self.pin_entries();
        }
        let mut diag_seen: Vec<usize> = Vec::new();
        for &(p, diag) in &self.pinned_entries {
            values[p] = 0.0;
            if diag && !diag_seen.contains(&self.entries[p].0) {
                diag_seen.push(self.entries[p].0);
                values[p] = self.diag_scale;
            }
        }
        self.cost.tangent_evaluations += 1;
        self.solver.matrix(&values)
    }

    /// Solve `K x = b` in place with the assembled tangent `t` (pinned DOFs zero): GMRES
    /// preconditioned by the kept factor if it converges within 6 iterations, else by a
    /// fresh factorisation of `t` (Cholesky of its symmetric part, or LU).
    pub(crate) fn solve_with(&mut self, t: &Tangent, b: &mut [f64]) -> Result<()> {
        for &g in &self.pinned {
            b[g] = 0.0;
        }
        let start = Instant::now();
        let rhs = b.to_vec();
        if let LinearSolver::Iterative {
            tolerance,
            max_iterations,
        } = self.linear
        {
            if let Some(f) = &self.cache {
                if let Some(k) = gmres_with(f, t, b, max_iterations, 60, tolerance) {
                    self.cost.krylov_iterations += k as u64;
                    self.cost.factor_s += start.elapsed().as_secs_f64();
                    return Ok(());
                }
                self.cost.krylov_iterations += max_iterations as u64;
                b.copy_from_slice(&rhs);
            }
            let (f, shift) = self.solver.incomplete(t)?;
            self.ic_shift = shift;
            self.cost.factorisations += 1;
            let k = gmres_with(&f, t, b, max_iterations, 60, tolerance);
            self.cost.krylov_iterations += k.unwrap_or(max_iterations) as u64;
            // kept only while it converges: a failed one is rebuilt next time
            self.cache = k.map(|_| f);
            self.cost.factor_s += start.elapsed().as_secs_f64();
            return Ok(());
        }
        if let Some(f) = &self.cache {
            if let Some(k) = gmres(f, t, b, 6) {
                self.cost.krylov_iterations += k as u64;
                self.cost.factor_s += start.elapsed().as_secs_f64();
                return Ok(());
            }
            self.cost.krylov_iterations += 6;
            b.copy_from_slice(&rhs);
        }
        let mut f = if self.lu_only {
            self.solver.lu(t)?
        } else {
            self.solver.factor(t)?
        };
        self.cost.factorisations += 1;
        let mut done = gmres(&f, t, b, if f.is_cholesky() { 40 } else { 3 });
        if done.is_none() && f.is_cholesky() {
            self.lu_only = true;
            b.copy_from_slice(&rhs);
            f = self.solver.lu(t)?;
            self.cost.factorisations += 1;
            done = gmres(&f, t, b, 3);
        } else if done.is_none() {
            // an LU: its solution is as accurate as the conditioning allows
            done = Some(3);
        }
        self.cost.krylov_iterations += done.unwrap_or(3) as u64;
        self.cache = Some(f);
        self.cost.factor_s += start.elapsed().as_secs_f64();
        Ok(())
    }

    /// The six rigid motions of every connected piece of the particle graph: any that
    /// the free DOFs can represent exactly and the tangent maps to (nearly) zero is an
    /// unheld rigid mode, reported with its particles.
    fn check_rigid_modes(&mut self, sim: &mut Simulation, values: &[f64]) -> Result<()> {
        let n = sim.len();
        let nb = &sim.geo.neighbours;
        let mut comp = vec![usize::MAX; n];
        let mut pieces: Vec<Vec<usize>> = Vec::new();
        for s0 in 0..n {
            if comp[s0] != usize::MAX {
                continue;
            }
            let id = pieces.len();
            let mut stack = vec![s0];
            comp[s0] = id;
            let mut members = Vec::new();
            while let Some(i) = stack.pop() {
                members.push(i);
                for &j in &nb.index[nb.range(i)] {
                    // a mirror particle connects through its source
                    let j = j as usize;
                    let j = if j < n { j } else { sim.geo.ghosts().of(j).0 };
                    if comp[j] == usize::MAX {
                        comp[j] = id;
                        stack.push(j);
                    }
                }
            }
            members.sort_unstable();
            pieces.push(members);
        }
        let nd = self.dofs.ndof;
        let diag_max = self.diag_scale;
        let h = sim.geo.h;
        // the reduced load pattern f = r(λ + 1) - r(λ)
        let lambda = sim.load_factor.unwrap_or(0.0);
        let (mut r0, mut r1) = (vec![0.0; nd], vec![0.0; nd]);
        sim.set_load_factor(Some(lambda + 1.0));
        self.residual(sim, &mut r1);
        sim.set_load_factor(Some(lambda));
        self.residual(sim, &mut r0);
        let load: Vec<f64> = r1.iter().zip(&r0).map(|(a, b)| a - b).collect();
        let load_norm = load.iter().map(|v| v * v).sum::<f64>().sqrt();
        let x = sim.state.x.clone();
        let mut free_modes: Vec<Vec<f64>> = Vec::new();
        for piece in &pieces {
            let centre = piece.iter().map(|&i| x[i]).sum::<Vector3<f64>>() / piece.len() as f64;
            for (mode, axis) in (0..6).map(|k| (k, Vector3::ith(k % 3, 1.0))) {
                // full field: translation u, rotation vector θ
                let field = |i: usize| -> (Vector3<f64>, Vector3<f64>) {
                    if mode < 3 {
                        (axis, Vector3::zeros())
                    } else {
                        (axis.cross(&(x[i] - centre)) / h, axis / h)
                    }
                };
                let mut q = vec![0.0; nd];
                let mut hits = vec![0u32; nd];
                let mut misfit = 0.0f64;
                let mut norm = 0.0f64;
                for &i in piece {
                    let (u, th) = field(i);
                    let thp = th - sim.state.d[i] * sim.state.d[i].dot(&th);
                    let (mut ru, mut rt) = (u, thp);
                    for (g, v, rot) in self.dofs.local(i) {
                        let c = if rot { v.dot(&thp) } else { v.dot(&u) };
                        if rot {
                            rt -= v * c;
                        } else {
                            ru -= v * c;
                        }
                        if hits[g] == 0 {
                            q[g] = c;
                        } else if (q[g] - c).abs() > 1e-9 {
                            misfit += 1.0; // a linked DOF the mode moves unequally
                        }
                        hits[g] += 1;
                    }
                    misfit += ru.norm() + rt.norm() * h;
                    norm += u.norm() + thp.norm() * h;
                }
                if norm == 0.0 || misfit > 1e-9 * norm {
                    continue;
                }
                let mut y = vec![0.0; nd];
                super::linear::matvec(&self.entries, values, &q, &mut y);
                let qn = q.iter().map(|v| v * v).sum::<f64>().sqrt();
                let yn = y.iter().map(|v| v * v).sum::<f64>().sqrt();
                if yn <= 1e-8 * diag_max * qn {
                    let push: f64 = q.iter().zip(&load).map(|(a, b)| a * b).sum();
                    if push.abs() <= 1e-9 * qn * load_norm {
                        free_modes.push(q);
                        continue;
                    }
                    let name = if mode < 3 {
                        format!("translation along {}", ["x", "y", "z"][mode])
                    } else {
                        format!("rotation about {}", ["x", "y", "z"][mode - 3])
                    };
                    let shown: Vec<usize> = piece.iter().take(8).copied().collect();
                    let more = if piece.len() > shown.len() {
                        format!(" and {} more", piece.len() - shown.len())
                    } else {
                        String::new()
                    };
                    return Err(ShellError::SingularTangent {
                        mode: name,
                        particles: shown,
                        more,
                    });
                }
            }
        }
        // pins: Gaussian elimination with pivoting over the free modes, so that no
        // combination of them survives
        for j in 0..free_modes.len() {
            let (head, tail) = free_modes.split_at_mut(j + 1);
            let v = &head[j];
            let g = (0..nd)
                .max_by(|&a, &b| v[a].abs().total_cmp(&v[b].abs()))
                .unwrap_or(0);
            if v[g].abs() <= 1e-9 {
                continue;
            }
            self.pinned.push(g);
            for w in tail.iter_mut() {
                let f = w[g] / v[g];
                w.iter_mut().zip(v).for_each(|(a, b)| *a -= f * b);
            }
        }
        Ok(())
    }

    /// Solve `K Δq = r` with a fresh tangent; errors if the solution is not finite.
    pub(crate) fn newton_step(
        &mut self,
        sim: &mut Simulation,
        r: &[f64],
    ) -> Result<(Vec<f64>, Tangent)> {
        let t = self.factor(sim)?;
        let mut dq = r.to_vec();
        self.solve_with(&t, &mut dq)?;
        self.cost.iterations += 1;
        if !dq.iter().all(|v| v.is_finite()) {
            return Err(self.zero_pivot(&dq));
        }
        Ok((dq, t))
    }

    /// A non-finite solution: name the particles whose DOFs went non-finite.
    fn zero_pivot(&self, dq: &[f64]) -> ShellError {
        let mut parts = Vec::new();
        for m in 0..self.dofs.count.len() {
            if self.dofs.local(m).any(|(g, _, _)| !dq[g].is_finite()) {
                parts.push(m);
            }
        }
        let n = parts.len();
        parts.truncate(8);
        ShellError::SingularTangent {
            mode: "a zero pivot (a mechanism)".into(),
            more: if n > 8 {
                format!(" and {} more", n - 8)
            } else {
                String::new()
            },
            particles: parts,
        }
    }

    /// `K v` with the tangent assembled at the current state (forces must be current):
    /// for tests and diagnostics.
    pub fn tangent_times(&mut self, sim: &Simulation, v: &[f64]) -> Result<Vec<f64>> {
        let values = self.assemble(sim)?;
        let mut y = vec![0.0; v.len()];
        super::linear::matvec(&self.entries, &values, v, &mut y);
        Ok(y)
    }

    /// Move the simulation by `α Δq`.
    pub fn apply(&self, sim: &mut Simulation, dq: &[f64], alpha: f64) {
        let n0 = &sim.geo.normal;
        let s = &mut sim.state;
        self.dofs
            .apply(dq, alpha, n0, &mut s.x, &mut s.rotation, &mut s.d);
        sim.work.ready = false;
    }
}

/// A Newton level whose residual stagnates is at its round-off floor when its
/// out-of-balance force is within this factor of the measured round-off residual
/// (`Simulation::roundoff_residual`: the force change from moving every coordinate by one
/// rounding unit, one realisation of the rounding). Measured on the hemisphere of
/// examples/dome.rs on its latitude–longitude grid at a linear load level: the
/// iterations stagnate at 0.48 × that realisation, a relative residual of 1.2–3.5e-5,
/// above `floor_tolerance`, where every further iteration only reshuffles rounding.
pub(crate) const ROUNDOFF_FACTOR: f64 = 2.0;

/// Parameters of the Newton–Raphson iterations.
#[derive(Debug, Clone, PartialEq)]
pub struct NewtonParams {
    /// Relative residual ([`Simulation::residual`]) at which a level has converged \[-\].
    /// Default 1e-8 (quadratic convergence makes the last digits nearly free).
    pub tolerance: f64,
    /// A level whose residual has stopped falling (less than halved by an iteration)
    /// below this relative residual has reached the round-off floor and is accepted
    /// \[-\]. Default 1e-5 (the relaxation solver's tolerance).
    pub floor_tolerance: f64,
    /// Iterations per load increment before it is cut (cut at once when the residual is
    /// still above its starting value after a third of them). Default 30.
    pub max_iterations: u64,
    /// Line search (Crisfield): backtrack the step `α Δq` until `Δq·r(α)` is below
    /// `0.8 Δq·r(0)` or the residual falls. Default `false`: on the Sze 3.1 strip full
    /// steps converged in 36 iterations over three levels, the line search in 425
    /// (the residual of a large-rotation step rises before it falls quadratically).
    pub line_search: bool,
    /// Largest rotation of a particle's director in one iteration \[rad\]: a Newton
    /// step that turns some particle further is scaled down to it (the linearised step
    /// is only good for moderate finite rotations). Default 0.5.
    pub max_rotation: f64,
    /// Halvings in a row of a load increment that does not converge before the level
    /// fails with [`ShellError::NotConverged`]. Default 10.
    pub max_cutbacks: u32,
    /// How each step's linear system is solved. Default [`LinearSolver::Direct`]
    /// (docs/quasistatic.md: the direct factorisation is faster up to ~20k particles on
    /// the measured plates; [`LinearSolver::Iterative`] keeps memory linear beyond).
    pub linear_solver: LinearSolver,
}

impl Default for NewtonParams {
    fn default() -> Self {
        Self::new()
    }
}

impl NewtonParams {
    /// The defaults listed on each field.
    pub fn new() -> Self {
        Self {
            tolerance: 1e-8,
            floor_tolerance: 1e-5,
            max_iterations: 30,
            line_search: false,
            max_rotation: 0.5,
            max_cutbacks: 10,
            linear_solver: LinearSolver::Direct,
        }
    }
    pub(crate) fn validate(&self) -> Result<()> {
        let bad = |name, value: f64| {
            Err(ShellError::InvalidParameter {
                name,
                value,
                reason: "must be finite and > 0",
            })
        };
        if !(self.tolerance > 0.0 && self.tolerance.is_finite()) {
            return bad("newton.tolerance", self.tolerance);
        }
        if !(self.floor_tolerance > 0.0 && self.floor_tolerance.is_finite()) {
            return bad("newton.floor_tolerance", self.floor_tolerance);
        }
        if !(self.max_rotation > 0.0 && self.max_rotation.is_finite()) {
            return bad("newton.max_rotation", self.max_rotation);
        }
        if self.max_iterations == 0 {
            return bad("newton.max_iterations", 0.0);
        }
        self.linear_solver.validate()
    }
}

/// Outcome of the iterations at one load factor.
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct Iterations {
    /// Relative residual before each iteration and at the end.
    pub history: Vec<f64>,
    /// Whether the level converged.
    pub converged: bool,
}

/// Newton–Raphson at the current load factor from the current state.
pub(crate) fn iterate(
    imp: &mut Implicit,
    sim: &mut Simulation,
    params: &NewtonParams,
) -> Result<Iterations> {
    let nd = imp.ndof();
    let mut r = vec![0.0; nd];
    let mut history = Vec::new();
    let mut rel = imp.residual(sim, &mut r);
    history.push(rel);
    for _ in 0..params.max_iterations {
        if !rel.is_finite() {
            break;
        }
        if rel < params.tolerance {
            return Ok(Iterations {
                history,
                converged: true,
            });
        }
        let n = history.len();
        if n >= 2
            && imp.at_floor(
                sim,
                rel,
                [history[0], history[n - 2]],
                params.floor_tolerance,
            )
        {
            return Ok(Iterations {
                history,
                converged: true,
            });
        }
        // an increment that is no closer than where it started after a third of the
        // iterations (or that blew up) is cut at once instead of using them all
        if rel > 1e6 * history[0] || (3 * n > params.max_iterations as usize && rel > history[0]) {
            break;
        }
        let (dq, _) = imp.newton_step(sim, &r)?;
        let s0: f64 = dq.iter().zip(&r).map(|(a, b)| a * b).sum();
        let saved = Config::of(sim);
        // finite rotations: no particle turns by more than `max_rotation` in one iteration
        let turn = imp.dofs.max_rotation(&dq);
        let mut alpha = if turn > params.max_rotation {
            params.max_rotation / turn
        } else {
            1.0
        };
        let mut r1 = vec![0.0; nd];
        let mut tries = 0;
        loop {
            imp.apply(sim, &dq, alpha);
            let rel1 = imp.residual(sim, &mut r1);
            tries += 1;
            let s1: f64 = dq.iter().zip(&r1).map(|(a, b)| a * b).sum();
            let ok = rel1.is_finite() && (rel1 < rel || s1.abs() <= 0.8 * s0.abs());
            if ok || !params.line_search || tries >= 6 {
                rel = rel1;
                std::mem::swap(&mut r, &mut r1);
                break;
            }
            // secant on s(α) = Δq·r(α + ...), from s(0) = s0 and s(α) = s1
            let next = if (s0 - s1).abs() > 0.0 && s1.is_finite() {
                alpha * s0 / (s0 - s1)
            } else {
                0.5 * alpha
            };
            let next = if next.is_finite() {
                next.clamp(0.1 * alpha, 0.5 * alpha)
            } else {
                0.5 * alpha
            };
            saved.restore(sim);
            alpha = next;
        }
        history.push(rel);
    }
    let converged = rel.is_finite() && rel < params.tolerance;
    Ok(Iterations { history, converged })
}

/// A sink that only asks whether a tangent exists.
struct NullSink;

impl TangentSink for NullSink {
    fn add(&mut self, _: usize, _: bool, _: usize, _: bool, _: &nalgebra::Matrix3<f64>) {}
}
