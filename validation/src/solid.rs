//! The 3-D continuum solid ([`shellsph::solid`]) on the strips of BENCHMARKS.md 1.1 and
//! 1.6 and on a thick cantilever block against beam theory: the reference the shell's
//! cost is measured against (example `shell_vs_solid`).

use std::f64::consts::PI;
use std::ops::ControlFlow;
use std::time::Instant;

use nalgebra::Vector3;
use shellsph::error::Result;
use shellsph::model::{Constraint, Load, TimeFunction};
use shellsph::model::{Dofs, Particles};
use shellsph::shell::SaintVenantKirchhoff;
use shellsph::solid::{RelaxParams, Solid, SolidBuilder, solid_plate_with_counts};
use shellsph::solve::{SolidNewton, SolidNewtonParams, SolidNewtonReport};

/// One solid run: the measured value next to its reference and what it cost.
#[derive(Debug, Clone, PartialEq)]
pub struct SolidRun {
    /// Case name.
    pub case: &'static str,
    /// Particle layers through the thickness.
    pub layers: usize,
    /// Measured value (tip deflection \[m\] or frequency \[Hz\]).
    pub measured: f64,
    /// Reference value.
    pub reference: f64,
    /// Particles.
    pub particles: usize,
    /// Steps (relaxation or time steps).
    pub steps: u64,
    /// Time step used \[s\] (dynamic) or its largest value (relaxation: the critical one
    /// times 0.9).
    pub time_step: f64,
    /// Measured critical time step \[s\].
    pub critical_time_step: f64,
    /// A-priori `dp_min / c_p` \[s\].
    pub estimated_critical_time_step: f64,
    /// Wall time of build and solve \[s\].
    pub wall_s: f64,
    /// Bytes held by the solid.
    pub memory_bytes: usize,
}

impl SolidRun {
    /// `(measured - reference) / |reference|`.
    pub fn rel_error(&self) -> f64 {
        (self.measured - self.reference) / self.reference.abs()
    }
}

/// A clamped strip `l × b × t` with `layers` particle layers and `nx` intervals along
/// the length (`ny` across), material `E`, `ν = 0`, density `rho`, an optional tip line
/// load `p` \[N\] along z, returned with the tip column (middle of the free edge).
#[allow(clippy::too_many_arguments)]
fn strip(
    (l, b, t): (f64, f64, f64),
    (nx, ny, layers): (usize, usize, usize),
    e: f64,
    rho: f64,
    p: f64,
) -> Result<(Solid, Vec<usize>)> {
    let cloud = solid_plate_with_counts(l, b, t, nx, ny, layers)?;
    let tip: Vec<usize> = {
        let mid = cloud.nearest(Vector3::new(l, b / 2.0, 0.0)).unwrap_or(0);
        let y = cloud.positions[mid].y;
        cloud.sets["edge_x1"]
            .indices
            .iter()
            .copied()
            .filter(|&i| (cloud.positions[i].y - y).abs() < 1e-12)
            .collect()
    };
    let mut builder = SolidBuilder::new()
        .material(SaintVenantKirchhoff::new(e, 0.0, rho)?)
        .constraint(Constraint::clamped("edge_x0"));
    if p != 0.0 {
        builder = builder.load(Load::LineForce {
            set: cloud.sets["edge_x1"].clone(),
            force_per_length: Vector3::new(0.0, 0.0, p / b),
            time_function: TimeFunction::Constant,
        });
    }
    Ok((builder.particles(cloud).build()?, tip))
}

fn mean_w(s: &Solid, ids: &[usize]) -> f64 {
    ids.iter().map(|&i| s.displacements()[i].z).sum::<f64>() / ids.len() as f64
}

