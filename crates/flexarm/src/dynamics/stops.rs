//! Hard stops of the hub angle (`[[stop]] kind = "joint"`): unilateral constraints on q1,
//! their impacts, and persistent contact.
//!
//! # Gap functions and events
//! A stop [`JointStop`] bounds the hub angle: g_max = θ_max − q1 ≥ 0 and g_min = q1 − θ_min
//! ≥ 0. An *impact* is an event where a gap reaches 0 with the hub moving into the stop
//! (g falling). The driver ([`super::simulate()`]) locates it as it locates the Karnopp
//! band entry: with the integrators on their dense output (event indices
//! [`GAP_MAX_EVENT`], [`GAP_MIN_EVENT`], Brent's method to machine precision), with the
//! exact propagator as the first root of the affine functional q1(τ) of the closed form
//! (the hub row of the modal basis, plus the quadrature terms of a cyclic rigid
//! coordinate, `dynamics::exact`). Brent's method returns the far side of the root, so
//! at the located impact q1 is at the stop to rounding (within it by at most ~1e-14 rad).
//! For the integrators the gap's event function is therefore g + c, with c = δ − g reset
//! where the hub leaves a stop (δ = 16 ulps of the bound; `ArmSystem::rebase_stop_events`,
//! as for the walls, `dynamics::walls`): a rebound that returns within the next step
//! would otherwise start and end that step below 0 and not be seen (measured: the
//! paper's arm under 0.5 N m into a stop passed it by 0.67 rad with DOP853;
//! `tests/joint_stops.rs`, the quick-return test).
//!
//! # The impact (Lagrange's impulsive equations)
//! The stop acts on the joint coordinate only: its impulse ι is an angular impulse about
//! the joint, generalized force ι e₁ on q = (q1, …) (e₁ the unit vector of q1; for the
//! geometrically exact cable, of its hub coordinate). Integrating Lagrange's equations
//! over the vanishing impact time, the configuration is unchanged and every finite force
//! (elastic, damping, friction, motor) contributes nothing, so
//!
//!   M(q) Δq̇ = ι e₁,   hence   Δq̇ = ι M⁻¹ e₁,   Δq̇1 = ι (M⁻¹)₁₁.
//!
//! Newton's law on the hub rate, q̇1⁺ = −e q̇1⁻ (e ∈ [0, 1], `restitution`), gives
//!
//!   ι = −(1 + e) q̇1⁻ / (M⁻¹)₁₁.
//!
//! The kinetic energy changes by ΔT = Δq̇ᵀM q̇⁻ + ½ Δq̇ᵀMΔq̇ = ι q̇1⁻ + ½ ι Δq̇1 =
//! ι (q̇1⁻ + q̇1⁺)/2 = ((q̇1⁺)² − (q̇1⁻)²)/(2 (M⁻¹)₁₁), so the energy lost is
//!
//!   E_lost = ½ (1 − e²) (q̇1⁻)² / (M⁻¹)₁₁ ≥ 0,
//!
//! zero for e = 1. The velocity change is the one of the Karnopp stick reset (which
//! brings q̇1 to 0 with a friction impulse): both are the driver's `reset_hub` to a target
//! rate — 0 for the reset, −e q̇1⁻ here — through `ArmEquations::hub_velocity_reset` (the
//! FE models: M⁻¹e₁ from the banded factor, with the nonlinear models' configuration-
//! dependent hub term) or `CableEquations::hub_velocity_reset` (the cable's M⁻¹e₁). The
//! driver books ι into the angular impulse A and ΔT into the work W, so the balances
//! H − A = H(0) and E − W = E(0) keep closing across impacts.
//!
//! For the FE models in the paper's coordinates, M = [[J_r + J_l, cᵀ], [c, M_w]], so
//! (M⁻¹)₁₁ = 1/(J_r + J_l − cᵀM_w⁻¹c) and the link's relative velocities change by
//! Δḋ = −M_w⁻¹c Δq̇1: its absolute velocity changes by (x − Px) Δq̇1, where Px = M_w⁻¹c is
//! the kinetic-energy projection of the rigid rotation x onto the clamped space
//! (d(0) = d'(0) = 0). The clamped space cannot hold x (its root slope is 1), and
//! J_l − cᵀM_w⁻¹c = ‖x − Px‖²_M, so
//!
//!   (M⁻¹)₁₁ = 1/(J_r + ‖x − Px‖²_M):
//!
//! the hub's own inertia plus the share of the root element that turns with it, which
//! vanishes as the mesh is refined (the continuous beam: a hub impulse moves the hub only).
//! For one element without tip mass ‖x − Px‖²_M = J_l/100 exactly (the projection of x on
//! the end node's value and slope, 3ξ² − 2ξ³ and ξ³ − ξ², in L²); measured on the
//! one-element `linear` arm of the tests: (M⁻¹)₁₁ J_r = 1 − 1.3e-9 = 1 − (J_l/J_r)/100.
//! A stop on the hub stops the hub;
//! the link keeps moving and its elastic clamp brings the hub back onto the stop — the
//! train of sub-impacts on a flexible arm. The rigid-arm limit (the whole arm rebounds
//! with e) is therefore the limit of a hub inertia much larger than the link's
//! (`tests/joint_stops.rs`).
//!
//! # Persistent contact (Zeno)
//! With e < 1 under a torque pushing into the stop, the impacts accumulate: for a rigid
//! arm with hub torque τ and inertia J the interval after an impact at rate v is 2 e v J/τ,
//! and the next rate is e v, so the intervals shrink geometrically (t_{k+1} − t_k =
//! e (t_k − t_{k−1})) and an infinity of impacts ends at the finite accumulation time
//! t∞ = t_k + (t_k − t_{k−1}) e/(1 − e). As robust hybrid simulators do, the driver ends
//! the series: an impact is taken as *plastic* (target rate 0 instead of −e q̇1⁻, regime
//! "held" in the summary) when
//!
//! * the rebound rate e|q̇1⁻| would be below `stop.rest_rate` — by default the Karnopp
//!   band `friction.stick_band` when the joint has friction (inside it the joint would
//!   be stuck by friction anyway, so a smaller `rest_rate` is refused by name), else
//!   [`DEFAULT_REST_RATE`] (1e-6 rad/s): for the rigid arm the time left to t∞ is then
//!   below 2 J rest_rate/(τ(1 − e)), or
//! * the predicted next impact interval 2|q̇1⁺|/|q̈1⁺| (the hub decelerated by its
//!   acceleration just after the rebound, when that points into the stop) is below
//!   [`MIN_IMPACT_INTERVAL`] (1e-9 s, 10⁴ times the events' quiet window after a restart:
//!   an impact sooner than that could not be located), or
//! * the predicted excursion (q̇1⁺)²/(2|q̈1⁺|) is below [`MIN_REBOUND_EXCURSION`] (100 ulps
//!   of the angle): found necessary with a rest rate of 1e-12 rad/s on the rigid arm, whose
//!   flexible link then kept the hub chattering on the stop at a steady 1.3e-8 s interval,
//!   each rebound moving it by ~1e-16 rad — the rounding of q1, where no gap can be
//!   located —
//!
//! and the joint is then *held* at the stop if the stop's reaction is compressive. Held
//! ([`mod@super::simulate`]'s joint mode `Held`) is the stuck Karnopp mode with the stop as
//! the holding agent: q1 fixed, q̇1 = 0, `Hub::Acceleration(0)`, and the reaction torque
//! R = τ_hold − τ_motor (the whole holding torque less the motor's; the stop carries it,
//! friction none: with both present the split is statically indeterminate, and the
//! held constraint has priority). R ≤ 0 at the upper stop (it pushes the hub back),
//! R ≥ 0 at the lower one; the *release* is the event σR = 0 rising (σ = +1 upper, −1
//! lower; [`RELEASE_EVENT`]), located like the breakaway of a stuck joint. On release the
//! joint is at rest with R = 0: with friction it is stuck by friction (holding torque 0
//! < τ_s) and the Karnopp logic resumes (a later breakaway *into* the stop holds it again
//! at once); without friction it turns freely away from the stop.
//!
//! A plastic impact whose reaction would already pull (the link swinging away) leaves
//! the joint at rest at the stop and free to leave it: regime "rebound" with rate 0.
//!
//! # What was measured
//! `tests/joint_stops.rs`:
//! * *Rigid limit.* A 1 kg m² hub with a light, very stiff link (ρA = 1e-6 kg/m, EI ×1e6,
//!   one element, β = 1 µs), 1 N m into a stop at 0.1 rad, e = 0.5, exact propagator: the
//!   interval ratios are e' = e − (1 + e)J_link/J (the hub-only impulse above; e − e' =
//!   1.9e-7 is resolved) to 1.9e-9, the impact times within 6.8e-9 s of the closed form;
//!   18 rebounds, then a plastic impact 3.4e-6 s before the series' limit t∞ (bounded by
//!   2 J rest_rate/(τ(1 − e')) = 4e-6 s); held, the stop's reaction is −τ to 1e-9 N m;
//!   balances 4.6e-15 (energy) and 2.5e-16 (momentum).
//! * *e = 1*: the flexible paper arm (no friction, no damping) strikes a stop 656 times in
//!   0.3 s, each impact conserving the energy to 1e-14 of it, the balances at 2e-12.
//! * *Exact against DOP853* (rtol 1e-12) on the paper's capture against a stop
//!   (friction, damping, e = 0.3, 2 s; the rigid coordinate cyclic with viscous decay,
//!   so the gap carries φ terms): the same 5 impacts and 22 events, impact times within
//!   2.2e-14 s, impulses 7.8e-15 N m s, final angle 1.9e-14 rad.
//! * Every model ends held or separated: `linear` (exact, DOP853), `stiffened` (RADAU5),
//!   `geometrically_exact` (RADAU5); with 10 N m into the stop the hub is held from
//!   0.517 s and J_r q̈1 = τ_motor + R + M(0) = 0 holds to 1e-9 N m at every sample.
//! * The property test below: over random states, e and the four models, q̇1⁺ = −e q̇1⁻
//!   bit for bit, no energy gain, the loss ½(1 − e²)(q̇1⁻)²/(M⁻¹)₁₁ to 1e-9 and Δp1 = ι.

