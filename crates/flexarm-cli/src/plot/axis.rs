//! Axes: the visible interval, tick positions and tick labels.
//!
//! Everything here works in *plotting coordinates*: the value itself on a
//! linear axis, its base-10 logarithm on a log axis. A log axis is therefore
//! linear in plotting coordinates, and only the ticks and labels know the
//! difference.

use super::Scale;

/// Relative margin added to each side of an automatic axis range.
const MARGIN: f64 = 0.05;

/// A span smaller than this fraction of the largest magnitude is treated as
/// zero (a constant series), so that tick labels never need 17 digits.
pub(super) const ZERO_SPAN: f64 = 1e-12;

/// Half-width, in decades, of the automatic range of a constant series on a
/// log axis.
const CONSTANT_HALF_DECADES: f64 = 0.5;

/// Upper bound on the number of ticks any axis produces (a guard against
/// pathological inputs, far above what a readable axis uses).
const MAX_TICKS: usize = 1000;

/// The visible interval of an axis in plotting coordinates, `lo < hi`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(super) struct Interval {
    pub lo: f64,
    pub hi: f64,
}

impl Interval {
    /// Whether `t` lies in the closed interval.
    pub fn contains(&self, t: f64) -> bool {
        self.lo <= t && t <= self.hi
    }

    /// Position of `t` as a fraction of the interval (0 at `lo`, 1 at `hi`).
    pub fn fraction(&self, t: f64) -> f64 {
        (t - self.lo) / (self.hi - self.lo)
    }
}

/// Ticks of one axis: major ticks carry a label and a grid line, minor ticks
/// only a lighter grid line.
#[derive(Debug, Clone, PartialEq)]
pub(super) struct Ticks {
    pub major: Vec<(f64, String)>,
    pub minor: Vec<f64>,
}

/// Maps a data value to plotting coordinates; `None` for values that cannot
/// be drawn on this scale (NaN, infinities, non-positive values on a log axis).
pub(super) fn to_plot(v: f64, scale: Scale) -> Option<f64> {
    if !v.is_finite() {
        return None;
    }
    match scale {
        Scale::Linear => Some(v),
        Scale::Log10 => (v > 0.0).then(|| v.log10()),
    }
}

/// The automatic interval for data spanning `[min, max]` (plotting
/// coordinates), with a margin of 5 % of the span on each side. A zero span
/// (constant data) gets a range around the value instead.
pub(super) fn auto_interval(min: f64, max: f64, scale: Scale) -> Interval {
    let span = max - min;
    let magnitude = min.abs().max(max.abs());
    if span <= magnitude * ZERO_SPAN || span <= f64::MIN_POSITIVE {
        let centre = 0.5 * (min + max);
        let half = match scale {
            Scale::Log10 => CONSTANT_HALF_DECADES,
            Scale::Linear if centre.abs() > f64::MIN_POSITIVE => 0.1 * centre.abs(),
            Scale::Linear => 1.0,
        };
        return Interval {
            lo: centre - half,
            hi: centre + half,
        };
    }
    Interval {
        lo: min - MARGIN * span,
        hi: max + MARGIN * span,
    }
}

/// The ticks of an axis showing `iv` on `scale`, aiming at about `target`
/// labelled ticks (at least 3 are asked for).
pub(super) fn ticks(iv: Interval, scale: Scale, target: usize) -> Ticks {
    let target = target.max(3);
    match scale {
        Scale::Linear => {
            let (values, exponent) = linear_ticks(iv.lo, iv.hi, target);
            Ticks {
                major: values
                    .iter()
                    .copied()
                    .zip(linear_labels(&values, exponent))
                    .collect(),
                minor: Vec::new(),
            }
        }
        Scale::Log10 => log_ticks(iv, target),
    }
}

/// A "nice" step (1, 2 or 5 times a power of ten) no smaller than `raw`,
/// returned as (step, decimal exponent of the step).
fn nice_step(raw: f64) -> (f64, i32) {
    let mut exponent = raw.log10().floor() as i32;
    let mantissa = raw / 10f64.powi(exponent);
    let nice = if mantissa <= 1.0 + 1e-9 {
        1.0
    } else if mantissa <= 2.0 + 1e-9 {
        2.0
    } else if mantissa <= 5.0 + 1e-9 {
        5.0
    } else {
        exponent += 1;
        1.0
    };
    (nice * 10f64.powi(exponent), exponent)
}