/// A static tip load `p` on the clamped strip, tip deflection of the tip column's mean
/// against the Timoshenko beam `P L³/(3EI) + P L/(k G A)`, `k = 5/6`, `ν = 0`.
fn static_tip_load(
    case: &'static str,
    dims: (f64, f64, f64),
    counts: (usize, usize, usize),
    e: f64,
    p: f64,
    relax: &RelaxParams,
) -> Result<SolidRun> {
    let (l, b, t) = dims;
    let start = Instant::now();
    let (mut s, tip) = strip(dims, counts, e, 1.0, p)?;
    let report = s.relax(1.0, relax)?;
    let ei = e * b * t * t * t / 12.0;
    let reference = p * l.powi(3) / (3.0 * ei) + p * l / (5.0 / 6.0 * 0.5 * e * b * t);
    Ok(SolidRun {
        case,
        layers: counts.2,
        measured: mean_w(&s, &tip),
        reference,
        particles: s.len(),
        steps: report.steps,
        time_step: relax.max_time_step_factor * s.critical_time_step(),
        critical_time_step: s.critical_time_step(),
        estimated_critical_time_step: s.estimated_critical_time_step(),
        wall_s: start.elapsed().as_secs_f64(),
        memory_bytes: s.memory_bytes(),
    })
}

/// A thick cantilever block `1 × 0.1 × 0.1` (E = 1e6, ν = 0) with `layers` layers
/// through the thickness and the same spacing along the length, under a tip load
/// `P = 1e-3 · 3EI/L³` (a tip deflection of 1e-3 L): tip deflection against the
/// Timoshenko beam.
pub fn solid_cantilever_block(layers: usize) -> Result<SolidRun> {
    let (l, b, t, e) = (1.0, 0.1, 0.1, 1.0e6);
    let ei = e * b * t * t * t / 12.0;
    let nx = 10 * layers;
    static_tip_load(
        "solid_cantilever_block",
        (l, b, t),
        (nx, layers, layers),
        e,
        1e-3 * 3.0 * ei / (l * l * l),
        &RelaxParams::default(),
    )
}

/// BENCHMARKS 1.1 with the small tip load `P = 0.04` of the shell's
/// `cantilever_small_load` (L = 10, b = 1, t = 0.1, E = 1.2e6, ν = 0), in the solid with
/// `layers` layers through the thickness and `nx` × `ny` intervals in the plane,
/// relaxed with `relax`.
pub fn solid_strip_small_load(
    layers: usize,
    nx: usize,
    ny: usize,
    relax: &RelaxParams,
) -> Result<SolidRun> {
    static_tip_load(
        "solid_strip_small_load",
        (10.0, 1.0, 0.1),
        (nx, ny, layers),
        1.2e6,
        0.04,
        relax,
    )
}

/// BENCHMARKS 1.6, the strip of 1.1 with `ρ = 3.1314e-4` plucked in its first mode
/// shape (the shell case's initial velocity), free vibration; frequency from the zero
/// crossings of the tip column's mean deflection, against 10 Hz.
pub fn solid_strip_frequency(layers: usize, nx: usize, ny: usize) -> Result<SolidRun> {
    let (l, b, t, e, rho): (f64, f64, f64, f64, f64) = (10.0, 1.0, 0.1, 1.2e6, 3.1314e-4);
    let beta = 1.875_104_1_f64;
    let ei = e * b * t * t * t / 12.0;
    let reference = (beta / l).powi(2) * (ei / (rho * b * t)).sqrt() / (2.0 * PI);
    let start = Instant::now();
    let (mut s, tip) = strip((l, b, t), (nx, ny, layers), e, rho, 0.0)?;
    let sig = (beta.cosh() + beta.cos()) / (beta.sinh() + beta.sin());
    for i in 0..s.len() {
        let q = beta * s.cloud().positions[i].x / l;
        let phi = (q.cosh() - q.cos()) - sig * (q.sinh() - q.sin());
        s.set_velocity(i, Vector3::new(0.0, 0.0, 1e-3 * phi / 2.0))?;
    }
    let mut crossings = Vec::new();
    let mut prev = 0.0;
    let dt = s.time_step();
    s.run_until(1.5 / reference, |s| {
        let w = mean_w(s, &tip);
        if s.steps() > 1 && (prev > 0.0 && w <= 0.0 || prev < 0.0 && w >= 0.0) {
            crossings.push(s.time() - dt * w / (w - prev));
        }
        prev = w;
        if crossings.len() >= 2 {
            ControlFlow::Break(())
        } else {
            ControlFlow::Continue(())
        }
    })?;
    let f = if crossings.len() >= 2 {
        0.5 / (crossings[1] - crossings[0])
    } else {
        f64::NAN
    };
    Ok(SolidRun {
        case: "solid_strip_frequency",
        layers,
        measured: f,
        reference,
        particles: s.len(),
        steps: s.steps(),
        time_step: dt,
        critical_time_step: s.critical_time_step(),
        estimated_critical_time_step: s.estimated_critical_time_step(),
        wall_s: start.elapsed().as_secs_f64(),
        memory_bytes: s.memory_bytes(),
    })
}

