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
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SaintVenantKirchhoff {
    /// Young's modulus `E` \[Pa\].
    pub youngs_modulus: f64,
    /// Poisson's ratio `ν` \[-\], in (-1, 0.5).
    pub poisson_ratio: f64,
    /// Mass density `ρ` \[kg/m³\].
    pub density: f64,
    /// Transverse shear correction factor `k` \[-\] (5/6 for a homogeneous section).
    pub shear_factor: f64,
}

impl SaintVenantKirchhoff {
    /// A material with `k = 5/6`; checks every parameter.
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