use serde::Serialize;

pub use super::settings::{DEFAULT_REST_RATE, JointStop};

/// The driver's event index of the upper gap g = θ_max − q1 (falling: an impact).
pub const GAP_MAX_EVENT: usize = 3;
/// The driver's event index of the lower gap g = q1 − θ_min (falling: an impact).
pub const GAP_MIN_EVENT: usize = 4;
/// The driver's event index of a held joint's release, σR (rising).
pub const RELEASE_EVENT: usize = 5;

/// Shortest predicted interval to the next impact that the driver resolves, s: a rebound
/// whose predicted return is sooner is taken as plastic (module docs, "Persistent
/// contact"). 10⁴ times the quiet window after a restart (about 1e-13 s up to t = 10 s)
/// in which the event machinery cannot locate a new crossing.
pub const MIN_IMPACT_INTERVAL: f64 = 1e-9;

/// Shortest excursion from the stop that a rebound may predict, rad per rad of the bound
/// (floored at 1 rad): 100 ulps of the angle, 100 ε max(1, |θ|). A rebound whose
/// predicted excursion (q̇1⁺)²/(2|q̈1⁺|) is smaller moves the hub by a few roundings of
/// q1, where the gap's zero cannot be located: it is taken as plastic (module docs).
pub const MIN_REBOUND_EXCURSION: f64 = 100.0 * f64::EPSILON;

