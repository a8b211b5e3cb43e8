//! Deformed-shape pictures as SVG (cargo feature `plot`, drawn with plotters' SVG
//! backend).

use std::path::Path;

use plotters::prelude::*;

use super::text::io_error;
use crate::error::{Result, ShellError};

/// How [`render_deformed_svg`] looks at the shell.
#[derive(Debug, Clone, PartialEq)]
pub struct ShapeView {
    /// Direction the viewer looks along (from the eye into the scene); any finite
    /// non-zero vector, normalised internally. The projection is orthographic.
    pub view_direction: [f64; 3],
    /// Hint for the upward screen direction (default `+z`): the screen's vertical axis
    /// is the part of `up` perpendicular to the view direction. When `up` is (nearly)
    /// parallel to the view direction, the first of `+z`, `+y`, `+x` that is not is used
    /// instead (looking along `−z`: `+x` to the right, `+y` up).
    pub up: [f64; 3],
    /// Displacement magnification `m ≥ 0` (default 1): deformed particles are drawn at
    /// `X + m (x − X)`. Stated in the title.
    pub magnification: f64,
    /// Title above the picture; the magnification is appended to it.
    pub title: String,
    /// Length unit written on the axes and the colour bar (default `"m"`).
    pub length_unit: String,
    /// Picture size in pixels, width × height (default 900 × 640; at least 300 × 200).
    pub size: (u32, u32),
    /// Radius of a particle's dot in pixels (default 3, at least 1).
    pub point_radius: u32,
}

impl ShapeView {
    /// A view along `view_direction` with the defaults listed on the fields.
    pub fn new(view_direction: [f64; 3]) -> Self {
        Self {
            view_direction,
            up: [0.0, 0.0, 1.0],
            magnification: 1.0,
            title: "deformed shape".to_string(),
            length_unit: "m".to_string(),
            size: (900, 640),
            point_radius: 3,
        }
    }

    /// Sets [`ShapeView::magnification`].
    #[must_use]
    pub fn magnification(mut self, m: f64) -> Self {
        self.magnification = m;
        self
    }

    /// Sets [`ShapeView::title`].
    #[must_use]
    pub fn title(mut self, title: impl Into<String>) -> Self {
        self.title = title.into();
        self
    }

    /// Sets [`ShapeView::up`].
    #[must_use]
    pub fn up(mut self, up: [f64; 3]) -> Self {
        self.up = up;
        self
    }

    /// Sets [`ShapeView::length_unit`].
    #[must_use]
    pub fn length_unit(mut self, unit: impl Into<String>) -> Self {
        self.length_unit = unit.into();
        self
    }

    /// Sets [`ShapeView::size`] (pixels).
    #[must_use]
    pub fn size(mut self, width: u32, height: u32) -> Self {
        self.size = (width, height);
        self
    }

    /// Sets [`ShapeView::point_radius`] (pixels).
    #[must_use]
    pub fn point_radius(mut self, radius: u32) -> Self {
        self.point_radius = radius;
        self
    }
}

impl Default for ShapeView {
    /// An isometric view from `(+1, +1, +1)` towards the origin, `+z` up.
    fn default() -> Self {
        Self::new([-1.0, -1.0, -1.0])
    }
}

