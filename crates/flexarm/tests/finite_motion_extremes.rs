//! The reported extremes are the continuous-time ones (issue 11, class 5): located between
//! the samples on the dense output or the closed form, checked against a sampling so dense
//! that its maximum is the true one to 1e-9, and the same from every propagator. And the
//! validity warnings of a run that leaves the model's range.

use flexarm::dynamics::simulate::{DEFLECTION_WARNING_FRACTION, HUB_INERTIA_WARNING_RATIO};
use flexarm::dynamics::{SimulationRun, simulate};
use flexarm::scenario::{PAPER_SCENARIO, Scenario};

/// The paper's scenario with its [simulation] section replaced by `simulation`.
fn paper_with(simulation: &str) -> Scenario {
    let (head, tail) = PAPER_SCENARIO
        .split_once("[simulation]")
        .expect("a [simulation] section");
    // Keep the sections after [simulation] (friction, damping).
    let rest = tail.find("\n[").map_or("", |i| &tail[i..]);
    let text = format!("{head}[simulation]\n{simulation}\n{rest}");
    Scenario::from_toml_str(&text, "test").unwrap()
}

fn run(s: &Scenario) -> SimulationRun {
    let r = simulate(&s.problem, s.elements, &s.motion, &mut |_| {}).unwrap();
    assert!(r.summary.failure.is_none(), "{:?}", r.summary.failure);
    r
}

fn peaks(r: &SimulationRun) -> [f64; 3] {
    let s = &r.summary;
    [s.peak_tip_deflection, s.peak_root_moment, s.peak_tip_shear]
}

fn sampled(r: &SimulationRun) -> [f64; 3] {
    let s = &r.summary;
    [
        s.peak_tip_deflection_sampled,
        s.peak_root_moment_sampled,
        s.peak_tip_shear_sampled,
    ]
}

#[test]
fn the_true_peak_is_the_limit_of_ever_denser_sampling() {
    // The paper's experiment (projected initial state) over its first 0.3 s, which hold
    // the tip-deflection peak, exact propagation: at 500 samples/s and at 2·10⁶
    // samples/s. A sampled maximum misses the continuous one by at most
    // max|ẅ| Δt²/8: with the tip's acceleration ≤ 51 m/s² (tip shear 53.5 N on 1.05 kg)
    // that is 1.6e-12 m, 2e-10 of the 8.18 mm peak, at 2·10⁶/s (measured: 7.6e-10 at
    // 10⁶/s). The 500/s refined peak must agree with it, the 500/s sampled one must not
    // (it is 0.4 % low).
    let coarse = run(&paper_with("duration = 0.3\nsample_rate = 500.0"));
    let peak_at = coarse
        .samples
        .iter()
        .max_by(|a, b| a.tip_deflection.abs().total_cmp(&b.tip_deflection.abs()))
        .unwrap()
        .t;
    assert!(peak_at < 0.29, "the window holds the peak: {peak_at}");
    let dense = run(&paper_with("duration = 0.3\nsample_rate = 2e6"));
    let (p, s) = (peaks(&coarse), sampled(&coarse));
    let reference = sampled(&dense)[0];
    assert!(
        (p[0] - reference).abs() <= 1e-9 * reference,
        "tip deflection: refined {} m at 500/s, sampled {} m at 1e6/s",
        p[0],
        reference
    );
    assert!(
        (reference - s[0]) > 1e-4 * reference,
        "500/s sampling must miss the peak: {} vs {}",
        s[0],
        reference
    );
    // The refinement never reports less than a sample shows, and does not depend on the
    // sampling.
    for k in 0..3 {
        assert!(p[k] >= s[k], "{k}: {} < {}", p[k], s[k]);
        let q = peaks(&dense)[k];
        assert!((p[k] - q).abs() <= 1e-12 * q, "{k}: {} vs {q}", p[k]);
        assert!(sampled(&dense)[k] <= q * (1.0 + 1e-12), "{k}");
    }
}

#[test]
fn every_propagator_finds_the_same_true_peak() {
    // The first 1.2 s of the paper's experiment (friction, damping, stick/slip switches)
    // by the exact propagator, DOP853, DOPRI5 and RADAU5. Measured: the tip deflection
    // 8.1766977154 mm and the tip shear 53.519528091 N from all four to 1e-11; the root
    // moment 0.446165284 N m to 1e-10 (DOP853, DOPRI5) and 6e-10 (RADAU5).
    let exact = run(&paper_with("duration = 1.2\nintegrator = \"exact\""));
    let p0 = peaks(&exact);
    for (integrator, rtol, tol) in [
        ("dop853", 1e-11, [1e-8, 1e-6, 1e-6]),
        ("dopri5", 1e-10, [1e-7, 1e-5, 1e-5]),
        ("radau5", 1e-10, [1e-7, 1e-5, 1e-5]),
    ] {
        let r = run(&paper_with(&format!(
            "duration = 1.2\nintegrator = \"{integrator}\"\nrtol = {rtol:e}\natol = {:e}",
            rtol * 1e-2
        )));
        let p = peaks(&r);
        for k in 0..3 {
            let rel = (p[k] - p0[k]).abs() / p0[k];
            assert!(
                rel <= tol[k],
                "{integrator}, quantity {k}: {} vs exact {} ({rel:.2e})",
                p[k],
                p0[k]
            );
        }
    }
}