/// Largest number of impacts in one run before it is declared chattering (a failure).
pub const MAX_IMPACTS: usize = 100_000;

/// Gap below which the hub counts as in contact with a stop, rad (the located impact
/// leaves it within rounding of the bound; a stuck or held joint keeps that angle).
pub const CONTACT_GAP: f64 = 1e-12;

/// Which bound of a [`JointStop`].
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
pub enum StopSide {
    /// The upper bound `max_angle`.
    Max,
    /// The lower bound `min_angle`.
    Min,
}

impl StopSide {
    /// σ: the direction of q1 into the stop (+1 upper, −1 lower).
    pub fn sign(self) -> f64 {
        match self {
            StopSide::Max => 1.0,
            StopSide::Min => -1.0,
        }
    }

    /// The contact partner's name in `summary.json`.
    pub fn partner(self) -> &'static str {
        match self {
            StopSide::Max => "joint_max",
            StopSide::Min => "joint_min",
        }
    }
}

impl JointStop {
    /// The bound on `side`, rad (None when that side is open).
    pub fn bound(&self, side: StopSide) -> Option<f64> {
        match side {
            StopSide::Max => self.max_angle,
            StopSide::Min => self.min_angle,
        }
    }

    /// The gap on `side` at hub angle q1, rad: θ_max − q1 or q1 − θ_min (None: open side).
    pub fn gap(&self, side: StopSide, q1: f64) -> Option<f64> {
        self.bound(side).map(|b| side.sign() * (b - q1))
    }

