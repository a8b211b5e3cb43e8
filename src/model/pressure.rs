//! Follower pressure: a pressure that acts along the *current* normal on the *current*
//! area of the sheet.

use std::sync::Arc;
use std::sync::atomic::{AtomicU64, Ordering};

use nalgebra::Vector3;

use crate::error::{Result, ShellError};
use crate::model::{Effect, SetupContext, StepContext};
use crate::model::{Particles, TimeFunction};
use crate::model::{TangentSink, skew};
use crate::parallel::for_each;
use crate::shell::GeneralisedStress;

/// Shared, thread-safe scale factor of a [`FollowerPressure`] (the `f64` bits in an
/// `AtomicU64`). Clones refer to the same value.
#[derive(Debug, Clone)]
pub struct PressureScale(Arc<AtomicU64>);

impl PressureScale {
    /// A new scale with value `s`.
    pub fn new(s: f64) -> Self {
        Self(Arc::new(AtomicU64::new(s.to_bits())))
    }
    /// Current value \[-\].
    pub fn get(&self) -> f64 {
        f64::from_bits(self.0.load(Ordering::Relaxed))
    }
    /// Set the value \[-\]; errors on a non-finite value.
    pub fn set(&self, s: f64) -> Result<()> {
        if !s.is_finite() {
            return Err(ShellError::InvalidParameter {
                name: "pressure scale",
                value: s,
                reason: "must be finite",
            });
        }
        self.0.store(s.to_bits(), Ordering::Relaxed);
        Ok(())
    }
}

/// Follower pressure `f_i = p λ(t) s V0_i (F_m e1) × (F_m e2)`, by Nanson's formula
/// (below).
///
/// By Nanson's formula the current oriented area element of the mid-surface is
/// `n da = J F⁻ᵀ N dA`; for a sheet it is simply the cross product of the current
/// tangents. With the mid-surface deformation gradient `F_m` of each particle (stored in
/// [`GeneralisedStress::fm`], global → global) and the reference tangents `e1`, `e2` of the
/// particle's frame, the current tangents are `a_α = F_m e_α` and
///
/// ```text
/// f_i = p λ(t) s V0_i (a1 × a2),        a1 × a2 = (da/dA) n,
/// ```
///
/// `p` \[Pa\] positive along the current normal (the side `+n0` points to in the reference
/// state), `V0_i` the reference area, `λ(t)` the load scale and `s` an optional extra scale
/// (see below). In the reference configuration `a1 × a2 = e1 × e2 = n0`, so a follower
/// pressure starts out equal to [`crate::model::Load::DeadPressure`] with the same `p`. The
/// load is not conservative in general (its stiffness is non-symmetric); it is applied as a
/// nodal force only, with no torque.
///
/// **Load factor.** `λ(t)` follows the same rule as a [`crate::model::Load`]
/// ([`StepContext::load_scale`]): in a quasi-static solve it is the load factor of the level
/// ([`StepContext::load_factor`], set by
/// [`crate::solve::Simulation::set_load_factor`]), in dynamic runs the time function
/// `p(t)/p`. A follower pressure therefore follows the quasi-static load path without any
/// side handle. The [`PressureScale`] handle (an `Arc<AtomicU64>` holding the `f64` bits,
/// default 1) still multiplies the pressure; it is deprecated as the way to step a
/// quasi-static load (setting it to `λ` as well would apply `λ²`).
///
/// **Residual.** The pressure reports itself as an external load
/// ([`Effect::external_load`]), so [`crate::solve::Simulation::residual`] normalises by
/// it and a model loaded by a follower pressure alone gets a *relative* residual like any
/// other.
#[derive(Debug, Clone)]
pub struct FollowerPressure {
    /// Pressure `p` \[Pa\] at load scale 1 and extra scale 1 (positive along `+n`).
    pub pressure: f64,
    /// Loaded particles ([`Particles::All`], indices or a set name of the cloud).
    pub particles: Particles,
    /// Time dependence `p(t)/p` in dynamic runs (replaced by the load factor in
    /// quasi-static solves).
    pub time_function: TimeFunction,
    scale: PressureScale,
    /// Per loaded particle: (index, `V0 e1`, `e2`).
    loaded: Vec<(usize, Vector3<f64>, Vector3<f64>)>,
    /// Map particle → slot in `loaded` (`usize::MAX` if not loaded).
    slot: Vec<usize>,
}

