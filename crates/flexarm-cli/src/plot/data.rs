//! Series data on its way to the canvas: cut at points that cannot be drawn,
//! clipped to the visible rectangle, and decimated to what the pixels can show.

use super::Scale;
use super::axis::{Interval, to_plot};

/// A point in plotting coordinates (or, after mapping, in pixels).
pub(super) type Point = (f64, f64);

/// Maps data points to plotting coordinates and cuts the sequence into runs
/// at every point that cannot be drawn on these scales (NaN, infinity, a
/// non-positive value on a log axis): such a point leaves a gap in a line
/// rather than a segment jumping across it.
pub(super) fn runs(points: &[(f64, f64)], x: Scale, y: Scale) -> Vec<Vec<Point>> {
    let mut runs = Vec::new();
    let mut current = Vec::new();
    for &(px, py) in points {
        match (to_plot(px, x), to_plot(py, y)) {
            (Some(tx), Some(ty)) => current.push((tx, ty)),
            _ => {
                if !current.is_empty() {
                    runs.push(std::mem::take(&mut current));
                }
            }
        }
    }
    if !current.is_empty() {
        runs.push(current);
    }
    runs
}

/// The rectangle of the visible axes, in plotting coordinates.
#[derive(Debug, Clone, Copy)]
pub(super) struct Window {
    pub x: Interval,
    pub y: Interval,
}

impl Window {
    pub fn contains(&self, (x, y): Point) -> bool {
        self.x.contains(x) && self.y.contains(y)
    }
}

/// Clips the segment `p`–`q` to the window (Liang–Barsky); `None` when no
/// part of it is visible.
fn clip_segment(p: Point, q: Point, w: &Window) -> Option<(Point, Point)> {
    let (dx, dy) = (q.0 - p.0, q.1 - p.1);
    let mut t0: f64 = 0.0;
    let mut t1: f64 = 1.0;
    let edges = [
        (-dx, p.0 - w.x.lo),
        (dx, w.x.hi - p.0),
        (-dy, p.1 - w.y.lo),
        (dy, w.y.hi - p.1),
    ];
    for (denominator, numerator) in edges {
        if denominator == 0.0 {
            if numerator < 0.0 {
                return None;
            }
        } else {
            let t = numerator / denominator;
            if denominator < 0.0 {
                t0 = t0.max(t);
            } else {
                t1 = t1.min(t);
            }
        }
    }
    // Unclipped ends are returned exactly (p + 1·(q − p) need not equal q),
    // so that consecutive segments still join.
    (t0 <= t1).then(|| {
        let a = if t0 > 0.0 {
            (p.0 + t0 * dx, p.1 + t0 * dy)
        } else {
            p
        };
        let b = if t1 < 1.0 {
            (p.0 + t1 * dx, p.1 + t1 * dy)
        } else {
            q
        };
        (a, b)
    })
}

/// Clips runs to the window: the visible pieces of each run, each a new run.
/// A run of a single point is kept when the point is visible.
pub(super) fn clip(runs: &[Vec<Point>], w: &Window) -> Vec<Vec<Point>> {
    let mut out = Vec::new();
    for run in runs {
        if let [only] = run.as_slice() {
            if w.contains(*only) {
                out.push(vec![*only]);
            }
            continue;
        }
        let mut current: Vec<Point> = Vec::new();
        for pair in run.windows(2) {
            let (p, q) = (pair[0], pair[1]);
            match clip_segment(p, q, w) {
                Some((a, b)) => {
                    if current.last() != Some(&a) {
                        if current.len() > 1 {
                            out.push(std::mem::take(&mut current));
                        }
                        current.clear();
                        current.push(a);
                    }
                    current.push(b);
                    if b != q {
                        out.push(std::mem::take(&mut current));
                    }
                }
                None => {
                    if current.len() > 1 {
                        out.push(std::mem::take(&mut current));
                    }
                    current.clear();
                }
            }
        }
        if current.len() > 1 {
            out.push(current);
        }
    }
    out
}

/// Reduces a polyline in canvas coordinates to at most four points per
/// column `column` canvas units wide (one output pixel; the M4 scheme): for
/// each stretch of consecutive points in one column it keeps the first, the
/// lowest, the highest and the last, in their original order. The drawn line
/// covers the same pixels, so the plot looks the same, but 10⁵ points become
/// a few thousand.
pub(super) fn decimate(run: &[Point], column: f64) -> Vec<Point> {
    let mut out = Vec::with_capacity(run.len().min(4096));
    let mut start = 0;
    while start < run.len() {
        let index = (run[start].0 / column).floor() as i64;
        let mut end = start + 1;
        while end < run.len() && (run[end].0 / column).floor() as i64 == index {
            end += 1;
        }
        let stretch = &run[start..end];
        let (mut low, mut high) = (0, 0);
        for (i, p) in stretch.iter().enumerate() {
            if p.1 < stretch[low].1 {
                low = i;
            }
            if p.1 > stretch[high].1 {
                high = i;
            }
        }
        let mut keep = [0, low.min(high), low.max(high), stretch.len() - 1];
        keep.sort_unstable();
        let mut previous = None;
        for i in keep {
            if previous != Some(i) {
                out.push(stretch[i]);
                previous = Some(i);
            }
        }
        start = end;
    }
    out
}

