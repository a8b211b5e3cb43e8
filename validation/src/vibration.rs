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
use shellsph::model::Constraint;
use shellsph::model::rectangle;
use shellsph::solve::{ImplicitCost, ModalParams, SimulationBuilder, natural_modes};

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
#[allow(clippy::too_many_arguments)]
fn plate_lambdas(
    edges: PlateEdges,
    (a, t, e, nu, rho): (f64, f64, f64, f64, f64),
    n: usize,
    count: usize,
    opts: &CaseOptions,
) -> Result<(Vec<f64>, usize, usize, f64)> {
    let start = std::time::Instant::now();
    let cloud = rectangle(a, a, n, n)?;
    let mut b = SimulationBuilder::new()
        .params(opts.params.clone())
        .particles(cloud.clone())
        .thickness(t)
        .material(opts.material(e, nu, rho)?);
    let edge = |name: &str| cloud.indices(name).map(|s| s.to_vec());
    match edges {
        PlateEdges::Ssss => {
            for (name, dir) in [
                ("edge_x0", Vector3::y()),
                ("edge_x1", Vector3::y()),
                ("edge_y0", Vector3::x()),
                ("edge_y1", Vector3::x()),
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
            let mut all: Vec<usize> = ["edge_x0", "edge_x1", "edge_y0", "edge_y1"]
                .iter()
                .map(|s| edge(s))
                .collect::<Result<Vec<_>>>()?
                .concat();
            all.sort_unstable();
            all.dedup();
            b = b.constraint(Constraint::clamped(all));
        }
        PlateEdges::Cfff => b = b.constraint(Constraint::clamped(edge("edge_x0")?)),
        PlateEdges::Ffff => {}
    }
    let mut sim = b.build()?;
    // room for up to six rigid modes (a free plate; in-plane ones wherever the edges
    // leave the in-plane motion free), told apart by their frequency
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

/// The six lowest frequency parameters of the square plate with `edges` on `n × n`
/// intervals (scaled by the refinement), `t/a = 0.01`, against BENCHMARKS.md 1.5.
/// `steps` counts subspace iterations; the wall time of the whole solve is on each row.
pub fn square_plate(edges: PlateEdges, n: usize, opts: &CaseOptions) -> Result<Vec<Measurement>> {
    let n = ((n as f64 * opts.refinement).round() as usize).max(4);
    let (a, t, e, nu, rho) = (1.0, 0.01, 1.0e6, 0.3, 1.0);
    let (lambdas, particles, iterations, wall) =
        plate_lambdas(edges, (a, t, e, nu, rho), n, 6, opts)?;
    Ok(lambdas
        .iter()
        .zip(edges.reference())
        .enumerate()
        .map(|(k, (&l, r))| Measurement {
            case: format!("plate_{}_modes", edges.name().to_lowercase()),
            quantity: format!("lambda_{} (t/a=0.01, {n} intervals)", k + 1),
            reference: r,
            measured: l,
            particles,
            steps: iterations as u64,
            wall_s: wall,
            stabilisation: 0.0,
            source: "BENCHMARKS 1.5 (Ritz, thin plate)",
            cost: ImplicitCost::default(),
        })
        .collect())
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
