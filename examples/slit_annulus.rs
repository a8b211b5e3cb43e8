//! Slit annular plate (Sze et al. 2004, problem 3.3): an annulus Ri = 6, Ro = 10,
//! t = 0.03, E = 21e6, ν = 0, cut along a radius; one face of the slit is clamped, the
//! other carries a vertical line load up to 0.8 per unit length. The slit is a
//! [`shellsph::sph::Cut`]: the particles sit on an annular sector `α ∈ [g, 2π − g]` with a
//! tiny gap `g`, and the pair filter removes every pair across the slit line `α = 0`.
//! Prints the transverse deflections at the inner and outer rim of the loaded face along
//! the load path (ABAQUS S4R reference at 0.8: W_A (Ri) 13.891, W_B (Ro) 17.528) and
//! writes VTU frames to `out/slit_annulus/`.
//!
//! Run: `cargo run --release --example slit_annulus [dp]` (default dp = 1.25: 165
//! particles, four across the width; about 25 s on one core). The wall time is printed at
//! the end. A finer dp (e.g. 1.0) costs about twice as much. With `--features plot` the
//! final shape is also drawn to `out/slit_annulus/slit_annulus_deformed.svg` (`--svg
//! FILE`, view direction `--view X,Y,Z`, displacement magnification `--mag M`; default:
//! an oblique view at true scale), see [`shellsph::output`].

use std::f64::consts::TAU;

use shellsph::model::annulus_uniform;
use shellsph::output::{PointField, PvdWriter};
use shellsph::prelude::*;
use shellsph::sph::Cut;

mod common;
use common::{Options, picture};
use shellsph::solve::{Event, keep_going};
use shellsph::solve::{QuasiStaticParams, solve};
use std::ops::ControlFlow;

fn main() -> Result<()> {
    let start = std::time::Instant::now();
    let opts = Options::parse(
        1.25,
        "out/slit_annulus/slit_annulus_deformed.svg",
        [-0.6, 1.0, -0.5],
        1.0,
    );
    let dp = opts.dp;
    let (ri, ro, q) = (6.0, 10.0, 0.8);
    let g = 1e-3 * dp / ro; // angular half gap: 1e-3 dp at the outer rim
    let cloud = annulus_uniform(ri, ro, g, TAU - g, dp)?;
    // the face α = g (just above the slit) is loaded, the face α = 2π − g is clamped
    let loaded = cloud.set("edge_angle0")?.clone();
    let clamped = cloud.indices("edge_angle1")?.to_vec();
    let pick = |r: f64| {
        loaded.indices.iter().copied().min_by(|&i, &j| {
            ((cloud.positions[i].norm() - r).abs())
                .total_cmp(&(cloud.positions[j].norm() - r).abs())
        })
    };
    let (pa, pb) = (pick(ri).unwrap_or(0), pick(ro).unwrap_or(0));
    let slit = Cut::slit(
        Vector3::new(ri - dp, 0.0, 0.0),
        Vector3::new(ro + dp, 0.0, 0.0),
        Vector3::z(),
        dp,
    )?;
    let mut sim = SimulationBuilder::new()
        .thickness(0.03)
        .material(
            SaintVenantKirchhoff::builder()
                .youngs_modulus(21e6)
                .poisson_ratio(0.0)
                .density(1.0)
                .build()?,
        )
        .constraint(Constraint::clamped(clamped))
        .pair_filter(slit)
        .load(Load::LineForce {
            set: loaded.clone(),
            force_per_length: Vector3::new(0.0, 0.0, q),
            time_function: TimeFunction::Constant,
        })
        .particles(cloud)
        .build()?;
    println!("slit annular plate: {} particles, dp = {dp}", sim.len());
    let mut pvd = PvdWriter::new("out/slit_annulus", "slit_annulus")?;
    let levels = [0.25, 0.5, 1.0];
    // a very flexible plate (deflection ~ 2 Ri): a relative residual of 1e-4 and FIRE's
    // largest step bounded by the measured critical step (not the conservative a-priori
    // estimate) keep the run short; tighten the tolerance (and refine dp) for
    // validation-grade numbers
    let qs = QuasiStaticParams {
        tolerance: 1e-4,
        measured_critical_step: true,
        ..QuasiStaticParams::new()
    };
    let mut frame_err = None;
    solve(&mut sim, &levels, &qs, |s, e| {
        let Event::Level(p) = e else {
            return keep_going(s, e);
        };
        let (wa, wb) = (
            s.displacement(pa).map(|u| u.z).unwrap_or(f64::NAN),
            s.displacement(pb).map(|u| u.z).unwrap_or(f64::NAN),
        );
        println!(
            "q = {:.3}: W_A (r = Ri) = {wa:.4}, W_B (r = Ro) = {wb:.4}  ({} steps, {:.1} s)",
            q * p.load_factor,
            p.steps,
            p.wall_s
        );
        let pts: Vec<[f64; 3]> = s.positions().iter().map(|x| [x.x, x.y, x.z]).collect();
        let u: Vec<[f64; 3]> = (0..s.len())
            .map(|i| s.displacement(i).unwrap_or_default().into())
            .collect();
        if let Err(e) = pvd.write_frame(
            p.load_factor,
            &pts,
            &[PointField::vectors("displacement", &u)],
        ) {
            frame_err = Some(e);
        }
        Ok(ControlFlow::Continue(()))
    })?;
    if let Some(e) = frame_err {
        return Err(e);
    }
    let path = pvd.finish()?;
    println!(
        "wall time {:.1} s (set-up, solve and output); wrote {}",
        start.elapsed().as_secs_f64(),
        path.display()
    );
    picture(&sim, &opts, "slit annular plate, Sze 3.3, q = 0.8")?;
    Ok(())
}
