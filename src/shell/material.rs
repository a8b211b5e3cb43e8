//! Constitutive law: plane-stress Saint Venant–Kirchhoff with transverse shear, and the
//! through-thickness integration that turns it into shell resultants.
//!
//! In the particle's reference frame `{e1, e2, n0}` (indices 1, 2 tangential, 3 normal),
//! with Green–Lagrange strain `E = (FᵀF - I)/2`:
//!
//! * `S_αβ = λ* (E_11 + E_22) δ_αβ + 2μ E_αβ`, `λ* = 2λμ/(λ + 2μ) = Eν/(1 - ν²)`,
//! * `S_α3 = S_3α = 2 k μ E_α3` (transverse shear, `k` = shear correction factor, 5/6),
//! * `S_33 = 0` (plane stress),
//! * stored energy `ψ = λ*/2 (E_11 + E_22)² + μ E_αβ E_αβ + 2kμ (E_13² + E_23²)`,
//! * first Piola–Kirchhoff stress `P = F S`.

use nalgebra::Matrix3;

use crate::error::{Result, ShellError};

/// Plane-stress Saint Venant–Kirchhoff material with transverse shear.
///
/// Made with named constants, so that `E` and `ν` cannot swap silently:
///
/// ```
/// use shellsph::shell::SaintVenantKirchhoff;
/// let steel = SaintVenantKirchhoff::builder()
///     .youngs_modulus(2.1e11) // Pa
///     .poisson_ratio(0.3)
///     .density(7850.0) // kg/m³
///     .build()?;
/// assert_eq!(steel.shear_factor, 5.0 / 6.0);
/// // a forgotten constant is an error, not a default
/// assert!(SaintVenantKirchhoff::builder().youngs_modulus(2.1e11).density(7850.0).build().is_err());
/// # Ok::<(), shellsph::ShellError>(())
/// ```
///
/// With the `serde` feature it (de)serialises by field name (`shear_factor` may be left
/// out: 5/6); a deserialised material is checked by [`Self::validate`] when the simulation
/// is built.
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(
    feature = "serde",
    derive(serde::Serialize, serde::Deserialize),
    serde(deny_unknown_fields)
)]
pub struct SaintVenantKirchhoff {
    /// Young's modulus `E` \[Pa\].
    pub youngs_modulus: f64,
    /// Poisson's ratio `ν` \[-\], in (-1, 0.5).
    pub poisson_ratio: f64,
    /// Mass density `ρ` \[kg/m³\].
    pub density: f64,
    /// Transverse shear correction factor `k` \[-\] (5/6 for a homogeneous section).
    #[cfg_attr(feature = "serde", serde(default = "default_shear_factor"))]
    pub shear_factor: f64,
}

/// The shear correction factor of a homogeneous section, `k = 5/6`.
fn default_shear_factor() -> f64 {
    5.0 / 6.0
}

/// Named constants of a [`SaintVenantKirchhoff`] material, from
/// [`SaintVenantKirchhoff::builder`]; [`Self::build`] checks them.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
#[must_use = "a material builder does nothing until `build()` is called"]
pub struct MaterialBuilder {
    youngs_modulus: Option<f64>,
    poisson_ratio: Option<f64>,
    density: Option<f64>,
    shear_factor: Option<f64>,
}

impl MaterialBuilder {
    /// Young's modulus `E` \[Pa\] (required).
    pub fn youngs_modulus(mut self, e: f64) -> Self {
        self.youngs_modulus = Some(e);
        self
    }
    /// Poisson's ratio `ν` \[-\] in (-1, 0.5) (required).
    pub fn poisson_ratio(mut self, nu: f64) -> Self {
        self.poisson_ratio = Some(nu);
        self
    }
    /// Mass density `ρ` \[kg/m³\] (required).
    pub fn density(mut self, rho: f64) -> Self {
        self.density = Some(rho);
        self
    }
    /// Transverse shear correction factor `k` \[-\] (optional, 5/6).
    pub fn shear_factor(mut self, k: f64) -> Self {
        self.shear_factor = Some(k);
        self
    }
    /// The material.
    ///
    /// # Errors
    /// [`ShellError::InvalidParameter`] naming a constant that was not given, or one that
    /// [`SaintVenantKirchhoff::validate`] rejects.
    pub fn build(self) -> Result<SaintVenantKirchhoff> {
        let need = |v: Option<f64>, name: &'static str| {
            v.ok_or(ShellError::InvalidParameter {
                name,
                value: f64::NAN,
                reason: "must be given",
            })
        };
        let m = SaintVenantKirchhoff {
            youngs_modulus: need(self.youngs_modulus, "youngs_modulus")?,
            poisson_ratio: need(self.poisson_ratio, "poisson_ratio")?,
            density: need(self.density, "density")?,
            shear_factor: self.shear_factor.unwrap_or_else(default_shear_factor),
        };
        m.validate()?;
        Ok(m)
    }
}

