//! The exact finite-element solution of the paper's capture, in rational arithmetic.
//!
//! An independent reference for the production solver: it builds the FE model in the
//! paper's own (relative) coordinates — q1 plus the clamped beam's nodal w, w' — with the
//! hub row coupling to every node (ρA∫xN), from the decimal parameters taken as exact
//! rationals, and solves Jourdain's equations by exact Gaussian elimination. It shares
//! neither the formulation (the library solves in absolute coordinates with a banded
//! matrix) nor the arithmetic with [`crate::impulse::solve_fe`]. Cost grows like N³ with
//! big-integer growth: fine for the paper's 5–20 elements (about a second in all).

use num_bigint::BigInt;
use num_rational::BigRational;
use num_traits::{One, ToPrimitive, Zero};

/// Exact rationals.
pub type Q = BigRational;

/// An exact rational from a decimal literal such as "1.3233e-4".
pub fn dec(s: &str) -> Q {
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
pub fn exact_fe_capture(elements: usize) -> (Q, Q) {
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

/// The exact FE solution of the capture, rounded to f64: (q̇1⁺ rad/s, q̇6⁺ m/s).
pub fn exact_fe_capture_f64(elements: usize) -> (f64, f64) {
    let (a, b) = exact_fe_capture(elements);
    (
        a.to_f64().unwrap_or(f64::NAN),
        b.to_f64().unwrap_or(f64::NAN),
    )
}
