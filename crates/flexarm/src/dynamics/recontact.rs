//! Re-contact with the free object after a collision (`[arm] face_half_width`,
//! `[object] radius`): the object's later returns onto the end effector are impacts, and
//! a train of them may end with the object held (pushed) on the face.
//!
//! # Geometry (derived here)
//! The end effector is a flat face through the tip r = l e∥ + q6 e⊥ (the kinematics of the
//! impulsive solvers, `impulse::fe`), lying along the link's axis e∥ with its normal
//! n = e⊥ — the collision's normal (the object on +n) — and of half-width b along e∥. So
//! a return of the object onto the face at the tip is solved exactly as the event was
//! (the tip node, normal e⊥). The face turns with the link's axes (q1) and moves with
//! the tip (q6); it does not turn with the tip slope w'(l) — as the paper's point end
//! effector, which has no rotary inertia. The object is a sphere of radius R (0: a point)
//! whose centre c flies at constant velocity between impacts (no gravity in the model).
//! With h = n·(c − r) and s = e∥·(c − r), the sphere touches the face at r_c = r + s e∥
//! when |s| ≤ b, and its gap is
//!
//!   g = h − R ≥ 0.
//!
//! With ė∥ = q̇1 e⊥, ė⊥ = −q̇1 e∥ and e⊥·ṙ = l q̇1 + q̇6, e∥·ṙ = −q6 q̇1:
//!
//!   ġ = n·ċ − (l + s) q̇1 − q̇6 = n·(ċ − ṙ_c),   ṙ_c = ṙ + s q̇1 e⊥ (the face's point at s),
//!   ṡ = q̇1 (h + q6) + e∥·ċ,
//!   g̈ = n·c̈ − (l + s) q̈1 − q̈6 + κ,   κ = −2 q̇1 (e∥·ċ) − q̇1² (h + q6),
//!
//! (checked against central differences of g along a motion, unit test below). The
//! driver locates a return as the event g falling through 0 ([`OBJECT_EVENT`]), with the
//! same rebase of the event function as for the walls (`walls`, "Events after a
//! rebound"). A return with |s| > b passes beside the face: the object goes by the end
//! effector (its edges are not contacts, and its back is not a face): the driver warns and
//! no longer checks the object against the arm.
//!
//! # The impact
//! As on a wall (`walls`, "The impact"), with the contact point r_c = r + s e∥
//! ([`ArmEquations::contact_force_response`]: Q₀ = (r_c × P)_z, Q_tip = P·e⊥), the normal
//! n_p = e⊥ from the arm to the object, and the object's mobility 1/m on the diagonal of
//! W = G M⁻¹Gᵀ + I/m — the two-body impact of the event's FE solver, resolved by
//! [`crate::impulse::impact_process`] with the event's contact law (restitution e,
//! frictionless as μ = 0, Coulomb as given, stick as Newton's law with μ = 10⁶). The
//! object takes Λ (its velocity changes by Λ/m), the arm P = −Λ at r_c. The pair's impulse
//! is internal: the angular momentum about the joint of arm and object together,
//! H = H_arm + m (c × ċ)_z, is unchanged (the moments (r_c × P)_z and (c × Λ)_z cancel:
//! c − r_c = (g + R) n, and with a point object or no friction Λ ∥ n), and the driver
//! books the kinetic energy lost by both into W. A sphere with friction would take the
//! moment R n × Λ and spin: its rotational inertia would enter the tangential mobility
//! (1/m + R²/I) — in the event's solvers too, which treat the object as a point — so the
//! scenario reader refuses `object.radius > 0` with friction at the event.
//!
//! # Persistent contact
//! As on the walls: an impact is plastic when its rebound ġ⁺ is slower than `rest_speed`
//! ([`crate::dynamics::settings::DEFAULT_REST_SPEED`]), would return sooner than
//! [`MIN_IMPACT_INTERVAL`] or go less far than [`walls::MIN_GAP_EXCURSION`], and the
//! object is then *held* on the face while the face pushes it (frictionless along the
//! face): the force λ n on the object and −λ n on the arm at r_c, with
//! m c̈ = λ n, q̈ = a_f − λ b (b the arm's response to a unit force e⊥ at r_c), and g̈ = 0:
//!
//!   λ = ((l + s) a_f,0 + a_f,tip − κ) / (1/m + (l + s) b₀ + b_tip),
//!
//! ([`walls::hold`] with a1 = −(l + s), a2 = −1, the force −e⊥ and the partner's mobility
//! 1/m). The object's position and velocity are then integrated with the arm (the
//! driver keeps them in the state at every time). The pair's power λ ġ is booked into W
//! (zero on the constraint; kept, as for the walls, so that the balance measures the
//! integration's drift from it); its moments cancel. The object leaves the face at the
//! event λ falling through 0 ([`OBJECT_RELEASE_EVENT`]). A hub impulse while the object is
//! held (the Karnopp stick reset) is taken together with the contact's impulse that keeps
//! ġ = 0, or the object leaves if that impulse would pull (as for the walls).
//!
//! # What was measured
//! Unit tests below: ġ and g̈ against central differences of g along a motion with an
//! accelerating object (1e-8, 1e-5); over random states, object masses (0.01–10 kg),
//! offsets on the face, velocities, μ ∈ [0, 2], e, N ∈ [1, 7] and the three FE models
//! (property test): the energetic law never gains energy, e = 1 with μ = 0 conserves it,
//! the process's ΔT equals the arm's and the object's kinetic-energy change to 1e-12, the
//! angular momentum of arm and object about the joint is unchanged to 1e-11, the normal
//! relative velocity ends separating; the holding force makes g̈ = 0 to 1e-10 (hub free
//! and locked). `tests/recontact.rs`: a nearly rigid arm (1 kg end effector, light stiff
//! link, 1e-3 kg m² hub) striking a 0.5 kg object at rest (e = 0.5) and then driven by
//! 1 N m catches it again at the rigid closed form's time (2.3e-10 s apart); its impact
//! intervals then shrink by the effective restitution e' = (1 + e)(a1²/J + 1/m)/W_nn − 1
//! with a1 = l + s (the end effector rebounds impulsively, the rigid motion carries it),
//! taken at each impact's offset s — 0.49952 to 0.49986 as s grows to 0.9 mm, the light
//! hub's share s²/J_h of W_nn — to 2e-5 once the intervals are short enough that the
//! face's turning does not change the contact's acceleration (the first ones are off by a
//! part ∝ the interval, 6.6e-4 at the first), and the object is held 1.6 µs before the
//! series' limit (bound 2.9 µs), its gap closed to 1e-9 m while pushed; e = 1: no energy
//! lost at any impact (1e-12 of E), the angular momentum of arm and object kept to 1e-14;
//! a sphere starts R off the face and is struck on its surface. A train of sub-impacts is
//! sensitive to perturbations: on `scenarios/recontact.toml` with e = 0.3 and a 2 kg ball,
//! DOP853 at rtol 1e-10 and 1e-13 agree on the first three impact times to 1e-10 s, then
//! part by 1e-9 s at the fourth (a grazing one, 1.5e-3 N s) and about tenfold more at each
//! impact after it; DOP853 and RADAU5 agree on the first four to 5e-9 s.
//! `tests/exact_contacts.rs`: the exact propagation (`linear`, held phases on RADAU5)
//! against DOP853 at rtol 1e-12 on `scenarios/recontact.toml`, 0.1 s: the same 34 impacts,
//! the first three at the same times to 3e-11 s (the held phases' RADAU5 error), energy
//! balance 1.5e-10; with e = 0.3 over 0.3 s the same two rebounds; over 12 random balls,
//! restitutions, speeds, rotors, faces and meshes the first re-contacts 1e-13 s apart.

