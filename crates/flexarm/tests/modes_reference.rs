//! Reference checks of the continuous modal analysis (`flexarm::modes`): published `βl` and
//! rotating-beam tables, the limits of the free joint, an independent Rayleigh–Ritz solution
//! written directly from the energy functional (so it checks the derived boundary conditions
//! and their signs, not just the root finder), and the orthogonality of the mode shapes.

use std::f64::consts::PI;

use flexarm::modes::{
    ModalBeam, ModesError, Root, beta_l_roots, characteristic, mode_shape, natural_frequencies,
    rotating_frequencies,
};

/// A beam with `l = ρA = EI = 1`, so that `μ = tip_mass`, `η = hub_inertia`, `βl` is the
/// dimensionless root and `2π f = ω̄ = (βl)²`.
fn unit_beam(tip_mass_ratio: f64, hub_inertia_ratio: f64) -> ModalBeam {
    ModalBeam {
        length: 1.0,
        linear_density: 1.0,
        flexural_rigidity: 1.0,
        hub_inertia: hub_inertia_ratio,
        tip_mass: tip_mass_ratio,
    }
}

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

fn rel(a: f64, b: f64) -> f64 {
    (a - b).abs() / b.abs()
}

// ---------------------------------------------------------------------------------------------
// Known βl values
// ---------------------------------------------------------------------------------------------

#[test]
fn cantilever_roots_match_tables_and_asymptote() {
    // Tabulated cantilever roots of 1 + cos b cosh b = 0 (e.g. Blevins, Formulas for Natural
    // Frequency and Mode Shape, Table 8-1), to the digits given.
    let table = [
        1.875104068711961,
        4.694091132974175,
        7.854757438237613,
        10.99554073487547,
        14.13716839104647,
    ];
    let roots = beta_l_roots(&unit_beam(0.0, 0.0), Root::Locked, 32).unwrap();
    for (got, want) in roots.iter().zip(table) {
        assert!(rel(*got, want) < 1e-14, "{got} vs {want}");
    }
    // For n ≥ 15, cos b = −sech b < 1e-20 puts the root at (n − ½)π to rounding; this probes
    // the scaled equation up to βl ≈ 99 (cosh βl ≈ 1e43).
    for (n, got) in roots.iter().enumerate().skip(14) {
        let asymptote = (n as f64 + 0.5) * PI;
        assert!(
            rel(*got, asymptote) < 4.0 * f64::EPSILON,
            "mode {}: {got}",
            n + 1
        );
    }
}

#[test]
fn pinned_free_roots_match_tables_and_asymptote() {
    // Free joint with no hub inertia and no tip mass: tan b = tanh b (Blevins Table 8-1,
    // pinned–free: 3.92660231, 7.06858275, 10.21017612; asymptotically (n + ¼)π).
    let roots = beta_l_roots(&unit_beam(0.0, 0.0), Root::Free, 32).unwrap();
    for (got, want) in roots.iter().zip([3.92660231, 7.06858275, 10.21017612]) {
        assert!((got - want).abs() < 5e-9, "{got} vs {want}");
    }
    for (n, got) in roots.iter().enumerate().skip(14) {
        let asymptote = (n as f64 + 1.25) * PI;
        assert!(
            rel(*got, asymptote) < 4.0 * f64::EPSILON,
            "mode {}: {got}",
            n + 1
        );
    }
}

#[test]
fn clamped_beam_with_tip_mass_equal_to_beam_mass() {
    // m_tip / (ρA l) = 1: first root 1.24792 (tip-mass tables, e.g. Blevins Table 8-8).
    let roots = beta_l_roots(&unit_beam(1.0, 0.0), Root::Locked, 3).unwrap();
    assert!((roots[0] - 1.24792).abs() < 5e-6, "{}", roots[0]);
    // All three against the independent Rayleigh–Ritz solution.
    let ritz = ritz::frequencies(1.0, None, 0.0, 40);
    for (b, w) in roots.iter().zip(&ritz) {
        assert!(rel(b * b, *w) < 1e-12, "{} vs {}", b * b, w);
    }
}