    /// The side whose gap is closed (≤ [`CONTACT_GAP`]) at q1, if any.
    pub fn in_contact(&self, q1: f64) -> Option<StopSide> {
        [StopSide::Max, StopSide::Min]
            .into_iter()
            .find(|&s| self.gap(s, q1).is_some_and(|g| g <= CONTACT_GAP))
    }
}

/// Newton's law on the hub rate: q̇1⁺ = −e q̇1⁻.
pub fn rebound_rate(restitution: f64, rate_before: f64) -> f64 {
    -restitution * rate_before
}

/// The stop impulse ι = (q̇1⁺ − q̇1⁻)/(M⁻¹)₁₁ = −(1 + e) q̇1⁻/(M⁻¹)₁₁, N m s, given the hub
/// mobility (M⁻¹)₁₁ (1/(kg m²)).
pub fn stop_impulse(restitution: f64, rate_before: f64, mobility: f64) -> f64 {
    -(1.0 + restitution) * rate_before / mobility
}

/// The energy an impact dissipates, ½(1 − e²)(q̇1⁻)²/(M⁻¹)₁₁, J.
pub fn energy_lost(restitution: f64, rate_before: f64, mobility: f64) -> f64 {
    0.5 * (1.0 - restitution * restitution) * rate_before * rate_before / mobility
}

/// How an impact ended.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum ImpactRegime {
    /// The hub rebounded with q̇1⁺ = −e q̇1⁻ (or left the stop at rest after a plastic
    /// impact whose reaction would pull).
    Rebound,
    /// Plastic: the last impact of an accumulating series, after which the joint is held
    /// at the stop, or the tip on the wall (persistent contact).
    Held,
    /// A wall impact whose contact slid in one direction throughout.
    Slip,
    /// A wall impact whose contact stuck before its end.
    Stick,
    /// A wall impact whose slip stopped and reversed.
    Reversal,
}

