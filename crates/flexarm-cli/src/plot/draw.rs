//! Validation of a chart, layout, and drawing onto any plotters backend.
//!
//! The layout is done here rather than with plotters' `ChartBuilder` so that
//! log axes, tick labels, clipping and decimation are under our control;
//! plotters provides the backends (bitmap, SVG), the primitives and the text.

use super::axis::{self, Interval, Ticks};
use super::data::{self, Point, Window};
use super::font::FAMILY;
use super::{Chart, Scale, Style};
use anyhow::{Result, anyhow, bail};
use plotters::coord::Shift;
use plotters::element::DashedPathElement;
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};
use std::fmt::Display;

/// Smallest and largest accepted chart side, in pixels.
pub(super) const MIN_SIDE: u32 = 120;
pub(super) const MAX_SIDE: u32 = 8192;

/// Series colours: the Okabe–Ito palette, distinguishable with the common
/// colour-vision deficiencies (M. Okabe, K. Ito, "Color Universal Design",
/// 2008), without its yellow, which is too pale on white.
pub(super) const PALETTE: [RGBColor; 7] = [
    RGBColor(0x00, 0x72, 0xB2), // blue
    RGBColor(0xD5, 0x5E, 0x00), // vermillion
    RGBColor(0x00, 0x9E, 0x73), // bluish green
    RGBColor(0xCC, 0x79, 0xA7), // reddish purple
    RGBColor(0xE6, 0x9F, 0x00), // orange
    RGBColor(0x56, 0xB4, 0xE9), // sky blue
    RGBColor(0x00, 0x00, 0x00), // black
];

const TEXT: RGBColor = RGBColor(0x1A, 0x1A, 0x1A);
const FRAME: RGBColor = RGBColor(0x40, 0x40, 0x40);
const GRID: RGBColor = RGBColor(0xDC, 0xDC, 0xDC);
const MINOR_GRID: RGBColor = RGBColor(0xF0, 0xF0, 0xF0);
const LEGEND_BORDER: RGBColor = RGBColor(0xC0, 0xC0, 0xC0);

/// Sizes in pixels of a 960 × 600 chart; other sizes scale them.
mod size {
    pub const TITLE: f64 = 24.0;
    pub const AXIS_LABEL: f64 = 20.0;
    pub const TICK_LABEL: f64 = 17.0;
    pub const LEGEND: f64 = 17.0;
    pub const MARGIN: f64 = 16.0;
    pub const GAP: f64 = 7.0;
    pub const TICK: f64 = 6.0;
    pub const LINE: f64 = 2.0;
    pub const FRAME: f64 = 1.2;
    pub const GRID: f64 = 1.0;
    pub const MARKER: f64 = 4.5;
    pub const DASH: f64 = 10.0;
    pub const DASH_GAP: f64 = 5.0;
    /// Three dashes and two gaps.
    pub const LEGEND_SAMPLE: f64 = 3.0 * DASH + 2.0 * DASH_GAP;
    pub const LEGEND_PAD: f64 = 9.0;
    pub const LEGEND_INSET: f64 = 10.0;
    /// Wanted spacing of labelled ticks along each axis.
    pub const X_TICK_SPACING: f64 = 100.0;
    pub const Y_TICK_SPACING: f64 = 60.0;
}

/// plotters' ab_glyph text lies about 0.11 of the font size higher than the
/// same text in an SVG viewer (its glyph baseline sits at half the font
/// size below the anchor's top); bitmap text is moved down by this much.
const BITMAP_TEXT_DROP: f64 = 0.11;

/// Marker shapes, cycled with the series index (colour and shape differ, so
/// series stay apart in greyscale too).
#[derive(Debug, Clone, Copy)]
enum Shape {
    Circle,
    Square,
    Triangle,
    Diamond,
}

const SHAPES: [Shape; 4] = [
    Shape::Circle,
    Shape::Square,
    Shape::Triangle,
    Shape::Diamond,
];

/// A chart checked and reduced to what is visible, in plotting coordinates.
#[derive(Debug)]
pub(super) struct Prepared {
    pub window: Window,
    pub series: Vec<PreparedSeries>,
}

