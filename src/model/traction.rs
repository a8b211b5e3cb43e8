//! Line loads through the discrete boundary: the edge weights that make a uniform traction
//! the load of a uniform stress (the traction patch test).
//!
//! A line force `q` \[N/m\] on an edge `Γ_q` has the potential `−∫_{Γ_q} q·u ds`. Its
//! trapezoidal quadrature `f_k = q ℓ_k`, with the edge set's tributary lengths `ℓ_k`, is
//! not what the discretisation balances: a constant membrane stress `P` puts the force
//! `−P b_k` on particle `k`, with `b_k` its discrete boundary vector
//! ([`crate::sph::Neighbours::boundary_vectors`], the nodal quadrature of `∮ φ_k ν ds`),
//! and near a corner `b_k` is not `ℓ_k ν`: on the regular grid of a strip four intervals
//! wide the corner particle of the loaded end has `ν·b = 0.045` against `ℓ = 0.025`, the
//! centre one `0.036` against `0.05`, and the side particle next to the corner `−0.024`,
//! with a tail of about `1e-3` over four more spacings. Under the tributary weights a
//! uniform end traction leaves a zig-zag across the end (±0.7 % of a MacNeal–Harder strip's
//! extension), where the continuum has a uniform stress.
//!
//! [`LineLoadDistribution::Consistent`] (the default) loads the edge as the uniform
//! generalised stress `q ⊗ ν`, whose traction on the edge is `q`, would: with `ν_k` the
//! edge's outward in-plane normal at edge particle `k` (normal to the principal direction
//! of the edge particles among its neighbours),
//!
//! * `f_k = q (ν_k · b_k)` on every particle of the edge;
//! * `f_r = q (ν_k · t_r)(t_r · b_r)` on every boundary particle `r` of another edge that
//!   is nearer the loaded edge than any corner off it (in neighbour hops; half where as
//!   near), with `k` the edge particle it is nearest and `t_r` its own edge's tangent
//!   (normal to the bisector `ν_r` of its angular gap): the part of `b_r` along its own
//!   edge is the corner's, its normal part is its own traction-free edge's.
//!
//! A uniform traction on an edge whose neighbours meet it at right angles is then balanced
//! by the uniform stress exactly, on every layout whose divergence conditions hold
//! ([`crate::sph::consistency`]). The resultant is `q Σ ν·b`, the edge's length as the
//! discretisation measures it: within 0.1 % of the set's tributary length `L` on the ends
//! of a strip, 1 to 4 % short on the long edges of a plate 4 to 12 intervals across. That
//! is the discretisation's, not the load's: with the tributary weights (resultant `q L`) a
//! plate 16 × 4 intervals pulled across its long edges stretches 3.98 % too much on average
//! (its edge rows from −3.7 to +15.6 %), with these exactly. A line moment takes the same
//! weights on the rotational DOFs.
//!
//! The tributary weights are kept where these would not be the boundary's: where the
//! divergence conditions do not reach the edge rows ([`crate::sph::ConsistencyReport::boundary`]
//! false, or the correction off), for a set of one particle or with no other edge particle
//! among a particle's neighbours, for a part of an edge (a boundary particle beside it
//! whose own normal is within 45° of the edge's, [`SAME_EDGE_COSINE`]), for an interior line
//! (`Σ |ν·b|` over the set below half its length), where the discrete length is more than
//! [`MAX_LENGTH_DEFECT`] from `L`. An edge that meets a mirror plane needs no exception:
//! the divergence conditions there are the whole model's, and `b_k` is folded through the
//! mirror particles (so a mirrored half plate pulled at both ends stretches uniformly).

use std::collections::BTreeMap;

use nalgebra::{Matrix3, SymmetricEigen, Vector3};

use crate::error::{Result, ShellError};
use crate::model::ParticleSet;
use crate::shell::ReferenceGeometry;
use crate::sph::consistency::{BOUNDARY_GAP, widest_gap};

/// How a line force or line moment ([`crate::model::Load::LineForce`],
/// [`crate::model::Load::LineMoment`]) is distributed on its edge set.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
#[cfg_attr(
    feature = "serde",
    derive(serde::Serialize, serde::Deserialize),
    serde(rename_all = "snake_case")
)]
#[non_exhaustive]
pub enum LineLoadDistribution {
    /// Through the discrete boundary vectors (module docs): a uniform traction is the load
    /// of a uniform stress. The default.
    #[default]
    Consistent,
    /// The edge set's tributary lengths alone, `f_k = q ℓ_k` (the trapezoidal rule).
    Tributary,
}