#[test]
fn free_joint_limits_reproduce_locked_and_pinned_beams() {
    for mu in [0.0, 0.5, 1.657] {
        let locked = beta_l_roots(&unit_beam(mu, 0.0), Root::Locked, 8).unwrap();
        let pinned = beta_l_roots(&unit_beam(mu, 0.0), Root::Free, 8).unwrap();
        // J_r → ∞: the hub no longer turns. The roots move by O(1/(η b³)).
        let heavy_hub = beta_l_roots(&unit_beam(mu, 1e14), Root::Free, 8).unwrap();
        // J_r → 0: the pinned beam (η = 0 exactly is the pinned root itself); the roots move
        // by O(η b³), so η = 1e-14 would still shift the 8th by 3e-12.
        let light_hub = beta_l_roots(&unit_beam(mu, 1e-20), Root::Free, 8).unwrap();
        for k in 0..8 {
            assert!(rel(heavy_hub[k], locked[k]) < 1e-12, "mu={mu} k={k}");
            assert!(rel(light_hub[k], pinned[k]) < 1e-12, "mu={mu} k={k}");
        }
    }
}

/// The sign of the hub condition: adding hub inertia adds kinetic energy, so it lowers every
/// frequency from the pinned beam's towards the locked beam's. With the sign flipped,
/// `EI W''(0) = +J_r ω² W'(0)`, the roots would rise above the pinned ones.
#[test]
fn free_joint_roots_lie_between_locked_and_pinned() {
    for mu in [0.0, 0.868, 1.657] {
        let locked = beta_l_roots(&unit_beam(mu, 0.0), Root::Locked, 6).unwrap();
        let pinned = beta_l_roots(&unit_beam(mu, 0.0), Root::Free, 6).unwrap();
        let mut previous = pinned.clone();
        for eta in [1e-4, 1e-3, 1e-2, 0.1, 1.0, 10.0] {
            let free = beta_l_roots(&unit_beam(mu, eta), Root::Free, 6).unwrap();
            for k in 0..6 {
                assert!(
                    free[k] < previous[k],
                    "not decreasing in J_r: mu={mu} eta={eta}"
                );
                assert!(
                    free[k] > locked[k],
                    "below the locked root: mu={mu} eta={eta}"
                );
            }
            previous = free;
        }
    }
}

#[test]
fn scaled_frequency_equation_is_bounded_up_to_large_beta_l() {
    for root in [Root::Locked, Root::Free] {
        for (mu, eta) in [(0.0, 0.0), (1.657, 4e-4), (10.0, 10.0)] {
            // F_F(0) = 2/3 + 2μ + 2η; elsewhere both forms are O(1).
            let bound = 2.0 * (1.0 + mu + eta);
            for k in 0..=20_000 {
                let b = 0.05 * k as f64;
                let f = characteristic(root, mu, eta, b);
                assert!(f.is_finite() && f.abs() <= bound, "{root:?} b={b}: {f}");
            }
        }
    }
}

// ---------------------------------------------------------------------------------------------
// The paper's arm against an independent Rayleigh–Ritz solution
// ---------------------------------------------------------------------------------------------

#[test]
fn paper_arm_frequencies_match_rayleigh_ritz() {
    println!("first five natural frequencies of the paper's arm, Hz:");
    for tip_mass in [0.55, 1.05] {
        let beam = paper_arm(tip_mass);
        let (mu, eta) = (beam.tip_mass_ratio(), beam.hub_inertia_ratio());
        for root in [Root::Locked, Root::Free] {
            let exact = natural_frequencies(&beam, root, 5).unwrap();
            let hub = match root {
                Root::Locked => None,
                Root::Free => Some(eta),
            };
            let ritz = ritz::frequencies(mu, hub, 0.0, 40);
            for (f, w) in exact.iter().zip(&ritz) {
                let f_ritz = w * beam.frequency_scale() / (2.0 * PI);
                assert!(
                    rel(*f, f_ritz) < 1e-10,
                    "{root:?} m={tip_mass}: {f} vs {f_ritz}"
                );
            }
            println!("  m_tip = {tip_mass} kg, {root:?}: {exact:.10?}");
        }
    }
}

