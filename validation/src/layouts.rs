//! The same shell on different particle layouts (issue 14): does the answer depend on how
//! the particles were laid?
//!
//! Four shells — the Scordelis–Lo roof, the pinched cylinder, a clamped square plate and
//! the pinched hemisphere of `examples/dome.rs` — each on five layouts at comparable
//! particle counts:
//!
//! * [`Layout::Generator`]: the library's generator ([`cylindrical_panel`],
//!   [`rectangle`], [`spherical_sector_uniform`]) with its uniform spacing;
//! * [`Layout::Graded`]: rows whose spacing grows linearly by 1:3 across the surface,
//!   each row evenly divided at (nearly) the row spacing, so cells stay near-square but
//!   rows have different counts;
//! * [`Layout::Stretched`]: a tensor grid three times finer across the rows than along
//!   them (3:1); on the hemisphere the latitude–longitude grid (one count on every ring,
//!   square cells at the equator, 3.2:1 at the hole);
//! * [`Layout::Jittered`]: the near-uniform layout with every interior particle moved by
//!   up to 25 % of the local spacing (a uniform draw in a disc, deterministic), areas
//!   recomputed from the triangulation of the moved particles (a third of each adjacent
//!   triangle);
//! * [`Layout::Mesh`]: an equilateral-triangle mesh (offset rows) read through
//!   [`from_triangles`], the path of a user with a mesher.
//!
//! Except for the generator, every layout goes through the user's path: plain positions,
//! exact surface normals (mesh normals for the mesh import) and areas, and no spacing:
//! the builder derives the per-particle spacing ([`Spacing::FromNeighbours`]; the mesh
//! import gives the mean adjacent edge length per vertex). The models are those of
//! [`super::curved`] and [`super::plates`], built from the layout's boundary rows.

use std::f64::consts::FRAC_PI_2;

use nalgebra::Vector3;

use super::CaseOptions;
use shellsph::error::{Result, ShellError};
use shellsph::model::{Constraint, Dofs};
use shellsph::model::{Load, TimeFunction};
use shellsph::model::{
    ParticleCloud, ParticleSet, Spacing, cylindrical_panel, from_triangles, rectangle,
    spherical_sector_uniform,
};
use shellsph::solve::{Simulation, SimulationBuilder, keep_going, solve};

/// A way of laying particles on a surface (see the module docs).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Layout {
    /// The library's generator, uniform spacing.
    Generator,
    /// Spacing growing 1:3 across the surface.
    Graded,
    /// 3:1 tensor grid (latitude–longitude on the hemisphere).
    Stretched,
    /// 25 % jitter, areas from the triangulation.
    Jittered,
    /// Equilateral triangle mesh through `from_triangles`.
    Mesh,
}

impl Layout {
    /// Every layout, generator first.
    pub const ALL: [Layout; 5] = [
        Layout::Generator,
        Layout::Graded,
        Layout::Stretched,
        Layout::Jittered,
        Layout::Mesh,
    ];
    /// Short name.
    pub fn name(&self) -> &'static str {
        match self {
            Layout::Generator => "generator",
            Layout::Graded => "graded 1:3",
            Layout::Stretched => "stretched 3:1",
            Layout::Jittered => "jittered 25 %",
            Layout::Mesh => "triangle mesh",
        }
    }
}

/// A parametric surface `S(u, v)`, `u, v ∈ [0, 1]`; rows are the lines `v = const`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Surface {
    /// Square plate `[0, a]²` in `z = 0`: `S = (a u, a v, 0)`.
    Plate {
        /// Side \[m\].
        a: f64,
    },
    /// Cylindrical panel `x = L u`, `θ = Θ v`: `S = (x, R sin θ, R cos θ)`.
    Cylinder {
        /// Radius \[m\].
        r: f64,
        /// Length \[m\].
        length: f64,
        /// Opening angle `Θ` \[rad\].
        angle: f64,
    },
    /// Spherical zone `λ = Λ u`, `φ = φ0 + (φ1 − φ0) v` (colatitude `φ`, rows are rings):
    /// `S = R (sin φ cos λ, sin φ sin λ, cos φ)`.
    Sphere {
        /// Radius \[m\].
        r: f64,
        /// First colatitude \[rad\].
        phi0: f64,
        /// Last colatitude \[rad\].
        phi1: f64,
        /// Longitude range `Λ` \[rad\].
        lon: f64,
    },
}