/// A static solid run by Newton ([`SolidNewton`]): the measured value, its reference and
/// the solver's cost.
#[derive(Debug, Clone, PartialEq)]
pub struct SolidStaticRun {
    /// Case and quantity, e.g. `"strip_small_load W_tip"`.
    pub case: String,
    /// Particle layers through the thickness.
    pub layers: usize,
    /// In-plane intervals `nx × ny`.
    pub intervals: (usize, usize),
    /// Measured value.
    pub measured: f64,
    /// Reference value.
    pub reference: f64,
    /// Particles.
    pub particles: usize,
    /// Free DOFs.
    pub dofs: usize,
    /// Nonzeros of the tangent.
    pub nonzeros: usize,
    /// The Newton solve's report (iterations, factorisations, force evaluations).
    pub report: SolidNewtonReport,
    /// Wall time of build, set-up and solve \[s\].
    pub wall_s: f64,
    /// The process's peak resident memory after the run \[B\] (`VmHWM`, `None` off Linux).
    pub peak_memory: Option<f64>,
    /// Measured critical time step of the solid \[s\] (what an explicit run would use).
    pub critical_time_step: f64,
}

impl SolidStaticRun {
    /// `(measured - reference) / |reference|`.
    pub fn rel_error(&self) -> f64 {
        (self.measured - self.reference) / self.reference.abs()
    }
}

