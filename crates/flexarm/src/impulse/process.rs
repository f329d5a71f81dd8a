//! Coulomb friction in the collision: the impact resolved as a process in the normal
//! impulse (Routh 1905; Keller, J. Appl. Mech. 53 (1986) 1–4; Stronge, *Impact
//! Mechanics*, Cambridge University Press, 2000, Chs. 4–5), in closed form.
//!
//! # The process (derived here)
//!
//! Work in the rotating contact frame (t, n) = (e_x, e_y) of the [module docs](super),
//! with the relative velocity g = v_ob − v_tip (object minus tip) and the contact
//! impulse Λ = (Λ_t, Λ_n) on the object (−Λ on the tip). The configuration is frozen
//! during the event, so the velocity changes are linear in the impulse with a
//! *constant* contact mobility W (symmetric, positive semi-definite):
//!
//!   dg = W dΛ,   W = W_arm + (1/m_ob) I,                                  (P1)
//!
//! since the object gains dΛ/m_ob and the tip −W_arm dΛ. W_arm is the arm's tip
//! mobility: diag(q6²/D, 1/m_e) for the continuous beam (the tip rows of Eqs. 20
//! and 22, derived in the module docs) and G M⁻¹ Gᵀ for the FE model ([`super::fe`]),
//! full 2×2 when q6 ≠ 0. A fixed object contributes nothing (m_ob = ∞).
//!
//! The normal impulse p = Λ_n ≥ 0 increases monotonically during contact and serves
//! as the time-like variable. Coulomb's law, |dΛ_t| ≤ μ dp with the friction opposing
//! the object's slip relative to the tip, gives with s = sign g_t:
//!
//! * **slip** (g_t ≠ 0): dΛ_t/dp = −μ s, so dg/dp = W (−μ s, 1)ᵀ:
//!   dg_t/dp = W_tn − μ s W_tt,  dg_n/dp = W_nn − μ s W_tn;                  (P2)
//! * **stick** (g_t = 0 stays 0): dΛ_t/dp = −W_tn/W_tt, admissible while
//!   |W_tn| ≤ μ W_tt, and then dg_n/dp = det W / W_tt.                        (P3)
//!
//! Slip decelerates when s (W_tn − μ s W_tt) < 0, i.e. s W_tn < μ W_tt, and then stops
//! at p_s = −g_t⁰/(W_tn − μ s W_tt). There the contact sticks if μ ≥ μ̄ = |W_tn|/W_tt
//! (Stronge's sticking threshold), and otherwise slip *reverses*: the only direction
//! s′ consistent with (P2) is s′ = sign W_tn (= −s, because s W_tn < μ W_tt < |W_tn|).
//! Slip with s W_tn ≥ μ W_tt never stops. The tangential history therefore has at
//! most two phases, slip → stick or slip → reversal (or one: slip, or stick from the
//! start when g_t⁰ = 0 and μ ≥ μ̄; slip along sign W_tn when g_t⁰ = 0 and μ < μ̄), and
//! g(p) is piecewise *linear* in p. Every switching point and the end of the impact
//! is the root of a linear or quadratic expression, so the process is solved
//! exactly, segment by segment, without integrating an ODE.
//!
//! Compression ends at p_c, where g_n(p_c) = 0 (g_n⁰ < 0 is required: an object that
//! is not approaching the tip does not collide). It always ends when det W > 0: a
//! phase whose dg_n/dp ≤ 0 is a decelerating slip (if slip persisted, s W_tn ≥ μ W_tt
//! and μ s W_tn ≥ W_nn would give W_tn² ≥ W_tt W_nn), so it is followed by stick
//! (dg_n/dp = det W/W_tt > 0) or a persistent reversal (dg_n/dp > 0 by the same
//! inequality). With det W = 0 (a fixed object and a straight link) a
//! non-terminating process is reported as [`ImpulseError::Inconsistent`]. The end of
//! the impact p_f is set by the restitution law with coefficient e ∈ [0, 1]:
//!
//! * `newton` (kinematic): g_n(p_f) = −e g_n⁰;
//! * `poisson` (kinetic): p_f = (1 + e) p_c;
//! * `energetic` (Stronge's): the work of the normal impulse during restitution is
//!   −e² times that during compression, ∫_{p_c}^{p_f} g_n dp = −e² ∫_0^{p_c} g_n dp.
//!
//! With g_n = g_k + a (p − p_k) on a segment, ∫ g_n dp = g_k δ + ½ a δ² (δ = p − p_k);
//! its root for a remaining work R ≥ 0 with g_k ≥ 0 is taken in the cancellation-free
//! form δ = 2R/(g_k + √(g_k² + 2aR)).
//!
//! **Energy.** The contact impulse does work dT = g·dΛ on the pair, and W is constant
//! and symmetric, so the kinetic energy change is path-independent:
//!
//!   ΔT = g⁰·Λ + ½ ΛᵀWΛ = ½ (g⁰ + g⁺)·Λ.                                     (P4)
//!
//! Split by components, ΔT = ∫ g_n dp + ∫ g_t dΛ_t: the friction term is −μ|g_t| dp
//! ≤ 0 in slip and 0 in stick, and under the energetic law the normal term is
//! −(1 − e²) ∫_0^{p_c}|g_n| dp ≤ 0. So the energetic law never creates energy, and
//! e = 1, μ = 0 conserves it. Newton's law can create energy with friction (the
//! Kane–Levinson paradox): its end condition on g_n ignores the work the coupled
//! friction impulse has done.
//!
//! **Limits.** μ = 0 gives dΛ_t = 0 and a constant dg_n/dp = W_nn, so all three laws
//! coincide (g_n⁺ = −e g_n⁰) and equal `frictionless`. For μ ≥ μ̄ with slip stopped
//! before p_f, Newton's law ends with g_t⁺ = 0 and g_n⁺ = −e g_n⁰, the two linear
//! conditions of `stick`, so it equals `stick`. Poisson's and the energetic law equal
//! `stick` only when g_n is linear in p through the switch, i.e. W_tn = 0 (the
//! continuous arm, whose tip mobility is diagonal) or stick from the start; with a
//! coupled W (the FE arm) the normal impulse depends on where slip stopped. On a
//! diagonal W all three laws coincide for every μ.
//!
//! **Scale.** The process is invariant under W → σW, Λ → Λ/σ (σ > 0): g, the regime
//! and the thresholds are unchanged. The solvers use σ = m_ob for a light object
//! (m_ob ‖W_arm‖ ≤ 1, mobility I + m_ob W_arm, as the mass form M4 of the module
//! docs) and σ = 1 otherwise, so that m_ob ∈ [0, ∞] is covered without overflow.
//!
//! **Jam.** With det W = 0 the contact point has one direction of motion u only (an
//! axially rigid FE link that is straight, q6 = 0, against a fixed wall: W = w uuᵀ). A
//! slip that stops then stops at p_c itself (g ∥ u reaches 0 in both components at
//! once), and the stick that follows has the normal slope det W/W_tt = 0: no normal
//! impulse can restitute any motion, and the energetic and Newton laws' end conditions
//! would need an infinite impulse. The contact is jammed at rest (a pivoted rigid rod on
//! a rough wall, Stronge 2000, §5.3): the impact ends at the start of such a stick phase
//! (slope ≤ [`JAM_SLOPE`] W_nn), with g⁺ = 0. This is a property of q6 = 0 itself, not
//! a limit: for small q6 ≠ 0 the energetic law's restitution in stick needs a normal
//! impulse ∝ 1/q6 whose axial part, through the lever q6, still turns the hub by a finite
//! rate (the energy e² × the compression work is returned). (Poisson's law adds e p_c
//! along W's null direction, which changes no velocity.) Found by the wall impacts'
//! property test (`dynamics::walls`), where the process's ΔT had disagreed with the arm's
//! kinetic-energy change by 19 % at q6 = 0 (a restitution impulse of 1.8e7 N s).
//!
//! **Impressed impulses** act first: the process starts from the relative velocity g⁰
//! they leave (the arm's velocity after them, the object's v⁻ + I_ob/m_ob), and the
//! laws refer to that g⁰. Without impressed impulses g⁰ = g⁻ and the limits above
//! hold exactly. A massless object with an impressed impulse, and the continuous arm
//! without a tip mass (1/m_e = ∞: no normal impulse, so no restitution law applies),
//! are refused; the FE arm has the link's mass at the tip node and needs no m_e.
//!
//! **How this was checked** (`tests/impulse_coulomb.rs`, measured):
//! * Stronge's uniform rigid rod (mass M, length L, inclined at θ to a rough fixed
//!   half-space, struck at its lower end): its mobility derived from the rod's
//!   rigid-body kinematics is M W = [[1 + 3 sin²θ, −3 sin θ cos θ], [·, 1 + 3 cos²θ]]
//!   (checked to 1e-15); the regimes' closed forms — slip throughout in either
//!   direction, slip → stick and slip → reversal during compression, each for the
//!   three laws — written out per case in Stronge's β's agree with this solver to a
//!   worst relative error of 3.3e-16, and the rod's state after the total impulse,
//!   recomputed from its momentum and angular momentum, reproduces g⁺ and (P4) to 1e-13.
//! * μ = 0 against `frictionless` (300 random deflected, rotating, vibrating arms,
//!   free and fixed objects, N = 1…12, both models, every law): 7.4e-16.
//! * μ = 10⁵ against `stick`: Newton's law on both models and all three laws on the
//!   continuous model, 1.5e-15; Poisson's and the energetic law on the FE arm differ
//!   from `stick` by up to 7e-2 (relative), as the derivation says they must.
//! * Energy: the energetic law never increased it (proptest, 512 random states, μ ∈
//!   [0, 3], e ∈ [0, 1], N ∈ [1, 12]); e = 1, μ = 0 conserves it to 1e-13 for every
//!   law; the reported loss equals energy_before − energy_after to 1e-12; Newton's law
//!   gains energy in some rigid-rod cases (the test requires that it does).
//! * Angular momentum about the joint is conserved to 1e-12 (free objects, proptest).
//! * Regimes over random arm states: slip, stick and reversal all occur in the FE arm
//!   (reversal only where slip is slow and the coupling W_tn large, N small); the
//!   continuous arm never reverses (W_tn = 0).

