//! Issue 11, class 1: outputs are all-or-nothing and a directory has one writer.
//!
//! Two `sweep` runs into one `--out` both exited 0 and left `sweep.csv` of one grid
//! beside `sweep.json` of the other; a `simulate` killed while writing left a new
//! `trajectory.csv` beside the previous run's plots. These tests run two writers at
//! once, kill `simulate` and `sweep` with SIGKILL at random moments (repeatedly), and
//! check the directory after each kill; they check that a partly failed sweep says so,
//! that a resume accepts the same scenario under another path, and that merged shards
//! equal the whole sweep byte for byte.

mod common;

use std::path::{Path, PathBuf};
use std::process::{Child, Command, Output, Stdio};
use std::time::{Duration, Instant};

const PLOTS: [&str; 4] = ["tip-deflection", "joint-angle", "energy", "friction"];

fn scratch(name: &str) -> PathBuf {
    let dir = common::scratch("outputs", name);
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

fn run(dir: &Path, args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_flexarm"))
        .current_dir(dir)
        .args(args)
        .output()
        .expect("the binary runs")
}

fn spawn(dir: &Path, args: &[&str]) -> Child {
    Command::new(env!("CARGO_BIN_EXE_flexarm"))
        .current_dir(dir)
        .args(args)
        .stdout(Stdio::null())
        .stderr(Stdio::piped())
        .spawn()
        .expect("the binary starts")
}

fn ok(dir: &Path, args: &[&str]) -> String {
    let out = run(dir, args);
    assert!(
        out.status.success(),
        "{args:?}: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    String::from_utf8_lossy(&out.stdout).into_owned()
}

/// The paper scenario's `[friction]` section, which a prescribed hub refuses.
const PAPER_FRICTION: &str = "[friction]
coulomb_torque = 0.08     # N m   (assumed)
static_torque = 0.10      # N m   (assumed breakaway torque)
viscous = 0.005           # N m s/rad (assumed)
stick_band = 1e-3         # rad/s (Karnopp's band, numerical)
";

/// The paper scenario with `edits` (each `from` must occur), written to `dir/name.toml`.
fn scenario(dir: &Path, name: &str, edits: &[(&str, &str)]) -> String {
    let mut text = common::paper_text();
    for (from, to) in edits {
        assert!(text.contains(from), "{from}");
        text = text.replacen(from, to, 1);
    }
    let path = dir.join(format!("{name}.toml"));
    std::fs::write(&path, text).unwrap();
    path.to_str().unwrap().to_string()
}

/// Waits until `child` holds the lock of `out` (its process id is in the lock file);
/// false if it ended first.
fn lock_taken(child: &mut Child, out: &Path) -> bool {
    let lock = out.join(".flexarm.lock");
    let started = Instant::now();
    loop {
        if std::fs::read_to_string(&lock).is_ok_and(|t| t.trim() == child.id().to_string()) {
            return true;
        }
        if let Ok(Some(_)) = child.try_wait() {
            return false;
        }
        assert!(started.elapsed() < Duration::from_secs(30), "no lock taken");
        std::thread::sleep(Duration::from_millis(1));
    }
}

/// Waits until `child` holds the lock of `out`.
fn wait_for_lock(child: &mut Child, out: &Path) {
    assert!(
        lock_taken(child, out),
        "the first writer ended before taking the lock"
    );
}

/// Spawns `args` writing into `out` and kills it at a random moment: in one case of
/// five during its start (before or as it takes the lock), otherwise at a time uniform
/// in `work` after it took the lock. True if it was killed running.
fn kill_at_random(
    dir: &Path,
    args: &[&str],
    out: &Path,
    work: Duration,
    random: &mut Random,
) -> bool {
    let mut child = spawn(dir, args);
    let r = random.next();
    if r < 0.2 {
        return kill_after(child, Duration::from_secs_f64(0.1 * r));
    }
    if !lock_taken(&mut child, out) {
        child.wait().unwrap();
        return false;
    }
    kill_after(child, work.mul_f64(random.next()))
}

/// Runs `args` writing into `out` to the end; the time from taking the lock to the end.
fn work_time(dir: &Path, args: &[&str], out: &Path) -> Duration {
    let mut child = spawn(dir, args);
    assert!(lock_taken(&mut child, out));
    let locked = Instant::now();
    let status = child.wait().unwrap();
    assert!(status.success(), "{args:?}");
    locked.elapsed()
}

/// A small deterministic generator (xorshift64*), seeded per test; the seed is printed
/// so that a failure can be replayed with FLEXARM_KILL_SEED.
struct Random(u64);

impl Random {
    fn new() -> Self {
        let seed = std::env::var("FLEXARM_KILL_SEED")
            .ok()
            .and_then(|s| s.parse().ok())
            .unwrap_or_else(|| {
                std::time::SystemTime::now()
                    .duration_since(std::time::UNIX_EPOCH)
                    .map_or(1, |d| d.as_nanos() as u64)
                    | 1
            });
        eprintln!("FLEXARM_KILL_SEED={seed}");
        Self(seed)
    }

    /// Uniform in [0, 1).
    fn next(&mut self) -> f64 {
        self.0 ^= self.0 >> 12;
        self.0 ^= self.0 << 25;
        self.0 ^= self.0 >> 27;
        (self.0.wrapping_mul(0x2545_f491_4f6c_dd1d) >> 11) as f64 / (1u64 << 53) as f64
    }
}

/// Kills `child` (SIGKILL on Unix) after `delay`, unless it ended before; true if it
/// was killed.
fn kill_after(mut child: Child, delay: Duration) -> bool {
    let deadline = Instant::now() + delay;
    while Instant::now() < deadline {
        if child.try_wait().unwrap().is_some() {
            return false;
        }
        std::thread::sleep(Duration::from_millis(1));
    }
    let killed = child.try_wait().unwrap().is_none() && child.kill().is_ok();
    child.wait().unwrap();
    killed
}

// ---- One writer per directory ------------------------------------------------------

#[test]
fn a_second_writer_fails_at_once_naming_the_directory() {
    let dir = scratch("concurrent");
    // A first simulate long enough to be caught running (40 elements: seconds).
    let mut first = spawn(&dir, &["simulate", "--out", "shared", "--elements", "40"]);
    let out = dir.join("shared");
    wait_for_lock(&mut first, &out);
    let sc = scenario(&dir, "paper", &[]);
    for second in [
        vec!["simulate", "--out", "shared", "--quiet"],
        vec![
            "sweep",
            sc.as_str(),
            "--set",
            "object.mass=0.5,1",
            "--out",
            "shared",
        ],
        vec!["report", "--quick", "--out", "shared"],
        vec!["modes", "--out", "shared"],
    ] {
        let started = Instant::now();
        let o = run(&dir, &second);
        let err = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(2), "{second:?}: {err}");
        assert!(
            started.elapsed() < Duration::from_secs(5),
            "{second:?} waited"
        );
        assert_eq!(err.lines().count(), 1, "{err}");
        assert!(
            err.starts_with("error: output directory shared is in use by another flexarm run")
                && err.contains(&format!("(process {})", first.id())),
            "{err}"
        );
    }
    assert!(first.wait().unwrap().success());
    // The first run's set is whole, and the directory is free again.
    check_simulate_set(&out);
    ok(&dir, &["simulate", "--out", "shared", "--quiet"]);

    // Two sweeps: the second fails, the first's files are its own.
    let slow = scenario(&dir, "slow", &[("duration = 10.0 ", "duration = 2.0 ")]);
    let grid = [
        "--simulate",
        "--set",
        "object.mass=0.25:1:40",
        "--threads",
        "1",
    ];
    let mut args = vec!["sweep", slow.as_str(), "--out", "sweeps"];
    args.extend(grid);
    let mut first = spawn(&dir, &args);
    wait_for_lock(&mut first, &dir.join("sweeps"));
    let o = run(
        &dir,
        &["sweep", &sc, "--set", "object.mass=2,3", "--out", "sweeps"],
    );
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(2), "{err}");
    assert!(err.contains("output directory sweeps is in use"), "{err}");
    let started = Instant::now();
    while !dir.join("sweeps/sweep.json").exists() {
        assert!(started.elapsed() < Duration::from_secs(30), "no sweep.json");
        std::thread::sleep(Duration::from_millis(1));
    }
    first.kill().unwrap();
    first.wait().unwrap();
    let json = std::fs::read_to_string(dir.join("sweeps/sweep.json")).unwrap();
    assert!(
        json.contains("\"0.25\"") && !json.contains("\"3\""),
        "{json}"
    );
    std::fs::remove_dir_all(&dir).unwrap();
}

