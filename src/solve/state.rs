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
}

impl Work {
    /// Work arrays for `n` particles.
    pub(crate) fn new(n: usize) -> Self {
        Self {
            conj: vec![Conjugates::default(); n],
            stress: vec![GeneralisedStress::default(); n],
            force: vec![Vector3::zeros(); n],
            torque: vec![Vector3::zeros(); n],
            ready: false,
        }
    }
}