use super::equations::ArmEquations;
use super::settings::ObjectContact;
use super::walls::{self, ContactPoint, Held, Tip, WallImpact, contact_impact};
use crate::impulse::ImpulseError;

pub use super::stops::MIN_IMPACT_INTERVAL;

/// The driver's event index of the object's gap g to the face (falling: an impact).
pub const OBJECT_EVENT: usize = 8;
/// The driver's event index of the held object's release: the face's force λ falling
/// through 0.
pub const OBJECT_RELEASE_EVENT: usize = 9;

/// The object's centre c and velocity ċ (m, m/s, inertial).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Flight {
    /// c, m.
    pub position: [f64; 2],
    /// ċ, m/s.
    pub velocity: [f64; 2],
}

fn dot(a: [f64; 2], b: [f64; 2]) -> f64 {
    a[0] * b[0] + a[1] * b[1]
}

/// (h, s): the object's centre relative to the tip along the face's normal e⊥ and along
/// the face e∥, m.
pub fn face_coordinates(tip: &Tip, c: [f64; 2]) -> (f64, f64) {
    let d = [c[0] - tip.position[0], c[1] - tip.position[1]];
    (dot(d, tip.transverse), dot(d, tip.axial))
}

/// The gap g = h − R between the sphere and the face's line, m.
pub fn gap(tip: &Tip, contact: &ObjectContact, c: [f64; 2]) -> f64 {
    face_coordinates(tip, c).0 - contact.radius
}

