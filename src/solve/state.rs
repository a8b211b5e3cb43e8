//! The evolving state of a simulation and the per-step scratch arrays.

use nalgebra::{UnitQuaternion, Vector3};

use crate::shell::{Conjugates, GeneralisedStress};

/// The evolving state: one array per particle field.
#[derive(Debug, Clone)]
pub struct State {
    /// Simulated time \[s\].
    pub time: f64,
    /// Steps taken.
    pub step: u64,
    /// Positions `x` \[m\].
    pub x: Vec<Vector3<f64>>,
    /// Velocities \[m/s\].
    pub v: Vec<Vector3<f64>>,
    /// Orientations `R` (unit quaternions), `d = R n0`.
    pub rotation: Vec<UnitQuaternion<f64>>,
    /// Directors `d` (unit).
    pub d: Vec<Vector3<f64>>,
    /// Angular velocities `ω` \[rad/s\], perpendicular to `d`.
    pub omega: Vec<Vector3<f64>>,
}

/// Scratch arrays rebuilt every step.
#[derive(Debug, Clone)]
pub(crate) struct Work {
    pub conj: Vec<Conjugates>,
    pub stress: Vec<GeneralisedStress>,
    pub force: Vec<Vector3<f64>>,
    pub torque: Vec<Vector3<f64>>,
    pub ready: bool,
    /// With symmetry planes: `x`, `d`, `v`, `ω` of the real particles followed by their
    /// mirror images, refreshed before every evaluation (empty without planes).
    pub mirrored: Mirrored,
}

/// The state extended by the mirror particles (see [`crate::sph::Ghosts`]).
#[derive(Debug, Clone, Default)]
pub(crate) struct Mirrored {
    pub x: Vec<Vector3<f64>>,
    pub d: Vec<Vector3<f64>>,
    pub v: Vec<Vector3<f64>>,
    pub omega: Vec<Vector3<f64>>,
}

impl Mirrored {
    /// Refresh from the state `s` with the ghosts `g`.
    pub(crate) fn refresh(&mut self, g: &crate::sph::Ghosts, s: &State) {
        g.extend_points(&s.x, &mut self.x);
        g.extend_vectors(&s.d, false, &mut self.d);
        g.extend_vectors(&s.v, false, &mut self.v);
        g.extend_vectors(&s.omega, true, &mut self.omega);
    }
    /// The extended state of `s` with the ghosts `g`.
    pub(crate) fn of(g: &crate::sph::Ghosts, s: &State) -> Self {
        let mut m = Self::default();
        m.refresh(g, s);
        m
    }
}

impl Work {
    /// Work arrays for `n` particles and `ghosts` mirror particles.
    pub(crate) fn new(n: usize, ghosts: usize) -> Self {
        Self {
            mirrored: Mirrored::default(),
            conj: vec![Conjugates::default(); n + ghosts],
            stress: vec![GeneralisedStress::default(); n],
            force: vec![Vector3::zeros(); n],
            torque: vec![Vector3::zeros(); n],
            ready: false,
        }
    }
}
