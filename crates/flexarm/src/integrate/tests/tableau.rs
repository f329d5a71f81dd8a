//! The coefficient tables checked as exact rationals (from the decimals as written in the
//! source) against the Runge–Kutta order conditions, and in f64.
//!
//! Order conditions (HNW 1993, Sect. II.2, Theorem 2.13): a method with weights b is of
//! order p iff Σ_i b_i Φ_i(t) = 1/γ(t) for all rooted trees t with |t| ≤ p, where
//! Φ_i(leaf) = 1, Φ_i([t_1, …, t_m]) = Π_k (A Φ(t_k))_i and γ([t_1, …, t_m]) = |t| Π γ(t_k).
//! A continuous extension b(θ) has order p* iff Σ_i b_i(θ) Φ_i(t) = θ^|t|/γ(t), |t| ≤ p*.

use crate::integrate::{dop853, dopri5};
use num_bigint::BigInt;
use num_rational::BigRational;
use num_traits::{One, Signed, Zero};

type Q = BigRational;

/// Parses a decimal such as `-0.8428e+01` or `19372.0` exactly.
fn decimal(s: &str) -> Q {
    let s: String = s.chars().filter(|c| !c.is_whitespace()).collect();
    let (mantissa, exp) = match s.find(['e', 'E']) {
        Some(p) => (&s[..p], s[p + 1..].parse::<i32>().unwrap()),
        None => (&s[..], 0),
    };
    let (neg, mantissa) = match mantissa.strip_prefix('-') {
        Some(m) => (true, m),
        None => (false, mantissa),
    };
    let (int, frac) = mantissa.split_once('.').unwrap_or((mantissa, ""));
    let digits: BigInt = format!("{int}{frac}").parse().unwrap();
    let e = exp - frac.len() as i32;
    let ten = BigInt::from(10);
    let mut q = if e >= 0 {
        Q::from_integer(digits * ten.pow(e as u32))
    } else {
        Q::new(digits, ten.pow((-e) as u32))
    };
    if neg {
        q = -q;
    }
    q
}

/// A coefficient by name, zero if absent.
fn coef(table: &[(&str, &str, &str)], name: &str) -> Q {
    table
        .iter()
        .find(|(n, _, _)| *n == name)
        .map_or_else(Q::zero, |(_, num, den)| decimal(num) / decimal(den))
}

/// a_ij of an explicit method (zero for j ≥ i; names `A{i}{j}` are unique only for j < i).
fn a_ij(table: &[(&str, &str, &str)], i: usize, j: usize) -> Q {
    if j < i {
        coef(table, &format!("A{i}{j}"))
    } else {
        Q::zero()
    }
}

fn coef_f64(table: &[(&str, &str, &str)], name: &str) -> f64 {
    table
        .iter()
        .find(|(n, _, _)| *n == name)
        .map_or(0.0, |(_, num, den)| {
            let p = |s: &str| s.replace(' ', "").parse::<f64>().unwrap();
            p(num) / p(den)
        })
}

/// A Butcher tableau with stages 1..=s (0-based storage).
struct Tableau<T> {
    a: Vec<Vec<T>>,
    c: Vec<T>,
}

/// Rooted trees up to order `max`: each tree is (order, children as indices of earlier trees,
/// nondecreasing), canonical, so each unlabelled tree appears once.
fn trees(max: usize) -> Vec<(usize, Vec<usize>)> {
    let mut trees: Vec<(usize, Vec<usize>)> = vec![(1, vec![])];
    for order in 2..=max {
        let known = trees.len();
        // Multisets of earlier trees (nondecreasing indices) with total order `order − 1`.
        let mut stack: Vec<(Vec<usize>, usize)> = vec![(vec![], 0)];
        while let Some((children, sum)) = stack.pop() {
            if sum == order - 1 {
                trees.push((order, children));
                continue;
            }
            let from = children.last().copied().unwrap_or(0);
            for (idx, tree) in trees.iter().enumerate().take(known).skip(from) {
                if sum + tree.0 < order {
                    let mut ch = children.clone();
                    ch.push(idx);
                    stack.push((ch, sum + tree.0));
                }
            }
        }
    }
    trees
}

