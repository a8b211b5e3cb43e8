//! Published benchmark cases, ready to run: the same definitions serve the validation
//! tests, the `validate` example and the accuracy/cost sweep.
//!
//! Each case builds its model from geometry, material, constraints and loads only, runs
//! it (quasi-static or dynamic) and returns [`Measurement`]s: the measured value next to
//! the external reference from `BENCHMARKS.md`. A reference value is only ever compared
//! against, never fed to the solver.

use std::time::Instant;

use shellsph::error::Result;
use shellsph::shell::SaintVenantKirchhoff;
use shellsph::solve::ImplicitCost;
use shellsph::solve::QuasiStaticParams;
use shellsph::solve::SolverParams;

pub mod curved;
pub mod layouts;
pub mod plates;
pub mod solid;
pub mod strips;
pub mod unseen;
pub mod vibration;

/// Options shared by all cases: resolution and numerical choices.
#[derive(Debug, Clone, PartialEq)]
pub struct CaseOptions {
    /// Resolution factor [-]: `1` is the case's validated default, `2` halves the spacing.
    pub refinement: f64,
    /// Solver parameters (kernel, h/dp, Gauss points, force form, stabilisation, ...):
    /// [`SolverParams::new`], the builder's defaults.
    pub params: SolverParams,
    /// Quasi-static solver parameters.
    pub quasi_static: QuasiStaticParams,
    /// Point-loaded cases with symmetry (pinched cylinder, Sze 3.7, the centrally loaded
    /// clamped plate of [`unseen::clamped_plate_point_load`]) give their symmetry edges
    /// as mirror planes ([`shellsph::solve::SimulationBuilder::symmetry_plane`]) instead
    /// of boundary conditions. Under the default
    /// [`shellsph::solve::BoundarySymmetry::Mirror`] the builder makes the same model from
    /// the boundary conditions (to round-off), so the option matters only with
    /// [`shellsph::solve::BoundarySymmetry::Condition`] in [`Self::params`]. Default
    /// `false`.
    pub mirror_planes: bool,
    /// Point-loaded cases read the nodal displacement of the loaded particle even under
    /// a consistent point load (default `false`: the displacement conjugate to the load,
    /// [`shellsph::solve::Simulation::point_load_displacement`]).
    pub nodal_readout: bool,
    /// Factor \[-\] on every case's transverse shear correction factor `k = 5/6`
    /// ([`SaintVenantKirchhoff::shear_factor`]). Default `1`. A diagnostic, not a method
    /// option: comparing `1` with `4` separates the part of a deflection that scales with
    /// the shear compliance `1/k` (the Reissner–Mindlin shear deflection, physical or
    /// discrete) from the rest, and extrapolating in `1/k` gives the thin-shell (Kirchhoff)
    /// limit of the same discretisation (docs/theory.md §7).
    pub shear_factor_scale: f64,
}

/// The displacement a point-loaded case reads at the loaded particle `i`: the one
/// work-conjugate to the load ([`shellsph::solve::Simulation::point_load_displacement`]), or the particle's
/// own with [`CaseOptions::nodal_readout`]; NaN if it cannot be read.
pub fn load_point_displacement(
    sim: &shellsph::solve::Simulation,
    i: usize,
    opts: &CaseOptions,
) -> nalgebra::Vector3<f64> {
    let u = if opts.nodal_readout {
        sim.displacement(i)
    } else {
        sim.point_load_displacement(i)
    };
    u.unwrap_or_else(|_| nalgebra::Vector3::repeat(f64::NAN))
}

impl Default for CaseOptions {
    fn default() -> Self {
        Self::new()
    }
}