/// The edge weights \[m\] of a line load on `set`: particles and the length each stands
/// for (module docs), `f_k = q w_k`. They sum to the edge's discrete length `Σ ν·b`,
/// within [`MAX_LENGTH_DEFECT`] of the set's tributary length, or are the tributary
/// lengths themselves where those are kept. `boundary` holds
/// [`crate::sph::Neighbours::boundary_vectors`] of `geo` (computed once per build). Cost,
/// at build: two breadth-first sweeps over the neighbour graph and one angular-gap scan
/// of every particle per load.
///
/// Errors: a set without tributary lengths, with a length per particle that does not match,
/// or with a negative or non-finite length ([`ShellError::InvalidParameter`],
/// [`ShellError::LengthMismatch`]); a particle index out of range
/// ([`ShellError::NoSuchParticle`]).
pub fn line_load_weights(
    distribution: LineLoadDistribution,
    geo: &ReferenceGeometry,
    boundary: &[Vector3<f64>],
    set: &ParticleSet,
) -> Result<Vec<(u32, f64)>> {
    let n = geo.len();
    let lengths = tributary_lengths(set)?;
    if let Some(&i) = set.indices.iter().find(|&&i| i >= n) {
        return Err(ShellError::NoSuchParticle {
            what: "load",
            particle: i,
            count: n,
        });
    }
    let tributary = || {
        set.indices
            .iter()
            .zip(lengths)
            .map(|(&i, &l)| (i as u32, l))
            .collect()
    };
    // the boundary vectors are the boundary's only where the divergence conditions hold at
    // every particle off it
    let conditioned = geo.neighbours.consistency.is_some_and(|c| c.boundary);
    if distribution == LineLoadDistribution::Tributary || set.len() < 2 || !conditioned {
        return Ok(tributary());
    }
    let total: f64 = lengths.iter().sum();
    let mut on_edge = vec![false; n];
    for &i in &set.indices {
        on_edge[i] = true;
    }
    let nb = &geo.neighbours;
    // the outward in-plane normal at every edge particle
    let mut normal: BTreeMap<usize, Vector3<f64>> = BTreeMap::new();
    for &k in &set.indices {
        if normal.contains_key(&k) {
            continue;
        }
        let x = geo.position[k];
        let mut c = Matrix3::zeros();
        for &j in nb.of(k) {
            let j = j as usize;
            if j < n && on_edge[j] {
                let d = geo.position[j] - x;
                c += d * d.transpose();
            }
        }
        if c.norm() == 0.0 {
            // no other edge particle in reach: not a line of the discretisation
            return Ok(tributary());
        }
        let eig = SymmetricEigen::new(c);
        let t = eig.eigenvectors.column(eig.eigenvalues.imax()).into_owned();
        let nk = geo.normal[k];
        let nu = nk.cross(&(t - nk * nk.dot(&t)));
        let Some(nu) = nu.try_normalize(1e-12) else {
            return Ok(tributary());
        };
        normal.insert(k, if nu.dot(&boundary[k]) < 0.0 { -nu } else { nu });
    }
    // every particle's neighbour hops from the edge (and the edge particle it is reached
    // from) and from the nearest corner of the layout off the edge: a boundary particle's
    // part of a corner's boundary vector belongs to the edge that ends there
    let zone = hops(geo, normal.keys().copied());
    let corners =
        (0..n).filter(|&r| !on_edge[r] && largest_gap(geo, r).is_some_and(|g| g.0 > CORNER_GAP));
    let from_corners = hops(geo, corners);
    let mut weights = Vec::new();
    let mut on_set = 0.0;
    for (r, &(d, k)) in zone.iter().enumerate() {
        if d == usize::MAX {
            continue;
        }
        let b = boundary[r];
        let nu = normal[&k];
        let l = if on_edge[r] {
            let l = nu.dot(&b);
            on_set += l.abs();
            l
        } else {
            if b.norm() <= 1e-9 * geo.area[r].sqrt() {
                continue;
            }
            // off the edge: only a boundary particle of another edge, and of it only the
            // part of `b` along its own edge (its own normal part is that edge's share)
            let Some((_, own)) = largest_gap(geo, r) else {
                continue;
            };
            // nearer another corner: none of it; as near: half
            let part = match from_corners[r].0.cmp(&d) {
                std::cmp::Ordering::Less => continue,
                std::cmp::Ordering::Equal => 0.5,
                std::cmp::Ordering::Greater => 1.0,
            };
            let c = own.dot(&nu);
            if c > SAME_EDGE_COSINE {
                // the loaded edge goes on past the set: a part of an edge
                return Ok(tributary());
            }
            if c < -SAME_EDGE_COSINE {
                // an edge facing the other way (a region narrower than the zone)
                continue;
            }
            part * nu.dot(&(b - own * own.dot(&b)))
        };
        weights.push((r as u32, l));
    }
    let sum: f64 = weights.iter().map(|w| w.1).sum();
    if on_set < 0.5 * total || (sum / total - 1.0).abs() > MAX_LENGTH_DEFECT {
        // an interior line, or one whose boundary vectors are not its length
        return Ok(tributary());
    }
    Ok(weights)
}

