//! The solver's numerical parameters and their validation.

use crate::error::{Result, ShellError};
use crate::model::{LineLoadDistribution, PointLoadDistribution};
use crate::parallel::Parallelism;
use crate::shell::Kinematics;
use crate::sph::{GradientCorrection, KernelKind};

/// The default transverse-shear stabilisation `α` of [`SolverParams::shear_stabilisation`]
/// \[-\], 0.03, measured at the defaults (exact-variation stabilisation, c_hg 0.2):
/// cantilevers at `t/L = 1e-2 / 1e-3 / 1e-4` (dp = L/40) read −0.14 / −0.28 / −0.31 %
/// against beam theory (−2.3 % at `1e-3` without it: shear locking), clamped plates at
/// `t/a` 1e-2 … 1e-4 +1.79 / +1.50 / +1.25 %. `α = 0.1` (Lyly–Stenberg's usual value) also
/// removes the locking but softens moderately thin curved shells too much: the pinched
/// cylinder (`h/t ≈ 5`) reads +0.95 / +2.01 / +2.48 % at refinement 0.5 / 0.75 / 1, moving
/// away from the reference, against −1.25 / −0.40 % at refinement 1 with `α = 0.01 / 0.03`
/// (docs/stability.md, item 9).
pub const DEFAULT_SHEAR_STABILISATION: f64 = 0.03;

/// How a symmetry condition given as a boundary condition ([`crate::model::Constraint::symmetry`],
/// [`crate::model::Constraint::symmetry_per_particle`] or any constraint that fixes the
/// translation across a plane and the director's tilt across it at particles in that
/// plane, [`crate::model::constraint_symmetry_plane`]) is discretised.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Hash)]
#[cfg_attr(
    feature = "serde",
    derive(serde::Serialize, serde::Deserialize),
    serde(rename_all = "snake_case")
)]
#[non_exhaustive]
pub enum BoundarySymmetry {
    /// The plane becomes a mirror plane, as if given to
    /// [`crate::solve::SimulationBuilder::symmetry_plane`]: the particles within the
    /// kernel support of it get images (`X_g = R X_s + c`, `R = I − 2 m mᵀ`), so the rows
    /// at the edge see a full neighbourhood, and the condition holds the particles on it.
    /// The constraint's particles then count as unconstrained for the adaptive gradient
    /// correction (their neighbourhood is not one-sided). A plane is converted only where
    /// the images are exact ([`crate::sph::Ghosts::complete`]: the model on one side of
    /// it, and every other plane perpendicular to it or out of reach of its particles);
    /// any other stays a condition. Measured (docs/theory.md §10): the pinched cylinder
    /// −1.98 % against −3.03 % as a condition at refinement 1, Sze's hemisphere at
    /// 0.25 `P_max` +2.40 % against +3.65 %.
    #[default]
    Mirror,
    /// The condition alone: the particles on the plane are held, their neighbourhoods stay
    /// one-sided, and a point load whose support reaches the plane folds onto images of
    /// the particles across it ([`crate::shell::ReferenceGeometry::boundary_planes`]). A
    /// distributed run (feature `mpi`: `DistributedSimulation` takes no mirror particles)
    /// needs it.
    Condition,
}

