//! Coulomb friction in the collision (issue 10, part 1): the impact process in the
//! normal impulse ([`flexarm::impulse::process`]) checked against
//! * Stronge's rigid rod striking a rough half-space at an angle (slip, stick and
//!   reversal), with the rod's mobility derived here from rigid-body kinematics and
//!   the regimes' closed forms written out per case;
//! * its limits: μ = 0 is `frictionless` and μ above the sticking threshold is `stick`
//!   (Newton's law for both arm models, every law for the continuous arm);
//! * invariants over random states: energy never increases under the energetic law,
//!   e = 1 with μ = 0 conserves it, angular momentum about the joint is conserved,
//!   and the reported energy loss (P4) equals the outcome's energy balance;
//! * the scenario keys, and the finite motion after such a collision.

use flexarm::dynamics::simulate;
use flexarm::impulse::{
    Contact, Event, ImpressedImpulses, ImpulseError, ImpulseProblem, Outcome, Regime,
    RestitutionLaw, Tangential, impact_process, solve_continuous, solve_fe,
};
use flexarm::model::{Arm, ArmState, Object, ObjectInertia, Polynomial, to_rotating};
use flexarm::scenario::Scenario;
use proptest::prelude::*;

const LAWS: [RestitutionLaw; 3] = [
    RestitutionLaw::Newton,
    RestitutionLaw::Poisson,
    RestitutionLaw::Energetic,
];

fn coulomb(mu: f64, e: f64, law: RestitutionLaw) -> Contact {
    Contact::Collision {
        restitution: e,
        tangential: Tangential::Coulomb {
            friction_coefficient: mu,
            law,
        },
    }
}

// ---------------------------------------------------------------------------------
// Stronge's rigid rod
// ---------------------------------------------------------------------------------

/// A uniform rod (mass M, length L) inclined at θ to a fixed rough half-space, its
/// lower end in contact; contact frame t along the surface, n its outward normal.
struct Rod {
    mass: f64,
    length: f64,
    angle: f64,
}

impl Rod {
    /// Offset of the contact point from the centre of mass.
    fn offset(&self) -> [f64; 2] {
        let h = 0.5 * self.length;
        [-h * self.angle.cos(), -h * self.angle.sin()]
    }
    fn inertia(&self) -> f64 {
        self.mass * self.length * self.length / 12.0
    }
    /// Velocity of the contact point for centre velocity v and rate ω: v + ω ẑ × r.
    fn contact_velocity(&self, v: [f64; 2], omega: f64) -> [f64; 2] {
        let r = self.offset();
        [v[0] - omega * r[1], v[1] + omega * r[0]]
    }
    /// The rod's state after the contact impulse P: M Δv = P, I Δω = r × P.
    fn after(&self, v: [f64; 2], omega: f64, p: [f64; 2]) -> ([f64; 2], f64) {
        let r = self.offset();
        (
            [v[0] + p[0] / self.mass, v[1] + p[1] / self.mass],
            omega + (r[0] * p[1] - r[1] * p[0]) / self.inertia(),
        )
    }
    /// Contact mobility from the two unit impulses (columns of W).
    fn mobility(&self) -> [[f64; 2]; 2] {
        let col = |p: [f64; 2]| {
            let (v, w) = self.after([0.0, 0.0], 0.0, p);
            self.contact_velocity(v, w)
        };
        let (a, b) = (col([1.0, 0.0]), col([0.0, 1.0]));
        [[a[0], b[0]], [a[1], b[1]]]
    }
    /// Stronge's normalized mobility M W = [[β1, −β3], [−β3, β2]] of the uniform rod:
    /// β1 = 1 + 3 sin²θ, β2 = 1 + 3 cos²θ, β3 = 3 sin θ cos θ.
    fn betas(&self) -> (f64, f64, f64) {
        let (s, c) = self.angle.sin_cos();
        (1.0 + 3.0 * s * s, 1.0 + 3.0 * c * c, 3.0 * s * c)
    }
}

