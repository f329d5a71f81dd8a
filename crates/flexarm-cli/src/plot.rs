//! Charts: the one plotting layer every command uses (time histories,
//! convergence plots on log–log axes, mode shapes, parameter sweeps), over
//! plotters.
//!
//! A [`Chart`] holds a title, axis labels with units, and [`Series`] of
//! points; [`render_png`] and [`render_svg`] draw it, and the `write_*`
//! functions put it in files (atomically, through [`crate::output`]).
//!
//! ```ignore
//! let chart = Chart::new("Tip deflection", "time t (s)", "deflection w (mm)")
//!     .with_series(Series::line("FE, 8 elements", points_fe))
//!     .with_series(Series::dashed("analytical", points_exact));
//! plot::write_png_and_svg(&chart, out_dir, "tip-deflection")?;
//! ```
//!
//! Text is drawn with DejaVu Sans embedded in the binary, so no system font
//! is needed and Greek letters (θ, ω) and the minus sign render. Axis ranges
//! follow the data with a 5 % margin unless given; points that cannot be
//! drawn (NaN, infinities, non-positive values on a log axis) are skipped and
//! leave a gap in the line. Series of 10⁵ points are decimated to what the
//! pixels can show before drawing. Nothing here panics on bad input: every
//! problem is an error.
#![allow(dead_code)] // Until the commands call it.

mod axis;
mod data;
mod draw;
mod font;

use crate::output::write_atomic;
use anyhow::{Context, Result, anyhow, bail};
use image::ImageEncoder;
use plotters::prelude::{BitMapBackend, IntoDrawingArea, SVGBackend};
use std::path::Path;

/// How a series is drawn.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Style {
    /// A solid line through the points.
    #[default]
    Line,
    /// A dashed line through the points.
    Dashed,
    /// A marker at each point, no line.
    Markers,
    /// A solid line with a marker at each point.
    LineMarkers,
}

impl Style {
    /// Whether a line joins the points.
    pub fn has_line(self) -> bool {
        matches!(self, Style::Line | Style::Dashed | Style::LineMarkers)
    }

    /// Whether each point gets a marker.
    pub fn has_markers(self) -> bool {
        matches!(self, Style::Markers | Style::LineMarkers)
    }
}

/// One curve of a chart.
#[derive(Debug, Clone, PartialEq)]
pub struct Series {
    /// Legend text (a legend is shown when the chart has several series).
    pub label: String,
    /// Points (x, y) in data units, in drawing order.
    pub points: Vec<(f64, f64)>,
    pub style: Style,
}

impl Series {
    pub fn new(
        label: impl Into<String>,
        points: impl IntoIterator<Item = (f64, f64)>,
        style: Style,
    ) -> Self {
        Self {
            label: label.into(),
            points: points.into_iter().collect(),
            style,
        }
    }

    /// A solid line.
    pub fn line(label: impl Into<String>, points: impl IntoIterator<Item = (f64, f64)>) -> Self {
        Self::new(label, points, Style::Line)
    }

    /// A dashed line.
    pub fn dashed(label: impl Into<String>, points: impl IntoIterator<Item = (f64, f64)>) -> Self {
        Self::new(label, points, Style::Dashed)
    }

    /// Markers only.
    pub fn markers(label: impl Into<String>, points: impl IntoIterator<Item = (f64, f64)>) -> Self {
        Self::new(label, points, Style::Markers)
    }

    /// A line with markers.
    pub fn line_markers(
        label: impl Into<String>,
        points: impl IntoIterator<Item = (f64, f64)>,
    ) -> Self {
        Self::new(label, points, Style::LineMarkers)
    }

    /// A series from separate x and y slices, which must have equal lengths.
    pub fn from_xy(label: impl Into<String>, x: &[f64], y: &[f64], style: Style) -> Result<Self> {
        let label = label.into();
        if x.len() != y.len() {
            bail!(
                "series \"{label}\": {} x values but {} y values",
                x.len(),
                y.len()
            );
        }
        Ok(Self::new(
            label,
            x.iter().copied().zip(y.iter().copied()),
            style,
        ))
    }
}

/// Axis scale.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Scale {
    #[default]
    Linear,
    /// Logarithmic, labelled in decades; only positive values are drawn.
    Log10,
}

