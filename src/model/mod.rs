//! Layer 3, the model: where the particles sit (generators and mesh input), what acts on
//! them (loads, follower pressure, optional effects) and what holds them (constraints).

mod constraints;
mod effects;
mod geometry;
mod interpolant;
mod loads;
pub mod moment;
mod pressure;
mod selection;
mod strain_gradient;
mod tangent;
mod traction;

pub(crate) use constraints::ResolvedConstraints;
pub use constraints::{
    Constraint, ConstraintFrame, Dofs, LinkedTranslation, PrescribedMotion,
    SYMMETRY_NORMAL_TOLERANCE, SYMMETRY_PLANE_TOLERANCE, boundary_symmetry_planes,
    constraint_symmetry_plane, same_symmetry_plane,
};
pub use effects::{
    ArtificialViscosity, DEFAULT_HOURGLASS, Effect, EnergyKind, HourglassControl,
    KelvinVoigtDamping, SetupContext, StepContext,
};
#[cfg(feature = "gmsh")]
#[cfg_attr(docsrs, doc(cfg(feature = "gmsh")))]
pub use geometry::read_msh;
#[cfg(feature = "stl")]
#[cfg_attr(docsrs, doc(cfg(feature = "stl")))]
pub use geometry::read_stl;
#[cfg(feature = "obj")]
#[cfg_attr(docsrs, doc(cfg(feature = "obj")))]
pub use geometry::{MAX_OBJ_BYTES, read_obj, read_obj_capped};
pub use geometry::{
    MAX_PARTICLES, ParticleCloud, ParticleSet, Spacing, annulus, annulus_uniform, cylinder,
    cylindrical_panel, cylindrical_panel_with_spacing, from_triangles, inverse_permutation,
    morton_code, morton_order, rectangle, rectangle_with_spacing, spherical_sector_uniform,
    spherical_zone, spherical_zone_uniform, twisted_strip, twisted_strip_with_spacing,
};
pub use interpolant::{
    INTERPOLANT_MAX_CONDITION, MAX_NORMAL_OFFSET, MAX_POINT_DISTANCE, MAX_SUPPORT_STRETCH,
    PointInterpolant, PointLoadDistribution,
};
pub(crate) use loads::NodalLoad;
pub use loads::{Load, MAX_DRILLING_FRACTION, TimeFunction};
pub use pressure::{FollowerPressure, PressureScale};
pub use selection::Particles;
pub use strain_gradient::{MembraneStrainGradient, STRAIN_GRADIENT_MIN_RATIO};
pub use tangent::{TangentSink, skew};
pub use traction::{
    CORNER_GAP, LineLoadDistribution, MAX_LENGTH_DEFECT, SAME_EDGE_COSINE, line_load_weights,
};
