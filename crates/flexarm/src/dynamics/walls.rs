//! Walls (`[[stop]] kind = "wall"`): a plane the tip must not cross, its impacts with
//! Coulomb friction, and persistent contact.
//!
//! # Geometry (derived here)
//! The FE models place the tip at r = R(q1)(l, q6) = l e∥ + q6 e⊥ with e∥ = (cos q1,
//! sin q1), e⊥ = (−sin q1, cos q1) — the kinematics of the impulsive solvers
//! (`impulse::fe`; for `stiffened` its second-order foreshortening −½∫w'² of the tip is
//! not in the gap). A wall is the line through p with unit normal n towards the side the
//! tip keeps; its gap is
//!
//!   g(q) = n·(r − p) ≥ 0.
//!
//! With n∥ = n·e∥, n⊥ = n·e⊥, ė∥ = q̇1 e⊥ and ė⊥ = −q̇1 e∥:
//!
//!   ġ = a1 q̇1 + a2 q̇6,   a1 = l n⊥ − q6 n∥ = (r × n)_z,   a2 = n⊥,
//!   g̈ = a1 q̈1 + a2 q̈6 + κ,   κ = −q̇1² (l n∥ + q6 n⊥) − 2 q̇1 q̇6 n∥,
//!
//! (checked against central differences of g along a motion, unit test below). The
//! driver locates an impact as the event g falling through 0 ([`WALL_EVENT`]), with the
//! integrators' dense output and Brent's method, as every other event. For the
//! `linear` model the exact propagator locates it too, in closed form (g is not linear in
//! q1: a safe-step march with bounds of g̈, `dynamics/exact/contacts.rs`); the tip held on
//! the wall is a configuration-dependent constraint, a phase the driver hands to RADAU5.
//!
//! # The impact
//! During the impact the configuration is frozen and every finite force drops out, so a
//! tip impulse P (inertial) changes the velocities by Δv = M(q)⁻¹JᵀP — the generalized
//! impulse Q₀ = (r × P)_z, Q_tip = P·e⊥ ([`ArmEquations::tip_force_response`] with the hub
//! free: the joint's friction and motor torques are finite). The tip's velocity in the
//! rotating axes is (−q6 q̇1, l q̇1 + q̇6), so its mobility there is W_rot = G M⁻¹ Gᵀ with
//! the rows G of `impulse::fe`, and in the contact frame of the impact process
//! ([`crate::impulse::process`]) — normal n_p = −n (into the wall, the "object"), tangent
//! t_p = ẑ × n_p, relative velocity g = v_wall − v_tip = −ṙ, so g_n = n·ṙ < 0 on approach —
//! W = R W_rot Rᵀ with R's rows t_p, n_p in the rotating axes. The wall is a fixed object
//! (no mobility of its own). [`impact_process`] resolves the impact in the normal impulse
//! with Coulomb friction μ and the restitution law (slip, stick, reversal); the tip takes
//! P = −(Λ_t t_p + Λ_n n_p) = Λ_n n − Λ_t t_p. The driver books ΔT into W and (r × P)_z into
//! A, so the balances E − W = E(0), H − A = H(0) close across impacts; the process's own
//! ΔT = ½(g⁰ + g⁺)·Λ (its Eq. P4) equals the kinetic-energy change of the arm computed from
//! its mass matrix (checked at every impact of the tests to 1e-12 relative), which checks
//! W, the frame and Δv against each other.
//!
//! # Persistent contact
//! As for the joint stops ([`crate::dynamics::stops`], "Persistent contact"), an impact is
//! taken as *plastic* (e = 0: g_n⁺ = 0 under every law) when its rebound ġ⁺ would be
//! slower than `rest_speed`, return sooner than [`MIN_IMPACT_INTERVAL`] (predicted
//! 2ġ⁺/|g̈⁺|), or go less far than [`MIN_GAP_EXCURSION`]; the tip is then *held* on the
//! wall if the wall's force is compressive. Held, the constraint g = 0 is kept by a normal
//! force λ n on the tip (λ ≥ 0): Lagrange's equations M q̈ = f + λ Jᵀn with g̈ = 0 give
//!
//!   q̈ = a_f + λ b,   b = M⁻¹Jᵀn,   λ = −(a1 a_f,0 + a2 a_f,tip + κ)/(a1 b₀ + a2 b_tip),
//!
//! with a_f the accelerations without the wall and b from [`ArmEquations::tip_force_response`]
//! (with the hub locked when the joint is stuck, held or driven: q̈1 is then prescribed and
//! the holding torque changes by λ times the response's hub torque). The wall's moment
//! about the joint λ a1 enters A, its power λ ġ enters W (zero on the constraint; kept so
//! that the balances measure the integration's drift from it), and the trajectory's
//! `stop_torque` includes the moment. The tip leaves the wall at the event λ falling
//! through 0 ([`WALL_RELEASE_EVENT`]). Held contact is frictionless along the wall
//! (μ acts in the impacts only). A hub impulse while the tip is held (the Karnopp stick
//! reset) is taken together with the wall's normal impulse that keeps ġ = 0
//! (`simulate::reset_hub`), or leaves the wall if that impulse would pull.
//!
//! # Events after a rebound
//! Brent's method leaves the located impact on the far side of the root (g slightly
//! negative). The driver therefore locates the wall's event on g + c with c = δ − g(y⁺)
//! reset wherever the tip leaves the wall (δ = [`EVENT_MARGIN`] l, 16 ulps): the function
//! starts each free phase at +δ, so a rebound that returns within the integrator's next
//! step still changes its sign (found on the wall strike below, whose 13th sub-impact
//! returned 2e-5 s later and was missed: the tip passed the wall by 5 cm). The return is
//! located within 2δ of the wall. A root located where the tip no longer approaches the
//! wall (the impact process's normal relative velocity ≥ 0: a grazing touch whose dip
//! below the root is within rounding — found by the exact propagator at 40 elements on the
//! wall strike, 3.5e-10 m/s at t = 0.2387 s) is no impact: the driver rebases the event
//! function and the motion goes on unchanged (`simulate::contact_impact`).
//!
//! # A fixed object is a wall
//! A collision with a fixed object (`object.fixed = true`) leaves it as a wall at the tip
//! for the finite motion ([`fixed_object_wall`]): the event itself is solved by the
//! impulse solvers at t = 0, the later returns of the tip onto the object by this module.
//!
//! # What was measured
//! Unit tests below: ġ and g̈ against central differences of g along a motion (1e-8,
//! 1e-5); the holding force makes g̈ = 0 to 1e-10 and a locked hub's holding torque,
//! given back as a torque, reproduces q̈1 = 0; the property test of the impacts (random
//! states, walls, μ ∈ [0, 2], e, N ∈ [1, 7], the three FE models): no energy gain under the
//! energetic law, ΔT (P4) = the arm's kinetic-energy change, Δp1 = (r × P)_z, g_n⁺ ≥ 0,
//! e = 1 and μ = 0 conservative. It found the jammed stick of a straight link
//! (`impulse::process`, "Jam"). `tests/walls.rs`: a nearly rigid arm (1 kg end effector,
//! light very stiff link, 1e-3 kg m² hub, τ = 1 N m) against a wall with e = 0.5 — first
//! contact at the rigid closed form's time to 1e-7 s; intervals and impulses shrinking by
//! e' = (1 + e)a1²/(J W_nn) − 1 = 0.4971514 (the tip-mass-only closed form
//! e − (1 + e)(J_r + J_l)/J to 1e-7) to 2e-8; held 1.5 µs before the series' limit t∞
//! (bound 2 rest_speed/(a(1 − e')) = 2.9 µs), the wall's moment then −τ to 1e-6; the
//! flexible strike (`scenarios/wall-strike.toml`) for `linear` (DOP853, RADAU5), `paper`
//! and `stiffened`: trains of sub-impacts ending held, released, never a missed impact
//! (gap ≥ −1e-9 m at every sample), balances ≤ 1e-9 (DOP853) and 1e-6 (RADAU5); e = 1,
//! μ = 0 undamped: no energy lost at any impact (1e-13 of E). `tests/exact_contacts.rs`:
//! the exact propagation (`linear`, held phases on RADAU5) against DOP853 at rtol 1e-12 on
//! the strike, 0.3 s: the same 48 impacts, the first four at the same times to 2e-13 s and
//! impulses to 1e-11 relative, balances 3.7e-13 (energy) and 7.8e-15; a wall tangent to the
//! tip's circle 1e-9 m beyond it is passed, 1e-9 m inside it struck at the closed form's
//! time to 2e-13 s; over 24 random strikes (rotor, speed, tilted wall, e, μ, restitution
//! law, mesh, damping, joint friction) the same impact counts as DOP853 (1 to 54), the
//! first impacts 6e-15 s apart.

