//! `flexarm sweep`: the impulsive event (and optionally the finite motion) over a grid
//! of scenario parameters, in parallel, resumable, shardable.
//!
//! ```text
//! flexarm sweep SCENARIO --set KEY=START:STOP:COUNT [--set KEY=v1,v2,...] --out DIR
//!               [--simulate] [--elements N] [--threads N] [--shard I/N] [--plot OUTPUT:KEY]
//! flexarm sweep --merge SHARD_DIR... --out DIR [--plot OUTPUT:KEY]
//! ```
//!
//! # The grid
//!
//! Each `--set` is one axis: `KEY=START:STOP:COUNT` gives COUNT ≥ 1 equally spaced values
//! from START to STOP inclusive (START alone when COUNT is 1), `KEY=v1,v2,...` the values
//! listed. KEY is a dotted scenario key, an array element by its index
//! (`object.velocity.1`, the approach speed); see `flexarm::scenario::overrides`.
//! Several axes give their Cartesian product, the first varying slowest; a point's index
//! (from 0) is its position in that order. Every point is applied to the scenario and
//! validated before anything runs: an invalid point is an error naming the point, its
//! values, the key and what is wrong. `--shard I/N` runs the points whose index is
//! ≡ I − 1 (mod N). Points run in parallel on a rayon pool of `--threads` threads (all
//! cores by default), capped by the cores and by the points to run (the summary says
//! how many ran). A point whose solution fails (an indeterminate event, say) stops the
//! sweep with an error naming it (exit status 2); the rows already written stay. A
//! point whose integration stops early (`--simulate`) is a row like the others, with
//! the reason in its `simulation_failure` cell: when the sweep ends with such points,
//! it says how many and exits with status 1.
//!
//! # Files in DIR
//!
//! * `sweep.json`, written atomically at the start and again at the end: the sweep's
//!   definition — `format` (1), `scenario` (the canonical path of the file this run
//!   read), `scenario_fnv1a64` (FNV-1a hash of the file's bytes), `set` (per axis:
//!   `key`, `grid` as given, `values` as written in the CSV), `simulate`, `elements`
//!   (`--elements`, or null), `shard` ("I/N", "1/1" without `--shard`), `points` (the
//!   whole grid) and `shard_points` (this run's share) — and its state: `complete`
//!   (false until every point of the shard has its row in the sorted `sweep.csv` and
//!   the plots are drawn), `failed_points` (rows with a `simulation_failure`, counted
//!   when complete), and for a merge `merged_from` (the shard directories); and
//!   `columns`, the unit and meaning of every column of sweep.csv
//!   (`{"peak_tip_deflection": {"unit": "m", "meaning": …}, …}`).
//! * `sweep.csv`: a header, then one row per point. Columns: `point`, the swept keys in
//!   `--set` order, `continuous_<q>` for the 12 quantities q = `joint_rate` (rad/s),
//!   `tip_rate` (m/s), `object_velocity_x`, `object_velocity_y` (m/s),
//!   `contact_impulse_x`, `contact_impulse_y`, `joint_reaction_x`, `joint_reaction_y`
//!   (N s), `energy_before`, `energy_after` (J), `angular_momentum_before`,
//!   `angular_momentum_after` (kg m²/s); `fe_elements`; `fe_<q>` for the same 12; and with
//!   `--simulate` `peak_tip_deflection` (m), `peak_root_moment` (N m) (the
//!   continuous-time extremes of summary.json), `settle_time` (s, empty unless the joint
//!   ends the run stuck), `final_joint_angle` (rad), `impacts` (the number of impacts on
//!   stops, walls and the object) and `simulation_failure` (empty, or the reason the integration stopped, in double
//!   quotes). Numbers are in Rust's shortest round-trip form (`{}` of the f64, with an
//!   exponent outside [1e-4, 1e15)), so they read back bit for bit.
//! * `sweep-<OUTPUT>-vs-<KEY>.png` and `.svg` for each `--plot OUTPUT:KEY`: the column
//!   against the swept key, one series per combination of the other swept keys.
//! * `.flexarm.lock`: the directory's lock. A second sweep (or any command) into DIR
//!   while this one runs fails at once, exit status 2, naming DIR.
//!
//! # Writing and resuming
//!
//! While the sweep runs, each row is appended to `sweep.csv` and flushed as its point
//! finishes (in completion order), so a killed run loses at most the row being written.
//! When every point of the run is done, `sweep.csv` is rewritten atomically sorted by
//! point index: the same grid gives a byte-identical file whatever the thread count,
//! and whether or not it was interrupted. Off a terminal, a heartbeat line on stderr
//! every few seconds says how many points are done ([`crate::heartbeat`]).
//!
//! If `DIR/sweep.csv` exists, the run resumes it:
//! 1. `DIR/sweep.json` must exist and hold the same definition (the scenario's
//!    contents — under any path: a sweep moves between machines —, swept keys and
//!    values, `--simulate`, `--elements`, `--shard`; not `--threads`), or the command
//!    refuses, saying what differs.
//! 2. The header must be this sweep's. Every complete row must be a point of this sweep
//!    and shard, with its index and swept values, at most once; otherwise it is an error.
//!    The last line is dropped if it has no final newline or the wrong number of fields
//!    (a run killed while writing it), and the file is cut after the last good row.
//! 3. Only the missing points run; their rows are appended, then the file is sorted.
//!
//! # Merging shards
//!
//! `flexarm sweep --merge A B ... --out DIR` joins the outputs of the shards of one
//! sweep (`--shard 1/N` … `N/N`, run anywhere) into one `DIR/sweep.csv`, byte for byte
//! the file the whole sweep gives in one run, and a `sweep.json` of the whole sweep
//! (`shard` "1/1", `complete`), which a later `flexarm sweep` with the same arguments
//! resumes as finished. Checks, each an error naming the directory: every input is a
//! complete sweep (its `sweep.json` says so and `sweep.csv` has exactly its shard's
//! rows, each valid as on resume); all have the same definition (scenario contents,
//! swept keys and values, `--simulate`, `--elements`); no point is in two inputs, and
//! none is missing. DIR must not hold a sweep already.
//!
//! Test hook: with the environment variable `FLEXARM_SWEEP_ABORT_AFTER=k`, the process
//! exits abruptly (`std::process::exit(137)`, no cleanup, like a kill) right after the
//! k-th row of this run is flushed. The tests use it to interrupt a sweep deterministically.

