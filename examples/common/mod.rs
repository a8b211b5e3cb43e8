//! What the `dome` and `slit_annulus` examples share: their command line and the SVG
//! picture of the final deformed shape (feature `plot`).

use shellsph::prelude::*;

/// Command line: `[dp] [--svg FILE] [--view X,Y,Z] [--mag M]`.
pub struct Options {
    /// Particle spacing [m].
    pub dp: f64,
    /// Where the picture goes.
    pub svg: String,
    /// View direction.
    pub view: [f64; 3],
    /// Displacement magnification.
    pub mag: f64,
}

impl Options {
    /// The defaults given, overridden by the command line.
    pub fn parse(dp: f64, svg: &str, view: [f64; 3], mag: f64) -> Self {
        let mut o = Self {
            dp,
            svg: svg.to_string(),
            view,
            mag,
        };
        let args: Vec<String> = std::env::args().skip(1).collect();
        let mut k = 0;
        while k < args.len() {
            let value = args.get(k + 1).map(String::as_str).unwrap_or("");
            match args[k].as_str() {
                "--svg" => o.svg = value.to_string(),
                "--view" => {
                    let v: Vec<f64> = value.split(',').filter_map(|c| c.parse().ok()).collect();
                    if let [x, y, z] = v[..] {
                        o.view = [x, y, z];
                    }
                }
                "--mag" => o.mag = value.parse().unwrap_or(mag),
                a => {
                    o.dp = a.parse().unwrap_or(dp);
                    k += 1;
                    continue;
                }
            }
            k += 2;
        }
        o
    }
}

/// Writes the final deformed shape as an SVG picture (feature `plot`).
#[cfg(feature = "plot")]
pub fn picture(sim: &Simulation, opts: &Options, title: &str) -> Result<()> {
    use shellsph::output::{ShapeView, write_deformed_svg};
    let xyz = |v: &[Vector3<f64>]| v.iter().map(|x| [x.x, x.y, x.z]).collect::<Vec<_>>();
    let view = ShapeView::new(opts.view)
        .magnification(opts.mag)
        .title(title);
    write_deformed_svg(
        &opts.svg,
        &xyz(&sim.reference().position[..sim.len()]),
        &xyz(sim.positions()),
        &view,
    )?;
    println!("wrote {}", opts.svg);
    Ok(())
}

/// Without the `plot` feature there is no picture.
#[cfg(not(feature = "plot"))]
pub fn picture(_: &Simulation, opts: &Options, _: &str) -> Result<()> {
    println!(
        "the picture of the deformed shape ({}) needs `--features plot`",
        opts.svg
    );
    Ok(())
}
