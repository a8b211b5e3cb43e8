//! [`SolidBuilder`]: a solid body from particles, material, constraints and loads, in
//! the style of [`crate::solve::SimulationBuilder`].

use nalgebra::{Matrix3, Vector3};

use crate::error::{Result, ShellError};
use crate::model::{Constraint, Load, ResolvedConstraints, TimeFunction};
use crate::shell::SaintVenantKirchhoff;
use crate::solid::SolidCloud;
use crate::solid::forces::Pairs;
use crate::solid::simulation::{NodalLoads, Solid};
use crate::sph::{AllPairs, Dimension, Ghosts, Kernel, KernelKind, Neighbours, SearchInput};
use crate::sph::{
    DEFAULT_MAX_CONDITION, GradientCorrection, correction_matrix, quadratic_max_condition,
    quadratic_weights_n,
};

/// The default hourglass coefficient `c_hg` \[-\] of the solid: 0.2, the shell's
/// [`crate::model::DEFAULT_HOURGLASS`].
pub const DEFAULT_SOLID_HOURGLASS: f64 = crate::model::DEFAULT_HOURGLASS;

/// Builds a [`Solid`]. Every option has a default but the particles and the material:
///
/// ```
/// use shellsph::prelude::*;
/// use shellsph::solid::{SolidBuilder, solid_plate_with_counts};
/// let block = solid_plate_with_counts(1.0, 0.2, 0.2, 10, 2, 3)?;
/// let solid = SolidBuilder::new()
///     .particles(block)
///     .material(SaintVenantKirchhoff::new(1.0e6, 0.3, 1000.0)?)
///     .constraint(Constraint::clamped("edge_x0"))
///     .load(Load::Gravity {
///         acceleration: Vector3::new(0.0, 0.0, -9.81),
///         time_function: TimeFunction::Constant,
///     })
///     .build()?;
/// assert!(solid.time_step() < solid.critical_time_step());
/// # Ok::<(), shellsph::ShellError>(())
/// ```
#[derive(Debug, Clone)]
pub struct SolidBuilder {
    cloud: Option<SolidCloud>,
    material: Option<SaintVenantKirchhoff>,
    constraints: Vec<Constraint>,
    loads: Vec<Load>,
    kernel: KernelKind,
    h_over_dp: f64,
    hourglass: f64,
    time_step_safety: f64,
    max_condition: f64,
    gradient: GradientCorrection,
}

impl Default for SolidBuilder {
    fn default() -> Self {
        Self::new()
    }
}

