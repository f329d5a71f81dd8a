//! The end effector's contact gaps in the exact propagator: the wall and the free object in
//! their free phases (the tip not held on the wall, the object not held on the face).
//!
//! # The gaps in closed form
//! In a phase the hub angle q1 and the tip deflection q6 are affine functionals of the
//! modal state, so each is a [`Signal`] x(τ) = p(τ) + Σ Re(b_j e^{λ_j τ}) (+ a constant:
//! the φ terms of a cyclic η₀ expanded, b_j = s_j + r_j/λ_j; `Signal::exponential_coefficients`).
//! The gaps are not affine in them (module [`crate::dynamics::walls`], [`crate::dynamics::recontact`]):
//!
//! * wall: G = n·(R(q1)(l, q6) − p), Ġ = a1 q̇1 + a2 q̇6 with a1 = l n⊥ − q6 n∥, a2 = n⊥,
//!   G̈ = a1 q̈1 + a2 q̈6 − q̇1²(l n∥ + q6 n⊥) − 2 q̇1 q̇6 n∥ (walls.rs, checked there against
//!   central differences);
//! * object in straight flight c(τ) = c₀ + ċ τ (c̈ = 0 in a free phase): with e∥ = (cos q1,
//!   sin q1), e⊥ = (−sin q1, cos q1) and e⊥·R(q1)(l, q6) = q6, G = e⊥·c − q6 − R_s (R_s the
//!   sphere's radius), Ġ = −(e∥·c) q̇1 + e⊥·ċ − q̇6 (d e⊥/dq1 = −e∥, d e∥/dq1 = e⊥), and
//!   G̈ = −(e∥·c) q̈1 − (e⊥·c) q̇1² − 2(e∥·ċ) q̇1 − q̈6. These are recontact.rs's
//!   ġ = n·ċ − (l + s) q̇1 − q̇6 and g̈ (with c̈ = 0), since e∥·r = l gives
//!   e∥·c = l + s and e⊥·c = h + q6 (h = g + R_s); checked by `tests/exact_contacts.rs`
//!   against DOP853's located impacts (which use recontact.rs's functions).
//!
//! The event function is g = G + c_off with the driver's offset c_off (`ArmSystem`'s
//! rebase where the end effector leaves a partner), so that the exact propagator locates
//! the same root as the integrators: the return onto the partner after a rebound whose
//! located impact left G slightly negative.
//!
//! # A step that cannot jump over a root
//! On [τa, τa + H] split the terms (ascending |λ|) into slow S and fast F at every place,
//! as `Signal::safe_step` does, and write x = x_S + x_F for q1 and q6, with
//! |x_F| ≤ B_x = Σ_F |b_j E_j(τa)| (times e^{Re λ_j H} for a growing term). G is
//! Lipschitz in (q1, q6) with constants L₁ = |(l, q6)|_max (wall; |∂G/∂q1| = |n·R J u| ≤ |u|)
//! or |c|_max (object; |e∥·c|), and L₆ = 1 (|n⊥| ≤ 1; 1). So with G_S the gap of the slow
//! parts and B = L₁B_q1 + L₆B_q6, |G − G_S| ≤ B at every τ of the step, and
//!
//!   σ g(τa + h) ≥ |g(τa)| − 2B + σ Ġ_S(τa) h − L h²/2,   L ≥ sup |G̈_S|,
//!
//! with L from the slow parts' bounds over the step (|q̇_S| ≤ |p'(τa)| + 2|p₂|H + Σ_S
//! |b_j λ_j E_j|, |q̈_S| ≤ 2|p₂| + Σ_S |b_j λ_j² E_j|, |q6| ≤ |p(τa)| + |p'(τa)|H + |p₂|H² +
//! Σ |b_j E_j|, |c| ≤ |c(τa)| + |ċ|H): wall L = |u|_max(|q̈1| + q̇1²) + 2|q̇1||q̇6| + |q̈6|,
//! object L = |c|_max(|q̈1| + q̇1²) + 2|ċ||q̇1| + |q̈6|. The step is the positive root of
//! the quadratic (`safe_step`), the longest over the splits, at most H. So g keeps its
//! sign on every step: a root is never jumped over; a tangency shrinks the steps
//! geometrically (a touch that does not cross is passed, a dip below zero found once); the
//! crossing is refined by Brent's method, with the direction filter (falling) and the
//! quiet window after a restart of the linear signals.