use super::equations::{ArmEquations, Model};
use super::settings::Wall;
use crate::impulse::{
    Contact, ImpulseError, ImpulseProblem, Process, RestitutionLaw, Tangential, impact_process,
};
use crate::model::ObjectInertia;

pub use super::settings::DEFAULT_REST_SPEED;
pub use super::stops::MIN_IMPACT_INTERVAL;

/// The driver's event index of the wall's gap g = n·(r − p) (falling: an impact).
pub const WALL_EVENT: usize = 6;
/// The driver's event index of the held tip's release: the wall's force λ falling
/// through 0.
pub const WALL_RELEASE_EVENT: usize = 7;

/// Gap below which the tip counts as touching the wall, m per m of the link length
/// (the located impact leaves it at rounding of the gap).
pub const CONTACT_GAP: f64 = 1e-12;

/// δ of the wall's event function g + c after the tip leaves the wall, m per m of the
/// link length: 16 ulps of the tip's position (`ArmSystem::rebase_wall_event`).
pub const EVENT_MARGIN: f64 = 16.0 * f64::EPSILON;

/// Shortest excursion from the wall that a rebound may predict, m per m of the link
/// length: 100 ulps of the tip's position (as `stops::MIN_REBOUND_EXCURSION`).
pub const MIN_GAP_EXCURSION: f64 = 100.0 * f64::EPSILON;