#[derive(Debug)]
pub(super) struct PreparedSeries {
    pub label: String,
    pub style: Style,
    /// Visible pieces of the line; a single point is an isolated datum.
    pub lines: Vec<Vec<Point>>,
    /// Visible data points (for markers).
    pub markers: Vec<Point>,
}

/// Checks an explicitly given axis range and maps it to plotting coordinates.
fn given_interval(range: (f64, f64), scale: Scale, axis: &str) -> Result<Interval> {
    let (lo, hi) = range;
    if !(lo.is_finite() && hi.is_finite() && lo < hi) {
        bail!("the {axis} range ({lo}, {hi}) must be finite with lower < upper");
    }
    let Some((t_lo, t_hi)) = axis::to_plot(lo, scale).zip(axis::to_plot(hi, scale)) else {
        bail!("the {axis} range ({lo}, {hi}) must be positive on a log scale");
    };
    if t_hi - t_lo <= axis::ZERO_SPAN * t_lo.abs().max(t_hi.abs()) {
        bail!("the {axis} range ({lo}, {hi}) is too narrow for the precision of its values");
    }
    Ok(Interval { lo: t_lo, hi: t_hi })
}

/// The smallest interval holding all `values`, or `None` if there are none.
fn extent(values: impl Iterator<Item = f64>) -> Option<(f64, f64)> {
    values.fold(None, |acc, v| match acc {
        None => Some((v, v)),
        Some((lo, hi)) => Some((lo.min(v), hi.max(v))),
    })
}

fn check_span(iv: Interval, axis: &str) -> Result<Interval> {
    if (iv.hi - iv.lo).is_finite() && iv.lo.is_finite() && iv.hi.is_finite() && iv.hi > iv.lo {
        Ok(iv)
    } else {
        bail!(
            "the {axis} axis would span ({}, {}), a range too large to plot",
            iv.lo,
            iv.hi
        )
    }
}

/// Validates the chart and prepares its series for drawing.
pub(super) fn prepare(chart: &Chart) -> Result<Prepared> {
    for (side, value) in [("width", chart.width), ("height", chart.height)] {
        if !(MIN_SIDE..=MAX_SIDE).contains(&value) {
            bail!("chart {side} {value} px is outside {MIN_SIDE}..={MAX_SIDE} px");
        }
    }
    if chart.series.is_empty() {
        bail!("chart \"{}\" has no series", chart.title);
    }
    let mut all_runs = Vec::with_capacity(chart.series.len());
    for (i, s) in chart.series.iter().enumerate() {
        let name = if s.label.is_empty() {
            format!("#{}", i + 1)
        } else {
            format!("\"{}\"", s.label)
        };
        if s.points.is_empty() {
            bail!("series {name} of chart \"{}\" has no points", chart.title);
        }
        let runs = data::runs(&s.points, chart.x_scale, chart.y_scale);
        if runs.is_empty() {
            let log = chart.x_scale == Scale::Log10 || chart.y_scale == Scale::Log10;
            let what = if log {
                "finite points that are positive on its log axes"
            } else {
                "finite points"
            };
            bail!("series {name} of chart \"{}\" has no {what}", chart.title);
        }
        all_runs.push(runs);
    }
    let points = || all_runs.iter().flatten().flatten().copied();

    let x = match chart.x_range {
        Some(r) => given_interval(r, chart.x_scale, "x")?,
        None => {
            let (lo, hi) = extent(points().map(|p| p.0)).ok_or_else(|| anyhow!("no points"))?;
            axis::auto_interval(lo, hi, chart.x_scale)
        }
    };
    let x = check_span(x, "x")?;
    let y = match chart.y_range {
        Some(r) => given_interval(r, chart.y_scale, "y")?,
        None => {
            // With a given x range, fit y to what is visible in it.
            let visible = extent(points().filter(|p| x.contains(p.0)).map(|p| p.1));
            let (lo, hi) = visible
                .or_else(|| extent(points().map(|p| p.1)))
                .ok_or_else(|| anyhow!("no points"))?;
            axis::auto_interval(lo, hi, chart.y_scale)
        }
    };
    let y = check_span(y, "y")?;
    let window = Window { x, y };

    let series = chart
        .series
        .iter()
        .zip(&all_runs)
        .map(|(s, runs)| PreparedSeries {
            label: s.label.clone(),
            style: s.style,
            lines: data::clip(runs, &window),
            markers: runs
                .iter()
                .flatten()
                .copied()
                .filter(|&p| window.contains(p))
                .collect(),
        })
        .collect();
    Ok(Prepared { window, series })
}