mod grid;
mod merge;
mod plots;
mod table;

use super::{check_elements, cores, read_scenario_text, worker_threads};
use crate::format::num;
use crate::heartbeat::{self, Heartbeat};
use crate::output::{OutputDir, write_atomic};
use crate::plot::write_png_and_svg;
use anyhow::{Context, Result, anyhow, bail};
use flexarm::dynamics::simulate;
use flexarm::impulse::{solve_continuous, solve_fe};
use flexarm::scenario::{Scenario, overrides::set_number};
use grid::{Axis, Grid, Shard};
use indicatif::{ProgressBar, ProgressDrawTarget, ProgressStyle};
use plots::PlotSpec;
use rayon::prelude::*;
use serde::{Deserialize, Serialize};
use std::fmt;
use std::fs::{self, OpenOptions};
use std::io::{BufWriter, IsTerminal, Seek, SeekFrom, Write};
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicUsize, Ordering};
use std::sync::{Arc, Mutex};
use std::time::{Duration, Instant};
use table::Existing;

/// The environment variable of the test hook (module docs).
pub const ABORT_AFTER_VAR: &str = "FLEXARM_SWEEP_ABORT_AFTER";

/// Arguments of `flexarm sweep`.
#[derive(Debug, clap::Args)]
pub struct SweepArgs {
    /// Scenario file (TOML) the grid edits.
    #[arg(required_unless_present = "merge")]
    scenario: Option<PathBuf>,
    /// A swept key: KEY=START:STOP:COUNT (COUNT values, ends included) or KEY=v1,v2,...
    /// Repeat for a Cartesian product (the first varies slowest).
    #[arg(
        long = "set",
        value_name = "KEY=GRID",
        required_unless_present = "merge"
    )]
    set: Vec<String>,
    /// Output directory (sweep.csv, sweep.json, plots); an existing sweep there is resumed.
    #[arg(long, value_name = "DIR")]
    out: PathBuf,
    /// Also run the finite motion at every point (peak deflection and moment, settling).
    #[arg(long)]
    simulate: bool,
    /// Number of finite elements at every point (overrides discretization.elements).
    #[arg(long)]
    elements: Option<usize>,
    /// Worker threads (default: all cores; capped by the cores and the points to run).
    #[arg(long)]
    threads: Option<usize>,
    /// Run only the points with index ≡ I − 1 (mod N).
    #[arg(long, value_name = "I/N")]
    shard: Option<String>,
    /// Plot an output column against a swept key: OUTPUT:KEY (repeatable).
    #[arg(long, value_name = "OUTPUT:KEY")]
    plot: Vec<String>,
    /// Merge the outputs of a sweep's shards (directories) into --out, instead of running.
    #[arg(
        long,
        value_name = "SHARD_DIR",
        num_args = 1..,
        conflicts_with_all = ["scenario", "set", "simulate", "elements", "threads", "shard"]
    )]
    merge: Vec<PathBuf>,
    /// No progress bar, no heartbeat.
    #[arg(long)]
    quiet: bool,
}