/// One impact of the finite motion (`summary.json` `impacts`).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Impact {
    /// Time of the impact, s.
    pub time: f64,
    /// The contact partner: "joint_max", "joint_min" or "wall".
    pub partner: &'static str,
    /// The stop impulse ι (angular, about the joint), N m s; for a wall the normal impulse
    /// Λ_n ≥ 0 on the tip, N s.
    pub normal_impulse: f64,
    /// Tangential impulse, N s: 0 for a joint stop; for a wall Λ_t along t_p = ẑ × (−n)
    /// on the wall (the tip takes −Λ_t t_p).
    pub tangential_impulse: f64,
    /// Kinetic energy dissipated, J (≥ 0).
    pub energy_lost: f64,
    /// "rebound" or "held" (joint stops); "slip", "stick", "reversal" or "held" (walls).
    pub regime: ImpactRegime,
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::dynamics::cable::{CableEquations, CableOptions};
    use crate::dynamics::simulate::{ArmSystem, Joint, reset_hub};
    use crate::dynamics::{ArmEquations, HubMotion, Model};
    use crate::model::Arm;
    use proptest::prelude::*;

    /// The paper's arm with `model` on 4 elements (the cable for `geometrically_exact`),
    /// and the state y = (q, v, W, A) built from `values` (deflections scaled to mm, rates
    /// to m/s), the hub rate `rate`.
    fn arm_state(model: Model, values: &[f64], rate: f64) -> (ArmSystem, Vec<f64>) {
        let arm = Arm::paper();
        let eq = ArmEquations::new(&arm, arm.tip_mass, 4, model, None).unwrap();
        let mut sys = ArmSystem::new(eq, None, None, HubMotion::Free, Joint::Free);
        let n0 = sys.n;
        let mut q: Vec<f64> = (0..n0).map(|i| 1e-3 * values[i % values.len()]).collect();
        let mut v: Vec<f64> = (0..n0).map(|i| values[(i + 3) % values.len()]).collect();
        q[0] = 0.3;
        v[0] = rate;
        if model == Model::GeometricallyExact {
            let cable =
                CableEquations::new(&arm, arm.tip_mass, 4, CableOptions::default()).unwrap();
            let (p, pv) = cable.state_from_linear(&q, &v).unwrap();
            sys = sys.with_cable(cable);
            (q, v) = (p, pv);
        }
        let n = sys.n;
        let mut y = vec![0.0; 2 * n + 2];
        y[..n].copy_from_slice(&q);
        y[n..2 * n].copy_from_slice(&v);
        (sys, y)
    }

    proptest! {
        #![proptest_config(ProptestConfig::with_cases(64))]
        /// Over random pre-impact states and e ∈ [0, 1], for each model: the impact never
        /// increases the kinetic energy, sets q̇1⁺ = −e q̇1⁻ exactly, dissipates
        /// ½(1 − e²)(q̇1⁻)²/(M⁻¹)₁₁ (the mobility measured as Δq̇1/ι), changes p1 by ι,
        /// and books ΔT into W and ι into A.
        #[test]
        fn impacts_never_gain_energy_and_obey_newtons_law(
            values in proptest::collection::vec(-1.0f64..1.0, 5),
            rate in prop_oneof![-5.0f64..-1e-3, 1e-3f64..5.0],
            e in 0.0f64..=1.0,
            model in prop_oneof![
                Just(Model::Linear),
                Just(Model::Paper),
                Just(Model::Stiffened),
                Just(Model::GeometricallyExact),
            ],
        ) {
            let (mut sys, mut y) = arm_state(model, &values, rate);
            let n = sys.n;
            let before = sys.kinetic_energy(&y[..n], &y[n..2 * n]);
            let h_before = sys.angular_momentum(&y[..n], &y[n..2 * n]);
            let target = rebound_rate(e, rate);
            let (impulse, de) = reset_hub(&mut sys, &mut y, target);
            let after = sys.kinetic_energy(&y[..n], &y[n..2 * n]);
            let h_after = sys.angular_momentum(&y[..n], &y[n..2 * n]);
            prop_assert_eq!(sys.joint_rate(&y).to_bits(), (-e * rate).to_bits());
            let tol = 64.0 * f64::EPSILON * before;
            prop_assert!(after <= before + tol, "{} > {}", after, before);
            prop_assert!((de - (after - before)).abs() <= tol);
            prop_assert_eq!(y[2 * n].to_bits(), de.to_bits());
            prop_assert_eq!(y[2 * n + 1].to_bits(), impulse.to_bits());
            let mobility = (target - rate) / impulse;
            prop_assert!(mobility > 0.0);
            prop_assert!(
                (impulse - stop_impulse(e, rate, mobility)).abs() <= 1e-12 * impulse.abs()
            );
            let lost = energy_lost(e, rate, mobility);
            prop_assert!(
                (before - after - lost).abs() <= 1e-9 * lost + tol,
                "lost {} against {}", before - after, lost
            );
            prop_assert!(
                (h_after - h_before - impulse).abs() <= 1e-9 * impulse.abs().max(h_before.abs())
            );
        }
    }

    #[test]
    fn gaps_and_contact() {
        let s = JointStop {
            min_angle: Some(-1.0),
            max_angle: Some(0.5),
            restitution: 0.3,
            rest_rate: 1e-6,
        };
        assert_eq!(s.gap(StopSide::Max, 0.25), Some(0.25));
        assert_eq!(s.gap(StopSide::Min, 0.25), Some(1.25));
        assert_eq!(s.in_contact(0.5), Some(StopSide::Max));
        assert_eq!(s.in_contact(-1.0 - 1e-15), Some(StopSide::Min));
        assert_eq!(s.in_contact(0.0), None);
        let open = JointStop {
            min_angle: None,
            ..s
        };
        assert_eq!(open.gap(StopSide::Min, -5.0), None);
    }

    #[test]
    fn impulse_and_energy_follow_newtons_law() {
        // A lone hub of inertia J: (M⁻¹)₁₁ = 1/J, ΔT = ½J((q̇1⁺)² − (q̇1⁻)²).
        let (j, v, e) = (2.0, 3.0, 0.4);
        let i = stop_impulse(e, v, 1.0 / j);
        let after = v + i / j;
        assert!((after - rebound_rate(e, v)).abs() < 4.0 * f64::EPSILON * v);
        let lost = 0.5 * j * (v * v - after * after);
        assert!((lost - energy_lost(e, v, 1.0 / j)).abs() < 8.0 * f64::EPSILON * lost);
        assert!(energy_lost(1.0, v, 1.0 / j).abs() < 1e-15);
    }
}
