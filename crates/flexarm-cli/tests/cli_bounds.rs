//! Issue 11, class 2 (outside the integrators): every run either finishes or stops
//! itself with a clear error. Found hanging: `sweep --threads 100000` on a 3-point
//! grid, `modes --spin-rate 1e5`, reading `/dev/zero` as a scenario (4 GB read before
//! failing), a deflection polynomial of 8·10⁶ coefficients, and long runs with no sign
//! of life off a terminal.

mod common;

use std::path::{Path, PathBuf};
use std::process::{Command, Output};
use std::time::{Duration, Instant};

fn scratch(name: &str) -> PathBuf {
    let dir = common::scratch("bounds", name);
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

fn run(dir: &Path, args: &[&str], env: &[(&str, &str)]) -> (Output, Duration) {
    let started = Instant::now();
    let out = Command::new(env!("CARGO_BIN_EXE_flexarm"))
        .current_dir(dir)
        .args(args)
        .envs(env.iter().copied())
        .output()
        .expect("the binary runs");
    (out, started.elapsed())
}

/// Asserts exit status 2 within `limit` and one line of error containing each of `says`.
fn refused(dir: &Path, args: &[&str], limit: Duration, says: &[&str]) {
    let (out, took) = run(dir, args, &[]);
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(2), "{args:?}: {err}");
    assert!(took < limit, "{args:?} took {took:?}");
    assert_eq!(err.lines().count(), 1, "{args:?}: {err}");
    assert!(err.starts_with("error: "), "{err}");
    for s in says {
        assert!(err.contains(s), "{args:?}: {err:?} lacks {s:?}");
    }
}

fn paper_with(dir: &Path, name: &str, from: &str, to: &str) -> String {
    let text = common::paper_text();
    assert!(text.contains(from), "{from}");
    let path = dir.join(name);
    std::fs::write(&path, text.replacen(from, to, 1)).unwrap();
    path.to_str().unwrap().to_string()
}

