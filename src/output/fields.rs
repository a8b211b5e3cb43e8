//! Shell results per particle, in the particle's current local frame: what an engineer
//! reads off a shell model (displacement, membrane forces, moments, transverse shear
//! forces, surface von Mises stresses).

use crate::solve::Simulation;

use super::vtu::PointField;

/// Shell results of every particle at the current state of a [`Simulation`].
///
/// The resultants are those of [`Simulation::resultants`] (`N̂ = ∫ P dz`, `M̂ = ∫ z P dz`,
/// columns along the reference local axes, rows global), expressed in the particle's
/// **current** local frame `Q = [R e1, R e2, d]` (`R` the particle's rotation, `e1, e2`
/// its reference tangents, `d` its director): `N = Qᵀ N̂`, `M = Qᵀ M̂`. The in-plane
/// components are symmetrised (`N12 = (N_12 + N_21)/2`, likewise `M12`), the transverse
/// shear forces are the director row `Q_α = N_3α`.
///
/// Surface stresses are plane stress with a linear through-thickness distribution,
/// `σ_αβ = N_αβ/t ± 6 M_αβ/t²` (`+` on the top surface, the side the director points to),
/// reduced to `σ_vm = √(σ11² − σ11 σ22 + σ22² + 3 σ12²)`.
///
/// ```
/// use shellsph::output::ShellFields;
/// use shellsph::prelude::*;
/// let plate = shellsph::model::rectangle(1.0, 1.0, 6, 6)?;
/// let mut sim = SimulationBuilder::new()
///     .particles(plate)
///     .thickness(0.01)
///     .material(
///         SaintVenantKirchhoff::builder()
///             .youngs_modulus(2.1e11)
///             .poisson_ratio(0.3)
///             .density(7800.0)
///             .build()?,
///     )
///     .build()?;
/// sim.set_velocity(20, Vector3::new(0.0, 0.0, 1.0))?;
/// sim.run_steps(5)?;
/// let f = ShellFields::of(&sim);
/// assert_eq!(f.len(), sim.len());
/// assert!(f.displacement[20][2] > 0.0);
/// # Ok::<(), shellsph::ShellError>(())
/// ```
#[derive(Debug, Clone, Default, PartialEq)]
pub struct ShellFields {
    /// Displacement `u = x − X` \[m\], global axes.
    pub displacement: Vec<[f64; 3]>,
    /// Velocity \[m/s\], global axes.
    pub velocity: Vec<[f64; 3]>,
    /// Director `d` (unit), global axes.
    pub director: Vec<[f64; 3]>,
    /// Membrane forces `[N11, N22, N12]` \[N/m\], current local frame.
    pub membrane_force: Vec<[f64; 3]>,
    /// Moments `[M11, M22, M12]` \[N·m/m = N\], current local frame.
    pub moment: Vec<[f64; 3]>,
    /// Transverse shear forces `[Q1, Q2]` \[N/m\], current local frame.
    pub shear_force: Vec<[f64; 2]>,
    /// Von Mises stress on the top surface (`z = +t/2`, towards `d`) \[Pa\].
    pub von_mises_top: Vec<f64>,
    /// Von Mises stress on the bottom surface (`z = −t/2`) \[Pa\].
    pub von_mises_bottom: Vec<f64>,
}

/// `√(σ11² − σ11 σ22 + σ22² + 3 σ12²)`, the plane-stress von Mises stress.
fn von_mises(s11: f64, s22: f64, s12: f64) -> f64 {
    (s11 * s11 - s11 * s22 + s22 * s22 + 3.0 * s12 * s12)
        .max(0.0)
        .sqrt()
}

fn xyz(v: &nalgebra::Vector3<f64>) -> [f64; 3] {
    [v.x, v.y, v.z]
}

impl ShellFields {
    /// The fields of every particle of `sim` at its current state (the resultants are
    /// evaluated on demand, as by [`Simulation::resultants`]).
    pub fn of(sim: &Simulation) -> Self {
        let g = sim.reference();
        let st = sim.state();
        let n = sim.len();
        let mut f = Self {
            displacement: sim.displacements().iter().map(xyz).collect(),
            velocity: st.v.iter().map(xyz).collect(),
            director: st.d.iter().map(xyz).collect(),
            membrane_force: Vec::with_capacity(n),
            moment: Vec::with_capacity(n),
            shear_force: Vec::with_capacity(n),
            von_mises_top: Vec::with_capacity(n),
            von_mises_bottom: Vec::with_capacity(n),
        };
        for (i, s) in sim.resultants().iter().enumerate() {
            let r = st.rotation[i];
            let q = nalgebra::Matrix3::from_columns(&[r * g.e1[i], r * g.e2[i], st.d[i]]);
            let (nl, ml) = (q.transpose() * s.n, q.transpose() * s.m);
            let n12 = 0.5 * (nl[(0, 1)] + nl[(1, 0)]);
            let m12 = 0.5 * (ml[(0, 1)] + ml[(1, 0)]);
            f.membrane_force.push([nl[(0, 0)], nl[(1, 1)], n12]);
            f.moment.push([ml[(0, 0)], ml[(1, 1)], m12]);
            f.shear_force.push([nl[(2, 0)], nl[(2, 1)]]);
            let t = g.thickness[i];
            let (a, b) = (1.0 / t, 6.0 / (t * t));
            f.von_mises_top.push(von_mises(
                nl[(0, 0)] * a + ml[(0, 0)] * b,
                nl[(1, 1)] * a + ml[(1, 1)] * b,
                n12 * a + m12 * b,
            ));
            f.von_mises_bottom.push(von_mises(
                nl[(0, 0)] * a - ml[(0, 0)] * b,
                nl[(1, 1)] * a - ml[(1, 1)] * b,
                n12 * a - m12 * b,
            ));
        }
        f
    }