/// The same roots from the closed-form equations of `continuous` solved in 40-digit arithmetic
/// (mpmath `findroot` on `Δ_L`, `Δ_F` bracketed on a grid of 0.02): checks the scaled forms,
/// the series and Brent's method to the last bits.
#[test]
fn paper_arm_frequencies_match_extended_precision_roots() {
    let reference = [
        (
            0.55,
            Root::Locked,
            [
                2.223039256713711,
                22.073138669197494,
                68.8478908624983,
                142.12543278583155,
                242.02227679001751,
            ],
        ),
        (
            0.55,
            Root::Free,
            [
                14.540795511200551,
                53.79063709929139,
                116.58481963578645,
                197.9484920152996,
                291.6909063833374,
            ],
        ),
        (
            1.05,
            Root::Locked,
            [
                1.698296329465327,
                21.514882959668945,
                68.19661086600956,
                141.44843332882553,
                241.33052853287296,
            ],
        ),
        (
            1.05,
            Root::Free,
            [
                13.993655821685245,
                53.16862918592649,
                115.95795465486825,
                197.35662483824106,
                291.129817540894,
            ],
        ),
    ];
    for (tip_mass, root, want) in reference {
        let got = natural_frequencies(&paper_arm(tip_mass), root, 5).unwrap();
        for (g, w) in got.iter().zip(want) {
            assert!(rel(*g, w) < 1e-14, "{root:?} m={tip_mass}: {g} vs {w}");
        }
    }
}

/// Rayleigh–Ritz gives upper bounds that decrease with the basis size towards the exact roots.
#[test]
fn rayleigh_ritz_bounds_converge_from_above() {
    let beam = paper_arm(1.05);
    let (mu, eta) = (beam.tip_mass_ratio(), beam.hub_inertia_ratio());
    for (root, hub) in [(Root::Locked, None), (Root::Free, Some(eta))] {
        let exact: Vec<f64> = beta_l_roots(&beam, root, 3)
            .unwrap()
            .iter()
            .map(|b| b * b)
            .collect();
        let mut previous = vec![f64::INFINITY; 3];
        for n in [6, 8, 10, 14, 20] {
            let bound = ritz::frequencies(mu, hub, 0.0, n);
            for k in 0..3 {
                assert!(bound[k] >= exact[k] * (1.0 - 1e-13), "{root:?} n={n} k={k}");
                assert!(
                    bound[k] <= previous[k] * (1.0 + 1e-13),
                    "{root:?} n={n} k={k}"
                );
            }
            previous = bound[..3].to_vec();
        }
        assert!(rel(previous[2], exact[2]) < 1e-8);
    }
}

// ---------------------------------------------------------------------------------------------
// Mode shapes
// ---------------------------------------------------------------------------------------------

#[test]
fn mode_shapes_are_orthogonal_in_the_mass_inner_product() {
    for tip_mass in [0.55, 1.05] {
        let beam = paper_arm(tip_mass);
        for root in [Root::Locked, Root::Free] {
            let mut frequencies = natural_frequencies(&beam, root, 8).unwrap();
            if root == Root::Free {
                frequencies.insert(0, 0.0); // the rigid mode
            }
            let modes: Vec<_> = frequencies
                .iter()
                .map(|&f| mode_shape(&beam, root, f).unwrap())
                .collect();
            for (i, a) in modes.iter().enumerate() {
                assert!((a.displacement(beam.length) - 1.0).abs() < 1e-13);
                let ma = a.modal_mass();
                // Rayleigh quotient: ∫EI W''² = ω² ⟨W, W⟩.
                let omega = 2.0 * PI * a.frequency_hz();
                let ka = a.stiffness_inner_product(a).unwrap();
                assert!(
                    (ka - omega * omega * ma).abs() <= 1e-11 * ka.max(ma),
                    "{root:?} mode {i}: {ka} vs {}",
                    omega * omega * ma
                );
                for (j, b) in modes.iter().enumerate().skip(i + 1) {
                    let mb = b.modal_mass();
                    let m = a.mass_inner_product(b).unwrap() / (ma * mb).sqrt();
                    let k = a.stiffness_inner_product(b).unwrap()
                        / (ka * b.stiffness_inner_product(b).unwrap())
                            .sqrt()
                            .max(1e-300);
                    assert!(
                        m.abs() < 1e-11,
                        "{root:?} m={tip_mass} ({i},{j}): mass {m:e}"
                    );
                    if i > 0 || root == Root::Locked {
                        assert!(k.abs() < 1e-11, "{root:?} ({i},{j}): stiffness {k:e}");
                    }
                }
            }
        }
    }
}

