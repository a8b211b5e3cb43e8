//! Layer 5, a 3-D continuum Total-Lagrangian SPH solid: the reference against which the
//! shell's one layer of particles is measured (docs/accuracy.md, "Shell against solid").
//!
//! The solid reuses the lower layers instead of copying them: the kernels of
//! [`crate::sph`] read in 3-D ([`crate::sph::Kernel::w_in`] with
//! [`crate::sph::Dimension::Three`]), the neighbour search of
//! [`crate::sph::Neighbours::build`], the CSPM correction of the shell in its 3 × 3 form
//! (the same generic function), the material [`crate::shell::SaintVenantKirchhoff`] (its
//! `E`, `ν`, `ρ` in the full 3-D law), the constraints [`crate::model::Constraint`]
//! (resolved by the model layer's `ResolvedConstraints`), the selections
//! [`crate::model::Particles`] and the loads [`crate::model::Load`] with their
//! [`crate::model::TimeFunction`].
//!
//! Per particle `i` with reference position `X_i`, volume `V_i` and displacement `u_i`:
//!
//! * corrected gradient weights `G_ij = V_j B_i ∇W_ij`, `B_i = A_i^{-T}`,
//!   `A_i = Σ_j V_j ΔX_ij ⊗ ∇W_ij` (3 × 3, once), so that `Σ_j ΔX_ij ⊗ G_ij = I`;
//! * deformation gradient `F_i = I + Σ_j (u_j - u_i) ⊗ G_ij`, Green–Lagrange strain
//!   `E_i = (F_iᵀF_i - I)/2`, second Piola–Kirchhoff stress `S_i = λ tr(E_i) I + 2μ E_i`,
//!   `P_i = F_i S_i` ([`stress`]);
//! * internal forces, the exact variation of `Π = Σ_i V_i ψ(F_i) + Π_hg`:
//!   `f_i = Σ_j (V_i T_i G_ij - V_j T_j G_ji) + Σ_j (r_ij - r_ji)`, `T_i = P_i + H_i`,
//!   with the conservative hourglass control of [`Solid`] (`r_ij`, `H_i` there);
//! * explicit central differences, or dynamic relaxation (FIRE) for quasi-static answers
//!   ([`Solid::relax`]).

mod body;
mod builder;
mod forces;
mod plate;
mod simulation;

pub use body::SolidCloud;
pub use builder::{DEFAULT_SOLID_HOURGLASS, SolidBuilder};
pub use forces::{lame_lambda, material_tangent, stress};
pub use plate::{solid_plate, solid_plate_with_counts};
pub use simulation::{RelaxParams, RelaxReport, Solid};
