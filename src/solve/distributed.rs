//! The explicit step distributed over MPI ranks (feature `mpi`): a domain decomposition
//! along the particle order ([`Decomposition`]), each rank stepping the particles it owns
//! and exchanging its halo with the others through rsmpi (the `mpi` crate).
//!
//! Per step and rank (docs/performance.md, "Distributed runs"):
//!
//! 1. kick and drift of the owned particles;
//! 2. exchange of `x`, `d` of the halo (48 B per halo particle);
//! 3. the stress pass over the owned particles, then exchange of the packed conjugates
//!    and `F_m` (96 + 72 B);
//! 4. the force pass, the loads and constraints (each rank holds only the entries of its
//!    own particles) and the effects ([`crate::model::Effect::accumulate_owned`]; the
//!    hourglass control exchanges its `P`, 72 B) over the owned particles;
//! 5. global reductions (`all_reduce`) for the divergence check, the power of the loads
//!    and effects, the kinetic energy of the damping ledger, the drilling and
//!    critical-step checks and, every [`ENERGY_CHECK_INTERVAL`] steps, the energy balance.
//!
//! Every per-particle loop is a gather in a fixed neighbour order, so each owned slot gets
//! the same floating-point operations as in the serial [`Simulation::step`]: positions,
//! directors, velocities and forces are bit-identical to the serial run on any number of
//! ranks. The reduced sums (energies, powers, work) are summed per rank and then across
//! ranks, so they differ from the serial sums in the last bits; they never feed back into
//! the trajectory (they are diagnostics and the inputs of the checks). Maxima (stretch,
//! drilling fraction) are exact.
//!
//! Quasi-static solutions by dynamic relaxation ([`DistributedSimulation::solve`]) run
//! distributed too, through the same code as the serial [`crate::solve::solve`]: every
//! step is the distributed step above, and every sum the relaxation decides on (the
//! relative residual and its load norm, the round-off floor of the residual, the kinetic
//! and strain energies of the stop rule, the FIRE power `P = f·v` and the norms `|ṽ|`,
//! `|f̃|` of its mixing, the Rayleigh quotient of adaptive damping and of the measured
//! critical step) is an *ordered* sum: rank 0 sums its owned particles in order, hands the
//! partial sum to rank 1, which continues it over its own, and so on; the last rank
//! broadcasts the total. That is the serial sweep's sequence of additions, so the totals
//! are the serial ones to the last bit, every rank takes the serial decisions and the
//! converged state is bit-identical to the serial solve on any number of ranks. The price
//! is latency: `ranks - 1` messages in sequence and a broadcast per sum (FIRE: one sum of
//! three values per step), against `log₂(ranks)` for an `all_reduce`; a few scalars, no
//! bandwidth (docs/performance.md, "Distributed runs").
//!
//! Not distributed: the set-up (every rank builds the whole [`Simulation`], reference
//! geometry and full-length state arrays included: memory per rank is that of the serial
//! model), output (per rank: `output::write_distributed_vtu`, a `.vtu` piece per rank and
//! a `.pvtu` index; or gathered on rank 0 by [`DistributedSimulation::gather_state`]),
//! the implicit static solvers (Newton, arc length: they assemble and factorise the
//! tangent of the whole model on one process; [`DistributedSimulation::solve`] refuses
//! them with [`ShellError::NotDistributed`]) and models with symmetry planes, linked
//! translations or effects that do not implement
//! [`crate::model::Effect::accumulate_owned`] (refused with [`ShellError::NotDistributed`]).

use std::cell::Cell;
use std::ops::Range;

use mpi::collective::SystemOperation;
use mpi::topology::SimpleCommunicator;
use mpi::traits::*;
use nalgebra::Vector3;

use super::decomposition::Decomposition;
use super::energy::ENERGY_CHECK_INTERVAL;
use super::observer::{Event, Flow};
use super::quasistatic::{self, LoadPathPoint, QuasiStaticParams, Relaxable, StaticSolver};
use super::simulation::{CRITICAL_STEP_MARGIN, Simulation};
use crate::error::{Result, ShellError};
use crate::model::StepContext;
use crate::parallel::HaloExchange;
use crate::shell::{force_pass_range, stress_pass_range};

