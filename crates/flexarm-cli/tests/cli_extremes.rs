//! Issue 11, classes 3 and 4, end to end: extreme but valid numbers stay accurate or
//! are refused by name, and every input means one thing. Each test names the bug it
//! guards against:
//! * the continuous contact impulse of a capture collapsed to 0 for m_ob ≥ 1e16 kg;
//! * `length = 1e300`/`1e-300` and huge deflections failed with "matrix is not positive
//!   definite (pivot NaN at row 0)" twice and no key; `simulate` with `velocity = 1e200`
//!   or `mass = 1e308` said only "simulation: integrator";
//! * `impulse` printed inf/NaN energies with exit 0;
//! * `restitution` with a capture and `fixed = true` with a velocity were accepted and
//!   ignored (the latter creating energy); `static_friction` was documented [0, 1) and
//!   enforced [0, 0.999]; numbers were echoed with 301 digits; duplicate keys and
//!   64-bit overflows named only the line.

mod common;

use std::path::{Path, PathBuf};
use std::process::Output;

/// A replacement in the paper scenario: (from, to).
type Edit<'a> = (&'a str, &'a str);

fn scratch(name: &str) -> PathBuf {
    let dir = common::scratch("extremes", name);
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

/// The paper scenario with each `(from, to)` replaced once, written to `dir/name.toml`.
fn paper_with(dir: &Path, name: &str, edits: &[(&str, &str)]) -> String {
    let mut text = common::paper_text();
    for (from, to) in edits {
        assert!(text.contains(from), "{from} not in the paper scenario");
        text = text.replacen(from, to, 1);
    }
    let path = dir.join(format!("{name}.toml"));
    std::fs::write(&path, text).unwrap();
    path.to_str().unwrap().to_string()
}

/// Exit status 2 and one line `error: …` naming every piece of `says`, and a chain in
/// which no segment repeats.
fn refused(out: &Output, says: &[&str]) {
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(2), "{err}");
    assert_eq!(err.trim_end().lines().count(), 1, "{err}");
    assert!(err.starts_with("error: "), "{err}");
    assert!(!err.contains("panicked"), "{err}");
    for s in says {
        assert!(err.contains(s), "{err:?} lacks {s:?}");
    }
    let segments: Vec<&str> = err.trim_end().split(": ").collect();
    for (i, a) in segments.iter().enumerate() {
        for b in &segments[i + 1..] {
            assert!(a.len() < 12 || a != b, "{err:?} repeats {a:?}");
        }
    }
    // Numbers are short: no run of more than 17 digits (301 for 1e300 before).
    let longest = err
        .split(|c: char| !c.is_ascii_digit())
        .map(str::len)
        .max()
        .unwrap_or(0);
    assert!(longest <= 17, "{err}");
}

/// `impulse --json` on `path`: both solutions' outcomes.
fn impulse(path: &str) -> serde_json::Value {
    common::json(&["impulse", path, "--json"])
}

fn number(v: &serde_json::Value, solution: &str, key: &str, k: usize) -> f64 {
    let x = &v[solution][key];
    if x.is_array() { &x[k] } else { x }.as_f64().unwrap()
}