impl SolidBuilder {
    /// The defaults: Wendland C2 kernel, `h/dp = 1.3`, second-order gradient weights
    /// ([`Self::gradient`]), hourglass coefficient [`DEFAULT_SOLID_HOURGLASS`], time step
    /// `0.8 ×` the measured critical step, largest CSPM condition number 1e3 (as the
    /// shell's).
    pub fn new() -> Self {
        Self {
            cloud: None,
            material: None,
            constraints: Vec::new(),
            loads: Vec::new(),
            kernel: KernelKind::WendlandC2,
            h_over_dp: 1.3,
            hourglass: DEFAULT_SOLID_HOURGLASS,
            time_step_safety: 0.8,
            max_condition: DEFAULT_MAX_CONDITION,
            gradient: GradientCorrection::Quadratic,
        }
    }
    /// The particles (required).
    pub fn particles(mut self, cloud: SolidCloud) -> Self {
        self.cloud = Some(cloud);
        self
    }
    /// The material (required): its `E`, `ν`, `ρ` in the 3-D law of
    /// [`crate::solid::stress`].
    pub fn material(mut self, m: SaintVenantKirchhoff) -> Self {
        self.material = Some(m);
        self
    }
    /// Add a constraint: its translations are fixed in its frame; a solid particle has no
    /// rotational DOF, so the rotations a constraint lists are held by fixing the
    /// translations of a face (a clamped edge set holds every layer of its column).
    pub fn constraint(mut self, c: Constraint) -> Self {
        self.constraints.push(c);
        self
    }
    /// Add a load: point forces, line forces on edge sets with tributary lengths, dead
    /// pressures (`f_i = p A_i n_i`), surface tractions (`f_i = τ A_i`) and gravity
    /// (`f_i = ρ V_i g`). Moments are rejected at build ([`ShellError::InvalidParameter`]).
    pub fn load(mut self, l: Load) -> Self {
        self.loads.push(l);
        self
    }
    /// The kernel (default Wendland C2), normalised in 3-D.
    pub fn kernel(mut self, k: KernelKind) -> Self {
        self.kernel = k;
        self
    }
    /// Smoothing length over particle spacing `h/dp` \[-\] (default 1.3).
    pub fn h_over_dp(mut self, v: f64) -> Self {
        self.h_over_dp = v;
        self
    }
    /// Hourglass coefficient `c_hg` \[-\] (default [`DEFAULT_SOLID_HOURGLASS`]; 0 off).
    pub fn hourglass(mut self, c: f64) -> Self {
        self.hourglass = c;
        self
    }
    /// Time step over the measured critical step, in (0, 1] (default 0.8).
    pub fn time_step_safety(mut self, s: f64) -> Self {
        self.time_step_safety = s;
        self
    }
    /// How the kernel gradient is corrected (default [`GradientCorrection::Quadratic`]:
    /// the 3-D second-order weights at every particle, `Q = 9` basis functions; an
    /// ill-conditioned fit is an error, [`ShellError::IllConditioned`]). In 3-D the
    /// second-order weights matter more than on the shell: the top and bottom layers of
    /// a plate have one-sided neighbourhoods across the thickness, where CSPM's gradient
    /// of the bending field `u_x = -κ x z` is off by `O(κ h)`, of the order of the strain
    /// itself on three layers. Measured on the cantilever block of the validation crate
    /// (tip deflection against the Timoshenko beam, 3 / 4 layers): CSPM +103 / +50 %,
    /// [`GradientCorrection::Adaptive`] (CSPM next to the clamp) +30 / +15 %, second
    /// order everywhere +10.8 / +6.6 %, which is the midpoint rule's error in the
    /// through-thickness integral of `z²` on cell-centred layers (`2/2.25` and
    /// `5/5.33`: +12.5 / +6.7 %).
    pub fn gradient(mut self, g: GradientCorrection) -> Self {
        self.gradient = g;
        self
    }
    /// Largest accepted condition number of the 3 × 3 CSPM moment matrix (default 1e3).
    pub fn max_condition(mut self, c: f64) -> Self {
        self.max_condition = c;
        self
    }