/// Φ(t) for every tree (exact) and γ(t).
fn elementary_weights(tab: &Tableau<Q>, trees: &[(usize, Vec<usize>)]) -> Vec<(Vec<Q>, Q)> {
    let s = tab.c.len();
    let mut phi: Vec<(Vec<Q>, Q)> = Vec::with_capacity(trees.len());
    let mut a_phi: Vec<Vec<Q>> = Vec::with_capacity(trees.len());
    for (order, children) in trees {
        let mut v = vec![Q::one(); s];
        let mut gamma = Q::from_integer(BigInt::from(*order));
        for &ch in children {
            for (vi, ai) in v.iter_mut().zip(&a_phi[ch]) {
                *vi = &*vi * ai;
            }
            gamma *= &phi[ch].1;
        }
        let av: Vec<Q> = (0..s)
            .map(|i| (0..s).fold(Q::zero(), |acc, j| acc + &tab.a[i][j] * &v[j]))
            .collect();
        a_phi.push(av);
        phi.push((v, gamma));
    }
    phi
}

fn dot(b: &[Q], v: &[Q]) -> Q {
    b.iter().zip(v).fold(Q::zero(), |acc, (x, y)| acc + x * y)
}

fn tiny(exp: u32) -> Q {
    Q::new(BigInt::one(), BigInt::from(10).pow(exp))
}

fn pow(x: &Q, k: usize) -> Q {
    (0..k).fold(Q::one(), |acc, _| acc * x)
}

fn dopri5_tableau() -> (Tableau<Q>, Vec<Q>, Vec<Q>) {
    let t = dopri5::DECIMALS;
    let s = 7;
    let a = (1..=s)
        .map(|i| (1..=s).map(|j| a_ij(t, i, j)).collect())
        .collect();
    let c = (1..=s)
        .map(|i| {
            if i >= 6 {
                Q::one()
            } else {
                coef(t, &format!("C{i}"))
            }
        })
        .collect();
    let b: Vec<Q> = (1..=s).map(|j| coef(t, &format!("A7{j}"))).collect();
    let e: Vec<Q> = (1..=s).map(|j| coef(t, &format!("E{j}"))).collect();
    (Tableau { a, c }, b, e)
}

/// DOP853 extended to 16 stages: 13 = FSAL (row b, c = 1), 14..16 the dense-output stages.
fn dop853_tableau() -> (Tableau<Q>, Vec<Q>) {
    let t = dop853::DECIMALS;
    let s = 16;
    let b: Vec<Q> = (1..=s).map(|j| coef(t, &format!("B{j}"))).collect();
    let a = (1..=s)
        .map(|i| {
            if i == 13 {
                b.clone()
            } else {
                (1..=s).map(|j| a_ij(t, i, j)).collect()
            }
        })
        .collect();
    let c = (1..=s)
        .map(|i| {
            if i == 12 || i == 13 {
                Q::one()
            } else {
                coef(t, &format!("C{i}"))
            }
        })
        .collect();
    (Tableau { a, c }, b)
}

#[test]
fn rooted_tree_counts() {
    let t = trees(8);
    let mut count = [0usize; 9];
    for (order, _) in &t {
        count[*order] += 1;
    }
    assert_eq!(count[1..], [1, 1, 2, 4, 9, 20, 48, 115]);
    assert_eq!(t.len(), 200);
}

#[test]
fn dopri5_rows_sum_to_nodes_and_order_conditions_hold_exactly() {
    let (tab, b, e) = dopri5_tableau();
    for (i, (row, ci)) in tab.a.iter().zip(&tab.c).enumerate() {
        let sum = row.iter().fold(Q::zero(), |acc, x| acc + x);
        assert_eq!(&sum, ci, "row {} sums to c", i + 1);
    }
    let trees = trees(6);
    let phi = elementary_weights(&tab, &trees);
    let mut order6_defect = false;
    for ((order, _), (v, gamma)) in trees.iter().zip(&phi) {
        let res = dot(&b, v) - gamma.recip();
        if *order <= 5 {
            assert!(
                res.is_zero(),
                "order condition fails for a tree of order {order}"
            );
        } else {
            order6_defect |= !res.is_zero();
        }
        // Embedded solution b̂ = b − e: order 4 exactly, not 5.
        let res_hat = dot(&e, v);
        if *order <= 4 {
            assert!(
                res_hat.is_zero(),
                "embedded order-4 condition, tree order {order}"
            );
        }
    }
    assert!(order6_defect, "DOPRI5 is not of order 6");
    let e_sum = e.iter().fold(Q::zero(), |acc, x| acc + x);
    assert!(e_sum.is_zero());
}