/// How to draw: `k` multiplies every size of the 960 × 600 design (it folds
/// in the chart's size and the oversampling); the canvas has `oversample`
/// units per output pixel; `bitmap` selects the rasteriser work-arounds.
#[derive(Debug, Clone, Copy)]
pub(super) struct Canvas {
    pub k: f64,
    pub oversample: f64,
    pub bitmap: bool,
}

fn fail(e: impl Display) -> anyhow::Error {
    anyhow!("drawing the chart failed: {e}")
}

fn px(v: f64) -> i32 {
    v.round().clamp(-1e6, 1e6) as i32
}

/// The plot rectangle in pixels and the mapping from plotting coordinates.
#[derive(Debug, Clone, Copy)]
struct Frame {
    left: f64,
    right: f64,
    top: f64,
    bottom: f64,
    window: Window,
}

impl Frame {
    fn x(&self, t: f64) -> f64 {
        self.left + self.window.x.fraction(t) * (self.right - self.left)
    }
    fn y(&self, t: f64) -> f64 {
        self.bottom - self.window.y.fraction(t) * (self.bottom - self.top)
    }
    fn map(&self, (x, y): Point) -> Point {
        (self.x(x), self.y(y))
    }
}

struct Painter<'a, DB: DrawingBackend> {
    root: &'a DrawingArea<DB, Shift>,
    canvas: Canvas,
}