/// The summary's maxima over the samples, recomputed from the returned samples.
fn maxima_of(r: &SimulationRun) -> [f64; 7] {
    let s = &r.summary;
    let max_abs = |f: &dyn Fn(&flexarm::dynamics::Sample) -> f64| {
        r.samples.iter().map(f).fold(0.0f64, |m, v| m.max(v.abs()))
    };
    let e_scale = s
        .initial_energy
        .abs()
        .max(max_abs(&|x| x.kinetic_energy + x.strain_energy))
        .max(f64::MIN_POSITIVE);
    let h_scale = max_abs(&|x| x.angular_momentum).max(f64::MIN_POSITIVE);
    [
        max_abs(&|x| x.kinetic_energy + x.strain_energy - s.initial_energy) / e_scale,
        max_abs(&|x| x.energy_balance) / e_scale,
        max_abs(&|x| x.angular_momentum - s.initial_angular_momentum) / h_scale,
        max_abs(&|x| x.momentum_balance) / h_scale,
        max_abs(&|x| x.tip_deflection),
        max_abs(&|x| x.root_moment),
        max_abs(&|x| x.tip_shear),
    ]
}

#[test]
fn the_summary_maxima_are_those_of_the_samples() {
    // The driver takes the drifts, balance errors and sampled extremes as the samples come
    // (one pass); they must be the maxima over the returned samples, to the bit, for the
    // exact propagator (samples assembled as outputs) and an integrator (from states),
    // over stick/slip switches and with a truncated basis (its booked losses).
    let mut runs = vec![
        run(&paper_with(
            "duration = 2.0
integrator = \"exact\"",
        )),
        run(&paper_with(
            "duration = 0.5
integrator = \"dop853\"",
        )),
    ];
    let mut fine = paper_with(
        "duration = 0.5
integrator = \"exact\"",
    );
    fine.elements = 30;
    runs.push(run(&fine));
    for r in &runs {
        let s = &r.summary;
        let reported = [
            s.energy_drift,
            s.energy_balance_error,
            s.momentum_drift,
            s.momentum_balance_error,
            s.peak_tip_deflection_sampled,
            s.peak_root_moment_sampled,
            s.peak_tip_shear_sampled,
        ];
        assert_eq!(
            reported.map(f64::to_bits),
            maxima_of(r).map(f64::to_bits),
            "{}: {reported:?} against {:?}",
            s.integrator,
            maxima_of(r)
        );
        assert!(s.samples == r.samples.len() && s.samples > 200);
    }
}

/// The Kane–Ryan–Banerjee spin-up with `model` and `duration`.
fn kane(model: &str, duration: f64) -> SimulationRun {
    let text = std::fs::read_to_string(
        std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../../scenarios/kane-spin-up.toml"),
    )
    .unwrap()
    .replace("model = \"stiffened\"", &format!("model = \"{model}\""))
    .replace("duration = 20.0", &format!("duration = {duration}"));
    let s = Scenario::from_toml_str(&text, "kane").unwrap();
    simulate(&s.problem, s.elements, &s.motion, &mut |_| {}).unwrap()
}

#[test]
fn a_diverging_paper_model_is_warned_about() {
    // The `paper` model diverges on the spin-up (the README: 10²¹ m at 20 s); the
    // stiffened one stays at 0.57 m of a 10 m beam, inside the range.
    // It passes 1 m (10 % of the 10 m beam) at 6.8 s: 8 s of the 20 s run suffice.
    let paper = kane("paper", 8.0);
    let w = &paper.summary.warnings;
    assert!(
        paper.summary.peak_tip_deflection > DEFLECTION_WARNING_FRACTION * 10.0,
        "{}",
        paper.summary.peak_tip_deflection
    );
    assert!(
        w.iter()
            .any(|w| w.contains("tip deflection") && w.contains("10 % of the length")),
        "{w:?}"
    );
    let stiffened = kane("stiffened", 8.0);
    assert!(
        stiffened.summary.warnings.is_empty(),
        "{:?}",
        stiffened.summary.warnings
    );
}

#[test]
fn a_stiffened_hub_inertia_that_loses_definiteness_is_warned_about() {
    // The paper's arm (hub inertia J_r = 1.3e-4 kg m², a tenth of the tip's m_e l²) with
    // the stiffened model and a pre-impact deflection w = c x⁴ whose slopes near the tip
    // make dᵀK_G d exceed J_r + dᵀM_w d: the hub's effective inertia changes sign.
    let base = PAPER_SCENARIO.split("# ---- Finite motion").next().unwrap();
    let with = |c: f64| {
        let text = base.replace(
            "deflection = []",
            &format!("deflection = [0.0, 0.0, 0.0, 0.0, {c:e}]"),
        );
        assert_ne!(text, base, "the scenario has a pre-impact deflection key");
        let text = format!(
            "{text}\n[simulation]\nduration = 1e-3\nsample_rate = 1e4\nmodel = \"stiffened\"\nintegrator = \"radau5\"\n"
        );
        let s = Scenario::from_toml_str(&text, "test").unwrap();
        simulate(&s.problem, s.elements, &s.motion, &mut |_| {}).unwrap()
    };
    // c = 0.05: the ratio 1 + δ(M₀⁻¹)₀₀ is ≈ −1 at t = 0 (δ ∝ c², −31.8 at c = 0.2) while
    // the tip deflection c l⁴ = 14 mm is far inside the 10 % bound: over the first
    // millisecond (the indefinite model then blows up: 0.88 m at 10 ms), one warning.
    let large = with(0.05);
    assert_eq!(
        large.summary.warnings.len(),
        1,
        "{:?}",
        large.summary.warnings
    );
    assert!(
        large
            .summary
            .warnings
            .iter()
            .any(|w| w.contains("hub inertia term")
                && w.contains(&format!("{HUB_INERTIA_WARNING_RATIO}"))),
        "{:?}",
        large.summary.warnings
    );
    let small = with(1e-2);
    assert!(
        small.summary.warnings.is_empty(),
        "{:?}",
        small.summary.warnings
    );
}