/// The halo exchange of one rank over an MPI communicator.
struct MpiHalo {
    comm: SimpleCommunicator,
    owned: Range<usize>,
    /// this rank's halo particles, ascending (= the receives concatenated)
    halo: Vec<u32>,
    /// per peer: what this rank receives (ascending peers, ascending particles)
    receives: Vec<(i32, Vec<u32>)>,
    /// per peer: what this rank sends
    sends: Vec<(i32, Vec<u32>)>,
    /// received values of the last exchange
    buffer: Vec<f64>,
    /// packed values to send
    send_buffer: Vec<f64>,
    /// bytes received since the start
    bytes: u64,
    /// exchanges made since the start
    exchanges: u64,
}

impl std::fmt::Debug for MpiHalo {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("MpiHalo")
            .field("owned", &self.owned)
            .field("halo", &self.halo.len())
            .field("peers", &self.receives.len())
            .field("bytes", &self.bytes)
            .field("exchanges", &self.exchanges)
            .finish_non_exhaustive()
    }
}

impl HaloExchange for MpiHalo {
    fn owned(&self) -> Range<usize> {
        self.owned.clone()
    }

    fn exchange(&mut self, stride: usize, pack: &dyn Fn(usize, &mut [f64])) -> (&[u32], &[f64]) {
        let sent: usize = self.sends.iter().map(|(_, l)| l.len()).sum();
        self.send_buffer.clear();
        self.send_buffer.resize(sent * stride, 0.0);
        for (&i, chunk) in self
            .sends
            .iter()
            .flat_map(|(_, l)| l.iter())
            .zip(self.send_buffer.chunks_exact_mut(stride))
        {
            pack(i as usize, chunk);
        }
        self.buffer.clear();
        self.buffer.resize(self.halo.len() * stride, 0.0);
        let comm = &self.comm;
        let (receives, sends) = (&self.receives, &self.sends);
        let (buffer, send_buffer) = (&mut self.buffer, &self.send_buffer);
        mpi::request::scope(|scope| {
            let mut guards = Vec::with_capacity(receives.len() + sends.len());
            let mut rest: &mut [f64] = buffer;
            for (q, list) in receives {
                let (part, tail) = rest.split_at_mut(list.len() * stride);
                rest = tail;
                guards.push(mpi::request::WaitGuard::from(
                    comm.process_at_rank(*q).immediate_receive_into(scope, part),
                ));
            }
            let mut rest: &[f64] = send_buffer;
            for (q, list) in sends {
                let (part, tail) = rest.split_at(list.len() * stride);
                rest = tail;
                guards.push(mpi::request::WaitGuard::from(
                    comm.process_at_rank(*q).immediate_send(scope, part),
                ));
            }
            // dropping the guards waits for every request
            drop(guards);
        });
        self.bytes += (self.buffer.len() * std::mem::size_of::<f64>()) as u64;
        self.exchanges += 1;
        (&self.halo, &self.buffer)
    }
}

/// A [`Simulation`] stepped on one rank of an MPI communicator: the rank owns a
/// contiguous range of the particle order and exchanges its halo with the other ranks
/// every step (module docs). Every rank builds the same `Simulation` (same cloud, same
/// builder calls; a Morton-ordered cloud keeps the halos small) and wraps it; all
/// methods that take `&mut self` are collective (every rank calls them in the same
/// order).
///
/// ```no_run
/// # fn main() -> shellsph::Result<()> {
/// use shellsph::prelude::*;
/// use shellsph::solve::DistributedSimulation;
/// let universe = mpi::initialize().expect("MPI initialised once");
/// let cloud = shellsph::model::rectangle(1.0, 1.0, 99, 99)?;
/// let cloud = cloud.renumbered(&shellsph::model::morton_order(&cloud.positions))?;
/// let sim = SimulationBuilder::new()
///     .particles(cloud)
///     .thickness(0.01)
///     .material(SaintVenantKirchhoff::new(2.1e11, 0.3, 7850.0)?)
///     .constraint(Constraint::clamped("boundary"))
///     .load(Load::DeadPressure {
///         pressure: -1.0e4,
///         particles: Particles::All,
///         time_function: TimeFunction::Constant,
///     })
///     .build()?;
/// let mut run = DistributedSimulation::new(sim, universe.world())?;
/// run.run_steps(100)?;
/// if let Some((u, d)) = run.gather_state() {
///     println!("centre displacement {:?}, director {:?}", u[0], d[0]);
/// }
/// # Ok(()) }
/// ```
#[derive(Debug)]
pub struct DistributedSimulation {
    sim: Simulation,
    decomposition: Decomposition,
    rank: usize,
    halo: MpiHalo,
    /// whether the whole model has prescribed motions (each rank holds only its own)
    prescribed: bool,
    /// bytes received by the ordered sums since the start
    reduced: Cell<u64>,
}