fn rel(a: f64, b: f64) -> f64 {
    (a - b).abs() / b.abs().max(1e-300)
}

#[test]
fn rod_mobility_is_strong_es() {
    let rod = Rod {
        mass: 2.0,
        length: 0.8,
        angle: 0.5,
    };
    let w = rod.mobility();
    let (b1, b2, b3) = rod.betas();
    let m = rod.mass;
    for (got, want) in [
        (w[0][0], b1 / m),
        (w[1][1], b2 / m),
        (w[0][1], -b3 / m),
        (w[1][0], -b3 / m),
    ] {
        assert!(rel(got, want) < 1e-15, "{got} {want}");
    }
}

/// Runs the library's process on the rod and checks its end velocity against the
/// rod's kinematics after the impulse; returns (Λ, regime, process).
fn rod_impact(
    rod: &Rod,
    v: [f64; 2],
    omega: f64,
    mu: f64,
    e: f64,
    law: RestitutionLaw,
) -> flexarm::impulse::Process {
    let g0 = rod.contact_velocity(v, omega);
    let p = impact_process(rod.mobility(), g0, mu, e, law).unwrap();
    let (v1, w1) = rod.after(v, omega, p.impulse);
    let g1 = rod.contact_velocity(v1, w1);
    for c in 0..2 {
        assert!((g1[c] - p.velocity[c]).abs() < 1e-13, "{g1:?} {p:?}");
    }
    // Coulomb's cone and a normal impulse pushing the rod out of the surface.
    assert!(p.impulse[1] > 0.0 && p.impulse[0].abs() <= mu * p.impulse[1] * (1.0 + 1e-14));
    // (P4) against the rod's kinetic energy.
    let energy = |v: [f64; 2], w: f64| {
        0.5 * rod.mass * (v[0] * v[0] + v[1] * v[1]) + 0.5 * rod.inertia() * w * w
    };
    let de = energy(v1, w1) - energy(v, omega);
    assert!((de - p.energy_change).abs() < 1e-13 * energy(v, omega));
    p
}