impl FollowerPressure {
    /// A follower pressure `p` \[Pa\] (finite) on `particles`: [`Particles::All`], indices
    /// or a set name (`None`/`Some(ids)` as in earlier releases also convert).
    ///
    /// # Errors
    /// [`ShellError::InvalidParameter`] for a non-finite pressure.
    pub fn new(
        pressure: f64,
        particles: impl Into<Particles>,
        time_function: TimeFunction,
    ) -> Result<Self> {
        let particles = particles.into();
        if !pressure.is_finite() {
            return Err(ShellError::InvalidParameter {
                name: "pressure",
                value: pressure,
                reason: "must be finite",
            });
        }
        Ok(Self {
            pressure,
            particles,
            time_function,
            scale: PressureScale::new(1.0),
            loaded: Vec::new(),
            slot: Vec::new(),
        })
    }
    /// The shared extra scale handle `s` (default 1).
    #[deprecated(
        note = "effects now see the quasi-static load factor (StepContext::load_factor); \
                the handle is only an extra multiplier"
    )]
    pub fn scale(&self) -> PressureScale {
        self.scale.clone()
    }
    /// The force \[N\] on one particle with reference area `v0`, reference tangents `e1`,
    /// `e2` and stress record `st`, at pressure `p` \[Pa\]: `p V0 (F_m e1) × (F_m e2)`.
    pub fn particle_force(
        p: f64,
        v0: f64,
        e1: &Vector3<f64>,
        e2: &Vector3<f64>,
        st: &GeneralisedStress,
    ) -> Vector3<f64> {
        (st.fm * e1).cross(&(st.fm * e2)) * (p * v0)
    }
}