use super::ImpulseError;
use crate::model::ObjectInertia;
use serde::{Deserialize, Serialize};

/// Normal slope dg_n/dp = det W/W_tt of a stick phase, per unit W_nn, at or below which
/// the contact is *jammed* (module docs, "Jam"): restitution ends where it began.
pub const JAM_SLOPE: f64 = 1e-9;

/// How the normal impulse of a frictional collision ends (Stronge 2000, §4.3).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum RestitutionLaw {
    /// Kinematic: g_n⁺ = −e g_n⁻ (can create energy with friction).
    Newton,
    /// Kinetic: the normal impulse of restitution is e times that of compression.
    Poisson,
    /// Energetic: the normal work of restitution is −e² times that of compression.
    Energetic,
}

impl RestitutionLaw {
    /// The name used in scenario files and reports.
    pub fn name(self) -> &'static str {
        match self {
            Self::Newton => "newton",
            Self::Poisson => "poisson",
            Self::Energetic => "energetic",
        }
    }
}

/// The tangential history of a frictional impact.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Regime {
    /// The contact slides in one direction throughout.
    Slip,
    /// Sticks before the end (after sliding, or from the start).
    Stick,
    /// Slip stops and reverses before the end.
    Reversal,
}

impl Regime {
    /// The name used in reports (the JSON's value).
    pub fn name(self) -> &'static str {
        match self {
            Self::Slip => "slip",
            Self::Stick => "stick",
            Self::Reversal => "reversal",
        }
    }
}