    /// Check the input, search neighbours, correct the gradients, resolve constraints
    /// and loads, and measure the critical time step.
    ///
    /// Errors: no particles or material, array lengths, non-finite or non-positive
    /// volumes and spacing, parameters out of range ([`ShellError::InvalidParameter`]),
    /// the neighbour search's errors (duplicates, ill-conditioned CSPM matrices), unknown
    /// sets or particles in constraints and loads, rotational prescribed motion and
    /// moments.
    pub fn build(self) -> Result<Solid> {
        let bad = |name, value, reason| ShellError::InvalidParameter {
            name,
            value,
            reason,
        };
        let cloud = self.cloud.ok_or(ShellError::NoParticles)?;
        let material =
            self.material
                .ok_or(bad("material", f64::NAN, "a material must be given"))?;
        material.validate()?;
        let n = cloud.len();
        if n == 0 {
            return Err(ShellError::NoParticles);
        }
        for (field, len) in [
            ("volumes", cloud.volumes.len()),
            ("areas", cloud.areas.len()),
            ("normals", cloud.normals.len()),
        ] {
            if len != n {
                return Err(ShellError::LengthMismatch {
                    field,
                    found: len,
                    expected: n,
                });
            }
        }
        for (i, &v) in cloud.volumes.iter().enumerate() {
            if !v.is_finite() {
                return Err(ShellError::NonFinite {
                    particle: i,
                    field: "volume",
                });
            }
            if v <= 0.0 {
                return Err(ShellError::NonPositive {
                    particle: i,
                    field: "volume",
                    value: v,
                });
            }
        }
        #[allow(clippy::neg_cmp_op_on_partial_ord)]
        {
            if !(cloud.spacing.is_finite() && cloud.spacing > 0.0) {
                return Err(bad("spacing", cloud.spacing, "must be finite and > 0"));
            }
            if !(cloud.min_spacing.is_finite()
                && cloud.min_spacing > 0.0
                && cloud.min_spacing <= cloud.spacing)
            {
                return Err(bad(
                    "min_spacing",
                    cloud.min_spacing,
                    "must be finite, > 0 and at most `spacing`",
                ));
            }
            if !(self.h_over_dp.is_finite() && self.h_over_dp >= 1.0 && self.h_over_dp <= 4.0) {
                return Err(bad("h_over_dp", self.h_over_dp, "must be in [1, 4]"));
            }
            if !(self.hourglass.is_finite() && self.hourglass >= 0.0) {
                return Err(bad("hourglass", self.hourglass, "must be finite and >= 0"));
            }
            if !(self.time_step_safety > 0.0 && self.time_step_safety <= 1.0) {
                return Err(bad(
                    "time_step_safety",
                    self.time_step_safety,
                    "must be in (0, 1]",
                ));
            }
            if !(self.max_condition >= 1.0) {
                return Err(bad("max_condition", self.max_condition, "must be >= 1"));
            }
        }
        let h = self.h_over_dp * cloud.spacing;
        let x0 = cloud.positions.clone();
        // the shell's neighbour search, with the global x and y axes as "tangent frame"
        // (its 2-D weights are dropped: only the pair list is kept)
        let ex = vec![Vector3::x(); n];
        let ey = vec![Vector3::y(); n];
        let smoothing = vec![h; n];
        let ghosts = Ghosts::new(&[], &x0, 0.0, 0.0)?;
        let input = SearchInput {
            positions: &x0,
            e1: &ex,
            e2: &ey,
            areas: &cloud.volumes,
            smoothing: &smoothing,
            // the projected 2 × 2 matrix is never the one that limits a 3-D layout
            max_condition: f64::INFINITY,
            gradient: GradientCorrection::Cspm,
            constrained: &[],
            consistency: false,
            boundary_quadrature: false,
            duplicate_tolerance: 1e-9 * cloud.min_spacing,
            ghosts: &ghosts,
        };
        let nb = Neighbours::build(&input, &self.kernel, &AllPairs)?;
        let Neighbours { offsets, index, .. } = nb;
        let dim = Dimension::Three;
        let e = material.youngs_modulus;
        let mass: Vec<f64> = cloud.volumes.iter().map(|v| material.density * v).collect();
        let resolved = ResolvedConstraints::resolve_with_links(
            &self.constraints,
            &[],
            &cloud.sets,
            &x0,
            &mass,
        )?;
        let mut held = vec![false; n];
        for &i in &resolved.particle {
            held[i as usize] = true;
        }
        let mut grad = Vec::with_capacity(index.len());
        let mut stiffness = Vec::with_capacity(index.len());
        let mut fit: Vec<(Vector3<f64>, f64)> = Vec::new();
        let mut g3: Vec<[f64; 3]> = Vec::new();
        for i in 0..n {
            let rg = offsets[i]..offsets[i + 1];
            let pair = |p: usize| {
                let j = index[p] as usize;
                let dx = x0[j] - x0[i];
                let r = dx.norm();
                // ∇_i W(|X_i - X_j|) = W'(r) (X_i - X_j)/r
                (j, dx, r, -self.kernel.dw_dr_in(dim, r, h) / r * dx)
            };
            let b = correction_matrix(
                i,
                rg.clone().map(|p| {
                    let (j, dx, _, gw) = pair(p);
                    (dx, cloud.volumes[j], gw)
                }),
                self.max_condition,
            )?;
            g3.clear();
            fit.clear();
            for p in rg.clone() {
                let (j, dx, r, gw) = pair(p);
                let gij = b * gw * cloud.volumes[j];
                g3.push([gij.x, gij.y, gij.z]);
                fit.push((dx, cloud.volumes[j] * self.kernel.w_in(dim, r, h)));
                stiffness.push(
                    self.hourglass
                        * e
                        * cloud.volumes[i]
                        * cloud.volumes[j]
                        * self.kernel.w_in(dim, r, h)
                        / (r * r),
                );
            }
            let second_order = match self.gradient {
                GradientCorrection::Cspm => false,
                GradientCorrection::Quadratic => true,
                // CSPM next to a constraint, second order elsewhere (the shell's rule)
                _ => !(held[i] || index[rg.clone()].iter().any(|&j| held[j as usize])),
            };
            if second_order {
                let limit = quadratic_max_condition(self.max_condition);
                match quadratic_weights_n::<3, 9>(i, &fit, h, limit, &mut g3) {
                    Ok(()) => {}
                    // the adaptive choice keeps the CSPM weights of an ill-conditioned fit
                    Err(ShellError::IllConditioned { .. })
                        if self.gradient == GradientCorrection::Adaptive => {}
                    Err(e) => return Err(e),
                }
            }
            grad.extend(g3.iter().map(|g| Vector3::from(*g)));
        }
        let pairs = Pairs {
            offsets,
            index,
            grad,
            stiffness,
        };
        if resolved.prescribed.iter().any(|p| p.3) {
            return Err(bad(
                "prescribed motion",
                f64::NAN,
                "a solid particle has no rotational DOF: prescribe translations",
            ));
        }
        let mut free: Vec<Option<Matrix3<f64>>> = vec![None; n];
        for (&i, p) in resolved.particle.iter().zip(&resolved.free_translation) {
            free[i as usize] = Some(*p);
        }
        let prescribed = resolved
            .prescribed
            .iter()
            .map(|(i, d, s, _, tf)| (*i, d.normalize() * *s, tf.clone()))
            .collect();
        let loads = self
            .loads
            .iter()
            .map(|l| resolve_load(l, &cloud, &material))
            .collect::<Result<Vec<_>>>()?;
        Solid::new(
            cloud,
            material,
            h,
            pairs,
            mass,
            free,
            prescribed,
            loads,
            self.time_step_safety,
        )
    }
}

