//! The finite-element modal analysis (`flexarm::modes::fe`) against the exact frequencies and
//! shapes of the continuous arm (`natural_frequencies`, `mode_shape`, `rotating_frequencies`):
//! convergence at the theoretical rate O(h⁴), Rayleigh–Ritz upper bounds, M-orthogonality,
//! the free joint's rigid mode, and the spinning arm for λ = 0 … 10.
//!
//! Run with `--nocapture` to see the error and order tables.

use flexarm::impulse::convergence::observed_order;
use flexarm::modes::{
    FeModes, FeProblem, ModalBeam, Root, fe_modes, mode_shape, natural_frequencies,
    rotating_frequencies,
};

/// The paper's experimental arm (Kövecses & Cleghorn 2004, Section 5): end effector 0.55 kg,
/// or 1.05 kg with the captured 0.5 kg object.
fn paper_arm(tip_mass: f64) -> ModalBeam {
    ModalBeam {
        length: 0.725,
        linear_density: 0.874,
        flexural_rigidity: 6.5e10 * 2.67e-10,
        hub_inertia: 1.3233e-4,
        tip_mass,
    }
}

const MODES: usize = 5;
const TIP_MASSES: [f64; 2] = [0.55, 1.05];

fn rel(a: f64, b: f64) -> f64 {
    (a - b) / b
}

fn solve(beam: &ModalBeam, problem: FeProblem, elements: usize) -> FeModes {
    fe_modes(beam, problem, elements, MODES).unwrap()
}

fn problems() -> [(Root, FeProblem); 2] {
    [
        (Root::Locked, FeProblem::Locked),
        (Root::Free, FeProblem::Free),
    ]
}

#[test]
fn frequencies_converge_to_the_exact_ones_at_fourth_order() {
    // Eigenvalue error O(h^{2(p−1)}) = O(h⁴) for cubic elements of a fourth-order problem.
    let counts = [10, 20, 40, 80];
    for tip_mass in TIP_MASSES {
        let beam = paper_arm(tip_mass);
        for (root, problem) in problems() {
            let exact = natural_frequencies(&beam, root, MODES).unwrap();
            let errors: Vec<Vec<f64>> = counts
                .iter()
                .map(|&n| {
                    let f = solve(&beam, problem, n).frequencies_hz();
                    f.iter().zip(&exact).map(|(a, b)| rel(*a, *b)).collect()
                })
                .collect();
            println!("m_tip = {tip_mass} kg, {root:?}: relative error (observed order)");
            for (k, e) in counts.iter().zip(&errors) {
                print!("  N = {k:3}");
                for i in 0..MODES {
                    print!("  {:9.2e}", e[i]);
                }
                println!();
            }
            for w in 0..counts.len() - 1 {
                print!("  order {:3}→{:3}", counts[w], counts[w + 1]);
                for i in 0..MODES {
                    let p =
                        observed_order(counts[w], errors[w][i], counts[w + 1], errors[w + 1][i])
                            .unwrap();
                    print!("  {p:6.3}");
                    assert!(
                        (p - 4.0).abs() < 0.1,
                        "m_tip {tip_mass}, {root:?}, mode {}: order {p} from N = {} to {}",
                        i + 1,
                        counts[w],
                        counts[w + 1]
                    );
                }
                println!();
            }
        }
    }
}

#[test]
fn two_hundred_elements_agree_to_1e_7() {
    for tip_mass in TIP_MASSES {
        let beam = paper_arm(tip_mass);
        for (root, problem) in problems() {
            let exact = natural_frequencies(&beam, root, MODES).unwrap();
            let fe = solve(&beam, problem, 200).frequencies_hz();
            for i in 0..MODES {
                let e = rel(fe[i], exact[i]);
                assert!(
                    e.abs() < 1e-7,
                    "m_tip {tip_mass}, {root:?}, mode {}: {} vs {} ({e:e})",
                    i + 1,
                    fe[i],
                    exact[i]
                );
            }
        }
    }
}

#[test]
fn the_paper_arm_first_frequencies() {
    // The values the CLI tests pin: captured object (1.05 kg) and end effector alone.
    for (tip_mass, locked, free) in [(1.05, 1.6983, 13.9937), (0.55, 2.2230, 14.5408)] {
        let beam = paper_arm(tip_mass);
        let l = solve(&beam, FeProblem::Locked, 10).frequencies_hz()[0];
        let f = solve(&beam, FeProblem::Free, 10).frequencies_hz()[0];
        assert!((l - locked).abs() < 5e-5, "{l}");
        assert!((f - free).abs() < 5e-4, "{f}");
    }
}

