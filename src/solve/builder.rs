//! The builder: particles → material → constraints → loads → effects → [`Simulation`].

use std::collections::BTreeMap;

use nalgebra::{UnitQuaternion, Vector3};

use crate::error::{Result, ShellError};
use crate::model::{Constraint, LinkedTranslation, ResolvedConstraints, boundary_symmetry_planes};
use crate::model::{Effect, HourglassControl, MembraneStrainGradient, SetupContext};
use crate::model::{
    LineLoadDistribution, Load, NodalLoad, PointLoadDistribution, TimeFunction, line_load_weights,
};
use crate::model::{ParticleCloud, ParticleSet, Particles, Spacing};
use crate::model::{constraint_symmetry_plane, same_symmetry_plane};
use crate::shell::{Integration, SaintVenantKirchhoff};
use crate::shell::{ReferenceGeometry, ReferenceInput};
use crate::solve::{BoundarySymmetry, Simulation, SolverParams, State, Work};
use crate::sph::local_spacing;
use crate::sph::{AllPairs, Ghosts, Kernel, ON_PLANE_TOLERANCE, PairFilter, SymmetryPlane};
use std::cell::OnceCell;

/// Thickness of the shell: one value or one per particle.
#[derive(Debug, Clone, PartialEq)]
#[non_exhaustive]
pub enum Thickness {
    /// The same thickness \[m\] everywhere.
    Uniform(f64),
    /// One thickness \[m\] per particle.
    PerParticle(Vec<f64>),
}

/// Assembles a [`Simulation`] step by step; every input is checked in [`Self::build`].
///
/// ```
/// use shellsph::prelude::*;
/// let plate = shellsph::model::rectangle(1.0, 1.0, 10, 10)?;
/// let mut sim = SimulationBuilder::new()
///     .particles(plate)
///     .thickness(0.01)
///     .material(
///         SaintVenantKirchhoff::builder()
///             .youngs_modulus(2.0e11)
///             .poisson_ratio(0.3)
///             .density(7800.0)
///             .build()?,
///     )
///     .constraint(Constraint::clamped("edge_x0")) // by set name, or by index
///     .load(Load::Gravity { acceleration: Vector3::new(0.0, 0.0, -9.81), time_function: TimeFunction::Constant })
///     .build()?;
/// sim.run_steps(10)?;
/// # Ok::<(), shellsph::ShellError>(())
/// ```
#[derive(Debug, Default)]
#[must_use = "a builder does nothing until `build()` is called"]
pub struct SimulationBuilder {
    cloud: Option<ParticleCloud>,
    thickness: Option<Thickness>,
    material: Option<SaintVenantKirchhoff>,
    params: SolverParams,
    constraints: Vec<Constraint>,
    links: Vec<LinkedTranslation>,
    loads: Vec<(String, Load)>,
    effects: Vec<Box<dyn Effect>>,
    filter: Option<Box<dyn PairFilter>>,
    time_step: Option<f64>,
    planes: Vec<(Vector3<f64>, Vector3<f64>)>,
}

impl std::fmt::Debug for dyn PairFilter {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "PairFilter")
    }
}

