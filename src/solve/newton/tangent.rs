//! The exact tangent stiffness of the symmetric (variational) particle equations,
//! assembled on the free DOFs.
//!
//! With `e_i = (A_i, D_i, d_i)` the 15 generalised strains of particle `i` (the corrected
//! gradients `A = ∇x`, `D = ∇d` and the director, [`ReferenceGeometry::gradients`]) and
//! `c_i = ∂(V0 Ψ)_i/∂e_i = (V0 Pa, V0 Pd, V0 s)` its conjugates
//! (`shell::particle_conjugates`), the stored energy is `Π = Σ_i V0_i Ψ_i(e_i)`,
//! `e_i = L_i (x, d)` is linear in the positions and directors of `M_i = {i} ∪ N(i)`
//! (`∂A_i/∂x_k = w_ik`, `w_ik = V0_k g_ik`, `w_ii = -σ_i`), and the generalised forces of
//! the explicit step are `(f, G) = -Σ_i L_iᵀ c_i`. Hence
//!
//! * Hessian in `(x, d)`: `H = Σ_i L_iᵀ C_i L_i` with the 15 × 15 local tangent
//!   `C_i = ∂c_i/∂e_i` (symmetric: the Hessian of `V0 Ψ_i`);
//! * on the free DOFs (translation vectors `b`, rotation axes `t`, `δd = t × d`):
//!   `K_gh = B_gᵀ H B_h + δ_gh (G_m · d_m)` for two rotation DOFs of one particle `m`
//!   (the geometric term of the rotation: `∂²d/∂θ_a∂θ_b = -d δ_ab` for `t_a, t_b ⊥ d`).
//!
//! `C_i` is computed exactly: for the Saint Venant–Kirchhoff law `c_i(e_i)` is a
//! polynomial of degree 3 in `e_i` (`F̂` is linear in `e_i`, the resultants cubic in
//! `F̂`, with every through-thickness rule; linear in the linear kinematics), and the
//! five-point central difference
//! `c'(0) = (c(-2η) - 8c(-η) + 8c(η) - c(2η)) / (12η)` is exact for polynomials up to
//! degree 4, so the step `η` only sets the round-off (about `1e-14` relative at the
//! steps used). Loads (a moment keeps only its part perpendicular to `d`) and effects
//! ([`crate::model::Effect::tangent`]) add their Jacobians through [`TangentSink`].
//! The tangent of the sum is the exact derivative of the explicit step's generalised
//! forces, in the free DOFs.

use nalgebra::{Matrix3, SMatrix, Vector3};

use super::dofs::{DofMap, MAX_LOCAL};
use crate::model::TangentSink;
use crate::shell::ReferenceGeometry;
use crate::shell::{Integration, Kinematics, SaintVenantKirchhoff};
use crate::shell::{law_resultants, particle_conjugates};
use crate::sph::Ghosts;

type M15 = SMatrix<f64, 15, 15>;
type M15x6 = SMatrix<f64, 15, 6>;
type M6 = SMatrix<f64, 6, 6>;

/// The block sparsity of the tangent: particle pairs within two neighbour hops, in
/// block-CSR form (row `m`, sorted columns `n`), with the offset of every block's values.
#[derive(Debug, Clone)]
pub struct BlockPattern {
    /// Row offsets into `cols`.
    pub offsets: Vec<usize>,
    /// Column particle of every block.
    pub cols: Vec<u32>,
    /// Offset of every block in the value array (`count_m × count_n` values, row major).
    pub value_offset: Vec<usize>,
    /// Length of the value array.
    pub nvalues: usize,
}

impl BlockPattern {
    /// All pairs `(m, n)` with `m, n ∈ {i} ∪ N(i)` for some `i`.
    pub fn new(geo: &ReferenceGeometry, dofs: &DofMap) -> Self {
        Self::with_extra(geo, dofs, &[])
    }

    /// This pattern with the pairs `extra` and their transposes added.
    pub fn extended(
        &self,
        geo: &ReferenceGeometry,
        dofs: &DofMap,
        extra: &[(usize, usize)],
    ) -> Self {
        let mut all: Vec<(usize, usize)> = Vec::new();
        for m in 0..self.offsets.len() - 1 {
            for &c in &self.cols[self.offsets[m]..self.offsets[m + 1]] {
                all.push((m, c as usize));
            }
        }
        all.extend_from_slice(extra);
        Self::with_extra(geo, dofs, &all)
    }