#[test]
fn rigid_rod_regimes_match_stronge_closed_forms() {
    // θ = 30°: β1 = 1.75, β2 = 3.25, β3 = 1.299…; sticking threshold μ̄ = β3/β1 = 0.742.
    let rod = Rod {
        mass: 1.3,
        length: 0.9,
        angle: std::f64::consts::FRAC_PI_6,
    };
    let m = rod.mass;
    let (b1, b2, b3) = rod.betas();
    let mu_bar = b3 / b1;
    let det = b1 * b2 - b3 * b3;
    // Centre velocity and rate chosen for a given contact velocity (v_t0, v_n0).
    let start = |vt: f64, vn: f64| -> ([f64; 2], f64) {
        let omega = 0.7;
        let c = rod.contact_velocity([0.0, 0.0], omega);
        ([vt - c[0], vn - c[1]], omega)
    };
    let mut worst: f64 = 0.0;
    let e = 0.6;
    let vn0 = -1.0;

    // Slip throughout, s = −1 (g_t0 < 0), μ < μ̄: s W_tn = β3/M ≥ μ β1/M, slip grows.
    // dg_n/dp = (β2 − μβ3)/M, so p_c = −M v_n0/(β2 − μβ3), Λ_t = +μ Λ_n.
    let mu = 0.3;
    let (v, w) = start(-0.5, vn0);
    let a_n = (b2 - mu * b3) / m;
    let p_c = -vn0 / a_n;
    for law in LAWS {
        let p = rod_impact(&rod, v, w, mu, e, law);
        assert_eq!(p.regime, Regime::Slip, "{law:?}");
        // On one linear segment all three laws give p_f = (1 + e) p_c.
        let p_f = (1.0 + e) * p_c;
        worst = worst
            .max(rel(p.impulse[1], p_f))
            .max(rel(p.impulse[0], mu * p_f));
        worst = worst.max(rel(p.compression_impulse, p_c));
    }

    // Slip then stick during compression: s = +1, μ = 0.9 > μ̄, small v_t0.
    let mu = 0.9;
    assert!(mu > mu_bar);
    let vt0 = 0.1;
    let (v, w) = start(vt0, vn0);
    let p_s = m * vt0 / (b3 + mu * b1);
    let a1 = (b2 + mu * b3) / m; // dg_n/dp in slip (s = +1)
    let a2 = det / (b1 * m); // in stick
    let vn_s = vn0 + a1 * p_s;
    assert!(vn_s < 0.0, "stick must start during compression");
    let p_c = p_s - vn_s / a2;
    let work_c = vn0 * p_s + 0.5 * a1 * p_s * p_s - 0.5 * vn_s * vn_s / a2;
    let expect = |law: RestitutionLaw| match law {
        RestitutionLaw::Poisson => (1.0 + e) * p_c,
        RestitutionLaw::Newton => p_c + (-e * vn0) / a2,
        RestitutionLaw::Energetic => p_c + (2.0 * e * e * -work_c / a2).sqrt(),
    };
    for law in LAWS {
        let p = rod_impact(&rod, v, w, mu, e, law);
        assert_eq!(p.regime, Regime::Stick, "{law:?}");
        let p_f = expect(law);
        let lt = -mu * p_s + b3 / b1 * (p_f - p_s);
        worst = worst.max(rel(p.slip_stop_impulse.unwrap(), p_s));
        worst = worst.max(rel(p.impulse[1], p_f)).max(rel(p.impulse[0], lt));
        assert!(
            p.velocity[0].abs() < f64::MIN_POSITIVE,
            "stick leaves g_t = 0 exactly"
        );
    }

    // Slip then reversal during compression: μ = 0.3 < μ̄, small v_t0 > 0.
    let mu = 0.3;
    let (v, w) = start(vt0, vn0);
    let p_s = m * vt0 / (b3 + mu * b1);
    let a1 = (b2 + mu * b3) / m;
    let a2 = (b2 - mu * b3) / m; // reversed slip, s′ = −1
    let vn_s = vn0 + a1 * p_s;
    assert!(vn_s < 0.0);
    let p_c = p_s - vn_s / a2;
    let work_c = vn0 * p_s + 0.5 * a1 * p_s * p_s - 0.5 * vn_s * vn_s / a2;
    let expect = |law: RestitutionLaw| match law {
        RestitutionLaw::Poisson => (1.0 + e) * p_c,
        RestitutionLaw::Newton => p_c + (-e * vn0) / a2,
        RestitutionLaw::Energetic => p_c + (2.0 * e * e * -work_c / a2).sqrt(),
    };
    for law in LAWS {
        let p = rod_impact(&rod, v, w, mu, e, law);
        assert_eq!(p.regime, Regime::Reversal, "{law:?}");
        let p_f = expect(law);
        let lt = -mu * p_s + mu * (p_f - p_s);
        worst = worst.max(rel(p.impulse[1], p_f)).max(rel(p.impulse[0], lt));
        // The reversed slip grows: g_t⁺ = −(β3 − μβ1)(p_f − p_s)/M < 0.
        worst = worst.max(rel(p.velocity[0], -(b3 - mu * b1) * (p_f - p_s) / m));
    }

    // Slip with s = +1 so fast that it never stops (p_s > p_f): one segment.
    let (v, w) = start(3.0, vn0);
    let a_n = (b2 + mu * b3) / m;
    let p = rod_impact(&rod, v, w, mu, e, RestitutionLaw::Energetic);
    assert_eq!(p.regime, Regime::Slip);
    worst = worst.max(rel(p.impulse[1], (1.0 + e) * -vn0 / a_n));
    assert!(worst < 1e-12, "worst relative error {worst:e}");
    eprintln!("rigid rod vs Stronge closed forms: worst relative error {worst:e}");
}