use super::modal::C64;
use super::{MarchEnds, Marched, Signal, flight_at, march, safe_step};
use crate::dynamics::recontact::{self, Flight};
use crate::dynamics::settings::{ObjectContact, Wall};
use crate::dynamics::walls::Tip;
use crate::integrate::Direction;

use super::ExactError;

/// What a gap measures (its formulas are those of [`crate::dynamics::walls`] and
/// [`crate::dynamics::recontact`], which the integrators use too).
#[derive(Debug, Clone, Copy)]
pub(super) enum GapKind {
    /// A wall; `length` the link's l, m.
    Wall { wall: Wall, length: f64 },
    /// The free object in straight flight from `flight` (at the phase start); `length`
    /// the link's l, m.
    Object {
        flight: Flight,
        contact: ObjectContact,
        length: f64,
    },
}

/// One gap event of a phase: the driver's event index, the gap and its offset.
#[derive(Debug, Clone, Copy)]
pub(super) struct Gap {
    pub index: usize,
    pub kind: GapKind,
    pub offset: f64,
}

impl GapKind {
    /// G at phase time τ for (q1, q6).
    fn value(&self, tau: f64, q1: f64, q6: f64) -> f64 {
        match self {
            GapKind::Wall { wall, length } => Tip::new(*length, q1, q6).gap(wall),
            GapKind::Object {
                flight,
                contact,
                length,
            } => recontact::gap(
                &Tip::new(*length, q1, q6),
                contact,
                flight_at(flight, tau).position,
            ),
        }
    }

    /// Ġ at phase time τ for (q1, q6, q̇1, q̇6).
    fn rate(&self, tau: f64, q1: f64, q6: f64, q1dot: f64, q6dot: f64) -> f64 {
        match self {
            GapKind::Wall { wall, length } => {
                let (a1, a2) = Tip::new(*length, q1, q6).gap_jacobian(wall);
                a1 * q1dot + a2 * q6dot
            }
            GapKind::Object { flight, length, .. } => recontact::gap_rate(
                &Tip::new(*length, q1, q6),
                &flight_at(flight, tau),
                q1dot,
                q6dot,
            ),
        }
    }

    /// (L₁, L₆, L): the Lipschitz constants of G in q1 and q6 over the step and the bound
    /// of |G̈| from the bounds |q6| ≤ `q6_max`, |q̇1| ≤ r1, |q̇6| ≤ r6, |q̈1| ≤ a1,
    /// |q̈6| ≤ a6 on [τ, τ + span] (module docs).
    #[allow(clippy::too_many_arguments)]
    fn bounds(
        &self,
        tau: f64,
        span: f64,
        q6_max: f64,
        r1: f64,
        r6: f64,
        a1: f64,
        a6: f64,
    ) -> (f64, f64, f64) {
        match self {
            GapKind::Wall { length, .. } => {
                let u = length.hypot(q6_max);
                (u, 1.0, u * (a1 + r1 * r1) + 2.0 * r1 * r6 + a6)
            }
            GapKind::Object { flight, .. } => {
                let x = flight_at(flight, tau).position;
                let speed = flight.velocity[0].hypot(flight.velocity[1]);
                let c_max = x[0].hypot(x[1]) + speed * span;
                (c_max, 1.0, c_max * (a1 + r1 * r1) + 2.0 * speed * r1 + a6)
            }
        }
    }
}

/// The march for the first falling crossing of one gap (module docs).
pub(super) struct GapMarch<'a> {
    pub gap: Gap,
    pub q1: &'a Signal,
    pub q6: &'a Signal,
    pub lambda: &'a [C64],
    pub order: &'a [usize],
    /// Phase start, s (for errors and the minimal step).
    pub t0: f64,
}