impl SimulationBuilder {
    /// An empty builder with default [`SolverParams`].
    pub fn new() -> Self {
        Self::default()
    }
    /// The particles (from a generator in [`crate::model`] or hand-made).
    pub fn particles(mut self, cloud: ParticleCloud) -> Self {
        self.cloud = Some(cloud);
        self
    }
    /// Particles from plain arrays: positions \[m\], unit normals, areas \[m²\], and the
    /// spacing `dp` \[m\] that sets the smoothing length `h_i = h_over_dp · dp_i`: one value
    /// (`0.1`), one per particle (`vec![...]`), or [`Spacing::FromNeighbours`] to let the
    /// builder derive it from the layout ([`local_spacing`]). A pair interacts through
    /// `h_ij = (h_i + h_j)/2`.
    pub fn particle_arrays(
        self,
        positions: Vec<Vector3<f64>>,
        normals: Vec<Vector3<f64>>,
        areas: Vec<f64>,
        spacing: impl Into<Spacing>,
    ) -> Self {
        self.particles(ParticleCloud {
            positions,
            normals,
            areas,
            spacing: spacing.into(),
            ..Default::default()
        })
    }
    /// Uniform thickness \[m\].
    pub fn thickness(mut self, t: f64) -> Self {
        self.thickness = Some(Thickness::Uniform(t));
        self
    }
    /// Per-particle thickness \[m\].
    pub fn thicknesses(mut self, t: Vec<f64>) -> Self {
        self.thickness = Some(Thickness::PerParticle(t));
        self
    }
    /// The material.
    pub fn material(mut self, m: SaintVenantKirchhoff) -> Self {
        self.material = Some(m);
        self
    }
    /// Numerical parameters.
    pub fn params(mut self, p: SolverParams) -> Self {
        self.params = p;
        self
    }
    /// Add a constraint.
    pub fn constraint(mut self, c: Constraint) -> Self {
        self.constraints.push(c);
        self
    }
    /// Tie the translations of a set of particles along a direction together (the set
    /// moves as one along it), e.g. a plate edge that may move in-plane but stays straight.
    pub fn linked_translation(mut self, l: LinkedTranslation) -> Self {
        self.links.push(l);
        self
    }
    /// Add a load.
    pub fn load(mut self, l: Load) -> Self {
        let name = format!("load{}", self.loads.len());
        self.loads.push((name, l));
        self
    }
    /// Add an optional effect (artificial viscosity, ... or your own). The stabilisation
    /// [`HourglassControl`] is on by default (`SolverParams::hourglass`); one given here
    /// replaces the default one.
    pub fn effect(mut self, e: impl Effect + 'static) -> Self {
        self.effects.push(Box::new(e));
        self
    }
    /// A plane of mirror symmetry through `point` \[m\] with normal `normal` (any
    /// length, either orientation; the particles must lie on one side): give only the
    /// part of the model on that side.
    ///
    /// One call does everything a symmetry plane needs:
    ///
    /// 1. *mirror particles*: every particle `s` within the kernel support of the plane
    ///    gets an image `X_g = R X_s + c`, `R = I - 2 m mᵀ`, `c = 2 (p·m) m` (`m` the unit
    ///    normal, `p` the point), with the source's area, thickness and smoothing length
    ///    and the reflected normal and frame. The images are neighbours of the real
    ///    particles (so the CSPM and second-order corrections, the metric and the
    ///    curvature see full neighbourhoods at the plane), move as the images of their
    ///    sources (`x_g = R x_s + c`, `d_g = R d_s`), and carry no energy, mass or force:
    ///    the forces are the exact variation of the real particles' energy
    ///    (docs/theory.md §10). With several pairwise perpendicular planes (a quarter
    ///    plate, a one-eighth cylinder) the composed images fill the corners.
    /// 2. the *symmetry condition* on the particles that lie on the plane (within
    ///    [`crate::sph::ON_PLANE_TOLERANCE`] `× h_min`): the translation across it and the
    ///    director tilt across it are fixed, as [`Constraint::symmetry_per_particle`].
    ///
    /// Generators put edge particles on the boundary with half the area; such a particle
    /// and its coincident image together weigh as one interior particle.
    /// [`crate::solve::Simulation::len`], the state and every output hold the real
    /// particles only. Errors at [`Self::build`]: a zero or non-finite normal or point
    /// ([`ShellError::InvalidParameter`]), particles on both sides of the plane, a plane
    /// not within the kernel support of any particle ([`ShellError::Geometry`]). The
    /// implicit solvers fold every mirror particle's tangent block onto its source, so
    /// Newton and arc length solve such models as relaxation does.
    ///
    /// A symmetry edge given as a boundary condition ([`Constraint::symmetry`],
    /// [`Constraint::symmetry_per_particle`]) becomes such a plane by default
    /// ([`crate::solve::BoundarySymmetry::Mirror`]), so the two spellings build the same
    /// model.
    pub fn symmetry_plane(mut self, point: Vector3<f64>, normal: Vector3<f64>) -> Self {
        self.planes.push((point, normal));
        self
    }
    /// Remove interactions across a cut (see [`PairFilter`]).
    pub fn pair_filter(mut self, f: impl PairFilter + 'static) -> Self {
        self.filter = Some(Box::new(f));
        self
    }
    /// Use this time step \[s\] instead of `safety ×` the critical estimate; an error at
    /// build time if above the critical estimate.
    pub fn time_step(mut self, dt: f64) -> Self {
        self.time_step = Some(dt);
        self
    }

