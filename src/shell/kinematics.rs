//! Shell kinematics: the reference geometry of every particle (built once) and the
//! deformation gradient of the current configuration.
//!
//! Reference: mid-surface point `X`, unit normal `n0`, frame `Q0 = [e1 e2 n0]`, thickness
//! `t`; current: position `x`, director `d = R n0` (`|d| = 1`). With the corrected gradient
//! `∇(·)_i = Σ_j V0_j ((·)_j - (·)_i) ⊗ g_ij` taken along the local reference axes
//! `ξ = (ξ1, ξ2)`:
//!
//! * `a = ∇X` (3 × 2, the *discrete* reference tangents), `G0 = [a | n0]`,
//! * `A = ∇x`, `D = ∇d`, `N0 = ∇n0` (3 × 2 each),
//! * `F̂_m = [A | d] H`, `F̂_b = [D - [A | d] K | 0] H`, with `H = G0⁻¹ Q0`, `K = G0⁻¹ N0`,
//! * `F̂(z) = F̂_m + z F̂_b` (current global basis × local reference axes).
//!
//! Using the discrete metric `G0` (METHOD.md §8) makes the reference state exactly stress
//! free on any neighbourhood, curved or not, and subtracting `[A | d] K` (the part of `∇d`
//! that a rigid motion of the curved reference normal field produces) makes `F̂_b` vanish
//! for every rigid motion — also of initially curved shells — so `F̂(z) = R Q0` exactly.
//! For a flat sheet `K = 0` and this is `F_b = ∇(d - n0)` of METHOD.md §2.

use nalgebra::{Matrix3, Matrix3x2, Vector2, Vector3};

use crate::error::{Result, ShellError};
use crate::shell::tangent_basis;
use crate::sph::Kernel;
use crate::sph::{Ghosts, ON_PLANE_TOLERANCE, SymmetryPlane};
use crate::sph::{Neighbours, PairFilter, SearchInput, gradient_sums};

/// Everything about the reference configuration; never changes after set-up.
///
/// With symmetry planes ([`ReferenceInput::planes`]) the per-particle arrays `position`,
/// `normal`, `e1`, `e2`, `area`, `thickness` and `smoothing` hold the `n` real particles
/// followed by their mirror images (`neighbours.ghosts`, global indices `n..`), which
/// neighbour lists may name; `metric`, `curvature`, `grad_sum` and the neighbour rows
/// exist for the real particles only, and [`Self::len`] is `n`.
#[derive(Debug, Clone)]
pub struct ReferenceGeometry {
    /// Reference positions `X` \[m\].
    pub position: Vec<Vector3<f64>>,
    /// Unit reference normals `n0`.
    pub normal: Vec<Vector3<f64>>,
    /// First reference tangent `e1`.
    pub e1: Vec<Vector3<f64>>,
    /// Second reference tangent `e2 = n0 × e1`.
    pub e2: Vec<Vector3<f64>>,
    /// Reference areas `V0` \[m²\].
    pub area: Vec<f64>,
    /// Thicknesses `t` \[m\].
    pub thickness: Vec<f64>,
    /// `H = G0⁻¹ Q0` per particle.
    pub metric: Vec<Matrix3<f64>>,
    /// `K = G0⁻¹ ∇n0` per particle (zero for flat sheets).
    pub curvature: Vec<Matrix3x2<f64>>,
    /// `σ_i = Σ_j V0_j g_ij`.
    pub grad_sum: Vec<Vector2<f64>>,
    /// The neighbour list with corrected gradients.
    pub neighbours: Neighbours,
    /// The smallest smoothing length `min_i h_i` \[m\] (the one that bounds the stable
    /// time step); equal to every `h_i` on a uniform layout.
    pub h: f64,
    /// Smoothing length `h_i = (h/dp) dp_i` \[m\] of every particle; a pair uses
    /// `h_ij = (h_i + h_j)/2`, see [`Self::pair_smoothing`].
    pub smoothing: Vec<f64>,
    /// Whether every `K` is zero (a flat sheet): the bending gradient then skips `K`.
    pub flat: bool,
    /// Symmetry planes imposed as boundary conditions on particles that lie in them
    /// ([`crate::model::Constraint::symmetry`] and the like) rather than by mirror
    /// particles. They change neither the neighbours nor the energy; the point-load
    /// interpolant ([`crate::model::PointInterpolant`]) adds the images of the particles
    /// across them, as the full model's interpolant sees them (docs/theory.md §7). Set by
    /// the builder ([`crate::model::boundary_symmetry_planes`]); empty otherwise.
    pub boundary_planes: Vec<SymmetryPlane>,
}