/// Renders the reference particles `reference` (`X`) and the deformed particles
/// `deformed` (`x`, same order and length) as an SVG document (the picture is described
/// below).
///
/// # Errors
/// * [`ShellError::NoParticles`] when `reference` is empty;
/// * [`ShellError::LengthMismatch`] (`field = "deformed"`) when the lengths differ;
/// * [`ShellError::NonFinite`] (`field = "reference position"` or
///   `"deformed position"`) naming the first particle with a NaN or infinite coordinate;
/// * [`ShellError::InvalidParameter`] for a zero or non-finite `view_direction`, a
///   non-finite `up`, a negative or non-finite `magnification`, a `size` below
///   300 × 200 or a zero `point_radius`;
/// * [`ShellError::Plot`] if plotters fails to draw (not expected for valid input).
///
/// [`render_deformed_svg`] draws an orthographic projection of a particle set along a
/// view direction: the reference particles in light grey and, on top, the deformed
/// particles coloured by their displacement magnitude `|u| = |x − X|` (viridis colour
/// map, dark = small, yellow = large) with a colour bar. The deformed particles are drawn
/// at `X + m (x − X)` with the magnification `m` of [`ShapeView::magnification`]; the
/// colours and the colour bar always show the *true* `|u|`. Both screen axes have the
/// same scale, so shapes are not distorted; each axis is labelled with the 3-D direction
/// it shows. Particles nearer the viewer are drawn over those further away.
///
/// Lengths are in the units of the positions given (metres with SI input);
/// [`ShapeView::length_unit`] is only the label written on the axes and colour bar.
///
/// ```
/// # #[cfg(feature = "plot")] {
/// use shellsph::output::{ShapeView, render_deformed_svg};
///
/// // three particles of a plate bending up at x = 1
/// let reference = [[0.0, 0.0, 0.0], [0.5, 0.0, 0.0], [1.0, 0.0, 0.0]];
/// let deformed = [[0.0, 0.0, 0.0], [0.5, 0.0, 0.01], [1.0, 0.0, 0.04]];
/// let view = ShapeView::new([0.0, 1.0, 0.0]) // look along +y: x to the right, z up
///     .magnification(10.0)
///     .title("bent strip");
/// let svg = render_deformed_svg(&reference, &deformed, &view)?;
/// assert!(svg.contains("bent strip"));
/// # }
/// # Ok::<(), shellsph::ShellError>(())
/// ```
pub fn render_deformed_svg(
    reference: &[[f64; 3]],
    deformed: &[[f64; 3]],
    view: &ShapeView,
) -> Result<String> {
    let scene = Scene::new(reference, deformed, view)?;
    let mut buf = String::new();
    scene.draw(&mut buf, view)?;
    Ok(buf)
}

/// [`render_deformed_svg`] written to `path` (parent directories must exist).
///
/// # Errors
/// Those of [`render_deformed_svg`], and [`ShellError::Io`] if the file cannot be
/// written.
pub fn write_deformed_svg(
    path: impl AsRef<Path>,
    reference: &[[f64; 3]],
    deformed: &[[f64; 3]],
    view: &ShapeView,
) -> Result<()> {
    let svg = render_deformed_svg(reference, deformed, view)?;
    let path = path.as_ref();
    std::fs::write(path, svg).map_err(|e| io_error(path, &e))
}

type V3 = [f64; 3];

fn dot(a: V3, b: V3) -> f64 {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
}

fn cross(a: V3, b: V3) -> V3 {
    [
        a[1] * b[2] - a[2] * b[1],
        a[2] * b[0] - a[0] * b[2],
        a[0] * b[1] - a[1] * b[0],
    ]
}

fn norm(a: V3) -> f64 {
    dot(a, a).sqrt()
}

fn scaled(a: V3, s: f64) -> V3 {
    [a[0] * s, a[1] * s, a[2] * s]
}

fn invalid(name: &'static str, value: f64, reason: &'static str) -> ShellError {
    ShellError::InvalidParameter {
        name,
        value,
        reason,
    }
}

fn plot_error(e: impl std::fmt::Display) -> ShellError {
    ShellError::Plot(e.to_string())
}

/// The projected picture: screen coordinates, depths and colours.
struct Scene {
    /// Screen axes (right, up) as unit 3-D vectors.
    axes: [V3; 2],
    /// Projected reference particles.
    reference: Vec<(f64, f64)>,
    /// Projected drawn deformed particles with `|u|`, sorted far to near.
    deformed: Vec<(f64, f64, f64)>,
    /// Largest `|u|`.
    u_max: f64,
}

