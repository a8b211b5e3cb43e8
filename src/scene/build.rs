//! From a parsed scene to a [`Simulation`]: reading the file, the particle cloud, the
//! solver parameters, constraints, loads, effects, initial velocities and probes.

use std::path::Path;

use nalgebra::{Matrix3, Vector3};

use super::limits::{MAX_SCENE_FILE_BYTES, bounded, read_capped, within};
use super::schema::*;
use crate::error::{Result, ShellError};
use crate::model::{
    self, ArtificialViscosity, Constraint, ConstraintFrame, Dofs, FollowerPressure,
    HourglassControl, KelvinVoigtDamping, LineLoadDistribution, LinkedTranslation, Load,
    ParticleCloud, ParticleSet, PointLoadDistribution, PrescribedMotion,
};
use crate::parallel::Parallelism;
use crate::shell::Kinematics;
use crate::solve::{
    BoundarySymmetry, LinearSolver, QuasiStaticParams, Relaxation, Simulation, SimulationBuilder,
    SolverParams, StaticSolver,
};
use crate::sph::{GradientCorrection, KernelKind};

fn line_of(src: &str, offset: usize) -> usize {
    src[..offset.min(src.len())]
        .bytes()
        .filter(|&b| b == b'\n')
        .count()
        + 1
}

fn v3(a: [f64; 3]) -> Vector3<f64> {
    Vector3::new(a[0], a[1], a[2])
}

fn choose(
    a: Option<usize>,
    b: Option<usize>,
    spacing: Option<f64>,
) -> Result<Option<(usize, usize)>> {
    match (a, b, spacing) {
        (Some(a), Some(b), None) => Ok(Some((a, b))),
        (None, None, Some(_)) => Ok(None),
        _ => Err(ShellError::InvalidParameter {
            name: "geometry",
            value: f64::NAN,
            reason: "give either both interval counts or a spacing, not both",
        }),
    }
}

impl Scene {
    /// Parse a scene from TOML; `path` only names the source in errors. A syntax or
    /// schema error becomes [`ShellError::Parse`] with the 1-based line of the offending
    /// field.
    pub fn from_toml_str(src: &str, path: impl AsRef<Path>) -> Result<Self> {
        let path = path.as_ref();
        let mut s: Scene = toml::from_str(src).map_err(|e| ShellError::Parse {
            path: path.display().to_string(),
            line: e.span().map(|r| line_of(src, r.start)).unwrap_or(0),
            message: bounded(e.message().to_string()),
        })?;
        s.base_dir = path.parent().map(Path::to_path_buf);
        s.validate().map_err(|e| match e {
            ShellError::InvalidParameter {
                name,
                value,
                reason,
            } => ShellError::Parse {
                path: path.display().to_string(),
                line: 0,
                message: bounded(format!("`{name}` = {value}: {reason}")),
            },
            other => other,
        })?;
        Ok(s)
    }

    /// Read and parse a scene file.
    pub fn from_file(path: impl AsRef<Path>) -> Result<Self> {
        let path = path.as_ref();
        let src = read_capped(path, MAX_SCENE_FILE_BYTES)?;
        Self::from_toml_str(&src, path)
    }