impl Surface {
    /// The point `S(u, v)` \[m\].
    pub fn point(&self, u: f64, v: f64) -> Vector3<f64> {
        match *self {
            Surface::Plate { a } => Vector3::new(a * u, a * v, 0.0),
            Surface::Cylinder { r, length, angle } => {
                let t = angle * v;
                Vector3::new(length * u, r * t.sin(), r * t.cos())
            }
            Surface::Sphere { r, .. } => self.normal(u, v) * r,
        }
    }
    /// The unit normal at `S(u, v)`.
    pub fn normal(&self, u: f64, v: f64) -> Vector3<f64> {
        match *self {
            Surface::Plate { .. } => Vector3::z(),
            Surface::Cylinder { angle, .. } => {
                let t = angle * v;
                Vector3::new(0.0, t.sin(), t.cos())
            }
            Surface::Sphere {
                phi0, phi1, lon, ..
            } => {
                let (p, l) = (phi0 + (phi1 - phi0) * v, lon * u);
                Vector3::new(p.sin() * l.cos(), p.sin() * l.sin(), p.cos())
            }
        }
    }
    /// Area element `|S_u × S_v|` \[m²\].
    pub fn jacobian(&self, v: f64) -> f64 {
        match *self {
            Surface::Plate { a } => a * a,
            Surface::Cylinder { r, length, angle } => length * r * angle,
            Surface::Sphere {
                r, phi0, phi1, lon, ..
            } => r * r * lon * (phi1 - phi0) * (phi0 + (phi1 - phi0) * v).sin(),
        }
    }
    /// Physical length of the row `v = const` \[m\].
    pub fn row_length(&self, v: f64) -> f64 {
        match *self {
            Surface::Plate { a } => a,
            Surface::Cylinder { length, .. } => length,
            Surface::Sphere {
                r, phi0, phi1, lon, ..
            } => r * lon * (phi0 + (phi1 - phi0) * v).sin(),
        }
    }
    /// Physical length across the rows (along `v`) \[m\].
    pub fn across_length(&self) -> f64 {
        match *self {
            Surface::Plate { a } => a,
            Surface::Cylinder { r, angle, .. } => r * angle,
            Surface::Sphere { r, phi0, phi1, .. } => r * (phi1 - phi0),
        }
    }
}

/// Rows of parameter points `(u, v)`, each sorted by `u`, first and last at `u = 0, 1`.
type Rows = Vec<Vec<(f64, f64)>>;

/// `m` row positions in `[0, 1]` whose spacing grows linearly by `ratio` from `v = 0` to
/// `v = 1`, with a row exactly at every `pin`.
fn graded_positions(m: usize, ratio: f64, pins: &[f64]) -> Vec<f64> {
    // N(v) = ∫ dv / s(v), s = 1 + (ratio − 1) v: the normalised row count below v
    let k = ratio - 1.0;
    let big_n = |v: f64| (1.0 + k * v).ln() / k;
    let inv = |n: f64| ((n * k).exp() - 1.0) / k;
    let mut knots = vec![0.0];
    knots.extend(pins.iter().copied().filter(|&p| p > 0.0 && p < 1.0));
    knots.push(1.0);
    let total = big_n(1.0);
    let mut out = vec![0.0];
    for w in knots.windows(2) {
        let (n0, n1) = (big_n(w[0]), big_n(w[1]));
        let intervals = ((m as f64 * (n1 - n0) / total).round() as usize).max(1);
        for i in 1..=intervals {
            out.push(inv(n0 + (n1 - n0) * i as f64 / intervals as f64));
        }
    }
    let last = out.len() - 1;
    out[last] = 1.0;
    out
}

/// `n` intervals evenly over `[0, 1]`.
fn even(n: usize) -> Vec<f64> {
    (0..=n).map(|i| i as f64 / n as f64).collect()
}

/// Round to an even count (at least 2) when `even` is asked for, else at least 1.
fn count(x: f64, even: bool) -> usize {
    if even {
        (2.0 * (x / 2.0).round()).max(2.0) as usize
    } else {
        x.round().max(1.0) as usize
    }
}

/// Deterministic uniform numbers in `[0, 1)` (xorshift64*).
struct Rng(u64);

impl Rng {
    fn next(&mut self) -> f64 {
        let s = &mut self.0;
        *s ^= *s >> 12;
        *s ^= *s << 25;
        *s ^= *s >> 27;
        (s.wrapping_mul(0x2545_F491_4F6C_DD1D) >> 11) as f64 / (1u64 << 53) as f64
    }
}