/// The tip's position and axes at (q1, q6) on a link of length l (m).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Tip {
    /// Tip position r, m (inertial).
    pub position: [f64; 2],
    /// e∥: the link's axis.
    pub axial: [f64; 2],
    /// e⊥: the transverse axis.
    pub transverse: [f64; 2],
    /// The link length l, m.
    pub length: f64,
    /// The tip deflection q6, m.
    pub deflection: f64,
}

fn dot(a: [f64; 2], b: [f64; 2]) -> f64 {
    a[0] * b[0] + a[1] * b[1]
}

impl Tip {
    /// The tip of a link of length `length` at hub angle q1 (rad) with tip deflection q6.
    pub fn new(length: f64, q1: f64, q6: f64) -> Self {
        let (s, c) = q1.sin_cos();
        let (axial, transverse) = ([c, s], [-s, c]);
        Tip {
            position: [
                length * c + q6 * transverse[0],
                length * s + q6 * transverse[1],
            ],
            axial,
            transverse,
            length,
            deflection: q6,
        }
    }

    /// The gap g = n·(r − p) to `wall`, m.
    pub fn gap(&self, wall: &Wall) -> f64 {
        dot(
            wall.normal,
            [
                self.position[0] - wall.point[0],
                self.position[1] - wall.point[1],
            ],
        )
    }

    /// (a1, a2): ġ = a1 q̇1 + a2 q̇6 (a1 = (r × n)_z m, a2 = n·e⊥).
    pub fn gap_jacobian(&self, wall: &Wall) -> (f64, f64) {
        let (na, nt) = (
            dot(wall.normal, self.axial),
            dot(wall.normal, self.transverse),
        );
        (self.length * nt - self.deflection * na, nt)
    }

    /// κ: g̈ = a1 q̈1 + a2 q̈6 + κ at rates (q̇1, q̇6), m/s².
    pub fn gap_curvature(&self, wall: &Wall, q1dot: f64, q6dot: f64) -> f64 {
        let (na, nt) = (
            dot(wall.normal, self.axial),
            dot(wall.normal, self.transverse),
        );
        -q1dot * q1dot * (self.length * na + self.deflection * nt) - 2.0 * q1dot * q6dot * na
    }

    /// The tip's velocity ṙ at rates (q̇1, q̇6), m/s.
    pub fn velocity(&self, q1dot: f64, q6dot: f64) -> [f64; 2] {
        let (e, t) = (self.axial, self.transverse);
        let along_t = self.length * q1dot + q6dot;
        let along_e = -self.deflection * q1dot;
        [
            along_e * e[0] + along_t * t[0],
            along_e * e[1] + along_t * t[1],
        ]
    }

    /// A vector's components along (e∥, e⊥).
    pub fn rotating(&self, v: [f64; 2]) -> [f64; 2] {
        [dot(v, self.axial), dot(v, self.transverse)]
    }
}