/// What [`ReferenceGeometry::new`] needs.
#[derive(Debug, Clone, Copy)]
pub struct ReferenceInput<'a> {
    /// Reference positions \[m\].
    pub positions: &'a [Vector3<f64>],
    /// Unit normals.
    pub normals: &'a [Vector3<f64>],
    /// Areas \[m²\].
    pub areas: &'a [f64],
    /// Thicknesses \[m\].
    pub thickness: &'a [f64],
    /// Smoothing length `h_i` \[m\] of every particle.
    pub smoothing: &'a [f64],
    /// Largest accepted CSPM condition number.
    pub max_condition: f64,
    /// How the kernel gradient is corrected.
    pub gradient: crate::sph::GradientCorrection,
    /// Per particle, whether a constraint fixes one of its DOFs (empty: none); read by
    /// [`crate::sph::GradientCorrection::Adaptive`].
    pub constrained: &'a [bool],
    /// Whether the gradient weights are made integration-consistent
    /// ([`crate::sph::consistency`]; [`crate::solve::SolverParams::consistency`]).
    pub consistency: bool,
    /// Whether boundary rows sample the gradient inward
    /// ([`crate::solve::SolverParams::boundary_quadrature`]).
    pub boundary_quadrature: bool,
    /// Symmetry planes of the model, realised by mirror particles
    /// ([`crate::sph::Ghosts`]); empty for none.
    pub planes: &'a [SymmetryPlane],
}