#[test]
fn fe_frequencies_are_upper_bounds_of_the_exact_ones() {
    // Rayleigh–Ritz: the k-th FE eigenvalue bounds the k-th exact one from above, on every
    // mesh (checked to the rounding of the exact values).
    for tip_mass in [0.0, 0.55, 1.05] {
        let beam = paper_arm(tip_mass);
        for (root, problem) in problems() {
            let exact = natural_frequencies(&beam, root, MODES).unwrap();
            for n in [3, 5, 8, 13, 21, 34, 55] {
                let fe = solve(&beam, problem, n).frequencies_hz();
                for i in 0..MODES {
                    assert!(
                        fe[i] >= exact[i] * (1.0 - 8.0 * f64::EPSILON),
                        "m_tip {tip_mass}, {root:?}, N = {n}, mode {}: {} < {}",
                        i + 1,
                        fe[i],
                        exact[i]
                    );
                }
            }
        }
    }
}

#[test]
fn modes_are_mass_orthonormal_and_stiffness_orthogonal() {
    // Checked with the physical matrices (the solver works in scaled coordinates). The
    // physical K carries the rounding of its entries, whose effect on a smooth mode's
    // quadratic form is ε κ with κ ∝ N⁴ (6e-8 observed at N = 200): the K tolerance scales so.
    for (_, problem) in problems()
        .into_iter()
        .chain([(Root::Locked, FeProblem::Spinning { spin_rate: 40.0 })])
    {
        for (n, count) in [(30, 12), (200, 5)] {
            let modes = fe_modes(&paper_arm(1.05), problem, n, count).unwrap();
            let w2 = modes.eigenvalues();
            let (mut worst_m, mut worst_k) = (0.0_f64, 0.0_f64);
            for i in 0..modes.len() {
                for j in 0..=i {
                    let delta = if i == j { 1.0 } else { 0.0 };
                    let m = modes.mass_inner_product(i, j) - delta;
                    let k = (modes.stiffness_inner_product(i, j) - delta * w2[i])
                        / (w2[i] * w2[j]).sqrt();
                    worst_m = worst_m.max(m.abs());
                    worst_k = worst_k.max(k.abs());
                }
            }
            println!("{problem:?}, N = {n}: max |φᵢᵀMφⱼ − δᵢⱼ| = {worst_m:.1e}, K: {worst_k:.1e}");
            assert!(
                worst_m < 1e-13,
                "{problem:?}, N = {n}: M-orthonormality {worst_m:e}"
            );
            let k_tolerance = 1e-9 * (n as f64 / 30.0).powi(4);
            assert!(
                worst_k < k_tolerance,
                "{problem:?}, N = {n}: K-orthogonality {worst_k:e}"
            );
            // The clamped problems keep the root slope at zero.
            if problem != FeProblem::Free {
                assert!((0..modes.len()).all(|i| modes.shape(i)[0].abs() < f64::MIN_POSITIVE));
            }
        }
    }
}

#[test]
fn free_joint_rigid_mode_is_found_and_flexible_modes_conserve_angular_momentum() {
    for tip_mass in TIP_MASSES {
        let beam = paper_arm(tip_mass);
        for n in [1, 4, 20, 200] {
            let modes = fe_modes(&beam, FeProblem::Free, n, 2.min(2 * n)).unwrap();
            let rigid = *modes.rigid_mode().unwrap();
            println!("m_tip {tip_mass}, N = {n}: {rigid:?}");
            assert!(rigid.ratio < 1e-12, "{rigid:?}");
            assert!((1.0 - rigid.alignment).abs() < 1e-12, "{rigid:?}");
            // The dense eigen-solver's own value: zero to its round-off ε κ, below ω₁² · 1e-6.
            assert!(rigid.dense_eigenvalue.abs() < 1e-6 * modes.eigenvalues()[0]);
            // ⟨r, φ⟩_M = ∫ρA x w + m_tip l w(l) + J_r w'(0) = 0: no angular momentum.
            let r = modes.mesh().rigid_rotation();
            let norm = modes.mass_matrix().bilinear(&r, &r).sqrt();
            for i in 0..modes.len() {
                let h = modes.mass_matrix().bilinear(&r, modes.shape(i)) / norm;
                assert!(h.abs() < 1e-12, "N = {n}, mode {i}: {h:e}");
            }
        }
        assert!(
            fe_modes(&beam, FeProblem::Locked, 5, 1)
                .unwrap()
                .rigid_mode()
                .is_none()
        );
    }
}

