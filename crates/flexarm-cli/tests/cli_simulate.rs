//! End-to-end checks of `flexarm simulate`: the files and their columns, the paper's
//! experiment (the joint sticks), a run cut short (partial output, exit status 1), and
//! bad input (exit status 2, nothing written).

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

const COLUMNS: [&str; 19] = [
    "t",
    "joint_angle",
    "joint_rate",
    "tip_deflection",
    "tip_rate",
    "kinetic_energy",
    "strain_energy",
    "angular_momentum",
    "friction_torque",
    "stuck",
    "motor_torque",
    "root_moment",
    "tip_shear",
    "object_x",
    "object_y",
    "energy_balance",
    "momentum_balance",
    "impacts",
    "stop_torque",
];

const PLOTS: [&str; 4] = ["tip-deflection", "joint-angle", "energy", "friction"];

fn flexarm_in(dir: &Path, args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_flexarm"))
        .args(args)
        .current_dir(dir)
        .output()
        .expect("the binary runs")
}

/// A fresh scratch directory for this test process.
fn scratch(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("flexarm-simulate-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

/// The paper scenario's `[friction]` section, which a prescribed hub refuses.
const PAPER_FRICTION: &str = "[friction]
coulomb_torque = 0.08     # N m   (assumed)
static_torque = 0.10      # N m   (assumed breakaway torque)
viscous = 0.005           # N m s/rad (assumed)
stick_band = 1e-3         # rad/s (Karnopp's band, numerical)
";

/// The paper's scenario file with `[simulation]` keys replaced (each `from` must occur).
fn scenario(dir: &Path, name: &str, edits: &[(&str, &str)]) -> PathBuf {
    let mut text = std::fs::read_to_string(
        Path::new(env!("CARGO_MANIFEST_DIR")).join("../../scenarios/paper-capture.toml"),
    )
    .unwrap();
    for (from, to) in edits {
        assert!(text.contains(from), "{from} not in the paper scenario");
        text = text.replacen(from, to, 1);
    }
    let path = dir.join(format!("{name}.toml"));
    std::fs::write(&path, text).unwrap();
    path
}

/// The CSV as its header and rows of numbers.
fn read_csv(path: &Path) -> (Vec<String>, Vec<Vec<f64>>) {
    let text = std::fs::read_to_string(path).unwrap();
    let mut lines = text.lines();
    let header: Vec<String> = lines
        .next()
        .unwrap()
        .split(',')
        .map(str::to_string)
        .collect();
    let rows = lines
        .map(|l| {
            let row: Vec<f64> = l
                .split(',')
                .map(|c| c.parse().unwrap_or_else(|_| panic!("cell {c:?} in {l}")))
                .collect();
            assert_eq!(row.len(), header.len(), "{l}");
            row
        })
        .collect();
    (header, rows)
}

fn read_summary(dir: &Path) -> serde_json::Value {
    serde_json::from_slice(&std::fs::read(dir.join("summary.json")).unwrap()).unwrap()
}

/// Bitwise equality (the CSV round-trips exactly).
fn same(a: f64, b: f64) -> bool {
    a.to_bits() == b.to_bits()
}

fn number(v: &serde_json::Value, key: &str) -> f64 {
    v[key]
        .as_f64()
        .unwrap_or_else(|| panic!("{key} is not a number in {v}"))
}

/// The eight plot files exist, the PNGs are real pictures, the SVGs SVG documents.
fn assert_plots(dir: &Path) {
    for stem in PLOTS {
        let png = std::fs::read(dir.join(format!("{stem}.png"))).unwrap();
        assert!(
            png.starts_with(b"\x89PNG\r\n\x1a\n"),
            "{stem}.png signature"
        );
        assert!(png.len() > 10_000, "{stem}.png has {} bytes", png.len());
        let svg = std::fs::read_to_string(dir.join(format!("{stem}.svg"))).unwrap();
        assert!(
            svg.starts_with("<svg") && svg.trim_end().ends_with("</svg>"),
            "{stem}.svg"
        );
    }
    let leftovers: Vec<_> = std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .filter(|n| n.ends_with(".tmp"))
        .collect();
    assert!(leftovers.is_empty(), "{leftovers:?}");
}

#[test]
fn a_short_run_writes_the_documented_csv_summary_and_plots() {
    let dir = scratch("short");
    let path = scenario(
        &dir,
        "short",
        &[
            ("duration = 10.0 ", "duration = 1.0 "),
            ("sample_rate = 500.0 ", "sample_rate = 200.0 "),
        ],
    );
    let out_dir = dir.join("out");
    let out = flexarm_in(
        &dir,
        &[
            "simulate",
            path.to_str().unwrap(),
            "--out",
            out_dir.to_str().unwrap(),
            "--quiet",
        ],
    );
    let stdout = String::from_utf8_lossy(&out.stdout);
    assert!(
        out.status.success(),
        "{stdout}{}",
        String::from_utf8_lossy(&out.stderr)
    );
    // No progress bar when stderr is not a terminal.
    assert!(
        out.stderr.is_empty(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    for line in [
        "final joint angle",
        "peak tip deflection",
        "settle time",
        "exact propagation",
        "wall time",
        "trajectory.csv",
    ] {
        assert!(stdout.contains(line), "{line} missing from:\n{stdout}");
    }

    // No stops: no stop plots.
    assert!(!out_dir.join("impacts.png").exists() && !out_dir.join("stop-gap.svg").exists());
    let (header, rows) = read_csv(&out_dir.join("trajectory.csv"));
    assert_eq!(header, COLUMNS);
    assert_eq!(rows.len(), 201);
    for (i, r) in rows.iter().enumerate() {
        let t = i as f64 / 200.0;
        assert!(
            (r[0] - t).abs() <= 8.0 * f64::EPSILON,
            "t = {} in row {i}",
            r[0]
        );
        assert!(
            same(r[9], 0.0) || same(r[9], 1.0),
            "stuck = {} in row {i}",
            r[9]
        );
        assert!(r.iter().all(|x| x.is_finite()), "row {i}: {r:?}");
    }
    // Object carried by the tip: at x = L at t = 0.
    assert!((rows[0][13] - 0.725).abs() < 1e-12);

    let s = read_summary(&out_dir);
    // The paper scenario runs exactly (integrator = "auto"): phases, no steps.
    assert_eq!(s["integrator"], "exact", "{s}");
    assert!(
        number(&s, "phases") >= 1.0 && number(&s, "accepted_steps") < 0.5,
        "{s}"
    );
    assert!((number(&s, "phases") - number(&s, "events") - 1.0).abs() < 0.5);
    assert!(number(&s, "wall_time_s") > 0.0);
    assert!(number(&s, "command_wall_time_s") >= number(&s, "wall_time_s"));
    let peak = number(&s, "peak_tip_deflection");
    let csv_peak = rows.iter().map(|r| r[3].abs()).fold(0.0, f64::max);
    assert!(
        peak >= csv_peak && peak > 1e-3,
        "peak {peak}, CSV {csv_peak}"
    );
    assert!(
        same(number(&s, "final_joint_angle"), rows[200][1]),
        "{} vs {}",
        number(&s, "final_joint_angle"),
        rows[200][1]
    );
    assert!(number(&s, "energy_balance_error") < 1e-6, "{s}");
    assert!(number(&s, "momentum_balance_error") < 1e-6, "{s}");
    assert!(s["failure"].is_null());
    assert_eq!(s["elements"], 10);
    assert_eq!(s["samples"], 201);
    assert_eq!(s["scenario"], path.display().to_string());
    assert_plots(&out_dir);

    // --elements overrides the file.
    let out = flexarm_in(
        &dir,
        &[
            "simulate",
            path.to_str().unwrap(),
            "--out",
            "e4",
            "--elements",
            "4",
        ],
    );
    assert!(out.status.success());
    assert_eq!(read_summary(&dir.join("e4"))["elements"], 4);
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn the_default_run_is_the_papers_experiment_and_the_joint_sticks() {
    let dir = scratch("default");
    let out = flexarm_in(&dir, &["simulate"]);
    let stdout = String::from_utf8_lossy(&out.stdout);
    assert!(
        out.status.success(),
        "{stdout}{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let out_dir = dir.join("out/simulate");
    let (header, rows) = read_csv(&out_dir.join("trajectory.csv"));
    assert_eq!(header, COLUMNS);
    assert_eq!(rows.len(), 5001, "10 s at 500 samples/s");
    let s = read_summary(&out_dir);
    assert_eq!(s["scenario"], "built-in paper scenario");
    let settle = number(&s, "settle_time");
    assert!(settle > 0.5 && settle < 10.0, "settle time {settle}");
    // Stuck from the settle time to the end, at a constant angle.
    let last: Vec<&Vec<f64>> = rows.iter().filter(|r| r[0] > settle + 1e-9).collect();
    assert!(last.len() > 10);
    assert!(
        last.iter()
            .all(|r| same(r[9], 1.0) && same(r[2].abs(), 0.0))
    );
    assert!(
        last.iter()
            .all(|r| same(r[1], number(&s, "final_joint_angle")))
    );
    assert!(number(&s, "energy_balance_error") < 1e-6, "{s}");
    assert!(stdout.contains("settle time") && stdout.contains("out/simulate"));
    assert_plots(&out_dir);
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn a_run_cut_short_writes_what_it_computed_and_exits_1() {
    // A hub driven to 10⁴ rad/s in 10 ms with the `paper` model (no geometric
    // stiffening): the deflection grows like e^(Ωt) until the step size underflows,
    // within 0.04 s.
    let dir = scratch("cut");
    let path = scenario(
        &dir,
        "cut",
        &[
            ("duration = 10.0 ", "duration = 1.0 "),
            ("sample_rate = 500.0 ", "sample_rate = 10000.0 "),
            ("model = \"linear\"", "model = \"paper\""),
            (
                "[discretization]",
                "[hub]\nmotion = \"spin_up\"\nspin_rate = 1e4\nspin_up_time = 0.01\n\n[discretization]",
            ),
            // A prescribed hub takes no friction torque: the paper's [friction] goes.
            (PAPER_FRICTION, ""),
        ],
    );
    let out = flexarm_in(&dir, &["simulate", path.to_str().unwrap(), "--out", "cut"]);
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(1), "{stderr}");
    let out_dir = dir.join("cut");
    let s = read_summary(&out_dir);
    let failure = &s["failure"];
    let time = number(failure, "time");
    let reason = failure["reason"].as_str().unwrap();
    assert!(time > 0.0 && time < 1.0, "{failure}");
    let (header, rows) = read_csv(&out_dir.join("trajectory.csv"));
    assert_eq!(header, COLUMNS);
    let n = rows.len();
    assert!(n >= 2, "{n} samples");
    assert_eq!(s["samples"], n);
    assert!(rows[n - 1][0] <= time);
    assert_plots(&out_dir);

    // The diverging run leaves the model's range: one warning line says so.
    let (warnings, lines): (Vec<&str>, Vec<&str>) =
        stderr.lines().partition(|l| l.starts_with("warning: "));
    assert!(
        warnings.len() == 1 && warnings[0].contains("tip deflection"),
        "{stderr}"
    );
    assert_eq!(s["warnings"].as_array().map(Vec::len), Some(1), "{s}");
    assert_eq!(lines.len(), 1, "{stderr}");
    let line = lines[0];
    assert!(
        line.starts_with("error: integration stopped at t = "),
        "{line}"
    );
    assert!(
        line.ends_with(&format!(" s: {reason}; wrote {n} samples to cut")),
        "{line}"
    );
    let printed: f64 = line["error: integration stopped at t = ".len()..]
        .split(' ')
        .next()
        .unwrap()
        .parse()
        .unwrap();
    assert!((printed - time).abs() <= 1e-5 * time, "{printed} vs {time}");
    let stdout = String::from_utf8_lossy(&out.stdout);
    assert!(stdout.contains("stopped early"), "{stdout}");
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn bad_input_exits_2_and_writes_nothing() {
    let dir = scratch("bad");
    let unknown = scenario(&dir, "unknown", &[("rtol = 1e-8", "rtoll = 1e-8")]);
    let zero = scenario(&dir, "zero", &[("duration = 10.0 ", "duration = 0.0 ")]);
    std::fs::write(dir.join("a-file"), "").unwrap();
    let cases: Vec<(Vec<&str>, &str)> = vec![
        (vec!["--elements", "0"], "--elements 0"),
        (vec![unknown.to_str().unwrap()], "simulation.rtoll"),
        (vec![zero.to_str().unwrap()], "simulation.duration"),
        (vec!["missing.toml"], "missing.toml"),
        (
            vec!["--out", "a-file/out"],
            "cannot create output directory a-file/out",
        ),
    ];
    for (args, needle) in cases {
        let mut all = vec!["simulate"];
        if !args.contains(&"--out") {
            all.extend(["--out", "never"]);
        }
        all.extend(&args);
        let out = flexarm_in(&dir, &all);
        let stderr = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(2), "{args:?}: {stderr}");
        assert_eq!(stderr.lines().count(), 1, "{args:?}: {stderr}");
        assert!(
            stderr.starts_with("error: ") && stderr.contains(needle),
            "{args:?}: {stderr}"
        );
        assert!(out.stdout.is_empty(), "{args:?}");
        assert!(!dir.join("never").exists(), "{args:?} created the output");
    }
    std::fs::remove_dir_all(&dir).unwrap();
}

/// The shipped Kane–Ryan–Banerjee spin-up scenario (a prescribed hub motion).
fn kane_path() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../../scenarios/kane-spin-up.toml")
}

#[test]
fn the_integrator_option_overrides_the_file_and_summary_json_records_the_method() {
    let dir = scratch("integrator");
    let path = scenario(
        &dir,
        "short",
        &[
            ("duration = 10.0 ", "duration = 0.2 "),
            ("integrator = \"auto\"", "integrator = \"dopri5\""),
        ],
    );
    let kane = dir.join("kane.toml");
    let text = std::fs::read_to_string(kane_path()).unwrap();
    assert!(text.contains("duration = 20.0"));
    std::fs::write(&kane, text.replacen("duration = 20.0", "duration = 0.2", 1)).unwrap();
    let cases = [
        (&path, None, "dopri5"),
        (&path, Some("dop853"), "dop853"),
        (&path, Some("dopri5"), "dopri5"),
        (&path, Some("exact"), "exact"),
        (&path, Some("radau5"), "radau5"),
        // auto: exact on the linear model with a free hub; on the spin-up (a prescribed
        // hub, the stiffened model) the exact propagator cannot serve, RADAU5 does.
        (&path, Some("auto"), "exact"),
        (&kane, Some("auto"), "radau5"),
    ];
    for (i, (file, option, used)) in cases.into_iter().enumerate() {
        let out_dir = format!("out-{i}");
        let mut args = vec!["simulate", file.to_str().unwrap(), "--out", &out_dir];
        if let Some(name) = option {
            args.extend(["--integrator", name]);
        }
        let out = flexarm_in(&dir, &args);
        let stdout = String::from_utf8_lossy(&out.stdout);
        assert!(
            out.status.success(),
            "{args:?}: {stdout}{}",
            String::from_utf8_lossy(&out.stderr)
        );
        let s = read_summary(&dir.join(&out_dir));
        let exact = used == "exact";
        assert_eq!(s["integrator"], used, "{args:?}");
        let tolerances = if exact {
            "not used (exact propagation)"
        } else {
            "rtol, atol"
        };
        assert!(
            s["tolerances"].as_str().unwrap().starts_with(tolerances),
            "{args:?}: {}",
            s["tolerances"]
        );
        if used == "radau5" {
            let count = |key: &str| s[key].as_u64().unwrap_or_else(|| panic!("{key} in {s}"));
            assert!(count("jacobian_evaluations") > 0 && count("factorizations") > 0);
            assert!(count("linear_solves") >= count("accepted_steps"), "{s}");
        }
        let count = |key: &str| s[key].as_u64().unwrap_or_else(|| panic!("{key} in {s}"));
        assert_eq!(count("phases"), count("events") + 1, "{args:?}: {s}");
        assert_eq!(count("accepted_steps") == 0, exact, "{args:?}: {s}");
        assert!(s["failure"].is_null(), "{args:?}: {s}");
        // The console names the method and the work it did.
        let first = stdout.lines().next().unwrap();
        assert!(first.contains(&format!(", {used}, ")), "{first}");
        let solver = stdout
            .lines()
            .find(|l| l.trim_start().starts_with("solver"))
            .unwrap_or_else(|| panic!("no solver line in:\n{stdout}"));
        let work = if exact {
            format!(
                "exact propagation: {} phases, {} events, ",
                count("phases"),
                count("events")
            )
        } else if used == "radau5" {
            format!(
                "radau5: {} accepted steps, {} rejected, {} RHS evaluations, {} Jacobians, {} factorizations, ",
                count("accepted_steps"),
                count("rejected_steps"),
                count("rhs_evaluations"),
                count("jacobian_evaluations"),
                count("factorizations")
            )
        } else {
            format!(
                "{} accepted steps, {} rejected, {} RHS evaluations, ",
                count("accepted_steps"),
                count("rejected_steps"),
                count("rhs_evaluations")
            )
        };
        let expected = format!("{work}{} stick/slip switches", count("stick_slip_switches"));
        let printed = solver
            .trim_start()
            .trim_start_matches("solver")
            .trim_start();
        assert_eq!(printed, expected, "{solver}");
    }
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn exact_where_it_cannot_serve_exits_2_naming_the_key_or_the_option() {
    let dir = scratch("exact-refused");
    let paper_exact = scenario(
        &dir,
        "paper-exact",
        &[
            ("integrator = \"auto\"", "integrator = \"exact\""),
            ("model = \"linear\"", "model = \"paper\""),
        ],
    );
    let paper_model = scenario(
        &dir,
        "paper-model",
        &[("model = \"linear\"", "model = \"paper\"")],
    );
    let kane = kane_path();
    let kane_linear = dir.join("kane-linear.toml");
    let text = std::fs::read_to_string(&kane).unwrap();
    assert!(text.contains("model = \"stiffened\""));
    std::fs::write(
        &kane_linear,
        text.replacen("model = \"stiffened\"", "model = \"linear\"", 1),
    )
    .unwrap();
    let cases: [(Vec<&str>, &[&str]); 4] = [
        // In the file: a scenario error, by file and key.
        (
            vec![paper_exact.to_str().unwrap()],
            &[
                &format!(
                    "error: {}: simulation.integrator: = \"exact\": ",
                    paper_exact.display()
                ),
                "model = \"paper\" has a configuration-dependent mass matrix",
            ],
        ),
        // On the command line: by the option.
        (
            vec![kane.to_str().unwrap(), "--integrator", "exact"],
            &[
                "error: --integrator exact: ",
                "kane-spin-up.toml: ",
                // Its first obstacle: the spin-up runs the stiffened model.
                "model = \"stiffened\" has a configuration-dependent mass matrix",
            ],
        ),
        (
            vec![kane_linear.to_str().unwrap(), "--integrator", "exact"],
            &[
                "error: --integrator exact: ",
                "a prescribed hub motion ([hub] spin-up)",
            ],
        ),
        (
            vec![paper_model.to_str().unwrap(), "--integrator", "exact"],
            &["error: --integrator exact: ", "model = \"paper\""],
        ),
    ];
    for (args, needles) in cases {
        let mut all = vec!["simulate", "--out", "never"];
        all.extend(&args);
        let out = flexarm_in(&dir, &all);
        let stderr = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(2), "{args:?}: {stderr}");
        assert_eq!(stderr.lines().count(), 1, "{args:?}: {stderr}");
        for needle in needles {
            assert!(
                stderr.contains(needle),
                "{args:?}: {needle} not in {stderr}"
            );
        }
        assert!(out.stdout.is_empty(), "{args:?}");
        assert!(!dir.join("never").exists(), "{args:?} created the output");
    }
    // A name that is not an integrator is a usage error (exit 2), listing the names.
    let out = flexarm_in(&dir, &["simulate", "--out", "never", "--integrator", "rk4"]);
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(2), "{stderr}");
    assert!(
        stderr.contains("--integrator") && stderr.contains("auto, exact, dopri5, dop853, radau5"),
        "{stderr}"
    );
    assert!(!dir.join("never").exists());
    std::fs::remove_dir_all(&dir).unwrap();
}

/// `flexarm simulate scenarios/STEM.toml --out DIR/out` in a scratch directory DIR,
/// asserted successful: (DIR, DIR/out, the output).
fn simulate_shipped(stem: &str) -> (PathBuf, PathBuf, std::process::Output) {
    let dir = scratch(stem);
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join(format!("../../scenarios/{stem}.toml"));
    let out_dir = dir.join("out");
    let out = flexarm_in(
        &dir,
        &[
            "simulate",
            path.to_str().unwrap(),
            "--out",
            out_dir.to_str().unwrap(),
        ],
    );
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    (dir, out_dir, out)
}

#[test]
fn joint_stops_list_their_impacts_and_count_them_in_the_trajectory() {
    // The shipped scenario: two trains of sub-impacts, each ended by a plastic one.
    let (dir, out_dir, out) = simulate_shipped("joint-stop");
    let stdout = String::from_utf8_lossy(&out.stdout);
    assert!(
        stdout.contains("impacts              9 on the stops"),
        "{stdout}"
    );
    let s = read_summary(&out_dir);
    let impacts = s["impacts"].as_array().expect("a list");
    assert_eq!(impacts.len(), 9, "{s}");
    for i in impacts {
        for key in [
            "time",
            "normal_impulse",
            "tangential_impulse",
            "energy_lost",
        ] {
            assert!(i[key].is_number(), "{i}");
        }
        assert!(["joint_min", "joint_max"].contains(&i["partner"].as_str().unwrap()));
        assert!(["rebound", "held"].contains(&i["regime"].as_str().unwrap()));
        assert!(number(i, "energy_lost") >= 0.0);
    }
    assert_eq!(impacts[4]["regime"], "held");
    let (header, rows) = read_csv(&out_dir.join("trajectory.csv"));
    assert_eq!(header, COLUMNS);
    let count = header.iter().position(|h| h == "impacts").unwrap();
    // The count never decreases and ends at the list's length.
    assert!(rows.windows(2).all(|w| w[1][count] >= w[0][count]));
    assert!(same(rows.last().unwrap()[count], 9.0));
    // The impact train and the gaps are plotted (and said so); a run without stops has
    // neither plot.
    let stdout = String::from_utf8_lossy(&out.stdout);
    assert!(
        stdout.contains("impacts.png/.svg, stop-gap.png/.svg, summary.json"),
        "{stdout}"
    );
    for stem in ["impacts", "stop-gap"] {
        for ext in ["png", "svg"] {
            let f = out_dir.join(format!("{stem}.{ext}"));
            assert!(std::fs::metadata(&f).is_ok_and(|m| m.len() > 1000), "{f:?}");
        }
    }
    let svg = std::fs::read_to_string(out_dir.join("impacts.svg")).unwrap();
    assert!(svg.contains("Impacts: 9"), "title");
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn a_wall_strike_lists_its_sub_impacts_and_plots_the_gap() {
    // The shipped scenario: trains of sub-impacts on a wall, each ended by a plastic one.
    let (dir, out_dir, out) = simulate_shipped("wall-strike");
    let s = read_summary(&out_dir);
    // (`auto`: the exact propagator, the held phases on RADAU5.)
    assert_eq!(s["integrator"], "exact");
    assert!(number(&s, "radau5_phases") >= 1.0, "{s}");
    let impacts = s["impacts"].as_array().expect("a list");
    assert!(impacts.len() > 10, "{s}");
    let mut held = 0;
    for i in impacts {
        assert_eq!(i["partner"], "wall");
        let regime = i["regime"].as_str().unwrap();
        assert!(
            ["slip", "stick", "reversal", "held"].contains(&regime),
            "{i}"
        );
        held += usize::from(regime == "held");
        assert!(number(i, "normal_impulse") >= 0.0 && number(i, "energy_lost") >= 0.0);
    }
    assert!(held >= 1);
    let (header, rows) = read_csv(&out_dir.join("trajectory.csv"));
    let count = header.iter().position(|h| h == "impacts").unwrap();
    assert!(same(rows.last().unwrap()[count], impacts.len() as f64));
    let stdout = String::from_utf8_lossy(&out.stdout);
    assert!(
        stdout.contains("impacts.png/.svg, wall-gap.png/.svg, summary.json"),
        "{stdout}"
    );
    for stem in ["impacts", "wall-gap"] {
        for ext in ["png", "svg"] {
            let f = out_dir.join(format!("{stem}.{ext}"));
            assert!(std::fs::metadata(&f).is_ok_and(|m| m.len() > 1000), "{f:?}");
        }
    }
    assert!(!out_dir.join("stop-gap.png").exists());
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn a_re_contact_lists_its_impacts_on_the_object_and_plots_its_gap() {
    // The shipped scenario: a plastic strike on a free ball, which the link's vibration
    // brings back onto the end effector's face in trains of sub-impacts.
    let (dir, out_dir, out) = simulate_shipped("recontact");
    let s = read_summary(&out_dir);
    let impacts = s["impacts"].as_array().expect("a list");
    assert!(impacts.len() > 10, "{s}");
    let mut held = 0;
    for i in impacts {
        assert_eq!(i["partner"], "object");
        assert!(
            number(i, "tangential_impulse").abs() < 1e-300,
            "frictionless: {i}"
        );
        let regime = i["regime"].as_str().unwrap();
        assert!(["slip", "stick", "held"].contains(&regime), "{i}");
        held += usize::from(regime == "held");
        assert!(number(i, "normal_impulse") >= 0.0 && number(i, "energy_lost") >= 0.0);
    }
    assert!(held >= 1);
    assert!(
        s["object_held_from"].is_null(),
        "the ball leaves in the end: {s}"
    );
    // No moment acts about the joint: arm and ball keep their angular momentum.
    assert!(number(&s, "momentum_drift") < 1e-12, "{s}");
    let (header, rows) = read_csv(&out_dir.join("trajectory.csv"));
    let count = header.iter().position(|h| h == "impacts").unwrap();
    assert!(same(rows.last().unwrap()[count], impacts.len() as f64));
    let stdout = String::from_utf8_lossy(&out.stdout);
    assert!(
        stdout.contains(&format!(
            "impacts              {} on the object",
            impacts.len()
        )) && stdout.contains("impacts.png/.svg, object-gap.png/.svg, summary.json"),
        "{stdout}"
    );
    for stem in ["impacts", "object-gap"] {
        for ext in ["png", "svg"] {
            let f = out_dir.join(format!("{stem}.{ext}"));
            assert!(std::fs::metadata(&f).is_ok_and(|m| m.len() > 1000), "{f:?}");
        }
    }
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn a_bad_face_or_radius_exits_2_naming_the_key() {
    let dir = scratch("bad-face");
    let shipped = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../scenarios/recontact.toml");
    let text = std::fs::read_to_string(shipped).unwrap();
    for (bad, key) in [
        (
            text.replace("face_half_width = 0.01", "face_half_width = -0.01"),
            "arm.face_half_width",
        ),
        (
            text.replace("radius = 0.0 ", "radius = -1.0 "),
            "object.radius",
        ),
        (
            // A sphere under friction would spin: refused.
            text.replace("radius = 0.0 ", "radius = 0.02 ")
                .replace("tangential = \"frictionless\"", "tangential = \"stick\""),
            "object.radius",
        ),
    ] {
        assert_ne!(bad, text);
        let path = dir.join("bad.toml");
        std::fs::write(&path, bad).unwrap();
        let out = flexarm_in(&dir, &["simulate", path.to_str().unwrap(), "--out", "o"]);
        assert_eq!(out.status.code(), Some(2));
        let err = String::from_utf8_lossy(&out.stderr);
        assert!(err.contains(key) && err.contains("bad.toml"), "{err}");
        assert!(!dir.join("o").exists());
    }
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn a_bad_stop_exits_2_naming_the_key() {
    let dir = scratch("bad-stop");
    for (stop, key) in [
        ("kind = \"wall\"\nrestitution = 0.5", "stop[0].point"),
        (
            "kind = \"wall\"\npoint = [0.0, 0.01]\nnormal = [0.0, 0.0]\nrestitution = 0.5",
            "stop[0].normal",
        ),
        (
            "kind = \"joint\"\nmax_angle = 1.0\nrestitution = 1.5",
            "stop[0].restitution",
        ),
    ] {
        let path = scenario(&dir, "bad", &[]);
        let text = std::fs::read_to_string(&path).unwrap() + "\n[[stop]]\n" + stop + "\n";
        std::fs::write(&path, text).unwrap();
        let out = flexarm_in(&dir, &["simulate", path.to_str().unwrap(), "--out", "o"]);
        assert_eq!(out.status.code(), Some(2));
        let err = String::from_utf8_lossy(&out.stderr);
        assert!(err.contains(key) && err.contains("bad.toml"), "{err}");
        assert!(!dir.join("o").exists());
    }
    let _ = std::fs::remove_dir_all(&dir);
}