/// Multiples of a nice step inside `[lo, hi]`, with at most about `target`
/// of them; also returns the step's decimal exponent (for labelling).
fn linear_ticks(lo: f64, hi: f64, target: usize) -> (Vec<f64>, i32) {
    let (step, exponent) = nice_step((hi - lo) / target as f64);
    let first = (lo / step - 1e-9).ceil();
    let last = (hi / step + 1e-9).floor();
    let mut values = Vec::new();
    let mut i = first;
    while i <= last && values.len() < MAX_TICKS {
        values.push(i * step);
        i += 1.0;
    }
    (values, exponent)
}

/// Replaces ASCII hyphen-minus by the typographic minus sign U+2212.
fn typographic_minus(s: String) -> String {
    if s.contains('-') {
        s.replace('-', "\u{2212}")
    } else {
        s
    }
}

/// Labels for ticks that are multiples of a nice step with decimal exponent
/// `exponent`: all labels of an axis share one precision, and large or small
/// magnitudes use `2.5e−6` notation.
fn linear_labels(values: &[f64], exponent: i32) -> Vec<String> {
    let step = 10f64.powi(exponent);
    let max_abs = values.iter().fold(0.0f64, |m, v| m.max(v.abs()));
    let scientific = max_abs >= 1e5 || (max_abs < 1e-3 && max_abs > 0.0);
    values
        .iter()
        .map(|&v| {
            let v = if v.abs() < 1e-3 * step { 0.0 } else { v };
            let text = if scientific {
                if v == 0.0 {
                    return "0".to_string();
                }
                let e = v.abs().log10().floor() as i32;
                let decimals = (e - exponent).max(0) as usize;
                format!("{v:.decimals$e}")
            } else {
                let decimals = (-exponent).max(0) as usize;
                format!("{v:.decimals$}")
            };
            typographic_minus(text)
        })
        .collect()
}

/// Short labels for values of the form m·10^e with a one-digit mantissa m,
/// as used by the ticks of a log axis spanning only a few decades; the
/// labels of one axis are all plain (`0.02`, `500`) or all in exponent
/// notation (`2e4`, `1e5`), by the same rule as on linear axes.
fn short_labels(values: &[f64]) -> Vec<String> {
    let max = values.iter().fold(0.0f64, |m, v| m.max(v.abs()));
    let min = values.iter().fold(f64::INFINITY, |m, v| m.min(v.abs()));
    let scientific = max >= 1e5 || min < 1e-3;
    values
        .iter()
        .map(|&v| {
            let text = if scientific {
                format!("{v:.0e}")
            } else {
                let decimals = (-(v.abs().log10().floor() as i32)).max(0) as usize;
                format!("{v:.decimals$}")
            };
            typographic_minus(text)
        })
        .collect()
}

/// "10" followed by the exponent in superscript digits, e.g. `10⁻⁶`.
fn decade_label(exponent: i32) -> String {
    const SUPERSCRIPT: [char; 10] = ['⁰', '¹', '²', '³', '⁴', '⁵', '⁶', '⁷', '⁸', '⁹'];
    let mut label = String::from("10");
    if exponent < 0 {
        label.push('⁻');
    }
    for digit in exponent.unsigned_abs().to_string().chars() {
        let d = digit.to_digit(10).unwrap_or(0) as usize;
        label.push(SUPERSCRIPT[d]);
    }
    label
}