impl Effect for FollowerPressure {
    fn energy_kind(&self) -> super::effects::EnergyKind {
        super::effects::EnergyKind::External
    }
    fn name(&self) -> &str {
        "follower_pressure"
    }
    fn init(&mut self, ctx: &SetupContext<'_>) -> Result<()> {
        let g = ctx.geometry;
        let n = g.len();
        let ids = self.particles.resolve(n, ctx.sets)?;
        self.slot = vec![usize::MAX; n];
        self.loaded.clear();
        for i in ids {
            if i >= n {
                return Err(ShellError::NoSuchParticle {
                    what: "follower pressure",
                    particle: i,
                    count: n,
                });
            }
            if self.slot[i] == usize::MAX {
                self.slot[i] = self.loaded.len();
                self.loaded.push((i, g.e1[i] * g.area[i], g.e2[i]));
            }
        }
        Ok(())
    }
    fn accumulate(
        &self,
        ctx: &StepContext<'_>,
        force: &mut [Vector3<f64>],
        _torque: &mut [Vector3<f64>],
    ) {
        let p = self.pressure * ctx.load_scale(&self.time_function) * self.scale.get();
        if p == 0.0 {
            return;
        }
        for_each(ctx.parallelism, force, |i, f| {
            let k = self.slot[i];
            if k != usize::MAX {
                let (_, e1v, e2) = &self.loaded[k];
                let fm = ctx.stress[i].fm;
                *f += (fm * e1v).cross(&(fm * e2)) * p;
            }
        });
    }
    /// Exact Jacobian of `f_i = p (F_m V0 e1) × (F_m e2)`: with
    /// `a = F_m e1 = A_i H[0..2, 0] + d_i H[2, 0]` and `b = F_m e2` (column 1 of `H`),
    /// `∂f = p V0 (∂a × b + a × ∂b)`;
    /// `a`, `b` are linear in the positions of `i`'s neighbourhood (`∂A_i/∂x_j = V0_j
    /// g_ij`, `∂A_i/∂x_i = -σ_i`) and in `d_i` (a follower load: not symmetric).
    fn tangent(&self, ctx: &StepContext<'_>, sink: &mut dyn TangentSink) -> bool {
        let p = self.pressure * ctx.load_scale(&self.time_function) * self.scale.get();
        if p == 0.0 {
            return true;
        }
        let g = ctx.geometry;
        let nb = &g.neighbours;
        for &(i, _, _) in &self.loaded {
            let fm = ctx.stress[i].fm;
            let pv = p * g.area[i];
            let a = fm * g.e1[i];
            let b = fm * g.e2[i];
            let (sa, sb) = (skew(&a) * pv, skew(&b) * pv);
            let h = &g.metric[i];
            // ∂a/∂x_k = α_k I, ∂b/∂x_k = β_k I
            let block = |w0: f64, w1: f64| {
                let alpha = w0 * h[(0, 0)] + w1 * h[(1, 0)];
                let beta = w0 * h[(0, 1)] + w1 * h[(1, 1)];
                sa * beta - sb * alpha
            };
            let sig = g.grad_sum[i];
            sink.add(i, false, i, false, &block(-sig.x, -sig.y));
            for q in nb.range(i) {
                let w = nb.grad[q];
                sink.add(i, false, nb.index[q] as usize, false, &block(w[0], w[1]));
            }
            let dfd = sa * h[(2, 1)] - sb * h[(2, 0)];
            sink.add(i, false, i, true, &(dfd * (-skew(&ctx.d[i]))));
        }
        true
    }
    /// The whole pressure force is an external load.
    fn external_load(
        &self,
        ctx: &StepContext<'_>,
        force: &mut [Vector3<f64>],
        torque: &mut [Vector3<f64>],
    ) {
        self.accumulate(ctx, force, torque);
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::rectangle;
    use crate::shell::SaintVenantKirchhoff;
    use crate::solve::SimulationBuilder;
    use nalgebra::{Rotation3, Vector3};

    #[test]
    fn force_follows_a_large_rigid_rotation() {
        let c = rectangle(1.0, 1.0, 8, 8).unwrap();
        let n = c.len();
        let areas = c.areas.clone();
        let p = 250.0;
        let fp = FollowerPressure::new(p, None, TimeFunction::Constant).unwrap();
        let mut sim = SimulationBuilder::new()
            .particles(c)
            .thickness(0.02)
            .material(
                SaintVenantKirchhoff::builder()
                    .youngs_modulus(1e7)
                    .poisson_ratio(0.3)
                    .density(1.0)
                    .build()
                    .unwrap(),
            )
            .effect(fp)
            .build()
            .unwrap();
        let axis = Vector3::new(1.0, 2.0, 0.5).normalize();
        let angle = 1.3; // rad, about 75 degrees
        let r = Rotation3::from_axis_angle(&nalgebra::Unit::new_normalize(axis), angle);
        let shift = Vector3::new(0.3, -2.0, 5.0);
        for i in 0..n {
            let x0 = sim.reference().position[i];
            sim.set_position(i, r * x0 + shift).unwrap();
            sim.rotate_particle(i, axis * angle).unwrap();
        }
        let _ = sim.strain_energy(); // evaluates the forces
        let (f, _) = sim.generalised_forces();
        let nrm = r * Vector3::z();
        let mut fmax: f64 = 0.0;
        for i in 0..n {
            let expect = nrm * (p * areas[i]);
            fmax = fmax.max(expect.norm());
            assert!(
                (f[i] - expect).norm() < 1e-8 * p * areas[i].max(1e-12) + 1e-9,
                "{i}: {:?} vs {expect:?}",
                f[i]
            );
        }
        assert!(fmax > 0.0);
    }

    #[test]
    #[allow(deprecated)]
    fn scale_handle_is_shared_and_checked() {
        let fp = FollowerPressure::new(1.0, None, TimeFunction::Constant).unwrap();
        let h = fp.scale();
        h.set(0.25).unwrap();
        assert_eq!(fp.scale().get(), 0.25);
        assert!(h.set(f64::NAN).is_err());
        assert!(FollowerPressure::new(f64::INFINITY, None, TimeFunction::Constant).is_err());
    }
}