/// The contact frame of the impact process: (t_p, n_p) with n_p = −n, t_p = ẑ × n_p.
pub fn contact_frame(wall: &Wall) -> ([f64; 2], [f64; 2]) {
    let np = [-wall.normal[0], -wall.normal[1]];
    ([-np[1], np[0]], np)
}

/// One impact of the arm on a contact partner (a wall, the free object), solved (the
/// velocities not yet changed).
#[derive(Debug, Clone)]
pub struct WallImpact {
    /// The arm's velocity change Δv (paper's coordinates).
    pub velocity_change: Vec<f64>,
    /// The impulse P on the arm at the contact point, N s (inertial); the partner takes −P.
    pub tip_impulse: [f64; 2],
    /// Its moment about the joint (r_c × P)_z, N m s.
    pub moment: f64,
    /// The impact process (impulses on the partner in the contact frame, N s).
    pub process: Process,
    /// The contact mobility W in the contact frame (arm and partner), 1/kg.
    pub mobility: [[f64; 2]; 2],
}

/// Where and against what the arm strikes: the contact point r_c = r + s e∥ of the end
/// effector (`offset` s, m; 0 the tip), the contact normal n_p from the arm towards the
/// partner (inertial, unit), and the partner's isotropic mobility (1/kg; 0 for a wall)
/// and velocity at the contact (m/s, inertial).
#[derive(Debug, Clone, Copy)]
pub struct ContactPoint {
    /// s, m.
    pub offset: f64,
    /// n_p.
    pub normal: [f64; 2],
    /// The partner's mobility 1/m, 1/kg.
    pub partner_mobility: f64,
    /// The partner's velocity at the contact, m/s.
    pub partner_velocity: [f64; 2],
}

/// Solves the impact of the arm's contact point on a partner at (q, v) of the FE
/// equations `eq` with Coulomb's μ, restitution e and `law` — the module docs' process,
/// for a point of the end effector at offset s: its velocity in the rotating axes is
/// (−q6 q̇1, (l + s) q̇1 + q̇6) and a force there acts through
/// [`ArmEquations::contact_force_response`]; the partner's mobility adds to the
/// diagonal of W.
pub fn contact_impact(
    eq: &mut ArmEquations,
    contact: &ContactPoint,
    q: &[f64],
    v: &[f64],
    (mu, restitution, law): (f64, f64, RestitutionLaw),
) -> Result<WallImpact, ImpulseError> {
    let n = eq.dofs();
    let tip_index = eq.mesh().tip();
    let tip = Tip::new(eq.mesh().length, q[0], q[tip_index]);
    let s = contact.offset;
    // Responses to unit impulses along e∥ and e⊥ at r_c (hub free during the impact).
    let mut axial = vec![0.0; n];
    let mut transverse = vec![0.0; n];
    eq.contact_force_response(q, [1.0, 0.0], s, false, &mut axial);
    eq.contact_force_response(q, [0.0, 1.0], s, false, &mut transverse);
    // The contact point's velocity in the rotating axes: (−q6 q̇1, (l + s) q̇1 + q̇6).
    let lever = tip.length + s;
    let q6 = tip.deflection;
    let rows = |dv: &[f64]| [-q6 * dv[0], lever * dv[0] + dv[tip_index]];
    let (ca, ct) = (rows(&axial), rows(&transverse));
    // W_rot[i][j]: component i of the contact point's velocity per unit impulse along j.
    let w_rot = [[ca[0], ct[0]], [ca[1], ct[1]]];
    let np = contact.normal;
    let tp = [-np[1], np[0]];
    let frame = [tip.rotating(tp), tip.rotating(np)];
    let mut w = [[0.0; 2]; 2];
    for i in 0..2 {
        for j in 0..2 {
            let mut sum = 0.0;
            for a in 0..2 {
                for b in 0..2 {
                    sum += frame[i][a] * w_rot[a][b] * frame[j][b];
                }
            }
            w[i][j] = sum;
        }
        w[i][i] += contact.partner_mobility;
    }
    let sym = 0.5 * (w[0][1] + w[1][0]);
    w[0][1] = sym;
    w[1][0] = sym;
    let own = tip.velocity(v[0], v[tip_index]);
    let rc = [
        tip.position[0] + s * tip.axial[0],
        tip.position[1] + s * tip.axial[1],
    ];
    // r_c's velocity: ṙ + s q̇1 e⊥ (the face turns with the link's axes).
    let arm_velocity = [
        own[0] + s * v[0] * tip.transverse[0],
        own[1] + s * v[0] * tip.transverse[1],
    ];
    let rel = [
        contact.partner_velocity[0] - arm_velocity[0],
        contact.partner_velocity[1] - arm_velocity[1],
    ];
    let g0 = [dot(tp, rel), dot(np, rel)];
    let process = impact_process(w, g0, mu, restitution, law)?;
    let [lt, ln] = process.impulse;
    let p = [-(lt * tp[0] + ln * np[0]), -(lt * tp[1] + ln * np[1])];
    let pr = tip.rotating(p);
    let velocity_change: Vec<f64> = axial
        .iter()
        .zip(&transverse)
        .map(|(a, b)| pr[0] * a + pr[1] * b)
        .collect();
    let moment = rc[0] * p[1] - rc[1] * p[0];
    Ok(WallImpact {
        velocity_change,
        tip_impulse: p,
        moment,
        process,
        mobility: w,
    })
}