/// The nodal forces of one load at factor 1.
fn resolve_load(load: &Load, cloud: &SolidCloud, mat: &SaintVenantKirchhoff) -> Result<NodalLoads> {
    let n = cloud.len();
    let check = |i: usize| {
        if i < n {
            Ok(i as u32)
        } else {
            Err(ShellError::NoSuchParticle {
                what: "load",
                particle: i,
                count: n,
            })
        }
    };
    let finite = |v: &Vector3<f64>, field| {
        if v.iter().all(|c| c.is_finite()) {
            Ok(())
        } else {
            Err(ShellError::InvalidParameter {
                name: field,
                value: f64::NAN,
                reason: "a load must be finite",
            })
        }
    };
    let (tf, forces): (TimeFunction, Vec<(u32, Vector3<f64>)>) = match load {
        Load::PointForce {
            particle,
            force,
            time_function,
        } => {
            finite(force, "force")?;
            (time_function.clone(), vec![(check(*particle)?, *force)])
        }
        Load::LineForce {
            set,
            force_per_length,
            time_function,
        } => {
            finite(force_per_length, "force_per_length")?;
            let lens = set
                .tributary_lengths
                .as_ref()
                .ok_or(ShellError::InvalidParameter {
                    name: "line force",
                    value: f64::NAN,
                    reason: "the set of a line force needs tributary lengths",
                })?;
            if lens.len() != set.indices.len() {
                return Err(ShellError::LengthMismatch {
                    field: "tributary lengths",
                    found: lens.len(),
                    expected: set.indices.len(),
                });
            }
            let f = set
                .indices
                .iter()
                .zip(lens)
                .map(|(&i, &l)| Ok((check(i)?, force_per_length * l)))
                .collect::<Result<_>>()?;
            (time_function.clone(), f)
        }
        Load::DeadPressure {
            pressure,
            particles,
            time_function,
        } => {
            if !pressure.is_finite() {
                return Err(ShellError::InvalidParameter {
                    name: "pressure",
                    value: *pressure,
                    reason: "a load must be finite",
                });
            }
            let ids = particles.resolve(n, &cloud.sets)?;
            let f = ids
                .iter()
                .map(|&i| {
                    let k = check(i)?;
                    Ok((k, cloud.normals[i] * (pressure * cloud.areas[i])))
                })
                .collect::<Result<_>>()?;
            (time_function.clone(), f)
        }
        Load::SurfaceTraction {
            traction,
            particles,
            time_function,
        } => {
            finite(traction, "traction")?;
            let ids = particles.resolve(n, &cloud.sets)?;
            let f = ids
                .iter()
                .map(|&i| Ok((check(i)?, traction * cloud.areas[i])))
                .collect::<Result<_>>()?;
            (time_function.clone(), f)
        }
        Load::Gravity {
            acceleration,
            time_function,
        } => {
            finite(acceleration, "acceleration")?;
            let f = (0..n)
                .map(|i| (i as u32, acceleration * (mat.density * cloud.volumes[i])))
                .collect();
            (time_function.clone(), f)
        }
        _ => {
            return Err(ShellError::InvalidParameter {
                name: "load",
                value: f64::NAN,
                reason: "moments and point loads off the particles have no meaning on the \
                         solid (it has no rotational DOF): use point, line, pressure, \
                         traction or gravity loads",
            });
        }
    };
    Ok(NodalLoads { tf, forces })
}