thread_local! {
    /// The jitter amplitude of [`Layout::Jittered`] (25 % unless set by
    /// [`LayoutCase::cloud_jittered`]).
    static JITTER: std::cell::Cell<f64> = const { std::cell::Cell::new(0.25) };
    /// Where [`Layout::Jittered`] moves its particles ([`JitterZone::All`] unless set by
    /// [`LayoutCase::cloud_jittered_in`]).
    static JITTER_ZONE: std::cell::Cell<JitterZone> = const { std::cell::Cell::new(JitterZone::All) };
}

/// One of the four parameter edges of a layout: the particle sets `u0` (`u = 0`, the
/// row starts), `u1` (`u = 1`, the row ends), `v0` (the first row) and `v1` (the last).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Edge {
    /// `u = 0`.
    U0,
    /// `u = 1`.
    U1,
    /// `v = 0`.
    V0,
    /// `v = 1`.
    V1,
}

/// Which particles a jittered layout moves ([`LayoutCase::cloud_jittered_in`]). Depths
/// count rows (across `v`) and places in a row (along `u`) from an edge: the edge rows
/// and row ends (depth 0) never move, whatever the zone. The same random draws are used
/// in every zone, so a particle that moves is moved by the same amount as in
/// [`JitterZone::All`].
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum JitterZone {
    /// Every particle off the edges (the layout of [`Layout::Jittered`]).
    All,
    /// Only the particles at depth `k` or more from every edge.
    Inside(usize),
    /// Only the particles at depth below `k` from some edge.
    NearEdges(usize),
    /// Only the particles at depth below `k` from the given edge.
    NearEdge(Edge, usize),
}

impl JitterZone {
    /// Whether the particle at place `i` of `n` in row `j` of `m` moves.
    fn contains(self, i: usize, n: usize, j: usize, m: usize) -> bool {
        let depth = |e: Edge| match e {
            Edge::U0 => i,
            Edge::U1 => n - 1 - i,
            Edge::V0 => j,
            Edge::V1 => m - 1 - j,
        };
        let nearest = [Edge::U0, Edge::U1, Edge::V0, Edge::V1]
            .into_iter()
            .map(depth)
            .min()
            .unwrap_or(0);
        match self {
            Self::All => true,
            Self::Inside(k) => nearest >= k,
            Self::NearEdges(k) => nearest < k,
            Self::NearEdge(e, k) => depth(e) < k,
        }
    }
}

/// Rows of a layout on `surface` with about `m` intervals across the rows. `centre` asks
/// for a particle at `(0.5, 0.5)` (even counts, a row at `v = 0.5`).
fn rows(layout: Layout, surface: &Surface, m: usize, centre: bool) -> Rows {
    let across = surface.across_length();
    let row =
        |v: f64, n: usize| -> Vec<(f64, f64)> { even(n).into_iter().map(|u| (u, v)).collect() };
    let pins: &[f64] = if centre { &[0.5] } else { &[] };
    match layout {
        Layout::Generator | Layout::Jittered => {
            // near-uniform: even row spacing, each row divided at the same spacing
            let m = count(m as f64, centre);
            let dv = across / m as f64;
            let mut out: Rows = even(m)
                .into_iter()
                .map(|v| row(v, count(surface.row_length(v) / dv, centre)))
                .collect();
            if layout == Layout::Jittered {
                let (fraction, zone) = (JITTER.with(|j| j.get()), JITTER_ZONE.with(|z| z.get()));
                jitter(&mut out, fraction, zone, centre);
            }
            out
        }
        Layout::Graded => {
            let vs = graded_positions(m, 3.0, pins);
            (0..vs.len())
                .map(|j| {
                    let (a, b) = (vs[j.saturating_sub(1)], vs[(j + 1).min(vs.len() - 1)]);
                    let dv = (b - a)
                        / if j == 0 || j + 1 == vs.len() {
                            1.0
                        } else {
                            2.0
                        };
                    row(
                        vs[j],
                        count(surface.row_length(vs[j]) / (dv * across), centre),
                    )
                })
                .collect()
        }
        Layout::Stretched => {
            let m = count(m as f64, centre);
            let dv = across / m as f64;
            let n = match surface {
                // latitude–longitude: one count, square cells on the longest ring
                Surface::Sphere { .. } => count(surface.row_length(1.0) / dv, centre),
                _ => count(surface.row_length(0.0) / (3.0 * dv), centre),
            };
            even(m).into_iter().map(|v| row(v, n)).collect()
        }
        Layout::Mesh => {
            // offset rows of (near-)equilateral triangles: row spacing √3/2 of the spacing
            let m = if centre {
                4 * ((m as f64 / 4.0).round().max(1.0) as usize)
            } else {
                m.max(1)
            };
            let a = across / m as f64 / (0.75f64).sqrt();
            even(m)
                .into_iter()
                .enumerate()
                .map(|(j, v)| {
                    let n = count(surface.row_length(v) / a, centre);
                    if j % 2 == 0 {
                        row(v, n)
                    } else {
                        let mut r = vec![(0.0, v)];
                        r.extend((0..n).map(|i| ((i as f64 + 0.5) / n as f64, v)));
                        r.push((1.0, v));
                        r
                    }
                })
                .collect()
        }
    }
}