/// The tag of the partial sums handed from rank to rank ([`Relaxable::ordered_sum`]).
const SUM_TAG: i32 = 13;

impl DistributedSimulation {
    /// Distribute `sim` over the ranks of `comm`: cut its particle order into
    /// [`Decomposition::contiguous`] ranges, keep on this rank only the load and
    /// constraint entries of its own particles, and evaluate the forces (collective).
    ///
    /// # Errors
    ///
    /// [`ShellError::NotDistributed`] for a model with symmetry planes (mirror particles:
    /// given as such, or symmetry conditions under the default
    /// [`crate::solve::BoundarySymmetry::Mirror`]), linked
    /// translations or an effect without [`crate::model::Effect::accumulate_owned`];
    /// [`ShellError::InvalidParameter`] for more ranks than particles.
    pub fn new(mut sim: Simulation, comm: SimpleCommunicator) -> Result<Self> {
        let n = sim.len();
        let ranks = comm.size() as usize;
        let rank = comm.rank() as usize;
        if sim.geo.has_ghosts() {
            return Err(ShellError::NotDistributed {
                what: "symmetry planes (model the whole shell, or keep symmetry boundary \
                       conditions as conditions: SolverParams::boundary_symmetry = \
                       BoundarySymmetry::Condition)"
                    .into(),
            });
        }
        if !sim.constraints.linked.is_empty() {
            return Err(ShellError::NotDistributed {
                what: "linked translations (they couple particles of different ranks)".into(),
            });
        }
        let decomposition = Decomposition::contiguous(&sim.geo.neighbours, n, ranks)?;
        let owned = decomposition.owned(rank);
        let mine = |i: u32| owned.contains(&(i as usize));
        for l in &mut sim.loads {
            let keep: Vec<usize> = (0..l.particles.len())
                .filter(|&k| mine(l.particles[k]))
                .collect();
            l.force = keep.iter().map(|&k| l.force[k]).collect();
            if !l.torque.is_empty() {
                l.torque = keep.iter().map(|&k| l.torque[k]).collect();
            }
            l.particles = keep.iter().map(|&k| l.particles[k]).collect();
        }
        let prescribed = !sim.constraints.prescribed.is_empty();
        let c = &mut sim.constraints;
        let keep: Vec<usize> = (0..c.particle.len())
            .filter(|&k| mine(c.particle[k]))
            .collect();
        c.free_translation = keep.iter().map(|&k| c.free_translation[k]).collect();
        c.rotation_axes = keep.iter().map(|&k| c.rotation_axes[k]).collect();
        c.rotation_count = keep.iter().map(|&k| c.rotation_count[k]).collect();
        c.particle = keep.iter().map(|&k| c.particle[k]).collect();
        c.prescribed.retain(|p| mine(p.0));
        let to_peer = |v: Vec<(usize, Vec<u32>)>| {
            v.into_iter()
                .map(|(q, l)| (q as i32, l))
                .collect::<Vec<_>>()
        };
        let halo = MpiHalo {
            comm,
            owned: owned.clone(),
            halo: decomposition.halo(rank).to_vec(),
            receives: to_peer(decomposition.receives(rank)),
            sends: to_peer(decomposition.sends(rank)),
            buffer: Vec::new(),
            send_buffer: Vec::new(),
            bytes: 0,
            exchanges: 0,
        };
        sim.work.ready = false;
        let mut run = Self {
            sim,
            decomposition,
            rank,
            halo,
            prescribed,
            reduced: Cell::new(0),
        };
        run.ensure_forces()?;
        Ok(run)
    }