/// Some points' integration stopped early: their rows are written, with the reason in
/// the `simulation_failure` column. `main` maps it to exit status 1.
#[derive(Debug, Clone, PartialEq)]
pub struct PartlyFailed {
    /// Points whose simulation failed.
    pub failed: usize,
    /// Points in the file.
    pub points: usize,
    /// The sweep's CSV file.
    pub csv: PathBuf,
}

impl fmt::Display for PartlyFailed {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(
            f,
            "{} of {} points failed: their simulation stopped early; the reasons are in the \
             simulation_failure column of {}",
            self.failed,
            self.points,
            self.csv.display()
        )
    }
}

impl std::error::Error for PartlyFailed {}

/// One grid point of this run, validated.
struct Point {
    index: usize,
    values: Vec<f64>,
    scenario: Scenario,
    /// Elements of the FE solution (and the simulation).
    elements: usize,
}

/// What the sweep is, and how far it got, as stored in sweep.json (module docs).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
struct Definition {
    format: u32,
    scenario: String,
    scenario_fnv1a64: String,
    set: Vec<AxisRecord>,
    simulate: bool,
    elements: Option<usize>,
    shard: String,
    points: usize,
    shard_points: usize,
    /// Every point of the shard has its row, sorted, and the plots are drawn.
    #[serde(default)]
    complete: bool,
    /// Rows with a simulation failure (when complete).
    #[serde(default)]
    failed_points: usize,
    /// The shard directories of a merge.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    merged_from: Vec<String>,
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
struct AxisRecord {
    key: String,
    grid: String,
    values: Vec<String>,
}

impl Definition {
    /// What differs from `stored`, one phrase each (the scenario's path and the grid's
    /// spelling do not count; the scenario's contents and the grid's values do).
    fn differences(&self, stored: &Definition) -> Vec<String> {
        let mut d = self.grid_differences(stored);
        if stored.shard != self.shard {
            d.push(format!("--shard was {}, now {}", stored.shard, self.shard));
        }
        d
    }

    /// The differences that make two outputs parts of different sweeps (all but the shard).
    fn grid_differences(&self, stored: &Definition) -> Vec<String> {
        let mut d = Vec::new();
        let differ = |what: &str, was: String, now: String| {
            (was != now).then(|| format!("{what} was {was}, now {now}"))
        };
        d.extend(differ(
            "format",
            stored.format.to_string(),
            self.format.to_string(),
        ));
        d.extend(differ(
            "the scenario's contents (FNV-1a hash)",
            stored.scenario_fnv1a64.clone(),
            self.scenario_fnv1a64.clone(),
        ));
        let axes = |set: &[AxisRecord]| {
            set.iter()
                .map(|a| format!("{}=[{}]", a.key, a.values.join(",")))
                .collect::<Vec<_>>()
                .join(" ")
        };
        // Compared in full, shown in short: an axis of more than six values by its first
        // three, its last and its count (a 1000-point axis would fill the terminal).
        let shown = |set: &[AxisRecord]| {
            set.iter()
                .map(|a| match a.values.as_slice() {
                    [a0, a1, a2, .., last] if a.values.len() > 6 => format!(
                        "{}=[{a0},{a1},{a2},…,{last}] ({} values)",
                        a.key,
                        a.values.len()
                    ),
                    v => format!("{}=[{}]", a.key, v.join(",")),
                })
                .collect::<Vec<_>>()
                .join(" ")
        };
        if axes(&stored.set) != axes(&self.set) {
            d.push(format!(
                "--set was {}, now {}",
                shown(&stored.set),
                shown(&self.set)
            ));
        }
        d.extend(differ(
            "--simulate",
            stored.simulate.to_string(),
            self.simulate.to_string(),
        ));
        let elements = |e: Option<usize>| e.map_or("none".into(), |n| n.to_string());
        d.extend(differ(
            "--elements",
            elements(stored.elements),
            elements(self.elements),
        ));
        d
    }