    /// Check everything and build the simulation (neighbour search and CSPM run here,
    /// once).
    pub fn build(self) -> Result<Simulation> {
        self.params.validate()?;
        let cloud = self.cloud.ok_or(ShellError::NoParticles)?;
        let n = cloud.len();
        if n == 0 {
            return Err(ShellError::NoParticles);
        }
        let spacing = resolve_spacing(&cloud)?;
        if let Some(&particle) = cloud.triangles.iter().flatten().find(|&&k| k >= n) {
            return Err(ShellError::NoSuchParticle {
                what: "triangle",
                particle,
                count: n,
            });
        }
        let material = self.material.ok_or(ShellError::InvalidParameter {
            name: "material",
            value: f64::NAN,
            reason: "a material must be given",
        })?;
        material.validate()?;
        let thickness = match self.thickness {
            None => {
                return Err(ShellError::InvalidParameter {
                    name: "thickness",
                    value: f64::NAN,
                    reason: "a thickness must be given",
                });
            }
            Some(Thickness::Uniform(t)) => vec![t; n],
            Some(Thickness::PerParticle(t)) => t,
        };
        let h: Vec<f64> = spacing.iter().map(|s| self.params.h_over_dp * s).collect();
        let kernel = self.params.kernel;
        let filter: &dyn PairFilter = match &self.filter {
            Some(f) => f.as_ref(),
            None => &AllPairs,
        };
        let user_planes = self
            .planes
            .iter()
            .map(|(p, m)| SymmetryPlane::new(*p, *m))
            .collect::<Result<Vec<_>>>()?;
        // symmetry edges given as boundary conditions that become mirror planes
        let mirrored = mirrored_boundary_planes(
            &self.constraints,
            &cloud,
            &h,
            &user_planes,
            self.params.boundary_symmetry,
            kernel.support_radius(h.iter().copied().fold(0.0, f64::max)),
        )?;
        // the particles a constraint holds, for the adaptive gradient correction; a
        // symmetry condition on a mirror plane leaves its particles a full neighbourhood
        let mut constrained = vec![false; n];
        for (c, &on_mirror) in self.constraints.iter().zip(&mirrored.constraint_on_mirror) {
            let d = &c.dofs;
            if !on_mirror && d.translation.iter().chain(&d.rotation).any(|&fixed| fixed) {
                // an unknown set is reported by the constraint resolution below
                let ids = c.particles.resolve(n, &cloud.sets).unwrap_or_default();
                for k in ids.into_iter().filter(|&k| k < n) {
                    constrained[k] = true;
                }
            }
        }
        let planes: Vec<SymmetryPlane> = user_planes
            .iter()
            .chain(&mirrored.planes)
            .copied()
            .collect();
        let mut geo = ReferenceGeometry::new(
            &ReferenceInput {
                positions: &cloud.positions,
                normals: &cloud.normals,
                areas: &cloud.areas,
                thickness: &thickness,
                smoothing: &h,
                max_condition: self.params.max_condition,
                gradient: self.params.gradient,
                constrained: &constrained,
                consistency: self.params.consistency,
                boundary_quadrature: self.params.boundary_quadrature,
                planes: &planes,
            },
            &kernel,
            filter,
        )?;
        // the symmetry condition on the particles on each plane the user gave (a
        // converted boundary plane keeps the user's own condition)
        let mut constraints = self.constraints;
        for (k, pl) in user_planes.iter().enumerate() {
            let on: Vec<usize> = (0..n)
                .filter(|&i| geo.ghosts().planes_of(i) & (1 << k) != 0)
                .collect();
            if !on.is_empty() {
                let normals: Vec<Vector3<f64>> = on.iter().map(|&i| geo.normal[i]).collect();
                constraints.push(Constraint::symmetry_per_particle(on, pl.normal, &normals));
            }
        }
        // symmetry planes left as boundary conditions: the point loads' interpolants see
        // the particles' images across them
        geo.boundary_planes = boundary_symmetry_planes(
            &constraints,
            &cloud.sets,
            &geo.position[..n],
            &geo.normal[..n],
            &geo.smoothing[..n],
            &planes,
        )?;
        let rho = material.density;
        let mass: Vec<f64> = (0..n)
            .map(|i| rho * geo.thickness[i] * geo.area[i])
            .collect();
        let constraints = ResolvedConstraints::resolve_with_links(
            &constraints,
            &self.links,
            &cloud.sets,
            &geo.position[..n],
            &mass,
        )?;
        let mut loads = Vec::with_capacity(self.loads.len());
        // the discrete boundary vectors, for the line loads (computed on first use)
        let boundary = std::cell::OnceCell::new();
        for (name, l) in self.loads {
            loads.push(resolve_load(
                name,
                l,
                &geo,
                &cloud.sets,
                &material,
                (&kernel, self.params.point_loads),
                (self.params.line_loads, &boundary),
            )?);
        }
        // the default stabilisation, unless switched off or given by the user
        let mut effects: Vec<Box<dyn Effect>> = Vec::with_capacity(self.effects.len() + 1);
        let hg = HourglassControl::new(self.params.hourglass)?;
        if self.params.hourglass > 0.0 && !self.effects.iter().any(|e| e.name() == hg.name()) {
            effects.push(Box::new(hg));
        }
        // the membrane strain-gradient energy, likewise
        let sg = MembraneStrainGradient::new(self.params.h_over_dp)?;
        if self.params.strain_gradient && !self.effects.iter().any(|e| e.name() == sg.name()) {
            effects.push(Box::new(sg));
        }
        effects.extend(self.effects);
        let ctx = SetupContext {
            geometry: &geo,
            material: &material,
            kernel: &kernel,
            sets: &cloud.sets,
        };
        for e in effects.iter_mut() {
            e.init(&ctx)?;
        }
        let alpha = self.params.rotary_inertia_scaling;
        let inv_mass = mass.iter().map(|m| 1.0 / m).collect();
        let inv_inertia = (0..n)
            .map(|i| 1.0 / (alpha * rho * geo.thickness[i].powi(3) / 12.0 * geo.area[i]))
            .collect();
        let state = State {
            time: 0.0,
            step: 0,
            x: geo.position[..n].to_vec(),
            v: vec![Vector3::zeros(); n],
            rotation: vec![UnitQuaternion::identity(); n],
            d: geo.normal[..n].to_vec(),
            omega: vec![Vector3::zeros(); n],
        };
        let work = Work::new(n, geo.ghosts().len());
        let n_effects = effects.len();
        let noise = f64::EPSILON
            * material.youngs_modulus
            * (0..n).map(|i| geo.thickness[i] * geo.area[i]).sum::<f64>();
        let integration = Integration::from_points(self.params.gauss_points)?;
        let alpha_s = self.params.shear_stabilisation;
        let shear = (0..n)
            .map(|i| {
                material
                    .shear_stabilised(geo.thickness[i], geo.smoothing[i], alpha_s)
                    .shear_factor
            })
            .collect();
        let mut sim = Simulation {
            geo,
            material,
            shear,
            params: self.params,
            integration,
            state,
            work,
            loads,
            constraints,
            effects,
            inv_mass,
            inv_inertia,
            tangential_mass: 1.0,
            dt: 0.0,
            load_factor: None,
            external_work: 0.0,
            external_power: 0.0,
            energy: super::energy::Ledger::new(n_effects, n, noise),
            sets: cloud.sets,
            triangles: cloud.triangles,
        };
        // a moment about the reference normal would be dropped from the first step
        sim.check_moments()?;
        let dt = sim.params.time_step_safety * sim.critical_time_step();
        sim.dt = dt;
        trace_event!(dt, particles = n, "simulation built");
        if let Some(user) = self.time_step {
            sim.set_time_step(user)?;
        }
        Ok(sim)
    }
}