/// Solves the impact of the tip on `wall` at (q, v) of the FE equations `eq` with
/// restitution `restitution` (the wall's own, or 0 for a plastic impact): the module docs'
/// process ([`contact_impact`] at the tip with n_p = −n and a wall of no mobility).
pub fn wall_impact(
    eq: &mut ArmEquations,
    wall: &Wall,
    q: &[f64],
    v: &[f64],
    restitution: f64,
) -> Result<WallImpact, ImpulseError> {
    let contact = ContactPoint {
        offset: 0.0,
        normal: contact_frame(wall).1,
        partner_mobility: 0.0,
        partner_velocity: [0.0, 0.0],
    };
    contact_impact(
        eq,
        &contact,
        q,
        v,
        (wall.friction_coefficient, restitution, wall.restitution_law),
    )
}

/// A held unilateral contact of the end effector, as the driver keeps it (g = 0): its
/// gap rate ġ = a1 q̇1 + a2 q̇6 + (the partner's part), the rest κ of
/// g̈ = a1 q̈1 + a2 q̈6 + κ + (the partner's acceleration along the normal), the direction
/// of the contact force on the arm per unit λ (rotating components) at the face offset,
/// and the partner's mobility along the normal (λ's part of g̈ through the partner).
#[derive(Debug, Clone, Copy)]
pub struct Held {
    /// (a1 m, a2).
    pub jacobian: (f64, f64),
    /// κ, m/s².
    pub curvature: f64,
    /// The force on the arm per unit λ, along (e∥, e⊥).
    pub force: [f64; 2],
    /// s, m.
    pub offset: f64,
    /// The partner's mobility along the normal, 1/kg (0: a wall).
    pub partner_mobility: f64,
}

impl Held {
    /// The tip held on `wall` at (q, v) (module docs, "Persistent contact").
    pub fn wall(tip: &Tip, wall: &Wall, q1dot: f64, q6dot: f64) -> Self {
        Held {
            jacobian: tip.gap_jacobian(wall),
            curvature: tip.gap_curvature(wall, q1dot, q6dot),
            force: tip.rotating(wall.normal),
            offset: 0.0,
            partner_mobility: 0.0,
        }
    }
}

/// The contact force λ (N) that keeps a held contact (g̈ = 0) at q, given the arm's
/// accelerations `acc` without it (changed in place to include it), with the hub
/// `locked` (q̈1 prescribed): Lagrange's equations M q̈ = f + λ Jᵀf̂ give q̈ = a_f + λ b,
/// b = M⁻¹Jᵀf̂, and g̈ = 0 gives λ = −(a1 a_f,0 + a2 a_f,tip + κ)/(a1 b₀ + a2 b_tip + 1/m)
/// (1/m the partner's share). Returns (λ, the change of the hub torque N m); (0, 0) when
/// the contact has no mobility along its normal. `scratch` has the coordinates' length.
pub fn hold(
    eq: &mut ArmEquations,
    held: &Held,
    q: &[f64],
    acc: &mut [f64],
    locked: bool,
    scratch: &mut [f64],
) -> (f64, f64) {
    let tip_index = eq.mesh().tip();
    let (a1, a2) = held.jacobian;
    let hub = eq.contact_force_response(q, held.force, held.offset, locked, scratch);
    let mobility = a1 * scratch[0] + a2 * scratch[tip_index] + held.partner_mobility;
    let free = a1 * acc[0] + a2 * acc[tip_index] + held.curvature;
    // No mobility along n (a locked hub and a wall normal along the link): the link
    // cannot move into the wall, and no force is needed.
    let scale = a1.abs() * scratch[0].abs() + a2.abs() * scratch[tip_index].abs();
    if mobility <= 1e-12 * (scale + held.partner_mobility) || mobility <= 0.0 {
        return (0.0, 0.0);
    }
    let lambda = -free / mobility;
    for (a, b) in acc.iter_mut().zip(scratch.iter()) {
        *a += lambda * b;
    }
    (lambda, lambda * hub)
}

