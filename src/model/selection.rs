//! Which particles a constraint, load or effect acts on: all of them, a list of indices,
//! or a named set of the particle cloud, resolved when the simulation is built.

use std::collections::BTreeMap;

use crate::error::{Result, ShellError};
use crate::model::ParticleSet;

/// A selection of particles, named the way the user knows them.
///
/// Accepted wherever the builder takes particles ([`crate::model::Constraint`],
/// [`crate::model::LinkedTranslation`], [`crate::model::Load::DeadPressure`],
/// [`crate::model::Load::SurfaceTraction`], [`crate::model::FollowerPressure`]), and made
/// from an index list (`vec![0, 4]`, `&[0, 4]`, `[0, 4]`) or a set name (`"boundary"`)
/// by `into()`. A set name is looked up in the cloud's sets at
/// [`crate::solve::SimulationBuilder::build`]; an unknown name is
/// [`ShellError::NoSuchSet`], which lists the known sets, and an index past the last
/// particle is [`ShellError::NoSuchParticle`].
///
/// ```
/// use shellsph::prelude::*;
/// let plate = shellsph::model::rectangle(1.0, 1.0, 8, 8)?;
/// let steel = SaintVenantKirchhoff::builder()
///     .youngs_modulus(2.0e11)
///     .poisson_ratio(0.3)
///     .density(7800.0)
///     .build()?;
/// let gravity = Load::Gravity {
///     acceleration: Vector3::new(0.0, 0.0, -9.81),
///     time_function: TimeFunction::Constant,
/// };
/// let run = |clamped: Particles| -> shellsph::Result<Vec<Vector3<f64>>> {
///     let mut sim = SimulationBuilder::new()
///         .particles(plate.clone())
///         .thickness(0.01)
///         .material(steel)
///         .constraint(Constraint::clamped(clamped))
///         .load(gravity.clone())
///         .build()?;
///     sim.run_steps(5)?;
///     Ok(sim.displacements())
/// };
/// // the same edge by name and by index
/// let by_index = plate.indices("edge_x0")?.to_vec();
/// assert_eq!(run("edge_x0".into())?, run(by_index.into())?);
/// // an unknown set name is an error that lists the known sets
/// let err = run("edge_z0".into()).unwrap_err();
/// assert!(matches!(err, ShellError::NoSuchSet { .. }));
/// assert!(err.to_string().contains("edge_x0"));
/// # Ok::<(), shellsph::ShellError>(())
/// ```
#[derive(Debug, Clone, PartialEq, Eq, Hash, Default)]
#[cfg_attr(
    feature = "serde",
    derive(serde::Serialize, serde::Deserialize),
    serde(rename_all = "snake_case")
)]
#[non_exhaustive]
pub enum Particles {
    /// Every particle.
    #[default]
    All,
    /// These particle indices (into the cloud given to the builder).
    Indices(Vec<usize>),
    /// The particles of the named set of the cloud (e.g. `"boundary"`, `"edge_x0"`).
    Set(String),
}

impl Particles {
    /// The named set of the cloud.
    pub fn set(name: impl Into<String>) -> Self {
        Self::Set(name.into())
    }

    /// These particle indices.
    pub fn indices(indices: impl Into<Vec<usize>>) -> Self {
        Self::Indices(indices.into())
    }

    /// The particle indices of the selection among `count` particles with the named
    /// `sets`, in the order given (a set in its own order, every particle in index order).
    ///
    /// # Errors
    /// [`ShellError::NoSuchSet`] (listing the known sets) for an unknown set name. Indices
    /// are returned as given: the caller checks them against `count` and reports
    /// [`ShellError::NoSuchParticle`] with what they select for.
    pub fn resolve(
        &self,
        count: usize,
        sets: &BTreeMap<String, ParticleSet>,
    ) -> Result<Vec<usize>> {
        match self {
            Self::All => Ok((0..count).collect()),
            Self::Indices(ids) => Ok(ids.clone()),
            Self::Set(name) => {
                sets.get(name)
                    .map(|s| s.indices.clone())
                    .ok_or_else(|| ShellError::NoSuchSet {
                        name: name.clone(),
                        known: sets.keys().cloned().collect(),
                    })
            }
        }
    }
}

impl From<Vec<usize>> for Particles {
    fn from(v: Vec<usize>) -> Self {
        Self::Indices(v)
    }
}

impl From<&Vec<usize>> for Particles {
    fn from(v: &Vec<usize>) -> Self {
        Self::Indices(v.clone())
    }
}

impl From<&[usize]> for Particles {
    fn from(v: &[usize]) -> Self {
        Self::Indices(v.to_vec())
    }
}

impl<const N: usize> From<[usize; N]> for Particles {
    fn from(v: [usize; N]) -> Self {
        Self::Indices(v.to_vec())
    }
}

impl<const N: usize> From<&[usize; N]> for Particles {
    fn from(v: &[usize; N]) -> Self {
        Self::Indices(v.to_vec())
    }
}

impl From<&str> for Particles {
    fn from(name: &str) -> Self {
        Self::Set(name.to_string())
    }
}

impl From<String> for Particles {
    fn from(name: String) -> Self {
        Self::Set(name)
    }
}

impl From<&String> for Particles {
    fn from(name: &String) -> Self {
        Self::Set(name.clone())
    }
}

/// `None` is every particle, `Some(ids)` those indices (the form of earlier releases).
impl From<Option<Vec<usize>>> for Particles {
    fn from(v: Option<Vec<usize>>) -> Self {
        v.map_or(Self::All, Self::Indices)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn resolves_all_indices_and_sets() {
        let mut sets = BTreeMap::new();
        sets.insert("tip".to_string(), ParticleSet::points(vec![3, 1]));
        assert_eq!(Particles::All.resolve(3, &sets).unwrap(), vec![0, 1, 2]);
        assert_eq!(
            Particles::from([2, 0]).resolve(3, &sets).unwrap(),
            vec![2, 0]
        );
        assert_eq!(
            Particles::from("tip").resolve(4, &sets).unwrap(),
            vec![3, 1]
        );
        assert_eq!(Particles::from(None).resolve(2, &sets).unwrap(), vec![0, 1]);
        match Particles::set("root").resolve(4, &sets) {
            Err(ShellError::NoSuchSet { name, known }) => {
                assert_eq!(name, "root");
                assert_eq!(known, vec!["tip".to_string()]);
            }
            other => panic!("expected NoSuchSet, got {other:?}"),
        }
    }
}