    /// The grid the definition's axes describe.
    fn grid(&self) -> Result<Grid> {
        let axes = self
            .set
            .iter()
            .map(|a| {
                let values = a
                    .values
                    .iter()
                    .map(|v| v.parse::<f64>().ok().filter(|x| x.is_finite()))
                    .collect::<Option<Vec<f64>>>()
                    .with_context(|| format!("the values of {} are not numbers", a.key))?;
                Ok(Axis {
                    key: a.key.clone(),
                    spec: a.grid.clone(),
                    values,
                })
            })
            .collect::<Result<Vec<_>>>()?;
        let grid = Grid::new(axes)?;
        if grid.len != self.points {
            bail!("its grid has {} points, it says {}", grid.len, self.points);
        }
        Ok(grid)
    }
}

/// Runs the command.
pub fn run(args: &SweepArgs) -> Result<()> {
    if !args.merge.is_empty() {
        return merge::run(&args.merge, &args.out, &args.plot);
    }
    let started = Instant::now();
    let axes = args
        .set
        .iter()
        .map(|s| Axis::parse(s))
        .collect::<Result<Vec<_>>>()?;
    let grid = Grid::new(axes)?;
    let shard = match &args.shard {
        Some(s) => Shard::parse(s)?,
        None => Shard::whole(),
    };
    if let Some(n) = args.elements {
        check_elements(n)?;
        if grid.axes.iter().any(|a| a.key == "discretization.elements") {
            bail!("--elements and --set discretization.elements: give one of them");
        }
    }
    if args.threads == Some(0) {
        bail!("--threads 0: must be ≥ 1");
    }
    let keys = grid.keys();
    let header = table::header(&keys, args.simulate);
    let header_line = header.join(",");
    let plot_specs = args
        .plot
        .iter()
        .map(|p| PlotSpec::parse(p, &header, &keys))
        .collect::<Result<Vec<_>>>()?;

    let path = args
        .scenario
        .as_ref()
        .context("give the SCENARIO file to sweep")?;
    let name = path.display().to_string();
    let text = read_scenario_text(path)?;
    let base = parse_table(&text, &name)?;
    let pool = |threads: usize| {
        rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .context("cannot start the worker threads")
    };
    let points = pool(worker_threads(args.threads, grid.len))?
        .install(|| validate(&grid, shard, &base, &name, args.elements))?;

    let out = &args.out;
    let _lock = OutputDir::lock(out)?;
    let mut definition = Definition {
        format: 1,
        scenario: fs::canonicalize(path)
            .unwrap_or_else(|_| path.clone())
            .display()
            .to_string(),
        scenario_fnv1a64: format!("{:016x}", fnv1a64(text.as_bytes())),
        set: grid
            .axes
            .iter()
            .map(|a| AxisRecord {
                key: a.key.clone(),
                grid: a.spec.clone(),
                values: a.values.iter().map(|&v| table::number(v)).collect(),
            })
            .collect(),
        simulate: args.simulate,
        elements: args.elements,
        shard: shard.to_string(),
        points: grid.len,
        shard_points: points.len(),
        complete: false,
        failed_points: 0,
        merged_from: Vec::new(),
    };
    let csv_path = out.join("sweep.csv");
    let json_path = out.join("sweep.json");
    let existing = if csv_path.exists() {
        check_definition(&json_path, &csv_path, &definition)?;
        let bytes =
            fs::read(&csv_path).with_context(|| format!("cannot read {}", csv_path.display()))?;
        table::read_existing(&bytes, &header_line, |i| {
            (i < grid.len && shard.contains(i)).then(|| table::point_cells(i, &grid.point(i)))
        })
        .with_context(|| format!("{}: cannot resume", csv_path.display()))?
    } else {
        Existing::default()
    };
    write_definition(&json_path, &definition)?;

    let done: std::collections::HashSet<usize> = existing.rows.iter().map(|r| r.0).collect();
    let todo: Vec<&Point> = points.iter().filter(|p| !done.contains(&p.index)).collect();
    let file = open_for_append(&csv_path, existing.keep, &header_line)?;
    let bar = progress_bar(todo.len(), args.quiet);
    let writer = Mutex::new(RowWriter {
        file,
        rows: Vec::with_capacity(todo.len()),
        abort_after: std::env::var(ABORT_AFTER_VAR)
            .ok()
            .and_then(|v| v.parse().ok()),
        path: csv_path.clone(),
    });
    let threads = worker_threads(args.threads, todo.len());
    let finished = Arc::new(AtomicUsize::new(0));
    let beat = {
        let finished = Arc::clone(&finished);
        let total = todo.len();
        Heartbeat::start(args.quiet, move |elapsed| {
            format!(
                "flexarm sweep: running for {}, {} of {total} points done",
                heartbeat::elapsed(elapsed),
                finished.load(Ordering::Relaxed)
            )
        })
    };
    let result = pool(threads)?.install(|| {
        todo.par_iter().try_for_each(|p| {
            let line = evaluate(p, args.simulate).with_context(|| {
                format!(
                    "{name}: point {} ({})",
                    p.index,
                    assignments(&keys, &p.values)
                )
            })?;
            writer
                .lock()
                .unwrap_or_else(|e| e.into_inner())
                .push(p.index, line)?;
            finished.fetch_add(1, Ordering::Relaxed);
            bar.inc(1);
            Ok::<(), anyhow::Error>(())
        })
    });
    drop(beat);
    bar.finish_and_clear();
    let run_now = writer.into_inner().unwrap_or_else(|e| e.into_inner()).rows;
    result?;

    let resumed = existing.rows.len();
    let mut rows: Vec<(usize, String)> = existing.rows.into_iter().chain(run_now).collect();
    rows.sort_by_key(|r| r.0);
    let ran = rows.len() - resumed;
    let lines: Vec<String> = rows.into_iter().map(|r| r.1).collect();
    write_csv(&csv_path, &header_line, &lines)?;

    let source = path
        .file_name()
        .map_or(name.clone(), |f| f.to_string_lossy().into_owned());
    let (plotted, not_plotted) = write_plots(&plot_specs, &header, &keys, &lines, &source, out)?;
    let failed = table::failures(&lines, args.simulate);
    definition.complete = true;
    definition.failed_points = failed;
    write_definition(&json_path, &definition)?;

    let mut files = vec![csv_path.display().to_string(), "sweep.json".into()];
    files.extend(plotted);
    let shard_note = (shard.count > 1).then(|| format!(", shard {shard}: {} points", points.len()));
    let threads_note = threads_note(args.threads, threads, todo.len());
    print!(
        "{}",
        summary(
            &format!("Sweep of {name}"),
            &grid,
            shard_note,
            &format!("{ran} run now on {threads_note}, {resumed} resumed"),
            started,
            &files,
            &not_plotted
        )
    );
    partly_failed(failed, lines.len(), &csv_path)
}

/// "2 threads", with why when fewer than asked for.
fn threads_note(requested: Option<usize>, threads: usize, work: usize) -> String {
    let plural = if threads == 1 { "" } else { "s" };
    let mut note = format!("{threads} thread{plural}");
    if let Some(r) = requested.filter(|&r| r > threads) {
        let mut by = Vec::new();
        if threads >= work.max(1) {
            by.push(format!("{work} point{}", if work == 1 { "" } else { "s" }));
        }
        if threads >= cores() {
            by.push(format!("{} cores", cores()));
        }
        note += &format!(" (--threads {r} capped by {})", by.join(" and "));
    }
    note
}

/// Ok, or the [`PartlyFailed`] error when some rows record a simulation failure.
fn partly_failed(failed: usize, points: usize, csv: &Path) -> Result<()> {
    if failed == 0 {
        return Ok(());
    }
    Err(PartlyFailed {
        failed,
        points,
        csv: csv.to_path_buf(),
    }
    .into())
}

/// Writes sweep.json atomically.
/// Adds `columns`: the unit and meaning of each column of sweep.csv.
fn write_definition(path: &Path, definition: &Definition) -> Result<()> {
    let keys: Vec<String> = definition.set.iter().map(|a| a.key.clone()).collect();
    let mut value = serde_json::to_value(definition)?;
    value["columns"] = table::column_docs(&table::header(&keys, definition.simulate), &keys);
    let json = serde_json::to_string_pretty(&value)? + "\n";
    write_atomic(path, json.as_bytes())
}

/// Writes sweep.csv atomically: the header, then the rows (each with its newline).
fn write_csv(path: &Path, header_line: &str, lines: &[String]) -> Result<()> {
    let mut csv =
        String::with_capacity(header_line.len() + 1 + lines.iter().map(String::len).sum::<usize>());
    csv.push_str(header_line);
    csv.push('\n');
    lines.iter().for_each(|l| csv.push_str(l));
    write_atomic(path, csv.as_bytes())
}

/// Draws the `--plot` charts; returns the files written and the charts left out
/// (no finite value to draw: an empty settle_time column, say).
fn write_plots(
    specs: &[PlotSpec],
    header: &[String],
    keys: &[String],
    lines: &[String],
    source: &str,
    out: &Path,
) -> Result<(Vec<String>, Vec<String>)> {
    let (mut plotted, mut not_plotted) = (Vec::new(), Vec::new());
    for spec in specs {
        let chart = spec.chart(header, keys, lines, source);
        if plots::drawable(&chart) {
            write_png_and_svg(&chart, out, &spec.stem())?;
            plotted.push(format!("{}.png/.svg", spec.stem()));
        } else {
            not_plotted.push(format!("{} (no finite values)", spec.stem()));
        }
    }
    Ok((plotted, not_plotted))
}

/// The summary on stdout: the grid, the points run now and resumed, wall time, files.
fn summary(
    title: &str,
    grid: &Grid,
    shard_note: Option<String>,
    points: &str,
    started: Instant,
    files: &[String],
    not_plotted: &[String],
) -> String {
    let sizes = grid
        .axes
        .iter()
        .map(|a| a.values.len().to_string())
        .collect::<Vec<_>>()
        .join(" × ");
    let keys = grid.keys().join(" × ");
    let axes = if grid.axes.len() == 1 {
        keys
    } else {
        format!("{keys} = {sizes}")
    };
    let mut text = format!(
        "{title}: {} points ({axes}){}\n",
        grid.len,
        shard_note.unwrap_or_default()
    );
    let rows = [
        ("points", points.to_string()),
        (
            "wall time",
            format!("{} s", num(started.elapsed().as_secs_f64(), 3)),
        ),
        ("wrote", files.join(", ")),
    ];
    for (k, v) in rows {
        text += &format!("  {k:<11}{v}\n");
    }
    for n in not_plotted {
        text += &format!("  {:<11}{n}\n", "not plotted");
    }
    text
}

/// The scenario's TOML table; a syntax error reads as `flexarm impulse` reports it.
fn parse_table(text: &str, name: &str) -> Result<toml::Table> {
    match text.parse::<toml::Table>() {
        Ok(t) => Ok(t),
        Err(e) => Err(match Scenario::from_toml_str(text, name) {
            Err(scenario_error) => anyhow::Error::new(scenario_error),
            Ok(_) => anyhow!("{name}: invalid TOML: {}", e.message().replace('\n', " ")),
        }),
    }
}

/// Applies and validates every grid point; returns this shard's points, or the error
/// of the lowest invalid point.
fn validate(
    grid: &Grid,
    shard: Shard,
    base: &toml::Table,
    name: &str,
    elements: Option<usize>,
) -> Result<Vec<Point>> {
    let keys = grid.keys();
    let check = |index: usize| -> Result<Option<Point>, String> {
        let values = grid.point(index);
        let at = || format!("{name}: point {index} ({})", assignments(&keys, &values));
        let mut t = base.clone();
        for (axis, &v) in grid.axes.iter().zip(&values) {
            set_number(&mut t, &axis.key, v)
                .map_err(|e| format!("{}: {}: {}", at(), e.key, e.message))?;
        }
        // `--elements` goes through the scenario's own checks (range and magnitudes).
        if let Some(n) = elements {
            set_number(&mut t, "discretization.elements", n as f64)
                .map_err(|e| format!("{}: --elements: {}", at(), e.message))?;
        }
        let scenario = Scenario::from_table(&t, name).map_err(|e| match e.key.is_empty() {
            true => format!("{}: {}", at(), e.message),
            false => format!("{}: {}: {}", at(), e.key, e.message),
        })?;
        Ok(shard.contains(index).then_some(Point {
            index,
            values,
            elements: scenario.elements,
            scenario,
        }))
    };
    let collected: Result<Vec<Point>, String> = (0..grid.len)
        .into_par_iter()
        .filter_map(|i| check(i).transpose())
        .collect();
    collected.map_err(|_| {
        // Some error was found; report the first in index order, whichever thread saw it.
        let first = (0..grid.len)
            .into_par_iter()
            .find_map_first(|i| check(i).err())
            .unwrap_or_default();
        anyhow!("{first}")
    })
}

/// `key = value, ...` of a point, for messages.
fn assignments(keys: &[String], values: &[f64]) -> String {
    keys.iter()
        .zip(values)
        .map(|(k, v)| format!("{k} = {}", table::number(*v)))
        .collect::<Vec<_>>()
        .join(", ")
}

/// The CSV row of one point (with its newline): both impulsive solutions and, with
/// `simulate`, the finite motion's summary. The sweep's core, deterministic per point.
fn evaluate(p: &Point, with_simulation: bool) -> Result<String> {
    let s = &p.scenario;
    let event = s.event_problem();
    let cont = solve_continuous(&event).context("continuous solution")?;
    let fe = solve_fe(&event, p.elements).context("finite-element solution")?;
    let mut cells = table::point_cells(p.index, &p.values);
    cells.extend(table::outcome_cells(&cont.outcome));
    cells.push(p.elements.to_string());
    cells.extend(table::outcome_cells(&fe.outcome));
    if with_simulation {
        let run = simulate(&s.problem, p.elements, &s.motion, &mut |_| {}).context("simulation")?;
        cells.extend(table::simulation_cells(&run.summary));
    }
    let mut line = cells.join(",");
    line.push('\n');
    Ok(line)
}

/// Refuses to resume a sweep.csv that is not this sweep's.
fn check_definition(json_path: &Path, csv_path: &Path, now: &Definition) -> Result<()> {
    let advice = "use another --out directory, or remove this one to start over";
    let text = fs::read_to_string(json_path).map_err(|e| {
        anyhow!(
            "{} exists but {} cannot be read ({e}): not a sweep of this tool to resume; {advice}",
            csv_path.display(),
            json_path.display()
        )
    })?;
    let stored: Definition = serde_json::from_str(&text).map_err(|e| {
        anyhow!(
            "{}: not a sweep definition ({e}); {advice}",
            json_path.display()
        )
    })?;
    let differences = now.differences(&stored);
    if !differences.is_empty() {
        bail!(
            "{} belongs to a different sweep ({}); {advice}",
            csv_path.display(),
            differences.join("; ")
        );
    }
    Ok(())
}

/// Opens sweep.csv for appending after its first `keep` bytes (the header and the good
/// rows), writing the header when `keep` is 0.
fn open_for_append(path: &Path, keep: u64, header_line: &str) -> Result<BufWriter<fs::File>> {
    let cannot = || format!("cannot write {}", path.display());
    let mut file = OpenOptions::new()
        .create(true)
        .truncate(false)
        .write(true)
        .open(path)
        .with_context(cannot)?;
    file.set_len(keep).with_context(cannot)?;
    file.seek(SeekFrom::End(0)).with_context(cannot)?;
    let mut file = BufWriter::new(file);
    if keep == 0 {
        file.write_all(header_line.as_bytes())
            .and_then(|_| file.write_all(b"\n"))
            .and_then(|_| file.flush())
            .with_context(cannot)?;
    }
    Ok(file)
}

/// The rows of this run: appended and flushed one at a time.
struct RowWriter {
    file: BufWriter<fs::File>,
    rows: Vec<(usize, String)>,
    abort_after: Option<usize>,
    path: PathBuf,
}

impl RowWriter {
    fn push(&mut self, index: usize, line: String) -> Result<()> {
        self.file
            .write_all(line.as_bytes())
            .and_then(|_| self.file.flush())
            .with_context(|| format!("cannot write {}", self.path.display()))?;
        self.rows.push((index, line));
        if self.abort_after == Some(self.rows.len()) {
            // The test hook (module docs): die like a killed process.
            std::process::exit(137);
        }
        Ok(())
    }
}

/// FNV-1a, 64 bits: a stable fingerprint of the scenario file (not a security hash).
fn fnv1a64(bytes: &[u8]) -> u64 {
    bytes.iter().fold(0xcbf2_9ce4_8422_2325, |h, &b| {
        (h ^ u64::from(b)).wrapping_mul(0x0000_0100_0000_01b3)
    })
}

/// A bar over the points to run, on stderr when it is a terminal (and not `--quiet`).
fn progress_bar(points: usize, quiet: bool) -> ProgressBar {
    if quiet || !std::io::stderr().is_terminal() {
        return ProgressBar::hidden();
    }
    let bar = ProgressBar::with_draw_target(Some(points as u64), ProgressDrawTarget::stderr());
    if let Ok(style) = ProgressStyle::with_template(
        "{spinner} sweeping [{elapsed}] {wide_bar} {pos}/{len} points, {eta} left",
    ) {
        bar.set_style(style);
    }
    bar.enable_steady_tick(Duration::from_millis(100));
    bar
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn fnv1a_matches_its_reference_values() {
        assert_eq!(fnv1a64(b""), 0xcbf2_9ce4_8422_2325);
        assert_eq!(fnv1a64(b"a"), 0xaf63_dc4c_8601_ec8c);
        assert_eq!(fnv1a64(b"foobar"), 0x8594_4171_f739_67e8);
    }

    #[test]
    fn definitions_say_what_differs() {
        let d = Definition {
            format: 1,
            scenario: "/a.toml".into(),
            scenario_fnv1a64: "00".into(),
            set: vec![AxisRecord {
                key: "object.mass".into(),
                grid: "0.5:1:2".into(),
                values: vec!["0.5".into(), "1".into()],
            }],
            simulate: false,
            elements: None,
            shard: "1/1".into(),
            points: 2,
            shard_points: 2,
            complete: false,
            failed_points: 0,
            merged_from: Vec::new(),
        };
        let mut respelled = d.clone();
        respelled.set[0].grid = "0.50:1.0:2".into();
        assert!(d.differences(&respelled).is_empty());
        let mut other = d.clone();
        other.set[0].values[1] = "2".into();
        other.simulate = true;
        let diff = d.differences(&other);
        assert_eq!(diff.len(), 2, "{diff:?}");
        assert!(diff[0].starts_with("--set was object.mass=[0.5,2], now object.mass=[0.5,1]"));
        // The same contents under another path, and the state, do not count.
        let mut moved = d.clone();
        moved.scenario = "/elsewhere/b.toml".into();
        moved.complete = true;
        moved.failed_points = 1;
        assert!(d.differences(&moved).is_empty());
        let mut shard = d.clone();
        shard.shard = "1/2".into();
        assert_eq!(d.differences(&shard), vec!["--shard was 1/2, now 1/1"]);
        assert!(d.grid_differences(&shard).is_empty());
    }

    #[test]
    fn thread_notes_say_what_capped_them() {
        assert_eq!(threads_note(None, 1, 5), "1 thread");
        assert_eq!(threads_note(Some(1), 1, 5), "1 thread");
        let c = cores();
        let used = worker_threads(Some(100_000), 3);
        let note = threads_note(Some(100_000), used, 3);
        assert!(note.starts_with(&format!("{used} thread")), "{note}");
        assert!(note.contains("--threads 100000 capped by"), "{note}");
        assert!(
            note.contains(if c >= 3 { "3 points" } else { "cores" }),
            "{note}"
        );
    }
}