impl CaseOptions {
    /// Validated defaults: refinement 1 and the builder's defaults.
    pub fn new() -> Self {
        Self {
            refinement: 1.0,
            params: SolverParams::new(),
            quasi_static: QuasiStaticParams::new(),
            mirror_planes: false,
            nodal_readout: false,
            shear_factor_scale: 1.0,
        }
    }
    /// The isotropic material of a case: Young's modulus `e` \[Pa\], Poisson's ratio `nu`
    /// \[-\], density `rho` \[kg/m³\], shear factor `5/6 ×` [`Self::shear_factor_scale`].
    pub fn material(&self, e: f64, nu: f64, rho: f64) -> Result<SaintVenantKirchhoff> {
        SaintVenantKirchhoff::builder()
            .youngs_modulus(e)
            .poisson_ratio(nu)
            .density(rho)
            .shear_factor(5.0 / 6.0 * self.shear_factor_scale)
            .build()
    }
    /// The same options at another refinement.
    pub fn refined(&self, refinement: f64) -> Self {
        Self {
            refinement,
            ..self.clone()
        }
    }
}

/// A path inside the workspace root (the folder holding `docs/`, `scenes/` and
/// `target/`), wherever the calling example is run from: the documents the examples
/// write and the scene files they read belong to the workspace, not to the folder
/// `cargo run` was started in. `relative` is joined with `/` (e.g. `"docs/validation.md"`);
/// `""` gives the root itself.
pub fn workspace_path(relative: &str) -> String {
    let root = concat!(env!("CARGO_MANIFEST_DIR"), "/..");
    if relative.is_empty() {
        root.to_owned()
    } else {
        format!("{root}/{relative}")
    }
}

/// Replace the block between the markers `begin` and `end` of docs/validation.md (the
/// workspace's, [`workspace_path`]) by `block`; without the markers, insert it after the
/// marker `after` (if given and present) or at the end. Returns the path written.
///
/// The examples that measure more than `validate` does (layouts, vibration) write their
/// tables this way; `validate`, which rewrites the file, keeps their blocks.
pub fn write_doc_block(
    begin: &str,
    end: &str,
    after: Option<&str>,
    block: &str,
) -> std::io::Result<String> {
    let path = workspace_path("docs/validation.md");
    let old = std::fs::read_to_string(&path).unwrap_or_default();
    let block = block.trim_end();
    let new = match (old.find(begin), old.find(end)) {
        (Some(a), Some(b)) if b > a => {
            format!("{}{}{}", &old[..a], block, &old[b + end.len()..])
        }
        _ => match after.and_then(|m| old.find(m).map(|k| k + m.len())) {
            Some(k) => format!("{}\n\n{}{}", &old[..k], block, &old[k..]),
            None => format!("{}\n{}\n", old.trim_end(), block),
        },
    };
    std::fs::write(&path, new)?;
    Ok(path)
}

/// A memory figure of this process from Linux's `/proc/self/status` \[B\]: `key` is
/// `"VmHWM:"` (the peak resident set so far) or `"VmRSS:"` (the current one); `None`
/// elsewhere. For the cost examples: run one size per process so that the peak belongs
/// to that size.
pub fn process_memory(key: &str) -> Option<f64> {
    let s = std::fs::read_to_string("/proc/self/status").ok()?;
    let line = s.lines().find(|l| l.starts_with(key))?;
    let kb: f64 = line.split_whitespace().nth(1)?.parse().ok()?;
    Some(kb * 1024.0)
}

/// One measured quantity of a case against its reference.
#[derive(Debug, Clone, PartialEq)]
pub struct Measurement {
    /// Case name, e.g. `"sze_3_1_end_shear"`.
    pub case: String,
    /// Quantity, e.g. `"W_tip@P/Pmax=0.5"`.
    pub quantity: String,
    /// External reference value.
    pub reference: f64,
    /// Measured value.
    pub measured: f64,
    /// Number of particles.
    pub particles: usize,
    /// Steps taken for this quantity (the load level or the dynamic run).
    pub steps: u64,
    /// Wall time \[s\] for this quantity (set-up included for the first level).
    pub wall_s: f64,
    /// Energy stored by the stabilisation over the strain energy at the measured state
    /// \[-\] ([`shellsph::solve::Simulation::stabilisation_fraction`]; `0` for a
    /// dynamic run, which is not measured at one state).
    pub stabilisation: f64,
    /// Where the reference comes from.
    pub source: &'static str,
    /// The static solver's work for this quantity (Newton iterations, tangent
    /// evaluations, factorisation time; for relaxation only the residual evaluations,
    /// which equal `steps`; all zero for a dynamic run).
    pub cost: ImplicitCost,
}