/// The symmetry planes of boundary conditions that become mirror planes, and per
/// constraint whether it is the condition of one of them.
struct MirroredPlanes {
    planes: Vec<SymmetryPlane>,
    constraint_on_mirror: Vec<bool>,
}

/// Under [`BoundarySymmetry::Mirror`], the symmetry planes that `constraints` impose
/// ([`constraint_symmetry_plane`]) and mirror particles realise exactly together with the
/// user's `planes` ([`Ghosts::complete`] within `reach` \[m\]), taken in constraint order;
/// none under [`BoundarySymmetry::Condition`] or for input that the geometry will refuse
/// (it reports the error).
fn mirrored_boundary_planes(
    constraints: &[Constraint],
    cloud: &ParticleCloud,
    h: &[f64],
    planes: &[SymmetryPlane],
    rule: BoundarySymmetry,
    reach: f64,
) -> Result<MirroredPlanes> {
    let mut out = MirroredPlanes {
        planes: Vec::new(),
        constraint_on_mirror: vec![false; constraints.len()],
    };
    let n = cloud.len();
    let valid = cloud.normals.len() == n
        && cloud
            .positions
            .iter()
            .all(|x| x.iter().all(|c| c.is_finite()))
        && cloud
            .normals
            .iter()
            .all(|v| v.iter().all(|c| c.is_finite()) && v.norm() > 0.0);
    if rule == BoundarySymmetry::Condition || !valid {
        return Ok(out);
    }
    let normals: Vec<Vector3<f64>> = cloud.normals.iter().map(|v| v.normalize()).collect();
    let h_min = h.iter().copied().fold(f64::INFINITY, f64::min);
    let h_max = h.iter().copied().fold(0.0, f64::max);
    let tolerance = ON_PLANE_TOLERANCE * h_min;
    for (c, on_mirror) in constraints.iter().zip(&mut out.constraint_on_mirror) {
        let Some(plane) = constraint_symmetry_plane(c, &cloud.sets, &cloud.positions, &normals, h)?
        else {
            continue;
        };
        let known = planes
            .iter()
            .chain(&out.planes)
            .any(|p| same_symmetry_plane(p, &plane, h_max));
        if !known {
            let trial: Vec<SymmetryPlane> = planes
                .iter()
                .chain(&out.planes)
                .copied()
                .chain([plane])
                .collect();
            if !Ghosts::complete(&trial, &cloud.positions, reach, tolerance) {
                continue;
            }
            out.planes.push(plane);
        }
        *on_mirror = true;
    }
    Ok(out)
}