// ---- simulate: all or nothing -------------------------------------------------------

/// Fields of summary.json the checks need.
fn summary(dir: &Path) -> serde_json::Value {
    serde_json::from_str(&std::fs::read_to_string(dir.join("summary.json")).unwrap()).unwrap()
}

/// Asserts that `dir` holds one complete `simulate` result set, consistent with itself;
/// returns its number of samples.
fn check_simulate_set(dir: &Path) -> usize {
    let mut names: Vec<String> = std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    names.sort();
    let mut expected: Vec<String> = vec![
        ".flexarm.lock".into(),
        "summary.json".into(),
        "trajectory.csv".into(),
    ];
    for p in PLOTS {
        expected.push(format!("{p}.png"));
        expected.push(format!("{p}.svg"));
    }
    expected.sort();
    assert_eq!(names, expected, "{}", dir.display());
    let s = summary(dir);
    let csv = std::fs::read_to_string(dir.join("trajectory.csv")).unwrap();
    assert!(csv.ends_with('\n'));
    let rows: Vec<&str> = csv.lines().skip(1).collect();
    assert_eq!(s["samples"].as_u64(), Some(rows.len() as u64), "{s}");
    let last_t: f64 = rows
        .last()
        .unwrap()
        .split(',')
        .next()
        .unwrap()
        .parse()
        .unwrap();
    let final_time = s["final_time"].as_f64().unwrap();
    let duration = s["duration_s"].as_f64().unwrap();
    assert!(s["failure"].is_null());
    assert!(
        (last_t - final_time).abs() <= 1e-12 * duration
            && (final_time - duration).abs() <= 1e-12 * duration,
        "last row t = {last_t}, final_time {final_time}, duration {duration}"
    );
    let rate = s["sample_rate"].as_f64().unwrap();
    assert_eq!(rows.len(), (duration * rate).round() as usize + 1);
    for p in PLOTS {
        let png = std::fs::read(dir.join(format!("{p}.png"))).unwrap();
        assert!(
            png.starts_with(b"\x89PNG\r\n\x1a\n") && png.len() > 1000,
            "{p}.png"
        );
        let svg = std::fs::read_to_string(dir.join(format!("{p}.svg"))).unwrap();
        assert!(svg.trim_end().ends_with("</svg>"), "{p}.svg");
    }
    rows.len()
}