/// The wall's normal force λ (N) that keeps the tip on `wall` (g̈ = 0) at (q, v), given the
/// accelerations `acc` without it (changed in place to include it), with the hub
/// `locked` (q̈1 prescribed): (λ, its moment λ a1 about the joint N m, the change of the
/// hub torque N m, the wall's power λ ġ W). `scratch` has the coordinates' length.
pub fn holding_force(
    eq: &mut ArmEquations,
    wall: &Wall,
    q: &[f64],
    v: &[f64],
    acc: &mut [f64],
    locked: bool,
    scratch: &mut [f64],
) -> (f64, f64, f64, f64) {
    let tip_index = eq.mesh().tip();
    let tip = Tip::new(eq.mesh().length, q[0], q[tip_index]);
    let held = Held::wall(&tip, wall, v[0], v[tip_index]);
    let (lambda, hub) = hold(eq, &held, q, acc, locked, scratch);
    let (a1, a2) = held.jacobian;
    let rate = a1 * v[0] + a2 * v[tip_index];
    (lambda, lambda * a1, hub, lambda * rate)
}

/// The collision's tangential law as the impact process takes it in the finite motion's
/// later impacts (μ, restitution law): frictionless as μ = 0, Coulomb as given, stick as
/// Newton's law with μ = 10⁶ (above every sticking threshold: the process then equals
/// stick, `impulse::process`, "Limits").
pub fn contact_law(tangential: Tangential) -> (f64, RestitutionLaw) {
    match tangential {
        Tangential::Frictionless => (0.0, RestitutionLaw::Energetic),
        Tangential::Stick => (1e6, RestitutionLaw::Newton),
        Tangential::Coulomb {
            friction_coefficient,
            law,
        } => (friction_coefficient, law),
    }
}

/// The wall a collision with a fixed object (`object.fixed = true`) leaves for the
/// finite motion (the FE models): the line through the tip's position at the event with
/// normal −e⊥(q1) — the side the collision's normal n = e⊥ (`impulse`, the object on +n)
/// sends the tip back to — and the event's contact law: its restitution; frictionless as
/// μ = 0, Coulomb as given, stick as Newton's law with μ = 10⁶ (above every sticking
/// threshold: the process then equals stick, `impulse::process`, "Limits"). So the tip's
/// later returns onto the object are impacts on it, not passages through it. None for any
/// other event, or the cable (walls are not available for it). The scenario reader sets it
/// as `FiniteMotion::wall` (a scenario with its own `[[stop]] kind = "wall"` as well is
/// refused: one wall per scenario).
pub fn fixed_object_wall(problem: &ImpulseProblem, model: Model) -> Option<Wall> {
    let Contact::Collision {
        restitution,
        tangential,
    } = problem.event.contact
    else {
        return None;
    };
    if problem.object.inertia != ObjectInertia::Fixed || model == Model::GeometricallyExact {
        return None;
    }
    let l = problem.arm.length;
    let tip = Tip::new(
        l,
        problem.state.joint_angle,
        problem.state.deflection.eval(l),
    );
    let (friction_coefficient, restitution_law) = contact_law(tangential);
    Some(Wall {
        point: tip.position,
        normal: [-tip.transverse[0], -tip.transverse[1]],
        restitution,
        friction_coefficient,
        restitution_law,
        rest_speed: DEFAULT_REST_SPEED,
    })
}

#[cfg(test)]
pub(crate) mod tests {
    use super::*;
    use crate::dynamics::{Hub, Model};
    use crate::impulse::RestitutionLaw;
    use crate::model::Arm;
    use proptest::prelude::*;

    fn wall(normal: [f64; 2], mu: f64, e: f64, law: RestitutionLaw) -> Wall {
        let m = normal[0].hypot(normal[1]);
        Wall {
            point: [0.0, 0.0],
            normal: [normal[0] / m, normal[1] / m],
            restitution: e,
            friction_coefficient: mu,
            restitution_law: law,
            rest_speed: DEFAULT_REST_SPEED,
        }
    }

