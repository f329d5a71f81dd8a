//! The FE impulsive solution converges to the continuous closed form as elements
//! grow, for general pre-impact states (q1 ≠ 0, deformed and moving link, impressed
//! impulses of every kind, capture and both collision models).
//!
//! Observed behaviour (printed by the test): the tip rate, object velocity, contact
//! impulse and post-event energy converge at first order in h = l/N — the continuous
//! solution's velocity field jumps at the tip (q̇6⁺ ≠ ẇ⁺(l)), which C¹ Hermite elements
//! can only resolve over the last element, whose mass is O(h). The joint rate converges
//! faster (the hub sees the tip through the band of the mass matrix, exponentially weakly).

mod common;

use common::{Impulses, Rng, random_problem};
use flexarm::impulse::convergence::observed_order;
use flexarm::impulse::{Outcome, solve_continuous, solve_fe};

const COUNTS: [usize; 6] = [16, 32, 64, 128, 256, 512];

fn quantities(o: &Outcome) -> [f64; 6] {
    [
        o.tip_rate,
        o.object_velocity[0],
        o.object_velocity[1],
        o.contact_impulse[0],
        o.contact_impulse[1],
        o.energy_after,
    ]
}

#[test]
fn fe_converges_to_the_continuous_solution_at_first_order() {
    let mut rng = Rng::new(1993);
    let mut orders: Vec<f64> = Vec::new();
    let mut joint_ratio: Vec<f64> = Vec::new();
    for case in 0..80 {
        let p = random_problem(&mut rng, Impulses::All);
        let c = solve_continuous(&p).unwrap().outcome;
        let fe: Vec<Outcome> = COUNTS
            .iter()
            .map(|&n| solve_fe(&p, n).unwrap().outcome)
            .collect();
        let qc = quantities(&c);
        let scale = qc.iter().fold(1e-3, |m: f64, v| m.max(v.abs()));
        for k in 0..qc.len() {
            let err: Vec<f64> = fe.iter().map(|o| quantities(o)[k] - qc[k]).collect();
            let last = err[COUNTS.len() - 1].abs();
            assert!(
                last < 5e-3 * scale,
                "case {case} quantity {k}: error {last:e} at 512 elements"
            );
            if last > 1e-9 * scale {
                let p = observed_order(256, err[4], 512, err[5]).unwrap();
                assert!(
                    p > 0.8,
                    "case {case} quantity {k}: order {p} (errors {err:?})"
                );
                orders.push(p);
            }
        }
        // Joint rate: error small against the joint-rate jump and shrinking with N.
        let jump = (c.joint_rate - p.state.joint_rate).abs() + 1e-3;
        let e: Vec<f64> = fe
            .iter()
            .map(|o| (o.joint_rate - c.joint_rate).abs())
            .collect();
        assert!(
            e[5] < 1e-3 * jump && e[5] < e[1],
            "case {case}: joint-rate errors {e:?}"
        );
        joint_ratio.push(e[5] / jump);
    }
    orders.sort_by(f64::total_cmp);
    let median = orders[orders.len() / 2];
    println!(
        "observed order (N = 256 → 512) over {} quantity–case pairs: min {:.3}, median {median:.3}, max {:.3}",
        orders.len(),
        orders[0],
        orders[orders.len() - 1]
    );
    joint_ratio.sort_by(f64::total_cmp);
    println!(
        "joint-rate error at 512 elements / joint-rate jump: max {:.2e}",
        joint_ratio[joint_ratio.len() - 1]
    );
    assert!((0.95..1.1).contains(&median), "median order {median}");
}

#[test]
fn fe_energy_and_momentum_before_converge_at_fourth_order() {
    // The pre-impact fields enter the FE model through Hermite interpolation, O(h⁴).
    let mut rng = Rng::new(7);
    for _ in 0..20 {
        let p = random_problem(&mut rng, Impulses::None);
        let c = solve_continuous(&p).unwrap().outcome;
        let e = |n: usize| (solve_fe(&p, n).unwrap().outcome.energy_before - c.energy_before).abs();
        let (e8, e16) = (e(8), e(16));
        if e16 > 1e-13 * c.energy_before {
            let order = observed_order(8, e8, 16, e16).unwrap();
            assert!((3.5..4.6).contains(&order), "energy-before order {order}");
        }
    }
}