/// Move every interior point of `zone` by up to `fraction` of its local parameter spacing
/// in each direction (a uniform draw in a disc); the boundary rows and row ends stay, and
/// so does the centre `(0.5, 0.5)` when `keep_centre`. Every point draws, in or out of
/// the zone, so a point's move does not depend on the zone.
fn jitter(rows: &mut Rows, fraction: f64, zone: JitterZone, keep_centre: bool) {
    let mut rng = Rng(0x9E37_79B9_7F4A_7C15);
    let m = rows.len();
    let vs: Vec<f64> = rows.iter().map(|r| r[0].1).collect();
    for j in 1..m.saturating_sub(1) {
        let dv = 0.5 * (vs[j + 1] - vs[j - 1]);
        let n = rows[j].len();
        let us: Vec<f64> = rows[j].iter().map(|p| p.0).collect();
        for i in 1..n - 1 {
            let (a, b) = loop {
                let (a, b) = (2.0 * rng.next() - 1.0, 2.0 * rng.next() - 1.0);
                if a * a + b * b <= 1.0 {
                    break (a, b);
                }
            };
            let p = rows[j][i];
            if !zone.contains(i, n, j, m) {
                continue;
            }
            if keep_centre && (p.0 - 0.5).abs() < 1e-12 && (p.1 - 0.5).abs() < 1e-12 {
                continue;
            }
            let du = 0.5 * (us[i + 1] - us[i - 1]);
            rows[j][i] = (p.0 + fraction * a * du, p.1 + fraction * b * dv);
        }
    }
}

/// Triangles between consecutive rows (flattened indices), advancing along the two rows
/// and closing each step with the shorter diagonal in parameter space scaled by `scale`.
fn triangulate(rows: &Rows, scale: (f64, f64)) -> Vec<[usize; 3]> {
    let mut start = vec![0usize];
    for r in rows {
        start.push(start.last().copied().unwrap_or(0) + r.len());
    }
    let d2 = |a: (f64, f64), b: (f64, f64)| {
        let (x, y) = ((a.0 - b.0) * scale.0, (a.1 - b.1) * scale.1);
        x * x + y * y
    };
    let mut tris = Vec::new();
    for j in 0..rows.len() - 1 {
        let (lo, hi) = (&rows[j], &rows[j + 1]);
        let (mut a, mut b) = (0usize, 0usize);
        while a + 1 < lo.len() || b + 1 < hi.len() {
            // advance on the lower row (triangle a, a+1, b) or the upper (a, b+1, b)
            let lower = if a + 1 >= lo.len() {
                false
            } else if b + 1 >= hi.len() {
                true
            } else {
                d2(lo[a + 1], hi[b]) <= d2(lo[a], hi[b + 1])
            };
            if lower {
                tris.push([start[j] + a, start[j] + a + 1, start[j + 1] + b]);
                a += 1;
            } else {
                tris.push([start[j] + a, start[j + 1] + b + 1, start[j + 1] + b]);
                b += 1;
            }
        }
    }
    tris
}

/// Row-strip areas `Δu_i Δv_j |S_u × S_v|` of rows that are each evenly divided.
fn row_areas(rows: &Rows, surface: &Surface) -> Vec<f64> {
    let m = rows.len();
    let mut out = Vec::new();
    for (j, r) in rows.iter().enumerate() {
        let v = r[0].1;
        let dv = 0.5 * (rows[(j + 1).min(m - 1)][0].1 - rows[j.saturating_sub(1)][0].1);
        let n = r.len();
        for i in 0..n {
            let du = 0.5 * (r[(i + 1).min(n - 1)].0 - r[i.saturating_sub(1)].0);
            out.push(du * dv * surface.jacobian(v));
        }
    }
    out
}

