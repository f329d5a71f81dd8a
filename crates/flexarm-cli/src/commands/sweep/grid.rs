//! The sweep's grid: the `--set` axes, their Cartesian product in point-index order,
//! and the `--shard` that selects part of it.

use anyhow::{Context, Result, bail};

pub use flexarm::sweep::MAX_POINTS;

/// One swept key and its values, from `--set KEY=START:STOP:COUNT` or `--set KEY=v1,v2,...`.
#[derive(Debug, Clone, PartialEq)]
pub struct Axis {
    /// Dotted scenario key, e.g. `object.velocity.1`.
    pub key: String,
    /// The grid as given after `=` (kept for sweep.json).
    pub spec: String,
    /// The values, in sweep order.
    pub values: Vec<f64>,
}

impl Axis {
    /// Parses one `--set` argument.
    pub fn parse(arg: &str) -> Result<Self> {
        let syntax = "expected KEY=START:STOP:COUNT or KEY=v1,v2,...";
        let Some((key, spec)) = arg.split_once('=') else {
            bail!("--set {arg}: {syntax}");
        };
        let (key, spec) = (key.trim(), spec.trim());
        if key.is_empty() || spec.is_empty() {
            bail!("--set {arg}: {syntax}");
        }
        let number = |text: &str, what: &str| -> Result<f64> {
            let x: f64 = text
                .trim()
                .parse()
                .ok()
                .with_context(|| format!("--set {arg}: {what} {text:?} is not a number"))?;
            if !x.is_finite() {
                bail!("--set {arg}: {what} {text:?} is not a finite number");
            }
            Ok(x)
        };
        let values = if spec.contains(':') {
            let parts: Vec<&str> = spec.split(':').collect();
            let [start, stop, count] = parts[..] else {
                bail!("--set {arg}: {syntax}");
            };
            let (start, stop) = (number(start, "START")?, number(stop, "STOP")?);
            let count: usize =
                count.trim().parse().ok().with_context(|| {
                    format!("--set {arg}: COUNT {count:?} is not an integer ≥ 1")
                })?;
            if count == 0 {
                bail!("--set {arg}: COUNT must be ≥ 1, found 0");
            }
            if count > MAX_POINTS {
                bail!("--set {arg}: COUNT {count} exceeds {MAX_POINTS}");
            }
            linear(start, stop, count)
        } else {
            spec.split(',')
                .map(|v| number(v, "value"))
                .collect::<Result<Vec<f64>>>()?
        };
        Ok(Self {
            key: key.to_string(),
            spec: spec.to_string(),
            values,
        })
    }
}

/// `count` values from `start` to `stop` inclusive, equally spaced; `start` alone when
/// `count` is 1. The ends are exactly START and STOP; the interior values are weighted
/// means, (START (n − i) + STOP i) / n, so decimal steps come out as their nearest
/// doubles more often than START + i h does (0.1:0.5:5 gives 0.3, not 0.30000000000000004).
pub fn linear(start: f64, stop: f64, count: usize) -> Vec<f64> {
    let last = count.saturating_sub(1);
    (0..count)
        .map(|i| match i {
            0 => start,
            i if i == last => stop,
            i => (start * (last - i) as f64 + stop * i as f64) / last as f64,
        })
        .collect()
}

/// The Cartesian product of the axes; point indices count in that product with the
/// first axis varying slowest (row-major order).
#[derive(Debug, Clone, PartialEq)]
pub struct Grid {
    pub axes: Vec<Axis>,
    /// Number of points.
    pub len: usize,
}

impl Grid {
    /// The product of `axes` (at least one; keys distinct; at most [`MAX_POINTS`] points).
    pub fn new(axes: Vec<Axis>) -> Result<Self> {
        if axes.is_empty() {
            bail!("give at least one --set KEY=START:STOP:COUNT");
        }
        for (i, a) in axes.iter().enumerate() {
            if axes[..i].iter().any(|b| b.key == a.key) {
                bail!("--set {}: the key is set twice", a.key);
            }
        }
        let len = flexarm::sweep::grid_len(axes.iter().map(|a| a.values.len()))
            .with_context(|| format!("the grid has more than {MAX_POINTS} points"))?;
        Ok(Self { axes, len })
    }

    /// The swept keys, in `--set` order.
    pub fn keys(&self) -> Vec<String> {
        self.axes.iter().map(|a| a.key.clone()).collect()
    }

    /// The values of point `index` (< `len`), one per axis.
    pub fn point(&self, index: usize) -> Vec<f64> {
        let axes: Vec<&[f64]> = self.axes.iter().map(|a| a.values.as_slice()).collect();
        flexarm::sweep::point(&axes, index)
    }
}

/// `--shard I/N`: the points with index ≡ I − 1 (mod N).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Shard {
    /// I, from 1.
    pub index: usize,
    /// N.
    pub count: usize,
}