/// With the joint free, orthogonality needs the hub term `+J_r Wᵢ'(0) Wⱼ'(0)`: without it (or
/// with the opposite sign) the flexible modes carry angular momentum against the rigid mode.
#[test]
fn free_joint_orthogonality_needs_the_hub_term_with_its_sign() {
    let beam = ModalBeam {
        hub_inertia: 0.05,
        ..paper_arm(0.55)
    };
    let rigid = mode_shape(&beam, Root::Free, 0.0).unwrap();
    for f in natural_frequencies(&beam, Root::Free, 4).unwrap() {
        let mode = mode_shape(&beam, Root::Free, f).unwrap();
        let with_hub = mode.mass_inner_product(&rigid).unwrap();
        let hub_term = beam.hub_inertia * mode.slope(0.0) * rigid.slope(0.0);
        let norm = (mode.modal_mass() * rigid.modal_mass()).sqrt();
        assert!(with_hub.abs() < 1e-11 * norm);
        assert!((with_hub - 2.0 * hub_term).abs() > 1e-3 * norm);
    }
}

#[test]
fn mode_shape_rejects_mismatched_pairs_and_non_natural_frequencies() {
    let beam = paper_arm(0.55);
    let f = natural_frequencies(&beam, Root::Locked, 2).unwrap();
    let a = mode_shape(&beam, Root::Locked, f[0]).unwrap();
    let other = mode_shape(&paper_arm(1.05), Root::Free, 0.0).unwrap();
    assert!(matches!(
        a.mass_inner_product(&other),
        Err(ModesError::MismatchedModes)
    ));
    let between = 0.5 * (f[0] + f[1]);
    assert!(matches!(
        mode_shape(&beam, Root::Locked, between),
        Err(ModesError::NotANaturalFrequency { .. })
    ));
    let rigid = mode_shape(&beam, Root::Free, 0.0).unwrap();
    assert_eq!(rigid.slope(0.0).to_bits(), (1.0 / beam.length).to_bits());
}

// ---------------------------------------------------------------------------------------------
// Rotating beam
// ---------------------------------------------------------------------------------------------

#[test]
fn rotating_at_zero_spin_reproduces_the_locked_arm() {
    for beam in [paper_arm(0.55), paper_arm(1.05), unit_beam(0.0, 0.0)] {
        let locked = natural_frequencies(&beam, Root::Locked, 8).unwrap();
        let rotating = rotating_frequencies(&beam, 0.0, 8).unwrap();
        for (a, b) in rotating.iter().zip(&locked) {
            assert!(rel(*a, *b) < 1e-12, "{a} vs {b}");
        }
    }
}

/// Uniform cantilever, no tip mass: flapwise first frequencies `ω √(ρA l⁴/EI)` of Wright et al.
/// (1982, J. Appl. Mech. 49), and `ω_in-plane² = ω_flap² − Ω²`. The table has
/// four decimals; its λ = 1 entry, 3.6817, is 5.3e-5 above the value 3.68164681396 that both
/// methods here and a 50-digit power series (mpmath) give, hence the 6e-5 tolerance.
#[test]
fn rotating_cantilever_matches_wright_et_al_1982() {
    let flap = [
        3.5160, 3.6817, 4.1373, 4.7973, 5.5850, 6.4495, 7.3604, 8.2996, 9.2568, 10.2257, 11.2023,
    ];
    let beam = unit_beam(0.0, 0.0);
    for (lambda, want) in flap.iter().enumerate() {
        let lambda = lambda as f64;
        let in_plane = 2.0 * PI * rotating_frequencies(&beam, lambda, 1).unwrap()[0];
        let flapwise = (in_plane * in_plane + lambda * lambda).sqrt();
        assert!(
            (flapwise - want).abs() < 0.6e-4,
            "λ={lambda}: {flapwise} vs {want}"
        );
    }
}

