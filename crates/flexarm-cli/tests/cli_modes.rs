//! End-to-end checks of `flexarm modes`: the JSON contract and the paper arm's frequencies
//! (after the capture and before it), the spinning table, the mode-shape plots, and bad input
//! (one-line error, exit status 2).

mod common;

use common::{flexarm, json, paper_text};

fn numbers(v: &serde_json::Value) -> Vec<f64> {
    v.as_array()
        .unwrap_or_else(|| panic!("not an array: {v}"))
        .iter()
        .map(|x| x.as_f64().unwrap())
        .collect()
}

#[test]
fn json_has_both_problems_and_the_paper_arm_frequencies_after_the_capture() {
    let v = json(&["modes", "--json"]);
    assert_eq!(v["elements"], 10);
    assert_eq!(v["order_elements"], 5);
    assert!((v["tip_mass"].as_f64().unwrap() - 1.05).abs() < 1e-15);
    assert_eq!(v["object_carried"], true);
    assert!(v.get("spinning").is_none());
    for (key, first) in [("joint_locked", 1.6983), ("joint_free", 13.9937)] {
        let exact = numbers(&v[key]["continuous"]);
        let fe = numbers(&v[key]["finite_element"]);
        assert_eq!((exact.len(), fe.len()), (5, 5), "{key}");
        assert!((exact[0] - first).abs() < 5e-5, "{key}: {}", exact[0]);
        assert!((fe[0] - first).abs() < 5e-4, "{key}: {}", fe[0]);
        let errors = numbers(&v[key]["relative_error"]);
        for i in 0..5 {
            assert!(fe[i] >= exact[i], "{key} mode {i}: FE below exact");
            assert!((errors[i] - (fe[i] - exact[i]) / exact[i]).abs() < 1e-15);
            assert!(errors[i] < 3e-3, "{key} mode {i}: {}", errors[i]);
        }
        assert!(exact.windows(2).all(|w| w[0] < w[1]), "{key}: ascending");
        // Orders from N/2 = 5: fourth order, roughly, on this coarse pair.
        let order = numbers(&v[key]["order"]);
        assert!((3.5..4.2).contains(&order[0]), "{key}: {order:?}");
    }
    let rigid = &v["joint_free"]["rigid_mode"];
    assert!(rigid["ratio"].as_f64().unwrap() < 1e-12, "{rigid}");
    assert!((rigid["alignment"].as_f64().unwrap() - 1.0).abs() < 1e-12);
}

#[test]
fn without_object_is_the_arm_before_the_event() {
    let v = json(&["modes", "--json", "--without-object"]);
    assert!((v["tip_mass"].as_f64().unwrap() - 0.55).abs() < 1e-15);
    assert_eq!(v["object_carried"], false);
    for (key, first) in [("joint_locked", 2.2230), ("joint_free", 14.5408)] {
        let exact = numbers(&v[key]["continuous"]);
        let fe = numbers(&v[key]["finite_element"]);
        assert!((exact[0] - first).abs() < 5e-5, "{key}: {}", exact[0]);
        assert!((fe[0] - first).abs() < 5e-4, "{key}: {}", fe[0]);
    }
    // A collision leaves the object behind: the same arm as before the event.
    let dir = common::scratch("modes", "collision");
    let path = dir.join("collision.toml");
    std::fs::write(
        &path,
        paper_text().replace("type = \"capture\"", "type = \"collision\""),
    )
    .unwrap();
    let c = json(&["modes", path.to_str().unwrap(), "--json"]);
    assert!((c["tip_mass"].as_f64().unwrap() - 0.55).abs() < 1e-15);
    assert_eq!(
        c["joint_free"]["finite_element"],
        v["joint_free"]["finite_element"]
    );
}

#[test]
fn spin_rate_adds_the_spinning_problem() {
    let v = json(&["modes", "--json", "--spin-rate", "20", "--elements", "40"]);
    let s = &v["spinning"];
    assert!((s["spin_rate"].as_f64().unwrap() - 20.0).abs() < 1e-15);
    let lambda = 20.0 * (0.874_f64 * 0.725_f64.powi(4) / 17.355).sqrt();
    assert!((s["spin_parameter"].as_f64().unwrap() - lambda).abs() < 1e-12);
    let exact = numbers(&s["continuous"]);
    let fe = numbers(&s["finite_element"]);
    let locked = numbers(&v["joint_locked"]["finite_element"]);
    for i in 0..5 {
        assert!((fe[i] - exact[i]).abs() < 1e-5 * exact[i], "mode {i}");
        assert!(fe[i] >= exact[i]);
        assert!(fe[i] > locked[i], "spinning stiffens mode {i}");
    }
    // Ω = 0 is the locked problem.
    let zero = json(&["modes", "--json", "--spin-rate", "0"]);
    assert_eq!(
        zero["spinning"]["finite_element"],
        zero["joint_locked"]["finite_element"]
    );
    let out = flexarm(&["modes", "--spin-rate", "20"]);
    assert!(out.status.success());
    let text = String::from_utf8(out.stdout).unwrap();
    for needle in [
        "Joint locked",
        "Joint free",
        "Spinning at Ω = 20",
        "exact rotating beam (Hz)",
        "N/2 = 5 elements",
        "rigid mode left out",
    ] {
        assert!(text.contains(needle), "missing {needle:?} in\n{text}");
    }
}