/// Cosine above which a boundary particle next to a loaded edge counts as on the same
/// edge (its own normal within 45° of the edge's): the set is then a part of an edge,
/// and its load keeps the tributary weights.
pub const SAME_EDGE_COSINE: f64 = std::f64::consts::FRAC_1_SQRT_2;

/// Largest relative difference between the discrete length of a loaded edge, `Σ ν·b` over
/// its zone, and the sum of its tributary lengths, above which its load keeps the
/// tributary weights: 5 % (measured on regular grids: within 0.1 % on the ends of strips,
/// 1.3 to 4.0 % short on the long edges of plates 4 to 12 intervals across; docs/theory.md
/// §7).
pub const MAX_LENGTH_DEFECT: f64 = 0.05;

/// Gap \[rad\] above which a boundary particle is a corner of the layout: 5π/4 (a
/// straight edge has π, a right-angled corner 3π/2).
pub const CORNER_GAP: f64 = 1.25 * std::f64::consts::PI;

/// Breadth-first neighbour hops from `seeds`: for every particle reached, its hops and the
/// seed it was reached from (real particles only; `(usize::MAX, usize::MAX)` where none).
fn hops(geo: &ReferenceGeometry, seeds: impl Iterator<Item = usize>) -> Vec<(usize, usize)> {
    let n = geo.len();
    let mut seen = vec![(usize::MAX, usize::MAX); n];
    let mut front: Vec<usize> = Vec::new();
    for k in seeds {
        seen[k] = (0, k);
        front.push(k);
    }
    let mut d = 0;
    while !front.is_empty() {
        d += 1;
        let mut next = Vec::new();
        for &k in &front {
            let o = seen[k].1;
            for &r in geo.neighbours.of(k) {
                let r = r as usize;
                if r < n && seen[r].0 == usize::MAX {
                    seen[r] = (d, o);
                    next.push(r);
                }
            }
        }
        front = next;
    }
    seen
}

/// The largest angular gap \[rad\] between the directions of particle `k`'s neighbours in
/// its tangent plane and its bisector, the outward in-plane normal; `None` where the gap
/// is below [`crate::sph::consistency::BOUNDARY_GAP`] (not a boundary particle of the
/// layout).
fn largest_gap(geo: &ReferenceGeometry, k: usize) -> Option<(f64, Vector3<f64>)> {
    let (e1, e2) = (geo.e1[k], geo.e2[k]);
    let x = geo.position[k];
    let mut ang: Vec<f64> = geo
        .neighbours
        .of(k)
        .iter()
        .map(|&j| {
            let d = geo.position[j as usize] - x;
            e2.dot(&d).atan2(e1.dot(&d))
        })
        .collect();
    if ang.len() < 2 {
        return None;
    }
    let (gap, a) = widest_gap(&mut ang);
    (gap > BOUNDARY_GAP).then(|| (gap, e1 * a.cos() + e2 * a.sin()))
}

/// The set's tributary lengths, checked.
fn tributary_lengths(set: &ParticleSet) -> Result<&[f64]> {
    let l = set
        .tributary_lengths
        .as_deref()
        .ok_or(ShellError::InvalidParameter {
            name: "line load set",
            value: f64::NAN,
            reason: "a line load needs an edge set with tributary lengths",
        })?;
    if l.len() != set.indices.len() {
        return Err(ShellError::LengthMismatch {
            field: "tributary_lengths",
            found: l.len(),
            expected: set.indices.len(),
        });
    }
    if let Some(&bad) = l.iter().find(|w| !(w.is_finite() && **w >= 0.0)) {
        return Err(ShellError::InvalidParameter {
            name: "tributary length",
            value: bad,
            reason: "must be finite and >= 0",
        });
    }
    Ok(l)
}