#[test]
fn simulate_killed_at_random_moments_leaves_a_complete_old_or_new_set() {
    let dir = scratch("kill-simulate");
    // Two scenarios whose sets differ (1 s at 400/s, 2 s at 150/s).
    let one = scenario(
        &dir,
        "one",
        &[
            ("duration = 10.0 ", "duration = 1.0 "),
            ("sample_rate = 500.0 ", "sample_rate = 400.0 "),
        ],
    );
    let two = scenario(
        &dir,
        "two",
        &[
            ("duration = 10.0 ", "duration = 2.0 "),
            ("sample_rate = 500.0 ", "sample_rate = 150.0 "),
        ],
    );
    let out = dir.join("out");
    let work = work_time(&dir, &["simulate", &one, "--out", "out", "--quiet"], &out);
    assert_eq!(check_simulate_set(&out), 401);

    let mut random = Random::new();
    let mut current = 401;
    let (mut killed, mut old, mut new) = (0, 0, 0);
    for i in 0..20 {
        // The sets by their sample counts: 2 s at 150/s, 1 s at 400/s.
        let (path, samples) = if i % 2 == 0 { (&two, 301) } else { (&one, 401) };
        let args = ["simulate", path, "--out", "out", "--quiet"];
        // Up to 1.5 times the work: some runs end before the kill.
        killed += usize::from(kill_at_random(
            &dir,
            &args,
            &out,
            work.mul_f64(1.5),
            &mut random,
        ));
        let found = check_simulate_set(&out);
        assert!(
            found == current || found == samples,
            "kill {i}: a set of {found} samples, neither the old {current} nor the new {samples}"
        );
        if found == samples && samples != current {
            new += 1;
        } else {
            old += 1;
        }
        current = found;
    }
    eprintln!("{killed} of 20 runs killed; {old} left the old set, {new} the new one");
    assert!(killed >= 5, "only {killed} of 20 runs were caught running");
    // The next writer removes what killed runs left beside the directory.
    ok(&dir, &["simulate", &one, "--out", "out", "--quiet"]);
    let beside: Vec<String> = std::fs::read_dir(&dir)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .filter(|n| n.starts_with('.'))
        .collect();
    assert!(beside.is_empty(), "{beside:?}");
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn simulate_refuses_to_replace_a_directory_with_foreign_files() {
    let dir = scratch("foreign");
    std::fs::create_dir_all(dir.join("out")).unwrap();
    std::fs::write(dir.join("out/notes.txt"), "mine").unwrap();
    let o = run(&dir, &["simulate", "--out", "out"]);
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(2), "{err}");
    assert!(
        err.contains(
            "output directory out holds files that `flexarm simulate` does not write (notes.txt)"
        ),
        "{err}"
    );
    assert_eq!(
        std::fs::read_to_string(dir.join("out/notes.txt")).unwrap(),
        "mine"
    );
    std::fs::remove_dir_all(&dir).unwrap();
}