impl ReferenceGeometry {
    /// Validate the particles, build frames, neighbours and the discrete metric.
    pub fn new(
        inp: &ReferenceInput<'_>,
        kernel: &dyn Kernel,
        filter: &dyn PairFilter,
    ) -> Result<Self> {
        let n = inp.positions.len();
        if n == 0 {
            return Err(ShellError::NoParticles);
        }
        for (field, len) in [
            ("normals", inp.normals.len()),
            ("areas", inp.areas.len()),
            ("thickness", inp.thickness.len()),
            ("smoothing", inp.smoothing.len()),
        ] {
            if len != n {
                return Err(ShellError::LengthMismatch {
                    field,
                    found: len,
                    expected: n,
                });
            }
        }
        for i in 0..n {
            if !inp.positions[i].iter().all(|c| c.is_finite()) {
                return Err(ShellError::NonFinite {
                    particle: i,
                    field: "position",
                });
            }
            let nn = inp.normals[i];
            if !nn.iter().all(|c| c.is_finite()) {
                return Err(ShellError::NonFinite {
                    particle: i,
                    field: "normal",
                });
            }
            let len = nn.norm();
            if (len - 1.0).abs() > 1e-6 {
                return Err(ShellError::BadNormal {
                    particle: i,
                    length: len,
                });
            }
            for (field, v) in [
                ("area", inp.areas[i]),
                ("thickness", inp.thickness[i]),
                ("smoothing length", inp.smoothing[i]),
            ] {
                if !v.is_finite() {
                    return Err(ShellError::NonFinite { particle: i, field });
                }
                if v <= 0.0 {
                    return Err(ShellError::NonPositive {
                        particle: i,
                        field,
                        value: v,
                    });
                }
            }
        }
        let h_min = inp.smoothing.iter().copied().fold(f64::INFINITY, f64::min);
        let h_max = inp.smoothing.iter().copied().fold(0.0, f64::max);
        let ghosts = Ghosts::new(
            inp.planes,
            inp.positions,
            kernel.support_radius(h_max),
            ON_PLANE_TOLERANCE * h_min,
        )?;
        let normal: Vec<Vector3<f64>> = inp.normals.iter().map(|v| v.normalize()).collect();
        let (e1, e2): (Vec<_>, Vec<_>) = normal.iter().map(tangent_basis).unzip();
        // real particles, then their images (frames reflected with them)
        let (mut x, mut nrm, mut t1, mut t2) = (Vec::new(), Vec::new(), Vec::new(), Vec::new());
        let (mut area, mut thick, mut smooth) = (Vec::new(), Vec::new(), Vec::new());
        ghosts.extend_points(inp.positions, &mut x);
        ghosts.extend_vectors(&normal, false, &mut nrm);
        ghosts.extend_vectors(&e1, false, &mut t1);
        ghosts.extend_vectors(&e2, false, &mut t2);
        ghosts.extend_scalars(inp.areas, &mut area);
        ghosts.extend_scalars(inp.thickness, &mut thick);
        ghosts.extend_scalars(inp.smoothing, &mut smooth);
        let (normal, e1, e2) = (nrm, t1, t2);
        let search = SearchInput {
            positions: &x,
            e1: &e1,
            e2: &e2,
            areas: &area,
            smoothing: &smooth,
            max_condition: inp.max_condition,
            gradient: inp.gradient,
            constrained: inp.constrained,
            consistency: inp.consistency,
            boundary_quadrature: inp.boundary_quadrature,
            duplicate_tolerance: 1e-9 * h_min,
            ghosts: &ghosts,
        };
        let neighbours = Neighbours::build(&search, kernel, filter)?;
        let mut metric = Vec::with_capacity(n);
        let mut curvature = Vec::with_capacity(n);
        let mut flat = true;
        for i in 0..n {
            let mut a = Matrix3x2::zeros();
            let mut dn = Matrix3x2::zeros();
            for p in neighbours.range(i) {
                let j = neighbours.index[p] as usize;
                let g = Vector2::new(neighbours.grad[p][0], neighbours.grad[p][1]);
                a += (x[j] - x[i]) * g.transpose();
                dn += (normal[j] - normal[i]) * g.transpose();
            }
            let g0 = Matrix3::from_columns(&[a.column(0).into(), a.column(1).into(), normal[i]]);
            let g0inv = g0.try_inverse().ok_or(ShellError::IllConditioned {
                particle: i,
                neighbours: neighbours.range(i).len(),
                condition: f64::INFINITY,
            })?;
            let q0 = Matrix3::from_columns(&[e1[i], e2[i], normal[i]]);
            metric.push(g0inv * q0);
            let k = g0inv * dn;
            if k.norm() > 0.0 {
                flat = false;
            }
            curvature.push(k);
        }
        let grad_sum = gradient_sums(&neighbours);
        Ok(Self {
            position: x,
            normal,
            e1,
            e2,
            area,
            thickness: thick,
            metric,
            curvature,
            grad_sum,
            neighbours,
            h: h_min,
            smoothing: smooth,
            flat,
            boundary_planes: Vec::new(),
        })
    }

