//! Line plots of probe series and profiles as SVG, drawn with plotters (the one SVG
//! plotter of the project, as in `shellsph::output::render_deformed_svg`).

use plotters::prelude::*;
use shellsph::{Result, ShellError};

/// Colours of successive series.
const COLOURS: [RGBColor; 8] = [
    RGBColor(0x1f, 0x77, 0xb4),
    RGBColor(0xd6, 0x27, 0x28),
    RGBColor(0x2c, 0xa0, 0x2c),
    RGBColor(0xff, 0x7f, 0x0e),
    RGBColor(0x94, 0x67, 0xbd),
    RGBColor(0x8c, 0x56, 0x4b),
    RGBColor(0xe3, 0x77, 0xc2),
    RGBColor(0x17, 0xbe, 0xcf),
];

/// Size of the picture \[px\].
const SIZE: (u32, u32) = (640, 420);
/// Pixels between the picture's edge and the plot area, and of the label areas.
const MARGIN: u32 = 12;
const X_LABELS: u32 = 40;
const Y_LABELS: u32 = 72;
/// Height of the title band \[px\].
const TITLE: u32 = 30;

fn plot_error(e: impl std::fmt::Display) -> ShellError {
    ShellError::Plot(e.to_string())
}

/// The finite bounding box `[x0, x1, y0, y1]` of the points, widened where it has no
/// extent (a constant series) so that every axis has a positive, finite span; the unit
/// square when there is no finite point.
pub fn bounds(series: &[(String, Vec<(f64, f64)>)]) -> [f64; 4] {
    let (mut x0, mut x1, mut y0, mut y1) = (
        f64::INFINITY,
        f64::NEG_INFINITY,
        f64::INFINITY,
        f64::NEG_INFINITY,
    );
    for &(x, y) in series
        .iter()
        .flat_map(|s| s.1.iter())
        .filter(|p| p.0.is_finite() && p.1.is_finite())
    {
        (x0, x1, y0, y1) = (x0.min(x), x1.max(x), y0.min(y), y1.max(y));
    }
    if !x0.is_finite() {
        return [0.0, 1.0, 0.0, 1.0];
    }
    let widen = |lo: f64, hi: f64| {
        // a span below a few ulps of the values is no span
        if hi - lo <= 8.0 * f64::EPSILON * lo.abs().max(hi.abs()) {
            let d = lo.abs().max(1.0) * 0.1;
            (lo - d, hi + d)
        } else {
            (lo, hi)
        }
    };
    let (x0, x1) = widen(x0, x1);
    let (y0, y1) = widen(y0, y1);
    [x0, x1, y0, y1]
}

/// Tick label: up to six significant digits, exponent form for very large or small
/// values, no minus sign on zero.
fn tick(v: f64) -> String {
    if v == 0.0 || (v.abs() >= 1e-3 && v.abs() < 1e4) {
        let r = (v * 1e6).round() / 1e6;
        format!("{}", if r == 0.0 { 0.0 } else { r })
    } else {
        format!("{v:.2e}")
    }
}

/// A line plot of `series` (name, points) with axis labels `xl`, `yl`: markers on the
/// points if `markers`, the data range given by `range` (`[x0, x1, y0, y1]`) or else the
/// points' [`bounds`] with 5 % room above and below. Non-finite points are left out.
///
/// # Errors
/// [`ShellError::Plot`] if plotters fails to draw.
pub fn line_plot(
    title: &str,
    xl: &str,
    yl: &str,
    series: &[(String, Vec<(f64, f64)>)],
    markers: bool,
    range: Option<[f64; 4]>,
) -> Result<String> {
    let [x0, x1, y0, y1] = range.unwrap_or_else(|| {
        let [x0, x1, y0, y1] = bounds(series);
        let pad = 0.05 * (y1 - y0);
        [x0, x1, y0 - pad, y1 + pad]
    });
    let mut buf = String::new();
    {
        let root = SVGBackend::with_string(&mut buf, SIZE).into_drawing_area();
        root.fill(&WHITE).map_err(plot_error)?;
        let mut chart = ChartBuilder::on(&root)
            .margin(MARGIN)
            .caption(title, ("sans-serif", 15))
            .x_label_area_size(X_LABELS)
            .y_label_area_size(Y_LABELS)
            .build_cartesian_2d(x0..x1, y0..y1)
            .map_err(plot_error)?;
        chart
            .configure_mesh()
            .max_light_lines(0)
            .bold_line_style(RGBColor(221, 221, 221))
            .x_desc(xl)
            .y_desc(yl)
            .label_style(("sans-serif", 12))
            .axis_desc_style(("sans-serif", 13))
            .x_label_formatter(&|v| tick(*v))
            .y_label_formatter(&|v| tick(*v))
            .draw()
            .map_err(plot_error)?;
        for (k, (name, pts)) in series.iter().enumerate() {
            let c = COLOURS[k % COLOURS.len()];
            let finite: Vec<(f64, f64)> = pts
                .iter()
                .copied()
                .filter(|p| p.0.is_finite() && p.1.is_finite())
                .collect();
            chart
                .draw_series(LineSeries::new(finite.iter().copied(), c.stroke_width(2)))
                .map_err(plot_error)?
                .label(name.as_str())
                .legend(move |(x, y)| PathElement::new([(x, y), (x + 20, y)], c.stroke_width(2)));
            if markers {
                chart
                    .draw_series(finite.iter().map(|&p| Circle::new(p, 3, c.filled())))
                    .map_err(plot_error)?;
            }
        }
        if series.len() > 1 {
            chart
                .configure_series_labels()
                .position(SeriesLabelPosition::UpperRight)
                .label_font(("sans-serif", 12))
                .background_style(WHITE.mix(0.85))
                .border_style(RGBColor(160, 160, 160))
                .draw()
                .map_err(plot_error)?;
        }
        root.present().map_err(plot_error)?;
    }
    Ok(buf)
}