#[test]
fn out_writes_the_mode_shape_plots() {
    let dir = common::scratch("modes", "plots");
    let out = flexarm(&["modes", "--count", "3", "--out", dir.to_str().unwrap()]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    for (stem, title) in [
        ("mode-shapes-locked", "Mode shapes, joint locked"),
        ("mode-shapes-free", "Mode shapes, joint free"),
    ] {
        let png = std::fs::read(dir.join(format!("{stem}.png"))).unwrap();
        assert!(
            png.len() > 10_000 && png.starts_with(b"\x89PNG\r\n\x1a\n"),
            "{stem}.png"
        );
        let svg = std::fs::read_to_string(dir.join(format!("{stem}.svg"))).unwrap();
        assert!(svg.contains(title), "{stem}.svg title");
        assert!(svg.contains("position along the link x (m)"));
        // 3 FE curves and 3 exact ones.
        assert!(svg.matches("<polyline").count() >= 6, "{stem}.svg curves");
        assert!(svg.contains("mode 3, exact"));
    }
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn bad_input_is_a_one_line_error_with_exit_status_2() {
    for (args, needle) in [
        (vec!["--count", "0"], "--count"),
        (vec!["--spin-rate", "-1"], "--spin-rate"),
        (vec!["--spin-rate=-3.5"], "--spin-rate"),
        (vec!["--spin-rate", "nan"], "--spin-rate"),
        (vec!["--spin-rate", "inf"], "--spin-rate"),
        (vec!["--elements", "0"], "--elements"),
        (vec!["--elements", "1001"], "limit of 1000"),
        (vec!["--count", "21"], "only 20"),
        (
            vec!["/nonexistent/scenario.toml"],
            "/nonexistent/scenario.toml",
        ),
    ] {
        let mut all = vec!["modes"];
        all.extend(&args);
        let out = flexarm(&all);
        let err = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(2), "{args:?}: {err}");
        assert!(
            err.contains(needle) && err.trim_end().lines().count() == 1,
            "{args:?}: {err}"
        );
        assert!(out.stdout.is_empty(), "{args:?}");
    }
    // A capture of a fixed environment holds the tip: refused unless --without-object.
    let dir = common::scratch("modes", "fixed");
    let path = dir.join("fixed.toml");
    std::fs::write(
        &path,
        paper_text()
            .replace("mass = 0.5 ", "fixed = true # ")
            .replace("velocity = [0.0, -0.76]", "velocity = [0.0, 0.0]"),
    )
    .unwrap();
    let p = path.to_str().unwrap();
    let out = flexarm(&["modes", p]);
    assert_eq!(out.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&out.stderr).contains("--without-object"));
    assert!(flexarm(&["modes", p, "--without-object"]).status.success());
}

/// A scenario with `model = "geometrically_exact"` adds the cable's modes on the same mesh:
/// at rest its bending frequencies are the FE ones, its axial ones those of the bar with the
/// tip mass, (kl) tan(kl) = ρAl/m; spinning, its bending modes soften below `stiffened`'s
/// by the real EA's stretch and Coriolis.
#[test]
fn the_geometrically_exact_link_adds_its_modes() {
    let dir = common::scratch("modes", "cable");
    let path = dir.join("cable.toml");
    let text = paper_text()
        .replace("model = \"linear\"", "model = \"geometrically_exact\"")
        .replace("mass_coefficient = 0.2", "mass_coefficient = 0.0");
    assert!(
        text.contains("\"geometrically_exact\"          #"),
        "the paper scenario changed"
    );
    std::fs::write(&path, text).unwrap();
    let args = [
        "modes",
        path.to_str().unwrap(),
        "--json",
        "--count",
        "3",
        "--spin-rate",
        "20",
    ];
    let v = json(&args);
    let c = &v["geometrically_exact"];
    let ea = c["axial_rigidity"].as_f64().unwrap();
    assert!((ea - 6.5e10 * 3.175e-4).abs() < 1e-6 * ea);
    for key in ["joint_locked", "joint_free"] {
        for d in numbers(&c[key]["bending_vs_finite_element"]) {
            assert!(d.abs() < 3e-11, "{key}: {d}");
        }
        let axial = numbers(&c[key]["axial"]);
        // z tan z = ρAl/m, m = 1.05 kg: the first root by bisection.
        let ratio = 0.874 * 0.725 / 1.05;
        let (mut a, mut b) = (0.0_f64, std::f64::consts::FRAC_PI_2 - 1e-15);
        for _ in 0..200 {
            let z = 0.5 * (a + b);
            if z * z.tan() < ratio { a = z } else { b = z }
        }
        let exact = 0.5 * (a + b) / 0.725 * (ea / 0.874).sqrt() / std::f64::consts::TAU;
        assert!(
            (axial[0] - exact).abs() < 1e-9 * exact,
            "{key}: {} vs {exact}",
            axial[0]
        );
    }
    let spin = &c["spinning"];
    assert!(spin["root_strain"].as_f64().unwrap() > 1e-5);
    for d in numbers(&spin["bending_vs_finite_element"]) {
        assert!(d < -1e-6 && d > -1e-3, "{d}");
    }
    let text_args: Vec<&str> = args.iter().copied().filter(|a| *a != "--json").collect();
    let out = common::flexarm(&text_args);
    let text = String::from_utf8(out.stdout).unwrap();
    assert!(
        text.contains("Geometrically exact link (ANCF cable, EA = 2.06375e7 N)"),
        "{text}"
    );
    assert!(text.contains("spinning, hub driven: root strain"), "{text}");
}