impl Scene {
    fn new(reference: &[V3], deformed: &[V3], view: &ShapeView) -> Result<Self> {
        if reference.is_empty() {
            return Err(ShellError::NoParticles);
        }
        if deformed.len() != reference.len() {
            return Err(ShellError::LengthMismatch {
                field: "deformed",
                found: deformed.len(),
                expected: reference.len(),
            });
        }
        for (field, set) in [
            ("reference position", reference),
            ("deformed position", deformed),
        ] {
            if let Some(particle) = set.iter().position(|p| p.iter().any(|c| !c.is_finite())) {
                return Err(ShellError::NonFinite { particle, field });
            }
        }
        let d = view.view_direction;
        let dn = norm(d);
        if !dn.is_finite() || dn == 0.0 {
            return Err(invalid(
                "view_direction",
                dn,
                "the view direction must be a finite non-zero vector",
            ));
        }
        if view.up.iter().any(|c| !c.is_finite()) {
            return Err(invalid(
                "up",
                norm(view.up),
                "the up direction must be finite",
            ));
        }
        let m = view.magnification;
        if !m.is_finite() || m < 0.0 {
            return Err(invalid(
                "magnification",
                m,
                "the magnification must be finite and >= 0",
            ));
        }
        if view.size.0 < 300 || view.size.1 < 200 {
            return Err(invalid(
                "size",
                f64::from(view.size.0.min(view.size.1)),
                "the picture must be at least 300 x 200 pixels",
            ));
        }
        if view.point_radius == 0 {
            return Err(invalid(
                "point_radius",
                0.0,
                "the dot radius must be at least 1 pixel",
            ));
        }
        let f = scaled(d, 1.0 / dn);
        let mut right = cross(f, view.up);
        if norm(right) <= 1e-6 * norm(view.up) || norm(view.up) == 0.0 {
            // up (nearly) parallel to the view: the first of +z, +y, +x that is not
            let e = [[0.0, 0.0, 1.0], [0.0, 1.0, 0.0], [1.0, 0.0, 0.0]]
                .into_iter()
                .find(|&e| dot(e, f).abs() < 0.9)
                .unwrap_or([0.0, 1.0, 0.0]);
            right = cross(f, e);
        }
        let right = scaled(right, 1.0 / norm(right));
        let up = cross(right, f);
        let project = |p: V3| (dot(p, right), dot(p, up));
        let mut u_max: f64 = 0.0;
        let mut drawn: Vec<(f64, f64, f64, f64)> = reference
            .iter()
            .zip(deformed)
            .map(|(&x0, &x)| {
                let u = [x[0] - x0[0], x[1] - x0[1], x[2] - x0[2]];
                let un = norm(u);
                u_max = u_max.max(un);
                let p = [x0[0] + m * u[0], x0[1] + m * u[1], x0[2] + m * u[2]];
                let (s, t) = project(p);
                (dot(p, f), s, t, un)
            })
            .collect();
        if drawn.iter().any(|q| !(q.1.is_finite() && q.2.is_finite())) {
            return Err(invalid(
                "magnification",
                m,
                "the magnified displacements overflow",
            ));
        }
        // far (large depth along the view direction) first, near last
        drawn.sort_by(|a, b| b.0.total_cmp(&a.0));
        Ok(Self {
            axes: [right, up],
            reference: reference.iter().map(|&p| project(p)).collect(),
            deformed: drawn.into_iter().map(|(_, s, t, u)| (s, t, u)).collect(),
            u_max,
        })
    }