#[test]
fn sweep_threads_are_capped_by_the_work_and_the_cores() {
    let dir = scratch("threads");
    let sc = paper_with(&dir, "paper.toml", "tip_mass = 0.55", "tip_mass = 0.55");
    let cores = std::thread::available_parallelism().map_or(1, |n| n.get());
    let (out, took) = run(
        &dir,
        &[
            "sweep",
            &sc,
            "--set",
            "object.mass=0.25:1:3",
            "--out",
            "out",
            "--threads",
            "100000",
        ],
        &[],
    );
    let stdout = String::from_utf8_lossy(&out.stdout);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    assert!(took < Duration::from_secs(10), "took {took:?}");
    let used = cores.min(3);
    let plural = if used == 1 { "" } else { "s" };
    assert!(
        stdout.contains(&format!(
            "3 run now on {used} thread{plural} (--threads 100000 capped by"
        )),
        "{stdout}"
    );
    // Resuming a finished sweep: no work, one thread.
    let (out, _) = run(
        &dir,
        &[
            "sweep",
            &sc,
            "--set",
            "object.mass=0.25:1:3",
            "--out",
            "out",
            "--threads",
            "100000",
        ],
        &[],
    );
    let stdout = String::from_utf8_lossy(&out.stdout);
    assert!(
        stdout.contains("0 run now on 1 thread (--threads 100000 capped by 0 points"),
        "{stdout}"
    );
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn scenario_files_are_read_up_to_one_mebibyte() {
    let dir = scratch("size");
    // A sparse 4 GB file (no disk used) and a device that never ends.
    let big = dir.join("big.toml");
    std::fs::File::create(&big)
        .unwrap()
        .set_len(4 << 30)
        .unwrap();
    let big = big.to_str().unwrap();
    let mut sources = vec![big];
    if Path::new("/dev/zero").exists() {
        sources.push("/dev/zero");
    }
    for source in sources {
        for args in [
            vec!["impulse", source],
            vec!["convergence", source],
            vec!["modes", source],
            vec!["simulate", source, "--out", "never"],
            vec!["sweep", source, "--set", "object.mass=1", "--out", "never"],
        ] {
            refused(
                &dir,
                &args,
                Duration::from_secs(5),
                &[
                    &format!("error: {source}: larger than 1048576 bytes (1 MiB), the limit"),
                    "scenario files",
                ],
            );
        }
    }
    assert!(!dir.join("never").exists());
    // Just under the limit is read (and then refused for what it says).
    let padded = format!(
        "{}\n#{}\n",
        common::paper_text(),
        "x".repeat((1 << 20) - common::paper_text().len() - 3)
    );
    assert_eq!(padded.len(), 1 << 20);
    std::fs::write(dir.join("padded.toml"), padded).unwrap();
    let (out, _) = run(&dir, &["impulse", "padded.toml", "--json"], &[]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn polynomials_have_at_most_a_hundred_coefficients() {
    let dir = scratch("poly");
    let coefficients = |n: usize| {
        let mut c = vec!["0".to_string(); 2];
        c.extend((2..n).map(|k| format!("{}e-3", 1 + k % 3)));
        format!("[{}]", c.join(", "))
    };
    // 100 are accepted.
    let ok = paper_with(
        &dir,
        "ok.toml",
        "deflection = []",
        &format!("deflection = {}", coefficients(100)),
    );
    let (out, _) = run(&dir, &["impulse", &ok, "--json"], &[]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    for (from, key) in [
        ("deflection = []", "pre_impact.deflection"),
        ("deflection_rate = []", "pre_impact.deflection_rate"),
        ("distributed = []", "event.impulses.distributed"),
    ] {
        let to = format!(
            "{} = {}",
            from.split(' ').next().unwrap(),
            coefficients(101)
        );
        let path = paper_with(&dir, "long.toml", from, &to);
        refused(
            &dir,
            &["impulse", &path],
            Duration::from_secs(5),
            &[&format!(
                "long.toml: {key}: has 101 coefficients: at most 100 (degree 99) are allowed"
            )],
        );
    }
    // The 8·10⁶ coefficients: refused by the file's size at once; 4·10⁵ (within
    // the size) by their number.
    for (n, says) in [
        (8_000_000, "larger than 1048576 bytes"),
        (400_000, "pre_impact.deflection: has 400000 coefficients"),
    ] {
        let list = format!("[{}]", vec!["0"; n].join(","));
        let path = paper_with(
            &dir,
            "huge.toml",
            "deflection = []",
            &format!("deflection = {list}"),
        );
        refused(&dir, &["impulse", &path], Duration::from_secs(5), &[says]);
    }
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn modes_refuses_spin_rates_beyond_the_solver_by_name() {
    let dir = scratch("spin");
    refused(
        &dir,
        &["modes", "--spin-rate", "1e5"],
        Duration::from_secs(2),
        &[
            "--spin-rate 100000: the dimensionless spin λ = Ω sqrt(ρA l⁴/EI) = 11796",
            "exceeds 100",
            "at most Ω = 847.8 rad/s",
        ],
    );
    // Just inside the bound (λ ≈ 94) it answers in bounded time.
    let (out, took) = run(&dir, &["modes", "--spin-rate", "800", "--json"], &[]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    assert!(took < Duration::from_secs(20), "took {took:?}");
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn long_runs_off_a_terminal_print_a_heartbeat() {
    let dir = scratch("heartbeat");
    // A run of about a second (DOP853 on the paper's 10 elements: the exact propagation,
    // which `auto` takes, is over in milliseconds), heartbeat every 50 ms.
    let (out, _) = run(
        &dir,
        &["simulate", "--out", "sim", "--integrator", "dop853"],
        &[("FLEXARM_HEARTBEAT", "0.05")],
    );
    assert!(out.status.success());
    let err = String::from_utf8_lossy(&out.stderr);
    let beats: Vec<&str> = err.lines().collect();
    assert!(!beats.is_empty(), "no heartbeat");
    for b in &beats {
        assert!(
            b.starts_with("flexarm simulate: running for ") && b.ends_with(" of 10 s reached"),
            "{b}"
        );
    }
    // --quiet silences it; the default interval (5 s) is longer than a short run.
    for (args, env) in [
        (
            vec![
                "simulate",
                "--out",
                "sim",
                "--integrator",
                "dop853",
                "--quiet",
            ],
            vec![("FLEXARM_HEARTBEAT", "0.05")],
        ),
        (vec!["simulate", "--out", "sim", "--elements", "4"], vec![]),
    ] {
        let (out, _) = run(&dir, &args, &env);
        assert!(out.status.success());
        assert!(
            out.stderr.is_empty(),
            "{args:?}: {}",
            String::from_utf8_lossy(&out.stderr)
        );
    }

    let sc = paper_with(&dir, "short.toml", "duration = 10.0 ", "duration = 0.5 ");
    let (out, _) = run(
        &dir,
        &[
            "sweep",
            &sc,
            "--simulate",
            "--set",
            "object.mass=0.25:1:16",
            "--out",
            "sweep",
            "--threads",
            "1",
        ],
        &[("FLEXARM_HEARTBEAT", "0.02")],
    );
    assert!(out.status.success());
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(!err.is_empty(), "no heartbeat");
    for b in err.lines() {
        assert!(
            b.starts_with("flexarm sweep: running for ") && b.ends_with(" of 16 points done"),
            "{b}"
        );
    }
    std::fs::remove_dir_all(&dir).unwrap();
}