// ---- sweep: complete, resumable, mergeable ------------------------------------------

const GRID: [&str; 3] = ["--simulate", "--set", "object.mass=0.25:1:16"];

/// The arguments as `&str`.
fn strs(a: &[String]) -> Vec<&str> {
    a.iter().map(String::as_str).collect()
}

fn csv(dir: &Path) -> String {
    std::fs::read_to_string(dir.join("sweep.csv")).unwrap()
}

fn sweep_json(dir: &Path) -> serde_json::Value {
    serde_json::from_str(&std::fs::read_to_string(dir.join("sweep.json")).unwrap()).unwrap()
}

/// Asserts that a sweep directory after a kill is either the complete sweep (byte for
/// byte `expected`) or a resumable part of it: its rows are rows of `expected`, at most
/// the last one cut. Returns whether it is complete.
fn check_sweep(dir: &Path, expected: &str) -> bool {
    let Ok(text) = std::fs::read_to_string(dir.join("sweep.json")) else {
        // Killed before writing anything.
        assert!(!dir.join("sweep.csv").exists());
        return false;
    };
    let json: serde_json::Value = serde_json::from_str(&text).unwrap();
    let rows = std::fs::read_to_string(dir.join("sweep.csv")).unwrap_or_default();
    if json["complete"] == true {
        assert_eq!(rows, expected);
        return true;
    }
    assert_eq!(json["complete"], false, "{json}");
    let header = expected.lines().next().unwrap();
    let mut lines: Vec<&str> = rows.split_inclusive('\n').collect();
    if lines.last().is_some_and(|l| !l.ends_with('\n')) {
        lines.pop();
    }
    if let Some(first) = lines.first() {
        assert_eq!(first.trim_end(), header);
    }
    for l in lines.iter().skip(1) {
        assert!(
            expected.contains(&format!("\n{l}")),
            "a row of no sweep: {l}"
        );
    }
    false
}

