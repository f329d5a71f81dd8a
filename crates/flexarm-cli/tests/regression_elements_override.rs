//! Bug (issue 11): `--elements N` replaced the scenario's element count after the
//! scenario's magnitude checks, so `flexarm simulate --elements N` (and `impulse`,
//! `modes`, `convergence`, `sweep`) handed the solvers a mesh the same N in the file is
//! refused for. Now the override is checked as the file's value: exit status 2, one line
//! naming `--elements` and `discretization.elements`, nothing written.

mod common;

use common::{flexarm, scratch};

/// A tiny arm (ρA l³ = 1e-138 kg m²): valid on 10 elements, but on 10⁵ its element
/// inertia ρA h³ = 1e-153 kg m² leaves the range whose squares are normal doubles.
const TINY: &str = "[arm]\nlength = 1e-36\nlinear_density = 1e-30\nyoungs_modulus = 1e-10\n\
    area_moment = 1e-25\nhub_inertia = 1.3233e-4\ntip_mass = 0.55\n[object]\nmass = 0.5\n\
    velocity = [0.0, -0.76]\n[event]\ntype = \"capture\"\n[discretization]\nelements = 10\n";

#[test]
fn an_element_override_goes_through_the_scenario_checks() {
    let dir = scratch("elements-override", "tiny");
    let file = dir.join("tiny.toml");
    std::fs::write(&file, TINY).unwrap();
    let path = file.to_str().unwrap();
    let in_file = dir.join("in-file.toml");
    std::fs::write(&in_file, TINY.replace("elements = 10", "elements = 100000")).unwrap();
    let refused = flexarm(&["impulse", in_file.to_str().unwrap()]);
    assert_eq!(refused.status.code(), Some(2));
    let out = dir.join("out");
    for args in [
        vec!["impulse", path, "--elements", "100000"],
        vec!["modes", path, "--elements", "100000"],
        vec!["convergence", path, "--elements", "10,100000"],
        vec![
            "simulate",
            path,
            "--elements",
            "100000",
            "--out",
            out.to_str().unwrap(),
        ],
        vec![
            "sweep",
            path,
            "--set",
            "arm.tip_mass=0.5:0.6:2",
            "--elements",
            "100000",
            "--out",
            out.to_str().unwrap(),
        ],
    ] {
        let r = flexarm(&args);
        let err = String::from_utf8_lossy(&r.stderr);
        assert_eq!(r.status.code(), Some(2), "{args:?}: {err}");
        assert!(err.contains("discretization.elements"), "{args:?}: {err}");
        assert!(!out.join("summary.json").exists() && !out.join("sweep.csv").exists());
    }
    // The file's own count is accepted.
    let ok = flexarm(&["impulse", path, "--json"]);
    assert!(
        ok.status.success(),
        "{}",
        String::from_utf8_lossy(&ok.stderr)
    );
    let _ = std::fs::remove_dir_all(&dir);
}