    fn draw(&self, buf: &mut String, view: &ShapeView) -> Result<()> {
        const MARGIN: u32 = 12;
        const X_LABELS: u32 = 44;
        const Y_LABELS: u32 = 64;
        const BAR: u32 = 130;
        let unit = &view.length_unit;
        let root = SVGBackend::with_string(buf, view.size).into_drawing_area();
        root.fill(&WHITE).map_err(plot_error)?;
        let title = format!(
            "{} (displacements \u{d7} {})",
            view.title, view.magnification
        );
        let body = root
            .titled(&title, ("sans-serif", 20))
            .map_err(plot_error)?;
        let (w, _) = body.dim_in_pixel();
        let (main, bar) = body.split_horizontally(w.saturating_sub(BAR));

        // equal scales: stretch the data box to the plot area's aspect ratio
        let (mw, mh) = main.dim_in_pixel();
        let pw = f64::from(mw.saturating_sub(2 * MARGIN + Y_LABELS).max(1));
        let ph = f64::from(mh.saturating_sub(2 * MARGIN + X_LABELS).max(1));
        let all = self
            .reference
            .iter()
            .copied()
            .chain(self.deformed.iter().map(|&(s, t, _)| (s, t)));
        let (mut s0, mut s1, mut t0, mut t1) = (f64::MAX, f64::MIN, f64::MAX, f64::MIN);
        for (s, t) in all {
            (s0, s1, t0, t1) = (s0.min(s), s1.max(s), t0.min(t), t1.max(t));
        }
        let extent = (s1 - s0).max(t1 - t0);
        let extent = if extent > 0.0 {
            extent
        } else {
            1.0_f64.max(s0.abs())
        };
        // room for the dots at the edges
        let pad = 0.04 * extent + 1.5 * f64::from(view.point_radius) * extent / pw.min(ph);
        let scale = ((s1 - s0 + 2.0 * pad) / pw).max((t1 - t0 + 2.0 * pad) / ph);
        let (sc, tc) = (0.5 * (s0 + s1), 0.5 * (t0 + t1));
        let (hs, ht) = (0.5 * scale * pw, 0.5 * scale * ph);
        let decimals = |span: f64| (1.0 - span.log10().floor()).clamp(0.0, 12.0) as usize;
        let axis_decimals = decimals(2.0 * hs.max(ht) / 5.0);

        let mut chart = ChartBuilder::on(&main)
            .margin(MARGIN)
            .x_label_area_size(X_LABELS)
            .y_label_area_size(Y_LABELS)
            .build_cartesian_2d(sc - hs..sc + hs, tc - ht..tc + ht)
            .map_err(plot_error)?;
        chart
            .configure_mesh()
            .light_line_style(WHITE)
            .bold_line_style(RGBColor(235, 235, 235))
            .x_desc(format!("along {} [{unit}]", axis_name(self.axes[0])))
            .y_desc(format!("along {} [{unit}]", axis_name(self.axes[1])))
            .label_style(("sans-serif", 13))
            .axis_desc_style(("sans-serif", 14))
            .x_label_formatter(&|v| tick(*v, axis_decimals))
            .y_label_formatter(&|v| tick(*v, axis_decimals))
            .draw()
            .map_err(plot_error)?;
        let r = view.point_radius;
        let grey = RGBColor(200, 200, 200);
        chart
            .draw_series(
                self.reference
                    .iter()
                    .map(|&p| Circle::new(p, r, grey.filled())),
            )
            .map_err(plot_error)?
            .label("reference")
            .legend(move |(x, y)| Circle::new((x, y), r, grey.filled()));
        let u_max = self.u_max;
        let colour = move |u: f64| viridis(if u_max > 0.0 { u / u_max } else { 0.0 });
        let mid = colour(0.6 * u_max);
        chart
            .draw_series(
                self.deformed
                    .iter()
                    .map(|&(s, t, u)| Circle::new((s, t), r, colour(u).filled())),
            )
            .map_err(plot_error)?
            .label(format!("deformed (\u{d7} {})", view.magnification))
            .legend(move |(x, y)| Circle::new((x, y), r, mid.filled()));
        chart
            .configure_series_labels()
            .position(SeriesLabelPosition::UpperLeft)
            .label_font(("sans-serif", 13))
            .background_style(WHITE.mix(0.85))
            .border_style(RGBColor(160, 160, 160))
            .draw()
            .map_err(plot_error)?;

        // colour bar: the true |u| from 0 to its maximum
        let top = if u_max > 0.0 { u_max } else { 1.0 };
        let bar_decimals = decimals(top / 5.0);
        let mut cb = ChartBuilder::on(&bar)
            .margin(MARGIN)
            .margin_left(MARGIN + 24)
            .caption(format!("|u| [{unit}]"), ("sans-serif", 15))
            .x_label_area_size(X_LABELS - 22)
            .set_label_area_size(LabelAreaPosition::Right, 56)
            .build_cartesian_2d(0.0..1.0, 0.0..top)
            .map_err(plot_error)?;
        cb.configure_mesh()
            .disable_x_mesh()
            .disable_y_mesh()
            .x_labels(0)
            .label_style(("sans-serif", 13))
            .y_label_formatter(&|v| tick(*v, bar_decimals))
            .draw()
            .map_err(plot_error)?;
        const BANDS: usize = 64;
        cb.draw_series((0..BANDS).map(|k| {
            let (a, b) = (k as f64 / BANDS as f64, (k + 1) as f64 / BANDS as f64);
            Rectangle::new(
                [(0.0, a * top), (1.0, b * top)],
                viridis(0.5 * (a + b)).filled(),
            )
        }))
        .map_err(plot_error)?;
        root.present().map_err(plot_error)?;
        Ok(())
    }
}

