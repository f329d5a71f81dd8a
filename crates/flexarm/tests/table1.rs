//! Reproduction of the paper's Table 1, with the exact FE solution established
//! independently in exact rational arithmetic.
//!
//! The reference builds the FE model in the paper's own (relative) coordinates —
//! q1 plus the clamped beam's nodal w, w' — with the hub row coupling to every node
//! (ρA∫xN), so it shares neither the formulation (the library solves in absolute
//! coordinates with a banded matrix) nor the arithmetic (BigRational here) with the
//! production solver.

use flexarm::impulse::{ImpulseProblem, solve_continuous, solve_fe};
use flexarm::reference::{CONTINUOUS_TIP_RATE, ROUND_OFF_ROWS, TABLE_1, agrees_in_printed_digits};
use num_bigint::BigInt;
use num_rational::BigRational;
use num_traits::{One, Signed, ToPrimitive, Zero};

type Q = BigRational;

/// An exact rational from a decimal literal such as "1.3233e-4".
fn dec(s: &str) -> Q {
    let (mantissa, exp) = match s.split_once('e') {
        Some((m, e)) => (m, e.parse::<i32>().unwrap()),
        None => (s, 0),
    };
    let (int, frac) = mantissa.split_once('.').unwrap_or((mantissa, ""));
    let digits: BigInt = format!("{int}{frac}").parse().unwrap();
    let scale = exp - frac.len() as i32;
    let ten = BigInt::from(10);
    if scale >= 0 {
        Q::from_integer(digits * num_traits::pow(ten, scale as usize))
    } else {
        Q::new(digits, num_traits::pow(ten, (-scale) as usize))
    }
}

fn q(n: i64) -> Q {
    Q::from_integer(BigInt::from(n))
}

/// Exact FE capture of the paper's experiment in relative coordinates: returns (q̇1⁺, q̇6⁺).
fn exact_fe_capture(elements: usize) -> (Q, Q) {
    let l = dec("0.725");
    let rho_a = dec("0.874");
    let jr = dec("1.3233e-4");
    let me = dec("0.55");
    let mob = dec("0.5");
    let v = dec("-0.76");
    let h = &l / q(elements as i64);
    let n = 1 + 2 * elements; // q1, then (w, w') of nodes 1..N
    let mut m = vec![vec![Q::zero(); n]; n];
    // Hub: J_r + J_l + m_e l², J_l = ρA l³/3.
    m[0][0] = &jr + &rho_a * &l * &l * &l / q(3) + &me * &l * &l;
    for e in 0..elements {
        let xa = &h * q(e as i64);
        let h2 = &h * &h;
        let c = &rho_a * &h / q(420);
        let me_ = [
            [q(156), q(22) * &h, q(54), q(-13) * &h],
            [q(22) * &h, q(4) * &h2, q(13) * &h, q(-3) * &h2],
            [q(54), q(13) * &h, q(156), q(-22) * &h],
            [q(-13) * &h, q(-3) * &h2, q(-22) * &h, q(4) * &h2],
        ];
        // ∫(x_a + ξ) N_i dξ: ∫N = (h/2, h²/12, h/2, −h²/12), ∫ξN = (3h²/20, h³/30, 7h²/20, −h³/20).
        let h3 = &h2 * &h;
        let coupling = [
            &xa * &h / q(2) + q(3) * &h2 / q(20),
            &xa * &h2 / q(12) + &h3 / q(30),
            &xa * &h / q(2) + q(7) * &h2 / q(20),
            -(&xa * &h2) / q(12) - &h3 / q(20),
        ];
        let dofs: [Option<usize>; 4] = if e == 0 {
            [None, None, Some(1), Some(2)]
        } else {
            [
                Some(2 * e - 1),
                Some(2 * e),
                Some(2 * e + 1),
                Some(2 * e + 2),
            ]
        };
        for i in 0..4 {
            let Some(gi) = dofs[i] else { continue };
            let ci = &rho_a * &coupling[i];
            m[0][gi] += &ci;
            m[gi][0] += &ci;
            for j in 0..4 {
                let Some(gj) = dofs[j] else { continue };
                m[gi][gj] += &c * &me_[i][j];
            }
        }
    }
    let tip = n - 2;
    m[0][tip] += &me * &l;
    m[tip][0] += &me * &l;
    m[tip][tip] += &me;
    // Capture: the object moves with the tip (q̇3⁺ = l q̇1⁺ + q̇6⁺ at q1 = 0, q6 = 0),
    // so Jourdain's equations read (M + m_ob g gᵀ) v⁺ = m_ob q̇3⁻ g, g = l e₀ + e_tip.
    let mut g = vec![Q::zero(); n];
    g[0] = l.clone();
    g[tip] = Q::one();
    let mut a: Vec<Vec<Q>> = (0..n)
        .map(|i| {
            let mut row: Vec<Q> = (0..n).map(|j| &m[i][j] + &mob * &g[i] * &g[j]).collect();
            row.push(&mob * &v * &g[i]);
            row
        })
        .collect();
    // Exact Gaussian elimination.
    for k in 0..n {
        let p = (k..n).find(|&i| !a[i][k].is_zero()).unwrap();
        a.swap(k, p);
        for i in k + 1..n {
            if a[i][k].is_zero() {
                continue;
            }
            let f = &a[i][k] / &a[k][k];
            for j in k..=n {
                let t = &f * &a[k][j];
                a[i][j] -= t;
            }
        }
    }
    let mut x = vec![Q::zero(); n];
    for i in (0..n).rev() {
        let mut s = a[i][n].clone();
        for j in i + 1..n {
            s -= &a[i][j] * &x[j];
        }
        x[i] = s / &a[i][i];
    }
    (x[0].clone(), x[tip].clone())
}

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