    /// This rank's number in the communicator.
    pub fn rank(&self) -> usize {
        self.rank
    }
    /// Number of ranks.
    pub fn ranks(&self) -> usize {
        self.decomposition.ranks()
    }
    /// The particles this rank owns.
    pub fn owned(&self) -> Range<usize> {
        self.halo.owned.clone()
    }
    /// The decomposition (every rank's range and halo).
    pub fn decomposition(&self) -> &Decomposition {
        &self.decomposition
    }
    /// This rank's simulation: its state is current for the owned particles only (and
    /// `x`, `d` for the halo); its loads and constraints hold only the owned particles'
    /// entries. For the whole state use [`Self::gather_state`].
    pub fn local(&self) -> &Simulation {
        &self.sim
    }
    /// Bytes received by this rank in halo exchanges since the start \[B\].
    pub fn bytes_received(&self) -> u64 {
        self.halo.bytes
    }
    /// Bytes received by this rank in the ordered sums of the quasi-static solve since the
    /// start \[B\] (a partial sum from the rank before and the total from the last rank:
    /// 8 B per value each).
    pub fn reduction_bytes(&self) -> u64 {
        self.reduced.get()
    }
    /// Halo exchanges made since the start (three per force evaluation with the hourglass
    /// control, two without).
    pub fn exchanges(&self) -> u64 {
        self.halo.exchanges
    }
    /// Simulated time \[s\].
    pub fn time(&self) -> f64 {
        self.sim.state.time
    }
    /// Steps taken.
    pub fn steps(&self) -> u64 {
        self.sim.state.step
    }
    /// Time step \[s\] (that of the serial model: set up identically on every rank).
    pub fn time_step(&self) -> f64 {
        self.sim.dt
    }

    fn sum(&self, local: f64) -> f64 {
        let mut global = 0.0;
        self.halo
            .comm
            .all_reduce_into(&local, &mut global, SystemOperation::sum());
        global
    }

    fn max(&self, local: f64) -> f64 {
        let mut global = 0.0;
        self.halo
            .comm
            .all_reduce_into(&local, &mut global, SystemOperation::max());
        global
    }

    /// The lowest global particle index any rank names (`u64::MAX` for none).
    fn min_index(&self, local: Option<usize>) -> Option<usize> {
        let l = local.map_or(u64::MAX, |i| i as u64);
        let mut g = u64::MAX;
        self.halo
            .comm
            .all_reduce_into(&l, &mut g, SystemOperation::min());
        (g != u64::MAX).then_some(g as usize)
    }

    /// Kinetic energy of the whole model \[J\] (collective).
    pub fn kinetic_energy(&self) -> f64 {
        let s = &self.sim.state;
        let local: f64 = self
            .owned()
            .map(|i| {
                0.5 * (s.v[i].dot(&self.sim.mass_times(i, s.v[i]))
                    + s.omega[i].norm_squared() / self.sim.inv_inertia[i])
            })
            .sum();
        self.sum(local)
    }

    /// Strain energy of the whole model at the last force evaluation \[J\] (collective).
    pub fn strain_energy(&self) -> f64 {
        let local: f64 = self.sim.work.stress[self.owned()]
            .iter()
            .map(|s| s.energy)
            .sum();
        self.sum(local)
    }

    /// External work since the start \[J\] (the same on every rank).
    pub fn external_work(&self) -> f64 {
        self.sim.external_work
    }

    /// The energy account of the whole model (collective; see
    /// [`Simulation::energy_balance`]).
    pub fn energy_balance(&mut self) -> Result<super::EnergyBalance> {
        self.ensure_forces()?;
        let owned = self.owned();
        let sim = &self.sim;
        let (mut f, mut t) = (sim.work.force.clone(), sim.work.torque.clone());
        sim.constraints.project_forces(&mut f, &mut t, &sim.state.d);
        let integration = self.sum(sim.integration_term(&f, &t, owned));
        let kinetic = self.kinetic_energy();
        let strain = self.strain_energy();
        Ok(self.sim.balance_with(kinetic, integration, strain))
    }