    /// Number of (real) particles `n`.
    pub fn len(&self) -> usize {
        self.neighbours.len()
    }
    /// Whether there are no particles.
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }
    /// The mirror particles of the symmetry planes.
    pub fn ghosts(&self) -> &Ghosts {
        &self.neighbours.ghosts
    }
    /// Whether the model has symmetry planes with mirror particles.
    pub fn has_ghosts(&self) -> bool {
        !self.neighbours.ghosts.is_empty()
    }

    /// Pair smoothing length `h_ij = (h_i + h_j)/2` \[m\] of particles `i` and `j`: the
    /// support of the pair is `2 h_ij` and its kernel values are `W(r, h_ij)`.
    #[inline]
    pub fn pair_smoothing(&self, i: usize, j: usize) -> f64 {
        0.5 * (self.smoothing[i] + self.smoothing[j])
    }

    /// Reference distance `|X_j - X_i|` \[m\] of pair `p` of particle `i` (`j` its
    /// neighbour `neighbours.index[p]`).
    #[inline]
    pub fn pair_distance(&self, i: usize, p: usize) -> f64 {
        (self.position[self.neighbours.index[p] as usize] - self.position[i]).norm()
    }

    /// Membrane and bending parts `(F̂_m, F̂_b)` of the deformation gradient of particle
    /// `i` for current positions `x` and directors `d` (see the module docs).
    #[inline]
    pub fn deformation_gradient(
        &self,
        i: usize,
        x: &[Vector3<f64>],
        d: &[Vector3<f64>],
    ) -> (Matrix3<f64>, Matrix3<f64>) {
        let acc = self.gradients(i, x, d);
        self.deformation_from_gradients(i, &acc, &d[i])
    }

    /// The corrected gradients `A = ∇x` and `D = ∇d` of particle `i`,
    /// `A_i = Σ_j (x_j - x_i) ⊗ V0_j g_ij`, `D_i = Σ_j (d_j - d_i) ⊗ V0_j g_ij`, packed per
    /// local axis `k` as `acc[k] = [A[:, k]; D[:, k]]` (the layout of the conjugates of
    /// the force passes); \[-\] and \[1/m\].
    #[inline]
    pub fn gradients(&self, i: usize, x: &[Vector3<f64>], d: &[Vector3<f64>]) -> [[f64; 6]; 2] {
        let nb = &self.neighbours;
        let (xi, di) = (x[i], d[i]);
        // acc[k] = [A[:, k]; D[:, k]]: one 6-vector per local axis k
        let mut acc = [[0.0f64; 6]; 2];
        let rg = nb.range(i);
        for (&j, g) in nb.index[rg.clone()].iter().zip(&nb.grad[rg]) {
            let j = j as usize;
            let (xj, dj) = (x[j], d[j]);
            let u = [
                xj.x - xi.x,
                xj.y - xi.y,
                xj.z - xi.z,
                dj.x - di.x,
                dj.y - di.y,
                dj.z - di.z,
            ];
            for c in 0..6 {
                acc[0][c] += u[c] * g[0];
                acc[1][c] += u[c] * g[1];
            }
        }
        acc
    }

    /// `(F̂_m, F̂_b)` of particle `i` from its gradients `acc` ([`Self::gradients`]) and its
    /// director `di`: `F̂_m = [A | d] H`, `F̂_b = [D - [A | d] K | 0] H`. Linear in
    /// `(acc, di)`.
    #[inline]
    pub fn deformation_from_gradients(
        &self,
        i: usize,
        acc: &[[f64; 6]; 2],
        di: &Vector3<f64>,
    ) -> (Matrix3<f64>, Matrix3<f64>) {
        let h = &self.metric[i];
        let ad = [
            [acc[0][0], acc[0][1], acc[0][2]],
            [acc[1][0], acc[1][1], acc[1][2]],
            [di.x, di.y, di.z],
        ];
        let mut bend = [
            [acc[0][3], acc[0][4], acc[0][5]],
            [acc[1][3], acc[1][4], acc[1][5]],
        ];
        if !self.flat {
            let k = &self.curvature[i];
            for (c, b) in bend.iter_mut().enumerate() {
                for (r, v) in b.iter_mut().enumerate() {
                    *v -= ad[0][r] * k[(0, c)] + ad[1][r] * k[(1, c)] + ad[2][r] * k[(2, c)];
                }
            }
        }
        // F̂_m = [A | d] H, F̂_b = [bend | 0] H (column c = Σ_k column_k H_kc)
        let mut fm = [[0.0f64; 3]; 3];
        let mut fb = [[0.0f64; 3]; 3];
        for c in 0..3 {
            let (h0, h1, h2) = (h[(0, c)], h[(1, c)], h[(2, c)]);
            for r in 0..3 {
                fm[c][r] = ad[0][r] * h0 + ad[1][r] * h1 + ad[2][r] * h2;
                fb[c][r] = bend[0][r] * h0 + bend[1][r] * h1;
            }
        }
        (
            Matrix3::from_data(nalgebra::ArrayStorage(fm)),
            Matrix3::from_data(nalgebra::ArrayStorage(fb)),
        )
    }
}