/// The closed-form solution of the impact process, in the units of the mobility given
/// (impulses per σ, see the module docs' *Scale*).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Process {
    /// Total impulse Λ = (Λ_t, Λ_n) on the object side.
    pub impulse: [f64; 2],
    /// Relative velocity at the end, g⁺ = g⁰ + W Λ, m/s.
    pub velocity: [f64; 2],
    /// Normal impulse at the end of compression, p_c.
    pub compression_impulse: f64,
    /// Normal impulse at which slip stopped, if it did before the end.
    pub slip_stop_impulse: Option<f64>,
    /// The tangential regime.
    pub regime: Regime,
    /// Kinetic energy change ΔT = ½ (g⁰ + g⁺)·Λ (P4), ≤ 0 when energy is lost.
    pub energy_change: f64,
}

/// One phase: Λ_t grows at `tau` per unit p and g at `slope`, from p = `start` to `end`.
#[derive(Debug, Clone, Copy)]
struct Phase {
    start: f64,
    end: f64,
    tau: f64,
    slope: [f64; 2],
    regime: Regime,
}

/// Solves the impact process for the contact mobility `w` (symmetric positive
/// semi-definite, m/(N s) or scaled), the relative velocity `start` = g⁰ at the
/// beginning of contact (m/s, g_n⁰ < 0), friction coefficient `friction` = μ ≥ 0 and
/// restitution coefficient `restitution` = e ∈ [0, 1] in the sense of `law`.
pub fn impact_process(
    w: [[f64; 2]; 2],
    start: [f64; 2],
    friction: f64,
    restitution: f64,
    law: RestitutionLaw,
) -> Result<Process, ImpulseError> {
    let inputs = [w[0][0], w[0][1], w[1][0], w[1][1], start[0], start[1]];
    if !inputs.iter().all(|v| v.is_finite()) || !friction.is_finite() || friction < 0.0 {
        return Err(ImpulseError::Inconsistent(format!(
            "the impact process needs a finite mobility and velocity and μ ≥ 0 (μ = {friction})"
        )));
    }
    if !(0.0..=1.0).contains(&restitution) {
        return Err(ImpulseError::Inconsistent(format!(
            "restitution {restitution} outside [0, 1]"
        )));
    }
    let (mut wtt, mut wtn, wnn) = (w[0][0], 0.5 * (w[0][1] + w[1][0]), w[1][1]);
    if wnn <= 0.0 || wtt < 0.0 {
        return Err(ImpulseError::Indeterminate(
            "the contact has no normal mobility: no normal impulse is defined".into(),
        ));
    }
    // No tangential mobility (a straight link against a fixed object): neither side
    // moves along t. W ≥ 0 bounds |W_tn| ≤ √(W_tt W_nn), so below 1e-28 W_nn the
    // coupling is at rounding level too and both are dropped.
    let immobile = wtt <= 1e-28 * wnn;
    if immobile {
        (wtt, wtn) = (0.0, 0.0);
    }
    let (g_t0, g_n0) = (start[0], start[1]);
    if g_n0 >= 0.0 {
        return Err(ImpulseError::Separating {
            normal_velocity: g_n0,
        });
    }
    let mu = friction;
    let slope = |tau: f64| [wtt * tau + wtn, wtn * tau + wnn];
    // Stick holds while |W_tn| ≤ μ W_tt (P3); an immobile tangent always "sticks".
    let stick = || {
        if immobile || wtn.abs() <= mu * wtt {
            let tau = if immobile { 0.0 } else { -wtn / wtt };
            Some(Phase {
                start: 0.0,
                end: f64::INFINITY,
                tau,
                slope: [0.0, wnn + wtn * tau],
                regime: Regime::Stick,
            })
        } else {
            None
        }
    };
    let slipping = |s: f64, regime: Regime| {
        let tau = -mu * s;
        Phase {
            start: 0.0,
            end: f64::INFINITY,
            tau,
            slope: slope(tau),
            regime,
        }
    };
    let mut phases: Vec<Phase> = Vec::with_capacity(2);
    if g_t0 != 0.0 {
        let s = g_t0.signum();
        let mut first = slipping(s, Regime::Slip);
        if immobile {
            first.slope[0] = 0.0;
        }
        if s * first.slope[0] < 0.0 {
            let p_s = -g_t0 / first.slope[0];
            first.end = p_s;
            phases.push(first);
            let mut second = stick().unwrap_or_else(|| slipping(wtn.signum(), Regime::Reversal));
            second.start = p_s;
            phases.push(second);
        } else {
            phases.push(first);
        }
    } else {
        phases.push(stick().unwrap_or_else(|| slipping(wtn.signum(), Regime::Slip)));
    }

    // Walk the phases: g at each phase's start, exactly (stick keeps g_t = 0).
    let mut g_at = Vec::with_capacity(phases.len());
    let mut g = [g_t0, g_n0];
    for ph in &phases {
        g_at.push(g);
        if ph.end.is_finite() {
            // A finite phase is a slip that stops at its end: g_t = 0 there by construction.
            let d = ph.end - ph.start;
            g = [0.0, g[1] + ph.slope[1] * d];
        }
    }
    let no_end = || {
        ImpulseError::Inconsistent(
            "the impact does not end: the normal relative velocity never stops decreasing (a singular contact mobility)".into(),
        )
    };

    // Compression: the first root of g_n, and the normal work done up to it.
    let mut compression = None;
    let mut work_c = 0.0;
    for (ph, g) in phases.iter().zip(&g_at) {
        let a = ph.slope[1];
        if a > 0.0 {
            let d = -g[1] / a;
            if ph.start + d <= ph.end {
                work_c += g[1] * d + 0.5 * a * d * d;
                compression = Some(ph.start + d);
                break;
            }
        }
        let d = ph.end - ph.start;
        work_c += g[1] * d + 0.5 * a * d * d;
    }
    let p_c = compression.ok_or_else(no_end)?;

    // The end of restitution.
    let p_f = match law {
        RestitutionLaw::Poisson => (1.0 + restitution) * p_c,
        RestitutionLaw::Newton | RestitutionLaw::Energetic => {
            let mut found = None;
            let mut remaining = restitution * restitution * (-work_c);
            let target = -restitution * g_n0;
            for (ph, g0) in phases.iter().zip(&g_at) {
                if ph.end <= p_c {
                    continue;
                }
                let from = ph.start.max(p_c);
                let a = ph.slope[1];
                // g_n = 0 exactly at p_c; a later phase starts where the previous ended.
                let gk = if ph.start <= p_c { 0.0 } else { g0[1].max(0.0) };
                // A jammed stick (module docs, "Jam"): no normal motion is left to restitute.
                if ph.regime == Regime::Stick && a <= JAM_SLOPE * wnn {
                    found = Some(from);
                    break;
                }
                let d = match law {
                    RestitutionLaw::Newton => {
                        if target <= gk {
                            Some(0.0)
                        } else if a > 0.0 {
                            Some((target - gk) / a)
                        } else {
                            None
                        }
                    }
                    _ => {
                        let disc = gk * gk + 2.0 * a * remaining;
                        if remaining <= 0.0 {
                            Some(0.0)
                        } else if disc >= 0.0 && gk + disc.sqrt() > 0.0 {
                            Some(2.0 * remaining / (gk + disc.sqrt()))
                        } else {
                            None
                        }
                    }
                };
                match d {
                    Some(d) if from + d <= ph.end => {
                        found = Some(from + d);
                        break;
                    }
                    _ => {
                        let d = ph.end - from;
                        remaining -= gk * d + 0.5 * a * d * d;
                    }
                }
            }
            found.ok_or_else(no_end)?
        }
    };

    // Totals at p_f.
    let mut lambda_t = 0.0;
    let mut velocity = [g_t0, g_n0];
    let mut regime = phases[0].regime;
    let mut slip_stop = None;
    for (ph, g0) in phases.iter().zip(&g_at) {
        // A phase that starts at or after the end does not happen (slip that stops
        // exactly at p_f is reported as slip).
        if ph.start > 0.0 && ph.start >= p_f {
            break;
        }
        if ph.start > 0.0 {
            slip_stop = Some(ph.start);
        }
        regime = ph.regime;
        let d = p_f.min(ph.end) - ph.start;
        lambda_t += ph.tau * d;
        velocity = [g0[0] + ph.slope[0] * d, g0[1] + ph.slope[1] * d];
    }
    if regime == Regime::Stick {
        velocity[0] = 0.0;
    }
    let impulse = [lambda_t, p_f];
    let energy_change =
        0.5 * ((g_t0 + velocity[0]) * impulse[0] + (g_n0 + velocity[1]) * impulse[1]);
    Ok(Process {
        impulse,
        velocity,
        compression_impulse: p_c,
        slip_stop_impulse: slip_stop,
        regime,
        energy_change,
    })
}