    /// Displacements `x - X` \[m\] and directors of every particle, gathered on rank 0
    /// (collective): `Some` there, `None` on the other ranks.
    #[allow(clippy::type_complexity)]
    pub fn gather_state(&self) -> Option<(Vec<Vector3<f64>>, Vec<Vector3<f64>>)> {
        let s = &self.sim.state;
        let x0 = &self.sim.geo.position;
        let owned = self.owned();
        let mut local = Vec::with_capacity(6 * owned.len());
        for i in owned {
            let u = s.x[i] - x0[i];
            local.extend_from_slice(&[u.x, u.y, u.z, s.d[i].x, s.d[i].y, s.d[i].z]);
        }
        let comm = &self.halo.comm;
        let root = comm.process_at_rank(0);
        if self.rank != 0 {
            root.send(&local[..]);
            return None;
        }
        let n = self.sim.len();
        let (mut u, mut d) = (Vec::with_capacity(n), Vec::with_capacity(n));
        for r in 0..self.ranks() {
            let part = if r == 0 {
                std::mem::take(&mut local)
            } else {
                comm.process_at_rank(r as i32).receive_vec::<f64>().0
            };
            for c in part.chunks_exact(6) {
                u.push(Vector3::new(c[0], c[1], c[2]));
                d.push(Vector3::new(c[3], c[4], c[5]));
            }
        }
        Some((u, d))
    }

    /// Relative residual of static equilibrium of the whole model
    /// ([`Simulation::residual`]; collective, the serial value to the last bit).
    ///
    /// # Errors
    ///
    /// As [`Self::step`]'s force evaluation ([`ShellError::NotDistributed`]).
    pub fn residual(&mut self) -> Result<f64> {
        quasistatic::residual_of(self)
    }

