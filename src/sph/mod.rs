//! Layer 1, SPH on the reference mid-surface: smoothing kernels normalised on a 2-D sheet,
//! the CSPM kernel-gradient correction, the neighbour search with its corrected
//! gradients, cuts (slits, cracks) that hide pairs from each other, and the shape of a
//! particle's cell in the layout.

mod cell;
pub mod consistency;
mod correction;
mod cut;
mod kernel;
mod mirror;
mod neighbours;

pub use cell::{cell_shape, unit_stretch};
pub use consistency::ConsistencyReport;
pub use correction::GradientCorrection;
pub(crate) use correction::{
    DEFAULT_MAX_CONDITION, correction_matrix, quadratic_max_condition, quadratic_weights,
    quadratic_weights_at, quadratic_weights_n,
};
pub use cut::{Cut, Cuts};
pub use kernel::{CubicSpline, Dimension, Kernel, KernelKind, WendlandC2};
pub use mirror::{Ghosts, Image, ON_PLANE_TOLERANCE, SymmetryPlane, plane_images};
pub use neighbours::{
    AllPairs, EDGE_SHEPARD_SUM, LOCAL_SPACING_NEIGHBOURS, Neighbours, PairFilter, local_spacing,
};
pub(crate) use neighbours::{SearchInput, gradient_sums};