#[test]
fn newton_with_friction_can_create_energy_the_energetic_law_cannot() {
    // The Kane–Levinson paradox on the rod: Newton's law after slip reversal in
    // restitution gains energy for a steep rod; the energetic law loses it.
    let mut gained = false;
    for k in 1..60 {
        let rod = Rod {
            mass: 1.0,
            length: 1.0,
            angle: 0.025 * k as f64,
        };
        for vt in [-1.0, -0.3, 0.05, 0.3, 1.0, 3.0] {
            for mu in [0.05, 0.2, 0.5, 1.0] {
                let g0 = [vt, -1.0];
                let w = rod.mobility();
                let n = impact_process(w, g0, mu, 1.0, RestitutionLaw::Newton).unwrap();
                gained |= n.energy_change > 1e-12;
                for law in [RestitutionLaw::Energetic] {
                    for e in [0.0, 0.5, 1.0] {
                        let p = impact_process(w, g0, mu, e, law).unwrap();
                        assert!(p.energy_change <= 1e-15, "{k} {vt} {mu} {e}: {p:?}");
                    }
                }
            }
        }
    }
    assert!(gained, "expected Newton's law to gain energy in some case");
}

// ---------------------------------------------------------------------------------
// The arm
// ---------------------------------------------------------------------------------

/// A random approaching collision of a deflected, moving, rotated arm (no impressed
/// impulses).
fn random_arm_problem(rng: &mut Rng) -> ImpulseProblem {
    let l = rng.uniform(0.3, 1.5);
    let arm = Arm {
        length: l,
        linear_density: rng.uniform(0.2, 3.0),
        youngs_modulus: 7e10,
        area_moment: 3e-10,
        area: None,
        hub_inertia: rng.uniform(1e-4, 0.1),
        tip_mass: rng.uniform(0.05, 1.5),
    };
    let field = |rng: &mut Rng, a: f64| {
        Polynomial::new(vec![
            0.0,
            0.0,
            rng.uniform(-a, a) / (l * l),
            rng.uniform(-a, a) / (l * l * l),
        ])
    };
    let state = ArmState {
        joint_angle: rng.uniform(-3.0, 3.0),
        joint_rate: rng.uniform(-2.0, 2.0),
        deflection: field(rng, 0.08 * l),
        deflection_rate: field(rng, 0.8),
    };
    let object = Object {
        inertia: if rng.uniform(0.0, 1.0) < 0.15 {
            ObjectInertia::Fixed
        } else {
            ObjectInertia::Mass(rng.uniform(0.02, 3.0))
        },
        velocity: [0.0, 0.0],
    };
    let mut p = ImpulseProblem {
        arm,
        object,
        state,
        event: Event {
            contact: coulomb(0.0, 0.5, RestitutionLaw::Energetic),
            impulses: ImpressedImpulses::default(),
            detachment: None,
        },
    };
    if let ObjectInertia::Mass(_) = p.object.inertia {
        // An approaching object: v_n below the tip's normal velocity.
        let q1 = p.state.joint_angle;
        let tip_u = l * p.state.joint_rate + p.state.deflection_rate.eval(l);
        // Sometimes a slow slip, which can stop (and reverse) within the impact.
        let slow = if rng.uniform(0.0, 1.0) < 0.3 {
            0.01
        } else {
            1.0
        };
        let vt = rng.uniform(-2.0, 2.0) * slow + q6_rate_t(&p);
        let vn = tip_u - rng.uniform(0.05, 2.0);
        p.object.velocity = flexarm::model::to_inertial(q1, [vt, vn]);
    } else {
        // A fixed wall: the tip must move towards it (u > 0 along n).
        let u = l * p.state.joint_rate + p.state.deflection_rate.eval(l);
        if u <= 0.05 {
            p.state.joint_rate += (0.05 - u + rng.uniform(0.0, 1.0)) / l;
        }
    }
    p
}