/// Numerical parameters of the solver, each with a documented, measured default
/// (see docs/theory.md and docs/accuracy.md).
#[derive(Debug, Clone, PartialEq)]
#[cfg_attr(
    feature = "serde",
    derive(serde::Serialize, serde::Deserialize),
    serde(default, deny_unknown_fields)
)]
pub struct SolverParams {
    /// Smoothing kernel. Default: Wendland C2.
    pub kernel: KernelKind,
    /// Smoothing length over particle spacing, `h / dp` \[-\]. Default 1.3 (support 2.6 dp).
    pub h_over_dp: f64,
    /// Through-thickness integration of the resultants: `0` = the exact closed form of
    /// `shell::resultants_exact` (the result of 3 Gauss points, to round-off),
    /// `1..=5` = that many Gauss–Legendre points. Default 0 (exact: as accurate as 3 points
    /// and measured as cheap as 2, docs/performance.md).
    pub gauss_points: usize,
    /// Strain measure of the constitutive law. Default [`Kinematics::Finite`]
    /// (Green–Lagrange, `P = F̂ S`). [`Kinematics::Linear`] uses the small-deformation
    /// strain `ε = sym(Q0ᵀF̂) - I`, `P = Q0 S` with the closed-form resultants of
    /// `shell::resultants_linear`: `N̂ = t Q0 S0` \[N/m\],
    /// `M̂ = t³/12 Q0 S1` \[N\]; valid only for small displacements and rotations, and
    /// requires `gauss_points = 0` (the closed form is exact). Cost: docs/performance.md.
    pub kinematics: Kinematics,
    /// Rotary-inertia scale `α` \[-\] (≥ 1): rotary inertia is `α ρ t³/12`. Default 1
    /// (physical). Values > 1 lift the bending time-step bound at an accuracy cost in
    /// dynamics; statics are unaffected.
    pub rotary_inertia_scaling: f64,
    /// Time step as a fraction of the critical estimate \[-\]. Default 0.5.
    pub time_step_safety: f64,
    /// Largest accepted CSPM condition number. Default 1e3.
    pub max_condition: f64,
    /// Kernel-gradient correction. Default [`GradientCorrection::Adaptive`] (second order
    /// in the band along free and cut edges, CSPM next to the constraints and inside).
    pub gradient: GradientCorrection,
    /// Integration-consistent gradient weights (docs/theory.md §2, [`crate::sph::consistency`]).
    /// `true` (the default) adds to the weights `w_ij = V0_j g_ij` \[m\] chosen by
    /// [`Self::gradient`] the change of least norm `Σ_ij |c_ij|² h_i² / (V0_j W_ij)` that
    /// keeps every reproducing condition of each particle (`Σ_j ξ_ij ⊗ w_ij = I`, and the
    /// quadratic moments of the second-order particles) and makes the discrete divergence
    /// theorem hold at every interior particle `k`,
    /// `Q_kᵀ Σ_i V0_i Q_i w_ik − V0_k Σ_j w_kj = 0` \[m²\] (the linear patch test of the
    /// symmetric force form). Set-up only: the step costs the same. Nothing changes where the
    /// layout is point-symmetric (the generators, bit for bit). `false` keeps the weights of
    /// [`Self::gradient`] as they are.
    pub consistency: bool,
    /// Boundary quadrature (docs/theory.md §2). `true` (the default): the second-order
    /// weights of a particle on a free or cut edge (an angular gap in its neighbourhood)
    /// give the gradient at `X_k + s_k`, `s_k = −V0_k e_k/(3|e_k|²)` \[m\] inward (`h/6`
    /// on a straight edge of a regular grid, `e_k` the particle's share of the boundary
    /// integral `∮ φ_k ν ds`), instead of at the particle. The strain energy is the nodal
    /// sum `Σ_k V0_k ψ_k`, a trapezoidal rule whose edge rows overstate `∫ ψ dA` by
    /// `(h²/12) ∮ ∂_ν ψ ds` (`2/n²` of the in-plane bending energy of a strip `n`
    /// intervals wide); sampled there, the end error is gone to `O(h³)`. The weights `V0`
    /// and every reproducing condition stay (linear exactness, the patch test);
    /// constrained rows (CSPM under [`GradientCorrection::Adaptive`]) are not shifted.
    /// Set-up only. `false` samples every row at its particle.
    pub boundary_quadrature: bool,
    /// Mass-proportional damping coefficient `c` \[1/s\] on translations and rotations.
    /// Default 0 (off).
    pub damping: f64,
    /// Coefficient `c_hg` \[-\] of the stabilisation the builder adds,
    /// [`crate::model::HourglassControl`] (the energy of what the particles' deformation
    /// gradients do not explain, applied as its exact variation, docs/theory.md §6). Default
    /// [`crate::model::DEFAULT_HOURGLASS`]; `0` switches it off (the nodal gradient then
    /// leaves odd–even modes without stiffness: a simply supported plate reads 43 % too
    /// flexible). A [`crate::model::HourglassControl`] given to
    /// [`crate::solve::SimulationBuilder::effect`] replaces this one.
    pub hourglass: f64,
    /// The energy of the membrane strain's variation over each particle's cell,
    /// [`crate::model::MembraneStrainGradient`]: `½ Σ_i V0_i m_i Σ_γ ∂_γE_i : C_m : ∂_γE_i`
    /// with `m_i = dp_i²/12` the second moment of a square cell of the particle's spacing,
    /// the term the nodal sum of the membrane energy leaves out (docs/theory.md §6; no
    /// coefficient). Default `false` (the nodal sum alone): measured as a default it put
    /// the Scordelis–Lo roof's five layouts within 1.4 % of each other (from 2.3 %) but
    /// the dome's graded layout 2.7 % from its generator (from 1.0 %). `true` adds it. A
    /// [`crate::model::MembraneStrainGradient`] given to
    /// [`crate::solve::SimulationBuilder::effect`] replaces this one.
    pub strain_gradient: bool,
    /// Transverse-shear stabilisation `α` \[-\] (≥ 0): the shear factor of particle `i` is
    /// `k t_i² / (t_i² + α h_i²)` (Lyly, Stenberg & Vihinen 1993;
    /// [`crate::shell::SaintVenantKirchhoff::shear_stabilised`]), which removes the shear
    /// locking of thin shells (`t ≪ h`). Default [`DEFAULT_SHEAR_STABILISATION`]; `0` is the
    /// plain Reissner–Mindlin shear (a cantilever at `t/L = 1e-3` then reads 2.3 % too
    /// stiff; docs/stability.md, item 9).
    pub shear_stabilisation: f64,
    /// How a point force or moment is reduced to nodal loads. Default
    /// [`PointLoadDistribution::Smoothed`]: the first-order-consistent kernel weights
    /// `N_j` of [`crate::model::PointInterpolant`] (`Σ N_j = 1`, `Σ N_j ξ_j = 0`) applied
    /// twice, `f_k = Σ_j N_j N^(j)_k F` (the interpolant of the kernel-smoothed field,
    /// which leaves a sixth as much of the load in the odd–even patterns the nodal
    /// gradient is blind to), once where the load's support reaches a symmetry edge
    /// left as a boundary condition alone ([`BoundarySymmetry::Condition`]); [`PointLoadDistribution::Consistent`] the single
    /// pass `f_j = N_j F` everywhere; [`PointLoadDistribution::Nodal`] puts it all on the
    /// particle. Each is the work conjugate of the displacement it reads
    /// ([`crate::solve::Simulation::point_load_displacement`]; docs/theory.md §7 gives the
    /// measurements that chose the default).
    pub point_loads: PointLoadDistribution,
    /// How a line force or moment is reduced to nodal loads. Default
    /// [`LineLoadDistribution::Consistent`]: through the discrete boundary vectors, so
    /// that a uniform traction on an edge is balanced by a uniform stress (the traction
    /// patch test; [`crate::model::line_load_weights`], docs/theory.md §7);
    /// [`LineLoadDistribution::Tributary`] the edge set's tributary lengths alone.
    pub line_loads: LineLoadDistribution,
    /// How a symmetry edge given as a boundary condition is discretised. Default
    /// [`BoundarySymmetry::Mirror`] (mirror particles across the plane, full
    /// neighbourhoods at the edge); [`BoundarySymmetry::Condition`] the condition alone.
    pub boundary_symmetry: BoundarySymmetry,
    /// How per-particle loops run. Default serial.
    pub parallelism: Parallelism,
}