    /// The two-hop pairs and the pairs `extra` with their transposes.
    fn with_extra(geo: &ReferenceGeometry, dofs: &DofMap, extra: &[(usize, usize)]) -> Self {
        let mut extra_rows: Vec<Vec<u32>> = vec![Vec::new(); geo.len()];
        for &(m, n) in extra {
            extra_rows[m].push(n as u32);
            extra_rows[n].push(m as u32);
        }
        let n = geo.len();
        let nb = &geo.neighbours;
        // a mirror particle couples through its source
        let ghosts = geo.ghosts();
        let src = |k: u32| -> usize {
            let k = k as usize;
            if k < n { k } else { ghosts.of(k).0 }
        };
        let mut mark = vec![usize::MAX; n];
        let mut offsets = Vec::with_capacity(n + 1);
        let mut cols: Vec<u32> = Vec::new();
        offsets.push(0);
        let mut row: Vec<u32> = Vec::new();
        for (m, extra_m) in extra_rows.iter().enumerate() {
            row.clear();
            let mut visit = |k: usize, row: &mut Vec<u32>| {
                if mark[k] != m {
                    mark[k] = m;
                    row.push(k as u32);
                }
            };
            // i ∈ {m} ∪ N(m), then {i} ∪ N(i)
            for i in std::iter::once(m).chain(nb.index[nb.range(m)].iter().map(|&j| src(j))) {
                visit(i, &mut row);
                for &k in &nb.index[nb.range(i)] {
                    visit(src(k), &mut row);
                }
            }
            for &k in extra_m {
                visit(k as usize, &mut row);
            }
            row.sort_unstable();
            cols.extend_from_slice(&row);
            offsets.push(cols.len());
        }
        let mut value_offset = Vec::with_capacity(cols.len());
        let mut nvalues = 0;
        for m in 0..n {
            for &c in &cols[offsets[m]..offsets[m + 1]] {
                value_offset.push(nvalues);
                nvalues += dofs.count[m] as usize * dofs.count[c as usize] as usize;
            }
        }
        Self {
            offsets,
            cols,
            value_offset,
            nvalues,
        }
    }

    /// Block index of `(m, n)`, `None` outside the pattern.
    #[inline]
    pub fn block(&self, m: usize, n: usize) -> Option<usize> {
        let row = &self.cols[self.offsets[m]..self.offsets[m + 1]];
        row.binary_search(&(n as u32))
            .ok()
            .map(|k| self.offsets[m] + k)
    }

    /// `(row, col)` global DOF indices of every value, in value order.
    pub fn entries(&self, dofs: &DofMap) -> Vec<(usize, usize)> {
        let mut out = Vec::with_capacity(self.nvalues);
        for m in 0..self.offsets.len() - 1 {
            for b in self.offsets[m]..self.offsets[m + 1] {
                let c = self.cols[b] as usize;
                for a in 0..dofs.count[m] as usize {
                    for e in 0..dofs.count[c] as usize {
                        out.push((dofs.index[m][a], dofs.index[c][e]));
                    }
                }
            }
        }
        out
    }
}

/// The tangent stiffness values on a [`BlockPattern`] (`K = -∂r/∂q`).
pub struct Assembly<'a> {
    /// The pattern.
    pub pattern: &'a BlockPattern,
    /// The DOFs (with rotation axes at the current directors).
    pub dofs: &'a DofMap,
    /// Values, in pattern order.
    pub values: Vec<f64>,
    /// Effect blocks that fell outside the pattern (dropped; the caller extends the
    /// pattern and assembles again).
    pub missing: Vec<(usize, usize)>,
    /// The model's mirror particles ([`crate::sph::Ghosts`], empty without symmetry
    /// planes). A block given for a particle index `p` with `n ≤ p < n + ghosts` (a
    /// ghost) or `p ≥ n + ghosts` (a virtual image, [`Ghosts::virtual_index`]) goes to its
    /// source `s` under its image `T`: the ghost moves as `x = T x_s + c` and turns as
    /// `θ = det(T) T θ_s`, so a force or torque block `J` becomes `M_r J M_c` with `M = T`
    /// for translations and `det(T) T` for rotations.
    pub ghosts: &'a Ghosts,
}