/// The tip's tangential velocity −q6 q̇1 (rotating frame), m/s.
fn q6_rate_t(p: &ImpulseProblem) -> f64 {
    -p.state.deflection.eval(p.arm.length) * p.state.joint_rate
}

struct Rng(u64);
impl Rng {
    fn uniform(&mut self, lo: f64, hi: f64) -> f64 {
        self.0 ^= self.0 << 13;
        self.0 ^= self.0 >> 7;
        self.0 ^= self.0 << 17;
        lo + (hi - lo) * ((self.0 >> 11) as f64 / (1u64 << 53) as f64)
    }
}

/// Largest relative difference of two outcomes' reported quantities.
fn difference(a: &Outcome, b: &Outcome) -> f64 {
    a.quantities()
        .iter()
        .zip(b.quantities())
        .map(|((_, x), (_, y))| (x - y).abs() / (1.0 + y.abs()))
        .fold(0.0, f64::max)
}

fn with_contact(p: &ImpulseProblem, contact: Contact) -> ImpulseProblem {
    let mut q = p.clone();
    q.event.contact = contact;
    q
}

#[test]
fn zero_friction_is_frictionless() {
    let mut rng = Rng(0x9e37_79b9_7f4a_7c15);
    let mut worst: f64 = 0.0;
    for _ in 0..300 {
        let p = random_arm_problem(&mut rng);
        let e = rng.uniform(0.0, 1.0);
        let reference = with_contact(
            &p,
            Contact::Collision {
                restitution: e,
                tangential: Tangential::Frictionless,
            },
        );
        let rc = solve_continuous(&reference).unwrap().outcome;
        let n = 1 + (rng.uniform(0.0, 12.0) as usize);
        let rf = solve_fe(&reference, n).unwrap().outcome;
        for law in LAWS {
            let q = with_contact(&p, coulomb(0.0, e, law));
            let c = solve_continuous(&q).unwrap().outcome;
            let f = solve_fe(&q, n).unwrap().outcome;
            worst = worst.max(difference(&c, &rc)).max(difference(&f, &rf));
            let ic = c.impact.unwrap();
            assert!(ic.tangential_impulse.abs() < f64::MIN_POSITIVE);
        }
    }
    eprintln!("μ = 0 vs frictionless: worst difference {worst:e}");
    assert!(worst < 1e-13, "{worst:e}");
}

#[test]
fn friction_above_the_sticking_threshold_is_stick() {
    // Newton's law: both models. Poisson and energetic: the continuous arm (diagonal
    // mobility); on the FE arm they differ from `stick` once W_tn ≠ 0 (shown below).
    let mut rng = Rng(0x2545_f491_4f6c_dd1d);
    let mut worst: f64 = 0.0;
    let mut fe_poisson_differs: f64 = 0.0;
    for _ in 0..300 {
        let p = random_arm_problem(&mut rng);
        let e = rng.uniform(0.0, 1.0);
        let reference = with_contact(
            &p,
            Contact::Collision {
                restitution: e,
                tangential: Tangential::Stick,
            },
        );
        let n = 1 + (rng.uniform(0.0, 12.0) as usize);
        let (Ok(rc), Ok(rf)) = (solve_continuous(&reference), solve_fe(&reference, n)) else {
            continue; // a fixed object and a straight link: the stick constraint is singular
        };
        // μ large enough that slip stops at once, far above μ̄ = |W_tn|/W_tt.
        let mu = 1e5;
        for law in LAWS {
            let q = with_contact(&p, coulomb(mu, e, law));
            let c = solve_continuous(&q).unwrap().outcome;
            worst = worst.max(difference(&c, &rc.outcome));
            let f = solve_fe(&q, n).unwrap().outcome;
            if law == RestitutionLaw::Newton {
                worst = worst.max(difference(&f, &rf.outcome));
            } else {
                fe_poisson_differs = fe_poisson_differs.max(difference(&f, &rf.outcome));
            }
        }
    }
    eprintln!(
        "μ ≫ μ̄ vs stick: worst difference {worst:e}; FE Poisson/energetic vs stick up to {fe_poisson_differs:e}"
    );
    // Newton's end conditions g_t⁺ = 0, g_n⁺ = −e g_n⁰ do not depend on the (short)
    // slip phase, and on the diagonal continuous W neither do the other laws'.
    assert!(worst < 1e-13, "{worst:e}");
    assert!(fe_poisson_differs > 1e-3);
}

