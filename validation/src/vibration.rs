//! Natural frequencies of square plates: BENCHMARKS.md 1.5 (Ritz values for four edge
//! conditions, ν = 0.3) and NAFEMS FV12 (the free square plate in hertz).
//!
//! The modes come from [`shellsph::solve::natural_modes`]: the tangent stiffness of the
//! defaults about the undeformed plate and the lumped mass of the explicit step, solved by
//! shift-invert subspace iteration. The whole plate is modelled (no symmetry), so the
//! repeated frequencies of the symmetric plates are found as pairs and compared in sorted
//! order with the sorted tables. A free plate's six rigid modes (zero frequency) are left
//! out (and the in-plane rigid modes that simple supports free in the plane leave); any
//! other mode below the first tabulated one is counted, so a spurious
//! low-energy mode of the discretisation shows as an error, not as a skipped value.

use nalgebra::Vector3;

use super::{CaseOptions, Measurement};
use shellsph::error::{Result, ShellError};
use shellsph::model::{Constraint, Load, TimeFunction};
use shellsph::model::{ParticleCloud, rectangle};
use shellsph::solve::{
    ImplicitCost, ModalParams, QuasiStaticParams, Simulation, SimulationBuilder, StaticSolver,
    keep_going, natural_modes, solve,
};

/// Edge conditions of a square plate.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum PlateEdges {
    /// Hard simple support on all four edges (`w` and the rotation about the edge's
    /// normal in the plane held; the rotation about the edge free).
    Ssss,
    /// Clamped on all four edges.
    Cccc,
    /// Clamped along `x = 0`, the other three edges free (a cantilever plate).
    Cfff,
    /// All four edges free.
    Ffff,
}

impl PlateEdges {
    /// All four, in the order of BENCHMARKS.md 1.5.
    pub const ALL: [PlateEdges; 4] = [Self::Ssss, Self::Cccc, Self::Cfff, Self::Ffff];

    /// Short name, e.g. `"SSSS"`.
    pub fn name(self) -> &'static str {
        match self {
            Self::Ssss => "SSSS",
            Self::Cccc => "CCCC",
            Self::Cfff => "CFFF",
            Self::Ffff => "FFFF",
        }
    }

    /// The six lowest frequency parameters `λ = ω a² √(ρ t / D)` \[-\] (ν = 0.3, thin
    /// plate; BENCHMARKS.md 1.5: Ritz upper bounds converged to the digits shown, SSSS
    /// exact `π² (m² + n²)`; FFFF after the three rigid modes of the transverse motion).
    pub fn reference(self) -> [f64; 6] {
        match self {
            Self::Ssss => [19.7392, 49.3480, 49.3480, 78.9568, 98.6960, 98.6960],
            Self::Cccc => [35.9852, 73.3938, 73.3938, 108.2165, 131.5808, 132.2048],
            Self::Cfff => [3.4710, 8.5064, 21.284, 27.199, 30.955, 54.185],
            Self::Ffff => [13.468, 19.596, 24.270, 34.801, 34.801, 61.093],
        }
    }
}

/// NAFEMS FV12, the free square plate (L = 10 m, t = 0.05 m, E = 200 GPa, ν = 0.3,
/// ρ = 8000 kg/m³): its eight lowest non-zero frequencies \[Hz\].
pub const FV12_FREQUENCIES: [f64; 8] = [1.622, 2.360, 2.922, 4.190, 4.190, 7.356, 7.356, 7.668];

/// Frequency parameters below this \[-\] are rigid modes (the lowest tabulated one is 3.47).
const RIGID_LAMBDA: f64 = 0.1;

/// The lowest `count` non-rigid frequency parameters `λ = ω a² √(ρ t / D)` of a square
/// plate of side `a`, thickness `t`, on `n × n` intervals, with the particle count, the
/// subspace iterations and the wall time \[s\].
fn plate_lambdas(
    edges: PlateEdges,
    (a, t, e, nu, rho): (f64, f64, f64, f64, f64),
    n: usize,
    count: usize,
    opts: &CaseOptions,
) -> Result<(Vec<f64>, usize, usize, f64)> {
    let cloud = rectangle(a, a, n, n)?;
    lambdas_of(
        edges,
        (a, t, e, nu, rho),
        cloud,
        GENERATOR_EDGES,
        count,
        opts,
    )
}