/// Marker positions in whole canvas units, keeping only the first marker
/// that falls on each output pixel (`pixel` canvas units wide): later ones
/// would be drawn over it.
pub(super) fn distinct_pixels(points: impl Iterator<Item = Point>, pixel: f64) -> Vec<(i32, i32)> {
    let mut seen = std::collections::HashSet::new();
    points
        .filter(|&(x, y)| seen.insert(((x / pixel).round() as i64, (y / pixel).round() as i64)))
        .map(|(x, y)| (x.round() as i32, y.round() as i32))
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    fn window() -> Window {
        Window {
            x: Interval { lo: 0.0, hi: 10.0 },
            y: Interval { lo: 0.0, hi: 10.0 },
        }
    }

    #[test]
    fn undrawable_points_leave_gaps() {
        let pts = [
            (1.0, 1.0),
            (2.0, f64::NAN),
            (3.0, 3.0),
            (4.0, 4.0),
            (f64::INFINITY, 5.0),
        ];
        let r = runs(&pts, Scale::Linear, Scale::Linear);
        assert_eq!(r, vec![vec![(1.0, 1.0)], vec![(3.0, 3.0), (4.0, 4.0)]]);
        let pts = [
            (1.0, 1.0),
            (2.0, 0.0),
            (3.0, -1.0),
            (4.0, 100.0),
            (5.0, 1000.0),
        ];
        let r = runs(&pts, Scale::Linear, Scale::Log10);
        assert_eq!(r.len(), 2);
        assert_eq!(r[1].len(), 2);
        assert!((r[1][1].1 - 3.0).abs() < 1e-12);
    }

    #[test]
    fn clipping_keeps_the_visible_pieces() {
        let run = vec![
            (-5.0, 5.0),
            (5.0, 5.0),
            (15.0, 5.0),
            (20.0, 5.0),
            (5.0, 5.0),
        ];
        let c = clip(&[run], &window());
        assert_eq!(
            c,
            vec![
                vec![(0.0, 5.0), (5.0, 5.0), (10.0, 5.0)],
                vec![(10.0, 5.0), (5.0, 5.0)]
            ]
        );
        // Entirely outside: nothing.
        assert!(clip(&[vec![(-1.0, -1.0), (-2.0, 20.0)]], &window()).is_empty());
        // Crossing a corner region diagonally.
        let c = clip(&[vec![(-5.0, 5.0), (5.0, 15.0)]], &window());
        assert!(c.is_empty() || c[0].len() == 2);
        // Inside: unchanged, even where p + (q - p) != q in floating point.
        let awkward = vec![(0.1, 0.7), (0.3, 0.2), (0.7, 0.1), (0.9, 0.3)];
        assert_eq!(
            clip(std::slice::from_ref(&awkward), &window()),
            vec![awkward]
        );
        let inside = vec![(1.0, 1.0), (2.0, 3.0), (4.0, 2.0)];
        assert_eq!(clip(std::slice::from_ref(&inside), &window()), vec![inside]);
        // Lone points are kept only when visible.
        assert_eq!(
            clip(&[vec![(1.0, 1.0)], vec![(11.0, 1.0)]], &window()),
            vec![vec![(1.0, 1.0)]]
        );
    }

    #[test]
    fn decimation_keeps_extremes_per_column() {
        // 1000 points in 10 columns, oscillating.
        let run: Vec<Point> = (0..1000)
            .map(|i| {
                (
                    i as f64 / 100.0,
                    if i % 2 == 0 { i as f64 } else { -(i as f64) },
                )
            })
            .collect();
        let d = decimate(&run, 1.0);
        assert!(d.len() <= 40, "{}", d.len());
        assert_eq!(d.first(), run.first());
        assert_eq!(d.last(), run.last());
        let max = run.iter().map(|p| p.1).fold(f64::MIN, f64::max);
        let min = run.iter().map(|p| p.1).fold(f64::MAX, f64::min);
        assert!(d.iter().any(|p| p.1 >= max) && d.iter().any(|p| p.1 <= min));
        // A line with at most one point per column is left alone.
        let sparse: Vec<Point> = (0..50)
            .map(|i| (2.0 * i as f64, (i as f64).sin()))
            .collect();
        assert_eq!(decimate(&sparse, 1.0), sparse);
        // Columns two canvas units wide: 5 columns.
        assert!(decimate(&run, 2.0).len() <= 20);
    }

    #[test]
    fn markers_on_one_pixel_are_drawn_once() {
        let p = distinct_pixels([(1.2, 1.0), (0.9, 1.1), (5.0, 5.0)].into_iter(), 1.0);
        assert_eq!(p, vec![(1, 1), (5, 5)]);
        // On a canvas of 4 units per pixel, 4.4 and 5.2 share pixel 1.
        let p = distinct_pixels([(4.4, 0.0), (5.2, 0.0), (9.0, 0.0)].into_iter(), 4.0);
        assert_eq!(p, vec![(4, 0), (9, 0)]);
    }
}