/// `v` with `decimals` digits after the point, without a minus sign on zero.
fn tick(v: f64, decimals: usize) -> String {
    let s = format!("{v:.decimals$}");
    if s.trim_start_matches('-')
        .chars()
        .all(|c| c == '0' || c == '.')
    {
        s.trim_start_matches('-').to_string()
    } else {
        s.replace('-', "\u{2212}")
    }
}

/// `"x"`, `"−y"`, ... for a global axis, otherwise the unit vector's components.
fn axis_name(v: V3) -> String {
    const NAMES: [&str; 3] = ["x", "y", "z"];
    for (k, name) in NAMES.iter().enumerate() {
        if (v[k].abs() - 1.0).abs() < 1e-9 {
            return if v[k] > 0.0 {
                format!("+{name}")
            } else {
                format!("\u{2212}{name}")
            };
        }
    }
    let c = |x: f64| {
        let s = format!("{:.2}", if x.abs() < 5e-3 { 0.0 } else { x });
        s.replace('-', "\u{2212}")
    };
    format!("({}, {}, {})", c(v[0]), c(v[1]), c(v[2]))
}

/// The viridis colour map at `q ∈ [0, 1]` (clamped), interpolated linearly between
/// nine samples of the matplotlib table.
fn viridis(q: f64) -> RGBColor {
    const TABLE: [(u8, u8, u8); 9] = [
        (68, 1, 84),
        (71, 44, 122),
        (59, 81, 139),
        (44, 113, 142),
        (33, 144, 141),
        (39, 173, 129),
        (92, 200, 99),
        (170, 220, 50),
        (253, 231, 37),
    ];
    let x = q.clamp(0.0, 1.0) * (TABLE.len() - 1) as f64;
    let i = (x.floor() as usize).min(TABLE.len() - 2);
    let w = x - i as f64;
    let lerp = |a: u8, b: u8| (f64::from(a) + w * (f64::from(b) - f64::from(a))).round() as u8;
    let (a, b) = (TABLE[i], TABLE[i + 1]);
    RGBColor(lerp(a.0, b.0), lerp(a.1, b.1), lerp(a.2, b.2))
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A 6 × 4 plate `[0, 1] × [0, 0.6]` bent into `z = 0.05 x²`, twisted slightly.
    fn plate() -> (Vec<V3>, Vec<V3>) {
        let mut x0 = Vec::new();
        let mut x = Vec::new();
        for j in 0..4 {
            for i in 0..6 {
                let p = [0.2 * i as f64, 0.2 * j as f64, 0.0];
                x0.push(p);
                x.push([p[0], p[1], 0.05 * p[0] * p[0] + 0.01 * p[0] * p[1]]);
            }
        }
        (x0, x)
    }

    /// Checks that `svg` is one well-formed XML element tree rooted at `<svg>`: every
    /// tag closed in order, quoted attributes, no stray `<` or `&` in text.
    fn assert_well_formed(svg: &str) {
        let mut rest = svg.trim();
        if rest.starts_with("<?xml") {
            let end = rest.find("?>").expect("unterminated XML declaration");
            rest = rest[end + 2..].trim_start();
        }
        assert!(
            rest.starts_with("<svg"),
            "document does not start with <svg"
        );
        let mut stack: Vec<String> = Vec::new();
        let mut roots = 0;
        while let Some(lt) = rest.find('<') {
            let text = &rest[..lt];
            assert!(!text.contains('>'), "stray `>` in text {text:?}");
            for (k, _) in text.match_indices('&') {
                let ent = &text[k..];
                assert!(
                    ["&lt;", "&gt;", "&amp;", "&quot;", "&apos;", "&#"]
                        .iter()
                        .any(|e| ent.starts_with(e)),
                    "bare `&` in text {text:?}"
                );
            }
            rest = &rest[lt..];
            if rest.starts_with("<!--") {
                let end = rest.find("-->").expect("unterminated comment");
                rest = &rest[end + 3..];
                continue;
            }
            // the end of the tag: the first `>` outside quotes
            let mut quote = None;
            let mut end = None;
            for (k, ch) in rest.char_indices().skip(1) {
                match (quote, ch) {
                    (None, '"' | '\'') => quote = Some(ch),
                    (Some(q), c) if c == q => quote = None,
                    (None, '<') => panic!("`<` inside a tag: {}", &rest[..k]),
                    (None, '>') => {
                        end = Some(k);
                        break;
                    }
                    _ => {}
                }
            }
            let end = end.expect("unterminated tag");
            let tag = &rest[1..end];
            rest = &rest[end + 1..];
            if let Some(name) = tag.strip_prefix('/') {
                let open = stack.pop().expect("closing tag without opening tag");
                assert_eq!(open, name.trim(), "mismatched closing tag");
            } else {
                let name: String = tag
                    .chars()
                    .take_while(|c| !c.is_whitespace() && *c != '/')
                    .collect();
                assert!(!name.is_empty(), "tag without a name: <{tag}>");
                if stack.is_empty() {
                    roots += 1;
                }
                if !tag.ends_with('/') {
                    stack.push(name);
                }
            }
        }
        assert!(rest.trim().is_empty(), "text after the root element");
        assert!(stack.is_empty(), "unclosed elements {stack:?}");
        assert_eq!(roots, 1, "exactly one root element");
    }

    /// The trimmed contents of every `<text>` element.
    fn texts(svg: &str) -> Vec<&str> {
        svg.split("<text")
            .skip(1)
            .filter_map(|t| {
                let body = &t[t.find('>')? + 1..];
                Some(body[..body.find("</text>")?].trim())
            })
            .collect()
    }

    #[test]
    fn renders_a_bent_plate_as_well_formed_svg() {
        let (x0, x) = plate();
        let view = ShapeView::new([0.0, 1.0, 0.0])
            .magnification(5.0)
            .title("bent plate & test");
        let svg = render_deformed_svg(&x0, &x, &view).unwrap();
        assert_well_formed(&svg);
        // title with the magnification (the `&` escaped), axes, legend, colour bar
        assert!(svg.contains("bent plate &amp; test (displacements \u{d7} 5)"));
        assert!(svg.contains("along +x [m]"));
        assert!(svg.contains("along +z [m]"));
        assert!(svg.contains("reference"));
        assert!(svg.contains("deformed (\u{d7} 5)"));
        assert!(svg.contains("|u| [m]"));
        // one dot per particle and picture, plus the two legend dots
        assert_eq!(svg.matches("<circle").count(), 2 * x0.len() + 2);
        // reference dots in grey, the largest displacement in viridis yellow
        assert!(svg.contains("#C8C8C8"), "no grey reference dots");
        assert!(svg.contains("#FDE725"), "no dot coloured at the maximum");
        // the 64 colour-bar bands (plus the background and the legend box)
        assert!(svg.matches("<rect").count() >= 64);
        // the colour bar spans the true |u| (max 0.056), not the magnified one
        let texts = texts(&svg);
        assert!(
            texts.contains(&"0.050"),
            "colour-bar tick 0.050 missing: {texts:?}"
        );
        assert!(
            !texts.contains(&"0.100"),
            "colour bar scaled by the magnification"
        );
        assert!(texts.contains(&"0.00"), "axis tick 0.00 missing: {texts:?}");
        assert!(!texts.contains(&"-0.00"));
    }

    #[test]
    fn writes_a_file_and_handles_an_undeformed_set() {
        let (x0, _) = plate();
        let dir = std::env::temp_dir().join(format!("shellsph-svg-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let path = dir.join("flat.svg");
        // looking straight down with the default up (+z) parallel to the view
        write_deformed_svg(&path, &x0, &x0, &ShapeView::new([0.0, 0.0, -1.0])).unwrap();
        let svg = std::fs::read_to_string(&path).unwrap();
        assert_well_formed(&svg);
        assert!(svg.contains("along +x [m]") && svg.contains("along +y [m]"));
        assert_eq!(svg.matches("<circle").count(), 2 * x0.len() + 2);
        std::fs::remove_dir_all(&dir).unwrap();
        let missing = dir.join("no-such-dir").join("x.svg");
        assert!(matches!(
            write_deformed_svg(&missing, &x0, &x0, &ShapeView::default()),
            Err(ShellError::Io { .. })
        ));
    }

    #[test]
    fn rejects_bad_input() {
        let (x0, x) = plate();
        let v = ShapeView::default();
        assert_eq!(
            render_deformed_svg(&[], &[], &v),
            Err(ShellError::NoParticles)
        );
        assert_eq!(
            render_deformed_svg(&x0, &x[1..], &v),
            Err(ShellError::LengthMismatch {
                field: "deformed",
                found: x0.len() - 1,
                expected: x0.len()
            })
        );
        let mut bad = x.clone();
        bad[7][2] = f64::NAN;
        assert_eq!(
            render_deformed_svg(&x0, &bad, &v),
            Err(ShellError::NonFinite {
                particle: 7,
                field: "deformed position"
            })
        );
        let mut bad0 = x0.clone();
        bad0[3][0] = f64::INFINITY;
        assert_eq!(
            render_deformed_svg(&bad0, &x, &v),
            Err(ShellError::NonFinite {
                particle: 3,
                field: "reference position"
            })
        );
        let name = |r: Result<String>| match r {
            Err(ShellError::InvalidParameter { name, .. }) => name,
            other => panic!("expected InvalidParameter, got {other:?}"),
        };
        let with = |f: &dyn Fn(&mut ShapeView)| {
            let mut w = ShapeView::default();
            f(&mut w);
            render_deformed_svg(&x0, &x, &w)
        };
        assert_eq!(
            name(with(&|w| w.view_direction = [0.0; 3])),
            "view_direction"
        );
        assert_eq!(
            name(with(&|w| w.view_direction = [f64::NAN, 0.0, 1.0])),
            "view_direction"
        );
        assert_eq!(name(with(&|w| w.up = [0.0, f64::INFINITY, 0.0])), "up");
        assert_eq!(name(with(&|w| w.magnification = -1.0)), "magnification");
        assert_eq!(name(with(&|w| w.magnification = f64::NAN)), "magnification");
        assert_eq!(
            name(with(&|w| w.magnification = f64::INFINITY)),
            "magnification"
        );
        assert_eq!(name(with(&|w| w.size = (100, 100))), "size");
        assert_eq!(name(with(&|w| w.point_radius = 0)), "point_radius");
    }

    #[test]
    fn axis_names_and_colours() {
        assert_eq!(axis_name([1.0, 0.0, 0.0]), "+x");
        assert_eq!(axis_name([0.0, 0.0, -1.0]), "\u{2212}z");
        let s = 0.5f64.sqrt();
        assert_eq!(axis_name([s, -s, 0.0]), "(0.71, \u{2212}0.71, 0.00)");
        assert_eq!(tick(-1e-17, 2), "0.00");
        assert_eq!(tick(-0.25, 2), "\u{2212}0.25");
        assert_eq!(tick(3.0, 0), "3");
        assert_eq!(viridis(0.0), RGBColor(68, 1, 84));
        assert_eq!(viridis(1.0), RGBColor(253, 231, 37));
        assert_eq!(viridis(2.0), RGBColor(253, 231, 37));
        assert_eq!(viridis(0.5), RGBColor(33, 144, 141));
    }
}