#[test]
fn reported_energy_loss_is_the_energy_balance() {
    let mut rng = Rng(0xdead_beef_1234_5678);
    let mut regimes = [0usize; 3];
    for _ in 0..400 {
        let p = random_arm_problem(&mut rng);
        let mu = rng.uniform(0.0, 1.5);
        let e = rng.uniform(0.0, 1.0);
        let n = 1 + (rng.uniform(0.0, 6.0) as usize);
        for law in LAWS {
            let q = with_contact(&p, coulomb(mu, e, law));
            for o in [
                solve_continuous(&q).unwrap().outcome,
                solve_fe(&q, n).unwrap().outcome,
            ] {
                let i = o.impact.unwrap();
                let balance = o.energy_before - o.energy_after;
                assert!(
                    (i.energy_lost - balance).abs() <= 1e-12 * o.energy_before.max(1e-300),
                    "{i:?} {balance}"
                );
                assert!(i.normal_impulse >= 0.0);
                assert!(i.tangential_impulse.abs() <= mu * i.normal_impulse * (1.0 + 1e-12));
                // Λ in inertial components is the rotated (Λ_t, Λ_n).
                let r = to_rotating(q.state.joint_angle, o.contact_impulse);
                assert!((r[0] - i.tangential_impulse).abs() <= 1e-12 * (1.0 + r[0].abs()));
                assert!((r[1] - i.normal_impulse).abs() <= 1e-12 * (1.0 + r[1].abs()));
                regimes[match i.regime {
                    Regime::Slip => 0,
                    Regime::Stick => 1,
                    Regime::Reversal => 2,
                }] += 1;
            }
        }
    }
    eprintln!("regimes seen (slip, stick, reversal): {regimes:?}");
    assert!(regimes.iter().all(|&k| k > 0), "{regimes:?}");
}

#[test]
fn continuous_arm_never_reverses() {
    // Its tip mobility is diagonal (W_tn = 0 < μ W_tt): slip can only stop and stick.
    let mut rng = Rng(0x1234_5678_9abc_def1);
    for _ in 0..300 {
        let p = random_arm_problem(&mut rng);
        let q = with_contact(
            &p,
            coulomb(rng.uniform(0.0, 2.0), 0.5, RestitutionLaw::Newton),
        );
        let c = solve_continuous(&q).unwrap().outcome.impact.unwrap();
        assert_ne!(c.regime, Regime::Reversal);
    }
}