/// In-plane `ω̄` from a global power series in 60-digit arithmetic (mpmath), an independent
/// implementation of the same equations (module docs of `rotating`):
///
/// ```text
/// from mpmath import mp, mpf, findroot
/// mp.dps = 60
/// def resid(om, lam, mu, N=260):
///     L2 = lam**2; c = L2 + om**2; out = []
///     for init in ([0, 0, 1, 0], [0, 0, 0, 1]):
///         a = [mpf(0)]*(N + 5); a[2] = mpf(init[2])/2; a[3] = mpf(init[3])/6
///         d2 = lambda m: (m+2)*(m+1)*a[m+2] if m >= 0 else 0
///         d1 = lambda m: (m+1)*a[m+1] if m >= 0 else 0
///         for n in range(N):
///             a[n+4] = (L2*(mpf(1)/2 + mu)*d2(n) - L2/2*d2(n-2) - L2*d1(n-1) + c*a[n]) \
///                      / ((n+1)*(n+2)*(n+3)*(n+4))
///         w = [sum(a), sum(n*a[n] for n in range(len(a))),
///              sum(n*(n-1)*a[n] for n in range(len(a))),
///              sum(n*(n-1)*(n-2)*a[n] for n in range(len(a)))]
///         out.append((w[2], w[3] - L2*mu*w[1] + mu*c*w[0]))
///     return out[0][0]*out[1][1] - out[0][1]*out[1][0]
/// # roots bracketed on a grid of 0.25 in ω̄ from 0.1, polished by findroot(solver='anderson')
/// ```
#[test]
fn rotating_frequencies_match_extended_precision_power_series() {
    let cases = [
        (1.0, 0.0, [3.543236269673075, 22.15845788096004]),
        (2.0, 0.0, [3.621796964124125, 22.52631117379783]),
        (10.0, 0.0, [5.048974875381618, 32.11968578310394]),
        (12.0, 0.0, [5.427049277789837, 35.63697597990371]),
        (6.0, 0.868, [2.608541039107276, 27.81332982517167]),
        (12.0, 1.657, [3.059896076846798, 58.50180074846709]),
    ];
    for (lambda, mu, reference) in cases {
        let f = rotating_frequencies(&unit_beam(mu, 0.0), lambda, 2).unwrap();
        for (f, want) in f.iter().zip(reference) {
            assert!(
                rel(2.0 * PI * f, want) < 1e-12,
                "λ={lambda} μ={mu}: {f} vs {want}"
            );
        }
    }
}

#[test]
fn rotating_frequencies_match_rayleigh_ritz() {
    for mu in [0.0, 0.868, 1.657] {
        let beam = unit_beam(mu, 0.0);
        for lambda in [0.5, 1.0, 3.0, 6.0, 9.0, 12.0, 15.0, 20.0] {
            let shooting = rotating_frequencies(&beam, lambda, 5).unwrap();
            let ritz = ritz::frequencies(mu, None, lambda, 40);
            for (k, (f, w)) in shooting.iter().zip(&ritz).enumerate() {
                let w_shoot = 2.0 * PI * f;
                assert!(
                    rel(w_shoot, *w) < 1e-9,
                    "mu={mu} λ={lambda} mode {k}: {w_shoot} vs {w}"
                );
            }
        }
    }
}

/// Spinning stiffens every mode (for this in-plane model too: ∫P̂w'² ≥ ∫ρA w² + m_tip w(l)²).
#[test]
fn spin_raises_in_plane_frequencies() {
    let beam = paper_arm(0.55);
    let scale = beam.frequency_scale();
    let mut previous = rotating_frequencies(&beam, 0.0, 4).unwrap();
    for lambda in [1.0, 2.0, 4.0, 8.0, 12.0] {
        let f = rotating_frequencies(&beam, lambda * scale, 4).unwrap();
        for k in 0..4 {
            assert!(f[k] > previous[k], "λ={lambda} mode {k}");
        }
        previous = f;
    }
}

// ---------------------------------------------------------------------------------------------
// Independent Rayleigh–Ritz solution
// ---------------------------------------------------------------------------------------------