/// The spacing `dp_i` \[m\] of every particle: given (checked: finite, > 0, one per
/// particle) or derived from the layout ([`local_spacing`]).
fn resolve_spacing(cloud: &ParticleCloud) -> Result<Vec<f64>> {
    let n = cloud.len();
    match &cloud.spacing {
        Spacing::Uniform(s) => {
            if s.is_finite() && *s > 0.0 {
                Ok(vec![*s; n])
            } else {
                Err(ShellError::InvalidParameter {
                    name: "spacing",
                    value: *s,
                    reason: "must be finite and > 0",
                })
            }
        }
        Spacing::PerParticle(s) => {
            if s.len() != n {
                return Err(ShellError::LengthMismatch {
                    field: "spacing",
                    found: s.len(),
                    expected: n,
                });
            }
            for (i, &v) in s.iter().enumerate() {
                if !v.is_finite() {
                    return Err(ShellError::NonFinite {
                        particle: i,
                        field: "spacing",
                    });
                }
                if v <= 0.0 {
                    return Err(ShellError::NonPositive {
                        particle: i,
                        field: "spacing",
                        value: v,
                    });
                }
            }
            Ok(s.clone())
        }
        Spacing::FromNeighbours => local_spacing(&cloud.positions, &cloud.areas),
    }
}

/// Check every index of a load against the particle count.
fn check_particles(ids: &[usize], n: usize) -> Result<Vec<u32>> {
    ids.iter().map(|&i| check_particle(i, n)).collect()
}

fn check_particle(i: usize, n: usize) -> Result<u32> {
    if i >= n {
        Err(ShellError::NoSuchParticle {
            what: "load",
            particle: i,
            count: n,
        })
    } else {
        Ok(i as u32)
    }
}

fn check_vec(v: &Vector3<f64>, name: &'static str) -> Result<()> {
    if v.iter().all(|c| c.is_finite()) {
        Ok(())
    } else {
        Err(ShellError::InvalidParameter {
            name,
            value: f64::NAN,
            reason: "must be finite",
        })
    }
}

fn check_tf(tf: &TimeFunction) -> Result<()> {
    match tf {
        TimeFunction::Ramp { duration } | TimeFunction::SmoothRamp { duration }
            if !(duration.is_finite() && *duration > 0.0) =>
        {
            Err(ShellError::InvalidParameter {
                name: "ramp duration",
                value: *duration,
                reason: "must be finite and > 0",
            })
        }
        _ => Ok(()),
    }
}

