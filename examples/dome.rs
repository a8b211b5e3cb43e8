//! Pinched hemisphere with an 18° polar hole (MacNeal & Harder), quarter model.
//!
//! R = 10, t = 0.04, E = 6.825e7, ν = 0.3; the full shell carries four alternating radial
//! point loads F at the equator (outward on ±x, inward on ±y). The quarter model
//! `λ ∈ [0, 90°]` carries F/2 at each of its two equator corners; the meridians `λ = 0`
//! (plane y = 0) and `λ = 90°` (plane x = 0) are symmetry planes, and one particle's
//! vertical translation is fixed to remove the rigid motion along z. The load is applied
//! quasi-statically in levels up to F = 2 (linear regime; the classic reference radial
//! displacement under the load is 0.094, printed for comparison only) and the deformed
//! shape is written to `out/dome/` as VTU frames with a PVD collection.
//!
//! Run: `cargo run --release --example dome [dp]` (default dp = 0.6: 456 particles, about
//! 12 s on one core; the wall time is printed at the end). With `--features plot` the
//! final shape is also drawn to `out/dome/dome_deformed.svg` (`--svg FILE`, view
//! direction `--view X,Y,Z`, displacement magnification `--mag M`; default: looking
//! down the z axis, displacements × 40, which shows the equator pulled in at the inward
//! load and pushed out at the outward one), see
//! [`shellsph::output`].

use std::f64::consts::FRAC_PI_2;

use shellsph::model::Dofs;
use shellsph::model::spherical_sector_uniform;
use shellsph::output::{PointField, PvdWriter};
use shellsph::prelude::*;

mod common;
use common::{Options, picture};
use shellsph::solve::{Event, keep_going};
use shellsph::solve::{QuasiStaticParams, solve};
use std::ops::ControlFlow;

fn main() -> Result<()> {
    let start = std::time::Instant::now();
    let opts = Options::parse(0.6, "out/dome/dome_deformed.svg", [0.0, 0.0, -1.0], 40.0);
    let dp = opts.dp;
    let (r, t, f) = (10.0, 0.04, 2.0);
    let cloud = spherical_sector_uniform(r, 18f64.to_radians(), FRAC_PI_2, 0.0, FRAC_PI_2, dp)?;
    let a = cloud.indices("corner_phi1_lon0")?[0]; // on +x: outward load
    let b = cloud.indices("corner_phi1_lon1")?[0]; // on +y: inward load
    let sym = |set: &str, plane: Vector3<f64>| -> Result<Constraint> {
        let ids = cloud.indices(set)?.to_vec();
        let normals: Vec<_> = ids.iter().map(|&i| cloud.normals[i]).collect();
        Ok(Constraint::symmetry_per_particle(ids, plane, &normals))
    };
    let top = cloud.indices("edge_phi0")?;
    let fix_z = top[top.len() / 2];
    let builder = SimulationBuilder::new()
        .thickness(t)
        .material(
            SaintVenantKirchhoff::builder()
                .youngs_modulus(6.825e7)
                .poisson_ratio(0.3)
                .density(1.0)
                .build()?,
        )
        .constraint(sym("edge_lon0", Vector3::y())?)
        .constraint(sym("edge_lon1", Vector3::x())?)
        .constraint(Constraint::new(
            vec![fix_z],
            Dofs {
                translation: [false, false, true],
                rotation: [false; 3],
            },
        ))
        .load(Load::PointForce {
            particle: a,
            force: Vector3::new(f / 2.0, 0.0, 0.0),
            time_function: TimeFunction::Constant,
        })
        .load(Load::PointForce {
            particle: b,
            force: Vector3::new(0.0, -f / 2.0, 0.0),
            time_function: TimeFunction::Constant,
        })
        .particles(cloud);
    let mut sim = builder.build()?;
    println!(
        "pinched hemisphere, quarter model: {} particles, dp = {dp}",
        sim.len()
    );
    let mut pvd = PvdWriter::new("out/dome", "dome")?;
    let levels = [0.25, 0.5, 0.75, 1.0];
    // FIRE's largest step bounded by the measured critical step (power iteration) rather
    // than the conservative a-priori estimate: fewer steps to the same tolerance
    let qs = QuasiStaticParams {
        measured_critical_step: true,
        ..QuasiStaticParams::new()
    };
    let mut frame_err = None;
    solve(&mut sim, &levels, &qs, |s, e| {
        let Event::Level(p) = e else {
            return keep_going(s, e);
        };
        let (ua, ub) = (
            s.displacement(a).unwrap_or_default(),
            s.displacement(b).unwrap_or_default(),
        );
        println!(
            "F = {:.3}: u_x(A) = {:+.5e}, u_y(B) = {:+.5e}  ({} steps, {:.1} s)",
            f * p.load_factor,
            ua.x,
            ub.y,
            p.steps,
            p.wall_s
        );
        let pts: Vec<[f64; 3]> = s.positions().iter().map(|x| [x.x, x.y, x.z]).collect();
        let u: Vec<[f64; 3]> = (0..s.len())
            .map(|i| s.displacement(i).unwrap_or_default().into())
            .collect();
        let d: Vec<[f64; 3]> = s.directors().iter().map(|x| [x.x, x.y, x.z]).collect();
        if let Err(e) = pvd.write_frame(
            p.load_factor,
            &pts,
            &[
                PointField::vectors("displacement", &u),
                PointField::vectors("director", &d),
            ],
        ) {
            frame_err = Some(e);
        }
        Ok(ControlFlow::Continue(()))
    })?;
    if let Some(e) = frame_err {
        return Err(e);
    }
    let path = pvd.finish()?;
    let ua = sim.displacement(a)?.x;
    println!(
        "radial displacement at the load, F = {f}: {ua:.5e} (classic reference 0.094, {:+.1} %); wall time {:.1} s (set-up, solve and output); wrote {}",
        100.0 * (ua / 0.094 - 1.0),
        start.elapsed().as_secs_f64(),
        path.display()
    );
    picture(
        &sim,
        &opts,
        "pinched hemisphere with an 18\u{b0} hole, quarter model, F = 2",
    )?;
    Ok(())
}
