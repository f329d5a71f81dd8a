//! End-to-end checks of `flexarm sweep`: the CSV does not depend on the thread count,
//! on an interruption (a kill simulated with the FLEXARM_SWEEP_ABORT_AFTER test hook, or
//! a partial last line written by hand) or on sharding; its values are those of
//! `flexarm impulse --json`; bad input exits with status 2 and one line; plots are
//! real PNG and SVG files.

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

const MASS_BY_SPEED: [&str; 4] = [
    "--set",
    "object.mass=0.25:1:3",
    "--set",
    "object.velocity.1=-0.76:-0.1:4",
];

fn flexarm(args: &[&str], env: &[(&str, &str)]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_flexarm"))
        .args(args)
        .envs(env.iter().copied())
        .output()
        .expect("the binary runs")
}

/// Runs and asserts success; returns stdout.
fn ok(args: &[&str]) -> String {
    let out = flexarm(args, &[]);
    assert!(
        out.status.success(),
        "{args:?}: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    String::from_utf8(out.stdout).unwrap()
}

/// A fresh scratch directory for this test process.
fn scratch(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("flexarm-sweep-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

fn paper_text() -> String {
    std::fs::read_to_string(
        Path::new(env!("CARGO_MANIFEST_DIR")).join("../../scenarios/paper-capture.toml"),
    )
    .unwrap()
}

/// The paper's scenario with text replaced (each `from` must occur), written to `dir`.
fn scenario(dir: &Path, name: &str, edits: &[(&str, &str)]) -> String {
    let mut text = paper_text();
    for (from, to) in edits {
        assert!(text.contains(from), "{from} not in the paper scenario");
        text = text.replacen(from, to, 1);
    }
    let path = dir.join(format!("{name}.toml"));
    std::fs::write(&path, text).unwrap();
    path.to_str().unwrap().to_string()
}

/// `sweep SCENARIO --out OUT` followed by `extra`.
fn sweep_args<'a>(scenario: &'a str, out: &'a Path, extra: &[&'a str]) -> Vec<&'a str> {
    let mut args = vec!["sweep", scenario, "--out", out.to_str().unwrap()];
    args.extend_from_slice(extra);
    args
}

fn csv(out: &Path) -> String {
    std::fs::read_to_string(out.join("sweep.csv")).unwrap()
}