/// ġ = n·ċ − (l + s) q̇1 − q̇6, m/s.
pub fn gap_rate(tip: &Tip, object: &Flight, q1dot: f64, q6dot: f64) -> f64 {
    let (_, s) = face_coordinates(tip, object.position);
    dot(tip.transverse, object.velocity) - (tip.length + s) * q1dot - q6dot
}

/// The held contact of the object on the face (module docs, "Persistent contact").
pub fn held(tip: &Tip, contact: &ObjectContact, object: &Flight, q1dot: f64) -> Held {
    let (h, s) = face_coordinates(tip, object.position);
    let along = dot(tip.axial, object.velocity);
    Held {
        jacobian: (-(tip.length + s), -1.0),
        curvature: -2.0 * q1dot * along - q1dot * q1dot * (h + tip.deflection),
        force: [0.0, -1.0],
        offset: s,
        partner_mobility: 1.0 / contact.mass,
    }
}

/// One impact of the object on the face: the arm's impact and the object's velocity
/// change Δċ = Λ/m (m/s).
#[derive(Debug, Clone)]
pub struct ObjectImpact {
    /// The arm's side (its impulse P = −Λ at r_c, its Δv, the process).
    pub arm: WallImpact,
    /// Δċ, m/s.
    pub object_velocity_change: [f64; 2],
}

/// Solves the impact of the object (`object`, in contact: g = 0) on the face at (q, v) of
/// the FE equations `eq`, with restitution `restitution` (the event's, or 0 for a plastic
/// impact) and the event's tangential law in `contact`.
pub fn object_impact(
    eq: &mut ArmEquations,
    contact: &ObjectContact,
    object: &Flight,
    q: &[f64],
    v: &[f64],
    restitution: f64,
) -> Result<ObjectImpact, ImpulseError> {
    let tip = Tip::new(eq.mesh().length, q[0], q[eq.mesh().tip()]);
    let (_, s) = face_coordinates(&tip, object.position);
    let point = ContactPoint {
        offset: s,
        normal: tip.transverse,
        partner_mobility: 1.0 / contact.mass,
        partner_velocity: object.velocity,
    };
    let arm = contact_impact(
        eq,
        &point,
        q,
        v,
        (
            contact.friction_coefficient,
            restitution,
            contact.restitution_law,
        ),
    )?;
    let p = arm.tip_impulse;
    Ok(ObjectImpact {
        object_velocity_change: [-p[0] / contact.mass, -p[1] / contact.mass],
        arm,
    })
}

/// The object's kinetic energy ½ m |ċ|² (`mass` m, kg), J.
pub fn kinetic_energy(mass: f64, object: &Flight) -> f64 {
    0.5 * mass * dot(object.velocity, object.velocity)
}

/// The object's angular momentum about the joint m (c × ċ)_z (`mass` m, kg), kg m²/s.
pub fn angular_momentum(mass: f64, object: &Flight) -> f64 {
    let (c, u) = (object.position, object.velocity);
    mass * (c[0] * u[1] - c[1] * u[0])
}

/// Whether a return at face offset s (m) meets the face (|s| ≤ b).
pub fn on_face(contact: &ObjectContact, s: f64) -> bool {
    s.abs() <= contact.face_half_width
}

/// The shortest excursion a rebound may predict, m per m of the link length (as on the
/// walls).
pub const MIN_GAP_EXCURSION: f64 = walls::MIN_GAP_EXCURSION;

#[cfg(test)]
mod tests {
    use super::*;
    use crate::dynamics::walls::tests::arm_state;
    use crate::dynamics::{Hub, Model};
    use crate::impulse::RestitutionLaw;
    use proptest::prelude::*;

