//! End-to-end checks of the `flexarm` binary: JSON contracts, the paper's Table 1,
//! large element counts, and bad input (one-line error naming the file and the key,
//! exit status 2, no panic).

mod common;

use common::{flexarm, json, paper_text};
use std::path::Path;

#[test]
fn impulse_json_has_both_solutions_with_the_documented_keys() {
    let v = json(&["impulse", "--json"]);
    for (side, keys) in [("continuous", 0), ("finite_element", 1)] {
        let o = &v[side];
        for k in [
            "joint_rate",
            "tip_rate",
            "energy_before",
            "energy_after",
            "angular_momentum_before",
            "angular_momentum_after",
            "contact_impulse",
            "joint_reaction_impulse",
        ] {
            assert!(
                o[k].is_number() || o[k].is_array(),
                "{side}.{k} missing: {o}"
            );
        }
        assert_eq!(o["object_velocity"].as_array().unwrap().len(), 2);
        if keys == 1 {
            assert_eq!(o["elements"], 10);
        }
    }
    let tip = v["continuous"]["tip_rate"].as_f64().unwrap();
    assert!((tip - 0.5 * -0.76 / 1.05).abs() < 1e-15);
    let v20 = json(&["impulse", "--elements", "20", "--json"]);
    assert!((v20["finite_element"]["tip_rate"].as_f64().unwrap() - -0.361117939).abs() < 5e-10);
}

#[test]
fn convergence_without_scenario_is_table_1() {
    let v = json(&["convergence", "--json"]);
    let rows = v["finite_element"].as_array().unwrap();
    let printed = [-0.356824511, -0.360333552, -0.360856424, -0.361117939];
    for (row, p) in rows.iter().zip(printed) {
        assert!(
            (row["tip_rate"].as_f64().unwrap() - p).abs() < 5e-10,
            "{row}"
        );
    }
    assert_eq!(rows.len(), 4);
    assert_eq!(v["paper_table_1"].as_array().unwrap().len(), 4);
    let text = String::from_utf8(flexarm(&["convergence"]).stdout).unwrap();
    assert!(text.contains("Table 1") && !text.contains('✗'), "{text}");
}

#[test]
fn convergence_handles_a_hundred_thousand_elements() {
    let v = json(&[
        "convergence",
        "--elements",
        "10,100,1000,10000,100000",
        "--json",
    ]);
    let rows = v["finite_element"].as_array().unwrap();
    assert_eq!(rows.len(), 5);
    let err = |i: usize| rows[i]["error"]["tip_rate"].as_f64().unwrap().abs();
    for i in 1..5 {
        // first-order convergence: tenfold elements, tenfold smaller error
        let ratio = err(i - 1) / err(i);
        assert!((8.0..12.5).contains(&ratio), "ratio {ratio} at row {i}");
    }
    assert!(err(4) < 2e-6);
}

/// Runs `impulse` on a scenario text and returns (status, stderr).
fn bad(name: &str, text: &str) -> (i32, String, String) {
    let dir = common::scratch("impulse", "bad");
    let path = dir.join(format!("{name}.toml"));
    std::fs::write(&path, text).unwrap();
    let out = flexarm(&["impulse", path.to_str().unwrap()]);
    (
        out.status.code().unwrap_or(-1),
        String::from_utf8_lossy(&out.stderr).into_owned(),
        path.display().to_string(),
    )
}

#[test]
fn bad_input_is_a_one_line_error_naming_file_and_key() {
    let paper = paper_text();
    let cases: Vec<(&str, String, &str)> = vec![
        ("malformed", paper.replace("[arm]", "[arm"), "invalid TOML"),
        (
            "unknown_key",
            paper.replace("tip_mass = 0.55", "tip_mas = 0.55"),
            "arm.tip_mas",
        ),
        (
            "negative_tip_mass",
            paper.replace("tip_mass = 0.55", "tip_mass = -0.55"),
            "arm.tip_mass",
        ),
        (
            "negative_object_mass",
            paper.replace("\nmass = 0.5 ", "\nmass = -0.5 "),
            "object.mass",
        ),
        (
            "zero_length",
            paper.replace("length = 0.725", "length = 0"),
            "arm.length",
        ),
        (
            "negative_density",
            paper.replace("linear_density = 0.874", "linear_density = -1"),
            "arm.linear_density",
        ),
        (
            "zero_modulus",
            paper.replace("youngs_modulus = 6.5e10", "youngs_modulus = 0"),
            "arm.youngs_modulus",
        ),
        (
            "zero_area_moment",
            paper.replace("area_moment = 2.67e-10", "area_moment = 0.0"),
            "arm.area_moment",
        ),
        (
            "zero_hub",
            paper.replace("hub_inertia = 1.3233e-4", "hub_inertia = 0"),
            "arm.hub_inertia",
        ),
        (
            "zero_elements",
            paper.replace("elements = 10", "elements = 0"),
            "discretization.elements",
        ),
        (
            "restitution",
            paper.replace(
                "type = \"capture\"",
                "type = \"collision\"\nrestitution = 1.5",
            ),
            "event.restitution",
        ),
        (
            "nan",
            paper.replace("joint_rate = 0.0 ", "joint_rate = nan "),
            "pre_impact.joint_rate",
        ),
        (
            "inf",
            paper.replace("velocity = [0.0, -0.76]", "velocity = [0.0, -inf]"),
            "object.velocity.1",
        ),
        (
            "clamp",
            paper.replace("deflection = []", "deflection = [0.0, 0.01]"),
            "pre_impact.deflection",
        ),
        (
            "type",
            paper.replace("type = \"capture\"", "type = \"grab\""),
            "event.type",
        ),
        (
            "string_number",
            paper.replace("length = 0.725", "length = \"0.725\""),
            "arm.length",
        ),
    ];
    for (name, text, key) in cases {
        let (code, err, path) = bad(name, &text);
        assert_eq!(code, 2, "{name}: {err}");
        assert!(!err.contains("panicked"), "{name}: {err}");
        assert_eq!(err.trim_end().lines().count(), 1, "{name}: {err}");
        assert!(
            err.contains(&path),
            "{name}: error does not name the file: {err}"
        );
        assert!(
            err.contains(key),
            "{name}: error does not name {key}: {err}"
        );
    }
}

#[test]
fn missing_file_and_bad_flags_exit_2() {
    let out = flexarm(&["impulse", "/nonexistent/scenario.toml"]);
    assert_eq!(out.status.code(), Some(2));
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(
        err.contains("/nonexistent/scenario.toml") && err.lines().count() == 1,
        "{err}"
    );
    let out = flexarm(&["impulse", "--elements", "0"]);
    assert_eq!(out.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&out.stderr).contains("--elements"));
    let out = flexarm(&["convergence", "--elements", "5,x"]);
    assert_eq!(out.status.code(), Some(2));
}

#[test]
fn every_shipped_scenario_runs() {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../scenarios");
    let mut n = 0;
    for entry in std::fs::read_dir(dir).unwrap() {
        let path = entry.unwrap().path();
        if path.extension().is_some_and(|e| e == "toml") {
            let v = json(&["impulse", path.to_str().unwrap(), "--json"]);
            assert!(v["continuous"]["energy_after"].is_number());
            n += 1;
        }
    }
    assert!(n >= 1);
}