    /// Solve for static equilibrium at each load factor of `levels` in turn by dynamic
    /// relaxation: the serial [`crate::solve::solve`] with [`StaticSolver::Relaxation`]
    /// (every [`crate::solve::Relaxation`] scheme, FIRE the default, the predictor and the
    /// round-off floor included), each step the distributed [`Self::step`] and each sum
    /// the serial one to the last bit (module docs): the load path and the state are those
    /// of the serial solve on any number of ranks (collective). `observer` is called on
    /// every rank after each converged level with the same [`Event::Level`]; the solve
    /// stops after the level if any rank's observer returns `Break`; an observer error
    /// must be raised on every rank alike (a rank that stops alone leaves the others
    /// waiting).
    ///
    /// ```no_run
    /// # fn main() -> shellsph::Result<()> {
    /// use std::ops::ControlFlow;
    /// use shellsph::prelude::*;
    /// use shellsph::solve::DistributedSimulation;
    /// let universe = mpi::initialize().expect("MPI initialised once");
    /// let cloud = shellsph::model::rectangle(1.0, 1.0, 39, 39)?;
    /// let cloud = cloud.renumbered(&shellsph::model::morton_order(&cloud.positions))?;
    /// let sim = SimulationBuilder::new()
    ///     .particles(cloud)
    ///     .thickness(0.01)
    ///     .material(SaintVenantKirchhoff::new(1.0e6, 0.3, 1.0)?)
    ///     .constraint(Constraint::clamped("edge_x0"))
    ///     .load(Load::DeadPressure {
    ///         pressure: -1.0,
    ///         particles: Particles::All,
    ///         time_function: TimeFunction::Constant,
    ///     })
    ///     .build()?;
    /// let mut run = DistributedSimulation::new(sim, universe.world())?;
    /// let path = run.solve(&[0.005, 0.01], &QuasiStaticParams::new(), |_, _| {
    ///     Ok(ControlFlow::Continue(()))
    /// })?;
    /// if let Some((u, _)) = run.gather_state() {
    ///     println!("{} steps, u[0] = {:?}", path[1].steps, u[0]);
    /// }
    /// # Ok(()) }
    /// ```
    ///
    /// # Errors
    ///
    /// As [`crate::solve::solve`], on every rank alike; [`ShellError::NotDistributed`]
    /// for [`StaticSolver::Newton`] and [`StaticSolver::ArcLength`] (they assemble and
    /// factorise the tangent of the whole model on one process: solve serially, or relax).
    pub fn solve(
        &mut self,
        levels: &[f64],
        params: &QuasiStaticParams,
        mut observer: impl FnMut(&Self, &Event<'_>) -> Flow,
    ) -> Result<Vec<LoadPathPoint>> {
        quasistatic::check_inputs(levels, params)?;
        if params.solver != StaticSolver::Relaxation {
            return Err(ShellError::NotDistributed {
                what: format!(
                    "the `{}` static solver (it assembles and factorises the tangent of the whole \
                     model on one process; use StaticSolver::Relaxation, or solve serially)",
                    params.solver.name()
                ),
            });
        }
        quasistatic::relax(self, levels, params, &mut observer)
    }

    /// Take `n` steps (collective).
    pub fn run_steps(&mut self, n: u64) -> Result<()> {
        for _ in 0..n {
            self.step()?;
        }
        Ok(())
    }

    fn ensure_forces(&mut self) -> Result<()> {
        if !self.sim.work.ready {
            self.evaluate_forces()?;
            self.sim.external_power = self.load_power();
            self.energy_powers();
        }
        Ok(())
    }

    /// The power of the loads of the whole model \[W\] (collective).
    fn load_power(&self) -> f64 {
        let sim = &self.sim;
        let s = &sim.state;
        let local: f64 = sim
            .loads
            .iter()
            .map(|l| sim.load_scale(l) * l.power(&s.v, &s.omega, &s.d))
            .sum();
        self.sum(local)
    }

    /// The power of each effect's forces of the whole model (collective).
    fn energy_powers(&mut self) {
        let owned = self.owned();
        let sim = &self.sim;
        let s = &sim.state;
        let local: Vec<f64> = (0..sim.effects.len())
            .map(|k| {
                let (f, t) = (&sim.energy.effect_force[k], &sim.energy.effect_torque[k]);
                owned
                    .clone()
                    .map(|i| f[i].dot(&s.v[i]) + t[i].dot(&s.omega[i]))
                    .sum()
            })
            .collect();
        let global: Vec<f64> = local.iter().map(|&p| self.sum(p)).collect();
        self.sim.energy.effect_power = global;
    }

    /// The forces of the owned particles at the current state, with the three halo
    /// exchanges (module docs).
    fn evaluate_forces(&mut self) -> Result<()> {
        let owned = self.owned();
        let sim = &mut self.sim;
        let halo = &mut self.halo;
        // 1. x, d of the halo
        {
            let s = &sim.state;
            let (list, values) = halo.exchange(6, &|i, b| {
                b.copy_from_slice(&[s.x[i].x, s.x[i].y, s.x[i].z, s.d[i].x, s.d[i].y, s.d[i].z]);
            });
            let s = &mut sim.state;
            for (&j, v) in list.iter().zip(values.chunks_exact(6)) {
                s.x[j as usize] = Vector3::new(v[0], v[1], v[2]);
                s.d[j as usize] = Vector3::new(v[3], v[4], v[5]);
            }
        }
        let par = sim.params.parallelism;
        stress_pass_range(
            &sim.geo,
            &sim.material,
            &sim.shear,
            &sim.integration,
            sim.params.kinematics,
            &sim.state.x,
            &sim.state.d,
            &mut sim.work.conj,
            &mut sim.work.stress,
            owned.clone(),
            par,
        );
        // 2. the packed conjugates and F_m of the halo
        {
            let w = &sim.work;
            let (list, values) = halo.exchange(21, &|i, b| {
                let c = &w.conj[i].col;
                b[..6].copy_from_slice(&c[0]);
                b[6..12].copy_from_slice(&c[1]);
                b[12..].copy_from_slice(w.stress[i].fm.as_slice());
            });
            let w = &mut sim.work;
            for (&j, v) in list.iter().zip(values.chunks_exact(21)) {
                let j = j as usize;
                w.conj[j].col[0].copy_from_slice(&v[..6]);
                w.conj[j].col[1].copy_from_slice(&v[6..12]);
                w.stress[j].fm = nalgebra::Matrix3::from_column_slice(&v[12..]);
            }
        }
        force_pass_range(
            &sim.geo,
            &sim.work.conj,
            &sim.work.stress,
            &sim.state.d,
            &mut sim.work.force,
            &mut sim.work.torque,
            owned.clone(),
            par,
        );
        sim.accumulate_loads();
        let s = &sim.state;
        if !sim.effects.is_empty() {
            let ctx = StepContext {
                geometry: &sim.geo,
                material: &sim.material,
                x: &s.x,
                v: &s.v,
                d: &s.d,
                omega: &s.omega,
                stress: &sim.work.stress,
                time: s.time,
                load_factor: sim.load_factor,
                parallelism: par,
            };
            let led = &mut sim.energy;
            for (k, e) in sim.effects.iter().enumerate() {
                let (f, t) = (&mut led.effect_force[k], &mut led.effect_torque[k]);
                f[owned.clone()]
                    .iter_mut()
                    .for_each(|v| *v = Vector3::zeros());
                t[owned.clone()]
                    .iter_mut()
                    .for_each(|v| *v = Vector3::zeros());
                if !e.accumulate_owned(&ctx, halo, f, t) {
                    return Err(ShellError::NotDistributed {
                        what: format!("the effect `{}`", e.name()),
                    });
                }
                for i in owned.clone() {
                    sim.work.force[i] += f[i];
                    sim.work.torque[i] += t[i];
                }
            }
        }
        sim.work.ready = true;
        Ok(())
    }

    /// The kick of the owned particles, with the damping ledger from the global kinetic
    /// energy and the (own) constraints.
    fn kick(&mut self, h: f64) {
        let decay = (-self.sim.params.damping * h).exp();
        if decay != 1.0 {
            let k = self.kinetic_energy();
            self.sim.energy.damping += (1.0 - decay * decay) * k;
        }
        self.sim.kick_particles(h, self.owned());
        let s = &mut self.sim.state;
        self.sim
            .constraints
            .apply(s.time, &mut s.v, &mut s.omega, &s.d);
    }

    /// One explicit step of the whole model (collective): the serial
    /// [`Simulation::step`] over the owned particles, with its checks by global
    /// reductions.
    ///
    /// # Errors
    ///
    /// As [`Simulation::step`] ([`ShellError::Diverged`], [`ShellError::DrillingMoment`],
    /// [`ShellError::CriticalStepExceeded`], [`ShellError::EnergyImbalance`]), on every
    /// rank alike; particle indices are global.
    pub fn step(&mut self) -> Result<()> {
        self.ensure_forces()?;
        if self.sim.energy.initial.is_none() {
            self.sim.energy.initial = Some(self.energy_balance()?.initial);
        }
        let dt = self.sim.dt;
        let p0 = self.sim.external_power;
        self.kick(0.5 * dt);
        self.sim.drift_particles(dt, self.owned());
        self.sim.state.time += dt;
        self.sim.state.step += 1;
        self.evaluate_forces()?;
        self.kick(0.5 * dt);
        if !self.sim.loads.is_empty() {
            self.sim.external_power = self.load_power();
            self.sim.external_work += 0.5 * dt * (p0 + self.sim.external_power);
            self.check_moments()?;
        }
        if !self.sim.effects.is_empty() {
            let before = self.sim.energy.effect_power.clone();
            self.energy_powers();
            for (k, p) in before.iter().enumerate() {
                self.sim.energy.effect_work[k] += 0.5 * dt * (p + self.sim.energy.effect_power[k]);
            }
        }
        self.check_finite()?;
        if self.sim.state.step.is_multiple_of(ENERGY_CHECK_INTERVAL) {
            self.check_critical_step()?;
            self.check_energy()?;
        }
        Ok(())
    }

    fn check_moments(&self) -> Result<()> {
        let sim = &self.sim;
        for l in &sim.loads {
            // every rank takes part for every load (the own entries may be none)
            let fraction = self.max(l.drilling_fraction(&sim.state.d));
            if fraction > crate::model::MAX_DRILLING_FRACTION && sim.load_scale(l) != 0.0 {
                return Err(ShellError::DrillingMoment {
                    load: l.name.clone(),
                    step: sim.state.step,
                    time: sim.state.time,
                    fraction,
                    limit: crate::model::MAX_DRILLING_FRACTION,
                });
            }
        }
        Ok(())
    }

    fn check_finite(&self) -> Result<()> {
        let s = &self.sim.state;
        let finite = |v: &Vector3<f64>| v.iter().all(|c| c.is_finite());
        let owned = self.owned();
        let bad = owned
            .clone()
            .find(|&i| !finite(&s.x[i]) || !finite(&s.omega[i]));
        if self.max(if bad.is_some() { 1.0 } else { 0.0 }) == 0.0 {
            return Ok(());
        }
        // the lowest index of a non-finite position (else of a non-finite rotation rate)
        let x_bad = owned.clone().find(|&i| !finite(&s.x[i]));
        let particle = match self.min_index(x_bad) {
            Some(i) => i,
            None => self
                .min_index(
                    owned
                        .clone()
                        .find(|&i| !finite(&s.omega[i]) || !finite(&s.v[i])),
                )
                .unwrap_or(0),
        };
        Err(ShellError::Diverged {
            step: s.step,
            time: s.time,
            particle,
        })
    }

    fn check_critical_step(&self) -> Result<()> {
        let sim = &self.sim;
        if !sim.energy.checking {
            return Ok(());
        }
        let (mut worst, mut particle) = (1.0f64, 0usize);
        for i in self.owned() {
            let fm = &sim.work.stress[i].fm;
            let l2 = (fm.transpose() * fm).symmetric_eigenvalues().max();
            if l2 > worst {
                worst = l2;
                particle = i;
            }
        }
        let global = self.max(worst);
        let factor = (1.5 * global - 0.5).max(1.0);
        let critical = sim.critical_time_step() / factor.sqrt();
        if sim.dt > CRITICAL_STEP_MARGIN * critical || !critical.is_finite() {
            let particle = self
                .min_index((worst == global && global > 1.0).then_some(particle))
                .unwrap_or(0);
            return Err(ShellError::CriticalStepExceeded {
                step: sim.state.step,
                time: sim.state.time,
                time_step: sim.dt,
                critical,
                stretch: global.sqrt(),
                particle,
            });
        }
        Ok(())
    }

    fn check_energy(&mut self) -> Result<()> {
        let led = &self.sim.energy;
        if !led.checking || (led.tolerance.is_none() && led.stabilisation_tolerance.is_none()) {
            return Ok(());
        }
        let b = self.energy_balance()?;
        let prescribed = self.prescribed;
        let Some((what, relative_error, tolerance)) = self.sim.energy_failure(&b, prescribed)
        else {
            return Ok(());
        };
        let s = &self.sim.state;
        let h = self.sim.geo.h;
        let speed = |i: usize| s.v[i].norm() + h * s.omega[i].norm();
        let fastest = self.owned().max_by(|&a, &b| speed(a).total_cmp(&speed(b)));
        let top = self.max(fastest.map_or(f64::NEG_INFINITY, speed));
        let particle = self
            .min_index(fastest.filter(|&i| speed(i) == top))
            .unwrap_or(0);
        Err(ShellError::EnergyImbalance {
            step: s.step,
            time: s.time,
            what,
            relative_error,
            tolerance,
            particle,
        })
    }
}

impl Relaxable for DistributedSimulation {
    type Error = ShellError;
    fn sim(&self) -> &Simulation {
        &self.sim
    }
    fn sim_mut(&mut self) -> &mut Simulation {
        &mut self.sim
    }
    fn owned(&self) -> Range<usize> {
        self.halo.owned.clone()
    }
    /// The serial sweep continued from rank to rank: the partial sums from rank `r - 1`
    /// (rank 0: `init`), continued over the owned range, handed to rank `r + 1`; the last
    /// rank broadcasts the totals.
    fn ordered_sum<const K: usize>(
        &self,
        init: [f64; K],
        fold: impl Fn(Range<usize>, [f64; K]) -> [f64; K],
    ) -> [f64; K] {
        let comm = &self.halo.comm;
        let (rank, ranks) = (comm.rank(), comm.size());
        let mut carry = init;
        if rank > 0 {
            comm.process_at_rank(rank - 1)
                .receive_into_with_tag(&mut carry[..], SUM_TAG);
        }
        let mut total = fold(self.owned(), carry);
        if rank + 1 < ranks {
            comm.process_at_rank(rank + 1)
                .send_with_tag(&total[..], SUM_TAG);
        }
        comm.process_at_rank(ranks - 1)
            .broadcast_into(&mut total[..]);
        let messages = u64::from(rank > 0) + u64::from(rank + 1 < ranks);
        let bytes = messages * (K * std::mem::size_of::<f64>()) as u64;
        self.reduced.set(self.reduced.get() + bytes);
        total
    }
    fn global_max(&self, local: f64) -> f64 {
        self.max(local)
    }
    fn any(&self, local: bool) -> bool {
        self.max(if local { 1.0 } else { 0.0 }) > 0.0
    }
    fn current_forces(&mut self) -> Result<()> {
        self.ensure_forces()
    }
    fn fresh_forces(&mut self) -> Result<()> {
        self.evaluate_forces()
    }
    fn relax_step(&mut self) -> Result<()> {
        self.step()
    }
}