/// Like [`line_plot`] with equal scales on both axes (shapes undistorted), axes `x` and
/// `z` in metres.
///
/// # Errors
/// [`ShellError::Plot`] if plotters fails to draw.
pub fn equal_axes_plot(title: &str, series: &[(String, Vec<(f64, f64)>)]) -> Result<String> {
    let [x0, x1, y0, y1] = bounds(series);
    // the plot area in pixels: picture less margins, label areas and title
    let pw = f64::from(SIZE.0 - 2 * MARGIN - Y_LABELS);
    let ph = f64::from(SIZE.1 - 2 * MARGIN - X_LABELS - TITLE);
    let scale = 1.05 * ((x1 - x0) / pw).max((y1 - y0) / ph);
    let (cx, cy) = (0.5 * (x0 + x1), 0.5 * (y0 + y1));
    let range = [
        cx - 0.5 * pw * scale,
        cx + 0.5 * pw * scale,
        cy - 0.5 * ph * scale,
        cy + 0.5 * ph * scale,
    ];
    line_plot(title, "x [m]", "z [m]", series, false, Some(range))
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The next representable value above `x` (finite `x`).
    fn next_up(x: f64) -> f64 {
        if x == 0.0 {
            f64::from_bits(1)
        } else if x > 0.0 {
            f64::from_bits(x.to_bits() + 1)
        } else {
            f64::from_bits(x.to_bits() - 1)
        }
    }

    /// How plotters draws the first series' line.
    const SERIES_0: &str = r##"stroke="#1F77B4" stroke-width="2""##;

    /// Series spanning 0 to 3 ulps, far from the origin or not finite get a finite range
    /// and a small, complete picture with one polyline per series.
    #[test]
    fn degenerate_series_give_small_complete_plots() {
        for base in [1.0, -1.0, 1e16, 1.5e-13, 1e300, -3.7e-200, 0.0] {
            let mut hi = base;
            for _ulps in 0..=3 {
                let s = [("s".to_string(), vec![(base, base), (hi, hi)])];
                let b = bounds(&s);
                assert!(b.iter().all(|v| v.is_finite()), "{base} {hi}: {b:?}");
                assert!(b[1] > b[0] && b[3] > b[2], "{base} {hi}: {b:?}");
                let svg = line_plot("t", "x", "y", &s, true, None).unwrap();
                assert!(svg.len() < 40_000 && svg.ends_with("</svg>\n"), "{base}");
                // the series is one 2 px polyline in its colour (the mesh is black and grey)
                assert_eq!(svg.matches(SERIES_0).count(), 1, "{base} {hi}");
                hi = next_up(hi);
            }
        }
        assert_eq!(
            bounds(&[("n".into(), vec![(f64::NAN, 1.0)])]),
            [0.0, 1.0, 0.0, 1.0]
        );
        let two = [
            ("a".to_string(), vec![(0.0, 0.0), (1.0, 1.0)]),
            ("b".to_string(), vec![(0.0, 1.0), (1.0, 0.0)]),
        ];
        let svg = equal_axes_plot("profile", &two).unwrap();
        // each series: its line and its mark in the legend
        assert_eq!(svg.matches(SERIES_0).count(), 2);
        assert_eq!(
            svg.matches(r##"stroke="#D62728" stroke-width="2""##)
                .count(),
            2
        );
        assert!(svg.contains(">\na\n</text>") && svg.contains(">\nb\n</text>"));
    }

    #[test]
    fn ticks_read_well() {
        assert_eq!(tick(0.25), "0.25");
        assert_eq!(tick(-0.0), "0");
        assert_eq!(tick(1.5e-7), "1.50e-7");
    }
}