impl Default for SolverParams {
    fn default() -> Self {
        Self::new()
    }
}

impl SolverParams {
    /// The defaults listed on each field.
    pub fn new() -> Self {
        Self {
            kernel: KernelKind::WendlandC2,
            h_over_dp: 1.3,
            gauss_points: 0,
            kinematics: Kinematics::Finite,
            rotary_inertia_scaling: 1.0,
            time_step_safety: 0.5,
            max_condition: crate::sph::DEFAULT_MAX_CONDITION,
            gradient: GradientCorrection::Adaptive,
            consistency: true,
            boundary_quadrature: true,
            damping: 0.0,
            hourglass: crate::model::DEFAULT_HOURGLASS,
            strain_gradient: false,
            shear_stabilisation: DEFAULT_SHEAR_STABILISATION,
            point_loads: PointLoadDistribution::Smoothed,
            line_loads: LineLoadDistribution::Consistent,
            boundary_symmetry: BoundarySymmetry::Mirror,
            parallelism: Parallelism::Serial,
        }
    }

    /// Check ranges.
    pub fn validate(&self) -> Result<()> {
        let bad = |name, value, reason| {
            Err(ShellError::InvalidParameter {
                name,
                value,
                reason,
            })
        };
        if !self.parallelism.is_available() {
            return bad(
                "parallelism",
                f64::NAN,
                "Parallelism::Rayon needs the `rayon` feature",
            );
        }
        if !(self.h_over_dp.is_finite() && self.h_over_dp >= 0.8 && self.h_over_dp <= 3.0) {
            return bad("h_over_dp", self.h_over_dp, "must lie in [0.8, 3]");
        }
        if self.gauss_points > 5 {
            return bad(
                "gauss_points",
                self.gauss_points as f64,
                "must be 0 (exact) or 1..=5",
            );
        }
        if self.kinematics == Kinematics::Linear && self.gauss_points != 0 {
            return bad(
                "gauss_points",
                self.gauss_points as f64,
                "must be 0 with linear kinematics (the closed form is exact)",
            );
        }
        if !(self.rotary_inertia_scaling.is_finite() && self.rotary_inertia_scaling >= 1.0) {
            return bad(
                "rotary_inertia_scaling",
                self.rotary_inertia_scaling,
                "must be finite and >= 1",
            );
        }
        if !(self.time_step_safety > 0.0 && self.time_step_safety <= 1.0) {
            return bad(
                "time_step_safety",
                self.time_step_safety,
                "must lie in (0, 1]",
            );
        }
        if !(self.max_condition.is_finite() && self.max_condition >= 1.0) {
            return bad(
                "max_condition",
                self.max_condition,
                "must be finite and >= 1",
            );
        }
        if !(self.damping.is_finite() && self.damping >= 0.0) {
            return bad("damping", self.damping, "must be finite and >= 0");
        }
        if !(self.hourglass.is_finite() && self.hourglass >= 0.0) {
            return bad("hourglass", self.hourglass, "must be finite and >= 0");
        }
        if !(self.shear_stabilisation.is_finite() && self.shear_stabilisation >= 0.0) {
            return bad(
                "shear_stabilisation",
                self.shear_stabilisation,
                "must be finite and >= 0",
            );
        }
        Ok(())
    }
}