    fn contact(mass: f64, mu: f64, e: f64, law: RestitutionLaw) -> ObjectContact {
        ObjectContact {
            mass,
            radius: 0.0,
            face_half_width: 0.05,
            restitution: e,
            friction_coefficient: mu,
            restitution_law: law,
            rest_speed: walls::DEFAULT_REST_SPEED,
        }
    }

    #[test]
    fn gap_rates_match_central_differences_along_a_motion() {
        let c = ObjectContact {
            radius: 0.01,
            ..contact(0.3, 0.0, 1.0, RestitutionLaw::Energetic)
        };
        // q1(t) = 0.4 + 1.3 t − 0.8 t², q6(t) = 0.02 sin(5t), c(t) = c0 + u t + ½ a t²
        let q1 = |t: f64| 0.4 + 1.3 * t - 0.8 * t * t;
        let q6 = |t: f64| 0.02 * (5.0 * t).sin();
        let (c0, u, a) = ([0.3, 1.25], [-0.7, 0.4], [0.9, -2.1]);
        let flight = |t: f64| Flight {
            position: [
                c0[0] + u[0] * t + 0.5 * a[0] * t * t,
                c0[1] + u[1] * t + 0.5 * a[1] * t * t,
            ],
            velocity: [u[0] + a[0] * t, u[1] + a[1] * t],
        };
        let g = |t: f64| gap(&Tip::new(1.2, q1(t), q6(t)), &c, flight(t).position);
        let t: f64 = 0.3;
        let (q1d, q1dd) = (1.3 - 1.6 * t, -1.6);
        let (q6d, q6dd) = (0.1 * (5.0f64 * t).cos(), -0.5 * (5.0f64 * t).sin());
        let h = 1e-4;
        let tip = Tip::new(1.2, q1(t), q6(t));
        let rate = gap_rate(&tip, &flight(t), q1d, q6d);
        let held = held(&tip, &c, &flight(t), q1d);
        let (a1, a2) = held.jacobian;
        let acc = dot(tip.transverse, a) + a1 * q1dd + a2 * q6dd + held.curvature;
        assert!(
            (rate - (g(t + h) - g(t - h)) / (2.0 * h)).abs() < 1e-8,
            "{rate}"
        );
        assert!(
            (acc - (g(t + h) - 2.0 * g(t) + g(t - h)) / (h * h)).abs() < 1e-5,
            "{acc}"
        );
    }