#[test]
fn regression_heavy_object_capture_impulse_tends_to_the_fixed_object() {
    let dir = scratch("heavy");
    // The arm turning at 1 rad/s meets an object at rest: heavy, or fixed.
    let moving_arm = [
        ("joint_rate = 0.0", "joint_rate = 1.0"),
        ("velocity = [0.0, -0.76]", "velocity = [0.0, 0.0]"),
    ];
    let fixed = paper_with(
        &dir,
        "fixed",
        &[
            moving_arm[0],
            moving_arm[1],
            ("\nmass = 0.5 ", "\nfixed = true #"),
        ],
    );
    let f = impulse(&fixed);
    for m in ["1e16", "1e20"] {
        let heavy = paper_with(
            &dir,
            &format!("heavy-{m}"),
            &[
                moving_arm[0],
                moving_arm[1],
                ("\nmass = 0.5 ", &format!("\nmass = {m} ")),
            ],
        );
        let h = impulse(&heavy);
        for solution in ["continuous", "finite_element"] {
            for key in ["contact_impulse", "object_velocity"] {
                for k in 0..2 {
                    let (a, b) = (number(&h, solution, key, k), number(&f, solution, key, k));
                    assert!(
                        (a - b).abs() <= 1e-12 * (b.abs() + 1e-3),
                        "{m} {solution} {key}[{k}]: {a} vs fixed {b}"
                    );
                }
            }
            for key in ["joint_rate", "tip_rate"] {
                let (a, b) = (number(&h, solution, key, 0), number(&f, solution, key, 0));
                assert!(
                    (a - b).abs() <= 1e-12 * (b.abs() + 1e-3),
                    "{m} {solution} {key}"
                );
            }
        }
        // The tip (0.725 m/s, m_e = 0.55 kg) is stopped: Λ = m_e l q̇1 = 0.39875 N s.
        let lambda = number(&h, "continuous", "contact_impulse", 1);
        assert!((lambda - 0.55 * 0.725).abs() <= 1e-15, "{m}: Λ = {lambda}");
    }
}

#[test]
fn regression_magnitudes_beyond_double_precision_are_refused_by_key() {
    let dir = scratch("magnitudes");
    let cases: [(&str, (&str, &str), &[&str]); 6] = [
        (
            "long",
            ("length = 0.725", "length = 1e300"),
            &["arm.length", "= 1e300"],
        ),
        (
            "short",
            ("length = 0.725", "length = 1e-300"),
            &["arm.length", "= 1e-300"],
        ),
        (
            "bent",
            ("deflection = []", "deflection = [0, 0, 1e200]"),
            &["pre_impact.deflection", "1e200"],
        ),
        (
            "fast",
            ("velocity = [0.0, -0.76]", "velocity = [0.0, 1e200]"),
            &["object.velocity", "1e200"],
        ),
        (
            "heavy",
            ("\nmass = 0.5 ", "\nmass = 1e308 "),
            &["object.mass", "1e308"],
        ),
        (
            "energetic",
            ("velocity = [0.0, -0.76]", "velocity = [0.0, 1e76]"),
            &["object.velocity", "object.mass = 0.5", "kinetic energy"],
        ),
    ];
    for (name, edit, says) in cases {
        let path = paper_with(&dir, name, &[edit]);
        let out_dir = dir.join(format!("{name}-out"));
        for args in [
            vec!["impulse", &path],
            vec![
                "simulate",
                &path,
                "--quiet",
                "--out",
                out_dir.to_str().unwrap(),
            ],
        ] {
            let out = common::flexarm(&args);
            refused(&out, says);
            let err = String::from_utf8_lossy(&out.stderr);
            assert!(err.contains(&path), "{err}");
            assert!(
                !err.contains("pivot") && !err.contains("integrator"),
                "{err}"
            );
        }
    }
}

#[test]
fn regression_impulse_never_prints_non_finite_numbers() {
    // Extreme inputs that are accepted give finite outcomes; the rest are refused.
    let dir = scratch("finite");
    let accepted: [(&str, &[(&str, &str)]); 6] = [
        ("heavy", &[("\nmass = 0.5 ", "\nmass = 1e20 ")]),
        ("light", &[("\nmass = 0.5 ", "\nmass = 1e-20 ")]),
        (
            "locked",
            &[("hub_inertia = 1.3233e-4", "hub_inertia = 1e20")],
        ),
        ("tiny", &[("length = 0.725", "length = 1e-6")]),
        (
            "fast",
            &[("velocity = [0.0, -0.76]", "velocity = [0.0, 1e70]")],
        ),
        (
            "deflected",
            &[
                ("deflection = []", "deflection = [0, 0, 0.01]"),
                ("joint_rate = 0.0", "joint_rate = 1e60"),
            ],
        ),
    ];
    for (name, edits) in accepted {
        let path = paper_with(&dir, name, edits);
        let v = impulse(&path);
        for solution in ["continuous", "finite_element"] {
            for (key, x) in v[solution].as_object().unwrap() {
                let values: Vec<f64> = match x {
                    serde_json::Value::Array(a) => a.iter().filter_map(|y| y.as_f64()).collect(),
                    y => y.as_f64().into_iter().collect(),
                };
                for y in values {
                    assert!(y.is_finite(), "{name}: {solution}.{key} = {y}");
                }
            }
        }
        let out = common::flexarm(&["impulse", &path]);
        let table = String::from_utf8_lossy(&out.stdout).to_lowercase();
        assert!(out.status.success());
        assert!(
            !table.contains("inf") && !table.contains("nan"),
            "{name}:\n{table}"
        );
    }
}

