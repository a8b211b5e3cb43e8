//! Pre-twisted strips (the MacNeal–Harder twisted beam): a helicoidal mid-surface.

use nalgebra::Vector3;

use super::annulus::{grid_count, intervals, positive};
use super::{ParticleCloud, ParticleSet};
use crate::error::{Result, ShellError};

/// Antiderivative of `√(1 + κ² s²)` in `s`, vanishing at `s = 0`.
fn helicoid_width_integral(kappa: f64, s: f64) -> f64 {
    if kappa == 0.0 {
        return s;
    }
    let z = kappa * s;
    0.5 * (s * z.hypot(1.0) + z.asinh() / kappa)
}

/// A twisted strip (helicoid) of `length` \[m\] along `x` and `width` \[m\], its cross-section
/// rotated linearly about `+x` from 0 at `x = 0` to `twist` \[rad\] (any sign, 0 allowed:
/// a flat strip) at `x = length` (the surface is below),
/// on a regular `(x, s)` grid of `n_len × n_width` intervals, i.e.
/// `(n_len + 1)(n_width + 1)` particles.
///
/// Named sets:
/// * `root` (`x = 0`), `tip` (`x = length`): straight edges of length `width`;
/// * `edge_y0` (`s = −w/2`), `edge_y1` (`s = +w/2`): the helical long edges, tributary
///   lengths summing to the exact helix length `length · √(1 + κ² w²/4)`;
/// * `boundary` (all edge particles once), `corners`;
/// * `tip_centre`: the particle at the centre of the tip when `n_width` is even; when
///   `n_width` is odd there is no particle there and the set holds the **two** particles
///   straddling the centre (average them for the centre displacement);
/// * `root_centre`: the same at the root.
///
/// `spacing` is `Spacing::Uniform(sqrt(dx ds))`, the geometric mean of the two intervals
/// `dx = length / n_len`, `ds = width / n_width`: the square root of a cell's parameter
/// area, which is what the builder derives from these particles given as plain arrays
/// (`Spacing::FromNeighbours`, within the helicoid's metric factor `(1 + κ² w²/4)^¼`), as
/// [`super::rectangle`] does on oblong cells (docs/geometry.md §9).
///
/// ```
/// use shellsph::model::twisted_strip;
/// use std::f64::consts::FRAC_PI_2;
/// // MacNeal–Harder twisted beam
/// let c = twisted_strip(12.0, 1.1, FRAC_PI_2, 48, 4)?;
/// let k = c.indices("tip_centre")?[0];
/// assert!((c.positions[k] - nalgebra::Vector3::new(12.0, 0.0, 0.0)).norm() < 1e-12);
/// // at the tip the strip has turned by 90°: the normal is −y
/// assert!((c.normals[k] + nalgebra::Vector3::y()).norm() < 1e-12);
/// # Ok::<(), shellsph::ShellError>(())
/// ```
///
/// **Convention.** The strip has length `L` along `x` and width `w`, centred on the `x`
/// axis. Its cross-section at `x` is the segment `s ∈ [−w/2, w/2]` rotated about `+x` by
/// the angle `κ x` (right-hand rule), `κ = twist / L`, so it lies along `+y` at the root
/// `x = 0` and is rotated by `twist` at the tip `x = L`:
///
/// ```text
/// X(x, s) = (x, s cos κx, s sin κx),     n(x, s) = (−κ s, −sin κx, cos κx) / √(1 + κ² s²)
/// ```
///
/// (`n = X_x × X_s / |X_x × X_s|`; `n = +z` at the centre of the root, but even there the
/// normal tilts by `atan(κ s)` across the width). The surface metric is
/// `dA = √(1 + κ² s²) dx ds`; each particle's area is the exact integral of it over its
/// dual cell,
///
/// ```text
/// A = Δx · [F(s_b) − F(s_a)],     F(s) = ½ (s √(1 + κ² s²) + asinh(κ s) / κ),
/// ```
///
/// so the areas sum to the exact helicoid area `L (F(w/2) − F(−w/2))` to round-off.
///
/// The MacNeal–Harder beam is `twisted_strip(12.0, 1.1, PI / 2.0, n_len, n_width)` (the
/// original uses thickness 0.32), clamped at `root`, loaded at `tip` / `tip_centre`.
pub fn twisted_strip(
    length: f64,
    width: f64,
    twist: f64,
    n_len: usize,
    n_width: usize,
) -> Result<ParticleCloud> {
    positive(length, "strip length [m]")?;
    positive(width, "strip width [m]")?;
    if !twist.is_finite() {
        return Err(ShellError::Geometry(format!(
            "twist angle must be finite, got {twist}"
        )));
    }
    if n_len == 0 || n_width == 0 {
        return Err(ShellError::Geometry(format!(
            "a twisted strip needs at least one interval each way, got \
             n_len = {n_len}, n_width = {n_width}"
        )));
    }
    let total = grid_count(n_len, n_width)?;
    let kappa = twist / length;
    let (dx, ds) = (length / n_len as f64, width / n_width as f64);
    let half = 0.5 * width;
    let x_at = |i: usize| if i == n_len { length } else { i as f64 * dx };
    let s_at = |j: usize| {
        if j == n_width {
            half
        } else {
            -half + j as f64 * ds
        }
    };
    // dual-cell bounds: the same expression from both sides so the areas telescope
    let x_mid = |i: usize| (i as f64 - 0.5) * dx;
    let s_mid = |j: usize| -half + (j as f64 - 0.5) * ds;
    let x_lo = |i: usize| if i == 0 { 0.0 } else { x_mid(i) };
    let x_hi = |i: usize| if i == n_len { length } else { x_mid(i + 1) };
    let s_lo = |j: usize| if j == 0 { -half } else { s_mid(j) };
    let s_hi = |j: usize| if j == n_width { half } else { s_mid(j + 1) };
    let width_part: Vec<f64> = (0..=n_width)
        .map(|j| helicoid_width_integral(kappa, s_hi(j)) - helicoid_width_integral(kappa, s_lo(j)))
        .collect();

    let idx = |i: usize, j: usize| i * (n_width + 1) + j;
    let mut c = ParticleCloud {
        positions: Vec::with_capacity(total),
        normals: Vec::with_capacity(total),
        areas: Vec::with_capacity(total),
        spacing: super::Spacing::Uniform((dx * ds).sqrt()),
        ..Default::default()
    };
    for i in 0..=n_len {
        let x = x_at(i);
        let (sn, cs) = (kappa * x).sin_cos();
        let dxi = x_hi(i) - x_lo(i);
        for (j, &wp) in width_part.iter().enumerate() {
            let s = s_at(j);
            c.positions.push(Vector3::new(x, s * cs, s * sn));
            c.normals
                .push(Vector3::new(-kappa * s, -sn, cs).normalize());
            c.areas.push(dxi * wp);
        }
    }
    let helix = (kappa * half).hypot(1.0);
    let long = |j: usize| {
        let ids = (0..=n_len).map(|i| idx(i, j)).collect();
        let l = (0..=n_len).map(|i| helix * (x_hi(i) - x_lo(i))).collect();
        ParticleSet::edge(ids, l)
    };
    let short = |i: usize| {
        let ids = (0..=n_width).map(|j| idx(i, j)).collect();
        let l = (0..=n_width).map(|j| s_hi(j) - s_lo(j)).collect();
        ParticleSet::edge(ids, l)
    };
    c.insert_set("root", short(0));
    c.insert_set("tip", short(n_len));
    c.insert_set("edge_y0", long(0));
    c.insert_set("edge_y1", long(n_width));
    let mut b: Vec<usize> = (0..c.len())
        .filter(|&k| {
            let (i, j) = (k / (n_width + 1), k % (n_width + 1));
            i == 0 || j == 0 || i == n_len || j == n_width
        })
        .collect();
    b.sort_unstable();
    c.insert_set("boundary", ParticleSet::points(b));
    c.insert_set(
        "corners",
        ParticleSet::points(vec![
            idx(0, 0),
            idx(0, n_width),
            idx(n_len, 0),
            idx(n_len, n_width),
        ]),
    );
    let centre = |i: usize| {
        if n_width.is_multiple_of(2) {
            vec![idx(i, n_width / 2)]
        } else {
            vec![idx(i, n_width / 2), idx(i, n_width / 2 + 1)]
        }
    };
    c.insert_set("tip_centre", ParticleSet::points(centre(n_len)));
    c.insert_set("root_centre", ParticleSet::points(centre(0)));
    Ok(c)
}