impl Measurement {
    /// Relative error `(measured - reference) / |reference|`.
    pub fn rel_error(&self) -> f64 {
        (self.measured - self.reference) / self.reference.abs()
    }
    /// One JSON object (no external serialiser needed).
    pub fn to_json(&self) -> String {
        format!(
            "{{\"case\":\"{}\",\"quantity\":\"{}\",\"reference\":{:e},\"measured\":{:e},\"rel_error\":{:e},\"particles\":{},\"steps\":{},\"wall_s\":{:.3},\"stabilisation\":{:e},\"iterations\":{},\"residual_evaluations\":{},\"tangent_evaluations\":{},\"factorisations\":{},\"factor_s\":{:.3}}}",
            self.case,
            self.quantity,
            self.reference,
            self.measured,
            self.rel_error(),
            self.particles,
            self.steps,
            self.wall_s,
            self.stabilisation,
            self.cost.iterations,
            self.cost.residual_evaluations,
            self.cost.tangent_evaluations,
            self.cost.factorisations,
            self.cost.factor_s
        )
    }
}

/// A named case: a function from options to measurements.
#[derive(Clone, Copy)]
pub struct Case {
    /// Name.
    pub name: &'static str,
    /// What it checks.
    pub description: &'static str,
    /// Runs it.
    pub run: fn(&CaseOptions) -> Result<Vec<Measurement>>,
    /// How it is solved.
    pub kind: CaseKind,
}

/// How a case is solved.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum CaseKind {
    /// Static equilibrium at load levels, by the solver of [`CaseOptions::quasi_static`].
    Static,
    /// An explicit dynamic run.
    Dynamic,
    /// Free vibration by the explicit step; with an implicit solver in
    /// [`CaseOptions::quasi_static`] its frequencies come from the natural modes of the
    /// same discrete model instead ([`shellsph::solve::natural_modes`]), the implicit
    /// counterpart the validation report continues a row with.
    Vibration,
    /// A load–deflection path followed by arc length through limit points (whatever
    /// [`CaseOptions::quasi_static`] says: load control cannot pass them).
    ArcLength,
}

impl CaseKind {
    /// `"dynamic"`, `"arc_length"`, `"modal"` (a vibration case with an implicit solver),
    /// or the name of `solver` for a static case.
    pub fn solver_name(self, solver: shellsph::solve::StaticSolver) -> &'static str {
        match self {
            CaseKind::Static => solver.name(),
            CaseKind::Dynamic => "dynamic",
            CaseKind::Vibration if solver == shellsph::solve::StaticSolver::Relaxation => "dynamic",
            CaseKind::Vibration => "modal",
            CaseKind::ArcLength => "arc_length",
        }
    }
}

impl std::fmt::Debug for Case {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "Case({})", self.name)
    }
}