/// The particle cloud of `rows` on `surface` with the sets `u0`, `u1` (row ends), `v0`,
/// `v1` (first and last row) and `centre` (the point nearest `S(0.5, 0.5)`).
fn cloud_from_rows(rows: &Rows, surface: &Surface, layout: Layout) -> Result<ParticleCloud> {
    let pts: Vec<(f64, f64)> = rows.iter().flatten().copied().collect();
    let positions: Vec<Vector3<f64>> = pts.iter().map(|p| surface.point(p.0, p.1)).collect();
    let scale = (surface.row_length(0.5), surface.across_length());
    let mut triangles = triangulate(rows, scale);
    // orient every triangle along the surface normal
    for tri in triangles.iter_mut() {
        let [a, b, c] = *tri;
        let n = (positions[b] - positions[a]).cross(&(positions[c] - positions[a]));
        if n.dot(&surface.normal(pts[a].0, pts[a].1)) < 0.0 {
            tri.swap(1, 2);
        }
    }
    let mut c = match layout {
        Layout::Mesh => {
            let v: Vec<[f64; 3]> = positions.iter().map(|p| [p.x, p.y, p.z]).collect();
            from_triangles(&v, &triangles)?
        }
        _ => {
            let normals = pts.iter().map(|p| surface.normal(p.0, p.1)).collect();
            let areas = if layout == Layout::Jittered {
                let mut a = vec![0.0; pts.len()];
                for &tri in &triangles {
                    let [p, q, r] = tri.map(|k| positions[k]);
                    let area = 0.5 * (q - p).cross(&(r - p)).norm();
                    for k in tri {
                        a[k] += area / 3.0;
                    }
                }
                a
            } else {
                row_areas(rows, surface)
            };
            ParticleCloud {
                positions: positions.clone(),
                normals,
                areas,
                spacing: Spacing::FromNeighbours,
                sets: Default::default(),
                triangles,
            }
        }
    };
    let mut start = 0;
    let (mut u0, mut u1) = (Vec::new(), Vec::new());
    for r in rows {
        u0.push(start);
        u1.push(start + r.len() - 1);
        start += r.len();
    }
    let last = rows.len() - 1;
    let first_row: Vec<usize> = (0..rows[0].len()).collect();
    let last_row: Vec<usize> = (start - rows[last].len()..start).collect();
    c.insert_set("u0", ParticleSet::points(u0));
    c.insert_set("u1", ParticleSet::points(u1));
    c.insert_set("v0", ParticleSet::points(first_row));
    c.insert_set("v1", ParticleSet::points(last_row));
    Ok(c)
}

/// Rename a generator's edge sets to `u0`, `u1`, `v0`, `v1`.
fn alias(mut c: ParticleCloud, names: [&str; 4]) -> Result<ParticleCloud> {
    for (new, old) in ["u0", "u1", "v0", "v1"].iter().zip(names) {
        let s = c.set(old)?.clone();
        c.insert_set(*new, s);
    }
    Ok(c)
}

/// One shell of the comparison.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LayoutCase {
    /// Name.
    pub name: &'static str,
    /// Quantity measured.
    pub quantity: &'static str,
    /// External reference (`None`: no published value, only the spread counts).
    pub reference: Option<f64>,
    /// Tolerance against the reference \[-\].
    pub tolerance: f64,
    /// Intervals across the rows at refinement 1.
    pub intervals: usize,
    /// The surface.
    pub surface: Surface,
}