#[test]
fn one_and_two_threads_give_byte_identical_csvs() {
    let dir = scratch("threads");
    let sc = scenario(&dir, "paper", &[]);
    let (one, two) = (dir.join("one"), dir.join("two"));
    ok(&sweep_args(
        &sc,
        &one,
        &[&MASS_BY_SPEED[..], &["--threads", "1"]].concat(),
    ));
    ok(&sweep_args(
        &sc,
        &two,
        &[&MASS_BY_SPEED[..], &["--threads", "2"]].concat(),
    ));
    let text = csv(&one);
    assert_eq!(text, csv(&two));

    let lines: Vec<&str> = text.lines().collect();
    assert_eq!(lines.len(), 13);
    let header: Vec<&str> = lines[0].split(',').collect();
    assert_eq!(header.len(), 3 + 12 + 1 + 12);
    assert_eq!(
        &header[..4],
        &[
            "point",
            "object.mass",
            "object.velocity.1",
            "continuous_joint_rate"
        ]
    );
    assert_eq!(header[15], "fe_elements");
    assert_eq!(header[27], "fe_angular_momentum_after");
    // Sorted by point, the first key varying slowest, the grid's ends exact.
    assert!(lines[1].starts_with("0,0.25,-0.76,"), "{}", lines[1]);
    assert!(lines[2].starts_with("1,0.25,-0.54,"), "{}", lines[2]);
    assert!(lines[12].starts_with("11,1,-0.1,"), "{}", lines[12]);
    for (i, l) in lines[1..].iter().enumerate() {
        let cells: Vec<&str> = l.split(',').collect();
        assert_eq!(cells.len(), header.len());
        assert_eq!(cells[0], i.to_string());
        assert_eq!(cells[15], "10");
        for c in &cells {
            c.parse::<f64>().unwrap_or_else(|_| panic!("{c} in {l}"));
        }
    }

    // A short simulation at each point: also independent of the thread count.
    let short = scenario(&dir, "short", &[("duration = 10.0", "duration = 0.2")]);
    let grid = [
        "--simulate",
        "--set",
        "object.mass=0.25,1",
        "--set",
        "friction.coulomb_torque=0,0.08",
    ];
    let (one, two) = (dir.join("sim-one"), dir.join("sim-two"));
    ok(&sweep_args(
        &short,
        &one,
        &[&grid[..], &["--threads", "1"]].concat(),
    ));
    ok(&sweep_args(
        &short,
        &two,
        &[&grid[..], &["--threads", "2"]].concat(),
    ));
    let text = csv(&one);
    assert_eq!(text, csv(&two));
    let header: Vec<&str> = text.lines().next().unwrap().split(',').collect();
    assert_eq!(
        &header[header.len() - 6..],
        &[
            "peak_tip_deflection",
            "peak_root_moment",
            "settle_time",
            "final_joint_angle",
            "impacts",
            "simulation_failure"
        ]
    );
    for l in text.lines().skip(1) {
        let cells: Vec<&str> = l.split(',').collect();
        assert_eq!(cells.len(), header.len(), "{l}");
        let peak: f64 = cells[header.len() - 6].parse().unwrap();
        assert!(peak > 1e-3 && peak < 0.1, "peak tip deflection {peak} m");
        // 0.2 s is too short for the joint to settle, and the run completes; the paper's
        // capture has no stops: no impacts.
        assert_eq!(cells[header.len() - 4], "");
        assert_eq!(cells[header.len() - 2], "0");
        assert_eq!(cells[header.len() - 1], "");
    }
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn an_interrupted_sweep_resumes_to_the_same_rows() {
    let dir = scratch("resume");
    let sc = scenario(&dir, "paper", &[]);
    let whole = dir.join("whole");
    ok(&sweep_args(&sc, &whole, &MASS_BY_SPEED));
    let expected = csv(&whole);

    for threads in ["1", "2"] {
        let out = dir.join(format!("killed-{threads}"));
        let args = sweep_args(
            &sc,
            &out,
            &[&MASS_BY_SPEED[..], &["--threads", threads]].concat(),
        );
        let killed = flexarm(&args, &[("FLEXARM_SWEEP_ABORT_AFTER", "5")]);
        assert_eq!(killed.status.code(), Some(137), "{threads} threads");
        // The header and exactly the five rows flushed before the kill, each complete.
        let partial = csv(&out);
        assert_eq!(partial.lines().count(), 6, "{partial}");
        assert!(partial.ends_with('\n'));
        for l in partial.lines().skip(1) {
            assert!(expected.contains(&format!("\n{l}\n")), "{l}");
        }
        let stdout = ok(&args);
        assert!(stdout.contains("7 run now"), "{stdout}");
        assert!(stdout.contains("5 resumed"), "{stdout}");
        assert_eq!(csv(&out), expected, "{threads} threads");
        // Running a finished sweep again runs nothing and changes nothing.
        let stdout = ok(&args);
        assert!(stdout.contains("0 run now"), "{stdout}");
        assert_eq!(csv(&out), expected);
    }
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn a_partial_last_line_is_dropped_on_resume() {
    let dir = scratch("partial");
    let sc = scenario(&dir, "paper", &[]);
    let whole = dir.join("whole");
    ok(&sweep_args(&sc, &whole, &MASS_BY_SPEED));
    let expected = csv(&whole);
    let lines: Vec<&str> = expected.lines().collect();
    let json = std::fs::read(whole.join("sweep.json")).unwrap();

    // Rows 0..4 complete, in completion order (not sorted), then row 4 cut off: without
    // its newline, or cut and given a newline (the wrong number of fields).
    let head = format!(
        "{}\n{}\n{}\n{}\n{}\n",
        lines[0], lines[3], lines[1], lines[4], lines[2]
    );
    let cut = &lines[5][..lines[5].len() / 2];
    for (name, tail) in [
        ("no-newline", cut.to_string()),
        ("few-fields", format!("{cut}\n")),
        ("empty", String::new()),
    ] {
        let out = dir.join(name);
        std::fs::create_dir_all(&out).unwrap();
        std::fs::write(out.join("sweep.json"), &json).unwrap();
        std::fs::write(out.join("sweep.csv"), format!("{head}{tail}")).unwrap();
        let stdout = ok(&sweep_args(&sc, &out, &MASS_BY_SPEED));
        assert!(stdout.contains("8 run now"), "{name}: {stdout}");
        assert!(stdout.contains("4 resumed"), "{name}: {stdout}");
        assert_eq!(csv(&out), expected, "{name}");
    }
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn shards_together_equal_the_whole() {
    let dir = scratch("shards");
    let sc = scenario(&dir, "paper", &[]);
    let whole = dir.join("whole");
    ok(&sweep_args(&sc, &whole, &MASS_BY_SPEED));
    let mut rows: Vec<(usize, String)> = Vec::new();
    let mut headers = Vec::new();
    for (i, shard) in ["1/2", "2/2"].iter().enumerate() {
        let out = dir.join(format!("shard-{i}"));
        let stdout = ok(&sweep_args(
            &sc,
            &out,
            &[&MASS_BY_SPEED[..], &["--shard", shard]].concat(),
        ));
        assert!(
            stdout.contains(&format!("shard {shard}: 6 points")),
            "{stdout}"
        );
        let text = csv(&out);
        let mut lines = text.lines();
        headers.push(lines.next().unwrap().to_string());
        for l in lines {
            let point: usize = l.split(',').next().unwrap().parse().unwrap();
            assert_eq!(point % 2, i, "{l}");
            rows.push((point, l.to_string()));
        }
    }
    assert_eq!(headers[0], headers[1]);
    rows.sort_by_key(|r| r.0);
    let mut joined = headers[0].clone() + "\n";
    for (_, l) in rows {
        joined += &(l + "\n");
    }
    assert_eq!(joined, csv(&whole));
    std::fs::remove_dir_all(&dir).unwrap();
}

/// The number (or array of numbers) after `"key":` in a compact JSON text, as written:
/// parsed with Rust's exact conversion, not through a JSON library's float reader.
fn json_numbers(json: &str, key: &str) -> Vec<f64> {
    let at = json
        .find(&format!("\"{key}\":"))
        .unwrap_or_else(|| panic!("{key} not in {json}"))
        + key.len()
        + 3;
    let rest = json[at..].trim_start();
    let text = match rest.strip_prefix('[') {
        Some(inner) => &inner[..inner.find(']').unwrap()],
        None => &rest[..rest.find([',', '}']).unwrap()],
    };
    text.split(',').map(|t| t.trim().parse().unwrap()).collect()
}

#[test]
fn csv_values_equal_flexarm_impulse_json() {
    let dir = scratch("values");
    let sc = scenario(&dir, "paper", &[]);
    let out = dir.join("out");
    ok(&sweep_args(
        &sc,
        &out,
        &[&MASS_BY_SPEED[..], &["--elements", "15"]].concat(),
    ));
    let text = csv(&out);
    let header: Vec<&str> = text.lines().next().unwrap().split(',').collect();
    let rows: Vec<Vec<&str>> = text
        .lines()
        .skip(1)
        .map(|l| l.split(',').collect())
        .collect();
    let scalars = [
        ("joint_rate", 0),
        ("tip_rate", 0),
        ("energy_before", 0),
        ("energy_after", 0),
        ("angular_momentum_before", 0),
        ("angular_momentum_after", 0),
    ];
    let pairs = [
        (
            "object_velocity",
            ["object_velocity_x", "object_velocity_y"],
        ),
        (
            "contact_impulse",
            ["contact_impulse_x", "contact_impulse_y"],
        ),
        (
            "joint_reaction_impulse",
            ["joint_reaction_x", "joint_reaction_y"],
        ),
    ];
    for point in [0usize, 5, 11] {
        let row = &rows[point];
        let (mass, speed) = (row[1], row[2]);
        let edited = scenario(
            &dir,
            &format!("point-{point}"),
            &[
                ("mass = 0.5 ", &format!("mass = {mass} ")),
                (
                    "velocity = [0.0, -0.76]",
                    &format!("velocity = [0.0, {speed}]"),
                ),
            ],
        );
        let json = ok(&["impulse", &edited, "--elements", "15", "--json"]);
        let (cont, fe) = json.split_at(json.find("\"finite_element\"").unwrap());
        let cell = |prefix: &str, column: &str| -> f64 {
            let i = header
                .iter()
                .position(|h| *h == format!("{prefix}_{column}"))
                .unwrap_or_else(|| panic!("{prefix}_{column}"));
            row[i].parse().unwrap()
        };
        for (prefix, part) in [("continuous", cont), ("fe", fe)] {
            for (key, _) in scalars {
                assert_eq!(
                    cell(prefix, key).to_bits(),
                    json_numbers(part, key)[0].to_bits(),
                    "point {point}: {prefix} {key}"
                );
            }
            for (key, columns) in pairs {
                let v = json_numbers(part, key);
                for (c, column) in columns.iter().enumerate() {
                    assert_eq!(
                        cell(prefix, column).to_bits(),
                        v[c].to_bits(),
                        "point {point}: {prefix} {column}"
                    );
                }
            }
        }
        assert_eq!(json_numbers(fe, "elements")[0].to_bits(), 15f64.to_bits());
        assert_eq!(
            row[header.iter().position(|h| *h == "fe_elements").unwrap()],
            "15"
        );
    }
    std::fs::remove_dir_all(&dir).unwrap();
}

/// Asserts exit status 2 and a one-line message containing every piece of `says`.
fn fails(args: &[&str], says: &[&str]) {
    let out = flexarm(args, &[]);
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(2), "{args:?}: {err}");
    assert_eq!(err.trim_end().lines().count(), 1, "{args:?}: {err}");
    assert!(err.starts_with("error: "), "{err}");
    for s in says {
        assert!(err.contains(s), "{args:?}: {err:?} lacks {s:?}");
    }
    assert!(!err.contains("panicked"), "{err}");
}

#[test]
fn bad_input_exits_2_with_one_line() {
    let dir = scratch("bad");
    let sc = scenario(&dir, "paper", &[]);
    let out = dir.join("out");
    let o = out.to_str().unwrap();
    let cases: [(&[&str], &[&str]); 11] = [
        (
            &["--set", "arm.lenght=0.5:1:3"],
            &["point 0 (arm.lenght = 0.5)", "arm.lenght: unknown key"],
        ),
        (
            &["--set", "object.mass=1:2"],
            &["--set object.mass=1:2", "KEY=START:STOP:COUNT"],
        ),
        (&["--set", "object.mass"], &["KEY=START:STOP:COUNT"]),
        (
            &["--set", "object.mass=1:2:0"],
            &["COUNT must be ≥ 1, found 0"],
        ),
        (
            &["--set", "object.mass=1:x:3"],
            &["STOP \"x\" is not a number"],
        ),
        (
            &[
                "--set",
                "object.mass=0.5,1",
                "--set",
                "event.detachment.static_friction=0:1.5:3",
            ],
            &[
                "point 2 (object.mass = 0.5, event.detachment.static_friction = 1.5)",
                "event.detachment.static_friction",
                "[0, 1)",
            ],
        ),
        (
            &["--set", "discretization.elements=10,12.5"],
            &[
                "point 1 (discretization.elements = 12.5)",
                "expected an integer",
            ],
        ),
        (
            &["--set", "object.velocity.2=1"],
            &["object.velocity.2", "past the end"],
        ),
        (
            &["--set", "object.mass=1", "--shard", "3/2"],
            &["--shard 3/2", "1 ≤ I ≤ N"],
        ),
        (
            &["--set", "object.mass=1", "--threads", "0"],
            &["--threads 0"],
        ),
        (
            &["--set", "object.mass=1", "--plot", "tip:object.mass"],
            &["--plot tip:object.mass", "not a numeric output column"],
        ),
    ];
    for (extra, says) in cases {
        fails(&sweep_args(&sc, &out, extra), says);
        assert!(!out.exists(), "{extra:?} wrote output");
    }
    fails(
        &[
            "sweep",
            "missing.toml",
            "--out",
            o,
            "--set",
            "object.mass=1",
        ],
        &["missing.toml: cannot read"],
    );

    // A valid point whose computation fails stops the sweep, naming the point.
    let fixed = scenario(
        &dir,
        "fixed",
        &[
            ("mass = 0.5 ", "fixed = true "),
            ("velocity = [0.0, -0.76]", "velocity = [0.0, 0.0]"),
        ],
    );
    let failed = dir.join("failed");
    fails(
        &sweep_args(
            &fixed,
            &failed,
            &[
                "--set",
                "pre_impact.joint_rate=0,1",
                "--simulate",
                "--threads",
                "1",
            ],
        ),
        &[
            "point 0 (pre_impact.joint_rate = 0): simulation: ",
            "fixed object",
        ],
    );

    // An existing sweep is only resumed by the same sweep.
    ok(&sweep_args(&sc, &out, &["--set", "object.mass=0.25:1:3"]));
    let before = csv(&out);
    fails(
        &sweep_args(&sc, &out, &["--set", "object.mass=0.25:1:4"]),
        &[
            "sweep.csv belongs to a different sweep",
            "--set was object.mass=[0.25,0.625,1]",
        ],
    );
    // A long axis is shown by its first three values, its last and its count (compared
    // in full: a change inside it is still a different sweep).
    fails(
        &sweep_args(&sc, &out, &["--set", "object.mass=0.25:1:1000"]),
        &["now object.mass=[0.25,0.25075075075075076,0.2515015015015015,…,1] (1000 values)"],
    );
    fails(
        &sweep_args(
            &sc,
            &out,
            &["--set", "object.mass=0.25:1:3", "--elements", "20"],
        ),
        &["--elements was none, now 20"],
    );
    let edited = paper_text().replace("tip_mass = 0.55", "tip_mass = 0.6");
    std::fs::write(&sc, edited).unwrap();
    fails(
        &sweep_args(&sc, &out, &["--set", "object.mass=0.25:1:3"]),
        &["the scenario's contents (FNV-1a hash) was"],
    );
    assert_eq!(csv(&out), before);
    std::fs::remove_file(out.join("sweep.json")).unwrap();
    fails(
        &sweep_args(&sc, &out, &["--set", "object.mass=0.25:1:3"]),
        &["sweep.json cannot be read"],
    );
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn plots_are_png_and_svg_files_with_labelled_axes() {
    let dir = scratch("plots");
    let sc = scenario(&dir, "paper", &[]);
    let out = dir.join("out");
    let stdout = ok(&sweep_args(
        &sc,
        &out,
        &[
            &MASS_BY_SPEED[..],
            &[
                "--plot",
                "continuous_tip_rate:object.velocity.1",
                "--plot",
                "fe_energy_after:object.mass",
            ],
        ]
        .concat(),
    ));
    assert!(
        stdout.contains("sweep-fe_energy_after-vs-object.mass.png/.svg"),
        "{stdout}"
    );
    for (stem, texts) in [
        (
            "sweep-continuous_tip_rate-vs-object.velocity.1",
            [
                "continuous_tip_rate (m/s)",
                "object.velocity.1 (m/s)",
                "object.mass = 0.625",
            ],
        ),
        (
            "sweep-fe_energy_after-vs-object.mass",
            [
                "fe_energy_after (J)",
                "object.mass (kg)",
                "object.velocity.1 = -0.54",
            ],
        ),
    ] {
        let png = std::fs::read(out.join(format!("{stem}.png"))).unwrap();
        assert!(
            png.starts_with(b"\x89PNG\r\n\x1a\n"),
            "{stem}.png signature"
        );
        assert_eq!(&png[12..16], b"IHDR");
        let width = u32::from_be_bytes(png[16..20].try_into().unwrap());
        let height = u32::from_be_bytes(png[20..24].try_into().unwrap());
        assert_eq!((width, height), (960, 600), "{stem}.png size");
        assert!(png.len() > 10_000, "{stem}.png has {} bytes", png.len());
        let svg = std::fs::read_to_string(out.join(format!("{stem}.svg"))).unwrap();
        assert!(
            svg.starts_with("<svg") && svg.trim_end().ends_with("</svg>"),
            "{stem}.svg"
        );
        for t in texts {
            assert!(svg.contains(t), "{stem}.svg lacks {t:?}");
        }
    }
    let leftovers: Vec<_> = std::fs::read_dir(&out)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .filter(|n| n.ends_with(".tmp"))
        .collect();
    assert!(leftovers.is_empty(), "{leftovers:?}");
    std::fs::remove_dir_all(&dir).unwrap();
}