impl SaintVenantKirchhoff {
    /// A material from named constants: `SaintVenantKirchhoff::builder()
    /// .youngs_modulus(E).poisson_ratio(ν).density(ρ).build()?`.
    pub fn builder() -> MaterialBuilder {
        MaterialBuilder::default()
    }

    /// A material with `k = 5/6` from `(E [Pa], ν [-], ρ [kg/m³])` in this order; checks
    /// every parameter. [`Self::builder`] names them.
    ///
    /// # Errors
    /// [`ShellError::InvalidParameter`] for a constant [`Self::validate`] rejects.
    pub fn new(youngs_modulus: f64, poisson_ratio: f64, density: f64) -> Result<Self> {
        let m = Self {
            youngs_modulus,
            poisson_ratio,
            density,
            shear_factor: 5.0 / 6.0,
        };
        m.validate()?;
        Ok(m)
    }

    /// This material with the transverse-shear factor of a particle of thickness `t` \[m\]
    /// and smoothing length `h` \[m\] under the shear stabilisation `α` \[-\] of
    /// Lyly, Stenberg & Vihinen (1993): `k_h = k t² / (t² + α h²)`.
    ///
    /// Nodal (one-point) shear of a Reissner–Mindlin shell locks as `t/h → 0`: the
    /// discrete shear energy cannot vanish on a pure bending mode, and a thin cantilever
    /// reads too stiff in proportion to `L/t` (measured −2.3 % at `t/L = 1e-3`, −0.2 % at
    /// `1e-2`). Reducing the shear modulus by `t²/(t² + α h²)` removes the locking while the
    /// model stays consistent: the extra shear flexibility is `O(α h²/L²)` of the bending
    /// deflection, vanishing with refinement. It also lowers the shear frequencies of the
    /// thin shell. `α = 0` gives back `k`. (docs/stability.md, item 9.)
    pub fn shear_stabilised(&self, t: f64, h: f64, alpha: f64) -> Self {
        let t2 = t * t;
        Self {
            shear_factor: self.shear_factor * t2 / (t2 + alpha * h * h),
            ..*self
        }
    }

    /// Check `E > 0`, `-1 < ν < 0.5`, `ρ > 0`, `k > 0`, all finite.
    pub fn validate(&self) -> Result<()> {
        let bad = |name, value, reason| {
            Err(ShellError::InvalidParameter {
                name,
                value,
                reason,
            })
        };
        if !(self.youngs_modulus.is_finite() && self.youngs_modulus > 0.0) {
            return bad(
                "youngs_modulus",
                self.youngs_modulus,
                "must be finite and > 0",
            );
        }
        if !(self.poisson_ratio > -1.0 && self.poisson_ratio < 0.5) {
            return bad("poisson_ratio", self.poisson_ratio, "must lie in (-1, 0.5)");
        }
        if !(self.density.is_finite() && self.density > 0.0) {
            return bad("density", self.density, "must be finite and > 0");
        }
        if !(self.shear_factor.is_finite() && self.shear_factor > 0.0) {
            return bad("shear_factor", self.shear_factor, "must be finite and > 0");
        }
        Ok(())
    }

    /// Shear modulus `μ = E / (2(1 + ν))` \[Pa\].
    pub fn mu(&self) -> f64 {
        self.youngs_modulus / (2.0 * (1.0 + self.poisson_ratio))
    }

    /// Plane-stress Lamé constant `λ* = Eν / (1 - ν²)` \[Pa\].
    pub fn lambda_plane_stress(&self) -> f64 {
        let nu = self.poisson_ratio;
        self.youngs_modulus * nu / (1.0 - nu * nu)
    }

    /// Plate wave speed `c = sqrt(E / (ρ (1 - ν²)))` \[m/s\].
    pub fn wave_speed(&self) -> f64 {
        let nu = self.poisson_ratio;
        (self.youngs_modulus / (self.density * (1.0 - nu * nu))).sqrt()
    }

    /// Bending stiffness `D = E t³ / (12 (1 - ν²))` \[N·m\] for thickness `t` \[m\].
    pub fn bending_stiffness(&self, t: f64) -> f64 {
        let nu = self.poisson_ratio;
        self.youngs_modulus * t * t * t / (12.0 * (1.0 - nu * nu))
    }