fn arb_problem() -> impl Strategy<Value = (ImpulseProblem, f64, f64, usize)> {
    (any::<u64>(), 0.0..3.0f64, 0.0..=1.0f64, 1usize..12).prop_map(|(seed, mu, e, n)| {
        let mut rng = Rng(seed | 1);
        (random_arm_problem(&mut rng), mu, e, n)
    })
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(512))]

    #[test]
    fn energetic_law_never_creates_energy((p, mu, e, n) in arb_problem()) {
        let q = with_contact(&p, coulomb(mu, e, RestitutionLaw::Energetic));
        for o in [solve_continuous(&q).unwrap().outcome, solve_fe(&q, n).unwrap().outcome] {
            prop_assert!(o.energy_after <= o.energy_before * (1.0 + 1e-13), "{o:?}");
        }
    }

    #[test]
    fn elastic_frictionless_conserves_energy((p, _mu, _e, n) in arb_problem()) {
        for law in LAWS {
            let q = with_contact(&p, coulomb(0.0, 1.0, law));
            for o in [solve_continuous(&q).unwrap().outcome, solve_fe(&q, n).unwrap().outcome] {
                prop_assert!((o.energy_after - o.energy_before).abs() <= 1e-13 * o.energy_before, "{o:?}");
            }
        }
    }

    #[test]
    fn angular_momentum_about_the_joint_is_conserved((p, mu, e, n) in arb_problem()) {
        // Only with a free object: a fixed one is an external body.
        prop_assume!(p.object.inertia != ObjectInertia::Fixed);
        for law in LAWS {
            let q = with_contact(&p, coulomb(mu, e, law));
            for o in [solve_continuous(&q).unwrap().outcome, solve_fe(&q, n).unwrap().outcome] {
                let scale = 1e-12 * (1.0 + o.angular_momentum_before.abs());
                prop_assert!((o.angular_momentum_after - o.angular_momentum_before).abs() <= scale, "{o:?}");
            }
        }
    }
}

#[test]
fn heavy_and_light_objects_tend_to_fixed_and_massless() {
    // The scaled process (σ = m_ob for a light object) covers m_ob ∈ [0, ∞]: 1e20 kg
    // against a fixed object, 1e-20 kg against a massless one.
    let mut rng = Rng(0x5555_aaaa_1234_9876);
    let mut worst: f64 = 0.0;
    for _ in 0..100 {
        let mut p = random_arm_problem(&mut rng);
        if p.object.inertia == ObjectInertia::Fixed {
            continue;
        }
        p.event.contact = coulomb(
            rng.uniform(0.0, 1.0),
            rng.uniform(0.0, 1.0),
            RestitutionLaw::Energetic,
        );
        for (limit, near) in [
            (ObjectInertia::Fixed, ObjectInertia::Mass(1e20)),
            (ObjectInertia::Mass(0.0), ObjectInertia::Mass(1e-20)),
        ] {
            let (mut a, mut b) = (p.clone(), p.clone());
            a.object.inertia = limit;
            b.object.inertia = near;
            for n in [1, 5] {
                let (fa, fb) = (
                    solve_fe(&a, n).unwrap().outcome,
                    solve_fe(&b, n).unwrap().outcome,
                );
                let d = (fa.joint_rate - fb.joint_rate).abs() / (1.0 + fa.joint_rate.abs());
                let d = d.max((fa.tip_rate - fb.tip_rate).abs() / (1.0 + fa.tip_rate.abs()));
                worst = worst.max(d);
            }
            let (ca, cb) = (
                solve_continuous(&a).unwrap().outcome,
                solve_continuous(&b).unwrap().outcome,
            );
            let d = (ca.joint_rate - cb.joint_rate).abs() / (1.0 + ca.joint_rate.abs());
            worst = worst.max(d.max((ca.tip_rate - cb.tip_rate).abs() / (1.0 + ca.tip_rate.abs())));
        }
    }
    eprintln!("m_ob = 1e20 vs fixed, 1e-20 vs massless: worst {worst:e}");
    assert!(worst < 1e-12, "{worst:e}");
}

#[test]
fn a_separating_object_is_refused() {
    let mut p = ImpulseProblem::paper();
    p.event.contact = coulomb(0.3, 0.5, RestitutionLaw::Energetic);
    p.object.velocity = [0.0, 0.2];
    assert!(matches!(
        solve_continuous(&p),
        Err(ImpulseError::Separating { .. })
    ));
    assert!(matches!(
        solve_fe(&p, 4),
        Err(ImpulseError::Separating { .. })
    ));
}

// ---------------------------------------------------------------------------------
// Scenario keys and finite motion
// ---------------------------------------------------------------------------------

const BASE: &str = r#"
[arm]
length = 0.725
linear_density = 0.874
youngs_modulus = 6.5e10
area_moment = 2.67e-10
hub_inertia = 1.3233e-4
tip_mass = 0.55