    /// Number of particles.
    pub fn len(&self) -> usize {
        self.displacement.len()
    }

    /// Whether there are no particles.
    pub fn is_empty(&self) -> bool {
        self.displacement.is_empty()
    }

    /// Every field as a VTU point array, named as the fields (`displacement`, `velocity`,
    /// `director`, `membrane_force`, `moment`, `shear_force`, `von_mises_top`,
    /// `von_mises_bottom`).
    pub fn point_fields(&self) -> Vec<PointField<'_>> {
        vec![
            PointField::vectors("displacement", &self.displacement),
            PointField::vectors("velocity", &self.velocity),
            PointField::vectors("director", &self.director),
            PointField::tuples("membrane_force", &self.membrane_force),
            PointField::tuples("moment", &self.moment),
            PointField::tuples("shear_force", &self.shear_force),
            PointField::scalars("von_mises_top", &self.von_mises_top),
            PointField::scalars("von_mises_bottom", &self.von_mises_bottom),
        ]
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::prelude::*;

    fn plate() -> Simulation {
        let cloud = crate::model::rectangle(1.0, 0.5, 8, 4).unwrap();
        SimulationBuilder::new()
            .particles(cloud)
            .thickness(0.02)
            .material(
                SaintVenantKirchhoff::builder()
                    .youngs_modulus(1.0e7)
                    .poisson_ratio(0.3)
                    .density(1000.0)
                    .build()
                    .unwrap(),
            )
            .build()
            .unwrap()
    }

    #[test]
    fn at_rest_everything_is_zero() {
        let f = ShellFields::of(&plate());
        assert_eq!(f.len(), 45);
        for k in 0..f.len() {
            assert_eq!(f.displacement[k], [0.0; 3]);
            assert!(f.membrane_force[k].iter().all(|x| x.abs() < 1e-9));
            assert!(f.moment[k].iter().all(|x| x.abs() < 1e-9));
            assert!(f.von_mises_top[k] < 1e-6 && f.von_mises_bottom[k] < 1e-6);
        }
    }

    #[test]
    fn uniform_stretch_gives_the_membrane_force_of_the_law() {
        // x ↦ (1 + e) x: Green–Lagrange E11 = e + e²/2, plane stress S11 = E/(1-ν²) E11,
        // E22 = 0 so S22 = ν S11; N11 = t F11 S11 = t (1+e) S11 (first Piola, frame
        // unrotated), no moment, equal top and bottom von Mises.
        let mut sim = plate();
        let e = 1e-4;
        for i in 0..sim.len() {
            let x0 = sim.reference().position[i];
            sim.set_position(i, Vector3::new((1.0 + e) * x0.x, x0.y, x0.z))
                .unwrap();
        }
        let f = ShellFields::of(&sim);
        let (ym, nu, t) = (1.0e7, 0.3, 0.02);
        let e11 = e + 0.5 * e * e;
        let s11 = ym / (1.0 - nu * nu) * e11;
        let n11 = t * (1.0 + e) * s11;
        for k in 0..f.len() {
            let [a, b, c] = f.membrane_force[k];
            assert!((a - n11).abs() < 1e-6 * n11, "{a} vs {n11}");
            assert!((b - nu * t * s11).abs() < 1e-6 * n11, "{b}");
            assert!(c.abs() < 1e-9 * n11);
            assert!(f.moment[k].iter().all(|m| m.abs() < 1e-9 * n11 * t));
            assert!((f.von_mises_top[k] - f.von_mises_bottom[k]).abs() < 1e-9 * s11);
            assert!((f.displacement[k][0] - e * sim.reference().position[k].x).abs() < 1e-15);
        }
    }

    #[test]
    fn point_fields_have_the_shapes_of_the_fields() {
        let f = ShellFields::of(&plate());
        let p = f.point_fields();
        let comps: Vec<(&str, usize)> = p.iter().map(|p| (p.name, p.components)).collect();
        assert_eq!(
            comps,
            [
                ("displacement", 3),
                ("velocity", 3),
                ("director", 3),
                ("membrane_force", 3),
                ("moment", 3),
                ("shear_force", 2),
                ("von_mises_top", 1),
                ("von_mises_bottom", 1)
            ]
        );
        assert!(p.iter().all(|p| p.data.len() == p.components * f.len()));
    }
}