    /// Second Piola–Kirchhoff stress `S` and energy density `ψ` \[J/m³\] from `E` (local frame).
    #[inline]
    pub fn second_piola(&self, e: &Matrix3<f64>) -> (Matrix3<f64>, f64) {
        let mu = self.mu();
        let lam = self.lambda_plane_stress();
        let ks = 2.0 * self.shear_factor * mu;
        let tr = e[(0, 0)] + e[(1, 1)];
        let s11 = lam * tr + 2.0 * mu * e[(0, 0)];
        let s22 = lam * tr + 2.0 * mu * e[(1, 1)];
        let s12 = 2.0 * mu * e[(0, 1)];
        let s13 = ks * e[(0, 2)];
        let s23 = ks * e[(1, 2)];
        let psi = 0.5 * lam * tr * tr
            + mu * (e[(0, 0)] * e[(0, 0)] + e[(1, 1)] * e[(1, 1)] + 2.0 * e[(0, 1)] * e[(0, 1)])
            + ks * (e[(0, 2)] * e[(0, 2)] + e[(1, 2)] * e[(1, 2)]);
        (
            Matrix3::new(s11, s12, s13, s12, s22, s23, s13, s23, 0.0),
            psi,
        )
    }

    /// First Piola–Kirchhoff stress `P = F S` and energy density `ψ` from the deformation
    /// gradient `F` (columns: derivatives along the local reference axes).
    #[inline]
    pub fn first_piola(&self, f: &Matrix3<f64>) -> (Matrix3<f64>, f64) {
        let e = 0.5 * (f.transpose() * f - Matrix3::identity());
        let (s, psi) = self.second_piola(&e);
        (f * s, psi)
    }
}

/// Gauss–Legendre points and weights on `[-1, 1]` for `n = 1..=5` points.
///
/// Returns [`ShellError::InvalidParameter`] for other `n`.
pub fn gauss_legendre(n: usize) -> Result<&'static [(f64, f64)]> {
    const G1: [(f64, f64); 1] = [(0.0, 2.0)];
    const G2: [(f64, f64); 2] = [
        (-0.577_350_269_189_625_7, 1.0),
        (0.577_350_269_189_625_7, 1.0),
    ];
    const G3: [(f64, f64); 3] = [
        (-0.774_596_669_241_483_4, 0.555_555_555_555_555_5),
        (0.0, 0.888_888_888_888_888_8),
        (0.774_596_669_241_483_4, 0.555_555_555_555_555_5),
    ];
    const G4: [(f64, f64); 4] = [
        (-0.861_136_311_594_052_6, 0.347_854_845_137_453_9),
        (-0.339_981_043_584_856_3, 0.652_145_154_862_546_1),
        (0.339_981_043_584_856_3, 0.652_145_154_862_546_1),
        (0.861_136_311_594_052_6, 0.347_854_845_137_453_9),
    ];
    const G5: [(f64, f64); 5] = [
        (-0.906_179_845_938_664, 0.236_926_885_056_189_1),
        (-0.538_469_310_105_683_1, 0.478_628_670_499_366_5),
        (0.0, 0.568_888_888_888_888_9),
        (0.538_469_310_105_683_1, 0.478_628_670_499_366_5),
        (0.906_179_845_938_664, 0.236_926_885_056_189_1),
    ];
    match n {
        1 => Ok(&G1),
        2 => Ok(&G2),
        3 => Ok(&G3),
        4 => Ok(&G4),
        5 => Ok(&G5),
        _ => Err(ShellError::InvalidParameter {
            name: "gauss_points",
            value: n as f64,
            reason: "must be 1, 2, 3, 4 or 5",
        }),
    }
}

/// How the resultants are integrated through the thickness `z ∈ [-t/2, t/2]`.
///
/// Selected by [`crate::solve::SolverParams::gauss_points`]: `0` is
/// [`Integration::Exact`], `1..=5` is [`Integration::Gauss`] with that many points.
#[derive(Debug, Clone, Copy, PartialEq)]
#[non_exhaustive]
pub enum Integration {
    /// Closed form, exact for Saint Venant–Kirchhoff (`resultants_exact`, docs/theory.md
    /// §4): the same resultants as 3 (or more) Gauss points to round-off.
    Exact,
    /// Gauss–Legendre rule, points and weights on `[-1, 1]` (`gauss_legendre`).
    Gauss(&'static [(f64, f64)]),
}

impl Integration {
    /// `0` → [`Integration::Exact`], `1..=5` → that Gauss rule; other values are
    /// [`ShellError::InvalidParameter`].
    pub fn from_points(n: usize) -> Result<Self> {
        if n == 0 {
            Ok(Self::Exact)
        } else {
            gauss_legendre(n).map(Self::Gauss)
        }
    }