    #[test]
    fn gap_rates_match_central_differences_along_a_motion() {
        let w = wall([0.3, -1.0], 0.0, 1.0, RestitutionLaw::Energetic);
        // q1(t) = 0.4 + 1.3 t − 0.8 t², q6(t) = 0.02 sin(5t)
        let at = |t: f64| Tip::new(1.2, 0.4 + 1.3 * t - 0.8 * t * t, 0.02 * (5.0 * t).sin());
        let t: f64 = 0.3;
        let (q1d, q1dd) = (1.3 - 1.6 * t, -1.6);
        let (q6d, q6dd) = (0.1 * (5.0f64 * t).cos(), -0.5 * (5.0f64 * t).sin());
        let h = 1e-4;
        let (gp, g0, gm) = (at(t + h).gap(&w), at(t).gap(&w), at(t - h).gap(&w));
        let tip = at(t);
        let (a1, a2) = tip.gap_jacobian(&w);
        let rate = a1 * q1d + a2 * q6d;
        let acc = a1 * q1dd + a2 * q6dd + tip.gap_curvature(&w, q1d, q6d);
        assert!((rate - (gp - gm) / (2.0 * h)).abs() < 1e-8, "{rate}");
        assert!((acc - (gp - 2.0 * g0 + gm) / (h * h)).abs() < 1e-5, "{acc}");
        let v = tip.velocity(q1d, q6d);
        assert!((dot(w.normal, v) - rate).abs() < 1e-15);
    }

    /// A state of the paper's arm on `n_el` elements from six numbers in [−1, 1]: q1 and
    /// centimetre deflections, rates of order 1.
    pub(crate) fn arm_state(
        model: Model,
        values: &[f64],
        n_el: usize,
    ) -> (ArmEquations, Vec<f64>, Vec<f64>) {
        let arm = Arm::paper();
        let eq = ArmEquations::new(&arm, arm.tip_mass, n_el, model, None).unwrap();
        let n = eq.dofs();
        let mut q: Vec<f64> = (0..n).map(|i| 1e-2 * values[i % values.len()]).collect();
        let v: Vec<f64> = (0..n).map(|i| values[(i + 2) % values.len()]).collect();
        q[0] = 0.7 * values[0];
        (eq, q, v)
    }