impl<'a> Assembly<'a> {
    /// Zero values.
    pub fn new(pattern: &'a BlockPattern, dofs: &'a DofMap, ghosts: &'a Ghosts) -> Self {
        Self {
            pattern,
            dofs,
            values: vec![0.0; pattern.nvalues],
            missing: Vec::new(),
            ghosts,
        }
    }

    /// `(source, Some((T, det T)))` of a ghost or virtual index
    /// ([`Ghosts::resolve`]), `(p, None)` for a real particle.
    #[inline]
    fn resolve(&self, p: usize) -> (usize, Option<(Matrix3<f64>, f64)>) {
        if p < self.dofs.count.len() {
            return (p, None);
        }
        let (s, im) = self.ghosts.resolve(p);
        (s, im.map(|im| (im.matrix, im.det)))
    }

    /// `K(m, n) += B_mᵀ h B_n` for a Hessian block `h` in `(x, d)` of particles
    /// `m`, `n` (rows and columns: `x` 0..3, `d` 3..6), with `δd = t × d`.
    #[inline]
    fn add_hessian(&mut self, m: usize, n: usize, h: &M6, dm: &Vector3<f64>, dn: &Vector3<f64>) {
        // a ghost's block is its source's, its DOF vectors the images of the source's
        let ((m, tm), (n, tn)) = (self.resolve(m), self.resolve(n));
        let b = self
            .pattern
            .block(m, n)
            .expect("the two-hop pattern holds every internal-force block");
        let off = self.pattern.value_offset[b];
        let cn = self.dofs.count[n] as usize;
        // columns of B: (b, 0) or (0, t × d); for an image (T b, 0) or (0, det(T) T t × d)
        // with `d` the image's own director
        let col = |dofs: &DofMap, p: usize, d: &Vector3<f64>, t: Option<(Matrix3<f64>, f64)>| {
            let mut out = [[0.0f64; 6]; MAX_LOCAL];
            for (k, (_, v, rot)) in dofs.local(p).enumerate() {
                if rot {
                    let axis = t.map_or(v, |(t, det)| t * v * det);
                    let w = axis.cross(d);
                    out[k] = [0.0, 0.0, 0.0, w.x, w.y, w.z];
                } else {
                    let v = t.map_or(v, |(t, _)| t * v);
                    out[k] = [v.x, v.y, v.z, 0.0, 0.0, 0.0];
                }
            }
            out
        };
        let bm = col(self.dofs, m, dm, tm);
        let bn = col(self.dofs, n, dn, tn);
        let cm = self.dofs.count[m] as usize;
        for (e, bne) in bn.iter().enumerate().take(cn) {
            // h B_n[:, e]
            let mut hb = [0.0f64; 6];
            for (r, v) in hb.iter_mut().enumerate() {
                *v = (0..6).map(|c| h[(r, c)] * bne[c]).sum();
            }
            for (a, bma) in bm.iter().enumerate().take(cm) {
                let v: f64 = (0..6).map(|r| bma[r] * hb[r]).sum();
                self.values[off + a * cn + e] += v;
            }
        }
    }

    /// `K(m, m) += s I` on the rotation DOFs of `m`.
    fn add_rotation_diagonal(&mut self, m: usize, s: f64) {
        let b = self
            .pattern
            .block(m, m)
            .expect("the pattern holds every diagonal block");
        let off = self.pattern.value_offset[b];
        let c = self.dofs.count[m] as usize;
        for a in self.dofs.translations[m] as usize..c {
            self.values[off + a * c + a] += s;
        }
    }
}