    /// The resultants of `P(F_m + z F_b)` over the thickness `t` \[m\] with this rule.
    #[inline]
    pub fn resultants(
        &self,
        mat: &SaintVenantKirchhoff,
        fm: &Matrix3<f64>,
        fb: &Matrix3<f64>,
        t: f64,
    ) -> Resultants {
        match self {
            Self::Exact => resultants_exact(mat, fm, fb, t),
            Self::Gauss(rule) => resultants(mat, fm, fb, t, rule),
        }
    }
}

/// Which strain measure the constitutive law is evaluated with.
///
/// Selected by [`crate::solve::SolverParams::kinematics`]; default
/// [`Kinematics::Finite`].
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Hash)]
#[cfg_attr(
    feature = "serde",
    derive(serde::Serialize, serde::Deserialize),
    serde(rename_all = "snake_case")
)]
#[non_exhaustive]
pub enum Kinematics {
    /// Green–Lagrange strain `E = (F̂ᵀF̂ - I)/2`, `P = F̂ S` (Saint Venant–Kirchhoff:
    /// large rotations and displacements, small strains), integrated as selected by
    /// [`Integration`].
    #[default]
    Finite,
    /// Small-deformation strain `ε = sym(Q0ᵀ F̂) - I` with the reference frame
    /// `Q0 = [e1 e2 n0]`, `P = Q0 S` (no quadratic term): agrees with
    /// [`Kinematics::Finite`] to first order in the displacement gradient, not invariant
    /// under finite rotations. Resultants in closed form (`resultants_linear`,
    /// docs/theory.md §4).
    Linear,
}

/// Columns of a 3 × 3 matrix (nalgebra stores column-major).
type Cols = [[f64; 3]; 3];

#[inline(always)]
fn dot3(a: &[f64; 3], b: &[f64; 3]) -> f64 {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
}

/// The five strain components the plane-stress law uses, `[E11, E22, E12, E13, E23]`,
/// of the symmetric part of `XᵀY` (`E33` never enters: `S33 = 0`).
#[inline(always)]
fn sym_product(x: &Cols, y: &Cols) -> [f64; 5] {
    [
        dot3(&x[0], &y[0]),
        dot3(&x[1], &y[1]),
        0.5 * (dot3(&x[0], &y[1]) + dot3(&x[1], &y[0])),
        0.5 * (dot3(&x[0], &y[2]) + dot3(&x[2], &y[0])),
        0.5 * (dot3(&x[1], &y[2]) + dot3(&x[2], &y[1])),
    ]
}

/// `F S + G T` for symmetric `S`, `T` with zero `33` entry, given as
/// `[S11, S22, S12, S13, S23]`.
#[inline(always)]
fn times_stress2(f: &Cols, s: &[f64; 5], g: &Cols, t: &[f64; 5]) -> Matrix3<f64> {
    let mut c = [[0.0f64; 3]; 3];
    for r in 0..3 {
        c[0][r] = f[0][r] * s[0]
            + f[1][r] * s[2]
            + f[2][r] * s[3]
            + (g[0][r] * t[0] + g[1][r] * t[2] + g[2][r] * t[3]);
        c[1][r] = f[0][r] * s[2]
            + f[1][r] * s[1]
            + f[2][r] * s[4]
            + (g[0][r] * t[2] + g[1][r] * t[1] + g[2][r] * t[4]);
        c[2][r] = f[0][r] * s[3] + f[1][r] * s[4] + (g[0][r] * t[3] + g[1][r] * t[4]);
    }
    Matrix3::from_data(nalgebra::ArrayStorage(c))
}

