//! Reproduction of the paper's Table 1, with the exact FE solution established
//! independently in exact rational arithmetic.
//!
//! The reference, `flexarm::reference::exact`, builds the FE model in the paper's own
//! (relative) coordinates with the hub row coupling to every node, in exact rational
//! arithmetic, so it shares neither the formulation (the production solver works in
//! absolute coordinates with a banded matrix) nor the arithmetic with it.

use flexarm::impulse::{ImpulseProblem, solve_continuous, solve_fe};
use flexarm::reference::exact::{Q, exact_fe_capture};
use flexarm::reference::{CONTINUOUS_TIP_RATE, ROUND_OFF_ROWS, TABLE_1, agrees_in_printed_digits};
use num_traits::{Signed, ToPrimitive};

fn relative_difference(ours: f64, exact: &Q) -> f64 {
    let e = exact.to_f64().unwrap();
    (ours - e).abs() / e.abs()
}

#[test]
fn table_1_printed_digits_are_reproduced() {
    let problem = ImpulseProblem::paper();
    for row in TABLE_1 {
        let s = solve_fe(&problem, row.elements).unwrap().outcome;
        assert!(
            agrees_in_printed_digits(s.tip_rate, row.tip_rate),
            "{} elements: tip rate {} vs printed {}",
            row.elements,
            s.tip_rate,
            row.tip_rate
        );
        if !ROUND_OFF_ROWS.contains(&row.elements) {
            assert!(
                agrees_in_printed_digits(s.joint_rate, row.joint_rate),
                "{} elements: joint rate {} vs printed {}",
                row.elements,
                s.joint_rate,
                row.joint_rate
            );
        }
    }
    let c = solve_continuous(&problem).unwrap().outcome;
    assert!(agrees_in_printed_digits(c.tip_rate, CONTINUOUS_TIP_RATE));
    assert!(c.joint_rate.abs() < f64::MIN_POSITIVE);
}

#[test]
fn joint_rates_match_the_exact_fe_solution_where_the_paper_hit_round_off() {
    let problem = ImpulseProblem::paper();
    for elements in [5, 10, 15, 20, 30] {
        let (q1_exact, q6_exact) = exact_fe_capture(elements);
        let s = solve_fe(&problem, elements).unwrap().outcome;
        // Required: 3 significant digits of the exact FE joint rate; we get far more.
        let rel = relative_difference(s.joint_rate, &q1_exact);
        println!("{elements}: rel {rel:e}");
        assert!(
            rel < 1e-12,
            "{elements} elements: q̇1⁺ {} vs exact {} (rel {rel:e})",
            s.joint_rate,
            q1_exact.to_f64().unwrap()
        );
        assert!(relative_difference(s.tip_rate, &q6_exact) < 1e-14);
        assert!(q1_exact.is_negative());
    }
    // The exact values differ from the paper's printed round-off-level ones.
    let (q15, _) = exact_fe_capture(15);
    let (q20, _) = exact_fe_capture(20);
    assert!((q15.to_f64().unwrap() - -1.1059100261e-9).abs() < 1e-18);
    assert!((q20.to_f64().unwrap() - -1.1387708517e-12).abs() < 1e-21);
}
