//! Regression: a driven hub with a large hub term δ = dᵀA d made the integrator grind.
//!
//! Bug: with a prescribed hub acceleration the unknown torque was eliminated after the
//! Sherman–Morrison solve, so the accelerations came out as the difference of terms of
//! size δ·|F₀| (the gyroscopic hub force −2q̇1 dᵀAḋ grows with the square of the
//! deflection). On the diverging `paper` model of the Kane–Ryan–Banerjee spin-up that
//! cancellation noise exceeded the error tolerance: 736 000 steps to reach 15.5 s and no
//! end in sight. Fix: any e₀ component of the force is absorbed by the unknown torque,
//! so it is left out of the solve and the system is solved with the constant M₀ alone.

use flexarm::dynamics::{Model, simulate};
use flexarm::scenario::Scenario;

#[test]
fn diverging_driven_model_integrates_with_a_normal_step_count() {
    let path =
        std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../../scenarios/kane-spin-up.toml");
    let mut s = Scenario::from_path(&path).unwrap();
    s.motion.settings.model = Model::Paper;
    let r = simulate(&s.problem, s.elements, &s.motion, &mut |_| {}).unwrap();
    assert!(r.summary.failure.is_none());
    assert!(
        r.summary.accepted_steps < 100_000,
        "{} steps",
        r.summary.accepted_steps
    );
    assert!(r.summary.peak_tip_deflection > 1e6);
    // The balances hold even on the diverging solution.
    assert!(
        r.summary.energy_balance_error < 1e-8,
        "{:e}",
        r.summary.energy_balance_error
    );
}
