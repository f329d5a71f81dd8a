//! Regression: a driven hub's event. `simulate` holds a prescribed hub during the event (it
//! cannot take a velocity jump), but `flexarm impulse`, `convergence`, `sweep` and the
//! Python `impulse` solved the same scenario with the hub free, so they reported a joint
//! rate jump the finite motion never starts from. All of them now solve
//! `Scenario::event_problem`.

use flexarm::dynamics::{InitialState, simulate};
use flexarm::impulse::{solve_continuous, solve_fe};
use flexarm::scenario::{PAPER_SCENARIO, Scenario};

/// The paper's capture with the hub driven by a spin-up (no friction: a driven joint
/// has none).
fn driven() -> Scenario {
    let cut = PAPER_SCENARIO
        .find("[friction]")
        .expect("the paper has friction");
    let text = format!(
        "{}\n[hub]\nmotion = \"spin_up\"\nspin_rate = 1.0\nspin_up_time = 2.0\n",
        &PAPER_SCENARIO[..cut]
    );
    Scenario::from_toml_str(&text, "driven capture").expect("valid")
}

#[test]
fn a_driven_hub_is_held_in_every_solution_of_the_event() {
    let s = driven();
    let held = s.event_problem();
    let free_fe = solve_fe(&s.problem, s.elements).unwrap().outcome;
    let fe = solve_fe(&held, s.elements).unwrap().outcome;
    let cont = solve_continuous(&held).unwrap().outcome;
    // Free, the capture spins the hub up (the paper's FE q̇1⁺ is -1.3e-6 rad/s at 10
    // elements, but with the object's momentum the rigid rotation takes its share);
    // held, it does not move.
    assert!(fe.joint_rate.abs() < 1e-15, "{}", fe.joint_rate);
    assert!(cont.joint_rate.abs() < 1e-15, "{}", cont.joint_rate);
    assert!((free_fe.tip_rate - fe.tip_rate).abs() > 1e-6 * fe.tip_rate.abs());

    // The finite motion starts from exactly this event.
    for (state, expected) in [
        (InitialState::FiniteElement, fe.tip_rate),
        (InitialState::Continuous, cont.tip_rate),
    ] {
        let mut m = s.clone();
        m.motion.settings.initial_state = state;
        m.motion.settings.duration = 1e-3;
        let run = simulate(&m.problem, m.elements, &m.motion, &mut |_| {}).unwrap();
        // Bit for bit: the same solve of the same problem.
        assert_eq!(
            run.summary.initial_tip_rate.to_bits(),
            expected.to_bits(),
            "{state:?}"
        );
        assert!(run.summary.initial_joint_rate.abs() < 1e-15);
    }
}