/// The edge sets of the `rectangle` generator: `x = 0`, `x = a`, `y = 0`, `y = a`.
const GENERATOR_EDGES: [&str; 4] = ["edge_x0", "edge_x1", "edge_y0", "edge_y1"];

/// [`plate_lambdas`] on the particles `cloud` of the square with the edge sets `names`
/// (`x = 0`, `x = a`, `y = 0`, `y = a`).
fn lambdas_of(
    edges: PlateEdges,
    (a, t, e, nu, rho): (f64, f64, f64, f64, f64),
    cloud: ParticleCloud,
    names: [&str; 4],
    count: usize,
    opts: &CaseOptions,
) -> Result<(Vec<f64>, usize, usize, f64)> {
    let start = std::time::Instant::now();
    let mut sim = plate_model(edges, (t, e, nu, rho), cloud, names, opts, None)?;
    let rigid = 6;
    let found = natural_modes(&mut sim, &ModalParams::new().modes(count + rigid))?;
    let d = e * t.powi(3) / (12.0 * (1.0 - nu * nu));
    let scale = a * a * (rho * t / d).sqrt();
    let lambdas: Vec<f64> = found
        .modes
        .iter()
        .map(|m| m.omega * scale)
        .filter(|&l| l > RIGID_LAMBDA)
        .collect();
    if lambdas.len() < count {
        return Err(ShellError::Geometry(format!(
            "{} plate: {} non-rigid modes among the {} lowest",
            edges.name(),
            lambdas.len(),
            count + rigid
        )));
    }
    Ok((
        lambdas[..count].to_vec(),
        sim.len(),
        found.iterations,
        start.elapsed().as_secs_f64(),
    ))
}

/// The square plate with `edges` on the particles `cloud` whose edge sets are `names`
/// (`x = 0`, `x = a`, `y = 0`, `y = a`), with in-plane edge forces `compression`
/// \[N/m\] if given: `(N_x, N_y)` pressing on the edges across `x` and across `y`.
fn plate_model(
    edges: PlateEdges,
    (t, e, nu, rho): (f64, f64, f64, f64),
    cloud: ParticleCloud,
    names: [&str; 4],
    opts: &CaseOptions,
    compression: Option<(f64, f64)>,
) -> Result<Simulation> {
    let mut b = SimulationBuilder::new()
        .params(opts.params.clone())
        .particles(cloud.clone())
        .thickness(t)
        .material(opts.material(e, nu, rho)?);
    let edge = |name: &str| cloud.indices(name).map(|s| s.to_vec());
    match edges {
        PlateEdges::Ssss => {
            for (name, dir) in [
                (names[0], Vector3::y()),
                (names[1], Vector3::y()),
                (names[2], Vector3::x()),
                (names[3], Vector3::x()),
            ] {
                b = b.constraint(Constraint::simply_supported(
                    edge(name)?,
                    dir,
                    Vector3::z(),
                    [false, false],
                ));
            }
        }
        PlateEdges::Cccc => {
            let mut all: Vec<usize> = names
                .iter()
                .map(|s| edge(s))
                .collect::<Result<Vec<_>>>()?
                .concat();
            all.sort_unstable();
            all.dedup();
            b = b.constraint(Constraint::clamped(all));
        }
        PlateEdges::Cfff => b = b.constraint(Constraint::clamped(edge(names[0])?)),
        PlateEdges::Ffff => {}
    }
    if let Some((nx, ny)) = compression {
        for (name, f) in [
            (names[0], Vector3::new(nx, 0.0, 0.0)),
            (names[1], Vector3::new(-nx, 0.0, 0.0)),
            (names[2], Vector3::new(0.0, ny, 0.0)),
            (names[3], Vector3::new(0.0, -ny, 0.0)),
        ] {
            if f.norm() > 0.0 {
                b = b.load(Load::LineForce {
                    set: cloud.set(name)?.clone(),
                    force_per_length: f,
                    time_function: TimeFunction::Constant,
                });
            }
        }
    }
    b.build()
}

