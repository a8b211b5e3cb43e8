//! Fuzz of the builder and of every public function that takes indices or sizes: any
//! input gives `Ok` or a typed error whose message a person can act on (non-empty,
//! bounded), never a panic. Sizes are drawn either small or far beyond any budget, so an
//! accepted input never allocates much.

use proptest::prelude::*;
use shellsph::model::{
    annulus, cylinder, cylindrical_panel, from_triangles, rectangle, rectangle_with_spacing,
    spherical_zone, twisted_strip,
};
use shellsph::prelude::*;

/// A count: small, zero, or absurdly large.
fn count() -> impl Strategy<Value = usize> {
    prop_oneof![0usize..12, Just(usize::MAX), 10_000_000usize..usize::MAX]
}

/// A length or coordinate, including the bad values.
fn real() -> impl Strategy<Value = f64> {
    prop_oneof![
        -2.0f64..2.0,
        Just(0.0),
        Just(f64::NAN),
        Just(f64::INFINITY),
        Just(-f64::INFINITY),
        Just(1e-300),
        Just(1e300),
    ]
}

/// An index: usually valid for a model of `n` particles, sometimes far off.
fn index(n: usize) -> impl Strategy<Value = usize> {
    prop_oneof![0..n, n..n + 3, Just(usize::MAX)]
}

fn actionable<T>(r: Result<T>) {
    if let Err(e) = r {
        let m = e.to_string();
        assert!(!m.is_empty() && m.len() < 2000, "{m}");
    }
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 256, ..ProptestConfig::default() })]

    #[test]
    fn generators_never_panic(a in real(), b in real(), c in real(), d in real(),
                              n in count(), m in count()) {
        actionable(rectangle(a, b, n, m));
        actionable(rectangle_with_spacing(a, b, c));
        actionable(annulus(a, b, c, d, n, m));
        actionable(cylinder(a, b, n, m));
        actionable(cylindrical_panel(a, b, c, d, n, m));
        actionable(spherical_zone(a, b, c, d, 1.0, n, m));
        actionable(twisted_strip(a, b, c, n, m));
    }

    #[test]
    fn meshes_never_panic(v in prop::collection::vec(prop::array::uniform3(real()), 0..8),
                          t in prop::collection::vec(prop::array::uniform3(0usize..10), 0..8)) {
        actionable(from_triangles(&v, &t));
    }

    #[test]
    fn jitter_and_nearest_never_panic(f in real(), seed in any::<u64>(),
                                      bad in index(25), p in prop::array::uniform3(real())) {
        let mut c = rectangle(1.0, 1.0, 4, 4).unwrap();
        c.insert_set("s", ParticleSet::edge(vec![bad], vec![0.1]));
        actionable(c.jitter(f, seed));
        let _ = c.nearest(Vector3::new(p[0], p[1], p[2]));
    }

    #[test]
    fn builder_and_particle_functions_never_panic(
        fixed in prop::collection::vec(index(25), 0..4),
        loaded in index(25),
        probe in index(25),
        value in prop::array::uniform3(real()),
        lengths in prop::collection::vec(real(), 0..7),
        thickness in real(),
        iterations in 0usize..3,
        steps in 0u64..3,
    ) {
        let cloud = rectangle(1.0, 1.0, 4, 4).unwrap();
        let mut edge = cloud.set("edge_x1").unwrap().clone();
        edge.tributary_lengths = Some(lengths);
        let v = Vector3::new(value[0], value[1], value[2]);
        let built = SimulationBuilder::new()
            .particles(cloud)
            .thickness(thickness)
            .material(SaintVenantKirchhoff::new(1e6, 0.3, 1.0).unwrap())
            .constraint(Constraint::clamped(fixed))
            .load(Load::PointForce { particle: loaded, force: v, time_function: TimeFunction::Constant })
            .load(Load::LineForce { set: edge, force_per_length: v, time_function: TimeFunction::Constant })
            .build();
        match built {
            Err(e) => actionable::<()>(Err(e)),
            Ok(mut sim) => {
                actionable(sim.displacement(probe));
                actionable(sim.set_velocity(probe, v));
                actionable(sim.set_angular_velocity(probe, v));
                actionable(sim.set_position(probe, v));
                actionable(sim.rotate_particle(probe, v));
                actionable(sim.set_time_step(value[0]));
                actionable(sim.set_rotary_scaling(value[1]));
                actionable(sim.set_energy_tolerances(Some(value[2]), None));
                actionable(sim.estimate_max_frequency(iterations));
                actionable(sim.run_steps(steps));
            }
        }
    }
}