    /// The particle cloud of `[geometry]`.
    pub fn cloud(&self) -> Result<ParticleCloud> {
        use GeometrySpec as G;
        Ok(match &self.geometry {
            G::Rectangle {
                lx,
                ly,
                nx,
                ny,
                spacing,
            } => match choose(*nx, *ny, *spacing)? {
                Some((a, b)) => model::rectangle(*lx, *ly, a, b)?,
                None => model::rectangle_with_spacing(*lx, *ly, spacing.unwrap_or(f64::NAN))?,
            },
            G::CylindricalPanel {
                radius,
                length,
                theta0,
                theta1,
                n_axial,
                n_arc,
                spacing,
            } => match choose(*n_axial, *n_arc, *spacing)? {
                Some((a, b)) => model::cylindrical_panel(*radius, *length, *theta0, *theta1, a, b)?,
                None => model::cylindrical_panel_with_spacing(
                    *radius,
                    *length,
                    *theta0,
                    *theta1,
                    spacing.unwrap_or(f64::NAN),
                )?,
            },
            G::Cylinder {
                radius,
                length,
                n_axial,
                n_circ,
            } => model::cylinder(*radius, *length, *n_axial, *n_circ)?,
            G::SphericalZone {
                radius,
                phi0,
                phi1,
                lon0,
                lon1,
                n_lat,
                n_lon,
                spacing,
            } => match choose(*n_lat, *n_lon, *spacing)? {
                Some((a, b)) => model::spherical_zone(*radius, *phi0, *phi1, *lon0, *lon1, a, b)?,
                None => model::spherical_sector_uniform(
                    *radius,
                    *phi0,
                    *phi1,
                    *lon0,
                    *lon1,
                    spacing.unwrap_or(f64::NAN),
                )?,
            },
            G::Annulus {
                r0,
                r1,
                angle0,
                angle1,
                n_radial,
                n_angle,
                spacing,
            } => match choose(*n_radial, *n_angle, *spacing)? {
                Some((a, b)) => model::annulus(*r0, *r1, *angle0, *angle1, a, b)?,
                None => {
                    model::annulus_uniform(*r0, *r1, *angle0, *angle1, spacing.unwrap_or(f64::NAN))?
                }
            },
            G::TwistedStrip {
                length,
                width,
                twist,
                n_len,
                n_width,
                spacing,
            } => match choose(*n_len, *n_width, *spacing)? {
                Some((a, b)) => model::twisted_strip(*length, *width, *twist, a, b)?,
                None => model::twisted_strip_with_spacing(
                    *length,
                    *width,
                    *twist,
                    spacing.unwrap_or(f64::NAN),
                )?,
            },
            G::Mesh {
                vertices,
                triangles,
            } => model::from_triangles(vertices, triangles)?,
            G::Obj { path } => {
                let p = match &self.base_dir {
                    Some(d) if path.is_relative() => d.join(path),
                    _ => path.clone(),
                };
                let c = read_obj(&p, self.limits.max_input_bytes)?;
                within(
                    "particles",
                    c.len() as f64,
                    self.limits.max_particles,
                    "max_particles",
                )?;
                c
            }
        })
    }