    proptest! {
        #![proptest_config(ProptestConfig::with_cases(256))]
        /// Over random states, objects (mass, offset on the face, velocity), μ, e, N and
        /// models: the energetic law never gains energy; the process's ΔT (P4) is the arm's
        /// and the object's kinetic-energy change; the angular momentum of arm and object
        /// about the joint is unchanged; the normal relative velocity ends separating;
        /// e = 1, μ = 0 conserves energy.
        #[test]
        fn object_impacts_obey_the_process_and_the_balances(
            values in proptest::collection::vec(-1.0f64..1.0, 6),
            log_mass in -2.0f64..1.0,
            offset in -0.05f64..0.05,
            along in -1.0f64..1.0,
            mu in 0.0f64..2.0,
            e in 0.0f64..=1.0,
            n_el in 1usize..8,
            model in prop_oneof![Just(Model::Linear), Just(Model::Paper), Just(Model::Stiffened)],
        ) {
            let (mut eq, q, v) = arm_state(model, &values, n_el);
            prop_assume!(eq.hub_inertia_ratio(&q) > 0.5);
            let tip_index = eq.mesh().tip();
            let tip = Tip::new(eq.mesh().length, q[0], q[tip_index]);
            // The object on the face at offset s, approaching it at 0.3 m/s relative to the
            // face's point there, with a tangential velocity of its own.
            let rc = [tip.position[0] + offset * tip.axial[0], tip.position[1] + offset * tip.axial[1]];
            let own = tip.velocity(v[0], v[tip_index]);
            let face_velocity = [own[0] + offset * v[0] * tip.transverse[0], own[1] + offset * v[0] * tip.transverse[1]];
            let u = [
                face_velocity[0] - 0.3 * tip.transverse[0] + along * tip.axial[0],
                face_velocity[1] - 0.3 * tip.transverse[1] + along * tip.axial[1],
            ];
            let flight = Flight { position: rc, velocity: u };
            let mass = 10f64.powf(log_mass);
            for (mu, e, law) in [
                (mu, e, RestitutionLaw::Energetic),
                (0.0, 1.0, RestitutionLaw::Energetic),
                (0.0, 1.0, RestitutionLaw::Newton),
            ] {
                let c = contact(mass, mu, e, law);
                let impact = match object_impact(&mut eq, &c, &flight, &q, &v, e) {
                    Ok(i) => i,
                    Err(ImpulseError::Inconsistent(_)) => {
                        prop_assert!(q[tip_index].abs() < 1e-300);
                        continue;
                    }
                    Err(err) => return Err(TestCaseError::fail(err.to_string())),
                };
                let v1: Vec<f64> = v.iter().zip(&impact.arm.velocity_change).map(|(a, b)| a + b).collect();
                let du = impact.object_velocity_change;
                let after = Flight { position: rc, velocity: [u[0] + du[0], u[1] + du[1]] };
                let t0 = eq.kinetic_energy(&q, &v) + kinetic_energy(c.mass, &flight);
                let t1 = eq.kinetic_energy(&q, &v1) + kinetic_energy(c.mass, &after);
                let [lt, ln] = impact.arm.process.impulse;
                let speed = 0.3 + along.abs() + own[0].hypot(own[1]);
                let tol = 1e-12 * (t0 + (lt.abs() + ln.abs()) * speed);
                prop_assert!((t1 - t0 - impact.arm.process.energy_change).abs() <= tol,
                    "ΔT {} against the process's {}", t1 - t0, impact.arm.process.energy_change);
                prop_assert!(t1 <= t0 + tol, "energy gained: {} > {}", t1, t0);
                if mu.abs() < 1e-300 && (e - 1.0).abs() < 1e-300 {
                    prop_assert!((t1 - t0).abs() <= tol);
                }
                let h0 = eq.angular_momentum(&q, &v) + angular_momentum(c.mass, &flight);
                let h1 = eq.angular_momentum(&q, &v1) + angular_momentum(c.mass, &after);
                prop_assert!((h1 - h0).abs() <= 1e-11 * (h0.abs() + impact.arm.moment.abs() + 1.0),
                    "H {h0} → {h1}");
                let rate = gap_rate(&tip, &after, v1[0], v1[tip_index]);
                prop_assert!(rate >= -1e-12 * speed, "approaching after the impact: {rate}");
                prop_assert!(ln >= 0.0);
            }
        }
    }

    #[test]
    fn the_holding_force_keeps_the_gap_acceleration_at_zero() {
        for model in [Model::Linear, Model::Paper, Model::Stiffened] {
            let (mut eq, q, v) = arm_state(model, &[0.3, -0.5, 0.8, 0.1, -0.9, 0.4], 4);
            let n = eq.dofs();
            let tip_index = eq.mesh().tip();
            let tip = Tip::new(eq.mesh().length, q[0], q[tip_index]);
            let c = contact(0.4, 0.0, 0.0, RestitutionLaw::Energetic);
            let flight = Flight {
                position: [
                    tip.position[0] + 0.02 * tip.axial[0],
                    tip.position[1] + 0.02 * tip.axial[1],
                ],
                velocity: [0.3, -0.8],
            };
            for locked in [false, true] {
                let mut acc = vec![0.0; n];
                let hub = if locked {
                    Hub::Acceleration(0.0)
                } else {
                    Hub::Torque(-2.5)
                };
                eq.accelerations(&q, &v, hub, &mut acc);
                let mut scratch = vec![0.0; n];
                let h = held(&tip, &c, &flight, v[0]);
                let (lambda, _) = walls::hold(&mut eq, &h, &q, &mut acc, locked, &mut scratch);
                let object_acc = lambda / c.mass;
                let (a1, a2) = h.jacobian;
                let g2 = object_acc + a1 * acc[0] + a2 * acc[tip_index] + h.curvature;
                assert!(lambda != 0.0);
                assert!(
                    g2.abs() < 1e-10 * lambda.abs().max(1.0),
                    "{model:?} {locked}: {g2}"
                );
                if locked {
                    assert!(acc[0].abs() < 1e-300);
                }
            }
        }
    }
}