/// Rayleigh–Ritz on the energy functional written out directly (no boundary conditions beyond
/// the essential ones), dimensionless (`l = ρA = EI = 1`):
///
/// ```text
/// ω̄² = [∫w''² + λ² ∫p w'² − λ² (∫w² + μ w(1)²)] / [∫w² + μ w(1)² + η w'(0)²]
/// p(ξ) = (1 − ξ²)/2 + μ
/// ```
///
/// Basis: `w_k'' = √(2k+1) P_k(2ξ − 1)`, `w_k(0) = w_k'(0) = 0` (so the stiffness matrix is the
/// identity), plus `w = ξ` when the hub is free (`η` given; then `λ` must be 0). Quadrature by
/// Golub–Welsch, eigenvalues by cyclic Jacobi, both written here independently of the library.
mod ritz {
    /// First dimensionless frequencies `ω̄`, ascending (rigid mode excluded).
    pub fn frequencies(mu: f64, hub: Option<f64>, lambda: f64, n: usize) -> Vec<f64> {
        assert!(hub.is_none() || lambda == 0.0);
        let (nodes, weights) = gauss(n + 12);
        let lambda2 = lambda * lambda;
        let size = n + usize::from(hub.is_some());
        // Values (w, w', w'') of each basis function at ξ.
        let basis = |xi: f64| -> Vec<[f64; 3]> {
            let t = 2.0 * xi - 1.0;
            let mut p = vec![1.0, t];
            for k in 1..=n {
                let kf = k as f64;
                let next = ((2.0 * kf + 1.0) * t * p[k] - kf * p[k - 1]) / (kf + 1.0);
                p.push(next);
            }
            // Q_k = ∫_{-1}^t P_k, R_k = ∫_{-1}^t Q_k
            let q: Vec<f64> = (0..=n)
                .map(|k| {
                    if k == 0 {
                        t + 1.0
                    } else {
                        (p[k + 1] - p[k - 1]) / (2 * k + 1) as f64
                    }
                })
                .collect();
            let r = |k: usize| {
                if k == 0 {
                    0.5 * (t + 1.0) * (t + 1.0)
                } else {
                    (q[k + 1] - q[k - 1]) / (2 * k + 1) as f64
                }
            };
            let mut out: Vec<[f64; 3]> = (0..n)
                .map(|k| {
                    let c = ((2 * k + 1) as f64).sqrt();
                    // dξ = dt/2: w'' = P, w' = Q/2, w = R/4
                    [c * 0.25 * r(k), c * 0.5 * q[k], c * p[k]]
                })
                .collect();
            if hub.is_some() {
                out.push([xi, 1.0, 0.0]);
            }
            out
        };
        let mut stiffness = vec![vec![0.0; size]; size];
        let mut mass = vec![vec![0.0; size]; size];
        for (xi, w) in nodes.iter().zip(&weights) {
            let phi = basis(*xi);
            let p = 0.5 * (1.0 - xi * xi) + mu;
            for i in 0..size {
                for j in 0..size {
                    mass[i][j] += w * phi[i][0] * phi[j][0];
                    stiffness[i][j] += w
                        * (phi[i][2] * phi[j][2]
                            + lambda2 * (p * phi[i][1] * phi[j][1] - phi[i][0] * phi[j][0]));
                }
            }
        }
        let (tip, root) = (basis(1.0), basis(0.0));
        let eta = hub.unwrap_or(0.0);
        for i in 0..size {
            for j in 0..size {
                let tip_mass = mu * tip[i][0] * tip[j][0];
                mass[i][j] += tip_mass + eta * root[i][1] * root[j][1];
                stiffness[i][j] -= lambda2 * tip_mass;
            }
        }
        // Shift by σ M so that the free hub's rigid mode does not make the matrix singular:
        // (K + σM) d = (ω̄² + σ) M d, and C = L⁻¹ M L⁻ᵀ has eigenvalues 1/(ω̄² + σ).
        let sigma = if hub.is_some() { 1.0 } else { 0.0 };
        for i in 0..size {
            for j in 0..size {
                stiffness[i][j] += sigma * mass[i][j];
            }
        }
        let l = cholesky(&stiffness);
        let x = forward_solve(&l, &mass); // L⁻¹ M
        let xt: Vec<Vec<f64>> = (0..size)
            .map(|i| (0..size).map(|j| x[j][i]).collect())
            .collect();
        let c = forward_solve(&l, &xt); // L⁻¹ (L⁻¹ M)ᵀ = L⁻¹ M L⁻ᵀ
        let sym: Vec<Vec<f64>> = (0..size)
            .map(|i| (0..size).map(|j| 0.5 * (c[i][j] + c[j][i])).collect())
            .collect();
        let (values, _) = jacobi(sym);
        let mut omega2: Vec<f64> = values.iter().map(|nu| 1.0 / nu - sigma).collect();
        omega2.sort_by(f64::total_cmp);
        if hub.is_some() {
            omega2.remove(0); // rigid mode, ω̄² ≈ 0
        }
        omega2.iter().map(|w2| w2.sqrt()).collect()
    }