/// A twisted strip (see [`twisted_strip`]) with spacing as close as possible to `dp` \[m\]
/// along the length and across the width (at least one interval each way).
pub fn twisted_strip_with_spacing(
    length: f64,
    width: f64,
    twist: f64,
    dp: f64,
) -> Result<ParticleCloud> {
    positive(length, "strip length [m]")?;
    positive(width, "strip width [m]")?;
    positive(dp, "spacing dp [m]")?;
    twisted_strip(
        length,
        width,
        twist,
        intervals(length, dp, 1)?,
        intervals(width, dp, 1)?,
    )
}

#[cfg(test)]
mod tests {
    use super::super::annulus::tests::{check_cloud, edge_length};
    use super::*;
    use std::f64::consts::{FRAC_PI_2, PI};

    fn rel(a: f64, b: f64) -> f64 {
        (a - b).abs() / b.abs()
    }

    /// Helicoid area by composite Gauss–Legendre (independent of the closed form).
    fn area_by_quadrature(l: f64, w: f64, kappa: f64) -> f64 {
        let (g, wt) = (
            [-0.774_596_669_241_483_4, 0.0, 0.774_596_669_241_483_4],
            [5.0 / 9.0, 8.0 / 9.0, 5.0 / 9.0],
        );
        let n = 2000;
        let h = w / n as f64;
        let mut sum = 0.0;
        for k in 0..n {
            let c = -0.5 * w + (k as f64 + 0.5) * h;
            for q in 0..3 {
                let s = c + 0.5 * h * g[q];
                sum += 0.5 * h * wt[q] * (1.0 + (kappa * s).powi(2)).sqrt();
            }
        }
        l * sum
    }