/// Ticks of a log axis (`iv` in decades). With three or more decades in view,
/// the decades are labelled (every second, fifth, ... decade when there are
/// many) and 2..9 times each decade give minor grid lines. With fewer, the
/// ticks fall on 1, 2, 5 (or 1..9) times a power of ten, and on a very narrow
/// range on linear nice numbers.
fn log_ticks(iv: Interval, target: usize) -> Ticks {
    let first = iv.lo.ceil() as i32;
    let last = iv.hi.floor() as i32;
    let decades = (last - first + 1).max(0);
    let all: Vec<i32> = (1..=9).collect();
    let candidates = |mantissas: &[i32]| -> Vec<(f64, f64)> {
        (first - 1..=last)
            .flat_map(|d| {
                mantissas.iter().map(move |&m| {
                    (
                        f64::from(m).log10() + f64::from(d),
                        f64::from(m) * 10f64.powi(d),
                    )
                })
            })
            .filter(|&(t, _)| iv.contains(t))
            .collect()
    };
    let one_two_five = candidates(&[1, 2, 5]);
    if decades >= 3 || (decades == 2 && one_two_five.len() > target) {
        let count = |stride: i32| (first..=last).filter(|d| d.rem_euclid(stride) == 0).count();
        let strides = [1, 2, 3, 5, 10, 20, 50, 100];
        let stride = strides
            .iter()
            .copied()
            .find(|&s| count(s) <= target && count(s) >= 2)
            .or_else(|| strides.iter().copied().find(|&s| count(s) <= target))
            .unwrap_or(100);
        let major = (first..=last)
            .filter(|d| d.rem_euclid(stride) == 0)
            .map(|d| (f64::from(d), decade_label(d)))
            .collect();
        let minor = if stride == 1 {
            (first - 1..=last)
                .flat_map(|d| (2..=9).map(move |m| f64::from(m).log10() + f64::from(d)))
                .filter(|&t| iv.contains(t))
                .collect()
        } else {
            (first..=last)
                .filter(|d| d.rem_euclid(stride) != 0)
                .map(f64::from)
                .collect()
        };
        return Ticks { major, minor };
    }

    // Few decades in view: mantissas times powers of ten.
    let chosen = if one_two_five.len() >= 3 {
        one_two_five
    } else {
        let mut nine = candidates(&all);
        if nine.len() > target {
            // Keep every second one, starting with the first.
            nine = nine.into_iter().step_by(2).collect();
        }
        nine
    };
    if chosen.len() >= 2 {
        let minor = candidates(&all)
            .into_iter()
            .map(|(t, _)| t)
            .filter(|t| chosen.iter().all(|(c, _)| (c - t).abs() > 1e-9))
            .collect();
        let values: Vec<f64> = chosen.iter().map(|&(_, v)| v).collect();
        let major = chosen
            .iter()
            .map(|&(t, _)| t)
            .zip(short_labels(&values))
            .collect();
        return Ticks { major, minor };
    }

    // A very narrow range: linear nice numbers, placed logarithmically.
    let (values, exponent) = linear_ticks(10f64.powf(iv.lo), 10f64.powf(iv.hi), target);
    let values: Vec<f64> = values.into_iter().filter(|&v| v > 0.0).collect();
    Ticks {
        major: values
            .iter()
            .map(|v| v.log10())
            .zip(linear_labels(&values, exponent))
            .collect(),
        minor: Vec::new(),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn labels(t: &Ticks) -> Vec<&str> {
        t.major.iter().map(|(_, s)| s.as_str()).collect()
    }

    fn close(a: f64, b: f64) -> bool {
        (a - b).abs() <= 8.0 * f64::EPSILON * a.abs().max(b.abs()).max(1.0)
    }

    #[test]
    fn plot_coordinates_skip_undrawable_values() {
        assert_eq!(to_plot(2.0, Scale::Linear), Some(2.0));
        assert_eq!(to_plot(-2.0, Scale::Linear), Some(-2.0));
        assert_eq!(to_plot(f64::NAN, Scale::Linear), None);
        assert_eq!(to_plot(f64::INFINITY, Scale::Linear), None);
        assert_eq!(to_plot(0.0, Scale::Log10), None);
        assert_eq!(to_plot(-1.0, Scale::Log10), None);
        assert!(close(to_plot(1000.0, Scale::Log10).unwrap(), 3.0));
    }

    #[test]
    fn auto_interval_adds_margin() {
        let iv = auto_interval(0.0, 10.0, Scale::Linear);
        assert!(close(iv.lo, -0.5) && close(iv.hi, 10.5), "{iv:?}");
    }

    #[test]
    fn constant_data_gets_a_nonzero_range() {
        let iv = auto_interval(3.0, 3.0, Scale::Linear);
        assert!(iv.lo < 3.0 && 3.0 < iv.hi);
        let iv = auto_interval(0.0, 0.0, Scale::Linear);
        assert!(close(iv.lo, -1.0) && close(iv.hi, 1.0));
        let iv = auto_interval(-2.0, -2.0, Scale::Log10);
        assert!(close(iv.lo, -2.5) && close(iv.hi, -1.5));
        // A span at the level of rounding noise counts as constant.
        let iv = auto_interval(1.0, 1.0 + 4.0 * f64::EPSILON, Scale::Linear);
        assert!(iv.hi - iv.lo > 0.1);
    }

    #[test]
    fn nice_steps_are_one_two_five() {
        let (s, e) = nice_step(0.13);
        assert!(close(s, 0.2) && e == -1);
        let (s, e) = nice_step(3.0);
        assert!(close(s, 5.0) && e == 0);
        let (s, e) = nice_step(7.0);
        assert!(close(s, 10.0) && e == 1);
        let (s, e) = nice_step(1.0);
        assert!(close(s, 1.0) && e == 0);
    }

    #[test]
    fn linear_labels_share_one_precision() {
        let t = ticks(
            Interval {
                lo: -0.05,
                hi: 1.05,
            },
            Scale::Linear,
            6,
        );
        assert_eq!(labels(&t), ["0.0", "0.2", "0.4", "0.6", "0.8", "1.0"]);
        let t = ticks(Interval { lo: -1.1, hi: 1.1 }, Scale::Linear, 5);
        assert_eq!(
            labels(&t),
            ["\u{2212}1.0", "\u{2212}0.5", "0.0", "0.5", "1.0"]
        );
        let t = ticks(Interval { lo: 0.0, hi: 100.0 }, Scale::Linear, 5);
        assert_eq!(labels(&t), ["0", "20", "40", "60", "80", "100"]);
    }

    #[test]
    fn small_and_large_magnitudes_use_exponent_notation() {
        let t = ticks(Interval { lo: 0.0, hi: 5e-6 }, Scale::Linear, 5);
        assert_eq!(
            labels(&t),
            [
                "0",
                "1e\u{2212}6",
                "2e\u{2212}6",
                "3e\u{2212}6",
                "4e\u{2212}6",
                "5e\u{2212}6"
            ]
        );
        let t = ticks(
            Interval {
                lo: 1.0e6,
                hi: 1.25e6,
            },
            Scale::Linear,
            5,
        );
        assert_eq!(
            labels(&t),
            ["1.00e6", "1.05e6", "1.10e6", "1.15e6", "1.20e6", "1.25e6"]
        );
        let t = ticks(
            Interval {
                lo: -3e-7,
                hi: 3e-7,
            },
            Scale::Linear,
            4,
        );
        assert_eq!(labels(&t), ["\u{2212}2e\u{2212}7", "0", "2e\u{2212}7"]);
    }

    #[test]
    fn labels_never_show_rounding_noise() {
        for (lo, hi) in [
            (0.1, 0.7),
            (1000.001, 1000.002),
            (-1e-9, 3e-9),
            (0.3, 0.30001),
        ] {
            let t = ticks(Interval { lo, hi }, Scale::Linear, 6);
            assert!(t.major.len() >= 2, "{lo}..{hi}: {:?}", labels(&t));
            for l in labels(&t) {
                assert!(l.chars().count() <= 12, "{lo}..{hi}: {l}");
            }
        }
    }

    #[test]
    fn ticks_stay_inside_the_interval() {
        let iv = Interval {
            lo: -0.37,
            hi: 2.91,
        };
        let t = ticks(iv, Scale::Linear, 7);
        assert!(t.major.iter().all(|&(v, _)| iv.contains(v)));
        assert!((3..=14).contains(&t.major.len()));
    }

    #[test]
    fn log_axis_labels_decades() {
        let t = ticks(Interval { lo: -6.2, hi: -1.8 }, Scale::Log10, 8);
        assert_eq!(labels(&t), ["10⁻⁶", "10⁻⁵", "10⁻⁴", "10⁻³", "10⁻²"]);
        // Minor grid at 2..9 times each decade, inside the range.
        assert!(t.minor.iter().any(|&m| close(m, 2f64.log10() - 6.0)));
        assert!(t.minor.iter().all(|&m| (-6.2..=-1.8).contains(&m)));
        assert_eq!(t.minor.len(), 3 + 4 * 8);
    }

    #[test]
    fn log_axis_with_many_decades_thins_labels() {
        let t = ticks(Interval { lo: -16.0, hi: 2.0 }, Scale::Log10, 6);
        assert!(t.major.len() <= 6 && t.major.len() >= 2, "{:?}", labels(&t));
        assert!(labels(&t).contains(&"10⁰"));
    }

    #[test]
    fn log_axis_within_one_decade() {
        let t = ticks(Interval { lo: 0.05, hi: 0.95 }, Scale::Log10, 6);
        assert_eq!(labels(&t), ["2", "4", "6", "8"]);
        assert!(t.major.len() >= 2, "{:?}", labels(&t));
        let t = ticks(Interval { lo: -1.1, hi: 0.8 }, Scale::Log10, 6);
        assert_eq!(labels(&t), ["0.1", "0.2", "0.5", "1", "2", "5"]);
        // One style of label per axis.
        let t = ticks(Interval { lo: 4.2, hi: 5.5 }, Scale::Log10, 6);
        assert_eq!(labels(&t), ["2e4", "5e4", "1e5", "2e5"]);
        let t = ticks(Interval { lo: -3.5, hi: -2.1 }, Scale::Log10, 6);
        assert_eq!(
            labels(&t),
            ["5e\u{2212}4", "1e\u{2212}3", "2e\u{2212}3", "5e\u{2212}3"]
        );
        // Very narrow: linear nice numbers.
        let t = ticks(Interval { lo: 0.0, hi: 0.01 }, Scale::Log10, 5);
        assert!(t.major.len() >= 2, "{:?}", labels(&t));
    }

    #[test]
    fn decade_labels_use_superscripts() {
        assert_eq!(decade_label(0), "10⁰");
        assert_eq!(decade_label(-12), "10⁻¹²");
        assert_eq!(decade_label(3), "10³");
    }
}
