//! `flexarm impulse` with Coulomb friction in the collision (issue 10, part 1): the
//! JSON and the text report the impact process, and bad keys exit 2 naming the key.

mod common;

use common::{flexarm, json, scratch};
use std::path::Path;

fn shipped(name: &str) -> String {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../../scenarios")
        .join(name)
        .to_string_lossy()
        .into_owned()
}

#[test]
fn impulse_reports_the_impact_process() {
    let path = shipped("oblique-collision-coulomb.toml");
    let v = json(&["impulse", "--json", &path]);
    for side in ["continuous", "finite_element"] {
        let o = &v[side];
        let i = &o["impact"];
        assert!(
            ["slip", "stick", "reversal"].contains(&i["regime"].as_str().unwrap()),
            "{i}"
        );
        assert_eq!(i["restitution_law"], "energetic");
        let (ln, lt) = (
            i["normal_impulse"].as_f64().unwrap(),
            i["tangential_impulse"].as_f64().unwrap(),
        );
        // Coulomb's cone, with μ = 0.3 from the file.
        assert!(ln > 0.0 && lt.abs() <= 0.3 * ln * (1.0 + 1e-15), "{i}");
        // The loss is the energy balance (no impressed impulses in the file).
        let balance = o["energy_before"].as_f64().unwrap() - o["energy_after"].as_f64().unwrap();
        let lost = i["energy_lost"].as_f64().unwrap();
        assert!(
            lost > 0.0 && (lost - balance).abs() < 1e-12 * balance,
            "{i}"
        );
    }
    // The frictionless and stick files have no `impact`.
    let v = json(&["impulse", "--json", &shipped("oblique-collision.toml")]);
    assert!(v["continuous"].get("impact").is_none());
    let text = flexarm(&["impulse", &path]);
    assert!(text.status.success());
    let text = String::from_utf8_lossy(&text.stdout);
    assert!(
        text.contains("impact process") && text.contains("regime"),
        "{text}"
    );
}

#[test]
fn a_negative_friction_coefficient_exits_2_naming_the_key() {
    let text = std::fs::read_to_string(shipped("oblique-collision-coulomb.toml"))
        .unwrap()
        .replace("friction_coefficient = 0.3", "friction_coefficient = -0.3");
    let file = scratch("coulomb", "negative").join("s.toml");
    std::fs::write(&file, text).unwrap();
    let out = flexarm(&["impulse", file.to_str().unwrap()]);
    assert_eq!(out.status.code(), Some(2));
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(err.contains("event.friction_coefficient"), "{err}");
}