/// The six lowest frequency parameters of the square plate with `edges` on `n × n`
/// intervals (scaled by the refinement), `t/a = 0.01`, against BENCHMARKS.md 1.5.
/// `steps` counts subspace iterations; the wall time of the whole solve is on each row.
pub fn square_plate(edges: PlateEdges, n: usize, opts: &CaseOptions) -> Result<Vec<Measurement>> {
    let n = ((n as f64 * opts.refinement).round() as usize).max(4);
    let (a, t, e, nu, rho) = (1.0, 0.01, 1.0e6, 0.3, 1.0);
    let (lambdas, particles, iterations, wall) =
        plate_lambdas(edges, (a, t, e, nu, rho), n, 6, opts)?;
    Ok(mode_rows(
        edges,
        &lambdas,
        &format!("t/a=0.01, {n} intervals"),
        (particles, iterations, wall),
    ))
}

/// One row per frequency parameter of `lambdas` against [`PlateEdges::reference`], the
/// quantity `lambda_k (what)`.
fn mode_rows(
    edges: PlateEdges,
    lambdas: &[f64],
    what: &str,
    (particles, iterations, wall): (usize, usize, f64),
) -> Vec<Measurement> {
    lambdas
        .iter()
        .zip(edges.reference())
        .enumerate()
        .map(|(k, (&l, r))| Measurement {
            case: format!("plate_{}_modes", edges.name().to_lowercase()),
            quantity: format!("lambda_{} ({what})", k + 1),
            reference: r,
            measured: l,
            particles,
            steps: iterations as u64,
            wall_s: wall,
            stabilisation: 0.0,
            source: "BENCHMARKS 1.5 (Ritz, thin plate)",
            cost: ImplicitCost::default(),
        })
        .collect()
}

/// NAFEMS FV12 on `n × n` intervals (scaled by the refinement): the eight lowest
/// non-zero frequencies \[Hz\] of the free plate against [`FV12_FREQUENCIES`].
pub fn nafems_fv12(n: usize, opts: &CaseOptions) -> Result<Vec<Measurement>> {
    let n = ((n as f64 * opts.refinement).round() as usize).max(4);
    let (a, t, e, nu, rho) = (10.0, 0.05, 200.0e9, 0.3, 8000.0);
    let (lambdas, particles, iterations, wall) =
        plate_lambdas(PlateEdges::Ffff, (a, t, e, nu, rho), n, 8, opts)?;
    let d = e * t.powi(3) / (12.0 * (1.0 - nu * nu));
    let to_hz = 1.0 / (a * a * (rho * t / d).sqrt() * 2.0 * std::f64::consts::PI);
    Ok(lambdas
        .iter()
        .zip(FV12_FREQUENCIES)
        .enumerate()
        .map(|(k, (&l, r))| Measurement {
            case: "nafems_fv12".into(),
            quantity: format!("f_{} [Hz] ({n} intervals)", k + 1),
            reference: r,
            measured: l * to_hz,
            particles,
            steps: iterations as u64,
            wall_s: wall,
            stabilisation: 0.0,
            source: "NAFEMS FV12 (free square plate)",
            cost: ImplicitCost::default(),
        })
        .collect())
}

/// In-plane loading of [`plate_buckling`].
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum InPlane {
    /// `N_x` on the two edges across `x`.
    Uniaxial,
    /// The same `N` on all four edges.
    Biaxial,
}

impl InPlane {
    /// Short name.
    pub fn name(self) -> &'static str {
        match self {
            Self::Uniaxial => "uniaxial",
            Self::Biaxial => "biaxial",
        }
    }
    /// The buckling coefficient `k = N_cr a² / (π² D)` of the simply supported square
    /// thin plate (Timoshenko & Gere §9.2: `k = (m b/a + a/(m b))²` uniaxially, least at
    /// `m = 1`; `k = 2` for equal biaxial compression, `N_cr = π² D (m² + n²)/a²` at
    /// `m = n = 1`).
    pub fn reference(self) -> f64 {
        match self {
            Self::Uniaxial => 4.0,
            Self::Biaxial => 2.0,
        }
    }
}