    #[test]
    fn macneal_harder_twisted_beam() {
        let (l, w, tw) = (12.0, 1.1, FRAC_PI_2);
        let kappa = tw / l;
        let c = twisted_strip(l, w, tw, 24, 4).unwrap();
        check_cloud(&c);
        assert_eq!(c.len(), 25 * 5);
        let exact = l * 2.0 * helicoid_width_integral(kappa, 0.5 * w);
        assert!(rel(c.total_area(), exact) < 1e-12);
        assert!(rel(exact, area_by_quadrature(l, w, kappa)) < 1e-12);
        assert!(c.total_area() > l * w);
        for (p, n) in c.positions.iter().zip(&c.normals) {
            // on the helicoid: the angle of (y, z) is κx (or κx + π for s < 0)
            let s = p.y * (kappa * p.x).cos() + p.z * (kappa * p.x).sin();
            let q = Vector3::new(p.x, s * (kappa * p.x).cos(), s * (kappa * p.x).sin());
            assert!((p - q).norm() < 1e-12);
            // normal ⟂ to both tangents, unit
            let xx = Vector3::new(
                1.0,
                -s * kappa * (kappa * p.x).sin(),
                s * kappa * (kappa * p.x).cos(),
            );
            let xs = Vector3::new(0.0, (kappa * p.x).cos(), (kappa * p.x).sin());
            assert!(n.dot(&xx).abs() < 1e-12 && n.dot(&xs).abs() < 1e-12);
            assert!(n.dot(&xx.cross(&xs)) > 0.0);
        }
        assert!(rel(edge_length(&c, "root"), w) < 1e-12);
        assert!(rel(edge_length(&c, "tip"), w) < 1e-12);
        let helix = l * (1.0 + (kappa * 0.5 * w).powi(2)).sqrt();
        assert!(rel(edge_length(&c, "edge_y0"), helix) < 1e-12);
        assert!(rel(edge_length(&c, "edge_y1"), helix) < 1e-12);
        for &k in c.indices("tip").unwrap() {
            let p = c.positions[k];
            assert_eq!(p.x, l);
            assert!(p.y.abs() < 1e-12); // rotated by 90°: the tip lies along z
        }
        let k = c.indices("tip_centre").unwrap();
        assert_eq!(k.len(), 1);
        assert!((c.positions[k[0]] - Vector3::new(l, 0.0, 0.0)).norm() < 1e-12);
        assert!((c.normals[k[0]] + Vector3::y()).norm() < 1e-12);
        // at the root the normal tilts about x across the width: (−κ s, 0, 1)/√(1 + κ²s²)
        for &k in c.indices("root").unwrap() {
            let s = c.positions[k].y;
            let n = Vector3::new(-kappa * s, 0.0, 1.0).normalize();
            assert!((c.normals[k] - n).norm() < 1e-12);
        }
        let k = c.indices("root_centre").unwrap()[0];
        assert!((c.normals[k] - Vector3::z()).norm() < 1e-15);
        assert_eq!(c.set("boundary").unwrap().len(), 2 * 25 + 2 * 3);
    }

    #[test]
    fn odd_width_and_flat_and_negative_twist() {
        let c = twisted_strip(2.0, 1.0, -PI, 8, 3).unwrap();
        check_cloud(&c);
        let k = c.indices("tip_centre").unwrap();
        assert_eq!(k.len(), 2);
        let mid = 0.5 * (c.positions[k[0]] + c.positions[k[1]]);
        assert!((mid - Vector3::new(2.0, 0.0, 0.0)).norm() < 1e-12);
        let kappa = -PI / 2.0;
        assert!(rel(c.total_area(), area_by_quadrature(2.0, 1.0, kappa)) < 1e-12);
        // flat strip = rectangle
        let c = twisted_strip(2.0, 1.0, 0.0, 4, 2).unwrap();
        check_cloud(&c);
        assert!(rel(c.total_area(), 2.0) < 1e-14);
        assert!(c.normals.iter().all(|n| (n - Vector3::z()).norm() < 1e-15));
        let c = twisted_strip_with_spacing(12.0, 1.1, FRAC_PI_2, 0.1).unwrap();
        assert_eq!(c.len(), 121 * 12);
    }

    #[test]
    fn bad_strip_is_an_error() {
        let g = |r: Result<ParticleCloud>| matches!(r, Err(ShellError::Geometry(_)));
        assert!(g(twisted_strip(0.0, 1.0, 1.0, 2, 2)));
        assert!(g(twisted_strip(1.0, -1.0, 1.0, 2, 2)));
        assert!(g(twisted_strip(1.0, 1.0, f64::NAN, 2, 2)));
        assert!(g(twisted_strip(1.0, 1.0, 1.0, 0, 2)));
        assert!(g(twisted_strip(1.0, 1.0, 1.0, 2, 0)));
        assert!(g(twisted_strip(1.0, 1.0, 1.0, usize::MAX, 2)));
        assert!(g(twisted_strip_with_spacing(1.0, 1.0, 1.0, 0.0)));
        assert!(g(twisted_strip_with_spacing(1.0, 1.0, 1.0, 1e-300)));
    }
}