/// The four shells: roof, pinched cylinder, clamped plate, pinched hemisphere.
pub fn cases() -> [LayoutCase; 4] {
    [
        LayoutCase {
            name: "scordelis_lo",
            quantity: "-W_free_edge_mid",
            reference: Some(0.3024),
            tolerance: 0.02,
            intervals: 32,
            surface: Surface::Cylinder {
                r: 25.0,
                length: 25.0,
                angle: 40f64.to_radians(),
            },
        },
        LayoutCase {
            name: "pinched_cylinder",
            quantity: "-W_load_point",
            reference: Some(1.8248e-5),
            tolerance: 0.02,
            // the validation case's stated resolution (2,379 particles)
            intervals: 60,
            surface: Surface::Cylinder {
                r: 300.0,
                length: 300.0,
                angle: FRAC_PI_2,
            },
        },
        LayoutCase {
            name: "plate_cccc_uniform",
            quantity: "w_centre D/(q a^4)",
            reference: Some(0.001_265_32),
            // the validation case's (a closed form)
            tolerance: 0.02,
            intervals: 40,
            surface: Surface::Plate { a: 1.0 },
        },
        LayoutCase {
            name: "dome",
            quantity: "u_x at the outward load",
            reference: None,
            tolerance: 0.0,
            // 36 meridian intervals (about 1,300 particles, the other three shells'
            // count): at 24 (589 particles) the graded layout's coarse end has the
            // spacing of 16 intervals, where the generator itself reads -11 % against
            // 0.094, and the five layouts spread 8.5 %; at 36 / 48 they spread 1.2 /
            // 0.95 % (Newton, the defaults)
            intervals: 36,
            surface: Surface::Sphere {
                r: 10.0,
                phi0: 18f64.to_radians(),
                phi1: FRAC_PI_2,
                lon: FRAC_PI_2,
            },
        },
    ]
}

impl LayoutCase {
    /// The particle cloud of `layout` at `refinement` (a comparable count: every layout is
    /// matched to the generator's particle count within a few per cent).
    pub fn cloud(&self, layout: Layout, refinement: f64) -> Result<ParticleCloud> {
        let m = ((self.intervals as f64 * refinement).round() as usize).max(2);
        let generator = self.generator(m)?;
        if layout == Layout::Generator {
            return Ok(generator);
        }
        let centre = matches!(self.surface, Surface::Plate { .. });
        let target = generator.len() as f64;
        // the resolution across the rows whose particle count is nearest the generator's
        let mut best: Option<(f64, Rows)> = None;
        let lo = (m / 2).max(2);
        for k in lo..=3 * m {
            let r = rows(layout, &self.surface, k, centre);
            let n: usize = r.iter().map(|x| x.len()).sum();
            let miss = (n as f64 / target - 1.0).abs();
            if best.as_ref().is_none_or(|b| miss < b.0) {
                best = Some((miss, r));
            }
            if n as f64 > 1.2 * target {
                break;
            }
        }
        let (_, r) = best.ok_or(ShellError::Geometry("no layout".into()))?;
        cloud_from_rows(&r, &self.surface, layout)
    }

    /// The jittered layout with another amplitude (fraction of the local spacing).
    pub fn cloud_jittered(&self, refinement: f64, fraction: f64) -> Result<ParticleCloud> {
        self.cloud_jittered_in(refinement, fraction, JitterZone::All)
    }

    /// The jittered layout with another amplitude, moving only the particles of `zone`
    /// (the rest stay where the unjittered rows put them; `fraction = 0` gives those rows).
    /// Areas and normals come from the layout's triangulation as for [`Layout::Jittered`].
    pub fn cloud_jittered_in(
        &self,
        refinement: f64,
        fraction: f64,
        zone: JitterZone,
    ) -> Result<ParticleCloud> {
        let old = JITTER.with(|j| j.replace(fraction));
        let old_zone = JITTER_ZONE.with(|z| z.replace(zone));
        let c = self.cloud(Layout::Jittered, refinement);
        JITTER.with(|j| j.set(old));
        JITTER_ZONE.with(|z| z.set(old_zone));
        c
    }

    fn generator(&self, m: usize) -> Result<ParticleCloud> {
        match self.surface {
            Surface::Plate { a } => alias(
                rectangle(a, a, m, m)?,
                ["edge_x0", "edge_x1", "edge_y0", "edge_y1"],
            ),
            Surface::Cylinder { r, length, angle } => {
                let n_ax = ((length / (r * angle / m as f64)).round() as usize).max(1);
                alias(
                    cylindrical_panel(r, length, 0.0, angle, n_ax, m)?,
                    ["edge_axial0", "edge_axial1", "edge_theta0", "edge_theta1"],
                )
            }
            Surface::Sphere {
                r, phi0, phi1, lon, ..
            } => {
                let dp = r * (phi1 - phi0) / m as f64;
                alias(
                    spherical_sector_uniform(r, phi0, phi1, 0.0, lon, dp)?,
                    ["edge_lon0", "edge_lon1", "edge_phi0", "edge_phi1"],
                )
            }
        }
    }