/// Input of a Coulomb collision of either arm model (rotating components).
#[derive(Clone, Copy)]
pub(crate) struct CoulombInput {
    /// The arm's tip mobility W_arm, m/(N s).
    pub arm_mobility: [[f64; 2]; 2],
    /// The tip's velocity after the impressed impulses, before contact, m/s.
    pub tip_velocity: [f64; 2],
    /// The object's velocity before the event, m/s.
    pub object_velocity: [f64; 2],
    /// Impressed impulse on the object, N s.
    pub object_impulse: [f64; 2],
    /// The object's inertia.
    pub object: ObjectInertia,
    /// μ.
    pub friction: f64,
    /// e.
    pub restitution: f64,
    /// The restitution law.
    pub law: RestitutionLaw,
}

/// A Coulomb collision in physical units.
pub(crate) struct CoulombOutput {
    /// Λ on the object, N s.
    pub impulse: [f64; 2],
    /// v_ob⁺, m/s.
    pub object_velocity: [f64; 2],
    /// The process (in its scaled units).
    pub process: Process,
    /// Normal impulse at the end of compression, N s.
    pub compression_impulse: f64,
    /// Energy dissipated by the contact impulse, −ΔT (P4), J.
    pub energy_lost: f64,
}

impl CoulombOutput {
    /// The report of this impact for the [`super::Outcome`].
    pub(crate) fn report(&self, law: RestitutionLaw) -> super::Impact {
        super::Impact {
            regime: self.process.regime,
            restitution_law: law,
            normal_impulse: self.impulse[1],
            tangential_impulse: self.impulse[0],
            compression_impulse: self.compression_impulse,
            energy_lost: self.energy_lost,
        }
    }
}