/// Newton on `solid` to each of `levels`, `increments` equal increments per level; for
/// each level the `readout` values `(quantity, measured, reference)`.
#[allow(clippy::type_complexity, clippy::too_many_arguments)]
fn newton_levels(
    case: &str,
    solid: &mut Solid,
    layers: usize,
    intervals: (usize, usize),
    levels: &[f64],
    increments: usize,
    start: Instant,
    readout: &dyn Fn(&Solid, usize) -> Vec<(&'static str, f64, f64)>,
) -> Result<Vec<SolidStaticRun>> {
    let mut newton = SolidNewton::new(solid)?;
    let params = SolidNewtonParams {
        increments,
        ..SolidNewtonParams::default()
    };
    let mut out = Vec::new();
    let mut t0 = start;
    for (k, &level) in levels.iter().enumerate() {
        let report = newton.solve(solid, level, &params)?;
        let wall = t0.elapsed().as_secs_f64();
        t0 = Instant::now();
        for (q, m, r) in readout(solid, k) {
            out.push(SolidStaticRun {
                case: format!("{case} {q}@{level}"),
                layers,
                intervals,
                measured: m,
                reference: r,
                particles: solid.len(),
                dofs: newton.dofs(),
                nonzeros: newton.tangent_nonzeros(),
                report: report.clone(),
                wall_s: wall,
                peak_memory: crate::process_memory("VmHWM:"),
                critical_time_step: solid.critical_time_step(),
            });
        }
    }
    Ok(out)
}

fn mean_u(s: &Solid, ids: &[usize]) -> Vector3<f64> {
    ids.iter()
        .map(|&i| s.displacements()[i])
        .sum::<Vector3<f64>>()
        / ids.len() as f64
}

/// BENCHMARKS 1.1 (L = 10, b = 1, t = 0.1, E = 1.2e6, ν = 0) in the solid with `layers`
/// layers and `nx × ny` intervals, solved by Newton: the small tip load `P = 0.04`
/// (tip column's mean `W` against the Timoshenko beam, one increment) when `sze` is
/// false, else Sze 3.1, end shear `P` up to `Pmax = 4` in `increments` increments per
/// level, `-U` and `W` of the tip column's mean at `P/Pmax = 0.25, 0.5, 1` against
/// ABAQUS S4R (Sze et al. 2004, the shell's reference in `strips::sze_end_shear`).
pub fn solid_strip_newton(
    layers: usize,
    nx: usize,
    ny: usize,
    sze: bool,
    increments: usize,
) -> Result<Vec<SolidStaticRun>> {
    let start = Instant::now();
    let (l, b, t, e) = (10.0, 1.0, 0.1, 1.2e6);
    let p = if sze { 4.0 } else { 0.04 };
    let (mut s, tip) = strip((l, b, t), (nx, ny, layers), e, 1.0, p)?;
    if sze {
        let reference = [(0.563, 3.015), (1.604, 4.933), (3.286, 6.698)];
        newton_levels(
            "sze_3_1",
            &mut s,
            layers,
            (nx, ny),
            &[0.25, 0.5, 1.0],
            increments,
            start,
            &|s, k| {
                let u = mean_u(s, &tip);
                vec![
                    ("-U_tip", -u.x, reference[k].0),
                    ("W_tip", u.z, reference[k].1),
                ]
            },
        )
    } else {
        let ei = e * b * t * t * t / 12.0;
        let reference = p * l.powi(3) / (3.0 * ei) + p * l / (5.0 / 6.0 * 0.5 * e * b * t);
        newton_levels(
            "strip_small_load",
            &mut s,
            layers,
            (nx, ny),
            &[1.0],
            1,
            start,
            &|s, _| vec![("W_tip", mean_u(s, &tip).z, reference)],
        )
    }
}

/// The SSSS plate of `plates::ssss_uniform` (a = 1, t/a = 0.02, E = 1e6, ν = 0.3,
/// uniform pressure `q = 1e-4`) in the solid with `layers` layers and `n × n` intervals:
/// every edge column's translation along z fixed (a simple support through the
/// thickness), the in-plane rigid modes held at the centre and at the middle of `x = a`
/// (by symmetry their reactions vanish); `w_centre D/(q a⁴)` of the centre column's mean
/// against the Navier value plus the Mindlin shear term, the shell's reference.
pub fn solid_ssss_plate(layers: usize, n: usize) -> Result<Vec<SolidStaticRun>> {
    let start = Instant::now();
    let (a, t, e, nu, q) = (1.0, 0.02, 1.0e6, 0.3, 1.0e-4);
    let cloud = solid_plate_with_counts(a, a, t, n, n, layers)?;
    let centre: Vec<usize> = cloud.sets["centre"].indices.clone();
    let centre_mid = cloud.sets["centre_mid"].indices.clone();
    let side = cloud.nearest(Vector3::new(a, a / 2.0, 0.0)).unwrap_or(0);
    let mut builder = SolidBuilder::new()
        .material(SaintVenantKirchhoff::new(e, nu, 1.0)?)
        .load(Load::DeadPressure {
            pressure: -q,
            particles: Particles::All,
            time_function: TimeFunction::Constant,
        })
        .constraint(Constraint::new(
            centre_mid,
            Dofs {
                translation: [true, true, false],
                rotation: [false; 3],
            },
        ))
        .constraint(Constraint::new(
            vec![side],
            Dofs {
                translation: [false, true, false],
                rotation: [false; 3],
            },
        ));
    for name in ["edge_x0", "edge_x1", "edge_y0", "edge_y1"] {
        builder = builder.constraint(Constraint::new(
            name,
            Dofs {
                translation: [false, false, true],
                rotation: [false; 3],
            },
        ));
    }
    let mut s = builder.particles(cloud).build()?;
    let shear = 0.073_671_3 * 2.0 * (1.0 + nu) * t * t / (12.0 * (1.0 - nu * nu) * 5.0 / 6.0);
    let reference = 0.004_062_35 + shear;
    let d = e * t.powi(3) / (12.0 * (1.0 - nu * nu));
    newton_levels(
        "plate_ssss_uniform",
        &mut s,
        layers,
        (n, n),
        &[1.0],
        1,
        start,
        &|s, _| {
            let w = -mean_u(s, &centre).z;
            vec![("w D/(q a^4)", w * d / (q * a.powi(4)), reference)]
        },
    )
}
