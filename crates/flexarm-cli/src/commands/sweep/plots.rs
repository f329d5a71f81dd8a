//! `--plot OUTPUT:KEY`: one output column of `sweep.csv` against one swept key.

use super::table::{fields, key_unit, output_unit};
use crate::plot::{Chart, Series, Style};
use anyhow::{Result, bail};

/// One `--plot OUTPUT:KEY`.
#[derive(Debug, Clone, PartialEq)]
pub struct PlotSpec {
    /// The CSV column drawn on the y axis.
    pub output: String,
    /// The swept key on the x axis.
    pub key: String,
}

impl PlotSpec {
    /// Parses `OUTPUT:KEY` against the sweep's header and swept keys.
    pub fn parse(text: &str, header: &[String], keys: &[String]) -> Result<Self> {
        let Some((output, key)) = text.split_once(':') else {
            bail!(
                "--plot {text}: expected OUTPUT:KEY, e.g. continuous_tip_rate:{}",
                keys[0]
            );
        };
        let outputs: Vec<&str> = header
            .iter()
            .filter(|c| *c != "point" && *c != "simulation_failure" && !keys.contains(c))
            .map(String::as_str)
            .collect();
        if !outputs.contains(&output) {
            let hint = if output.is_empty() {
                String::new()
            } else if super::table::SIMULATION_COLUMNS.contains(&output) {
                " (a numeric column of --simulate: add --simulate)".into()
            } else {
                String::new()
            };
            bail!(
                "--plot {text}: \"{output}\" is not a numeric output column of this sweep{hint}; \
                 one of: {}",
                outputs.join(", ")
            );
        }
        if !keys.iter().any(|k| k == key) {
            bail!(
                "--plot {text}: \"{key}\" is not a swept key; one of: {}",
                keys.join(", ")
            );
        }
        Ok(Self {
            output: output.to_string(),
            key: key.to_string(),
        })
    }

    /// File stem of the chart in the output directory.
    pub fn stem(&self) -> String {
        format!("sweep-{}-vs-{}", self.output, self.key)
    }

    /// The chart from the CSV rows (lines with or without their newline), one series
    /// per combination of the other swept keys, in sweep order.
    pub fn chart(
        &self,
        header: &[String],
        keys: &[String],
        rows: &[String],
        source: &str,
    ) -> Chart {
        let column = |name: &str| header.iter().position(|c| c == name);
        let y_col = column(&self.output).unwrap_or(0);
        let x_col = column(&self.key).unwrap_or(0);
        let others: Vec<(String, usize)> = keys
            .iter()
            .filter(|k| **k != self.key)
            .filter_map(|k| Some((k.clone(), column(k)?)))
            .collect();
        let mut series: Vec<(String, Vec<(f64, f64)>)> = Vec::new();
        for row in rows {
            let Some(cells) = fields(row.trim_end_matches('\n')) else {
                continue;
            };
            let value = |i: usize| {
                cells
                    .get(i)
                    .and_then(|c| c.parse::<f64>().ok())
                    .unwrap_or(f64::NAN)
            };
            let label = others
                .iter()
                .map(|(k, i)| format!("{k} = {}", cells.get(*i).map_or("", String::as_str)))
                .collect::<Vec<_>>()
                .join(", ");
            let point = (value(x_col), value(y_col));
            match series.iter_mut().find(|(l, _)| *l == label) {
                Some((_, points)) => points.push(point),
                None => series.push((label, vec![point])),
            }
        }
        let with_unit = |name: &str, unit: Option<&str>| match unit {
            Some(u) if u != "–" => format!("{name} ({u})"),
            _ => name.to_string(),
        };
        let mut chart = Chart::new(
            format!("{} against {} (sweep of {source})", self.output, self.key),
            with_unit(&self.key, key_unit(&self.key)),
            with_unit(&self.output, output_unit(&self.output)),
        );
        for (label, mut points) in series {
            points.sort_by(|a, b| a.0.total_cmp(&b.0));
            let label = if label.is_empty() {
                self.output.clone()
            } else {
                label
            };
            chart = chart.with_series(Series::new(label, points, Style::LineMarkers));
        }
        chart
    }
}

/// Whether the chart has a point that can be drawn.
pub fn drawable(chart: &Chart) -> bool {
    chart
        .series
        .iter()
        .any(|s| s.points.iter().any(|(x, y)| x.is_finite() && y.is_finite()))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn header() -> (Vec<String>, Vec<String>) {
        let keys = vec!["a".to_string(), "b".to_string()];
        (super::super::table::header(&keys, false), keys)
    }

    #[test]
    fn specs_name_an_output_column_and_a_swept_key() {
        let (h, k) = header();
        let p = PlotSpec::parse("continuous_tip_rate:b", &h, &k).unwrap();
        assert_eq!(p.stem(), "sweep-continuous_tip_rate-vs-b");
        for (bad, says) in [
            ("continuous_tip_rate", "expected OUTPUT:KEY"),
            ("tip:b", "\"tip\" is not a numeric output column"),
            ("point:b", "not a numeric output column"),
            ("a:b", "not a numeric output column"),
            ("settle_time:a", "add --simulate"),
            ("fe_tip_rate:c", "\"c\" is not a swept key"),
        ] {
            let e = PlotSpec::parse(bad, &h, &k).unwrap_err().to_string();
            assert!(e.contains(says), "{bad}: {e}");
        }
    }

    #[test]
    fn one_series_per_combination_of_the_other_keys() {
        let (h, k) = header();
        let cells = |i: usize, a: f64, b: f64, y: f64| {
            let mut c = vec![i.to_string(), a.to_string(), b.to_string()];
            c.extend((3..h.len()).map(|_| y.to_string()));
            c.join(",")
        };
        let rows = vec![
            cells(0, 1.0, 10.0, 1.0),
            cells(1, 1.0, 20.0, 2.0),
            cells(2, 2.0, 10.0, 3.0),
            cells(3, 2.0, 20.0, 4.0),
        ];
        let p = PlotSpec::parse("continuous_tip_rate:b", &h, &k).unwrap();
        let c = p.chart(&h, &k, &rows, "x.toml");
        assert_eq!(c.series.len(), 2);
        assert_eq!(c.series[0].label, "a = 1");
        assert_eq!(c.series[1].points, vec![(10.0, 3.0), (20.0, 4.0)]);
        assert_eq!(c.x_label, "b");
        assert_eq!(c.y_label, "continuous_tip_rate (m/s)");
        assert!(drawable(&c));
    }
}
