//! Speed of the finite motion.
//!
//! * `rhs/N` — one evaluation of the equations of motion (accelerations of all
//!   2N + 1 coordinates), for N = 10 … 1000: O(N);
//! * `paper_experiment_10s` — the default scenario (10 elements, 10 s, DOP853, friction
//!   and damping on), the run `flexarm simulate` does;
//! * `paper_experiment_10s_dopri5` — the same with DOPRI5.
//!
//! Run: `cargo bench -p flexarm --bench finite_motion`.

use divan::Bencher;
use flexarm::dynamics::{ArmEquations, Damping, Hub, Model, simulate};
use flexarm::model::Arm;
use flexarm::scenario::Scenario;

fn main() {
    divan::main();
}

#[divan::bench(args = [10, 30, 100, 300, 1000])]
fn rhs(b: Bencher, n: usize) {
    let damping = Some(Damping {
        mass_coefficient: 0.2,
        stiffness_coefficient: 2e-5,
    });
    let mut eq = ArmEquations::new(&Arm::paper(), 1.05, n, Model::Paper, damping).unwrap();
    let dofs = eq.dofs();
    let q: Vec<f64> = (0..dofs).map(|i| 1e-3 * (i as f64).sin()).collect();
    let v: Vec<f64> = (0..dofs).map(|i| 1e-2 * (i as f64).cos()).collect();
    let mut acc = vec![0.0; dofs];
    b.bench_local(|| {
        eq.accelerations(
            divan::black_box(&q),
            divan::black_box(&v),
            Hub::Torque(0.01),
            &mut acc,
        )
        .joint_acceleration
    });
}

#[divan::bench(sample_count = 5)]
fn paper_experiment_10s(b: Bencher) {
    let s = Scenario::paper();
    b.bench(|| {
        simulate(&s.problem, s.elements, &s.motion, &mut |_| {})
            .unwrap()
            .summary
            .final_joint_angle
    });
}

#[divan::bench(sample_count = 5)]
fn paper_experiment_10s_dopri5(b: Bencher) {
    let mut s = Scenario::paper();
    s.motion.settings.integrator = flexarm::dynamics::Integrator::Dopri5;
    b.bench(|| {
        simulate(&s.problem, s.elements, &s.motion, &mut |_| {})
            .unwrap()
            .summary
            .final_joint_angle
    });
}