/// A two-dimensional line chart.
#[derive(Debug, Clone, PartialEq)]
pub struct Chart {
    pub title: String,
    /// x axis label, with units, e.g. "time t (s)".
    pub x_label: String,
    /// y axis label, with units, e.g. "joint angle θ (rad)".
    pub y_label: String,
    pub series: Vec<Series>,
    /// Default: linear.
    pub x_scale: Scale,
    /// Default: linear.
    pub y_scale: Scale,
    /// Width in pixels (default 960); text and lines scale with the size.
    pub width: u32,
    /// Height in pixels (default 600).
    pub height: u32,
    /// Visible x range in data units; default: the data with a 5 % margin.
    pub x_range: Option<(f64, f64)>,
    /// Visible y range in data units; default: the data (inside the x range)
    /// with a 5 % margin.
    pub y_range: Option<(f64, f64)>,
}

impl Chart {
    pub const DEFAULT_WIDTH: u32 = 960;
    pub const DEFAULT_HEIGHT: u32 = 600;

    /// An empty linear chart of the default size.
    pub fn new(
        title: impl Into<String>,
        x_label: impl Into<String>,
        y_label: impl Into<String>,
    ) -> Self {
        Self {
            title: title.into(),
            x_label: x_label.into(),
            y_label: y_label.into(),
            series: Vec::new(),
            x_scale: Scale::Linear,
            y_scale: Scale::Linear,
            width: Self::DEFAULT_WIDTH,
            height: Self::DEFAULT_HEIGHT,
            x_range: None,
            y_range: None,
        }
    }

    pub fn with_series(mut self, series: Series) -> Self {
        self.series.push(series);
        self
    }

    pub fn with_x_scale(mut self, scale: Scale) -> Self {
        self.x_scale = scale;
        self
    }

    pub fn with_y_scale(mut self, scale: Scale) -> Self {
        self.y_scale = scale;
        self
    }

    /// Both axes logarithmic (convergence plots).
    pub fn log_log(self) -> Self {
        self.with_x_scale(Scale::Log10).with_y_scale(Scale::Log10)
    }

    /// Size in pixels.
    pub fn with_size(mut self, width: u32, height: u32) -> Self {
        self.width = width;
        self.height = height;
        self
    }

    pub fn with_x_range(mut self, lo: f64, hi: f64) -> Self {
        self.x_range = Some((lo, hi));
        self
    }

    pub fn with_y_range(mut self, lo: f64, hi: f64) -> Self {
        self.y_range = Some((lo, hi));
        self
    }

    /// Factor applied to the sizes of the 960 × 600 design.
    fn size_factor(&self) -> f64 {
        let w = f64::from(self.width) / f64::from(Self::DEFAULT_WIDTH);
        let h = f64::from(self.height) / f64::from(Self::DEFAULT_HEIGHT);
        w.min(h).clamp(0.7, 4.0)
    }
}

/// Runs `f`, turning a panic inside plotters into an error: the checks in
/// `draw::prepare` are meant to leave none, this is the last safety net.
fn guarded<T>(what: &str, f: impl FnOnce() -> Result<T>) -> Result<T> {
    match std::panic::catch_unwind(std::panic::AssertUnwindSafe(f)) {
        Ok(result) => result,
        Err(payload) => {
            let message = payload
                .downcast_ref::<&str>()
                .map(|s| s.to_string())
                .or_else(|| payload.downcast_ref::<String>().cloned())
                .unwrap_or_else(|| "unknown panic".to_string());
            Err(anyhow!("{what} failed inside plotters: {message}"))
        }
    }
}

/// Escapes text for XML/HTML character data and attribute values (`&`, `<`, `>`, `"`).
pub(crate) fn xml_escape(text: &str) -> String {
    let mut out = String::with_capacity(text.len());
    for c in text.chars() {
        match c {
            '&' => out.push_str("&amp;"),
            '<' => out.push_str("&lt;"),
            '>' => out.push_str("&gt;"),
            '"' => out.push_str("&quot;"),
            other => out.push(other),
        }
    }
    out
}