impl Shard {
    /// Parses `I/N` with 1 ≤ I ≤ N.
    pub fn parse(text: &str) -> Result<Self> {
        let parsed = text
            .split_once('/')
            .and_then(|(i, n)| Some((i.trim().parse().ok()?, n.trim().parse().ok()?)));
        let Some((index, count)) = parsed else {
            bail!("--shard {text}: expected I/N, two integers with 1 ≤ I ≤ N");
        };
        if index == 0 || index > count {
            bail!("--shard {text}: needs 1 ≤ I ≤ N");
        }
        Ok(Self { index, count })
    }

    /// The whole grid as one shard.
    pub fn whole() -> Self {
        Self { index: 1, count: 1 }
    }

    /// Whether point `index` belongs to this shard.
    pub fn contains(&self, point: usize) -> bool {
        point % self.count == self.index - 1
    }
}

impl std::fmt::Display for Shard {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "{}/{}", self.index, self.count)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn linear_grids_have_exact_ends_and_decimal_steps() {
        assert_eq!(linear(0.1, 0.5, 5), vec![0.1, 0.2, 0.3, 0.4, 0.5]);
        assert_eq!(linear(-0.76, -0.1, 2), vec![-0.76, -0.1]);
        assert_eq!(linear(2.0, 7.0, 1), vec![2.0]);
        assert_eq!(linear(1.0, 0.0, 3), vec![1.0, 0.5, 0.0]);
        assert_eq!(linear(-0.76, -0.1, 4), vec![-0.76, -0.54, -0.32, -0.1]);
        assert_eq!(linear(0.25, 1.0, 3), vec![0.25, 0.625, 1.0]);
    }

    #[test]
    fn axes_parse_ranges_and_lists() {
        let a = Axis::parse("object.velocity.1=-0.76:-0.1:3").unwrap();
        assert_eq!(a.key, "object.velocity.1");
        assert_eq!(a.values, vec![-0.76, -0.43, -0.1]);
        let a = Axis::parse("discretization.elements=5,10,20").unwrap();
        assert_eq!(a.values, vec![5.0, 10.0, 20.0]);
        assert_eq!(Axis::parse("arm.length=1").unwrap().values, vec![1.0]);
        for (bad, says) in [
            ("object.mass", "expected KEY=START:STOP:COUNT"),
            ("=1:2:3", "expected KEY="),
            ("object.mass=", "expected KEY="),
            ("object.mass=1:2", "expected KEY="),
            ("object.mass=1:2:3:4", "expected KEY="),
            ("object.mass=a:2:3", "START \"a\" is not a number"),
            ("object.mass=1:inf:3", "STOP \"inf\" is not a finite number"),
            ("object.mass=1:2:0", "COUNT must be ≥ 1, found 0"),
            ("object.mass=1:2:2.5", "COUNT \"2.5\" is not an integer"),
            ("object.mass=1,,2", "value \"\" is not a number"),
        ] {
            let e = Axis::parse(bad).unwrap_err().to_string();
            assert!(e.contains(says), "{bad}: {e}");
            assert!(!e.contains('\n'), "{e}");
        }
    }

    #[test]
    fn the_first_axis_varies_slowest() {
        let g = Grid::new(vec![
            Axis::parse("a=1,2").unwrap(),
            Axis::parse("b=10,20,30").unwrap(),
        ])
        .unwrap();
        assert_eq!(g.len, 6);
        let points: Vec<Vec<f64>> = (0..g.len).map(|i| g.point(i)).collect();
        assert_eq!(
            points,
            vec![
                vec![1.0, 10.0],
                vec![1.0, 20.0],
                vec![1.0, 30.0],
                vec![2.0, 10.0],
                vec![2.0, 20.0],
                vec![2.0, 30.0]
            ]
        );
        let twice = Grid::new(vec![
            Axis::parse("a=1,2").unwrap(),
            Axis::parse("a=3").unwrap(),
        ]);
        assert!(twice.unwrap_err().to_string().contains("set twice"));
    }

    #[test]
    fn shards_partition_the_grid() {
        assert!(Shard::parse("3/2").is_err());
        assert!(Shard::parse("0/2").is_err());
        assert!(Shard::parse("1-2").is_err());
        let shards: Vec<Shard> = ["1/3", "2/3", "3/3"]
            .iter()
            .map(|s| Shard::parse(s).unwrap())
            .collect();
        for p in 0..12 {
            let owners: Vec<usize> = shards
                .iter()
                .filter(|s| s.contains(p))
                .map(|s| s.index)
                .collect();
            assert_eq!(owners, vec![p % 3 + 1]);
        }
        assert!((0..5).all(|p| Shard::whole().contains(p)));
    }
}