impl<DB: DrawingBackend> Painter<'_, DB> {
    fn s(&self, v: f64) -> f64 {
        v * self.canvas.k
    }

    fn width(&self, v: f64) -> u32 {
        self.s(v).round().max(1.0) as u32
    }

    fn font(&self, size: f64, bold: bool) -> TextStyle<'static> {
        let style = if bold {
            FontStyle::Bold
        } else {
            FontStyle::Normal
        };
        TextStyle::from((FAMILY, self.s(size), style).into_font()).color(&TEXT)
    }

    fn measure(&self, text: &str, font: &TextStyle) -> Result<(f64, f64)> {
        if text.is_empty() {
            return Ok((0.0, 0.0));
        }
        let (w, h) = self.root.estimate_text_size(text, font).map_err(fail)?;
        Ok((f64::from(w), f64::from(h)))
    }

    fn text(
        &self,
        text: &str,
        font: &TextStyle,
        anchor: (HPos, VPos),
        (x, y): Point,
    ) -> Result<()> {
        if text.is_empty() {
            return Ok(());
        }
        let drop = if self.canvas.bitmap {
            BITMAP_TEXT_DROP * font.font.get_size()
        } else {
            0.0
        };
        let font = font.pos(Pos::new(anchor.0, anchor.1));
        self.root
            .draw_text(text, &font, (px(x), px(y + drop)))
            .map_err(fail)
    }

    /// Text reading upwards, its top edge at `x`, centred on `y`.
    fn text_up(&self, text: &str, font: &TextStyle, (x, y): Point) -> Result<()> {
        if text.is_empty() {
            return Ok(());
        }
        let drop = if self.canvas.bitmap {
            BITMAP_TEXT_DROP * font.font.get_size()
        } else {
            0.0
        };
        let font = font
            .transform(FontTransform::Rotate270)
            .pos(Pos::new(HPos::Center, VPos::Top));
        self.root
            .draw_text(text, &font, (px(x + drop), px(y)))
            .map_err(fail)
    }

    fn line(&self, from: Point, to: Point, color: RGBColor, width: u32) -> Result<()> {
        let style = ShapeStyle {
            color: color.to_rgba(),
            filled: false,
            stroke_width: width,
        };
        self.root
            .draw(&PathElement::new(
                vec![(px(from.0), px(from.1)), (px(to.0), px(to.1))],
                style,
            ))
            .map_err(fail)
    }

    /// A polyline in pixels, solid or dashed.
    fn polyline(&self, points: &[(i32, i32)], color: RGBColor, dashed: bool) -> Result<()> {
        let width = self.width(size::LINE);
        let style = ShapeStyle {
            color: color.to_rgba(),
            filled: false,
            stroke_width: width,
        };
        if dashed {
            let element = DashedPathElement::new(
                points.iter().copied(),
                self.s(size::DASH),
                self.s(size::DASH_GAP),
                style,
            );
            return self.root.draw(&element).map_err(fail);
        }
        if !self.canvas.bitmap {
            return self
                .root
                .draw(&PathElement::new(points.to_vec(), style))
                .map_err(fail);
        }
        // plotters fills a wide bitmap polyline as one polygon, which shows
        // spikes and holes where a noisy line turns sharply; segment by
        // segment with round joins looks right.
        for pair in points.windows(2) {
            self.root
                .draw(&PathElement::new(vec![pair[0], pair[1]], style))
                .map_err(fail)?;
        }
        if width > 2 {
            let radius = (width / 2) as i32;
            for &p in points.iter().skip(1).take(points.len().saturating_sub(2)) {
                self.root
                    .draw(&Circle::new(p, radius, style.filled()))
                    .map_err(fail)?;
            }
        }
        Ok(())
    }

    fn marker(&self, (x, y): (i32, i32), shape: Shape, color: RGBColor) -> Result<()> {
        let r = self.s(size::MARKER);
        let style = color.filled();
        let at = |dx: f64, dy: f64| (x + px(dx * r), y + px(dy * r));
        match shape {
            Shape::Circle => self.root.draw(&Circle::new((x, y), px(r), style)),
            Shape::Square => self
                .root
                .draw(&Rectangle::new([at(-0.85, -0.85), at(0.85, 0.85)], style)),
            Shape::Triangle => self.root.draw(&Polygon::new(
                vec![at(0.0, -1.2), at(-1.1, 0.75), at(1.1, 0.75)],
                style,
            )),
            Shape::Diamond => self.root.draw(&Polygon::new(
                vec![at(0.0, -1.25), at(1.0, 0.0), at(0.0, 1.25), at(-1.0, 0.0)],
                style,
            )),
        }
        .map_err(fail)
    }
}

/// Chooses the number of labelled ticks so that labels keep apart.
fn fitted_ticks<DB: DrawingBackend>(
    p: &Painter<DB>,
    iv: Interval,
    scale: Scale,
    length: f64,
    spacing: f64,
    font: &TextStyle,
    horizontal: bool,
) -> Result<Ticks> {
    let mut target = ((length / p.s(spacing)).round() as usize).clamp(3, 10);
    loop {
        let ticks = axis::ticks(iv, scale, target);
        let mut widest: f64 = 0.0;
        for (_, label) in &ticks.major {
            let (w, h) = p.measure(label, font)?;
            widest = widest.max(if horizontal { w } else { h });
        }
        let positions: Vec<f64> = ticks
            .major
            .iter()
            .map(|(t, _)| iv.fraction(*t) * length)
            .collect();
        let closest = positions
            .windows(2)
            .map(|w| (w[1] - w[0]).abs())
            .fold(f64::INFINITY, f64::min);
        if target <= 3 || widest + p.s(2.0 * size::GAP) <= closest {
            return Ok(ticks);
        }
        target -= 1;
    }
}

/// Draws `chart` (already prepared) onto `root`.
/// The fonts of one drawing.
struct Fonts {
    title: TextStyle<'static>,
    tick: TextStyle<'static>,
    label: TextStyle<'static>,
    legend: TextStyle<'static>,
}