impl TangentSink for Assembly<'_> {
    /// Without a block search per pair: `coef` is sorted, so the blocks of row `k` are
    /// found by searching forward in its sorted columns.
    fn add_outer(&mut self, coef: &[(usize, f64)], j: &Matrix3<f64>) {
        if coef.iter().any(|&(k, _)| k >= self.dofs.count.len()) {
            // images among the particles: block by block through `add`, which folds them
            for &(k, ck) in coef {
                for &(l, cl) in coef {
                    self.add(k, false, l, false, &(j * (ck * cl)));
                }
            }
            return;
        }
        let d = self.dofs;
        for &(k, ck) in coef {
            let tk = d.translations[k] as usize;
            if tk == 0 {
                continue;
            }
            let start = self.pattern.offsets[k];
            let cols = &self.pattern.cols[start..self.pattern.offsets[k + 1]];
            let mut jt = [Vector3::zeros(); 3];
            for (a, v) in jt.iter_mut().enumerate().take(tk) {
                *v = j.tr_mul(&d.vector[k][a]) * ck;
            }
            let mut from = 0;
            for &(l, cl) in coef {
                let tl = d.translations[l] as usize;
                match cols[from..].binary_search(&(l as u32)) {
                    Ok(q) => {
                        from += q;
                        let off = self.pattern.value_offset[start + from];
                        let cn = d.count[l] as usize;
                        for (a, v) in jt.iter().enumerate().take(tk) {
                            let base = off + a * cn;
                            for e in 0..tl {
                                self.values[base + e] -= cl * v.dot(&d.vector[l][e]);
                            }
                        }
                    }
                    Err(q) => {
                        from += q;
                        if tl > 0 {
                            self.missing.push((k, l));
                        }
                    }
                }
            }
        }
    }

    /// `K(row, col) -= B̃_rowᵀ J B̃_col` (the stiffness is minus the force Jacobian).
    fn add(&mut self, row: usize, torque: bool, col: usize, rotation: bool, j: &Matrix3<f64>) {
        let ((row, tr), (col, tc)) = (self.resolve(row), self.resolve(col));
        // an image's force and translation (torque and rotation) are T (det T · T) of its
        // source's: J → M_r J M_c
        let image = |t: Option<(Matrix3<f64>, f64)>, rot: bool| {
            t.map(|(t, det)| if rot { t * det } else { t })
        };
        let mapped;
        let j = match (image(tr, torque), image(tc, rotation)) {
            (None, None) => j,
            (mr, mc) => {
                mapped =
                    mr.unwrap_or_else(Matrix3::identity) * j * mc.unwrap_or_else(Matrix3::identity);
                &mapped
            }
        };
        let Some(b) = self.pattern.block(row, col) else {
            self.missing.push((row, col));
            return;
        };
        let off = self.pattern.value_offset[b];
        let d = self.dofs;
        let cn = d.count[col] as usize;
        // the translation DOFs of a particle come first, its rotations after them
        let span = |p: usize, rot: bool| {
            let t = d.translations[p] as usize;
            if rot { t..d.count[p] as usize } else { 0..t }
        };
        let cols = span(col, rotation);
        for a in span(row, torque) {
            let jt = j.tr_mul(&d.vector[row][a]);
            let base = off + a * cn;
            for e in cols.clone() {
                self.values[base + e] -= jt.dot(&d.vector[col][e]);
            }
        }
    }
}

/// What the internal-force tangent needs about the model.
pub struct Model<'a> {
    /// Reference geometry.
    pub geo: &'a ReferenceGeometry,
    /// Material.
    pub mat: &'a SaintVenantKirchhoff,
    /// Transverse-shear factor of every particle (the shear stabilisation).
    pub shear: &'a [f64],
    /// Through-thickness integration.
    pub integ: &'a Integration,
    /// Strain measure.
    pub kin: Kinematics,
}

impl Model<'_> {
    /// `c_i(e)` for the 15 generalised strains `e = (acc[0], acc[1], d_i)`.
    #[inline]
    fn conjugates(&self, i: usize, e: &[f64; 15]) -> [f64; 15] {
        let acc = [
            [e[0], e[1], e[2], e[3], e[4], e[5]],
            [e[6], e[7], e[8], e[9], e[10], e[11]],
        ];
        let di = Vector3::new(e[12], e[13], e[14]);
        let (fm, fb) = self.geo.deformation_from_gradients(i, &acc, &di);
        let r = law_resultants(
            self.geo,
            self.mat,
            self.shear[i],
            self.integ,
            self.kin,
            i,
            &fm,
            &fb,
        );
        let (c, s) = particle_conjugates(self.geo, i, &r);
        let v = self.geo.area[i];
        let mut out = [0.0; 15];
        out[..6].copy_from_slice(&c.col[0]);
        out[6..12].copy_from_slice(&c.col[1]);
        out[12] = s.x * v;
        out[13] = s.y * v;
        out[14] = s.z * v;
        out
    }

    /// The generalised strains of particle `i` at `(x, d)`.
    pub fn strains(&self, i: usize, x: &[Vector3<f64>], d: &[Vector3<f64>]) -> [f64; 15] {
        let acc = self.geo.gradients(i, x, d);
        let mut e = [0.0; 15];
        e[..6].copy_from_slice(&acc[0]);
        e[6..12].copy_from_slice(&acc[1]);
        e[12] = d[i].x;
        e[13] = d[i].y;
        e[14] = d[i].z;
        e
    }

    /// The local tangent `C_i = ∂c_i/∂e_i` at `e` (exact: five-point rule on a cubic)
    /// and `c_i(e)`.
    pub fn local_tangent(&self, i: usize, e: &[f64; 15]) -> (M15, [f64; 15]) {
        let t = self.geo.thickness[i];
        let mut c = M15::zeros();
        for k in 0..15 {
            // dimensionless strains (A, d) and curvatures (D, per unit thickness)
            let eta = if k < 12 && k % 6 >= 3 { 0.1 / t } else { 0.05 };
            let at = |s: f64| {
                let mut p = *e;
                p[k] += s * eta;
                self.conjugates(i, &p)
            };
            let (m2, m1, p1, p2) = (at(-2.0), at(-1.0), at(1.0), at(2.0));
            for r in 0..15 {
                c[(r, k)] = (m2[r] - 8.0 * m1[r] + 8.0 * p1[r] - p2[r]) / (12.0 * eta);
            }
        }
        (c, self.conjugates(i, e))
    }
}