fn resolve_load(
    name: String,
    load: Load,
    geo: &ReferenceGeometry,
    sets: &BTreeMap<String, ParticleSet>,
    mat: &SaintVenantKirchhoff,
    (kernel, point_loads): (&dyn Kernel, PointLoadDistribution),
    (line_loads, boundary): (LineLoadDistribution, &OnceCell<Vec<Vector3<f64>>>),
) -> Result<NodalLoad> {
    let edge_weights = |set: &ParticleSet| -> Result<(Vec<u32>, Vec<f64>)> {
        let b =
            boundary.get_or_init(|| geo.neighbours.boundary_vectors(&geo.area, &geo.e1, &geo.e2));
        Ok(line_load_weights(line_loads, geo, b, set)?
            .into_iter()
            .unzip())
    };
    let n = geo.len();
    let all = |p: Particles| p.resolve(n, sets);
    let mk = |particles: Vec<u32>,
              force: Vec<Vector3<f64>>,
              torque: Vec<Vector3<f64>>,
              tf: TimeFunction| {
        check_tf(&tf)?;
        Ok(NodalLoad {
            name: name.clone(),
            particles,
            force,
            torque,
            time_function: tf,
        })
    };
    match load {
        Load::PointForce {
            particle,
            force,
            time_function,
        } => {
            check_vec(&force, "force")?;
            let pi = check_particle(particle, n)?;
            match point_loads.at_particle(geo, kernel, particle)? {
                None => mk(vec![pi], vec![force], vec![], time_function),
                Some(ip) => {
                    let f = ip.forces(&force);
                    mk(ip.particles, f, vec![], time_function)
                }
            }
        }
        Load::PointMoment {
            particle,
            moment,
            time_function,
        } => {
            check_vec(&moment, "moment")?;
            let pi = check_particle(particle, n)?;
            match point_loads.at_particle(geo, kernel, particle)? {
                None => mk(
                    vec![pi],
                    vec![Vector3::zeros()],
                    vec![moment],
                    time_function,
                ),
                Some(ip) => {
                    let m = ip.torques(&moment);
                    let f = vec![Vector3::zeros(); m.len()];
                    mk(ip.particles, f, m, time_function)
                }
            }
        }
        Load::PointForceAt {
            point,
            force,
            time_function,
        } => {
            check_vec(&force, "force")?;
            let ip = point_loads.at_point(geo, kernel, point)?;
            let f = ip.forces(&force);
            mk(ip.particles, f, vec![], time_function)
        }
        Load::PointMomentAt {
            point,
            moment,
            time_function,
        } => {
            check_vec(&moment, "moment")?;
            let ip = point_loads.at_point(geo, kernel, point)?;
            let m = ip.torques(&moment);
            let f = vec![Vector3::zeros(); m.len()];
            mk(ip.particles, f, m, time_function)
        }
        Load::LineForce {
            set,
            force_per_length,
            time_function,
        } => {
            check_vec(&force_per_length, "force_per_length")?;
            let (p, l) = edge_weights(&set)?;
            mk(
                p,
                l.iter().map(|w| force_per_length * *w).collect(),
                vec![],
                time_function,
            )
        }
        Load::LineMoment {
            set,
            moment_per_length,
            time_function,
        } => {
            check_vec(&moment_per_length, "moment_per_length")?;
            let (p, l) = edge_weights(&set)?;
            mk(
                p,
                vec![Vector3::zeros(); l.len()],
                l.iter().map(|w| moment_per_length * *w).collect(),
                time_function,
            )
        }
        Load::DeadPressure {
            pressure,
            particles,
            time_function,
        } => {
            if !pressure.is_finite() {
                return Err(ShellError::InvalidParameter {
                    name: "pressure",
                    value: pressure,
                    reason: "must be finite",
                });
            }
            let p = check_particles(&all(particles)?, n)?;
            let f = p
                .iter()
                .map(|&i| geo.normal[i as usize] * (pressure * geo.area[i as usize]))
                .collect();
            mk(p, f, vec![], time_function)
        }
        Load::Gravity {
            acceleration,
            time_function,
        } => {
            check_vec(&acceleration, "acceleration")?;
            let p: Vec<u32> = (0..n as u32).collect();
            let f = (0..n)
                .map(|i| acceleration * (mat.density * geo.thickness[i] * geo.area[i]))
                .collect();
            mk(p, f, vec![], time_function)
        }
        Load::SurfaceTraction {
            traction,
            particles,
            time_function,
        } => {
            check_vec(&traction, "traction")?;
            let p = check_particles(&all(particles)?, n)?;
            let f = p.iter().map(|&i| traction * geo.area[i as usize]).collect();
            mk(p, f, vec![], time_function)
        }
    }
}