/// Final touches on plotters' SVG: a `<title>` for accessibility, DejaVu
/// Sans asked for first (the PNG's font, whose widths the layout used), and
/// round line joins.
fn finish_svg(svg: String, title: &str) -> String {
    let svg = svg
        .replace(
            "font-family=\"sans-serif\"",
            "font-family=\"DejaVu Sans, Verdana, Arial, sans-serif\"",
        )
        .replace(
            "<polyline ",
            "<polyline stroke-linejoin=\"round\" stroke-linecap=\"round\" ",
        );
    match svg.find('>') {
        Some(end) if !title.is_empty() => {
            format!(
                "{}\n<title>{}</title>{}",
                &svg[..=end],
                xml_escape(title),
                &svg[end + 1..]
            )
        }
        _ => svg,
    }
}

/// SVG coordinates are whole numbers in plotters; drawing in units of a
/// quarter pixel (and scaling back with the viewBox) keeps curves smooth.
const SVG_OVERSAMPLE: u32 = 4;

/// Renders the chart as a self-contained SVG document (no XML declaration,
/// so it can be inlined in HTML as it is).
pub fn render_svg(chart: &Chart) -> Result<String> {
    guarded("SVG rendering", || {
        font::ensure_registered()?;
        let prepared = draw::prepare(chart)?;
        let (w, h) = (chart.width * SVG_OVERSAMPLE, chart.height * SVG_OVERSAMPLE);
        let mut svg = String::new();
        {
            let root = SVGBackend::with_string(&mut svg, (w, h)).into_drawing_area();
            let oversample = f64::from(SVG_OVERSAMPLE);
            let canvas = draw::Canvas {
                k: chart.size_factor() * oversample,
                oversample,
                bitmap: false,
            };
            draw::draw(&root, chart, &prepared, canvas)?;
            root.present()
                .map_err(|e| anyhow!("finishing the SVG failed: {e}"))?;
        }
        // Display at the chart's size: the viewBox keeps the finer units.
        let svg = svg.replacen(
            &format!("width=\"{w}\" height=\"{h}\""),
            &format!("width=\"{}\" height=\"{}\"", chart.width, chart.height),
            1,
        );
        Ok(finish_svg(svg, &chart.title))
    })
    .with_context(|| format!("cannot render chart \"{}\" as SVG", chart.title))
}

/// Charts up to this many pixels are drawn at twice the size and scaled
/// down, which smooths lines and markers (plotters' bitmap lines are not
/// anti-aliased).
const SUPERSAMPLE_LIMIT: u64 = 4_000_000;

/// Averages each 2 × 2 block of an RGB image of `2w × 2h` pixels.
fn downsample(rgb: &[u8], w: usize, h: usize) -> Vec<u8> {
    let row = 2 * w * 3;
    let mut out = vec![0u8; w * h * 3];
    for y in 0..h {
        for x in 0..w {
            for c in 0..3 {
                let i = 2 * y * row + 2 * x * 3 + c;
                let sum = u32::from(rgb[i])
                    + u32::from(rgb[i + 3])
                    + u32::from(rgb[i + row])
                    + u32::from(rgb[i + row + 3]);
                out[(y * w + x) * 3 + c] = ((sum + 2) / 4) as u8;
            }
        }
    }
    out
}

/// Renders the chart as PNG bytes (RGB, `width × height`).
pub fn render_png(chart: &Chart) -> Result<Vec<u8>> {
    guarded("PNG rendering", || {
        font::ensure_registered()?;
        let prepared = draw::prepare(chart)?;
        let (w, h) = (chart.width, chart.height);
        let factor = if u64::from(w) * u64::from(h) <= SUPERSAMPLE_LIMIT {
            2
        } else {
            1
        };
        let (cw, ch) = (w * factor, h * factor);
        let mut rgb = vec![0u8; cw as usize * ch as usize * 3];
        {
            let root = BitMapBackend::with_buffer(&mut rgb, (cw, ch)).into_drawing_area();
            let oversample = f64::from(factor);
            let canvas = draw::Canvas {
                k: chart.size_factor() * oversample,
                oversample,
                bitmap: true,
            };
            draw::draw(&root, chart, &prepared, canvas)?;
            root.present()
                .map_err(|e| anyhow!("finishing the bitmap failed: {e}"))?;
        }
        if factor == 2 {
            rgb = downsample(&rgb, w as usize, h as usize);
        }
        let mut png = Vec::new();
        image::codecs::png::PngEncoder::new(&mut png)
            .write_image(&rgb, w, h, image::ColorType::Rgb8)
            .context("encoding the PNG failed")?;
        Ok(png)
    })
    .with_context(|| format!("cannot render chart \"{}\" as PNG", chart.title))
}