/// Where everything goes.
struct Layout {
    frame: Frame,
    x_ticks: Ticks,
    y_ticks: Ticks,
    /// Top of the space between the title and the plot (for a legend row).
    below_title: f64,
}

/// Places title, axes and plot for a canvas of `w × h` pixels, keeping
/// `reserved` pixels free between the title and the plot.
fn layout<DB: DrawingBackend>(
    p: &Painter<DB>,
    chart: &Chart,
    prepared: &Prepared,
    fonts: &Fonts,
    reserved: f64,
) -> Result<Layout> {
    let (w, h) = p.root.dim_in_pixel();
    let (w, h) = (f64::from(w), f64::from(h));
    let margin = p.s(size::MARGIN);
    let gap = p.s(size::GAP);
    let tick = p.s(size::TICK);
    let (_, title_h) = p.measure(&chart.title, &fonts.title)?;
    let (_, tick_h) = p.measure("0123456789", &fonts.tick)?;
    let (_, x_label_h) = p.measure(&chart.x_label, &fonts.label)?;
    let (_, y_label_h) = p.measure(&chart.y_label, &fonts.label)?;

    let below_title = margin
        + if chart.title.is_empty() {
            0.0
        } else {
            title_h + 1.6 * gap
        };
    let top = below_title.max(margin + gap) + reserved;
    let bottom = h - margin - x_label_h - 1.5 * gap - tick_h - gap - tick;
    let window = prepared.window;
    let y_ticks = fitted_ticks(
        p,
        window.y,
        chart.y_scale,
        bottom - top,
        size::Y_TICK_SPACING,
        &fonts.tick,
        false,
    )?;
    let mut y_tick_w: f64 = 0.0;
    for (_, label) in &y_ticks.major {
        y_tick_w = y_tick_w.max(p.measure(label, &fonts.tick)?.0);
    }
    let left = margin + y_label_h + 1.5 * gap + y_tick_w + gap + tick;
    let right = w - 1.75 * margin;
    if right - left < p.s(40.0) || bottom - top < p.s(40.0) {
        bail!(
            "chart \"{}\" is too small ({w} × {h} px) for its labels",
            chart.title
        );
    }
    let x_ticks = fitted_ticks(
        p,
        window.x,
        chart.x_scale,
        right - left,
        size::X_TICK_SPACING,
        &fonts.tick,
        true,
    )?;
    let frame = Frame {
        left,
        right,
        top,
        bottom,
        window,
    };
    Ok(Layout {
        frame,
        x_ticks,
        y_ticks,
        below_title,
    })
}

/// A series in pixels: its polylines (decimated when denser than the
/// pixels) and its marker positions.
struct Projected {
    lines: Vec<Vec<(i32, i32)>>,
    markers: Vec<(i32, i32)>,
}

fn project(prepared: &Prepared, frame: &Frame, oversample: f64) -> Vec<Projected> {
    let columns = ((frame.right - frame.left) / oversample).max(1.0);
    prepared
        .series
        .iter()
        .map(|s| {
            let lines = if s.style.has_line() {
                s.lines
                    .iter()
                    .map(|run| {
                        let pixels: Vec<Point> = run.iter().map(|&q| frame.map(q)).collect();
                        let pixels = if pixels.len() as f64 > 2.0 * columns {
                            data::decimate(&pixels, oversample)
                        } else {
                            pixels
                        };
                        pixels.iter().map(|&(x, y)| (px(x), px(y))).collect()
                    })
                    .collect()
            } else {
                Vec::new()
            };
            let markers = if s.style.has_markers() {
                data::distinct_pixels(s.markers.iter().map(|&q| frame.map(q)), oversample)
            } else {
                Vec::new()
            };
            Projected { lines, markers }
        })
        .collect()
}

