//! Invariants of every impulsive event, as property tests over random valid
//! scenarios (both the continuous and the FE solution):
//! * angular momentum about the joint is conserved when no joint or external
//!   impulse acts (the contact impulse is internal and acts at the tip);
//! * kinetic energy does not increase for e ≤ 1 without impressed impulses;
//! * e = 1 frictionless conserves energy.
//!
//! One exception is established separately: Newton's restitution with a *sticking*
//! tangential constraint can create energy when the tip's tangential and normal
//! mobilities are coupled (the Kane–Levinson paradox of rigid-body impact). The
//! continuous arm's tip mobility is diagonal, so it never happens there; in the FE
//! model the coupling (through q6 and the hub) decays exponentially with N and a gain
//! appears only for N ≤ 2 (measured over 3000 random states: 2e-3 relative at N = 1,
//! 2e-6 at N = 2, none from N = 3). The property below therefore uses N ≥ 3 for `stick`.

use flexarm::impulse::{
    Contact, Event, ImpressedImpulses, ImpulseProblem, Outcome, Tangential, solve_continuous,
    solve_fe,
};
use flexarm::model::{Arm, ArmState, Object, ObjectInertia, Polynomial, to_inertial};
use proptest::prelude::*;

mod common;

fn arm() -> impl Strategy<Value = Arm> {
    (0.2..2.0f64, 0.2..3.0f64, 1e-5..0.1f64, 0.0..2.0f64).prop_map(|(l, rho, jr, me)| Arm {
        length: l,
        linear_density: rho,
        youngs_modulus: 7e10,
        area_moment: 3e-10,
        area: None,
        hub_inertia: jr,
        tip_mass: me,
    })
}

fn field(scale: f64) -> impl Strategy<Value = [f64; 3]> {
    [-scale..scale, -scale..scale, -scale..scale]
}

fn contact() -> impl Strategy<Value = Contact> {
    prop_oneof![
        Just(Contact::Capture),
        (0.0..=1.0f64).prop_map(|e| Contact::Collision {
            restitution: e,
            tangential: Tangential::Frictionless
        }),
        (0.0..=1.0f64).prop_map(|e| Contact::Collision {
            restitution: e,
            tangential: Tangential::Stick
        }),
    ]
}

prop_compose! {
    fn problem()(arm in arm(), q1 in -3.2..3.2f64, q1dot in -3.0..3.0f64,
                 w in field(0.08), wdot in field(1.0),
                 mob in 0.0..3.0f64, v in [-2.0..2.0f64, -2.0..2.0f64],
                 contact in contact()) -> ImpulseProblem {
        let l = arm.length;
        let poly = |c: [f64; 3]| Polynomial::new(vec![0.0, 0.0, c[0] / (l * l), c[1] / (l * l * l), c[2] / l.powi(4)]);
        ImpulseProblem {
            state: ArmState { joint_angle: q1, joint_rate: q1dot, deflection: poly(w).scale(l), deflection_rate: poly(wdot) },
            object: Object { inertia: ObjectInertia::Mass(mob), velocity: v },
            event: Event { contact, impulses: ImpressedImpulses::default(), detachment: None },
            arm,
        }
    }
}

fn valid(p: &ImpulseProblem) -> bool {
    // zero tip and zero object mass together leave a contact indeterminate
    p.arm.tip_mass + p.object.mass().unwrap_or(1.0) > 1e-3
}

fn momentum_conserved(o: &Outcome) -> bool {
    let scale = 1e-10 * (1.0 + o.angular_momentum_before.abs());
    (o.angular_momentum_after - o.angular_momentum_before).abs() <= scale
}

fn energy_not_increased(o: &Outcome) -> bool {
    o.energy_after <= o.energy_before * (1.0 + 1e-12) + 1e-15
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(256))]

    #[test]
    fn angular_momentum_about_the_joint_is_conserved(p in problem(), n in 1usize..40) {
        prop_assume!(valid(&p));
        let c = solve_continuous(&p).unwrap().outcome;
        prop_assert!(momentum_conserved(&c), "continuous {:?}", c);
        let f = solve_fe(&p, n).unwrap().outcome;
        prop_assert!(momentum_conserved(&f), "FE {:?}", f);
    }

    #[test]
    fn kinetic_energy_does_not_increase(p in problem(), n in 1usize..40) {
        prop_assume!(valid(&p));
        let c = solve_continuous(&p).unwrap().outcome;
        prop_assert!(energy_not_increased(&c), "continuous {:?} {:?}", p.event.contact, c);
        let stick = matches!(p.event.contact, Contact::Collision { tangential: Tangential::Stick, .. });
        let n = if stick { n.max(3) } else { n };
        let f = solve_fe(&p, n).unwrap().outcome;
        prop_assert!(energy_not_increased(&f), "FE {:?} {:?}", p.event.contact, f);
    }

    #[test]
    fn elastic_frictionless_collision_conserves_energy(mut p in problem(), n in 1usize..40) {
        prop_assume!(valid(&p));
        p.event.contact = Contact::Collision { restitution: 1.0, tangential: Tangential::Frictionless };
        for o in [solve_continuous(&p).unwrap().outcome, solve_fe(&p, n).unwrap().outcome] {
            let tol = 1e-11 * (1.0 + o.energy_before);
            prop_assert!((o.energy_after - o.energy_before).abs() <= tol, "{:?}", o);
        }
    }

    #[test]
    fn capture_leaves_object_and_tip_with_one_velocity(p in problem(), n in 1usize..40) {
        prop_assume!(valid(&p));
        let mut p = p;
        p.event.contact = Contact::Capture;
        let l = p.arm.length;
        for (o, q6) in [
            (solve_continuous(&p).unwrap().outcome, p.state.deflection.eval(l)),
            (solve_fe(&p, n).unwrap().outcome, p.state.deflection.eval(l)),
        ] {
            // Tip velocity from Eq. (4): (−q̇1 q6, l q̇1 + q̇6) in the rotating frame.
            let tip = to_inertial(p.state.joint_angle, [-o.joint_rate * q6, l * o.joint_rate + o.tip_rate]);
            for k in 0..2 {
                prop_assert!((o.object_velocity[k] - tip[k]).abs() <= 1e-10 * (1.0 + tip[k].abs()));
            }
        }
    }
}

/// Newton restitution + sticking with coupled tip mobilities can gain energy (see the
/// module docs). A regression guard that the documented exception is real and stays
/// confined to N ≤ 2, over the same deterministic random states as the other
/// reference tests.
#[test]
fn newton_stick_gains_energy_only_in_the_coarsest_fe_models() {
    let mut rng = common::Rng::new(5);
    let mut worst = [f64::NEG_INFINITY; 11];
    for _ in 0..3000 {
        let mut p = common::random_problem(&mut rng, common::Impulses::None);
        p.event.contact = Contact::Collision {
            restitution: 1.0,
            tangential: Tangential::Stick,
        };
        for n in [1, 3, 5, 10] {
            let o = solve_fe(&p, n).unwrap().outcome;
            worst[n] = worst[n].max((o.energy_after - o.energy_before) / o.energy_before);
        }
        let c = solve_continuous(&p).unwrap().outcome;
        assert!(energy_not_increased(&c));
    }
    assert!(worst[1] > 1e-4, "one element: {}", worst[1]);
    for n in [3, 5, 10] {
        assert!(worst[n] <= 1e-12, "{n} elements: {}", worst[n]);
    }
}