#[test]
fn sweep_killed_at_random_moments_resumes_to_the_same_file() {
    let dir = scratch("kill-sweep");
    let sc = scenario(&dir, "short", &[("duration = 10.0 ", "duration = 0.5 ")]);
    let args = |out: &str| -> Vec<String> {
        let mut a: Vec<String> = ["sweep", &sc, "--out", out].map(String::from).to_vec();
        a.extend(GRID.map(String::from));
        a.push("--quiet".into());
        a
    };
    let whole = dir.join("whole");
    let work = work_time(&dir, &strs(&args("whole")), &whole);
    let expected = csv(&whole);
    assert_eq!(sweep_json(&whole)["complete"], true);

    let mut random = Random::new();
    let (mut killed, mut completed) = (0, 0);
    for i in 0..20 {
        // Every other kill starts a fresh sweep; the others resume the last one.
        let name = format!("k{}", i / 2);
        let out = dir.join(&name);
        killed += usize::from(kill_at_random(
            &dir,
            &strs(&args(&name)),
            &out,
            work,
            &mut random,
        ));
        completed += usize::from(check_sweep(&out, &expected));
    }
    eprintln!("{killed} of 20 sweeps killed, {completed} found complete");
    assert!(killed >= 5, "only {killed} of 20 runs were caught running");
    for k in 0..10 {
        let name = format!("k{k}");
        let a = args(&name);
        ok(&dir, &a.iter().map(String::as_str).collect::<Vec<_>>());
        assert_eq!(csv(&dir.join(&name)), expected, "{name}");
        assert_eq!(sweep_json(&dir.join(&name))["complete"], true);
    }
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn a_partly_failed_sweep_exits_1_saying_how_many_and_where() {
    let dir = scratch("failed");
    // A hub driven to 10⁴ rad/s with the `paper` model diverges within 0.04 s; at 1 rad/s
    // it runs to the end.
    let sc = scenario(
        &dir,
        "cut",
        &[
            ("duration = 10.0 ", "duration = 0.2 "),
            ("model = \"linear\"", "model = \"paper\""),
            (
                "[discretization]",
                "[hub]\nmotion = \"spin_up\"\nspin_rate = 1e4\nspin_up_time = 0.01\n\n[discretization]",
            ),
            // A prescribed hub takes no friction torque: the paper's [friction] goes.
            (PAPER_FRICTION, ""),
        ],
    );
    let args = [
        "sweep",
        &sc,
        "--simulate",
        "--set",
        "hub.spin_rate=1,1e4,2e4",
        "--out",
        "out",
    ];
    let o = run(&dir, &args);
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(1), "{err}");
    assert_eq!(err.lines().count(), 1, "{err}");
    assert!(
        err.starts_with("error: 2 of 3 points failed")
            && err.contains("simulation_failure column of out/sweep.csv"),
        "{err}"
    );
    let json = sweep_json(&dir.join("out"));
    assert_eq!(json["complete"], true);
    assert_eq!(json["failed_points"], 2);
    let text = csv(&dir.join("out"));
    assert_eq!(
        text.lines().filter(|l| l.ends_with('"')).count(),
        2,
        "{text}"
    );
    // Run again: nothing to do, the same verdict.
    let o = run(&dir, &args);
    assert_eq!(o.status.code(), Some(1));
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn shards_merge_into_the_whole_sweep_byte_for_byte() {
    let dir = scratch("merge");
    let sc = scenario(&dir, "paper", &[]);
    let grid = [
        "--set",
        "object.mass=0.25:1:4",
        "--set",
        "object.velocity.1=-0.76:-0.1:5",
    ];
    let sweep = |scenario: &str, out: &str, extra: &[&str]| -> Vec<String> {
        let mut a: Vec<String> = ["sweep", scenario, "--out", out].map(String::from).to_vec();
        a.extend(grid.map(String::from));
        a.extend(extra.iter().map(|s| s.to_string()));
        a
    };
    ok(&dir, &strs(&sweep(&sc, "whole", &[])));
    let expected = csv(&dir.join("whole"));

    // Shard 2 is interrupted on one machine and resumed on another, where the same
    // scenario lies under another path.
    let a = sweep(&sc, "s2", &["--shard", "2/3"]);
    let killed = Command::new(env!("CARGO_BIN_EXE_flexarm"))
        .current_dir(&dir)
        .args(strs(&a))
        .env("FLEXARM_SWEEP_ABORT_AFTER", "2")
        .output()
        .unwrap();
    assert_eq!(killed.status.code(), Some(137));
    std::fs::create_dir_all(dir.join("elsewhere")).unwrap();
    let moved = dir.join("elsewhere/renamed.toml");
    std::fs::copy(&sc, &moved).unwrap();
    let stdout = ok(
        &dir,
        &strs(&sweep(moved.to_str().unwrap(), "s2", &["--shard", "2/3"])),
    );
    assert!(stdout.contains("2 resumed"), "{stdout}");

    // An incomplete shard is refused.
    let a = sweep(&sc, "s3", &["--shard", "3/3"]);
    let killed = Command::new(env!("CARGO_BIN_EXE_flexarm"))
        .current_dir(&dir)
        .args(strs(&a))
        .env("FLEXARM_SWEEP_ABORT_AFTER", "1")
        .output()
        .unwrap();
    assert_eq!(killed.status.code(), Some(137));
    let merge = |inputs: &[&str], out: &str| -> Output {
        let mut a = vec!["sweep", "--merge"];
        a.extend(inputs);
        a.extend(["--out", out]);
        run(&dir, &a)
    };
    let fails = |o: Output, says: &[&str]| {
        let err = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(2), "{err}");
        assert_eq!(err.lines().count(), 1, "{err}");
        for s in says {
            assert!(err.contains(s), "{err:?} lacks {s:?}");
        }
    };
    ok(&dir, &strs(&sweep(&sc, "s1", &["--shard", "1/3"])));
    fails(
        merge(&["s1", "s2", "s3"], "bad"),
        &["s3: the sweep is not complete"],
    );
    ok(&dir, &strs(&sweep(&sc, "s3", &["--shard", "3/3"])));

    // Missing, overlapping and foreign inputs.
    fails(
        merge(&["s1", "s3"], "bad"),
        &[
            "7 of the sweep's 20 points are in none of the inputs (points 1, 4, 7, 10, 13, …)",
            "shards 1/3, 3/3",
        ],
    );
    fails(
        merge(&["s1", "s2", "s3", "whole"], "bad"),
        &["point 0 is in both s1 (shard 1/3) and whole (shard 1/1): overlapping shards"],
    );
    ok(
        &dir,
        &strs(&[
            "sweep".to_string(),
            sc.clone(),
            "--out".into(),
            "other".into(),
            "--set".into(),
            "object.mass=0.25:1:4".into(),
            "--shard".into(),
            "2/3".into(),
        ]),
    );
    fails(
        merge(&["s1", "other", "s3"], "bad"),
        &[
            "other: not a shard of the same sweep as s1",
            "--set is object.mass=",
        ],
    );
    fails(
        merge(&["s1", "nowhere"], "bad"),
        &["nowhere: not a sweep output to merge"],
    );
    assert!(!dir.join("bad").exists(), "a refused merge wrote output");

    // The merge equals the single run, and is itself a finished sweep.
    let o = merge(&["s3", "s1", "s2"], "merged");
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let stdout = String::from_utf8_lossy(&o.stdout);
    assert!(
        stdout.contains("20 merged from 3 outputs (shards 3/3, 1/3, 2/3)"),
        "{stdout}"
    );
    assert_eq!(csv(&dir.join("merged")), expected);
    let json = sweep_json(&dir.join("merged"));
    assert_eq!(json["shard"], "1/1");
    assert_eq!(json["complete"], true);
    assert_eq!(json["merged_from"].as_array().map(Vec::len), Some(3));
    let stdout = ok(&dir, &strs(&sweep(&sc, "merged", &[])));
    assert!(
        stdout.contains("0 run now") && stdout.contains("20 resumed"),
        "{stdout}"
    );
    assert_eq!(csv(&dir.join("merged")), expected);
    fails(
        merge(&["s1", "s2", "s3"], "merged"),
        &["merged already holds a sweep"],
    );
    fails(
        merge(&["s1", "s2", "s3"], "s1"),
        &["--out s1 is one of the shard outputs"],
    );
    std::fs::remove_dir_all(&dir).unwrap();
}