/// Number of drawn segments and markers that touch the rectangle
/// `[x0, x1] × [y0, y1]` (pixels).
fn crowding(projected: &[Projected], x0: f64, x1: f64, y0: f64, y1: f64) -> usize {
    let window = Window {
        x: Interval { lo: x0, hi: x1 },
        y: Interval { lo: y0, hi: y1 },
    };
    let as_f = |p: &(i32, i32)| (f64::from(p.0), f64::from(p.1));
    let mut n = 0;
    for s in projected {
        for line in &s.lines {
            let points: Vec<Point> = line.iter().map(as_f).collect();
            n += points.iter().filter(|q| window.contains(**q)).count();
            n += points
                .windows(2)
                .filter(|pair| !data::clip(&[pair.to_vec()], &window).is_empty())
                .count();
        }
        n += s
            .markers
            .iter()
            .map(as_f)
            .filter(|q| window.contains(*q))
            .count();
    }
    n
}

/// One legend entry: series index and label width.
struct Entry {
    index: usize,
    text_w: f64,
}

/// The legend's geometry: entries, their row height and sample length.
struct Legend {
    entries: Vec<Entry>,
    row: f64,
    sample: f64,
}

impl Legend {
    fn new<DB: DrawingBackend>(
        p: &Painter<DB>,
        prepared: &Prepared,
        font: &TextStyle,
    ) -> Result<Option<Self>> {
        if prepared.series.len() < 2 {
            return Ok(None);
        }
        let mut entries = Vec::new();
        let mut text_h: f64 = 0.0;
        for (index, s) in prepared.series.iter().enumerate() {
            if s.label.is_empty() {
                continue;
            }
            let (text_w, h) = p.measure(&s.label, font)?;
            text_h = text_h.max(h);
            entries.push(Entry { index, text_w });
        }
        if entries.is_empty() {
            return Ok(None);
        }
        let row = text_h.max(2.5 * p.s(size::MARKER)) + 0.6 * p.s(size::GAP);
        Ok(Some(Self {
            entries,
            row,
            sample: p.s(size::LEGEND_SAMPLE),
        }))
    }

    /// Size of the boxed, one-entry-per-row form.
    fn box_size<DB: DrawingBackend>(&self, p: &Painter<DB>) -> (f64, f64) {
        let pad = p.s(size::LEGEND_PAD);
        let text_w = self.entries.iter().fold(0.0f64, |m, e| m.max(e.text_w));
        let w = pad + self.sample + p.s(size::GAP) + text_w + pad;
        let h = 2.0 * pad + self.row * self.entries.len() as f64 - 0.6 * p.s(size::GAP);
        (w, h)
    }

    fn entry_w<DB: DrawingBackend>(&self, p: &Painter<DB>, e: &Entry) -> f64 {
        self.sample + p.s(size::GAP) + e.text_w
    }

    /// Entries wrapped into rows of at most `width` pixels (the row form).
    fn rows<DB: DrawingBackend>(&self, p: &Painter<DB>, width: f64) -> Vec<Vec<usize>> {
        let spacing = p.s(3.0 * size::GAP);
        let mut rows: Vec<Vec<usize>> = Vec::new();
        let mut used = 0.0;
        for (i, e) in self.entries.iter().enumerate() {
            let w = self.entry_w(p, e);
            match rows.last_mut() {
                Some(row) if used + spacing + w <= width => {
                    row.push(i);
                    used += spacing + w;
                }
                _ => {
                    rows.push(vec![i]);
                    used = w;
                }
            }
        }
        rows
    }

    /// Draws entry `e` with its sample starting at `x`, centred on `yc`.
    fn entry<DB: DrawingBackend>(
        &self,
        p: &Painter<DB>,
        prepared: &Prepared,
        font: &TextStyle,
        e: &Entry,
        x: f64,
        yc: f64,
    ) -> Result<()> {
        let s = &prepared.series[e.index];
        let color = PALETTE[e.index % PALETTE.len()];
        if s.style.has_line() {
            let line = [(px(x), px(yc)), (px(x + self.sample), px(yc))];
            p.polyline(&line, color, s.style == Style::Dashed)?;
        }
        if s.style.has_markers() {
            p.marker(
                (px(x + 0.5 * self.sample), px(yc)),
                SHAPES[e.index % SHAPES.len()],
                color,
            )?;
        }
        p.text(
            &s.label,
            font,
            (HPos::Left, VPos::Center),
            (x + self.sample + p.s(size::GAP), yc),
        )
    }
}