    /// Build and solve the model on `cloud`; returns the measured quantity and the steps.
    pub fn run(&self, cloud: ParticleCloud, opts: &CaseOptions) -> Result<(f64, u64)> {
        let near = |c: &ParticleCloud, p: Vector3<f64>| c.nearest(p).unwrap_or(0);
        let sym = |c: &ParticleCloud, set: &str, plane: Vector3<f64>| -> Result<Constraint> {
            let ids = c.indices(set)?.to_vec();
            let normals: Vec<_> = ids.iter().map(|&i| c.normals[i]).collect();
            Ok(Constraint::symmetry_per_particle(ids, plane, &normals))
        };
        let mut b = SimulationBuilder::new().params(opts.params.clone());
        let (probe, dir, lambda): (usize, Vector3<f64>, f64);
        match (self.name, self.surface) {
            ("scordelis_lo", _) => {
                probe = near(&cloud, self.surface.point(1.0, 1.0));
                (dir, lambda) = (-Vector3::z(), crate::curved::ROOF_LOAD_FACTOR);
                b = b
                    .thickness(0.25)
                    .material(opts.material(4.32e8, 0.0, 1.0)?)
                    .constraint(Constraint::rigid_diaphragm(
                        cloud.indices("u0")?.to_vec(),
                        Vector3::x(),
                    ))
                    .constraint(sym(&cloud, "u1", Vector3::x())?)
                    .constraint(Constraint::symmetry(
                        cloud.indices("v0")?.to_vec(),
                        Vector3::y(),
                        Vector3::z(),
                    ))
                    .load(Load::SurfaceTraction {
                        traction: Vector3::new(0.0, 0.0, -90.0),
                        particles: shellsph::model::Particles::All,
                        time_function: TimeFunction::Constant,
                    });
            }
            ("pinched_cylinder", _) => {
                probe = near(&cloud, self.surface.point(1.0, 0.0));
                (dir, lambda) = (-Vector3::z(), 1.0);
                b = b
                    .thickness(3.0)
                    .material(opts.material(3.0e6, 0.3, 1.0)?)
                    .constraint(Constraint::rigid_diaphragm(
                        cloud.indices("u0")?.to_vec(),
                        Vector3::x(),
                    ))
                    .constraint(sym(&cloud, "u1", Vector3::x())?)
                    .constraint(Constraint::symmetry(
                        cloud.indices("v0")?.to_vec(),
                        Vector3::y(),
                        Vector3::z(),
                    ))
                    .constraint(Constraint::symmetry(
                        cloud.indices("v1")?.to_vec(),
                        Vector3::z(),
                        Vector3::y(),
                    ))
                    .load(Load::PointForce {
                        particle: probe,
                        force: Vector3::new(0.0, 0.0, -0.25),
                        time_function: TimeFunction::Constant,
                    });
            }
            ("plate_cccc_uniform", _) => {
                probe = near(&cloud, self.surface.point(0.5, 0.5));
                // w D/(q a^4) with q = 1e-4, D = E t^3 / (12 (1 - nu^2)), a = 1
                let d = 1.0e6 * 0.01f64.powi(3) / (12.0 * (1.0 - 0.09));
                (dir, lambda) = (-Vector3::z() * (d / 1.0e-4), 1.0);
                let mut edge: Vec<usize> = ["u0", "u1", "v0", "v1"]
                    .iter()
                    .map(|s| cloud.indices(s).map(|x| x.to_vec()))
                    .collect::<Result<Vec<_>>>()?
                    .concat();
                edge.sort_unstable();
                edge.dedup();
                b = b
                    .thickness(0.01)
                    .material(opts.material(1.0e6, 0.3, 1.0)?)
                    .constraint(Constraint::clamped(edge))
                    .load(Load::DeadPressure {
                        pressure: -1.0e-4,
                        particles: shellsph::model::Particles::All,
                        time_function: TimeFunction::Constant,
                    });
            }
            ("dome", _) => {
                let (a, bb) = (
                    near(&cloud, self.surface.point(0.0, 1.0)),
                    near(&cloud, self.surface.point(1.0, 1.0)),
                );
                probe = a;
                // F = 2 (F/2 per corner) scaled to a linear load level
                (dir, lambda) = (Vector3::x(), 0.02);
                let top = cloud.indices("v0")?;
                let fix_z = top[top.len() / 2];
                b = b
                    .thickness(0.04)
                    .material(opts.material(6.825e7, 0.3, 1.0)?)
                    .constraint(sym(&cloud, "u0", Vector3::y())?)
                    .constraint(sym(&cloud, "u1", Vector3::x())?)
                    .constraint(Constraint::new(
                        vec![fix_z],
                        Dofs {
                            translation: [false, false, true],
                            rotation: [false; 3],
                        },
                    ))
                    .load(Load::PointForce {
                        particle: a,
                        force: Vector3::new(1.0, 0.0, 0.0),
                        time_function: TimeFunction::Constant,
                    })
                    .load(Load::PointForce {
                        particle: bb,
                        force: Vector3::new(0.0, -1.0, 0.0),
                        time_function: TimeFunction::Constant,
                    });
            }
            _ => return Err(ShellError::Geometry(format!("unknown case {}", self.name))),
        }
        let mut sim: Simulation = b.particles(cloud).build()?;
        let path = solve(&mut sim, &[lambda], &opts.quasi_static, keep_going)?;
        // point-loaded cases read the displacement conjugate to the load
        let u = if matches!(self.name, "pinched_cylinder" | "dome") {
            crate::load_point_displacement(&sim, probe, opts)
        } else {
            sim.displacement(probe)?
        };
        Ok((u.dot(&dir) / lambda, path[0].steps))
    }
}