[object]
mass = 0.3
velocity = [0.9, -1.2]

[pre_impact]
joint_angle = 0.6
joint_rate = 0.4
deflection = [0.0, 0.0, 0.012, -0.006]

[discretization]
elements = 6

[simulation]
duration = 0.05
sample_rate = 200.0
"#;

fn scenario(event: &str) -> Result<Scenario, flexarm::scenario::ScenarioError> {
    Scenario::from_toml_str(&format!("{BASE}\n[event]\n{event}\n"), "test.toml")
}

#[test]
fn scenario_reads_coulomb_keys() {
    let s = scenario("type = \"collision\"\nrestitution = 0.4\ntangential = \"coulomb\"\nfriction_coefficient = 0.25").unwrap();
    assert_eq!(
        s.problem.event.contact,
        coulomb(0.25, 0.4, RestitutionLaw::Energetic)
    );
    let s = scenario("type = \"collision\"\ntangential = \"coulomb\"\nfriction_coefficient = 0\nrestitution_law = \"poisson\"").unwrap();
    assert_eq!(
        s.problem.event.contact,
        coulomb(0.0, 0.0, RestitutionLaw::Poisson)
    );
}

#[test]
fn scenario_refuses_bad_coulomb_keys() {
    for (event, key, words) in [
        (
            "type = \"collision\"\ntangential = \"coulomb\"\nfriction_coefficient = -0.1",
            "event.friction_coefficient",
            "[0, 1e6]",
        ),
        (
            "type = \"collision\"\ntangential = \"coulomb\"\nfriction_coefficient = nan",
            "event.friction_coefficient",
            "finite",
        ),
        (
            "type = \"collision\"\ntangential = \"coulomb\"\nfriction_coefficient = inf",
            "event.friction_coefficient",
            "finite",
        ),
        (
            "type = \"collision\"\ntangential = \"coulomb\"",
            "event.friction_coefficient",
            "missing",
        ),
        (
            "type = \"collision\"\ntangential = \"coulomb\"\nfriction_coefficient = 0.2\nrestitution_law = \"routh\"",
            "event.restitution_law",
            "\"energetic\"",
        ),
        (
            "type = \"collision\"\ntangential = \"stick\"\nfriction_coefficient = 0.2",
            "event.friction_coefficient",
            "coulomb",
        ),
        (
            "type = \"collision\"\nrestitution_law = \"newton\"",
            "event.restitution_law",
            "coincide",
        ),
        (
            "type = \"collision\"\ntangential = \"stick\"\nrestitution_law = \"poisson\"",
            "event.restitution_law",
            "sticking threshold",
        ),
        (
            "type = \"capture\"\nfriction_coefficient = 0.2",
            "event.friction_coefficient",
            "collision",
        ),
        (
            "type = \"impulse\"\nrestitution_law = \"energetic\"",
            "event.restitution_law",
            "collision",
        ),
    ] {
        let e = scenario(event).unwrap_err();
        assert_eq!(e.key, key, "{event}: {e}");
        assert!(e.to_string().contains(words), "{event}: {e}");
        assert!(e.to_string().contains("test.toml"), "{e}");
    }
}

#[test]
fn finite_motion_runs_after_a_coulomb_collision() {
    let s = scenario("type = \"collision\"\nrestitution = 0.6\ntangential = \"coulomb\"\nfriction_coefficient = 0.3").unwrap();
    let run = simulate(&s.problem, s.elements, &s.motion, &mut |_| {}).unwrap();
    assert!(run.summary.failure.is_none(), "{:?}", run.summary.failure);
    // The run starts from the FE model's post-impact state (`projected` by default) at
    // the event's energy, which the contact has reduced.
    let fe = solve_fe(&s.problem, s.elements).unwrap().outcome;
    assert!(fe.impact.unwrap().energy_lost > 0.0);
    assert!(run.samples.len() > 5);
}