/// Every case of this module, in the order of BENCHMARKS.md.
pub fn all() -> Vec<Case> {
    vec![
        Case {
            name: "cantilever_small_load",
            description: "1.1 strip, small end shear vs Timoshenko beam",
            run: strips::cantilever_small_load,
            kind: CaseKind::Static,
        },
        Case {
            name: "sze_3_1_end_shear",
            description: "Sze 3.1 cantilever under end shear, large deflection",
            run: strips::sze_end_shear,
            kind: CaseKind::Static,
        },
        Case {
            name: "sze_3_2_roll_up",
            description: "Sze 3.2 cantilever rolled up by an end moment",
            run: strips::sze_roll_up,
            kind: CaseKind::Static,
        },
        Case {
            name: "cantilever_frequency",
            description: "1.6 cantilever strip, first bending frequency",
            run: strips::cantilever_frequency,
            kind: CaseKind::Vibration,
        },
        Case {
            name: "plate_ssss_uniform",
            description: "1.3 SSSS square plate, uniform load",
            run: plates::ssss_uniform,
            kind: CaseKind::Static,
        },
        Case {
            name: "plate_cccc_uniform",
            description: "1.3 CCCC square plate, uniform load",
            run: plates::cccc_uniform,
            kind: CaseKind::Static,
        },
        Case {
            name: "plate_large_deflection",
            description: "1.4 SS square plate, large deflection",
            run: plates::large_deflection,
            kind: CaseKind::Static,
        },
        Case {
            name: "scordelis_lo",
            description: "2.1 Scordelis-Lo roof, quarter model, self-weight",
            run: curved::scordelis_lo,
            kind: CaseKind::Static,
        },
        Case {
            name: "pinched_cylinder",
            description: "2.2 pinched cylinder with end diaphragms, octant",
            run: curved::pinched_cylinder,
            kind: CaseKind::Static,
        },
        Case {
            name: "twisted_beam",
            description: "2.3 MacNeal-Harder twisted beam, t = 0.32, both loads",
            run: curved::twisted_beam,
            kind: CaseKind::Static,
        },
        Case {
            name: "macneal_harder_straight",
            description: "2.4 MacNeal-Harder straight cantilever, three tip loads",
            run: curved::macneal_harder_straight,
            kind: CaseKind::Static,
        },
        Case {
            name: "sze_3_7_pinched_semicylinder",
            description: "2.5 Sze 3.7 pinched semi-cylinder, large deflection",
            run: curved::sze_pinched_semicylinder,
            kind: CaseKind::Static,
        },
        Case {
            name: "hinged_roof_snap_through",
            description: "Sze 2004 hinged cylindrical roof, t = 12.7: arc length through the limit point",
            run: curved::hinged_roof_snap_through,
            kind: CaseKind::ArcLength,
        },
    ]
}

/// Time a closure.
pub(crate) fn timed<T>(f: impl FnOnce() -> Result<T>) -> Result<(T, f64)> {
    let t = Instant::now();
    let v = f()?;
    Ok((v, t.elapsed().as_secs_f64()))
}

/// Richardson extrapolation from three levels at spacings `h1 > h2 > h3` with values
/// `f1, f2, f3`, assuming `f(h) = f∞ + C h^p`: the observed order `p` solves
/// `(f1 − f2)/(f2 − f3) = (h1^p − h2^p)/(h2^p − h3^p)` (bisection on `p ∈ [0.2, 8]`), then
/// `f∞ = f3 − (f2 − f3) h3^p/(h2^p − h3^p)`. `None` when the row is not monotone or the
/// order falls outside that range.
pub fn richardson(h: [f64; 3], f: [f64; 3]) -> Option<(f64, f64)> {
    let (d1, d2) = (f[0] - f[1], f[1] - f[2]);
    if d1 * d2 <= 0.0 {
        return None;
    }
    let q = d1 / d2;
    let g = |p: f64| (h[0].powf(p) - h[1].powf(p)) / (h[1].powf(p) - h[2].powf(p)) - q;
    let (mut lo, mut hi) = (0.2, 8.0);
    if g(lo) * g(hi) > 0.0 {
        return None;
    }
    for _ in 0..100 {
        let mid = 0.5 * (lo + hi);
        if g(lo) * g(mid) <= 0.0 {
            hi = mid;
        } else {
            lo = mid;
        }
    }
    let p = 0.5 * (lo + hi);
    let limit = f[2] - d2 * h[2].powf(p) / (h[1].powf(p) - h[2].powf(p));
    Some((limit, p))
}