#[test]
fn mode_shapes_converge_to_the_exact_shapes() {
    // Normalised to w(l) = 1 like `mode_shape`; max error over 201 points, O(h⁴).
    let beam = paper_arm(1.05);
    for (root, problem) in problems() {
        let exact = natural_frequencies(&beam, root, MODES).unwrap();
        let shapes: Vec<_> = exact
            .iter()
            .map(|&f| mode_shape(&beam, root, f).unwrap())
            .collect();
        let error = |n: usize| -> Vec<f64> {
            let modes = solve(&beam, problem, n);
            (0..MODES)
                .map(|i| {
                    let tip = modes.displacement(i, beam.length);
                    (0..=200)
                        .map(|k| {
                            let x = beam.length * k as f64 / 200.0;
                            (modes.displacement(i, x) / tip - shapes[i].displacement(x)).abs()
                        })
                        .fold(0.0, f64::max)
                })
                .collect()
        };
        let (e20, e40) = (error(20), error(40));
        for i in 0..MODES {
            let p = observed_order(20, e20[i], 40, e40[i]).unwrap();
            println!(
                "{root:?} mode {}: shape error {:.2e} at N = 40, order {p:.2}",
                i + 1,
                e40[i]
            );
            assert!(p > 3.7, "{root:?} mode {}: order {p}", i + 1);
            assert!(e40[i] < 1e-3, "{root:?} mode {}: {}", i + 1, e40[i]);
        }
        // The free joint's hub angle is the root slope of the shape.
        if problem == FeProblem::Free {
            let modes = solve(&beam, problem, 40);
            for i in 0..MODES {
                let (w0, slope) = (modes.shape(i)[0], modes.slope(i, 0.0));
                assert!((w0 - slope).abs() < 1e-12 * w0.abs().max(1.0));
                let tip = modes.displacement(i, beam.length);
                let s = shapes[i].slope(0.0);
                assert!(
                    (slope / tip - s).abs() < 1e-4 * s.abs().max(1.0),
                    "mode {i}"
                );
            }
        }
    }
}

#[test]
fn spinning_frequencies_converge_to_the_rotating_beam() {
    // λ = Ω sqrt(ρA l⁴/EI) from 0 to 10, with and without tip mass.
    let counts = [10, 20, 40];
    for tip_mass in [0.0, 0.55, 1.05] {
        let beam = paper_arm(tip_mass);
        for lambda in [0.0, 1.0, 2.0, 5.0, 10.0] {
            let spin_rate = lambda * beam.frequency_scale();
            let problem = FeProblem::Spinning { spin_rate };
            let exact = rotating_frequencies(&beam, spin_rate, MODES).unwrap();
            let errors: Vec<Vec<f64>> = counts
                .iter()
                .chain(&[100])
                .map(|&n| {
                    let f = solve(&beam, problem, n).frequencies_hz();
                    f.iter().zip(&exact).map(|(a, b)| rel(*a, *b)).collect()
                })
                .collect();
            print!("m_tip {tip_mass}, λ = {lambda:4}: error at N = 100");
            for i in 0..MODES {
                let e = errors[3][i];
                print!("  {e:9.2e}");
                assert!(
                    e.abs() < 1e-6,
                    "m_tip {tip_mass}, λ {lambda}, mode {}: {e:e}",
                    i + 1
                );
                assert!(errors.iter().all(|row| row[i] > -8.0 * f64::EPSILON));
            }
            print!("; orders 20→40");
            for i in 0..MODES {
                let p = observed_order(20, errors[1][i], 40, errors[2][i]).unwrap();
                print!("  {p:5.2}");
                assert!(
                    (p - 4.0).abs() < 0.15,
                    "m_tip {tip_mass}, λ {lambda}, mode {}: order {p}",
                    i + 1
                );
            }
            println!();
        }
    }
}

#[test]
fn zero_spin_is_the_locked_problem_and_the_sign_of_the_spin_does_not_matter() {
    let beam = paper_arm(0.55);
    let locked = solve(&beam, FeProblem::Locked, 25);
    let still = solve(&beam, FeProblem::Spinning { spin_rate: 0.0 }, 25);
    for (a, b) in locked.eigenvalues().iter().zip(still.eigenvalues()) {
        assert_eq!(a.to_bits(), b.to_bits());
    }
    for i in 0..MODES {
        for (a, b) in locked.shape(i).iter().zip(still.shape(i)) {
            assert_eq!(a.to_bits(), b.to_bits());
        }
    }
    let plus = solve(&beam, FeProblem::Spinning { spin_rate: 25.0 }, 25);
    let minus = solve(&beam, FeProblem::Spinning { spin_rate: -25.0 }, 25);
    for (a, b) in plus.eigenvalues().iter().zip(minus.eigenvalues()) {
        assert_eq!(a.to_bits(), b.to_bits());
    }
    // Spinning stiffens: every in-plane frequency rises with Ω (tip mass or not).
    for (a, b) in locked.eigenvalues().iter().zip(plus.eigenvalues()) {
        assert!(b > a);
    }
}