/// Shell resultants in closed form, exact for plane-stress Saint Venant–Kirchhoff.
///
/// With `F(z) = F_m + z F_b` the Green–Lagrange strain is quadratic in `z`,
/// `E(z) = E0 + z E1 + z² E2` with `E0 = (F_mᵀF_m - I)/2`, `E1 = sym(F_mᵀF_b)`,
/// `E2 = F_bᵀF_b/2`; the law is linear, so `S(z) = S0 + z S1 + z² S2` (`S_k = C:E_k`,
/// the plane-stress and transverse-shear law of [`SaintVenantKirchhoff::second_piola`])
/// and `P = F S` is cubic. With the thickness moments `∫dz = t`, `∫z²dz = t³/12`,
/// `∫z⁴dz = t⁵/80` (odd moments vanish):
///
/// * `N = F_m (t S0 + t³/12 S2) + F_b (t³/12 S1)` \[N/m\],
/// * `M = F_m (t³/12 S1) + F_b (t³/12 S0 + t⁵/80 S2)` \[N\],
/// * `Ψ = t ψ(E0) + t³/12 (½ E1:S1 + E0:S2) + t⁵/80 ψ(E2)` \[J/m²\], with `ψ(E) = ½ E:S(E)`.
///
/// Every integrand is a polynomial of degree ≤ 4 in `z`, so this equals the 3-point (and
/// 5-point) Gauss–Legendre result to round-off; 2 points integrate `z⁴` as `t⁵/144`.
#[inline]
pub fn resultants_exact(
    mat: &SaintVenantKirchhoff,
    fm: &Matrix3<f64>,
    fb: &Matrix3<f64>,
    t: f64,
) -> Resultants {
    let mu = mat.mu();
    let lam = mat.lambda_plane_stress();
    let ks = 2.0 * mat.shear_factor * mu;
    let (f, g) = (&fm.data.0, &fb.data.0);
    let mut e0 = sym_product(f, f);
    e0[0] = 0.5 * (e0[0] - 1.0);
    e0[1] = 0.5 * (e0[1] - 1.0);
    for c in &mut e0[2..] {
        *c *= 0.5;
    }
    let e1 = sym_product(f, g);
    let mut e2 = sym_product(g, g);
    for c in &mut e2 {
        *c *= 0.5;
    }
    // S = C:E as [S11, S22, S12, S13, S23]
    let law = |e: &[f64; 5]| {
        let tr = lam * (e[0] + e[1]);
        [
            tr + 2.0 * mu * e[0],
            tr + 2.0 * mu * e[1],
            2.0 * mu * e[2],
            ks * e[3],
            ks * e[4],
        ]
    };
    // E:S with the off-diagonal entries counted twice
    let dot = |e: &[f64; 5], s: &[f64; 5]| {
        e[0] * s[0] + e[1] * s[1] + 2.0 * (e[2] * s[2] + e[3] * s[3] + e[4] * s[4])
    };
    let (s0, s1, s2) = (law(&e0), law(&e1), law(&e2));
    let (m0, m2, m4) = (t, t * t * t / 12.0, t * t * t * t * t / 80.0);
    let comb = |a: f64, x: &[f64; 5], b: f64, y: &[f64; 5]| {
        [
            a * x[0] + b * y[0],
            a * x[1] + b * y[1],
            a * x[2] + b * y[2],
            a * x[3] + b * y[3],
            a * x[4] + b * y[4],
        ]
    };
    let sa = comb(m0, &s0, m2, &s2);
    let sb = s1.map(|c| m2 * c);
    let sc = comb(m2, &s0, m4, &s2);
    let n = times_stress2(f, &sa, g, &sb);
    let m = times_stress2(f, &sb, g, &sc);
    let energy = 0.5 * m0 * dot(&e0, &s0)
        + m2 * (0.5 * dot(&e1, &s1) + dot(&e0, &s2))
        + 0.5 * m4 * dot(&e2, &s2);
    Resultants { n, m, energy }
}

/// `Q S` for symmetric `S` with zero `33` entry, given as `[S11, S22, S12, S13, S23]`.
#[inline(always)]
fn times_stress1(q: &Cols, s: &[f64; 5]) -> Matrix3<f64> {
    let mut c = [[0.0f64; 3]; 3];
    for r in 0..3 {
        c[0][r] = q[0][r] * s[0] + q[1][r] * s[2] + q[2][r] * s[3];
        c[1][r] = q[0][r] * s[2] + q[1][r] * s[1] + q[2][r] * s[4];
        c[2][r] = q[0][r] * s[3] + q[1][r] * s[4];
    }
    Matrix3::from_data(nalgebra::ArrayStorage(c))
}

/// Shell resultants with small-deformation (linear) kinematics, in closed form.
///
/// `q0 = [e1, e2, n0]` are the columns of the particle's reference frame `Q0` (global
/// components). With `F̂(z) = F̂_m + z F̂_b` the engineering strain is
/// `ε(z) = sym(Q0ᵀF̂(z)) - I = ε0 + z ε1`, `ε0 = sym(Q0ᵀF̂_m) - I`, `ε1 = sym(Q0ᵀF̂_b)`;
/// `S(z) = C:ε(z) = S0 + z S1` with the plane-stress and transverse-shear law of
/// [`SaintVenantKirchhoff::second_piola`], stored energy `ψ = ½ ε:S` and
/// `P = ∂ψ/∂F̂ = Q0 S`. Integrated exactly over `z ∈ [-t/2, t/2]`:
///
/// * `N = t Q0 S0` \[N/m\],
/// * `M = t³/12 Q0 S1` \[N\],
/// * `Ψ = t/2 ε0:S0 + t³/24 ε1:S1` \[J/m²\],
///
/// so that `N = ∂Ψ/∂F̂_m`, `M = ∂Ψ/∂F̂_b`, as for [`resultants_exact`], to which this is
/// equal to first order in `F̂_m - Q0` and `F̂_b`.
#[inline]
pub fn resultants_linear(
    mat: &SaintVenantKirchhoff,
    q0: &[[f64; 3]; 3],
    fm: &Matrix3<f64>,
    fb: &Matrix3<f64>,
    t: f64,
) -> Resultants {
    let mu = mat.mu();
    let lam = mat.lambda_plane_stress();
    let ks = 2.0 * mat.shear_factor * mu;
    let (f, g) = (&fm.data.0, &fb.data.0);
    let mut e0 = sym_product(q0, f);
    e0[0] -= 1.0;
    e0[1] -= 1.0;
    let e1 = sym_product(q0, g);
    let law = |e: &[f64; 5], a: f64| {
        let tr = lam * (e[0] + e[1]);
        [
            a * (tr + 2.0 * mu * e[0]),
            a * (tr + 2.0 * mu * e[1]),
            a * (2.0 * mu * e[2]),
            a * (ks * e[3]),
            a * (ks * e[4]),
        ]
    };
    let dot = |e: &[f64; 5], s: &[f64; 5]| {
        e[0] * s[0] + e[1] * s[1] + 2.0 * (e[2] * s[2] + e[3] * s[3] + e[4] * s[4])
    };
    // t S0 and t³/12 S1
    let sa = law(&e0, t);
    let sb = law(&e1, t * t * t / 12.0);
    let n = times_stress1(q0, &sa);
    let m = times_stress1(q0, &sb);
    let energy = 0.5 * (dot(&e0, &sa) + dot(&e1, &sb));
    Resultants { n, m, energy }
}

