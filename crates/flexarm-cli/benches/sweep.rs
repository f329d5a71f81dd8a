//! Benchmarks of `flexarm sweep` (divan): `cargo bench -p flexarm-cli --bench sweep`.
//!
//! The CLI crate is a binary only, so the sweep runner is timed end to end through the
//! built binary (`CARGO_BIN_EXE_flexarm`, compiled with the bench profile): process
//! start, reading the scenario, validating every point, both impulsive solutions at each
//! point on the rayon pool, each row appended and flushed, the final sorted rewrite. Each
//! sample starts from an empty output directory, so nothing is resumed.
//!
//! The in-process cost of one point is timed separately through the library calls the
//! runner makes (the override and validation of a point, then the two solutions), so the
//! end-to-end figure can be split into per-point work and fixed cost.

use flexarm::impulse::{solve_continuous, solve_fe};
use flexarm::scenario::{PAPER_SCENARIO, Scenario, overrides::set_number};
use std::path::{Path, PathBuf};
use std::process::Command;
use std::sync::atomic::{AtomicUsize, Ordering};

fn main() {
    divan::main();
}

/// An output directory, removed when dropped (after the sample is timed).
struct Scratch(PathBuf);

impl Scratch {
    fn fresh() -> Self {
        static NEXT: AtomicUsize = AtomicUsize::new(0);
        let n = NEXT.fetch_add(1, Ordering::Relaxed);
        let dir =
            std::env::temp_dir().join(format!("flexarm-bench-sweep-{}-{n}", std::process::id()));
        let _ = std::fs::remove_dir_all(&dir);
        Self(dir)
    }
}

impl Drop for Scratch {
    fn drop(&mut self) {
        let _ = std::fs::remove_dir_all(&self.0);
    }
}

fn paper_path() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../../scenarios/paper-capture.toml")
}

/// Runs `flexarm sweep` on the paper's scenario with `grid` and `extra` into `out`.
fn sweep(out: &Path, grid: &[&str], extra: &[&str]) {
    let status = Command::new(env!("CARGO_BIN_EXE_flexarm"))
        .arg("sweep")
        .arg(paper_path())
        .arg("--out")
        .arg(out)
        .args(grid)
        .args(extra)
        .arg("--quiet")
        .stdout(std::process::Stdio::null())
        .status()
        .expect("the binary runs");
    assert!(status.success());
}

/// 25 object masses × 40 approach speeds = 1000 points.
const GRID_1000: [&str; 4] = [
    "--set",
    "object.mass=0.1:2:25",
    "--set",
    "object.velocity.1=-1:-0.1:40",
];

/// 1000-point impulsive sweep at 20 elements, on 1 thread and on 2.
#[divan::bench(args = ["1", "2"], sample_count = 20)]
fn impulsive_1000_points_20_elements(bencher: divan::Bencher, threads: &str) {
    bencher.with_inputs(Scratch::fresh).bench_values(|out| {
        sweep(
            &out.0,
            &GRID_1000,
            &["--elements", "20", "--threads", threads],
        );
        out
    });
}

/// A 1-point sweep: the fixed cost (process start, files) of the figure above.
#[divan::bench(sample_count = 20)]
fn impulsive_1_point_20_elements(bencher: divan::Bencher) {
    bencher.with_inputs(Scratch::fresh).bench_values(|out| {
        sweep(&out.0, &["--set", "object.mass=0.5"], &["--elements", "20"]);
        out
    });
}

/// In process, per point: the two overrides and the validation of the edited table.
#[divan::bench]
fn point_validation(bencher: divan::Bencher) {
    let base: toml::Table = PAPER_SCENARIO.parse().unwrap();
    bencher.bench(|| {
        let mut t = base.clone();
        set_number(&mut t, "object.mass", divan::black_box(0.7)).unwrap();
        set_number(&mut t, "object.velocity.1", divan::black_box(-0.4)).unwrap();
        Scenario::from_table(&t, "bench").unwrap()
    });
}

/// In process, per point: the continuous and the 20-element FE solutions.
#[divan::bench]
fn point_solutions_20_elements(bencher: divan::Bencher) {
    let scenario = Scenario::paper();
    bencher.bench(|| {
        let p = divan::black_box(&scenario.problem);
        (
            solve_continuous(p).unwrap().outcome,
            solve_fe(p, 20).unwrap().outcome,
        )
    });
}