    /// The [`SolverParams`] of `[solver]`.
    pub fn solver_params(&self) -> Result<SolverParams> {
        let s = &self.solver;
        let mut p = SolverParams::new();
        let word = |name: &'static str| ShellError::InvalidParameter {
            name,
            value: f64::NAN,
            reason: "unknown name",
        };
        if let Some(k) = &s.kernel {
            p.kernel = match k.as_str() {
                "wendland_c2" => KernelKind::WendlandC2,
                "cubic_spline" => KernelKind::CubicSpline,
                _ => return Err(word("kernel (wendland_c2 | cubic_spline)")),
            };
        }
        if let Some(k) = &s.kinematics {
            p.kinematics = match k.as_str() {
                "finite" => Kinematics::Finite,
                "linear" => Kinematics::Linear,
                _ => return Err(word("kinematics (finite | linear)")),
            };
        }
        if let Some(g) = &s.gradient {
            p.gradient = match g.as_str() {
                "quadratic" => GradientCorrection::Quadratic,
                "cspm" => GradientCorrection::Cspm,
                "adaptive" => GradientCorrection::Adaptive,
                _ => return Err(word("gradient (adaptive | quadratic | cspm)")),
            };
        }
        if let Some(d) = &s.point_loads {
            p.point_loads = match d.as_str() {
                "consistent" => PointLoadDistribution::Consistent,
                "smoothed" => PointLoadDistribution::Smoothed,
                "nodal" => PointLoadDistribution::Nodal,
                _ => return Err(word("point_loads (smoothed | consistent | nodal)")),
            };
        }
        if let Some(d) = &s.line_loads {
            p.line_loads = match d.as_str() {
                "consistent" => LineLoadDistribution::Consistent,
                "tributary" => LineLoadDistribution::Tributary,
                _ => return Err(word("line_loads (consistent | tributary)")),
            };
        }
        if let Some(b) = &s.boundary_symmetry {
            p.boundary_symmetry = match b.as_str() {
                "mirror" => BoundarySymmetry::Mirror,
                "condition" => BoundarySymmetry::Condition,
                _ => return Err(word("boundary_symmetry (mirror | condition)")),
            };
        }
        if let Some(v) = s.h_over_dp {
            p.h_over_dp = v;
        }
        if let Some(v) = s.gauss_points {
            p.gauss_points = v;
        }
        if let Some(v) = s.rotary_inertia_scaling {
            p.rotary_inertia_scaling = v;
        }
        if let Some(v) = s.time_step_safety {
            p.time_step_safety = v;
        }
        if let Some(v) = s.consistency {
            p.consistency = v;
        }
        if let Some(v) = s.boundary_quadrature {
            p.boundary_quadrature = v;
        }
        if let Some(v) = s.max_condition {
            p.max_condition = v;
        }
        if let Some(v) = s.hourglass {
            p.hourglass = v;
        }
        if let Some(v) = s.strain_gradient {
            p.strain_gradient = v;
        }
        if let Some(v) = s.shear_stabilisation {
            p.shear_stabilisation = v;
        }
        if let Some(v) = s.damping {
            p.damping = v;
        }
        if s.parallel {
            // without the `rayon` feature, SolverParams::validate rejects it
            p.parallelism = Parallelism::Rayon;
        }
        Ok(p)
    }

    /// The [`QuasiStaticParams`] of a quasi-static `[run]` (defaults otherwise).
    pub fn quasi_static_params(&self) -> Result<QuasiStaticParams> {
        let mut q = QuasiStaticParams::new();
        if let Some(name) = &self.solver.static_solver {
            q.solver = [
                StaticSolver::Relaxation,
                StaticSolver::Newton,
                StaticSolver::ArcLength,
            ]
            .into_iter()
            .find(|s| s.name() == name)
            .ok_or(ShellError::InvalidParameter {
                name: "solver.static (relaxation | newton | arc_length)",
                value: f64::NAN,
                reason: "unknown name",
            })?;
        }
        match self.solver.linear_solver.as_deref() {
            None | Some("direct") => {}
            Some("iterative") => {
                q.newton.linear_solver = LinearSolver::iterative();
            }
            Some(_) => {
                return Err(ShellError::InvalidParameter {
                    name: "solver.linear_solver (direct | iterative)",
                    value: f64::NAN,
                    reason: "unknown name",
                });
            }
        }
        if let RunSpec::QuasiStatic {
            tolerance,
            kinetic_tolerance,
            max_steps_per_level,
            check_interval,
            relaxation,
            viscous_coefficient,
            balance_rotary_inertia,
            max_time_step_factor,
            ..
        } = &self.run
        {
            if let Some(v) = tolerance {
                q.tolerance = *v;
            }
            if let Some(v) = kinetic_tolerance {
                q.kinetic_tolerance = *v;
            }
            if let Some(v) = max_steps_per_level {
                q.max_steps_per_level = *v;
            }
            if let Some(v) = check_interval {
                q.check_interval = *v;
            }
            if let Some(v) = balance_rotary_inertia {
                q.balance_rotary_inertia = *v;
            }
            if let Some(v) = max_time_step_factor {
                q.max_time_step_factor = *v;
            }
            if let Some(r) = relaxation {
                q.relaxation = match r.as_str() {
                    "fire" => Relaxation::Fire,
                    "kinetic" => Relaxation::Kinetic,
                    "viscous" => Relaxation::Viscous {
                        coefficient: viscous_coefficient.unwrap_or(f64::NAN),
                    },
                    _ => {
                        return Err(ShellError::InvalidParameter {
                            name: "relaxation (fire | kinetic | viscous)",
                            value: f64::NAN,
                            reason: "unknown name",
                        });
                    }
                };
            }
        }
        Ok(q)
    }

    /// Build the simulation (geometry, constraints, loads, effects, initial velocity).
    pub fn build(&self) -> Result<Simulation> {
        let cloud = self.cloud()?;
        let sel = |set: &Option<String>,
                   parts: &Option<Vec<usize>>,
                   what: &'static str|
         -> Result<Vec<usize>> {
            let mut ids = Vec::new();
            if let Some(s) = set {
                ids.extend_from_slice(cloud.indices(s)?);
            }
            if let Some(p) = parts {
                ids.extend_from_slice(p);
            }
            if set.is_none() && parts.is_none() {
                return Err(ShellError::InvalidParameter {
                    name: what,
                    value: f64::NAN,
                    reason: "needs `set` or `particles`",
                });
            }
            Ok(ids)
        };
        let params = self.solver_params()?;
        self.material.validate()?;
        let mut b = SimulationBuilder::new()
            .params(params)
            .particles(cloud.clone())
            .thickness(self.thickness)
            .material(self.material);
        if let Some(dt) = self.solver.time_step {
            b = b.time_step(dt);
        }
        for c in &self.constraint {
            b = b.constraint(constraint(
                c,
                sel(&c.set, &c.particles, "constraint")?,
                &cloud.normals,
            )?);
        }
        for l in &self.linked_translation {
            b = b.linked_translation(LinkedTranslation {
                particles: sel(&l.set, &l.particles, "linked_translation")?.into(),
                direction: v3(l.direction),
            });
        }
        for e in &self.effect {
            b = match e {
                EffectSpec::FollowerPressure {
                    pressure,
                    set,
                    particles,
                    time_function,
                } => {
                    let ids = if set.is_none() && particles.is_none() {
                        None
                    } else {
                        Some(sel(set, particles, "follower_pressure")?)
                    };
                    b.effect(FollowerPressure::new(
                        *pressure,
                        ids,
                        time_function.to_time_function()?,
                    )?)
                }
                EffectSpec::ArtificialViscosity { alpha, beta } => {
                    b.effect(ArtificialViscosity::new(*alpha, *beta)?)
                }
                EffectSpec::Hourglass { coefficient } => {
                    b.effect(HourglassControl::new(*coefficient)?)
                }
                EffectSpec::KelvinVoigt { retardation_time } => {
                    b.effect(KelvinVoigtDamping::new(*retardation_time)?)
                }
            };
        }
        let one_particle = |p: &Option<usize>, s: &Option<String>| -> Result<usize> {
            match (p, s) {
                (Some(i), None) => Ok(*i),
                (None, Some(s)) => middle(cloud.set(s)?),
                _ => Err(ShellError::InvalidParameter {
                    name: "point load",
                    value: f64::NAN,
                    reason: "needs exactly one of `particle`, `set`",
                }),
            }
        };
        let opt_sel =
            |set: &Option<String>, parts: &Option<Vec<usize>>| -> Result<Option<Vec<usize>>> {
                if set.is_none() && parts.is_none() {
                    Ok(None)
                } else {
                    sel(set, parts, "load").map(Some)
                }
            };
        for l in &self.load {
            let load = match l {
                LoadSpec::PointForce {
                    particle,
                    set,
                    force,
                    time_function,
                } => Load::PointForce {
                    particle: one_particle(particle, set)?,
                    force: v3(*force),
                    time_function: time_function.to_time_function()?,
                },
                LoadSpec::PointMoment {
                    particle,
                    set,
                    moment,
                    time_function,
                } => Load::PointMoment {
                    particle: one_particle(particle, set)?,
                    moment: v3(*moment),
                    time_function: time_function.to_time_function()?,
                },
                LoadSpec::LineForce {
                    set,
                    force_per_length,
                    time_function,
                } => Load::LineForce {
                    set: cloud.set(set)?.clone(),
                    force_per_length: v3(*force_per_length),
                    time_function: time_function.to_time_function()?,
                },
                LoadSpec::LineMoment {
                    set,
                    moment_per_length,
                    time_function,
                } => Load::LineMoment {
                    set: cloud.set(set)?.clone(),
                    moment_per_length: v3(*moment_per_length),
                    time_function: time_function.to_time_function()?,
                },
                LoadSpec::DeadPressure {
                    pressure,
                    set,
                    particles,
                    time_function,
                } => Load::DeadPressure {
                    pressure: *pressure,
                    particles: opt_sel(set, particles)?.into(),
                    time_function: time_function.to_time_function()?,
                },
                LoadSpec::Gravity {
                    acceleration,
                    time_function,
                } => Load::Gravity {
                    acceleration: v3(*acceleration),
                    time_function: time_function.to_time_function()?,
                },
                LoadSpec::SurfaceTraction {
                    traction,
                    set,
                    particles,
                    time_function,
                } => Load::SurfaceTraction {
                    traction: v3(*traction),
                    particles: opt_sel(set, particles)?.into(),
                    time_function: time_function.to_time_function()?,
                },
            };
            b = b.load(load);
        }
        let mut sim = b.build()?;
        match &self.initial_velocity {
            None => {}
            Some(InitialVelocitySpec::Uniform { velocity }) => {
                for i in 0..sim.len() {
                    sim.set_velocity(i, v3(*velocity))?;
                }
            }
            Some(InitialVelocitySpec::CantileverMode {
                length,
                beta,
                amplitude,
                direction,
            }) => {
                let sig = (beta.cosh() + beta.cos()) / (beta.sinh() + beta.sin());
                let dir = v3(*direction);
                for i in 0..sim.len() {
                    let s = beta * sim.reference().position[i].x / length;
                    let phi = (s.cosh() - s.cos()) - sig * (s.sinh() - s.sin());
                    sim.set_velocity(i, dir * (amplitude * phi))?;
                }
            }
        }
        // resolve probes now so that a bad probe fails before a long run
        self.probe_particles(&sim)?;
        Ok(sim)
    }

    /// The particle each probe reads.
    pub fn probe_particles(&self, sim: &Simulation) -> Result<Vec<usize>> {
        self.probe
            .iter()
            .map(|p| {
                let i = match (&p.particle, &p.set, &p.nearest) {
                    (Some(i), None, None) => *i,
                    (None, Some(s), None) => middle(sim.particle_set(s)?)?,
                    (None, None, Some(x)) => {
                        let x = v3(*x);
                        let r = &sim.reference().position;
                        (0..sim.len())
                            .min_by(|&a, &b| (r[a] - x).norm().total_cmp(&(r[b] - x).norm()))
                            .unwrap_or(0)
                    }
                    _ => {
                        return Err(ShellError::InvalidParameter {
                            name: "probe",
                            value: f64::NAN,
                            reason: "needs exactly one of `particle`, `set`, `nearest`",
                        });
                    }
                };
                if i >= sim.len() {
                    return Err(ShellError::NoSuchParticle {
                        what: "probe",
                        particle: i,
                        count: sim.len(),
                    });
                }
                if !matches!(p.component.as_str(), "x" | "y" | "z" | "norm") {
                    return Err(ShellError::InvalidParameter {
                        name: "probe component (x | y | z | norm)",
                        value: f64::NAN,
                        reason: "unknown name",
                    });
                }
                if p.quantity == ProbeQuantity::DistanceTo && p.point.is_none() {
                    return Err(ShellError::InvalidParameter {
                        name: "probe point",
                        value: f64::NAN,
                        reason: "distance_to needs `point`",
                    });
                }
                Ok(i)
            })
            .collect()
    }

    /// The current value of probe `k` reading particle `i`.
    pub fn probe_value(&self, sim: &Simulation, k: usize, i: usize) -> f64 {
        let p = &self.probe[k];
        let x = sim.positions()[i];
        let v = match p.quantity {
            ProbeQuantity::Displacement => x - sim.reference().position[i],
            ProbeQuantity::Position => x,
            ProbeQuantity::DistanceTo => {
                return p.scale * (x - v3(p.point.unwrap_or_default())).norm();
            }
            ProbeQuantity::PointDisplacement => sim
                .point_load_displacement(i)
                .unwrap_or(Vector3::repeat(f64::NAN)),
        };
        p.scale
            * match p.component.as_str() {
                "x" => v.x,
                "y" => v.y,
                "norm" => v.norm(),
                _ => v.z,
            }
    }
}