/// Writes the chart as a PNG file.
pub fn write_png(chart: &Chart, path: &Path) -> Result<()> {
    let png = render_png(chart)?;
    write_atomic(path, &png)
}

/// Writes the chart as an SVG file.
pub fn write_svg(chart: &Chart, path: &Path) -> Result<()> {
    let svg = render_svg(chart)?;
    write_atomic(path, svg.as_bytes())
}

/// Writes DIR/STEM.png and DIR/STEM.svg (both rendered before either is
/// written, so a failure leaves neither half of a new pair).
pub fn write_png_and_svg(chart: &Chart, dir: &Path, stem: &str) -> Result<()> {
    if stem.is_empty() || stem.contains(['/', '\\']) || stem == "." || stem == ".." {
        bail!("invalid file stem {stem:?} for chart \"{}\"", chart.title);
    }
    let png = render_png(chart)?;
    let svg = render_svg(chart)?;
    write_atomic(&dir.join(format!("{stem}.png")), &png)?;
    write_atomic(&dir.join(format!("{stem}.svg")), svg.as_bytes())
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::time::{Duration, Instant};

    fn sine(n: usize, phase: f64) -> Vec<(f64, f64)> {
        (0..n)
            .map(|i| {
                let t = 2.0 * i as f64 / (n - 1) as f64;
                (t, (std::f64::consts::TAU * t + phase).sin())
            })
            .collect()
    }

    fn time_history() -> Chart {
        Chart::new(
            "Joint angle θ(t) and rate ω(t)",
            "time t (s)",
            "angle θ (rad), rate ω (rad/s)",
        )
        .with_series(Series::line("θ, FE 8 elements", sine(400, 0.0)))
        .with_series(Series::dashed("θ, analytical", sine(400, 0.3)))
        .with_series(Series::line_markers("ω − ω₀", sine(25, 1.2)))
    }

    fn convergence() -> Chart {
        let h: Vec<f64> = (0..8).map(|i| 0.5f64.powi(i)).collect();
        Chart::new(
            "Convergence of the tip velocity jump",
            "element length h (m)",
            "relative error",
        )
        .log_log()
        .with_series(Series::line_markers(
            "Hermite FE",
            h.iter().map(|&h| (h, 0.3 * h.powi(4))),
        ))
        .with_series(Series::dashed(
            "slope 4",
            h.iter().map(|&h| (h, 0.6 * h.powi(4))),
        ))
    }

    fn decode(png: &[u8]) -> image::RgbImage {
        image::load_from_memory_with_format(png, image::ImageFormat::Png)
            .expect("PNG decodes")
            .to_rgb8()
    }

    /// A deliberately small well-formedness check: every tag closes, in order.
    fn assert_xml_balanced(svg: &str) {
        let mut stack: Vec<&str> = Vec::new();
        let mut rest = svg;
        while let Some(start) = rest.find('<') {
            let end = rest[start..].find('>').expect("tag closes") + start;
            let tag = &rest[start + 1..end];
            if let Some(name) = tag.strip_prefix('/') {
                assert_eq!(stack.pop(), Some(name.trim()), "mismatched </{name}>");
            } else if !tag.ends_with('/') && !tag.starts_with('?') && !tag.starts_with('!') {
                stack.push(tag.split_whitespace().next().expect("tag name"));
            }
            rest = &rest[end + 1..];
        }
        assert!(stack.is_empty(), "unclosed tags {stack:?}");
    }

    fn count(haystack: &str, needle: &str) -> usize {
        haystack.matches(needle).count()
    }

    /// The number of points of each polyline drawn in series colour `i`.
    fn polylines(svg: &str, i: usize) -> Vec<usize> {
        svg.lines()
            .filter(|l| l.starts_with("<polyline") && l.contains(&stroke(i)))
            .map(|l| {
                let points = l.split("points=\"").nth(1).unwrap_or("");
                points
                    .split('"')
                    .next()
                    .unwrap_or("")
                    .split_whitespace()
                    .count()
            })
            .collect()
    }

    fn stroke(i: usize) -> String {
        let c = draw::PALETTE[i];
        format!("stroke=\"#{:02X}{:02X}{:02X}\"", c.0, c.1, c.2)
    }

    #[test]
    fn png_has_the_requested_size_and_shows_the_chart() {
        let chart = time_history().with_size(800, 500);
        let png = render_png(&chart).unwrap();
        assert_eq!(&png[..8], b"\x89PNG\r\n\x1a\n");
        let img = decode(&png);
        assert_eq!(img.dimensions(), (800, 500));
        let colours: std::collections::HashSet<_> = img.pixels().map(|p| p.0).collect();
        assert!(colours.len() > 50, "only {} colours", colours.len());
        // The plotting area (the middle of the image) has ink.
        let (w, h) = img.dimensions();
        let ink = (w / 4..3 * w / 4)
            .flat_map(|x| (h / 4..3 * h / 4).map(move |y| (x, y)))
            .filter(|&(x, y)| img.get_pixel(x, y).0 != [255, 255, 255])
            .count();
        assert!(ink > 2000, "only {ink} non-white pixels in the plot area");
        // Each palette colour of the three series appears.
        for i in 0..3 {
            let c = draw::PALETTE[i];
            let near = img.pixels().filter(|p| {
                p.0.iter()
                    .zip([c.0, c.1, c.2])
                    .all(|(a, b)| a.abs_diff(b) < 12)
            });
            assert!(near.count() > 100, "series colour {i} missing");
        }
        // Corners stay white.
        assert_eq!(img.get_pixel(1, 1).0, [255, 255, 255]);
        assert_eq!(img.get_pixel(w - 2, h - 2).0, [255, 255, 255]);
    }

    #[test]
    fn default_size_is_960_by_600() {
        let img = decode(&render_png(&convergence()).unwrap());
        assert_eq!(img.dimensions(), (960, 600));
    }

    #[test]
    fn svg_has_title_labels_legend_and_one_polyline_per_line_series() {
        let chart = Chart::new(
            "Mode shapes <first three>",
            "arc length s (m)",
            "deflection w (−)",
        )
        .with_series(Series::line("mode 1", sine(200, 0.0)))
        .with_series(Series::line("mode 2", sine(200, 1.0)))
        .with_series(Series::line("mode 3", sine(200, 2.0)));
        let svg = render_svg(&chart).unwrap();
        assert!(svg.starts_with("<svg"), "{}", &svg[..80]);
        assert!(svg.trim_end().ends_with("</svg>"));
        assert!(svg.contains("width=\"960\"") && svg.contains("height=\"600\""));
        assert_xml_balanced(&svg);
        assert!(
            svg.contains(">\nMode shapes &lt;first three&gt;\n</text>"),
            "title text"
        );
        assert!(svg.contains("<title>Mode shapes &lt;first three&gt;</title>"));
        assert!(svg.contains(">\narc length s (m)\n</text>"));
        assert!(svg.contains(">\ndeflection w (−)\n</text>"));
        for i in 0..3 {
            // One polyline through the 200 points, one short legend sample.
            assert_eq!(polylines(&svg, i), [200, 2], "series {i}");
            assert!(
                svg.contains(&format!(">\nmode {}\n</text>", i + 1)),
                "legend entry {i}"
            );
        }
        assert!(svg.contains("DejaVu Sans"));
    }

    #[test]
    fn a_single_series_has_no_legend() {
        let chart =
            Chart::new("One", "x (m)", "y (m)").with_series(Series::line("lonely", sine(50, 0.0)));
        let svg = render_svg(&chart).unwrap();
        assert!(!svg.contains("lonely"));
    }

    #[test]
    fn markers_are_drawn_once_per_visible_point() {
        let chart = Chart::new("Sweep", "stiffness k (N/m)", "peak force F (N)")
            .with_series(Series::markers("measured", sine(30, 0.0)));
        let svg = render_svg(&chart).unwrap();
        assert_eq!(count(&svg, "<circle"), 30);
        assert!(polylines(&svg, 0).is_empty());
    }

    #[test]
    fn greek_letters_and_minus_render_as_glyphs() {
        // A missing glyph renders as the same .notdef box whatever the
        // character; distinct glyphs give distinct images.
        let titled = |t: &str| {
            render_png(&Chart::new(t, "t (s)", "y").with_series(Series::line("", sine(10, 0.0))))
                .unwrap()
        };
        let theta = titled("θθθθ");
        let omega = titled("ωωωω");
        let minus = titled("−−−−");
        assert_ne!(theta, omega);
        assert_ne!(theta, minus);
        assert_ne!(omega, minus);
    }

    #[test]
    fn log_axes_label_decades() {
        let svg = render_svg(&convergence()).unwrap();
        assert!(svg.contains("10⁻"), "decade labels");
        let img = decode(&render_png(&convergence()).unwrap());
        assert_eq!(img.dimensions(), (960, 600));
        // Semi-log, with values spanning 12 decades.
        let chart = Chart::new("Energy decay", "time t (s)", "energy E (J)")
            .with_y_scale(Scale::Log10)
            .with_series(Series::line(
                "E",
                (0..500).map(|i| (i as f64, (-0.055 * i as f64).exp())),
            ));
        render_png(&chart).unwrap();
        assert!(render_svg(&chart).unwrap().contains("10⁻¹²"));
    }

    #[test]
    fn log_axes_skip_non_positive_points() {
        let chart = Chart::new("Error", "h (m)", "error (−)")
            .log_log()
            .with_series(Series::line(
                "e",
                [
                    (0.0, 1.0),
                    (0.1, 1e-3),
                    (0.2, -1.0),
                    (0.4, 4e-3),
                    (0.8, 0.0),
                    (1.0, 1e-2),
                ],
            ));
        let svg = render_svg(&chart).unwrap();
        // (0.1, 1e-3) is isolated by the dropped points around it; (0.4, 4e-3)
        // and (1.0, 1e-2) are each cut off too: only dots, no polyline.
        assert!(polylines(&svg, 0).is_empty());
        assert_eq!(count(&svg, "<circle"), 3);
        render_png(&chart).unwrap();
    }

    #[test]
    fn robust_to_constant_nan_and_infinite_data() {
        let constant = Chart::new("Constant", "t (s)", "y (m)")
            .with_series(Series::line("c", (0..20).map(|i| (i as f64, 2.5))));
        render_png(&constant).unwrap();
        render_svg(&constant).unwrap();
        let zero = Chart::new("Zero", "t (s)", "y (m)")
            .with_series(Series::line("z", (0..20).map(|i| (1.0, 0.0 * i as f64))));
        render_png(&zero).unwrap();
        let mut points = sine(100, 0.0);
        points[10].1 = f64::NAN;
        points[20].0 = f64::INFINITY;
        points[30].1 = f64::NEG_INFINITY;
        let gappy = Chart::new("Gaps", "t (s)", "y (m)").with_series(Series::line("g", points));
        let svg = render_svg(&gappy).unwrap();
        assert_eq!(
            polylines(&svg, 0),
            [10, 9, 9, 69],
            "three gaps make four pieces"
        );
        render_png(&gappy).unwrap();
        // A one-point series is drawn as a dot.
        let single =
            Chart::new("One point", "t (s)", "y (m)").with_series(Series::line("p", [(1.0, 1.0)]));
        assert_eq!(count(&render_svg(&single).unwrap(), "<circle"), 1);
    }

    #[test]
    fn given_ranges_clip_the_data() {
        let chart = Chart::new("Zoom", "t (s)", "y (m)")
            .with_x_range(0.5, 1.5)
            .with_y_range(-0.5, 0.5)
            .with_series(Series::line(
                "s",
                sine(1000, 0.0).into_iter().map(|(t, y)| (t, 100.0 * y)),
            ));
        let img = decode(&render_png(&chart).unwrap());
        let c = draw::PALETTE[0];
        let blue = |x: u32, y: u32| {
            let p = img.get_pixel(x, y).0;
            p.iter()
                .zip([c.0, c.1, c.2])
                .all(|(a, b)| a.abs_diff(b) < 40)
        };
        // Nothing of the series in the top band (title) or the left band (labels).
        assert!((0..960).all(|x| (0..40).all(|y| !blue(x, y))));
        assert!((0..40).all(|x| (0..600).all(|y| !blue(x, y))));
        assert!((0..960).any(|x| (100..500).any(|y| blue(x, y))));
    }

    #[test]
    fn bad_charts_are_errors_not_panics() {
        let ok = || Chart::new("t", "x", "y").with_series(Series::line("a", sine(10, 0.0)));
        let cases = vec![
            ("no series", Chart::new("t", "x", "y")),
            (
                "empty series",
                ok().with_series(Series::line("empty", Vec::new())),
            ),
            (
                "all NaN",
                ok().with_series(Series::line("nan", [(f64::NAN, 1.0), (2.0, f64::NAN)])),
            ),
            (
                "log, nothing positive",
                Chart::new("t", "x", "y")
                    .with_y_scale(Scale::Log10)
                    .with_series(Series::line("neg", [(1.0, -1.0), (2.0, 0.0)])),
            ),
            ("reversed range", ok().with_x_range(2.0, 1.0)),
            ("empty range", ok().with_y_range(1.0, 1.0)),
            ("NaN range", ok().with_y_range(f64::NAN, 1.0)),
            ("infinite range", ok().with_y_range(0.0, f64::INFINITY)),
            ("range below precision", ok().with_x_range(1e20, 1e20 + 1e5)),
            (
                "log range at zero",
                ok().with_x_scale(Scale::Log10).with_x_range(0.0, 1.0),
            ),
            ("zero size", ok().with_size(0, 0)),
            ("huge size", ok().with_size(100_000, 600)),
            (
                "overflowing span",
                Chart::new("t", "x", "y")
                    .with_series(Series::line("big", [(0.0, -f64::MAX), (1.0, f64::MAX)])),
            ),
        ];
        for (name, chart) in cases {
            assert!(render_png(&chart).is_err(), "{name}: PNG");
            assert!(render_svg(&chart).is_err(), "{name}: SVG");
        }
        let e = render_svg(&ok().with_series(Series::line("empty", Vec::new()))).unwrap_err();
        assert!(
            format!("{e:#}").contains("\"empty\" of chart \"t\" has no points"),
            "{e:#}"
        );
        assert!(Series::from_xy("xy", &[1.0, 2.0], &[1.0], Style::Line).is_err());
        assert!(write_png_and_svg(&ok(), Path::new("/tmp"), "a/b").is_err());
    }

    #[test]
    fn small_and_large_charts_render() {
        for (w, h) in [(320, 200), (1920, 1080), (3000, 2000)] {
            let img = decode(&render_png(&time_history().with_size(w, h)).unwrap());
            assert_eq!(img.dimensions(), (w, h));
        }
    }

    /// Two series of 10⁵ points, one noisy.
    fn dense() -> Chart {
        let n = 100_000;
        let noisy: Vec<(f64, f64)> = (0..n)
            .map(|i| {
                let t = i as f64 * 1e-4;
                (
                    t,
                    (4.0 * t).sin() + 0.2 * ((i * 7919 % 1000) as f64 / 1000.0 - 0.5),
                )
            })
            .collect();
        Chart::new("Strain gauge signal", "time t (s)", "strain ε (−)")
            .with_series(Series::line("raw", noisy.clone()))
            .with_series(Series::dashed(
                "smooth",
                noisy.iter().map(|&(t, _)| (t, (4.0 * t).sin())),
            ))
    }

    #[test]
    fn a_series_of_100000_points_renders_quickly() {
        let chart = dense();
        let start = Instant::now();
        let png = render_png(&chart).unwrap();
        let png_time = start.elapsed();
        let start = Instant::now();
        let svg = render_svg(&chart).unwrap();
        let svg_time = start.elapsed();
        eprintln!(
            "10^5 points: PNG {png_time:?}, SVG {svg_time:?}, SVG {} bytes",
            svg.len()
        );
        assert_eq!(decode(&png).dimensions(), (960, 600));
        // Decimated: a few points per pixel column, not 10^5.
        assert!(svg.len() < 1_500_000, "SVG of {} bytes", svg.len());
        let limit = Duration::from_secs(2);
        assert!(
            png_time < limit && svg_time < limit,
            "PNG {png_time:?}, SVG {svg_time:?}"
        );

        // Markers at 10^5 points: one per output pixel at most.
        let chart = Chart::new("Sampled", "time t (s)", "y (m)")
            .with_series(Series::line_markers("s", sine(100_000, 0.0)));
        let start = Instant::now();
        let svg = render_svg(&chart).unwrap();
        render_png(&chart).unwrap();
        let elapsed = start.elapsed();
        eprintln!(
            "10^5 markers: PNG + SVG {elapsed:?}, SVG {} bytes",
            svg.len()
        );
        assert!(
            count(&svg, "<circle") < 5_000,
            "{} markers",
            count(&svg, "<circle")
        );
        assert!(elapsed < limit, "{elapsed:?}");
    }

    #[test]
    fn writes_png_and_svg_files() {
        let dir = std::env::temp_dir().join(format!("flexarm-plot-{}", std::process::id()));
        write_png_and_svg(&convergence(), &dir, "convergence").unwrap();
        let png = std::fs::read(dir.join("convergence.png")).unwrap();
        assert_eq!(decode(&png).dimensions(), (960, 600));
        let svg = std::fs::read_to_string(dir.join("convergence.svg")).unwrap();
        assert!(svg.contains("Convergence of the tip velocity jump"));
        write_png(&time_history(), &dir.join("one.png")).unwrap();
        write_svg(&time_history(), &dir.join("one.svg")).unwrap();
        let mut names: Vec<_> = std::fs::read_dir(&dir)
            .unwrap()
            .map(|e| e.unwrap().file_name().into_string().unwrap())
            .collect();
        names.sort();
        assert_eq!(
            names,
            ["convergence.png", "convergence.svg", "one.png", "one.svg"]
        );
        std::fs::remove_dir_all(&dir).unwrap();
    }

    /// Writes sample charts for a person to look at, when
    /// `FLEXARM_PLOT_SAMPLES` names a directory.
    #[test]
    fn sample_charts_for_review() {
        let Some(dir) = std::env::var_os("FLEXARM_PLOT_SAMPLES") else {
            return;
        };
        let dir = Path::new(&dir);
        write_png_and_svg(&time_history(), dir, "time-history").unwrap();
        write_png_and_svg(&convergence(), dir, "convergence").unwrap();
        let modes = Chart::new(
            "First three bending modes",
            "arc length s (m)",
            "mode shape φᵢ(s) (−)",
        )
        .with_series(Series::line("φ₁, ω₁ = 12.3 rad/s", sine(200, 0.0)))
        .with_series(Series::line("φ₂, ω₂ = 77.1 rad/s", sine(200, 1.0)))
        .with_series(Series::line("φ₃, ω₃ = 216 rad/s", sine(200, 2.0)));
        write_png_and_svg(&modes, dir, "modes").unwrap();
        let small = Chart::new("Tip deflection", "time t (s)", "w (m)").with_series(Series::line(
            "w",
            sine(300, 0.0).into_iter().map(|(t, y)| (t, 3e-6 * y)),
        ));
        write_png_and_svg(&small, dir, "small-values").unwrap();
        write_png_and_svg(&dense(), dir, "dense").unwrap();
        let decay = Chart::new("Energy decay", "time t (s)", "energy E (J)")
            .with_y_scale(Scale::Log10)
            .with_series(Series::line(
                "E",
                (0..500).map(|i| (i as f64, (-0.055 * i as f64).exp())),
            ))
            .with_series(Series::markers(
                "bound",
                (0..50).map(|i| (10.0 * i as f64, 2.0 * (-0.05 * i as f64 * 10.0).exp())),
            ));
        write_png_and_svg(&decay, dir, "decay").unwrap();
        write_png_and_svg(&time_history().with_size(480, 300), dir, "thumbnail").unwrap();
        let sweep = Chart::new(
            "Peak impact force over contact stiffness",
            "stiffness k (N/m)",
            "peak force F (N)",
        )
        .log_log()
        .with_series(Series::markers(
            "measured",
            (0..12).map(|i| {
                let k = 2e4 * 1.25f64.powi(i);
                (k, 3.0 * (k / 2e4).sqrt())
            }),
        ));
        write_png_and_svg(&sweep, dir, "sweep").unwrap();
    }
}