#[test]
fn dopri5_dense_output_has_order_4_exactly() {
    let (tab, b, _) = dopri5_tableau();
    let t = dopri5::DECIMALS;
    let s = 7;
    let d: Vec<Q> = (1..=s).map(|j| coef(t, &format!("D{j}"))).collect();
    let unit = |j: usize| -> Vec<Q> {
        (0..s)
            .map(|i| if i == j { Q::one() } else { Q::zero() })
            .collect()
    };
    let trees = trees(5);
    let phi = elementary_weights(&tab, &trees);
    for theta in [
        Q::new(1.into(), 3.into()),
        Q::new(1.into(), 2.into()),
        Q::new(9.into(), 10.into()),
    ] {
        // (y(θ) − y0)/h as weights on the stages, from CONTD5 with
        // c1 = Σb k, c2 = k1 − c1, c3 = c1 − k7 − c2, c4 = Σ d k.
        let c1 = b.clone();
        let c2: Vec<Q> = unit(0).iter().zip(&c1).map(|(x, y)| x - y).collect();
        let c3: Vec<Q> = (0..s).map(|i| &c1[i] - &unit(6)[i] - &c2[i]).collect();
        let th1 = Q::one() - &theta;
        let bt: Vec<Q> = (0..s)
            .map(|i| &theta * (&c1[i] + &th1 * (&c2[i] + &theta * (&c3[i] + &th1 * &d[i]))))
            .collect();
        for ((order, _), (v, gamma)) in trees.iter().zip(&phi) {
            let res = dot(&bt, v) - pow(&theta, *order) / gamma;
            if *order <= 4 {
                assert!(res.is_zero(), "dense order condition, tree order {order}");
            }
        }
    }
}

#[test]
fn dop853_rows_sum_to_nodes_and_order_conditions_hold_to_the_printed_digits() {
    let (tab, b) = dop853_tableau();
    let eps = tiny(26);
    for (i, (row, ci)) in tab.a.iter().zip(&tab.c).enumerate() {
        let sum = row.iter().fold(Q::zero(), |acc, x| acc + x);
        assert!((sum - ci).abs() < eps, "row {} sums to c", i + 1);
    }
    // Order 8 on the 12 stages (stages 13..16 have zero weight in b).
    let trees = trees(8);
    let phi = elementary_weights(&tab, &trees);
    let t = dop853::DECIMALS;
    let er: Vec<Q> = (1..=16).map(|j| coef(t, &format!("ER{j}"))).collect();
    let mut bhh = vec![Q::zero(); 16];
    bhh[0] = coef(t, "BHH1");
    bhh[8] = coef(t, "BHH2");
    bhh[11] = coef(t, "BHH3");
    let mut worst = Q::zero();
    for ((order, _), (v, gamma)) in trees.iter().zip(&phi) {
        let res = (dot(&b, v) - gamma.recip()).abs();
        if res > worst {
            worst = res.clone();
        }
        // 5th-order estimator: b̂ = b − er is of order 5.
        if *order <= 5 {
            assert!(dot(&er, v).abs() < eps, "er: order condition {order}");
        }
        // 3rd-order weights bhh on stages 1, 9, 12.
        if *order <= 3 {
            assert!(
                (dot(&bhh, v) - gamma.recip()).abs() < eps,
                "bhh: order condition {order}"
            );
        }
    }
    assert!(worst < tiny(24), "order-8 residual {worst}");
    // Not of order 9: the quadrature condition Σ b c⁸ = 1/9 fails.
    let c8: Vec<Q> = tab.c.iter().map(|c| pow(c, 8)).collect();
    let defect = (dot(&b, &c8) - Q::new(1.into(), 9.into())).abs();
    assert!(defect > tiny(8), "DOP853 is not of order 9");
}

