//! Regression: `flexarm impulse` on a scenario whose hub is driven (`[hub] motion`)
//! reported the free hub's jump, while `flexarm simulate` holds a driven hub during the
//! event. Both now solve the same event: the hub does not move, and the tip's jump is
//! the one the finite motion starts from.

mod common;

use common::{json, paper_text, scratch};

#[test]
fn impulse_reports_the_event_the_driven_finite_motion_starts_from() {
    let text = paper_text();
    let cut = text.find("[friction]").expect("the paper has friction");
    let driven = format!(
        "{}\n[hub]\nmotion = \"spin_up\"\nspin_rate = 1.0\nspin_up_time = 2.0\n",
        &text[..cut]
    )
    .replace("duration = 10.0", "duration = 0.01");
    let dir = scratch("driven", "impulse");
    let path = dir.join("driven.toml");
    std::fs::write(&path, driven).unwrap();
    let path = path.to_str().unwrap();

    let event = json(&["impulse", path, "--json"]);
    let free = json(&["impulse", "--json"]);
    for model in ["continuous", "finite_element"] {
        let rate = event[model]["joint_rate"].as_f64().unwrap();
        assert!(rate.abs() < 1e-15, "{model}: hub rate {rate}");
    }
    // The continuous solution's free hub does not move either (Eq. 26: q̇1⁺ = 0); the FE
    // model's does, so held and free differ there.
    assert_ne!(
        event["finite_element"]["tip_rate"],
        free["finite_element"]["tip_rate"]
    );

    // The paper's scenario starts from the continuous solution's tip rate.
    let out = dir.join("out");
    let run = common::flexarm(&["simulate", path, "--out", out.to_str().unwrap()]);
    assert!(
        run.status.success(),
        "{}",
        String::from_utf8_lossy(&run.stderr)
    );
    let summary: serde_json::Value =
        serde_json::from_slice(&std::fs::read(out.join("summary.json")).unwrap()).unwrap();
    assert_eq!(
        summary["initial_tip_rate"], event["continuous"]["tip_rate"],
        "simulate starts from the reported event"
    );
}