fn middle(set: &ParticleSet) -> Result<usize> {
    set.indices
        .get(set.len() / 2)
        .copied()
        .ok_or(ShellError::InvalidParameter {
            name: "set",
            value: 0.0,
            reason: "is empty",
        })
}

fn constraint(c: &ConstraintSpec, ids: Vec<usize>, normals: &[Vector3<f64>]) -> Result<Constraint> {
    let need = |v: Option<[f64; 3]>, name: &'static str| {
        v.map(v3).ok_or(ShellError::InvalidParameter {
            name,
            value: f64::NAN,
            reason: "is required for this constraint kind",
        })
    };
    let mut k = match c.kind {
        ConstraintKind::Clamped => Constraint::clamped(ids),
        ConstraintKind::Pinned => Constraint::pinned(ids),
        ConstraintKind::SimplySupported => Constraint::simply_supported(
            ids,
            need(c.edge, "edge")?,
            c.normal.map(v3).unwrap_or(Vector3::z()),
            c.fix_tangential.unwrap_or([false, false]),
        ),
        ConstraintKind::Symmetry => match c.shell_normal {
            Some(n) => Constraint::symmetry(ids, need(c.plane_normal, "plane_normal")?, v3(n)),
            None => {
                let own = ids
                    .iter()
                    .map(|&i| {
                        normals.get(i).copied().ok_or(ShellError::NoSuchParticle {
                            what: "constraint",
                            particle: i,
                            count: normals.len(),
                        })
                    })
                    .collect::<Result<Vec<_>>>()?;
                Constraint::symmetry_per_particle(ids, need(c.plane_normal, "plane_normal")?, &own)
            }
        },
        ConstraintKind::RigidDiaphragm => {
            Constraint::rigid_diaphragm(ids, need(c.plane_normal, "plane_normal")?)
        }
        ConstraintKind::Custom => {
            let dofs = Dofs {
                translation: c.translation.unwrap_or([false; 3]),
                rotation: c.rotation.unwrap_or([false; 3]),
            };
            let frame = match &c.frame {
                None | Some(FrameSpec::Global) => ConstraintFrame::Global,
                Some(FrameSpec::Fixed { axes }) => {
                    ConstraintFrame::Fixed(Matrix3::from_columns(&[
                        v3(axes[0]),
                        v3(axes[1]),
                        v3(axes[2]),
                    ]))
                }
                Some(FrameSpec::Cylindrical { origin, axis }) => ConstraintFrame::Cylindrical {
                    origin: v3(*origin),
                    axis: v3(*axis),
                },
            };
            Constraint::new(ids, dofs).in_frame(frame)
        }
    };
    if let Some(m) = &c.motion {
        k = k.with_motion(PrescribedMotion {
            direction: v3(m.direction),
            speed: m.speed,
            rotational: m.rotational,
            time_function: m.time_function.to_time_function()?,
        });
    }
    Ok(k)
}

#[cfg(feature = "obj")]
fn read_obj(p: &Path, max_bytes: u64) -> Result<ParticleCloud> {
    model::read_obj_capped(p, max_bytes)
}

#[cfg(not(feature = "obj"))]
fn read_obj(p: &Path, _max_bytes: u64) -> Result<ParticleCloud> {
    Err(ShellError::Io {
        path: p.display().to_string(),
        message: "reading OBJ meshes needs the `obj` feature".into(),
    })
}