/// Where the legend goes: a box in a corner of the plot that no data
/// touches, or else rows between the title and the plot.
enum Placement {
    Corner(f64, f64),
    Rows(Vec<Vec<usize>>),
}

/// Draws `chart` (already prepared) onto `root`.
pub(super) fn draw<DB: DrawingBackend>(
    root: &DrawingArea<DB, Shift>,
    chart: &Chart,
    prepared: &Prepared,
    canvas: Canvas,
) -> Result<()> {
    let p = Painter { root, canvas };
    let (w, h) = root.dim_in_pixel();
    let (w, h) = (f64::from(w), f64::from(h));
    let margin = p.s(size::MARGIN);
    let gap = p.s(size::GAP);
    let tick = p.s(size::TICK);

    // The title shrinks to fit the width if need be.
    let mut title = p.font(size::TITLE, true);
    let (title_w, _) = p.measure(&chart.title, &title)?;
    if title_w > w - 2.0 * margin {
        title = p.font(size::TITLE * ((w - 2.0 * margin) / title_w).max(0.4), true);
    }
    let fonts = Fonts {
        title,
        tick: p.font(size::TICK_LABEL, false),
        label: p.font(size::AXIS_LABEL, false),
        legend: p.font(size::LEGEND, false),
    };

    let mut lay = layout(&p, chart, prepared, &fonts, 0.0)?;
    let mut projected = project(prepared, &lay.frame, canvas.oversample);
    let legend = Legend::new(&p, prepared, &fonts.legend)?;
    let mut placement = None;
    if let Some(legend) = &legend {
        let (bw, bh) = legend.box_size(&p);
        let f = lay.frame;
        let inset = p.s(size::LEGEND_INSET);
        let (xl, xr) = (f.left + inset, f.right - inset - bw);
        let (yt, yb) = (f.top + inset, f.bottom - inset - bh);
        let fits = xr > xl && yb > yt;
        let free = [(xr, yt), (xl, yt), (xr, yb), (xl, yb)]
            .into_iter()
            .find(|&(x, y)| fits && crowding(&projected, x, x + bw, y, y + bh) == 0);
        placement = Some(match free {
            Some((x, y)) => Placement::Corner(x, y),
            None => {
                // Rows above the plot; the plot's width barely depends on
                // its height, so wrapping at the first width is final after
                // one more layout at most.
                let mut rows = legend.rows(&p, f.right - f.left);
                for _ in 0..3 {
                    let reserved = legend.row * rows.len() as f64 + 0.6 * gap;
                    lay = layout(&p, chart, prepared, &fonts, reserved)?;
                    let again = legend.rows(&p, lay.frame.right - lay.frame.left);
                    if again.len() == rows.len() {
                        rows = again;
                        break;
                    }
                    rows = again;
                }
                projected = project(prepared, &lay.frame, canvas.oversample);
                Placement::Rows(rows)
            }
        });
    }
    let Layout {
        frame,
        x_ticks,
        y_ticks,
        below_title,
    } = lay;
    let Frame {
        left,
        right,
        top,
        bottom,
        ..
    } = frame;

    root.fill(&WHITE).map_err(fail)?;

    // Grid: minor lines first, then major ones.
    let grid_w = p.width(size::GRID);
    for &t in &x_ticks.minor {
        p.line((frame.x(t), top), (frame.x(t), bottom), MINOR_GRID, grid_w)?;
    }
    for &t in &y_ticks.minor {
        p.line((left, frame.y(t)), (right, frame.y(t)), MINOR_GRID, grid_w)?;
    }
    for (t, _) in &x_ticks.major {
        p.line((frame.x(*t), top), (frame.x(*t), bottom), GRID, grid_w)?;
    }
    for (t, _) in &y_ticks.major {
        p.line((left, frame.y(*t)), (right, frame.y(*t)), GRID, grid_w)?;
    }

    // Series: lines, then markers on top.
    for (i, (s, pixels)) in prepared.series.iter().zip(&projected).enumerate() {
        let color = PALETTE[i % PALETTE.len()];
        for line in &pixels.lines {
            if let [only] = line.as_slice() {
                let radius = px(p.s(size::LINE)).max(1);
                root.draw(&Circle::new(*only, radius, color.filled()))
                    .map_err(fail)?;
            } else {
                p.polyline(line, color, s.style == Style::Dashed)?;
            }
        }
        for &m in &pixels.markers {
            p.marker(m, SHAPES[i % SHAPES.len()], color)?;
        }
    }

    // Frame, ticks and their labels.
    let frame_w = p.width(size::FRAME);
    p.line((left, top), (right, top), FRAME, frame_w)?;
    p.line((right, top), (right, bottom), FRAME, frame_w)?;
    p.line((right, bottom), (left, bottom), FRAME, frame_w)?;
    p.line((left, bottom), (left, top), FRAME, frame_w)?;
    for (t, label) in &x_ticks.major {
        let x = frame.x(*t);
        p.line((x, bottom), (x, bottom + tick), FRAME, frame_w)?;
        p.text(
            label,
            &fonts.tick,
            (HPos::Center, VPos::Top),
            (x, bottom + tick + gap),
        )?;
    }
    for (t, label) in &y_ticks.major {
        let y = frame.y(*t);
        p.line((left - tick, y), (left, y), FRAME, frame_w)?;
        p.text(
            label,
            &fonts.tick,
            (HPos::Right, VPos::Center),
            (left - tick - gap, y),
        )?;
    }

    // Axis labels and title (centred on the plot, kept on the canvas).
    let x_label_at = (0.5 * (left + right), h - margin);
    p.text(
        &chart.x_label,
        &fonts.label,
        (HPos::Center, VPos::Bottom),
        x_label_at,
    )?;
    p.text_up(&chart.y_label, &fonts.label, (margin, 0.5 * (top + bottom)))?;
    let (title_w, _) = p.measure(&chart.title, &fonts.title)?;
    let lo = margin + 0.5 * title_w;
    let hi = (w - margin - 0.5 * title_w).max(lo);
    let title_x = (0.5 * (left + right)).clamp(lo, hi);
    p.text(
        &chart.title,
        &fonts.title,
        (HPos::Center, VPos::Top),
        (title_x, margin),
    )?;

    match (legend, placement) {
        (Some(legend), Some(Placement::Corner(x, y))) => {
            let (bw, bh) = legend.box_size(&p);
            let corners = [(px(x), px(y)), (px(x + bw), px(y + bh))];
            let fill = ShapeStyle {
                color: WHITE.mix(0.92),
                filled: true,
                stroke_width: 0,
            };
            root.draw(&Rectangle::new(corners, fill)).map_err(fail)?;
            let border = ShapeStyle {
                color: LEGEND_BORDER.to_rgba(),
                filled: false,
                stroke_width: p.width(1.0),
            };
            root.draw(&Rectangle::new(corners, border)).map_err(fail)?;
            let pad = p.s(size::LEGEND_PAD);
            for (r, e) in legend.entries.iter().enumerate() {
                let yc = y + pad + legend.row * r as f64 + 0.5 * (legend.row - 0.6 * gap);
                legend.entry(&p, prepared, &fonts.legend, e, x + pad, yc)?;
            }
        }
        (Some(legend), Some(Placement::Rows(rows))) => {
            let spacing = p.s(3.0 * size::GAP);
            for (r, row) in rows.iter().enumerate() {
                let widths: Vec<f64> = row
                    .iter()
                    .map(|&i| legend.entry_w(&p, &legend.entries[i]))
                    .collect();
                let total = widths.iter().sum::<f64>() + spacing * (row.len() as f64 - 1.0);
                let mut x = 0.5 * (left + right - total);
                let yc = below_title + legend.row * (r as f64 + 0.5) - 0.3 * gap;
                for (&i, w) in row.iter().zip(&widths) {
                    legend.entry(&p, prepared, &fonts.legend, &legend.entries[i], x, yc)?;
                    x += w + spacing;
                }
            }
        }
        _ => {}
    }
    Ok(())
}
