//! `flexarm sweep --merge SHARD_DIR... --out DIR`: the outputs of a sweep's shards
//! joined into the whole sweep's `sweep.csv` and `sweep.json`, with the consistency
//! checks of the [module docs](super).

use super::grid::{Grid, Shard};
use super::plots::PlotSpec;
use super::{Definition, partly_failed, summary, table, write_csv, write_definition, write_plots};
use crate::output::OutputDir;
use anyhow::{Context, Result, anyhow, bail};
use std::fs;
use std::path::{Path, PathBuf};
use std::time::Instant;

/// One shard output, checked on its own.
struct Input {
    dir: PathBuf,
    definition: Definition,
    shard: Shard,
    rows: Vec<(usize, String)>,
}

/// Runs the merge.
pub fn run(dirs: &[PathBuf], out: &Path, plots: &[String]) -> Result<()> {
    let started = Instant::now();
    let first_dir = &dirs[0];
    let first = read_definition(first_dir)?;
    let grid = first
        .grid()
        .with_context(|| format!("{}: sweep.json", first_dir.display()))?;
    let keys = grid.keys();
    let header = table::header(&keys, first.simulate);
    let header_line = header.join(",");
    let plot_specs = plots
        .iter()
        .map(|p| PlotSpec::parse(p, &header, &keys))
        .collect::<Result<Vec<_>>>()?;

    let inputs = dirs
        .iter()
        .map(|dir| read_input(dir, &first, first_dir, &grid, &header_line))
        .collect::<Result<Vec<_>>>()?;
    let lines = join(&inputs, grid.len)?;

    let canonical = |p: &Path| fs::canonicalize(p).unwrap_or_else(|_| p.to_path_buf());
    if let Some(i) = inputs.iter().find(|i| canonical(&i.dir) == canonical(out)) {
        bail!(
            "--out {} is one of the shard outputs ({}): merge into a new directory",
            out.display(),
            i.dir.display()
        );
    }
    let _lock = OutputDir::lock(out)?;
    let (csv_path, json_path) = (out.join("sweep.csv"), out.join("sweep.json"));
    if csv_path.exists() || json_path.exists() {
        bail!(
            "{} already holds a sweep: merge into an empty or new --out",
            out.display()
        );
    }
    write_csv(&csv_path, &header_line, &lines)?;
    let source = Path::new(&first.scenario)
        .file_name()
        .map_or(first.scenario.clone(), |f| f.to_string_lossy().into_owned());
    let (plotted, not_plotted) = write_plots(&plot_specs, &header, &keys, &lines, &source, out)?;
    let failed = table::failures(&lines, first.simulate);
    let definition = Definition {
        shard: Shard::whole().to_string(),
        shard_points: grid.len,
        complete: true,
        failed_points: failed,
        merged_from: inputs
            .iter()
            .map(|i| canonical(&i.dir).display().to_string())
            .collect(),
        ..first.clone()
    };
    write_definition(&json_path, &definition)?;

    let shards = inputs
        .iter()
        .map(|i| i.shard.to_string())
        .collect::<Vec<_>>()
        .join(", ");
    let mut files = vec![csv_path.display().to_string(), "sweep.json".into()];
    files.extend(plotted);
    print!(
        "{}",
        summary(
            &format!("Merge of a sweep of {}", first.scenario),
            &grid,
            None,
            &format!(
                "{} merged from {} outputs (shards {shards})",
                lines.len(),
                inputs.len()
            ),
            started,
            &files,
            &not_plotted
        )
    );
    partly_failed(failed, lines.len(), &csv_path)
}

/// A shard output's sweep.json.
fn read_definition(dir: &Path) -> Result<Definition> {
    let path = dir.join("sweep.json");
    let text = fs::read_to_string(&path).map_err(|e| {
        anyhow!(
            "{}: not a sweep output to merge ({} cannot be read: {e})",
            dir.display(),
            path.display()
        )
    })?;
    serde_json::from_str(&text)
        .map_err(|e| anyhow!("{}: not a sweep definition ({e})", path.display()))
}

/// Reads and checks one shard output against the first one's definition.
fn read_input(
    dir: &Path,
    first: &Definition,
    first_dir: &Path,
    grid: &Grid,
    header_line: &str,
) -> Result<Input> {
    let shown = dir.display();
    let definition = read_definition(dir)?;
    let differences = first.grid_differences(&definition);
    if !differences.is_empty() {
        bail!(
            "{shown}: not a shard of the same sweep as {} ({})",
            first_dir.display(),
            differences
                .iter()
                .map(|d| format!(
                    "{} in {}",
                    d.replace(" was ", " is ").replace(", now ", " there, "),
                    first_dir.display()
                ))
                .collect::<Vec<_>>()
                .join("; ")
        );
    }
    if !definition.complete {
        bail!(
            "{shown}: the sweep is not complete (sweep.json: \"complete\": false): finish it \
             first by running the same `flexarm sweep` command again"
        );
    }
    let shard =
        Shard::parse(&definition.shard).with_context(|| format!("{shown}: sweep.json: shard"))?;
    let csv_path = dir.join("sweep.csv");
    let bytes =
        fs::read(&csv_path).with_context(|| format!("cannot read {}", csv_path.display()))?;
    let existing = table::read_existing(&bytes, header_line, |i| {
        (i < grid.len && shard.contains(i)).then(|| table::point_cells(i, &grid.point(i)))
    })
    .with_context(|| format!("{}: cannot merge", csv_path.display()))?;
    let expected = (0..grid.len).filter(|&i| shard.contains(i)).count();
    if existing.keep != bytes.len() as u64 || existing.rows.len() != expected {
        bail!(
            "{}: has {} complete rows, shard {shard} of this sweep has {expected} points",
            csv_path.display(),
            existing.rows.len()
        );
    }
    Ok(Input {
        dir: dir.to_path_buf(),
        definition,
        shard,
        rows: existing.rows,
    })
}

/// The rows of all inputs in point order; an error for a point in two inputs or in none.
fn join(inputs: &[Input], points: usize) -> Result<Vec<String>> {
    let mut owner: Vec<Option<usize>> = vec![None; points];
    let mut lines: Vec<Option<&str>> = vec![None; points];
    for (k, input) in inputs.iter().enumerate() {
        for (i, line) in &input.rows {
            if let Some(j) = owner[*i] {
                bail!(
                    "point {i} is in both {} (shard {}) and {} (shard {}): overlapping shards",
                    inputs[j].dir.display(),
                    inputs[j].shard,
                    input.dir.display(),
                    input.shard
                );
            }
            owner[*i] = Some(k);
            lines[*i] = Some(line);
        }
    }
    let missing: Vec<usize> = (0..points).filter(|&i| owner[i].is_none()).collect();
    if !missing.is_empty() {
        let first: Vec<String> = missing.iter().take(5).map(|i| i.to_string()).collect();
        let shards: Vec<String> = inputs.iter().map(|i| i.shard.to_string()).collect();
        bail!(
            "{} of the sweep's {points} points are in none of the inputs (points {}{}): the \
             inputs hold shards {}; add the missing shards' outputs",
            missing.len(),
            first.join(", "),
            if missing.len() > 5 { ", …" } else { "" },
            shards.join(", ")
        );
    }
    debug_assert!(inputs.iter().all(|i| i.definition.points == points));
    Ok(lines
        .into_iter()
        .map(|l| l.unwrap_or_default().to_string())
        .collect())
}