/// Integration (divergence) consistency of the corrected gradient on a flat cloud: the
/// force a *constant* stress puts on an interior particle `j`,
///
/// `e_j = Σ_{i ∈ N(j)} V0_i V0_j g_ij − V0_j σ_j`,  `σ_j = Σ_{i ∈ N(j)} V0_i g_ji`,
///
/// which the continuum says is zero (the linear patch test of the symmetric form). It is
/// zero to round-off on point-symmetric neighbourhoods (regular and tensor grids) and not
/// on irregular ones. Returns the mean and largest `|e_j|` over the particles whose
/// neighbours' neighbourhoods do not reach the sets `u0`, `u1`, `v0`, `v1`, in units of
/// the mean magnitude of one term `V0_i V0_j |g_ij|` of the sum. Default solver set-up,
/// frames of a flat sheet (all alike).
pub fn divergence_residual(cloud: &ParticleCloud) -> Result<(f64, f64)> {
    divergence_residual_with(cloud, &shellsph::solve::SolverParams::new(), 2)
}

/// [`divergence_residual`] with other solver parameters (e.g. the integration-consistency
/// correction off, `SolverParams::consistency = false`) over the particles more than
/// `rings` neighbour rings away from the sets `u0`, `u1`, `v0`, `v1` (`rings = 2`: the
/// particles whose neighbours' neighbourhoods do not reach them; `1`: whose own
/// neighbourhoods do not).
pub fn divergence_residual_with(
    cloud: &ParticleCloud,
    params: &shellsph::solve::SolverParams,
    rings: usize,
) -> Result<(f64, f64)> {
    let sim = SimulationBuilder::new()
        .params(params.clone())
        .particles(cloud.clone())
        .thickness(0.01)
        .material(CaseOptions::new().material(1.0e6, 0.3, 1.0)?)
        .build()?;
    let g = sim.reference();
    let nb = &g.neighbours;
    let mut boundary = vec![false; cloud.len()];
    for s in ["u0", "u1", "v0", "v1"] {
        for &i in cloud.indices(s)? {
            boundary[i] = true;
        }
    }
    // the particles within `rings` neighbour rings of the boundary sets
    let mut near = boundary;
    for _ in 0..rings {
        near = (0..cloud.len())
            .map(|k| near[k] || nb.of(k).iter().any(|&i| near[i as usize]))
            .collect();
    }
    let (mut sum, mut worst, mut count) = (0.0, 0.0f64, 0usize);
    for (j, &close) in near.iter().enumerate() {
        if close {
            continue;
        }
        let (mut e, mut terms) = (nalgebra::Vector2::zeros(), 0.0);
        for p in nb.range(j) {
            let i = nb.index[p] as usize;
            let rev = nalgebra::Vector2::new(nb.grad_rev[p][0], nb.grad_rev[p][1]) * g.area[i];
            terms += rev.norm();
            e += rev - nalgebra::Vector2::new(nb.grad[p][0], nb.grad[p][1]) * g.area[j];
        }
        let rel = e.norm() / (terms / nb.range(j).len().max(1) as f64);
        sum += rel;
        worst = worst.max(rel);
        count += 1;
    }
    if count == 0 {
        return Err(ShellError::Geometry("no interior particle".into()));
    }
    Ok((sum / count as f64, worst))
}