#[test]
fn regression_keys_without_effect_are_refused() {
    let dir = scratch("no-ops");
    let cases: [(&str, &[Edit], &[&str]); 4] = [
        (
            "restitution",
            &[(
                "type = \"capture\"",
                "type = \"capture\"\nrestitution = 0.5",
            )],
            &["event.restitution", "applies only to type = \"collision\""],
        ),
        (
            "tangential",
            &[(
                "type = \"capture\"",
                "type = \"capture\"\ntangential = \"stick\"",
            )],
            &["event.tangential"],
        ),
        (
            "fixed-moving",
            &[("\nmass = 0.5 ", "\nfixed = true #")],
            &["object.velocity", "object.fixed = true", "= [0, -0.76]"],
        ),
        (
            "set-angle",
            &[("[damping]", "[control]\nset_angle = 0.5\n\n[damping]")],
            &["control.set_angle", "control.stiffness"],
        ),
    ];
    for (name, edits, says) in cases {
        let path = paper_with(&dir, name, edits);
        refused(&common::flexarm(&["impulse", &path]), says);
    }
    // The same keys where they act are accepted.
    let collision = paper_with(
        &dir,
        "collision",
        &[(
            "type = \"capture\"",
            "type = \"collision\"\nrestitution = 0.5",
        )],
    );
    let v = impulse(&collision);
    // e = 0.5 on two point masses at q1 = 0: the tip leaves at (1 + e) m_ob v/(m_e + m_ob).
    let tip = number(&v, "continuous", "tip_rate", 0);
    assert!((tip - 1.5 * 0.5 * -0.76 / 1.05).abs() <= 1e-15, "{tip}");
}

#[test]
fn regression_documented_ranges_are_enforced() {
    let dir = scratch("ranges");
    let detach = |mu: &str| {
        paper_with(
            &dir,
            &format!("mu-{mu}"),
            &[(
                "[discretization]",
                &format!("[event.detachment]\nstatic_friction = {mu}\n\n[discretization]"),
            )],
        )
    };
    // [0, 1): 0.9995 was refused before (enforced [0, 0.999]).
    assert!(
        common::flexarm(&["impulse", &detach("0.9995")])
            .status
            .success()
    );
    refused(
        &common::flexarm(&["impulse", &detach("1")]),
        &["event.detachment.static_friction", "= 1: must be in [0, 1)"],
    );
    // Readable numbers in messages.
    let long = paper_with(&dir, "negative", &[("length = 0.725", "length = -1e300")]);
    refused(
        &common::flexarm(&["impulse", &long]),
        &["arm.length", "= -1e300: must be > 0 (m)"],
    );
}

#[test]
fn regression_toml_errors_name_the_key() {
    let dir = scratch("toml");
    let duplicate = paper_with(
        &dir,
        "duplicate",
        &[("\nmass = 0.5 ", "\nmass = 0.5\nmass = 0.6 ")],
    );
    refused(
        &common::flexarm(&["impulse", &duplicate]),
        &["object.mass", "line 16", "duplicate key"],
    );
    let big = paper_with(
        &dir,
        "big",
        &[("elements = 10", "elements = 99999999999999999999")],
    );
    refused(
        &common::flexarm(&["impulse", &big]),
        &["discretization.elements", "integer out of range"],
    );
}
