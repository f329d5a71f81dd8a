//! The integrators' step budget `[simulation] max_steps` (issue 11, class 2): a run that
//! needs more steps than the budget, over all its phases, stops with a failure naming the
//! key; the key is range-checked and refused where it would do nothing.

use flexarm::dynamics::settings::DEFAULT_MAX_STEPS;
use flexarm::dynamics::simulate;
use flexarm::scenario::{PAPER_SCENARIO, Scenario};

fn paper_with(simulation: &str) -> Result<Scenario, flexarm::scenario::ScenarioError> {
    let (head, tail) = PAPER_SCENARIO.split_once("[simulation]").unwrap();
    let rest = tail.find("\n[").map_or("", |i| &tail[i..]);
    Scenario::from_toml_str(&format!("{head}[simulation]\n{simulation}\n{rest}"), "test")
}

#[test]
fn exceeding_the_step_budget_is_a_failure_naming_the_key() {
    // DOP853 needs ≈ 6.4·10⁴ steps for the paper's 10 s (15 events); a budget of 2000 is
    // spent within the first phases, each of which the integrator restarts.
    let s = paper_with("integrator = \"dop853\"\nmax_steps = 2000").unwrap();
    let r = simulate(&s.problem, s.elements, &s.motion, &mut |_| {}).unwrap();
    let f = r.summary.failure.as_ref().expect("the run stops");
    assert!(f.reason.contains("simulation.max_steps"), "{}", f.reason);
    assert!(f.time > 0.0 && f.time < 10.0, "{}", f.time);
    let steps = r.summary.accepted_steps + r.summary.rejected_steps;
    assert!(steps <= 2000 + 2, "{steps} steps");
    assert!(!r.samples.is_empty(), "what was computed is kept");

    // The default budget lets the run finish.
    assert_eq!(s.motion.settings.max_steps, 2000);
    let s = paper_with("integrator = \"dop853\"").unwrap();
    assert_eq!(s.motion.settings.max_steps, DEFAULT_MAX_STEPS);
    let r = simulate(&s.problem, s.elements, &s.motion, &mut |_| {}).unwrap();
    assert!(r.summary.failure.is_none(), "{:?}", r.summary.failure);
}

#[test]
fn the_step_budget_key_is_checked() {
    for (text, what) in [
        ("max_steps = 0", "must be an integer"),
        ("max_steps = 2.5", "expected an integer"),
        ("max_steps = 1e13", "must be an integer"),
        (
            "integrator = \"exact\"\nmax_steps = 10",
            "not used by integrator = \"exact\"",
        ),
    ] {
        let e = paper_with(text).unwrap_err();
        assert_eq!(e.key, "simulation.max_steps", "{text}: {e}");
        assert!(e.message.contains(what), "{text}: {e}");
    }
}