#[test]
fn dop853_dense_output_has_order_7() {
    let (tab, b) = dop853_tableau();
    let t = dop853::DECIMALS;
    let s = 16;
    let d = |row: usize| -> Vec<Q> { (1..=s).map(|j| coef(t, &format!("D{row}{j}"))).collect() };
    let (d4, d5, d6, d7) = (d(4), d(5), d(6), d(7));
    let unit = |j: usize| -> Vec<Q> {
        (0..s)
            .map(|i| if i == j { Q::one() } else { Q::zero() })
            .collect()
    };
    let trees = trees(8);
    let phi = elementary_weights(&tab, &trees);
    let eps = tiny(24);
    for theta in [
        Q::new(1.into(), 3.into()),
        Q::new(1.into(), 2.into()),
        Q::new(4.into(), 5.into()),
    ] {
        // CONTD8: c1 = Σ b k, c2 = k1 − c1, c3 = c1 − k13 − c2, c4..c7 = Σ d k.
        let c1 = b.clone();
        let c2: Vec<Q> = (0..s).map(|i| &unit(0)[i] - &c1[i]).collect();
        let c3: Vec<Q> = (0..s).map(|i| &c1[i] - &unit(12)[i] - &c2[i]).collect();
        let th1 = Q::one() - &theta;
        let bt: Vec<Q> = (0..s)
            .map(|i| {
                let conpar = &d4[i] + &theta * (&d5[i] + &th1 * (&d6[i] + &theta * &d7[i]));
                &theta * (&c1[i] + &th1 * (&c2[i] + &theta * (&c3[i] + &th1 * conpar)))
            })
            .collect();
        let mut order8_defect = Q::zero();
        for ((order, _), (v, gamma)) in trees.iter().zip(&phi) {
            let res = (dot(&bt, v) - pow(&theta, *order) / gamma).abs();
            if *order <= 7 {
                assert!(
                    res < eps,
                    "dense order condition, tree order {order}: {res}"
                );
            } else if res > order8_defect {
                order8_defect = res;
            }
        }
        assert!(order8_defect > tiny(8), "dense output is not of order 8");
    }
}

/// The same conditions in f64, with the constants as the code uses them.
#[test]
fn order_conditions_hold_in_f64() {
    fn check(table: &[(&str, &str, &str)], s: usize, b: &[f64], c: &[f64], p: usize, tol: f64) {
        let a: Vec<Vec<f64>> = (1..=s)
            .map(|i| {
                (1..=s)
                    .map(|j| {
                        if j < i {
                            coef_f64(table, &format!("A{i}{j}"))
                        } else {
                            0.0
                        }
                    })
                    .collect()
            })
            .collect();
        for i in 0..s {
            let sum: f64 = a[i].iter().sum();
            assert!(
                (sum - c[i]).abs() <= tol,
                "row {} sum {sum} vs c {}",
                i + 1,
                c[i]
            );
        }
        let trees = trees(p);
        let mut phi: Vec<Vec<f64>> = Vec::new();
        let mut aphi: Vec<Vec<f64>> = Vec::new();
        let mut gamma: Vec<f64> = Vec::new();
        let mut worst: f64 = 0.0;
        for (order, children) in &trees {
            let mut v = vec![1.0; s];
            let mut g = *order as f64;
            for &ch in children {
                for i in 0..s {
                    v[i] *= aphi[ch][i];
                }
                g *= gamma[ch];
            }
            let av = (0..s)
                .map(|i| (0..s).map(|j| a[i][j] * v[j]).sum())
                .collect();
            let res: f64 = b.iter().zip(&v).map(|(x, y)| x * y).sum::<f64>() - 1.0 / g;
            worst = worst.max(res.abs());
            aphi.push(av);
            phi.push(v);
            gamma.push(g);
        }
        assert!(worst <= tol, "worst f64 order residual {worst:e}");
    }
    let t5 = dopri5::DECIMALS;
    let b5: Vec<f64> = (1..=7).map(|j| coef_f64(t5, &format!("A7{j}"))).collect();
    let c5: Vec<f64> = (1..=7)
        .map(|i| {
            if i >= 6 {
                1.0
            } else {
                coef_f64(t5, &format!("C{i}"))
            }
        })
        .collect();
    check(t5, 7, &b5, &c5, 5, 1e-14);
    let t8 = dop853::DECIMALS;
    let b8: Vec<f64> = (1..=12).map(|j| coef_f64(t8, &format!("B{j}"))).collect();
    let c8: Vec<f64> = (1..=12)
        .map(|i| {
            if i == 12 {
                1.0
            } else {
                coef_f64(t8, &format!("C{i}"))
            }
        })
        .collect();
    check(t8, 12, &b8, &c8, 8, 2e-14);
    // b sums to 1.
    assert!((b5.iter().sum::<f64>() - 1.0).abs() <= 4.0 * f64::EPSILON);
    assert!((b8.iter().sum::<f64>() - 1.0).abs() <= 16.0 * f64::EPSILON);
}