/// Assemble the internal-force tangent into `asm`; returns the director forces `G`
/// (of the internal forces) used by the geometric term.
pub fn assemble_internal(
    model: &Model<'_>,
    x: &[Vector3<f64>],
    d: &[Vector3<f64>],
    asm: &mut Assembly<'_>,
) {
    let geo = model.geo;
    let nb = &geo.neighbours;
    let n = geo.len();
    // with symmetry planes `x`, `d` hold the mirror particles too (members of the rows)
    let mut g_dir = vec![Vector3::zeros(); x.len()];
    let mut members: Vec<(usize, [f64; 2])> = Vec::new();
    let mut y: Vec<M15x6> = Vec::new();
    for i in 0..n {
        let e = model.strains(i, x, d);
        let (c, c0) = model.local_tangent(i, &e);
        members.clear();
        let sig = geo.grad_sum[i];
        members.push((i, [-sig.x, -sig.y]));
        for p in nb.range(i) {
            members.push((nb.index[p] as usize, nb.grad[p]));
        }
        // G_m -= Σ_a c_D[:, a] w_im[a]; G_i -= V0 s_i
        for &(m, w) in &members {
            for r in 0..3 {
                g_dir[m][r] -= c0[3 + r] * w[0] + c0[9 + r] * w[1];
            }
        }
        g_dir[i] -= Vector3::new(c0[12], c0[13], c0[14]);
        // Y_n = C L^(n): column x_n[r] = Σ_a w[a] C[:, 6a + r],
        // column d_n[r] = Σ_a w[a] C[:, 6a + 3 + r] (+ C[:, 12 + r] for n = i)
        y.clear();
        for (k, &(_, w)) in members.iter().enumerate() {
            let mut yn = M15x6::zeros();
            for r in 0..3 {
                for row in 0..15 {
                    yn[(row, r)] = w[0] * c[(row, r)] + w[1] * c[(row, 6 + r)];
                    let mut v = w[0] * c[(row, 3 + r)] + w[1] * c[(row, 9 + r)];
                    if k == 0 {
                        v += c[(row, 12 + r)];
                    }
                    yn[(row, 3 + r)] = v;
                }
            }
            y.push(yn);
        }
        for (km, &(m, wm)) in members.iter().enumerate() {
            for (kn, &(nn, _)) in members.iter().enumerate() {
                let yn = &y[kn];
                let mut h = M6::zeros();
                for col in 0..6 {
                    for r in 0..3 {
                        h[(r, col)] = wm[0] * yn[(r, col)] + wm[1] * yn[(6 + r, col)];
                        let mut v = wm[0] * yn[(3 + r, col)] + wm[1] * yn[(9 + r, col)];
                        if km == 0 {
                            v += yn[(12 + r, col)];
                        }
                        h[(3 + r, col)] = v;
                    }
                }
                asm.add_hessian(m, nn, &h, &d[m], &d[nn]);
            }
        }
    }
    // a ghost's director is `T d_s`: its director force goes to the source as `T G_g`
    let ghosts = geo.ghosts();
    for g in n..g_dir.len() {
        let (s, im) = ghosts.of(g);
        let folded = im.matrix * g_dir[g];
        g_dir[s] += folded;
    }
    for m in 0..n {
        asm.add_rotation_diagonal(m, g_dir[m].dot(&d[m]));
    }
}