/// Shell resultants of one particle, all per unit reference area, in the current global
/// basis (rows) against the local reference axes (columns):
/// `N = ∫ P dz` \[N/m\], `M = ∫ z P dz` \[N\], and the stored energy `Ψ = ∫ ψ dz` \[J/m²\].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Resultants {
    /// Force resultant `N = ∫ P(z) dz`.
    pub n: Matrix3<f64>,
    /// Moment resultant `M = ∫ z P(z) dz`.
    pub m: Matrix3<f64>,
    /// Stored energy per unit reference area `Ψ = ∫ ψ(z) dz`.
    pub energy: f64,
}

/// Integrate `P(F_m + z F_b)` through the thickness `t` with the given Gauss rule
/// (points on `[-1, 1]`).
///
/// (With `F` linear in `z`, `P = F S(F)` is cubic in `z`, `z P` quartic and `ψ` quartic:
/// two points integrate `N` exactly, three points are needed for `M` and `Ψ` to be exact
/// to round-off; two points leave an `O((t κ)²)` relative error in `M`, see docs/theory.md.)
#[inline]
pub fn resultants(
    mat: &SaintVenantKirchhoff,
    fm: &Matrix3<f64>,
    fb: &Matrix3<f64>,
    t: f64,
    rule: &[(f64, f64)],
) -> Resultants {
    let mut n = Matrix3::zeros();
    let mut m = Matrix3::zeros();
    let mut energy = 0.0;
    let half = 0.5 * t;
    for &(xi, w) in rule {
        let z = half * xi;
        let wz = half * w;
        let f = fm + fb * z;
        let (p, psi) = mat.first_piola(&f);
        n += p * wz;
        m += p * (wz * z);
        energy += psi * wz;
    }
    Resultants { n, m, energy }
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_relative_eq;

    fn mat() -> SaintVenantKirchhoff {
        SaintVenantKirchhoff::new(2.1e5, 0.3, 7.8e-6).unwrap()
    }

    /// P must be the derivative of ψ with respect to F (finite differences, fenris style).
    #[test]
    fn first_piola_is_energy_derivative() {
        let m = mat();
        let f = Matrix3::new(1.1, 0.2, -0.05, -0.1, 0.93, 0.07, 0.15, -0.08, 1.02);
        let (p, _) = m.first_piola(&f);
        let h = 1e-6;
        for r in 0..3 {
            for c in 0..3 {
                let mut fp = f;
                fp[(r, c)] += h;
                let mut fm = f;
                fm[(r, c)] -= h;
                let fd = (m.first_piola(&fp).1 - m.first_piola(&fm).1) / (2.0 * h);
                assert_relative_eq!(fd, p[(r, c)], max_relative = 1e-6, epsilon = 1e-3);
            }
        }
    }

    #[test]
    fn rigid_rotation_is_stress_free() {
        let m = mat();
        let r = nalgebra::Rotation3::from_scaled_axis(nalgebra::Vector3::new(0.7, -2.1, 1.3));
        let (p, psi) = m.first_piola(r.matrix());
        assert!(p.norm() < 1e-9 && psi.abs() < 1e-12);
    }

    #[test]
    fn uniaxial_plane_stress_modulus() {
        // small stretch e along 1 with free lateral contraction: S11 = E e
        let m = mat();
        let e = 1e-7;
        let nu = m.poisson_ratio;
        let mut strain = Matrix3::zeros();
        strain[(0, 0)] = e;
        strain[(1, 1)] = -nu * e;
        let (s, _) = m.second_piola(&strain);
        assert_relative_eq!(s[(0, 0)], m.youngs_modulus * e, max_relative = 1e-12);
        assert!(s[(1, 1)].abs() < 1e-12 * m.youngs_modulus * e + 1e-20);
    }

    #[test]
    fn bending_moment_matches_plate_theory() {
        // pure small curvature kappa about axis 2: M11 = D kappa, exact with 2 points
        let m = mat();
        let t = 0.1;
        let kappa = 1e-6;
        let fm = Matrix3::identity();
        let mut fb = Matrix3::zeros();
        fb[(0, 0)] = kappa;
        let r = resultants(&m, &fm, &fb, t, gauss_legendre(2).unwrap());
        let d = m.bending_stiffness(t);
        assert_relative_eq!(r.m[(0, 0)], d * kappa, max_relative = 1e-6);
        assert_relative_eq!(
            r.m[(1, 1)],
            m.poisson_ratio * d * kappa,
            max_relative = 1e-6
        );
    }

    /// The closed form equals 3- and 5-point Gauss to round-off, for a general
    /// (non-symmetric, large) deformation and a thick section; 2 points differ.
    #[test]
    fn exact_integration_matches_gauss_three() {
        let m = mat();
        let fm = Matrix3::new(1.1, 0.2, -0.05, -0.1, 0.93, 0.07, 0.15, -0.08, 1.02);
        let fb = Matrix3::new(0.9, -0.4, 0.3, 0.25, 1.3, -0.6, -0.7, 0.45, 0.2);
        let t = 0.3;
        let ex = resultants_exact(&m, &fm, &fb, t);
        for g in [3, 5] {
            let r = resultants(&m, &fm, &fb, t, gauss_legendre(g).unwrap());
            let scale_n = r.n.norm();
            let scale_m = r.m.norm();
            assert!((ex.n - r.n).norm() <= 1e-13 * scale_n, "N vs Gauss {g}");
            assert!((ex.m - r.m).norm() <= 1e-13 * scale_m, "M vs Gauss {g}");
            assert_relative_eq!(ex.energy, r.energy, max_relative = 1e-13);
        }
        let r2 = resultants(&m, &fm, &fb, t, gauss_legendre(2).unwrap());
        // N is cubic in z: exact with 2 points too; M and Ψ are not
        assert!((ex.n - r2.n).norm() <= 1e-13 * r2.n.norm());
        assert!((ex.m - r2.m).norm() > 1e-6 * r2.m.norm());
        let via = Integration::from_points(0)
            .unwrap()
            .resultants(&m, &fm, &fb, t);
        assert_eq!(via, ex);
        assert!(Integration::from_points(6).is_err());
    }

    /// The closed-form resultants are the derivatives of the closed-form energy:
    /// `N = ∂Ψ/∂F_m`, `M = ∂Ψ/∂F_b` (finite differences).
    #[test]
    fn exact_resultants_are_energy_derivatives() {
        let m = mat();
        let fm = Matrix3::new(1.1, 0.2, -0.05, -0.1, 0.93, 0.07, 0.15, -0.08, 1.02);
        let fb = Matrix3::new(0.9, -0.4, 0.3, 0.25, 1.3, -0.6, -0.7, 0.45, 0.2);
        let t = 0.3;
        let r = resultants_exact(&m, &fm, &fb, t);
        let h = 1e-6;
        for row in 0..3 {
            for c in 0..3 {
                let (mut a, mut b) = (fm, fm);
                a[(row, c)] += h;
                b[(row, c)] -= h;
                let fd = (resultants_exact(&m, &a, &fb, t).energy
                    - resultants_exact(&m, &b, &fb, t).energy)
                    / (2.0 * h);
                assert_relative_eq!(fd, r.n[(row, c)], max_relative = 1e-6, epsilon = 1e-3);
                let (mut a, mut b) = (fb, fb);
                a[(row, c)] += h;
                b[(row, c)] -= h;
                let fd = (resultants_exact(&m, &fm, &a, t).energy
                    - resultants_exact(&m, &fm, &b, t).energy)
                    / (2.0 * h);
                assert_relative_eq!(fd, r.m[(row, c)], max_relative = 1e-6, epsilon = 1e-3);
            }
        }
    }

    /// A general reference frame `Q0` (columns `e1, e2, n0`) and its matrix.
    fn frame() -> ([[f64; 3]; 3], Matrix3<f64>) {
        let r = nalgebra::Rotation3::from_scaled_axis(nalgebra::Vector3::new(0.4, -0.9, 0.6));
        let q = *r.matrix();
        let cols = [
            [q[(0, 0)], q[(1, 0)], q[(2, 0)]],
            [q[(0, 1)], q[(1, 1)], q[(2, 1)]],
            [q[(0, 2)], q[(1, 2)], q[(2, 2)]],
        ];
        (cols, q)
    }

    /// The linear resultants are the derivatives of the linear energy:
    /// `N = ∂Ψ/∂F_m`, `M = ∂Ψ/∂F_b` (finite differences; `P = Q0 S = ∂ψ/∂F`).
    #[test]
    fn linear_resultants_are_energy_derivatives() {
        let m = mat();
        let (q, _) = frame();
        let fm = Matrix3::new(1.1, 0.2, -0.05, -0.1, 0.93, 0.07, 0.15, -0.08, 1.02);
        let fb = Matrix3::new(0.9, -0.4, 0.3, 0.25, 1.3, -0.6, -0.7, 0.45, 0.2);
        let t = 0.3;
        let r = resultants_linear(&m, &q, &fm, &fb, t);
        let h = 1e-6;
        for row in 0..3 {
            for c in 0..3 {
                let (mut a, mut b) = (fm, fm);
                a[(row, c)] += h;
                b[(row, c)] -= h;
                let fd = (resultants_linear(&m, &q, &a, &fb, t).energy
                    - resultants_linear(&m, &q, &b, &fb, t).energy)
                    / (2.0 * h);
                assert_relative_eq!(fd, r.n[(row, c)], max_relative = 1e-6, epsilon = 1e-3);
                let (mut a, mut b) = (fb, fb);
                a[(row, c)] += h;
                b[(row, c)] -= h;
                let fd = (resultants_linear(&m, &q, &fm, &a, t).energy
                    - resultants_linear(&m, &q, &fm, &b, t).energy)
                    / (2.0 * h);
                assert_relative_eq!(fd, r.m[(row, c)], max_relative = 1e-6, epsilon = 1e-3);
            }
        }
    }

    /// Linear and finite resultants agree to first order about the reference state
    /// (`F̂_m = Q0`, `F̂_b = 0`): their difference shrinks as the square of the
    /// perturbation, and both vanish in the reference state.
    #[test]
    fn linear_matches_finite_to_first_order() {
        let m = mat();
        let (q, qm) = frame();
        let a = Matrix3::new(0.3, -0.7, 0.2, 0.5, 0.1, -0.4, -0.6, 0.8, 0.9);
        let b = Matrix3::new(-0.2, 0.6, 0.1, 0.4, -0.5, 0.3, 0.7, -0.1, 0.2);
        let t = 0.1;
        let z = resultants_linear(&m, &q, &qm, &Matrix3::zeros(), t);
        assert!(z.n.norm() < 1e-9 && z.m.norm() < 1e-12);
        assert!(z.energy.abs() < 1e-20);
        let mut rel = Vec::new();
        for delta in [1e-3, 1e-4] {
            let fm = qm + a * delta;
            let fb = b * delta;
            let lin = resultants_linear(&m, &q, &fm, &fb, t);
            let fin = resultants_exact(&m, &fm, &fb, t);
            let dn = (lin.n - fin.n).norm() / fin.n.norm();
            let dm = (lin.m - fin.m).norm() / fin.m.norm();
            assert!(
                dn < 10.0 * delta && dm < 10.0 * delta,
                "{dn:e} {dm:e} at {delta:e}"
            );
            assert_relative_eq!(lin.energy, fin.energy, max_relative = 10.0 * delta);
            rel.push((dn, dm));
        }
        // first-order agreement: the relative difference is O(δ), i.e. falls tenfold
        let (r0, r1) = (rel[0], rel[1]);
        assert!(r0.0 / r1.0 > 8.0 && r0.0 / r1.0 < 12.0, "{r0:?} {r1:?}");
        assert!(r0.1 / r1.1 > 8.0 && r0.1 / r1.1 < 12.0, "{r0:?} {r1:?}");
    }

    /// Linear kinematics is not rotation invariant: a finite rigid rotation of the
    /// reference frame is stress free only for the finite law.
    #[test]
    fn linear_kinematics_is_not_rotation_invariant() {
        let m = mat();
        let (q, qm) = frame();
        let r = nalgebra::Rotation3::from_scaled_axis(nalgebra::Vector3::new(0.0, 0.5, 0.0));
        let fm = r.matrix() * qm;
        let fin = resultants_exact(&m, &fm, &Matrix3::zeros(), 0.1);
        let lin = resultants_linear(&m, &q, &fm, &Matrix3::zeros(), 0.1);
        assert!(fin.n.norm() < 1e-9);
        assert!(lin.n.norm() > 1e-3 * m.youngs_modulus * 0.1);
    }

    #[test]
    fn bad_parameters_are_errors() {
        assert!(SaintVenantKirchhoff::new(0.0, 0.3, 1.0).is_err());
        assert!(SaintVenantKirchhoff::new(1.0, 0.5, 1.0).is_err());
        assert!(SaintVenantKirchhoff::new(1.0, -1.0, 1.0).is_err());
        assert!(SaintVenantKirchhoff::new(1.0, 0.3, -2.0).is_err());
        assert!(SaintVenantKirchhoff::new(f64::NAN, 0.3, 1.0).is_err());
        assert!(gauss_legendre(6).is_err());
    }

    #[test]
    fn gauss_rules_integrate_polynomials() {
        for n in 1..=5 {
            let rule = gauss_legendre(n).unwrap();
            for deg in 0..(2 * n) {
                let q: f64 = rule.iter().map(|&(x, w)| w * x.powi(deg as i32)).sum();
                let exact = if deg % 2 == 1 {
                    0.0
                } else {
                    2.0 / (deg as f64 + 1.0)
                };
                assert_relative_eq!(q, exact, epsilon = 1e-14);
            }
        }
    }
}
