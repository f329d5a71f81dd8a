//! The README's example outputs are the tool's: every ```text block of the README that
//! starts with `$ flexarm …` is run (the command as shown, in a scratch directory), and
//! each line the README shows must be in the output — the figures to their printed digits.
//! A shown line is matched to the output line with the same label (its text before the
//! first number), so the README may leave lines out (the wall time) but not change one
//! (runs of spaces, the column alignment, count as one).
//! And `docs/summary.md`, the documentation of summary.json, must list every key that
//! `flexarm simulate` writes.

mod common;

use common::scratch;
use std::ffi::OsStr;
use std::path::Path;
use std::process::{Command, Output};

/// Runs `flexarm` with `args` in `dir` and requires it to succeed (its stderr otherwise).
fn flexarm<I: IntoIterator<Item = S>, S: AsRef<OsStr>>(args: I, dir: &Path) -> Output {
    let out = Command::new(env!("CARGO_BIN_EXE_flexarm"))
        .args(args)
        .current_dir(dir)
        .output()
        .expect("the binary runs");
    assert!(
        out.status.success(),
        "flexarm: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    out
}

fn readme() -> String {
    std::fs::read_to_string(Path::new(env!("CARGO_MANIFEST_DIR")).join("../../README.md"))
        .expect("README.md")
}

/// The README's `text` blocks that start with `$ flexarm`: (command arguments, shown lines).
fn shown_outputs(readme: &str) -> Vec<(Vec<String>, Vec<String>)> {
    let mut blocks = Vec::new();
    let mut lines = readme.lines();
    while let Some(line) = lines.next() {
        if line.trim() != "```text" {
            continue;
        }
        let body: Vec<&str> = lines.by_ref().take_while(|l| l.trim() != "```").collect();
        let Some(command) = body
            .first()
            .and_then(|l| l.trim().strip_prefix("$ flexarm"))
        else {
            continue;
        };
        let args = command.split_whitespace().map(String::from).collect();
        let shown = body[1..]
            .iter()
            .filter(|l| !l.trim().is_empty())
            .map(|l| l.trim_end().to_string())
            .collect();
        blocks.push((args, shown));
    }
    blocks
}

/// A line's words: the comparison ignores the column alignment, not a digit.
fn words(line: &str) -> Vec<&str> {
    line.split_whitespace().collect()
}

/// A line's label: the text before its first digit or sign of a number.
fn label(line: &str) -> &str {
    let end = line
        .char_indices()
        .find(|&(i, c)| {
            c.is_ascii_digit()
                || (c == '-' && line[i + 1..].starts_with(|d: char| d.is_ascii_digit()))
        })
        .map_or(line.len(), |(i, _)| i);
    line[..end].trim()
}

#[test]
fn the_readme_example_outputs_are_what_the_commands_print() {
    let text = readme();
    let blocks = shown_outputs(&text);
    assert!(
        blocks
            .iter()
            .any(|(a, _)| a.first().is_some_and(|c| c == "simulate")),
        "the README shows `flexarm simulate`"
    );
    assert!(
        blocks
            .iter()
            .any(|(a, _)| a.first().is_some_and(|c| c == "convergence")),
        "the README shows `flexarm convergence`"
    );
    for (i, (args, shown)) in blocks.iter().enumerate() {
        let dir = scratch("readme", &format!("block{i}"));
        let out = flexarm(args, &dir);
        let printed = String::from_utf8_lossy(&out.stdout);
        let printed: Vec<&str> = printed.lines().map(str::trim_end).collect();
        for line in shown {
            let key = label(line);
            // A line without a label (a table row) must be printed as it is.
            let found: Vec<&&str> = printed
                .iter()
                .filter(|p| label(p) == key && (!key.is_empty() || words(p) == words(line)))
                .collect();
            assert!(
                found.iter().any(|p| words(p) == words(line)),
                "README, `flexarm {}`: shown\n  {line}\nbut the command prints\n  {}",
                args.join(" "),
                found
                    .iter()
                    .map(|p| p.trim())
                    .collect::<Vec<_>>()
                    .join("\n  ")
                    .to_string()
                    + if found.is_empty() {
                        "(no line with that label)"
                    } else {
                        ""
                    }
            );
        }
        let _ = std::fs::remove_dir_all(&dir);
    }
}

#[test]
fn every_summary_key_is_documented() {
    let docs = std::fs::read_to_string(
        Path::new(env!("CARGO_MANIFEST_DIR")).join("../../docs/summary.md"),
    )
    .expect("docs/summary.md");
    assert!(
        readme().contains("docs/summary.md"),
        "the README links the summary documentation"
    );
    let documented: Vec<&str> = docs
        .lines()
        .filter_map(|l| l.strip_prefix("| `"))
        .filter_map(|l| l.split('`').next())
        .collect();
    let dir = scratch("readme", "summary");
    let out_dir = dir.join("out");
    flexarm(
        [
            OsStr::new("simulate"),
            OsStr::new("--out"),
            out_dir.as_os_str(),
        ],
        &dir,
    );
    let summary: serde_json::Value =
        serde_json::from_slice(&std::fs::read(out_dir.join("summary.json")).unwrap()).unwrap();
    let keys: Vec<&String> = summary.as_object().expect("an object").keys().collect();
    assert!(keys.len() > 40, "{keys:?}");
    for k in &keys {
        assert!(
            documented.contains(&k.as_str()),
            "summary.json key `{k}` is not in docs/summary.md"
        );
    }
    for d in &documented {
        assert!(
            keys.iter().any(|k| k == d),
            "docs/summary.md documents `{d}`, which summary.json does not have"
        );
    }
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn sweep_json_gives_every_columns_unit_and_meaning() {
    let dir = scratch("readme", "sweep");
    let out_dir = dir.join("out");
    let scenario = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../scenarios/paper-capture.toml");
    flexarm(
        [
            OsStr::new("sweep"),
            scenario.as_os_str(),
            OsStr::new("--set"),
            OsStr::new("object.velocity.1=-0.8:-0.6:2"),
            OsStr::new("--set"),
            OsStr::new("arm.tip_mass=0.5:0.6:2"),
            OsStr::new("--out"),
            out_dir.as_os_str(),
        ],
        &dir,
    );
    let csv = std::fs::read_to_string(out_dir.join("sweep.csv")).unwrap();
    let header: Vec<&str> = csv.lines().next().unwrap().split(',').collect();
    let json: serde_json::Value =
        serde_json::from_slice(&std::fs::read(out_dir.join("sweep.json")).unwrap()).unwrap();
    let columns = json["columns"].as_object().expect("sweep.json has columns");
    assert_eq!(columns.len(), header.len(), "{columns:?}");
    for c in &header {
        let doc = &columns[*c];
        let (unit, meaning) = (
            doc["unit"].as_str().unwrap(),
            doc["meaning"].as_str().unwrap(),
        );
        assert!(!unit.is_empty() && meaning.len() > 5, "{c}: {doc}");
    }
    assert_eq!(columns["object.velocity.1"]["unit"], "m/s");
    assert_eq!(columns["arm.tip_mass"]["unit"], "kg");
    assert_eq!(columns["fe_energy_after"]["unit"], "J");
    assert_eq!(columns["continuous_contact_impulse_y"]["unit"], "N s");
    let _ = std::fs::remove_dir_all(&dir);
}