/// The buckling coefficient `N_cr a²/(π² D)` of the simply supported square plate
/// (`t/a = 0.01`, on `n × n` intervals scaled by the refinement) under `loading`, from two
/// modal solves: the lowest flexural `ω²` about the undeformed plate and about the
/// equilibrium under the edge force `N₀ = D/a²` (Newton). The geometric stiffness of a
/// flat plate's membrane state is linear in `N`, so `ω²(N) = ω²(0) (1 − N/N_cr)` and
/// `N_cr = N₀ ω²(0)/(ω²(0) − ω²(N₀))`: the discrete linearised buckling load. `N₀` is the
/// problem's own scale, about 2.5 % (uniaxial) or 5 % (biaxial) of the answer.
pub fn plate_buckling(loading: InPlane, n: usize, opts: &CaseOptions) -> Result<Vec<Measurement>> {
    let n = ((n as f64 * opts.refinement).round() as usize).max(4);
    let start = std::time::Instant::now();
    let (a, t, e, nu, rho): (f64, f64, f64, f64, f64) = (1.0, 0.01, 1.0e6, 0.3, 1.0);
    let d = e * t.powi(3) / (12.0 * (1.0 - nu * nu));
    let n0 = d / (a * a);
    let ny = if loading == InPlane::Biaxial { n0 } else { 0.0 };
    let cloud = rectangle(a, a, n, n)?;
    let mut sim = plate_model(
        PlateEdges::Ssss,
        (t, e, nu, rho),
        cloud,
        GENERATOR_EDGES,
        opts,
        Some((n0, ny)),
    )?;
    let lowest = |sim: &mut Simulation| -> Result<(f64, usize)> {
        let found = natural_modes(sim, &ModalParams::new().modes(7))?;
        let scale = a.powi(4) * rho * t / d;
        found
            .modes
            .iter()
            .map(|m| m.eigenvalue)
            .find(|&w2| w2 * scale > RIGID_LAMBDA * RIGID_LAMBDA)
            .map(|w2| (w2, found.iterations))
            .ok_or_else(|| ShellError::Geometry("no flexural mode among the seven lowest".into()))
    };
    let (w0, it0) = lowest(&mut sim)?;
    let params = QuasiStaticParams {
        solver: StaticSolver::Newton,
        ..opts.quasi_static.clone()
    };
    let path = solve(&mut sim, &[1.0], &params, keep_going)?;
    let (w1, it1) = lowest(&mut sim)?;
    let ncr = n0 * w0 / (w0 - w1);
    Ok(vec![Measurement {
        case: format!("plate_ssss_buckling_{}", loading.name()),
        quantity: format!("N_cr a^2/(pi^2 D) (t/a=0.01, {n} intervals)"),
        reference: loading.reference(),
        measured: ncr * a * a / (std::f64::consts::PI.powi(2) * d),
        particles: sim.len(),
        steps: (it0 + it1) as u64 + path[0].steps,
        wall_s: start.elapsed().as_secs_f64(),
        stabilisation: 0.0,
        source: "Timoshenko & Gere 9.2 (thin plate)",
        cost: path[0].cost,
    }])
}

/// The six lowest frequency parameters of the square plate with `edges` (`t/a = 0.01`) on
/// each particle layout of [`crate::layouts`] (the clamped plate's layouts of the layout
/// table, at `refinement`), against BENCHMARKS.md 1.5: one row per layout and mode.
pub fn plate_layouts(
    edges: PlateEdges,
    refinement: f64,
    opts: &CaseOptions,
) -> Result<Vec<(crate::layouts::Layout, Vec<Measurement>)>> {
    use crate::layouts::{Layout, cases};
    let case = cases()
        .into_iter()
        .find(|c| c.name == "plate_cccc_uniform")
        .ok_or_else(|| ShellError::Geometry("no plate among the layout cases".into()))?;
    let mut out = Vec::new();
    for layout in Layout::ALL {
        let cloud = case.cloud(layout, refinement)?;
        let (lambdas, particles, iterations, wall) = lambdas_of(
            edges,
            (1.0, 0.01, 1.0e6, 0.3, 1.0),
            cloud,
            ["u0", "u1", "v0", "v1"],
            6,
            opts,
        )?;
        let rows = mode_rows(
            edges,
            &lambdas,
            layout.name(),
            (particles, iterations, wall),
        );
        out.push((layout, rows));
    }
    Ok(out)
}