/// Resolves a Coulomb collision: the impressed impulses act first (the process starts
/// from the relative velocity they leave), then the impact process with the mobility
/// scaled as in the module docs' *Scale*.
pub(crate) fn solve_coulomb(input: &CoulombInput) -> Result<CoulombOutput, ImpulseError> {
    let wa = input.arm_mobility;
    let imp = input.object_impulse;
    let w_scale = wa[0][0].abs().max(wa[1][1].abs());
    // σ: Λ = σ Λ̃; `object_rate`: the object's velocity change per unit Λ̃.
    let (mobility, sigma, object_rate, v0) = match input.object {
        ObjectInertia::Fixed => (wa, 1.0, 0.0, input.object_velocity),
        ObjectInertia::Mass(m) => {
            let v0 = if m > 0.0 {
                [
                    input.object_velocity[0] + imp[0] / m,
                    input.object_velocity[1] + imp[1] / m,
                ]
            } else if imp == [0.0, 0.0] {
                input.object_velocity
            } else {
                return Err(ImpulseError::MasslessImpulse("object"));
            };
            if m * w_scale <= 1.0 {
                let s = |i: usize, j: usize| m * wa[i][j] + if i == j { 1.0 } else { 0.0 };
                ([[s(0, 0), s(0, 1)], [s(1, 0), s(1, 1)]], m, 1.0, v0)
            } else {
                let b = 1.0 / m;
                let s = |i: usize, j: usize| wa[i][j] + if i == j { b } else { 0.0 };
                ([[s(0, 0), s(0, 1)], [s(1, 0), s(1, 1)]], 1.0, b, v0)
            }
        }
    };
    let g0 = [v0[0] - input.tip_velocity[0], v0[1] - input.tip_velocity[1]];
    let process = impact_process(mobility, g0, input.friction, input.restitution, input.law)?;
    let lt = process.impulse;
    Ok(CoulombOutput {
        impulse: [sigma * lt[0], sigma * lt[1]],
        object_velocity: [v0[0] + object_rate * lt[0], v0[1] + object_rate * lt[1]],
        compression_impulse: sigma * process.compression_impulse,
        energy_lost: -sigma * process.energy_change,
        process,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    const LAWS: [RestitutionLaw; 3] = [
        RestitutionLaw::Newton,
        RestitutionLaw::Poisson,
        RestitutionLaw::Energetic,
    ];

    #[test]
    fn frictionless_point_masses() {
        // Two point masses (W = 1/m diag): Λ_n = −(1 + e) g_n/W_nn for every law.
        for law in LAWS {
            let p = impact_process([[2.0, 0.0], [0.0, 2.0]], [0.3, -1.0], 0.0, 0.5, law).unwrap();
            assert!((p.impulse[1] - 0.75).abs() < 1e-15, "{law:?} {p:?}");
            assert!(p.impulse[0].abs() < f64::MIN_POSITIVE);
            assert!((p.velocity[1] - 0.5).abs() < 1e-15);
            assert!((p.velocity[0] - 0.3).abs() < 1e-15);
        }
    }

    #[test]
    fn diagonal_mobility_slips_then_sticks() {
        // W diagonal: slip decelerates at μ W_tt per unit p and stops at p_s = g_t/(μ W_tt).
        let w = [[1.0, 0.0], [0.0, 1.0]];
        let p = impact_process(w, [0.2, -1.0], 0.5, 0.0, RestitutionLaw::Energetic).unwrap();
        assert_eq!(p.regime, Regime::Stick);
        assert!((p.slip_stop_impulse.unwrap() - 0.4).abs() < 1e-15);
        assert!((p.impulse[1] - 1.0).abs() < 1e-15);
        assert!((p.impulse[0] - -0.2).abs() < 1e-15);
        assert!(p.velocity[0].abs() < f64::MIN_POSITIVE && p.velocity[1].abs() < 1e-15);
    }
}