impl GapMarch<'_> {
    /// g = G + offset at τ (with E = e^{λτ} in `e`), and ġ.
    fn value_rate(&self, tau: f64, e: &[C64]) -> (f64, f64) {
        let (q1, q1dot) = self.q1.value_slope(tau, e, self.lambda);
        let (q6, q6dot) = self.q6.value_slope(tau, e, self.lambda);
        let kind = &self.gap.kind;
        (
            kind.value(tau, q1, q6) + self.gap.offset,
            kind.rate(tau, q1, q6, q1dot, q6dot),
        )
    }

    fn value(&self, tau: f64, e: &[C64]) -> f64 {
        let q1 = self.q1.value(tau, e, self.lambda);
        let q6 = self.q6.value(tau, e, self.lambda);
        self.gap.kind.value(tau, q1, q6) + self.gap.offset
    }

    /// A step over which g keeps its sign, from τ (E = e^{λτ} in `e`) with value g and
    /// departure sign σ, at most `span` (module docs).
    fn safe_step(&self, tau: f64, g: f64, sigma: f64, e: &[C64], span: f64) -> f64 {
        let lambda = self.lambda;
        let (b1, b6) = (
            self.q1.exponential_coefficients(),
            self.q6.exponential_coefficients(),
        );
        let (q1v, q6v) = (self.q1.value(tau, e, lambda), self.q6.value(tau, e, lambda));
        let growth = |j: usize| {
            let l = lambda[j];
            if l.re > 0.0 { (l.re * span).exp() } else { 1.0 }
        };
        let size = |z: C64| z.re.abs() + z.im.abs();
        // Every term fast: the slow parts are the polynomials (and the φ constants).
        let (mut x1, mut x6) = (q1v, q6v);
        let (mut fast1, mut fast6, mut all6) = (0.0, 0.0, 0.0);
        for &j in self.order {
            let (a1, a6) = (b1[j] * e[j], b6[j] * e[j]);
            x1 -= a1.re;
            x6 -= a6.re;
            let gj = growth(j);
            fast1 += size(a1) * gj;
            fast6 += size(a6) * gj;
        }
        all6 += fast6;
        let [_, p11, p12] = self.q1.poly;
        let [_, p61, p62] = self.q6.poly;
        let (mut v1, mut v6) = (p11 + 2.0 * p12 * tau, p61 + 2.0 * p62 * tau);
        let q6_max = x6.abs() + v6.abs() * span + p62.abs() * span * span + all6;
        let (mut r1, mut r6) = (
            v1.abs() + 2.0 * p12.abs() * span,
            v6.abs() + 2.0 * p62.abs() * span,
        );
        let (mut acc1, mut acc6) = (2.0 * p12.abs(), 2.0 * p62.abs());
        let kind = &self.gap.kind;
        let mut best = 0.0f64;
        for cut in 0..=self.order.len() {
            if cut > 0 {
                let j = self.order[cut - 1];
                let (a1, a6) = (b1[j] * e[j], b6[j] * e[j]);
                let gj = growth(j);
                let (m1, m6) = (size(a1) * gj, size(a6) * gj);
                let l = lambda[j];
                let (ln, l2) = (l.norm(), l.norm_sqr());
                x1 += a1.re;
                x6 += a6.re;
                v1 += (a1 * l).re;
                v6 += (a6 * l).re;
                r1 += m1 * ln;
                r6 += m6 * ln;
                acc1 += m1 * l2;
                acc6 += m6 * l2;
                fast1 -= m1;
                fast6 -= m6;
            }
            let (f1, f6) = if cut == self.order.len() {
                (0.0, 0.0)
            } else {
                (fast1.max(0.0), fast6.max(0.0))
            };
            let (l1, l6, l) = kind.bounds(tau, span, q6_max, r1, r6, acc1, acc6);
            let fast = l1 * f1 + l6 * f6;
            let margin = g.abs() - 2.0 * fast;
            if margin < 0.0 || (margin == 0.0 && fast > 0.0) {
                continue;
            }
            let slope = kind.rate(tau, x1, x6, v1, v6);
            best = best.max(safe_step(margin, sigma * slope, l));
        }
        best
    }

    /// The first falling crossing of g in (start, upper]: τ or None, and the steps taken.
    /// `e` holds e^{λ start} on entry (scratch after).
    pub fn first_crossing(
        &self,
        start: f64,
        upper: f64,
        e: &mut Vec<C64>,
        tmp: &mut Vec<C64>,
    ) -> Result<(Option<f64>, u64), ExactError> {
        let ends = MarchEnds {
            start,
            upper,
            end: None,
        };
        let (found, steps, _) = march(
            self,
            self.lambda,
            self.t0,
            GAP_DIRECTION,
            false,
            ends,
            e,
            tmp,
        )?;
        Ok((found.map(|(tau, _)| tau), steps))
    }
}

impl Marched for GapMarch<'_> {
    fn value_slope(&self, tau: f64, e: &[C64]) -> (f64, f64) {
        self.value_rate(tau, e)
    }

    fn value(&self, tau: f64, e: &[C64]) -> f64 {
        GapMarch::value(self, tau, e)
    }

    fn safe_step(&self, tau: f64, g: f64, sigma: f64, e: &[C64], span: f64) -> f64 {
        GapMarch::safe_step(self, tau, g, sigma, e, span)
    }
}

/// The direction the driver's gap events accept.
pub(super) const GAP_DIRECTION: Direction = Direction::Falling;