    proptest! {
        #![proptest_config(ProptestConfig::with_cases(256))]
        /// Over random states, walls, μ, e, N and models: the energetic law never gains
        /// energy; the process's ΔT (P4) is the arm's kinetic-energy change from its mass
        /// matrix; the angular momentum about the joint changes by (r × P)_z; the normal
        /// relative velocity ends separating (g_n⁺ ≥ 0); e = 1, μ = 0 conserves energy.
        #[test]
        fn wall_impacts_obey_the_process_and_the_balances(
            values in proptest::collection::vec(-1.0f64..1.0, 6),
            angle in 0.0f64..std::f64::consts::TAU,
            mu in 0.0f64..2.0,
            e in 0.0f64..=1.0,
            n_el in 1usize..8,
            model in prop_oneof![Just(Model::Linear), Just(Model::Paper), Just(Model::Stiffened)],
        ) {
            let (mut eq, q, v) = arm_state(model, &values, n_el);
            // (`stiffened` at centimetre deflections can leave its range of validity: an
            // indefinite mass matrix, refused by the driver's warning; not an impact.)
            prop_assume!(eq.hub_inertia_ratio(&q) > 0.5);
            let tip = Tip::new(eq.mesh().length, q[0], q[eq.mesh().tip()]);
            let rdot = tip.velocity(v[0], v[eq.mesh().tip()]);
            // A normal the tip approaches: against its velocity, turned by up to ±80°.
            let speed = rdot[0].hypot(rdot[1]);
            prop_assume!(speed > 1e-3);
            let turn = (angle.sin()) * 80f64.to_radians();
            let (s, c) = turn.sin_cos();
            let back = [-rdot[0] / speed, -rdot[1] / speed];
            let normal = [c * back[0] - s * back[1], s * back[0] + c * back[1]];
            for (mu, e, law) in [
                (mu, e, RestitutionLaw::Energetic),
                (0.0, 1.0, RestitutionLaw::Energetic),
                (0.0, 1.0, RestitutionLaw::Newton),
            ] {
                let w = wall(normal, mu, e, law);
                let impact = match wall_impact(&mut eq, &w, &q, &v, e) {
                    Ok(i) => i,
                    // A straight link (q6 = 0) has no axial mobility (W of rank one): with
                    // enough friction on an inclined wall the tip jams and the process
                    // never ends; with q6 ≠ 0, det W > 0 and it always ends.
                    Err(ImpulseError::Inconsistent(_)) => {
                        prop_assert!(q[eq.mesh().tip()].abs() < 1e-300);
                        continue;
                    }
                    Err(err) => return Err(TestCaseError::fail(err.to_string())),
                };
                let v1: Vec<f64> = v.iter().zip(&impact.velocity_change).map(|(a, b)| a + b).collect();
                let (t0, t1) = (eq.kinetic_energy(&q, &v), eq.kinetic_energy(&q, &v1));
                // Rounding scale: the terms of (P4), which near a jam (q6 → 0) carry an
                // axial impulse ∝ 1/q6 far above the energy's own size.
                let [lt, ln] = impact.process.impulse;
                let tol = 1e-12 * (t0 + (lt.abs() + ln.abs()) * speed);
                prop_assert!((t1 - t0 - impact.process.energy_change).abs() <= tol,
                    "ΔT {} against the process's {}", t1 - t0, impact.process.energy_change);
                prop_assert!(t1 <= t0 + tol, "energy gained: {} > {}", t1, t0);
                if mu.abs() < 1e-300 && (e - 1.0).abs() < 1e-300 {
                    prop_assert!((t1 - t0).abs() <= tol);
                }
                let (h0, h1) = (eq.angular_momentum(&q, &v), eq.angular_momentum(&q, &v1));
                prop_assert!((h1 - h0 - impact.moment).abs() <= 1e-11 * (h0.abs() + impact.moment.abs()));
                let after = Tip::new(eq.mesh().length, q[0], q[eq.mesh().tip()])
                    .velocity(v1[0], v1[eq.mesh().tip()]);
                prop_assert!(dot(w.normal, after) >= -1e-12 * speed);
                prop_assert!(impact.process.impulse[1] >= 0.0);
            }
        }
    }

    #[test]
    fn the_holding_force_keeps_the_gap_acceleration_at_zero() {
        for model in [Model::Linear, Model::Paper, Model::Stiffened] {
            let (mut eq, q, v) = arm_state(model, &[0.3, -0.5, 0.8, 0.1, -0.9, 0.4], 4);
            let n = eq.dofs();
            let w = wall([0.2, -1.0], 0.0, 0.5, RestitutionLaw::Energetic);
            let tip_index = eq.mesh().tip();
            for locked in [false, true] {
                let mut acc = vec![0.0; n];
                let hub = if locked {
                    Hub::Acceleration(0.0)
                } else {
                    Hub::Torque(0.3)
                };
                let r = eq.accelerations(&q, &v, hub, &mut acc);
                let mut scratch = vec![0.0; n];
                let (lambda, moment, dtorque, _) =
                    holding_force(&mut eq, &w, &q, &v, &mut acc, locked, &mut scratch);
                let tip = Tip::new(eq.mesh().length, q[0], q[tip_index]);
                let (a1, a2) = tip.gap_jacobian(&w);
                let g2 =
                    a1 * acc[0] + a2 * acc[tip_index] + tip.gap_curvature(&w, v[0], v[tip_index]);
                assert!(lambda != 0.0);
                assert!(
                    g2.abs() < 1e-10 * lambda.abs().max(1.0),
                    "{model:?} {locked}: {g2}"
                );
                assert!((moment - lambda * a1).abs() <= 1e-15 * moment.abs());
                if locked {
                    assert!(acc[0].abs() < 1e-300);
                    // The same state with the holding torque given: the same accelerations.
                    let torque = r.torque + dtorque;
                    let mut free = vec![0.0; n];
                    eq.accelerations(&q, &v, Hub::Torque(torque), &mut free);
                    let mut s2 = vec![0.0; n];
                    holding_force(&mut eq, &w, &q, &v, &mut free, false, &mut s2);
                    assert!(free[0].abs() < 1e-9, "{model:?}: q̈1 = {}", free[0]);
                } else {
                    assert!(dtorque.abs() < 1e-300);
                }
            }
        }
    }
}