    /// Gauss–Legendre nodes and weights on [0, 1] by Golub & Welsch (1969).
    fn gauss(n: usize) -> (Vec<f64>, Vec<f64>) {
        let mut jm = vec![vec![0.0; n]; n];
        for k in 1..n {
            let kf = k as f64;
            let beta = kf / (4.0 * kf * kf - 1.0).sqrt();
            jm[k][k - 1] = beta;
            jm[k - 1][k] = beta;
        }
        let (x, v) = jacobi(jm);
        let nodes = x.iter().map(|x| 0.5 * (x + 1.0)).collect();
        let weights = (0..n).map(|i| v[0][i] * v[0][i]).collect(); // 2 v₀ᵢ² / 2
        (nodes, weights)
    }

    /// Cyclic Jacobi eigenvalue method for a symmetric matrix: eigenvalues and the matrix whose
    /// columns are the eigenvectors.
    fn jacobi(mut a: Vec<Vec<f64>>) -> (Vec<f64>, Vec<Vec<f64>>) {
        let n = a.len();
        let mut v: Vec<Vec<f64>> = (0..n)
            .map(|i| (0..n).map(|j| if i == j { 1.0 } else { 0.0 }).collect())
            .collect();
        for _ in 0..100 {
            let off: f64 = (0..n)
                .flat_map(|p| (p + 1..n).map(move |q| (p, q)))
                .map(|(p, q)| a[p][q] * a[p][q])
                .sum();
            let diag: f64 = (0..n).map(|p| a[p][p] * a[p][p]).sum();
            if off <= 1e-36 * diag {
                break;
            }
            for p in 0..n {
                for q in p + 1..n {
                    let apq = a[p][q];
                    if apq.abs() <= 1e-300 {
                        continue;
                    }
                    let theta = (a[q][q] - a[p][p]) / (2.0 * apq);
                    let t = theta.signum() / (theta.abs() + (theta * theta + 1.0).sqrt());
                    let c = 1.0 / (t * t + 1.0).sqrt();
                    let s = t * c;
                    for row in a.iter_mut() {
                        let (akp, akq) = (row[p], row[q]);
                        row[p] = c * akp - s * akq;
                        row[q] = s * akp + c * akq;
                    }
                    let (upper, lower) = a.split_at_mut(q);
                    for (apk, aqk) in upper[p].iter_mut().zip(lower[0].iter_mut()) {
                        (*apk, *aqk) = (c * *apk - s * *aqk, s * *apk + c * *aqk);
                    }
                    for row in v.iter_mut() {
                        let (vkp, vkq) = (row[p], row[q]);
                        row[p] = c * vkp - s * vkq;
                        row[q] = s * vkp + c * vkq;
                    }
                }
            }
        }
        ((0..n).map(|i| a[i][i]).collect(), v)
    }

    fn cholesky(a: &[Vec<f64>]) -> Vec<Vec<f64>> {
        let n = a.len();
        let mut l = vec![vec![0.0; n]; n];
        for j in 0..n {
            let d = a[j][j] - (0..j).map(|k| l[j][k] * l[j][k]).sum::<f64>();
            assert!(d > 0.0, "not positive definite");
            l[j][j] = d.sqrt();
            for i in j + 1..n {
                let s = a[i][j] - (0..j).map(|k| l[i][k] * l[j][k]).sum::<f64>();
                l[i][j] = s / l[j][j];
            }
        }
        l
    }

    /// `L⁻¹ B` for lower-triangular `L`.
    fn forward_solve(l: &[Vec<f64>], b: &[Vec<f64>]) -> Vec<Vec<f64>> {
        let n = l.len();
        let m = b[0].len();
        let mut x = vec![vec![0.0; m]; n];
        for c in 0..m {
            for i in 0..n {
                let s = b[i][c] - (0..i).map(|k| l[i][k] * x[k][c]).sum::<f64>();
                x[i][c] = s / l[i][i];
            }
        }
        x
    }
}
