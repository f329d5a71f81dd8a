//! The exact propagator of the `linear` model against DOP853 at tight tolerances: the
//! paper's experiment (friction, damping), every sample and every stick/slip switch.

use flexarm::dynamics::{Integrator, SimulationRun, simulate};
use flexarm::scenario::Scenario;

fn run(s: &Scenario, integrator: Integrator, rtol: f64) -> SimulationRun {
    let mut m = s.motion;
    m.settings.integrator = integrator;
    m.settings.rtol = rtol;
    m.settings.atol = rtol / 100.0;
    let r = simulate(&s.problem, s.elements, &m, &mut |_| {}).unwrap();
    assert!(r.summary.failure.is_none(), "{:?}", r.summary.failure);
    r
}

/// Largest sample differences (joint angle rad, tip deflection m).
fn max_diff(a: &SimulationRun, b: &SimulationRun) -> (f64, f64) {
    assert_eq!(a.samples.len(), b.samples.len());
    a.samples
        .iter()
        .zip(&b.samples)
        .fold((0.0f64, 0.0f64), |(q, w), (x, y)| {
            assert_eq!(x.t.to_bits(), y.t.to_bits());
            (
                q.max((x.joint_angle - y.joint_angle).abs()),
                w.max((x.tip_deflection - y.tip_deflection).abs()),
            )
        })
}

#[test]
fn paper_experiment_matches_dop853() {
    let s = Scenario::paper();
    let exact = run(&s, Integrator::Exact, 1e-12);
    let reference = run(&s, Integrator::Dop853, 1e-12);
    let (dq, dw) = max_diff(&exact, &reference);
    let (e, r) = (&exact.summary, &reference.summary);
    eprintln!(
        "exact: {} phases, {} switches, wall {:.3e} s; dop853 {} switches, wall {:.3e} s; max |Δq1| {dq:e}, |Δq6| {dw:e}; balance {:e} / {:e}, dop853 balance {:e} / {:e}",
        e.phases,
        e.stick_slip_switches,
        e.wall_time_s,
        r.stick_slip_switches,
        r.wall_time_s,
        e.energy_balance_error,
        e.momentum_balance_error,
        r.energy_balance_error,
        r.momentum_balance_error
    );
    assert_eq!(e.integrator, "exact");
    assert_eq!(e.stick_slip_switches, r.stick_slip_switches);
    assert!(dq < 1e-9, "{dq:e}");
    assert!(dw < 1e-10, "{dw:e}");
    // Observed 3.9e-12 (DOP853 at rtol 1e-12: 1.1e-13); momentum 3.7e-14.
    assert!(
        e.energy_balance_error < 1e-11,
        "{:e}",
        e.energy_balance_error
    );
    assert!(
        e.momentum_balance_error < 1e-12,
        "{:e}",
        e.momentum_balance_error
    );
}

/// A small deterministic generator (64-bit LCG), so the cases are reproducible.
struct Lcg(u64);

impl Lcg {
    fn uniform(&mut self, lo: f64, hi: f64) -> f64 {
        self.0 = self
            .0
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        lo + (hi - lo) * ((self.0 >> 11) as f64 / (1u64 << 53) as f64)
    }
}

/// Random piecewise linear time-invariant scenarios: arm and object, friction (or none),
/// Rayleigh damping (or none), a constant or PD motor torque, capture or collision. The
/// exact propagator must agree with DOP853 at rtol 1e-11 at every sample, with the same
/// stick/slip sequence (the joint stuck in the same samples).
#[test]
fn random_piecewise_linear_scenarios_match_dop853() {
    use flexarm::dynamics::{Control, Damping};
    use flexarm::friction::Friction;
    use flexarm::impulse::{Contact, Tangential};
    let mut rng = Lcg(0x5eed);
    for case in 0..8 {
        let mut s = Scenario::paper();
        s.elements = 4 + (case % 4);
        s.problem.arm.tip_mass = rng.uniform(0.1, 1.0);
        s.problem.arm.hub_inertia = rng.uniform(1e-4, 1e-2);
        s.problem.object.velocity = [0.0, -rng.uniform(0.2, 1.5)];
        if case % 3 == 2 {
            s.problem.event.contact = Contact::Collision {
                restitution: rng.uniform(0.0, 1.0),
                tangential: Tangential::Frictionless,
            };
        }
        s.motion.friction = (case % 4 != 3).then(|| {
            let coulomb = rng.uniform(0.01, 0.1);
            Friction {
                coulomb_torque: coulomb,
                static_torque: coulomb * rng.uniform(1.0, 1.5),
                viscous: rng.uniform(0.0, 0.01),
                stick_band: 1e-3,
            }
        });
        s.motion.damping = (case % 2 == 0).then(|| Damping {
            mass_coefficient: rng.uniform(0.0, 0.5),
            stiffness_coefficient: rng.uniform(0.0, 5e-5),
        });
        s.motion.control = match case % 3 {
            0 => None,
            1 => Some(Control {
                torque: rng.uniform(-0.05, 0.05),
                ..Control::default()
            }),
            _ => Some(Control {
                torque: 0.0,
                stiffness: rng.uniform(0.1, 2.0),
                damping: rng.uniform(0.0, 0.2),
                set_angle: rng.uniform(-0.5, 0.5),
            }),
        };
        s.motion.settings.duration = 2.0;
        s.motion.settings.sample_rate = 200.0;
        let exact = run(&s, Integrator::Exact, 1e-11);
        let reference = run(&s, Integrator::Dop853, 1e-11);
        let (dq, dw) = max_diff(&exact, &reference);
        let (e, r) = (&exact.summary, &reference.summary);
        eprintln!(
            "case {case}: {} switches (dop853 {}), |Δq1| {dq:.2e} rad, |Δq6| {dw:.2e} m, balances {:.1e} / {:.1e}",
            e.stick_slip_switches,
            r.stick_slip_switches,
            e.energy_balance_error,
            e.momentum_balance_error
        );
        assert_eq!(e.stick_slip_switches, r.stick_slip_switches, "case {case}");
        let stuck = |run: &SimulationRun| run.samples.iter().map(|x| x.stuck).collect::<Vec<_>>();
        assert_eq!(stuck(&exact), stuck(&reference), "case {case}");
        // Observed ≤ 4.2e-13 rad and 2.9e-13 m.
        assert!(
            dq < 1e-10 && dw < 1e-11,
            "case {case}: {dq:e} rad, {dw:e} m"
        );
        assert!(
            e.energy_balance_error < 1e-11 && e.momentum_balance_error < 1e-11,
            "case {case}"
        );
    }
}
