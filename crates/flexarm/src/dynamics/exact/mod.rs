//! Exact propagation of the `linear` model: the finite motion in closed form between
//! located joint-mode switches.
//!
//! # Why it is exact
//! With the `linear` kinetic energy (constant mass matrix, [`super::equations`]), Rayleigh
//! damping on the link, and a hub torque that is affine in (q1, q̇1) in every joint mode —
//! slipping: τ = τ_m + k_p(θ_s − q1) − c_m q̇1 − s τ_c − b q̇1 (PD or constant motor torque,
//! Coulomb and viscous friction); free (no friction): the same without friction; stuck:
//! q̇1 = 0 — the equations of motion are linear with constant coefficients and constant
//! forcing in each mode. Between two switches the motion is a sum of exponentials and a
//! polynomial, evaluated here at any time without time steps.
//!
//! # Modal form
//! *Free hub* (slipping, or no friction). In absolute coordinates X (index 0 the hub angle
//! q1, the others the absolute nodal displacements, [`crate::beam::Mesh`]) the kinetic energy
//! is ½ẊᵀM₀Ẋ and the strain energy ½XᵀKX with K r = 0 for the rigid rotation r. The basis
//! Φ = [r/√J₀, φ₁ … φ_{n−1}], J₀ = rᵀM₀r, with the flexible modes of K φ = ω² M₀ φ
//! ([`crate::modes::fe_modes`], `FeProblem::Free`: refined to about 1e-15 relative), is
//! M₀-orthonormal and K-orthogonal, so with X = Φη:
//!
//!   η̈ + C̃ η̇ + K̃ η = τ_c a,   K̃ = diag(0, ω²) + k_p a aᵀ,
//!   C̃ = α Uᵀ M_w U + β diag(0, ω²) + c_j a aᵀ,
//!
//! where a = Φ's row 0 (q1 = aᵀη; a₀ = 1/√J₀), U the shapes' relative elastic parts
//! (ḋ = U η̇: the Rayleigh term acts on the deflection rates in the rotating frame, C =
//! αM_w + βK on d), c_j = c_m + b and τ_c = τ_m + k_p θ_s − s τ_c the constant torque. The
//! damping is not classical: αUᵀM_wU is full (the hub couples the modes) and c_j a aᵀ too.
//!
//! *Stuck joint*. q1 is fixed, q̇1 = 0; with the locked modes ψ of K d = ω² M_w d
//! (`FeProblem::Locked`), d = Ψη: η̈ + (αI + β diag ω²) η̇ + diag(ω²) η = 0 — classical.
//! The holding torque is τ_hold = cᵀd̈ = hᵀη̈ with c the hub–link coupling column of the
//! relative mass matrix and h = Ψᵀc (the hub equation with q̈1 = 0).
//!
//! # Closed form
//! z = (η, η̇). The *rigid* coordinate has no stiffness when k_p = 0: η₀ is then cyclic
//! (only η̇₀ appears), and is carried as the quadrature η₀(τ) = η₀(0) + ∫η̇₀ — its zero
//! eigenvalue never enters a decomposition. When also c_j = 0, C̃'s row 0 vanishes
//! (U's rigid column is zero), so η̇₀ = η̇₀(0) + τ_c a₀ τ and η₀ gets the exact quadratic
//! polynomial (the "rigid mode as a zero eigenvalue" is never approximated by a tiny one).
//! The remaining *core* y' = A y + g (A nonsingular) has the constant particular solution
//! y_p = −A⁻¹g and
//!
//!   z(τ) = p(τ) + Σ_j Re(c_j W_j e^{λ_j τ}),   τ = t − t_phase,
//!
//! with p a vector polynomial of degree ≤ 2, λ_j the eigenvalues of A (one of each
//! conjugate pair, weight 2 in c_j, and the real ones), W_j the eigenvectors and c_j from
//! z(0). A cyclic η₀ is summed as η₀(0) + z_p[η̇₀] τ + Σ_j Re(c_j W_j[η̇₀] φ(λ_j, τ)) with
//! φ(λ, τ) = (e^{λτ} − 1)/λ: written instead as W_j[η̇₀]/λ_j e^{λτ} plus an offset it
//! cancels for the joint's slow viscous decay (|c W/λ| ~ 10³ rad against a joint angle of
//! order 1), which cost 1e-12 rad in the joint angle and 4e-12 in the energy balance.
//! *Classical* modes (the stuck joint; a free hub without α, c_j and k_p) are solved
//! oscillator by oscillator, λ = −σ ± √(σ² − ω²) with σ = C̃_ii/2; a near-critical pair is
//! split to 1e-7 ω. Otherwise A is decomposed once per joint mode: nalgebra's complex
//! Schur form, eigenvectors by back-substitution, residuals checked, positions scaled by ω
//! so that A's entries have the size of the frequencies, and eigenvalues below 1e-2 ‖A‖
//! refined by Newton's method (the Schur form's absolute error ε‖A‖ is a large relative
//! one on the joint's slow decay); c from one complex LU solve per phase.
//!
//! The frequencies are the compensated Rayleigh quotients of the *physical* f64 matrices
//! that the explicit integrators use (not the modal analysis' values, which belong to the
//! exactly scaled matrices and differ by the entries' rounding — 2e-12 m of tip error over
//! 10 s at 20 elements), and the flexible modes are made exactly M₀-orthogonal to the rigid
//! rotation. Checked: `tests/exact_reference.rs` (a double-double matrix exponential of the
//! same FE model, 1.3e-14 m at 10 elements and 8.2e-15 m at 20 over 10 s);
//! `tests/exact_propagation.rs` (DOP853 at rtol 1e-12 on the paper's experiment, 7.5e-14
//! rad and the same 12 switches, energy balance 1.4e-13; eight random scenarios with
//! friction, damping, constant and PD control and collisions, ≤ 4.3e-13 rad); the unit
//! tests below (the dissipation against a quadrature, the energy balance of a slip phase,
//! the event march, the cache).
//!
//! # Fine meshes: modal truncation
//! A full basis costs O(n³) to decompose and O(n²) per sample, which on a mesh of a
//! thousand elements (n = 2001) is minutes. Beyond [`FULL_BASIS_MAX_ELEMENTS`] elements
//! (or with `[simulation] modes = m`) each joint mode keeps only its lowest m flexible
//! modes ([`TRUNCATED_MODES`] by default): the Galerkin projection onto them, which is
//! the FE model's own low-frequency part. They are found without the dense solver by
//! shift-and-invert Lanczos (`modes/lanczos.rs`): locked, K_ee ψ = ω² M_w ψ; free,
//! the hub row J₀q̈1 + cᵀd̈ = 0 gives q1 = −cᵀd/J₀ in a mode and K_ee d = ω²(M_w − ccᵀ/J₀)d,
//! banded stiffness and banded-plus-rank-one mass, O(n) per step. Everything else is the
//! same with k = m + 1 coordinates. At each phase start the state is projected onto the
//! basis (the M-orthogonal projection η = P q); what it cannot hold is dropped, and its
//! energy and angular momentum are booked (`summary.json` `truncated_energy`,
//! `truncated_momentum`) so that the balances keep measuring the propagation (the
//! difference between the physical and the modal evaluation of a phase's end state is
//! round-off of the physical strain energy, ε‖K‖‖q‖² with ‖K‖ ~ N³, and cancels between
//! the end of one phase and the start of the next). Samples come from the modal
//! coordinates (as for every basis, "Sampling" below) — not from the state, whose physical
//! accelerations would mix in the dropped high modes. Measured (`tests/modal_truncation.rs`,
//! the paper's experiment at 30 elements): 20 of 60 modes, 2.2e-8 rad and 2.4e-9 m from the
//! full basis; 30 modes, 7.5e-10 rad and 8.4e-11 m; a thousand elements with 40 modes in
//! 0.6 s, converged in N to 2.6e-8 rad (against 250 elements, `projected` initial state).
//! Not done: a static correction (the truncated modes' quasi-static response to the hub
//! torque), which would mainly improve the root moment after a torque jump (0.1 % rms of
//! its peak at 30 of 80 modes).
//!
//! Contacts on a truncated basis: an impact's impulse at the tip excites every mode, and
//! the projection after it keeps only the low ones, so the reduced model's end effector
//! does not move as the FE model's does. On a wall strike with e = 0.5 that is harmless
//! (40 and 80 elements, 40 modes: the first five impacts at the full basis's times to
//! 1e-9 s, Σ Λn to 1e-6 relative); after a *plastic* impact it is not: on
//! `scenarios/recontact.toml` at 40 elements the projected face approaches the ball at
//! 1.6e-3 m/s, the reduced model strikes it again at once (1.7e-12 s, 3.9e-4 N s, where
//! the FE model's first return is 5.1e-8 N s at 4.0e-8 s) and its sub-impacts differ
//! (107 against 275 in 0.3 s). Forcing the projection to keep the contact's gap rate
//! (tried: the smallest change of η̇ along the gap's Jacobian) moves the impulse's local
//! velocity into the low modes and spoils the wall strike (its second impact 5.6e-4 s
//! late), so it is not done; the report's re-contact study keeps every mode
//! (`[simulation] modes`), and `tests/exact_contacts.rs` checks that with every mode kept
//! the exact propagation gives DOP853's train on 40 elements.
//!
//! # Quadratures and balances
//! The driver's W = ∫(τ q̇1 − ḋᵀCḋ) and A = ∫τ are computed in closed form too, not from
//! the energy: ∫τ is the integral of an affine functional of z (∫e^{λτ} = (e^{λτ} − 1)/λ);
//! ∫τ q̇1 = τ_c Δq1 − k_p Δ(q1²)/2 − ∫c_j q̇1²; the dissipation ∫η̇ᵀC̃η̇ is the double sum
//! Σ_ij ½Re[c_i c_j Γ_ij φ(λ_i + λ_j) + c_i c̄_j Γ'_ij φ(λ_i + λ̄_j)] with Γ = WᵀC̃W,
//! Γ' = WᵀC̃W̄ and φ(s, τ) = (e^{sτ} − 1)/s (by expm1 where s τ is small). So the energy
//! balance E − W − E(0) measures the consistency of the decomposition, as for the
//! integrators it measures their error.
//!
//! # Sampling
//! The samples are equally spaced, Δt apart; the state y is evaluated only where the
//! driver needs it (at the events and the end). Everything a sample holds is a fixed
//! function of w = (Re E_j, Im E_j)_j, E_j = e^{λ_j τ}, built once per phase
//! (`sampler.rs`):
//!
//! * *Linear rows.* With s_j = ℓ·(c_j W_j) for a functional ℓ of z, ℓ·z(τ) = ℓ·p(τ) +
//!   Σ (Re s_j · Re E_j − Im s_j · Im E_j): the 2k modal coordinates, q1 and q̇1 (the
//!   hub row a of B), the tip's deflection and rate (the tip row of B) and p1 = mᵀη̇. The
//!   accelerations are the τ-derivatives of the rate rows, η̈ = ṗ_v(τ) + Σ Re(c_j λ_j
//!   W_j^v E_j), which equals f̃ − K̃η − C̃η̇ because (λ_j, W_j) is an eigenpair of the first
//!   order form (λW^v = −K̃W^η − C̃W^v) and p is the particular solution: q̈1 = aᵀη̈, the
//!   tip's d̈, and the holding torque hᵀη̈. The integrals (the cyclic η₀'s ∫η̇₀, the hub
//!   signal's ∫ for A or ∫q1, the dissipation's cross terms) have φ(λ, τ) = (E − 1)/λ:
//!   linear in w for |λ| ≥ 100/s (the constant −s/λ folded into the row's polynomial; the
//!   rounding ε|s/λ| stays below 1e-2 ε|s|), by `expm1` for the few slower terms, whose
//!   E − 1 would cancel. So one real matrix–vector product (2k + 11 rows, 2T columns)
//!   gives every linear quantity; T = ½|η̇|² and V = ½Σω²η² follow from z. Only the rows
//!   the joint mode reports are in the map (a locked hub has no angle, rate or
//!   acceleration rows, its values are fixed; a free hub no holding torque; ∫ of the hub
//!   signal only when the quadratures use it, stuck or with k_p; a row that vanishes, as
//!   the dissipation's without damping, is a zero): 7 to 10 of the 11 functionals. The
//!   map is stored by blocks of rows, 16 for the coordinates and 8 for the functionals,
//!   each block's columns contiguous, so that the block's partial sums stay in SSE2
//!   registers over all the active columns and every entry is read once (the stuck joint's
//!   classical modes keep their coordinates' few entries instead: with damping as one pair
//!   of rows per term, η_m and η̇_m by x and y, else as a sparse list). The extremes
//!   search between the samples evaluates the functionals only (no z, no dissipation).
//! * *Set-up.* What does not depend on the phase's start state is found once per joint
//!   mode of a run: the row functionals ℓ·W_j (a phase's row coefficient is then one
//!   product c_j(ℓ·W_j)), and for each dissipation pair whether it takes the product form
//!   and its ½Γ/s (R = (c_ic_j)(½Γ/s)). The quadratic form is packed straight from R.
//! * *Dissipation.* With E_i = x_i + i y_i, Re(R E_iE_j + R' E_iĒ_j) = (R + R')_re x_ix_j +
//!   (R' − R)_re y_iy_j + (R' − R)_im x_iy_j − (R + R')_im y_ix_j, so the product form of D
//!   is the real quadratic form wᵀQw, summed over Q's upper triangle (off-diagonal entries
//!   doubled): (2T)(2T + 1)/2 products. A self-pair E_iĒ_i = |E_i|² (exponent 2 Re λ_i) that
//!   the product-form test admits joins Q's diagonal; the rest stays in φ form (a real
//!   exponent with E_iE_j real, a self-pair's |E_i|² or two real terms, by its real
//!   form). Classical modes couple few pairs: those are a list of the four real
//!   coefficients of (x_ix_j, y_iy_j, x_iy_j, y_ix_j).
//! * *E by recurrence* E(τ + Δt) = E(τ)e^{λΔt}, re-anchored every 32 steps. Once no
//!   event search of the phase will read E again (every signal's sign proven up to the
//!   run's end, no contact gaps: `samples_only`), only the terms the sampler still sums
//!   are carried; the others are filled in (`ExactPropagator::complete_exps`) before the
//!   state is evaluated whole at the end.
//! * *Decayed terms.* |E_j| = e^{Re λ_j τ} only decreases in a stable phase (no Re λ > 0).
//!   Term j is left out of the sums from τ_j = ln(c_j)/Re λ_j on, c_j = min_r
//!   10⁻²⁰·S_r/|s_rj| over the rows r (S_r = |p_r(0)| + Σ_j |s_rj|, the row's size at the
//!   phase start; likewise for D with its pair weights), so what it would still add is
//!   below 10⁻²⁰ S_r. The terms are ordered by τ_j, and a phase sums only the leading
//!   ones: after the friction jumps the high modes (β ω² damping) drop out within tens of
//!   milliseconds, and in the paper's final stuck phase 3 of 20 terms remain after 6 s.
//!   Slow terms (|λ| < 100/s) are never left out. The pairs of D in φ form go with their
//!   terms (their weight |a/s| counts in the terms' c_j): once one of a pair's terms is
//!   left out, φ(s, τ) is its limit −1/s; the pairs, like the quadratic form's, are ordered
//!   by their later term, so that the active ones are a prefix.
//!
//! Measured on the paper's run (10 elements, 5001 samples, 13 phases), in instructions
//! (callgrind: stable on the loaded 2-core machine where wall times vary by 2×;
//! `benches/` for those; a cached run is the difference of three runs and one in a
//! process, divided by two): the samples had cost 8 µs each (the state in the paper's
//! coordinates, O(nT), then the driver's accelerations, energies and the dissipation's
//! double sum). A run with cached decompositions is 24.4 M instructions (25.4 M before
//! the row pairs of classical coordinates and the extremes search's functionals-only
//! evaluations; 27.9 M before the settled signals, the live terms, the sampler's moving
//! count and the driver's one-pass samples; 32.6 M before the block layout, the reported
//! rows only, the per-mode set-up and the φ pairs pruned with their terms): 9.7 M in the
//! sampler's 5 090 evaluations, 1.9 k each (most samples have 2 to 5 active terms, so that
//! the polynomials, the slow φ terms and the dissipation's pairs cost as much as the
//! products), 4.3 M in the phase set-ups (2.2 M of it the samplers'), 5.3 M in the event
//! search, the recurrence of E and the sample loop, 1.9 M turning the sampled rows into
//! outputs, 1.5 M in the driver's record and 1.2 M in its peak search. Beyond 10 s (the
//! final stuck phase, 3 of 20 terms left) a sample costs 2.2 k. A cold run adds 14.3 M
//! for the decompositions (19 M before the split complex LU, the real-by-complex
//! eigenvector products and the banded forms by windows): the two symmetric modal
//! analyses 4.6 M, the real Schur form of the 41 × 41 slip matrix 3.0 M, the complex LU
//! factorizations 2.5 M (the complex Schur form of the same matrix, used before the real
//! one, took 13 M alone). The frictionless undamped run keeps all 20 terms at every
//! sample: 19.8 M instructions cached (30.3 M before the block layout), 22.8 M cold.
//! Wall times: README, "Performance"; there the driver's earlier buffer of outputs,
//! regrown every phase, had cost a third of the wall time in page faults.
//!
//! # Decompositions shared between runs
//! The bases and the solutions of the joint modes depend only on the arm, the kept modes,
//! the hub law and the Rayleigh coefficients, not on the state: a sweep over the object's
//! velocity decomposes the same matrices at every point. They are kept in a process-wide,
//! memory-bounded cache keyed by those exact inputs (bit patterns) and by how each was
//! derived (`cache.rs`; [`CACHE_BYTES`]), so a run gets the very object it would have computed — no result
//! changes (`tests::cached_decompositions_change_no_bit`).
//!
//! # Events
//! The driver's event functions are affine in z: the joint rate s q̇1 − Δ and s q̇1 while
//! slipping, ±τ_friction − τ_s while stuck. Each is g(τ) = p(τ) + Σ Re(s_j e^{λ_j τ}). The
//! first crossing after the phase start is found by marching with steps that cannot jump
//! over a root: with |g''| ≤ L₂ = 2|p₂| + Σ|s_j||λ_j|²e^{Re λ_j τ} on the step, g keeps its
//! sign while |g(τ_a)| + σ g'(τ_a) h − L₂h²/2 > 0 (σ the sign of g(τ_a)); the step is the
//! positive root of that quadratic. Near a tangency the steps shrink geometrically but stay
//! finite; a touch that does not cross is passed, a dip below zero is found. The root is
//! then refined by Brent's method to machine precision, with the same crossing rules as
//! the explicit integrators (direction filter; a crossing within the quiet window after a
//! restart is the start point's own). In a stable phase the bound holds for any span
//! (|E_j| does not grow), so a step that reaches past the sample interval proves the sign
//! up to its end: that reach is kept per signal, and the intervals inside it are not
//! searched again (a stuck joint far from breakaway is checked once; the searched
//! intervals, and so the located times, are those of the plain march). A signal whose
//! polynomial part is a constant p₀ is settled for good once Σ|s_jE_j|₁ < |p₀| (no |E_j|
//! grows, so no later |Σ Re(s_jE_j)| reaches |p₀|): its reach is then unbounded — a stuck
//! joint whose vibration has decayed below the breakaway margin is never searched again
//! (`Signal::sign_settled`; the safe step's own test needs |g| > 2Σ, three times the
//! amplitude, and comes seconds later in a lightly damped stuck phase).
//!
//! The end effector's contacts (a wall, re-contact with the free object) add gaps that
//! are not affine in z: functions of the hub angle q1 and the tip deflection q6 (two
//! signals of the phase) and, for the object, of its straight flight c₀ + ċτ (carried in
//! the state y = (q, v, W, A, c, ċ)). Their march bounds g̈ from the signals' derivative
//! bounds and splits fast terms off as bounded perturbations (`contacts.rs`, derived
//! there). Phases with the end effector *held* on its partner are not served here: the
//! driver runs them on RADAU5 (`dynamics::simulate`), and this propagator refuses them.

mod cache;
mod complex_lu;
mod contacts;
mod modal;
mod sampler;

pub use cache::{CACHE_BYTES, clear_decomposition_cache, decomposition_cache_size};

use super::recontact::{Flight, OBJECT_EVENT};
use super::settings::FiniteMotion;
#[cfg(doc)]
use super::settings::{FULL_BASIS_MAX_ELEMENTS, TRUNCATED_MODES};
use super::simulate::{ArmOutputs, ArmSystem, Emitted, Joint, PropagateError, Propagator};
use super::stops::{GAP_MAX_EVENT, GAP_MIN_EVENT, RELEASE_EVENT, StopSide};
use super::walls::WALL_EVENT;
use crate::friction::JointMode;
use crate::integrate::events::{brent, crosses};
use crate::integrate::{Direction, SampleClock, SampleTimes, Stats, Stop};
use cache::{ArmKey, Recipe};
use contacts::{GAP_DIRECTION, Gap, GapKind, GapMarch};
use modal::{Basis, C64, HubLaw, ModeSolution};
use sampler::Sampler;
use std::sync::Arc;
use thiserror::Error;

/// Errors of the exact propagator.
#[derive(Debug, Error, Clone, PartialEq)]
pub enum ExactError {
    /// The modal decomposition failed.
    #[error("modal decomposition: {0}")]
    Decomposition(String),
    /// The root search exceeded its step budget.
    #[error("event search at t = {} s exceeded {steps} steps in one sample interval", crate::scenario::shown(*time))]
    TooManySteps {
        /// Time reached, s.
        time: f64,
        /// The budget.
        steps: u64,
    },
    /// The closed form produced a non-finite value.
    #[error("non-finite state at t = {} s", crate::scenario::shown(*time))]
    NonFinite {
        /// Time, s.
        time: f64,
    },
}

/// The joint modes that have their own decomposition.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum JointKey {
    Free,
    Slip(i8),
    Stick,
}

impl JointKey {
    fn of(joint: Joint) -> Option<Self> {
        match joint {
            Joint::Free => Some(JointKey::Free),
            Joint::Friction(JointMode::Slip(s)) => Some(JointKey::Slip(s)),
            // A joint held at a stop is locked as a stuck one: the same decomposition.
            Joint::Friction(JointMode::Stick) | Joint::Held(_) => Some(JointKey::Stick),
            Joint::Driven => None,
        }
    }
}

/// Largest number of marching steps in the event search over one sample interval (or up to
/// a located event). A tangency shrinks the steps geometrically and needs tens; 10⁵ bounds
/// a degenerate search at about a second instead of minutes.
const MAX_MARCH_STEPS: u64 = 100_000;
/// Same quiet window as the explicit integrators' default (`Options::event_tol`).
const EVENT_TOL: f64 = 1e-14;

/// An affine functional of z in closed form: g(τ) = p(τ) + Σ Re(s_j e^{λ_j τ})
/// (+ Σ Re(r_j φ(λ_j, τ)) for a functional of the cyclic η₀, [`Signal::with_phi`]).
#[derive(Debug, Clone)]
struct Signal {
    poly: [f64; 3],
    s: Vec<C64>,
    /// r_j of the φ(λ_j, τ) = (e^{λ_j τ} − 1)/λ_j terms (empty for most signals).
    phi: Vec<C64>,
    /// s_j + r_j/λ_j: the coefficients of e^{λ_j τ} once φ is expanded, for the march's
    /// bounds and slopes only (the values keep φ, which does not cancel); empty with `phi`.
    bound: Vec<C64>,
}

impl Signal {
    fn new(
        ell: &[(usize, f64)],
        constant: f64,
        poly: &[[f64; 3]],
        sol: &ModeSolution,
        coef: &[C64],
    ) -> Self {
        let mut p = [constant, 0.0, 0.0];
        for &(c, l) in ell {
            for d in 0..3 {
                p[d] += l * poly[c][d];
            }
        }
        // ℓ by coordinate (each coordinate at most once in `ell`).
        let mut dense: Vec<Option<f64>> = vec![None; poly.len()];
        for &(c, l) in ell {
            debug_assert!(dense[c].is_none());
            dense[c] = Some(l);
        }
        let s = sol
            .terms
            .iter()
            .zip(coef)
            .map(|(t, c)| {
                let mut acc = C64::new(0.0, 0.0);
                for &(i, w) in &t.w {
                    if let Some(l) = dense[i] {
                        acc += w * l;
                    }
                }
                acc * c
            })
            .collect();
        Signal {
            poly: p,
            s,
            phi: Vec::new(),
            bound: Vec::new(),
        }
    }

    /// The signal plus Σ Re(r_j φ(λ_j, τ)): the part of a functional of a cyclic η₀ that
    /// its quadrature carries ([`ModeSolution::integrated_rate`]); φ is evaluated as
    /// there, by `phi_given`, so that the joint's slow decay does not cancel.
    fn with_phi(mut self, r: Vec<C64>, lambda: &[C64]) -> Self {
        self.bound = self
            .s
            .iter()
            .zip(&r)
            .zip(lambda)
            .map(|((s, r), l)| s + r / l)
            .collect();
        self.phi = r;
        self
    }

    /// The coefficients of e^{λ_j τ} for the march's bounds (`bound` where φ terms exist).
    fn exponential_coefficients(&self) -> &[C64] {
        if self.phi.is_empty() {
            &self.s
        } else {
            &self.bound
        }
    }

    /// Whether g keeps its sign for ever from the phase time where E = `e`, in a phase
    /// where no term grows: with a constant polynomial part p0 and no φ terms, every later
    /// |Σ Re(s_j E_j)| is at most Σ |s_j E_j|₁ now (no |E_j| increases), so g has p0's
    /// sign once that bound is below |p0| (with a margin for its rounding).
    fn sign_settled(&self, e: &[C64]) -> bool {
        let [p0, b, c] = self.poly;
        if b != 0.0 || c != 0.0 || !self.phi.is_empty() || p0 == 0.0 {
            return false;
        }
        let bound: f64 = self
            .s
            .iter()
            .zip(e)
            .map(|(s, e)| {
                let x = s * e;
                x.re.abs() + x.im.abs()
            })
            .sum();
        bound * (1.0 + 1e-9) < p0.abs()
    }

    fn value(&self, tau: f64, e: &[C64], lambda: &[C64]) -> f64 {
        let [a, b, c] = self.poly;
        let v =
            a + tau * (b + tau * c) + self.s.iter().zip(e).map(|(s, e)| (s * e).re).sum::<f64>();
        if self.phi.is_empty() {
            return v;
        }
        v + self
            .phi
            .iter()
            .zip(e)
            .zip(lambda)
            .map(|((r, e), l)| (r * phi_given(*l, tau, *e)).re)
            .sum::<f64>()
    }

    /// (g, g').
    fn value_slope(&self, tau: f64, e: &[C64], lambda: &[C64]) -> (f64, f64) {
        let [a, b, c] = self.poly;
        let mut g = a + tau * (b + tau * c);
        let mut gp = b + 2.0 * c * tau;
        for ((s, e), l) in self.s.iter().zip(e).zip(lambda) {
            let se = s * e;
            g += se.re;
            gp += (se * l).re;
        }
        if !self.phi.is_empty() {
            for ((r, e), l) in self.phi.iter().zip(e).zip(lambda) {
                g += (r * phi_given(*l, tau, *e)).re;
                gp += (r * e).re;
            }
        }
        (g, gp)
    }

    /// A step h over which g cannot change sign, from τ with value g, departure sign
    /// `sigma` and E = e^{λτ}, at most `span` ahead. The terms are split at every place of
    /// `order` (ascending |λ|) into slow ones S and fast ones F; with B = Σ_F |s_j E_j| and
    /// L₂ = 2|p₂| + Σ_S |s_j E_j||λ_j|² (|E_j| does not grow for Re λ ≤ 0; a growth factor
    /// is applied otherwise), σg ≥ |g| − 2B + σg_S'h − L₂h²/2 on the step, so each split
    /// gives a valid step; the longest is taken. (Without the split one fast term of tiny
    /// amplitude would set L₂.)
    #[allow(clippy::too_many_arguments)]
    fn safe_step(
        &self,
        tau: f64,
        g: f64,
        sigma: f64,
        e: &[C64],
        lambda: &[C64],
        order: &[usize],
        span: f64,
    ) -> f64 {
        let [_, b, c] = self.poly;
        let coef = self.exponential_coefficients();
        let amplitude = |j: usize| {
            let l = lambda[j];
            let growth = if l.re > 0.0 { (l.re * span).exp() } else { 1.0 };
            let se = coef[j] * e[j];
            (se.re.abs() + se.im.abs()) * growth
        };
        let mut fast: f64 = order.iter().map(|&j| amplitude(j)).sum();
        let mut slope = b + 2.0 * c * tau;
        let mut l2 = 2.0 * c.abs();
        let mut best = 0.0f64;
        // cut = 0: every term fast; cut = len: every term slow (the plain bound).
        for cut in 0..=order.len() {
            if cut > 0 {
                let j = order[cut - 1];
                let a = amplitude(j);
                slope += (coef[j] * e[j] * lambda[j]).re;
                l2 += a * lambda[j].norm_sqr();
                fast -= a;
            }
            let fast = if cut == order.len() {
                0.0
            } else {
                fast.max(0.0)
            };
            let margin = g.abs() - 2.0 * fast;
            if margin < 0.0 || (margin == 0.0 && fast > 0.0) {
                continue;
            }
            best = best.max(safe_step(margin, sigma * slope, l2));
        }
        best
    }

    /// ∫₀^τ g.
    fn integral(&self, tau: f64, e: &[C64], lambda: &[C64]) -> f64 {
        let [a, b, c] = self.poly;
        let mut v = tau * (a + tau * (b / 2.0 + tau * c / 3.0));
        for ((s, e), l) in self.s.iter().zip(e).zip(lambda) {
            v += (s * (e - C64::new(1.0, 0.0)) / l).re;
        }
        v
    }
}

/// φ(s, τ) = (e^{sτ} − 1)/s, accurate for small |sτ| (τ for s = 0).
fn phi(s: C64, tau: f64) -> C64 {
    if s.norm() == 0.0 {
        return C64::new(tau, 0.0);
    }
    let (x, y) = (s.re * tau, s.im * tau);
    let half = (0.5 * y).sin();
    let em1 = C64::new(x.exp_m1() * y.cos() - 2.0 * half * half, x.exp() * y.sin());
    em1 / s
}

/// φ(s, τ) given e^{sτ}: (e^{sτ} − 1)/s where that does not cancel, else [`phi`]
/// (with its real form for real s).
fn phi_given(s: C64, tau: f64, est: C64) -> C64 {
    if (s.re.abs() + s.im.abs()) * tau >= 0.5 {
        (est - C64::new(1.0, 0.0)) / s
    } else if s.im == 0.0 {
        if s.re == 0.0 {
            C64::new(tau, 0.0)
        } else {
            C64::new((s.re * tau).exp_m1() / s.re, 0.0)
        }
    } else {
        phi(s, tau)
    }
}

/// The dissipation ∫₀^τ η̇ᵀC̃η̇ of one phase in closed form.
#[derive(Debug, Clone)]
struct Dissipation {
    linear: f64,
    /// 2 c_j p_vᵀC̃W_j per term (multiplies φ(λ_j, τ)).
    cross: Vec<C64>,
    /// (i, j, R, R') with R = ½c_i c_j Γ_ij/(λ_i + λ_j), R' likewise for λ_i + λ̄_j.
    products: Vec<(usize, usize, C64, C64)>,
    /// The same as dense T × T matrices (row-major) when most pairs are coupled
    /// (non-classical modes): Σ_i E_i (R E + R' Ē)_i.
    dense: Option<(Vec<C64>, Vec<C64>)>,
    /// (i, j, a, s, conjugate) for the pairs evaluated through φ(s, τ) directly, with
    /// e^{sτ} = E_i E_j, or E_i Ē_j when `conjugate`.
    direct: Vec<(usize, usize, C64, C64, bool)>,
    constant: f64,
}

/// The phase constants.
struct Phase {
    t0: f64,
    joint: Joint,
    sol: Arc<ModeSolution>,
    basis: Arc<Basis>,
    /// B p(τ): the polynomial part in the paper's coordinates (2n entries).
    poly_physical: Vec<[f64; 3]>,
    coef: Vec<C64>,
    lambda: Vec<C64>,
    /// Stuck joint angle, rad.
    locked_angle: f64,
    q1_start: f64,
    w_start: f64,
    a_start: f64,
    law: HubLaw,
    /// q1 (free hub) or the holding torque (stuck).
    hub_signal: Signal,
    dissipation: Dissipation,
    /// Event signals: (driver's event index, signal, constant subtracted, accepted direction).
    events: Vec<(usize, Signal, Direction)>,
    quiet: f64,
    /// Term indices by ascending |λ| (for the event bound's slow/fast split).
    order: Vec<usize>,
    /// Per event signal: phase time up to which its sign is proven constant.
    clear_until: Vec<f64>,
    /// Whether no term grows (Re λ ≤ 0): a safe step then holds for any span.
    stable: bool,
    sampler: Sampler,
    /// The end effector's free contact gaps (wall, object; `contacts.rs`), and the hub
    /// angle q1 and tip deflection q6 as signals (their inputs; None without gaps).
    gaps: Vec<Gap>,
    contact_signals: Option<(Signal, Signal)>,
    /// The free object's centre and velocity at the phase start (re-contact on): it flies
    /// straight in a free phase.
    object: Option<Flight>,
}

/// The exact propagator ([module docs](self)).
pub(crate) struct ExactPropagator {
    t: f64,
    t_end: f64,
    y: Vec<f64>,
    n: usize,
    alpha: f64,
    beta: f64,
    free_basis: Option<Arc<Basis>>,
    locked_basis: Option<Arc<Basis>>,
    solutions: Vec<(JointKey, Arc<ModeSolution>)>,
    templates: Vec<(JointKey, Arc<Template>)>,
    arm_key: ArmKey,
    phase: Option<Phase>,
    finished: bool,
    pending_restart: bool,
    stats: Stats,
    // scratch: E at the current time, at the next stop, and for the event search
    e: Vec<C64>,
    e_next: Vec<C64>,
    e_march: Vec<C64>,
    e_tmp: Vec<C64>,
    /// e^{λ dt} for the sample interval dt, and how many steps have used it since E was
    /// last evaluated directly.
    step_factor: Vec<C64>,
    sample_interval: f64,
    recurrences: u32,
    /// Whether `e` holds only the terms the sampler still uses (a phase whose events are
    /// all excluded up to the run's end: [`samples_only`]); [`ExactPropagator::complete_exps`]
    /// fills in the others.
    partial: bool,
    /// Flexible modes kept per joint mode (None: all). A truncated basis samples from the
    /// modal coordinates ([`ExactPropagator::outputs_at`]), not from the state.
    modes: Option<usize>,
    /// Energy (J) and angular momentum (kg m²/s) dropped by the truncation so far.
    truncation: (f64, f64),
    /// Physical minus modal energy and momentum of the state at the last event.
    end_defect: (f64, f64),
}

/// E is evaluated directly at least every this many sample steps (the recurrence
/// E(τ + dt) = E(τ) e^{λ dt} otherwise: no sin/cos per sample).
const RECURRENCE_SPAN: u32 = 32;

impl ExactPropagator {
    pub(crate) fn new(
        sys: &mut ArmSystem,
        motion: &FiniteMotion,
        sample_interval: f64,
        t0: f64,
        y0: &[f64],
        t_end: f64,
    ) -> Result<Self, ExactError> {
        let (alpha, beta) = sys.eq.damping().map_or((0.0, 0.0), |d| {
            (d.mass_coefficient, d.stiffness_coefficient)
        });
        let modes = motion.settings.kept_modes(sys.eq.mesh().elements);
        let mut p = ExactPropagator {
            t: t0,
            t_end,
            y: y0.to_vec(),
            n: sys.n,
            alpha,
            beta,
            free_basis: None,
            locked_basis: None,
            solutions: Vec::new(),
            templates: Vec::new(),
            arm_key: ArmKey::of(&sys.eq, modes),
            phase: None,
            finished: false,
            pending_restart: false,
            stats: Stats::default(),
            e: Vec::new(),
            e_next: Vec::new(),
            e_march: Vec::new(),
            e_tmp: Vec::new(),
            step_factor: Vec::new(),
            sample_interval,
            recurrences: 0,
            partial: false,
            modes,
            truncation: (0.0, 0.0),
            end_defect: (0.0, 0.0),
        };
        p.start(sys)?;
        Ok(p)
    }

    fn solution(
        &mut self,
        sys: &ArmSystem,
        key: JointKey,
    ) -> Result<(Arc<ModeSolution>, Arc<Basis>), ExactError> {
        let locked = key == JointKey::Stick;
        let (arm, modes) = (self.arm_key, self.modes);
        let basis = if locked {
            if self.locked_basis.is_none() {
                self.locked_basis = Some(cache::basis(arm, Recipe::LockedBasis, || {
                    Basis::locked(&sys.eq, modes)
                })?);
            }
            self.locked_basis.clone()
        } else {
            if self.free_basis.is_none() {
                self.free_basis = Some(cache::basis(arm, Recipe::FreeBasis, || {
                    Basis::free(&sys.eq, modes)
                })?);
            }
            self.free_basis.clone()
        }
        .expect("basis just built");
        if let Some((_, s)) = self.solutions.iter().find(|(k, _)| *k == key) {
            return Ok((s.clone(), basis));
        }
        let other = match key {
            JointKey::Slip(s) => self
                .solutions
                .iter()
                .find(|(k, _)| *k == JointKey::Slip(-s))
                .map(|(_, sol)| sol.clone()),
            _ => None,
        };
        // Each recipe names exactly what is computed (the second slip direction from the
        // first one's decomposition), so a cached solution is the one this run would build.
        let (alpha, beta) = (self.alpha, self.beta);
        let sol = match (locked, other, key) {
            (true, _, _) => cache::solution(arm, Recipe::locked(alpha, beta), || {
                ModeSolution::locked(&basis, alpha, beta)
            })?,
            (false, Some(sol), JointKey::Slip(s)) => {
                let from = hub_law(sys, JointKey::Slip(-s));
                let torque = hub_law(sys, key).torque;
                cache::solution(arm, Recipe::retorqued(from, alpha, beta, torque), || {
                    sol.with_torque(&basis, torque)
                })?
            }
            (false, _, _) => {
                let law = hub_law(sys, key);
                cache::solution(arm, Recipe::moving(law, alpha, beta), || {
                    ModeSolution::moving(&basis, law, alpha, beta)
                })?
            }
        };
        self.solutions.push((key, sol.clone()));
        Ok((sol, basis))
    }

    /// Builds the phase from (t, y) in the system's joint mode.
    fn start(&mut self, sys: &mut ArmSystem) -> Result<(), ExactError> {
        let n = self.n;
        self.finished = self.t >= self.t_end;
        self.pending_restart = false;
        if !self.y.iter().all(|x| x.is_finite()) {
            return Err(ExactError::NonFinite { time: self.t });
        }
        let key = JointKey::of(sys.joint).ok_or_else(|| {
            ExactError::Decomposition("a driven hub is not piecewise linear".into())
        })?;
        if sys.on_wall || sys.on_object {
            // (The driver hands held phases to RADAU5.)
            return Err(ExactError::Decomposition(
                "a contact held on the wall or the face is a configuration-dependent constraint"
                    .into(),
            ));
        }
        let (sol, basis) = self.solution(sys, key)?;
        let k = basis.k;
        let mut z0 = vec![0.0; 2 * k];
        basis.project(&self.y[..n], &mut z0[..k]);
        basis.project(&self.y[n..2 * n], &mut z0[k..]);
        if self.modes.is_some() {
            // What the truncated basis cannot hold is dropped here: book its energy and
            // momentum, so that the balances still measure the propagation.
            let (q, v) = (&self.y[..n], &self.y[n..2 * n]);
            let physical_energy = sys.eq.kinetic_energy(q, v) + sys.eq.strain_energy(q);
            let physical_momentum = sys.eq.angular_momentum(q, v);
            let (eta, eta_dot) = z0.split_at(k);
            let modal_energy = 0.5 * eta_dot.iter().map(|x| x * x).sum::<f64>()
                + 0.5
                    * eta
                        .iter()
                        .zip(&basis.omega2)
                        .map(|(x, w2)| w2 * x * x)
                        .sum::<f64>();
            let modal_momentum: f64 = basis.momentum.iter().zip(eta_dot).map(|(a, b)| a * b).sum();
            // The difference of the physical and modal evaluations of the last phase's end
            // state is round-off of the physical strain energy on a fine mesh (ε‖K‖‖q‖²,
            // ‖K‖ ~ N³), not a loss: it cancels against the same difference here.
            let (de, dh) = std::mem::take(&mut self.end_defect);
            self.truncation.0 += physical_energy - modal_energy - de;
            self.truncation.1 += physical_momentum - modal_momentum - dh;
            // The state is what the basis holds from here on (a locked hub keeps its angle).
            let q1 = self.y[0];
            let (mut q, mut v) = (vec![0.0; n], vec![0.0; n]);
            basis.expand(&z0[..k], &mut q);
            basis.expand(&z0[k..], &mut v);
            if !basis.rigid {
                q[0] = q1;
                v[0] = 0.0;
            }
            self.y[..n].copy_from_slice(&q);
            self.y[n..2 * n].copy_from_slice(&v);
        }
        let (poly, coef) = sol.phase(&z0)?;
        let mut poly_physical = vec![[0.0; 3]; 2 * n];
        for d in 0..3 {
            let pos: Vec<f64> = poly[..k].iter().map(|p| p[d]).collect();
            let vel: Vec<f64> = poly[k..].iter().map(|p| p[d]).collect();
            let (mut q, mut v) = (vec![0.0; n], vec![0.0; n]);
            basis.expand(&pos, &mut q);
            basis.expand(&vel, &mut v);
            for i in 0..n {
                poly_physical[i][d] = q[i];
                poly_physical[n + i][d] = v[i];
            }
        }
        let lambda: Vec<C64> = sol.terms.iter().map(|t| t.lambda).collect();
        let locked = key == JointKey::Stick;
        let law = if locked {
            HubLaw {
                torque: 0.0,
                stiffness: 0.0,
                damping: 0.0,
            }
        } else {
            hub_law(sys, key)
        };
        // q1 (free hub) or the holding torque hᵀη̈ = hᵀ(−K̃η − C̃η̇) (stuck).
        let hub_ell: Vec<(usize, f64)> = if locked {
            (0..k)
                .flat_map(|i| {
                    let h = basis.hold[i];
                    [
                        (i, -h * sol.stiffness[i * k + i]),
                        (k + i, -h * sol.damping[i * k + i]),
                    ]
                })
                .collect()
        } else {
            (0..k).map(|i| (i, basis.hub[i])).collect()
        };
        let hub_signal = Signal::new(&hub_ell, 0.0, &poly, &sol, &coef);
        // The cyclic η₀'s quadrature coefficients, for the stop gaps and the contact
        // signals (found once, where either needs them).
        let rate_cell = std::cell::OnceCell::new();
        let rate_phi = || rate_cell.get_or_init(|| sol.integrated_rate_coefficients(&coef));
        let mut events = Vec::new();
        match (sys.joint, sys.friction) {
            (Joint::Friction(JointMode::Slip(s)), Some(f)) => {
                let rate: Vec<(usize, f64)> =
                    (0..k).map(|i| (k + i, s as f64 * basis.hub[i])).collect();
                events.push((
                    0,
                    Signal::new(&rate, -f.stick_band, &poly, &sol, &coef),
                    Direction::Falling,
                ));
                events.push((
                    1,
                    Signal::new(&rate, 0.0, &poly, &sol, &coef),
                    Direction::Falling,
                ));
            }
            (Joint::Friction(JointMode::Stick), Some(f)) => {
                let motor = sys.control.map_or(0.0, |c| c.torque(self.y[0], 0.0));
                let plus: Vec<(usize, f64)> = hub_ell.clone();
                let minus: Vec<(usize, f64)> = hub_ell.iter().map(|&(c, l)| (c, -l)).collect();
                events.push((
                    0,
                    Signal::new(&plus, -motor - f.static_torque, &poly, &sol, &coef),
                    Direction::Rising,
                ));
                events.push((
                    0,
                    Signal::new(&minus, motor - f.static_torque, &poly, &sol, &coef),
                    Direction::Rising,
                ));
            }
            _ => {}
        }
        if let Some(stop) = sys.stop {
            let motor = sys.control.map_or(0.0, |c| c.torque(self.y[0], 0.0));
            match sys.joint {
                // Release: σR = σ(τ_hold − τ_motor) rising through 0.
                Joint::Held(side) => {
                    let sigma = side.sign();
                    let ell: Vec<(usize, f64)> =
                        hub_ell.iter().map(|&(c, l)| (c, sigma * l)).collect();
                    events.push((
                        RELEASE_EVENT,
                        Signal::new(&ell, -sigma * motor, &poly, &sol, &coef),
                        Direction::Rising,
                    ));
                }
                // Gaps σ(θ − q1), q1 = aᵀη (with a cyclic η₀'s quadrature terms): an impact
                // when one falls through 0.
                j if !j.is_locked() => {
                    let phi = rate_phi();
                    for (index, side) in [
                        (GAP_MAX_EVENT, StopSide::Max),
                        (GAP_MIN_EVENT, StopSide::Min),
                    ] {
                        let Some(bound) = stop.bound(side) else {
                            continue;
                        };
                        let sigma = side.sign();
                        let ell: Vec<(usize, f64)> =
                            hub_ell.iter().map(|&(c, l)| (c, -sigma * l)).collect();
                        let mut signal = Signal::new(&ell, sigma * bound, &poly, &sol, &coef);
                        if let Some(r) = phi {
                            let a0 = -sigma * basis.hub[0];
                            signal = signal.with_phi(r.iter().map(|x| x * a0).collect(), &lambda);
                        }
                        events.push((index, signal, Direction::Falling));
                    }
                }
                _ => {}
            }
        }
        let mut gaps = Vec::new();
        if let (Some(wall), false) = (sys.wall, sys.on_wall) {
            gaps.push(Gap {
                index: WALL_EVENT,
                kind: GapKind::Wall {
                    wall,
                    length: sys.eq.mesh().length,
                },
                offset: sys.wall_offset,
            });
        }
        let object = sys.flight(&self.y);
        if let (Some(contact), Some(f), false, false) =
            (sys.object, object, sys.on_object, sys.object_gone)
        {
            gaps.push(Gap {
                index: OBJECT_EVENT,
                kind: GapKind::Object {
                    flight: f,
                    contact,
                    length: sys.eq.mesh().length,
                },
                offset: sys.object_offset,
            });
        }
        // q1 and q6 as signals (with a cyclic η₀'s quadrature terms): the contact gaps'
        // inputs, built only for a phase that has gaps.
        let contact_signals = if gaps.is_empty() {
            None
        } else {
            let tip = sys.eq.mesh().tip();
            let phi = rate_phi();
            let with_phi = |signal: Signal, a0: f64| match phi {
                Some(r) if a0 != 0.0 => {
                    signal.with_phi(r.iter().map(|x| x * a0).collect(), &lambda)
                }
                _ => signal,
            };
            let q1_signal = if locked {
                Signal::new(&[], self.y[0], &poly, &sol, &coef)
            } else {
                let ell: Vec<(usize, f64)> = (0..k).map(|i| (i, basis.hub[i])).collect();
                with_phi(Signal::new(&ell, 0.0, &poly, &sol, &coef), basis.hub[0])
            };
            let tip_row: Vec<(usize, f64)> = (0..k)
                .map(|i| (i, basis.to_q[tip * k + i]))
                .filter(|&(_, a)| a != 0.0)
                .collect();
            let q6_signal = with_phi(
                Signal::new(&tip_row, 0.0, &poly, &sol, &coef),
                if basis.rigid {
                    basis.to_q[tip * k]
                } else {
                    0.0
                },
            );
            Some((q1_signal, q6_signal))
        };
        let template = match self.templates.iter().find(|(t, _)| *t == key) {
            Some((_, t)) => t.clone(),
            None => {
                let t = Arc::new(Template::new(&sol, &basis, sys.eq.mesh().tip()));
                self.templates.push((key, t.clone()));
                t
            }
        };
        let dissipation = dissipation_of(&sol, &template.pairs, &poly, &coef, k);
        let w = 4.0 * f64::EPSILON * self.t.abs().max(1.0) + EVENT_TOL;
        // E at τ = 0.
        self.e = vec![C64::new(1.0, 0.0); sol.terms.len()];
        self.e_next = self.e.clone();
        self.e_march = self.e.clone();
        self.e_tmp = self.e.clone();
        self.step_factor = self.e.clone();
        fill_exps(&lambda, self.sample_interval, &mut self.step_factor);
        self.recurrences = RECURRENCE_SPAN;
        self.partial = false;
        let mut order: Vec<usize> = (0..lambda.len()).collect();
        order.sort_by(|&i, &j| lambda[i].norm().total_cmp(&lambda[j].norm()));
        let sampler = Sampler::new(
            &sol,
            &basis,
            &template.rows,
            &poly,
            &coef,
            sys.eq.mesh().tip(),
            &hub_signal,
            &dissipation,
            locked,
            locked || law.stiffness != 0.0,
        );
        self.phase = Some(Phase {
            clear_until: vec![f64::NEG_INFINITY; events.len()],
            stable: lambda.iter().all(|l| l.re <= 0.0),
            sampler,
            gaps,
            contact_signals,
            object,
            t0: self.t,
            joint: sys.joint,
            locked_angle: self.y[0],
            q1_start: self.y[0],
            w_start: self.y[2 * n],
            a_start: self.y[2 * n + 1],
            law,
            hub_signal,
            dissipation,
            events,
            quiet: 10.0 * w,
            order,
            sol,
            basis,
            poly_physical,
            coef,
            lambda,
        });
        Ok(())
    }

    /// The state y = (q, v, W, A) at phase time τ into `out` (uses `self.e` for τ).
    /// E at phase time τ for the terms the recurrence left stale (`partial`), before `e`
    /// is read whole.
    fn complete_exps(&mut self, tau: f64) {
        if std::mem::take(&mut self.partial) {
            let phase = self.phase.as_ref().expect("phase");
            for &j in phase.sampler.dropped() {
                self.e[j] = exp_at(phase.lambda[j], tau);
            }
        }
    }

    fn state_at(&mut self, tau: f64, out: &mut [f64]) {
        self.stats.evaluations += 1;
        let phase = self.phase.as_ref().expect("phase");
        let n = self.n;
        let sol = &phase.sol;
        let k = sol.k;
        // x = B p(τ) + Σ Re(c_j E_j B W_j) (+ B's hub column × the integrated rate).
        let x = &mut out[..2 * n];
        for (i, xi) in x.iter_mut().enumerate() {
            let [a, b, c] = phase.poly_physical[i];
            *xi = a + tau * (b + tau * c);
        }
        for (j, (c, e)) in phase.coef.iter().zip(&self.e).enumerate() {
            let ce = c * e;
            let (re, im) = (
                &sol.physical_re[j * 2 * n..(j + 1) * 2 * n],
                &sol.physical_im[j * 2 * n..(j + 1) * 2 * n],
            );
            for ((xi, r), m) in x.iter_mut().zip(re).zip(im) {
                *xi += ce.re * r - ce.im * m;
            }
        }
        let rate = sol.integrated_rate(&phase.coef, &self.e, tau);
        if rate != 0.0 {
            for r in 0..n {
                x[r] += phase.basis.to_q[r * k] * rate;
            }
        }
        let (w, a) = self.quadratures(tau, out[0]);
        if phase.joint.is_locked() {
            out[0] = phase.locked_angle;
            out[n] = 0.0;
        }
        out[2 * n] = w;
        out[2 * n + 1] = a;
        if let Some(f) = self.phase.as_ref().and_then(|p| p.object) {
            let c = flight_at(&f, tau);
            out[2 * n + 2..2 * n + 6].copy_from_slice(&[
                c.position[0],
                c.position[1],
                c.velocity[0],
                c.velocity[1],
            ]);
        }
    }

    /// The quadratures (W, A) at phase time τ with joint angle q1 (uses `self.e`).
    fn quadratures(&self, tau: f64, q1: f64) -> (f64, f64) {
        let phase = self.phase.as_ref().expect("phase");
        let lambda = &phase.lambda;
        let d = dissipated(&phase.dissipation, tau, &self.e, lambda);
        let hub_integral = phase.hub_signal.integral(tau, &self.e, lambda);
        quadratures(phase, tau, q1, d, hub_integral)
    }

    /// The sampled quantities at phase time τ from the modal coordinates z = (η, η̇)
    /// (uses `self.e`), by the phase's [`Sampler`]: with the M₀-orthonormal, K-orthogonal
    /// basis, T = ½|η̇|², V = ½Σω²η², and the angle, tip, rates, accelerations, p1 and
    /// the quadratures as rows of one real map of w = (Re E, Im E).
    /// Unless `full`, the energies, the work and the angular impulse are not evaluated
    /// (NaN): the extremes search ([`Propagator::phase_outputs`]) needs none of them.
    fn outputs_at(&mut self, sys: &ArmSystem, tau: f64, full: bool) -> ArmOutputs {
        self.stats.evaluations += 1;
        let phase = self.phase.as_mut().expect("phase");
        let basis = &phase.basis;
        let k = basis.k;
        let v = phase.sampler.eval(tau, &self.e, &phase.lambda, full);
        let (eta, eta_dot) = v.z.split_at(k);
        let stuck = phase.joint.is_locked();
        let (q1, q1dot, q1ddot) = if stuck {
            (phase.locked_angle, 0.0, 0.0)
        } else {
            (v.joint_angle, v.joint_rate, v.joint_acceleration)
        };
        let (kinetic, strain) = if full {
            (
                0.5 * sampler::dot(eta_dot, eta_dot),
                0.5 * weighted_squares(&basis.omega2, eta),
            )
        } else {
            (f64::NAN, f64::NAN)
        };
        let motor = sys.control.map_or(0.0, |c| c.torque(q1, q1dot));
        let (torque, friction, stop) = match (sys.joint, sys.friction) {
            (Joint::Friction(JointMode::Stick), _) => (v.hold, v.hold - motor, 0.0),
            // The stop carries the holding torque (held has priority over friction).
            (Joint::Held(_), _) => (v.hold, 0.0, v.hold - motor),
            (Joint::Friction(JointMode::Slip(s)), Some(f)) => {
                let fr = f.slip_torque(s, q1dot);
                (motor + fr, fr, 0.0)
            }
            _ => (motor, 0.0, 0.0),
        };
        let (tip, tip_rate, tip_acceleration, momentum) =
            (v.tip, v.tip_rate, v.tip_acceleration, v.momentum);
        let (d, hub_integral) = (v.dissipated, v.hub_integral);
        let (work, angular_impulse) = if full {
            quadratures(phase, tau, q1, d, hub_integral)
        } else {
            (f64::NAN, f64::NAN)
        };
        ArmOutputs {
            joint_angle: q1,
            joint_rate: q1dot,
            tip_deflection: tip,
            tip_rate,
            joint_acceleration: q1ddot,
            tip_acceleration,
            tip_axial: sys.eq.mesh().length,
            kinetic_energy: kinetic,
            strain_energy: strain,
            angular_momentum: momentum,
            hub_torque: torque,
            friction_torque: friction,
            motor_torque: motor,
            stop_torque: stop,
            work,
            angular_impulse,
            object: phase.object.map(|f| flight_at(&f, tau)),
        }
    }

    /// Earliest accepted crossing in (τa, τb]: (event index, τ, direction).
    fn find_event(
        &mut self,
        tau_a: f64,
        tau_b: f64,
    ) -> Result<Option<(usize, f64, Direction)>, ExactError> {
        let phase = self.phase.as_ref().expect("phase");
        // E at τ_b: the next sample's, reused by the caller when no event is found. One
        // sample interval on: by the recurrence (the interval's rounding, ~ε τ, moves the
        // fastest phase by ε τ |λ| per step), re-anchored every RECURRENCE_SPAN steps.
        let dt = self.sample_interval;
        let one_step = ((tau_b - tau_a) - dt).abs() <= 8.0 * f64::EPSILON * tau_b.abs().max(1.0);
        // Once no event search of the phase reads E again, only the terms the samples
        // still use are carried (`partial`: the others are stale until `complete_exps`).
        let live = samples_only(phase, self.t_end - phase.t0)
            .then(|| phase.sampler.live())
            .filter(|live| live.len() < self.e.len());
        self.partial |= live.is_some();
        if one_step && self.recurrences < RECURRENCE_SPAN {
            match live {
                Some(live) => {
                    let (next, e, m) = (&mut self.e_next[..], &self.e[..], &self.step_factor[..]);
                    for &j in live {
                        next[j] = e[j] * m[j];
                    }
                }
                None => {
                    for ((n, e), m) in self.e_next.iter_mut().zip(&self.e).zip(&self.step_factor) {
                        *n = e * m;
                    }
                }
            }
            self.recurrences += 1;
        } else {
            match live {
                Some(live) => {
                    for &j in live {
                        self.e_next[j] = exp_at(phase.lambda[j], tau_b);
                    }
                }
                None => fill_exps(&phase.lambda, tau_b, &mut self.e_next),
            }
            self.recurrences = 0;
        }
        let mut best: Option<(usize, f64, Direction)> = None;
        let phase = self.phase.as_mut().expect("phase");
        for (slot, (index, sig, dir)) in phase.events.iter().enumerate() {
            let start = tau_a.max(phase.quiet);
            if start >= tau_b {
                continue;
            }
            let upper = best.map_or(tau_b, |(_, t, _)| t);
            // A safe step from an earlier search reaches past this interval: no crossing.
            if upper < phase.clear_until[slot] {
                continue;
            }
            if start.to_bits() == tau_a.to_bits() {
                self.e_march.copy_from_slice(&self.e);
            } else {
                fill_exps(&phase.lambda, start, &mut self.e_march);
            }
            let march = March {
                signal: sig,
                lambda: &phase.lambda,
                order: &phase.order,
                t0: phase.t0,
                direction: *dir,
                stable: phase.stable,
            };
            let end = (upper.to_bits() == tau_b.to_bits()).then_some(&self.e_next[..]);
            let (found, steps, clear) =
                march.first_crossing(start, upper, end, &mut self.e_march, &mut self.e_tmp)?;
            phase.clear_until[slot] = clear;
            self.stats.event_evaluations += steps;
            if let Some((root, direction)) = found {
                best = Some((*index, root, direction));
            }
        }
        // The contact gaps (nonlinear in q1, q6: `contacts.rs`), up to the earliest event.
        let phase = self.phase.as_ref().expect("phase");
        for gap in &phase.gaps {
            let (q1, q6) = phase
                .contact_signals
                .as_ref()
                .expect("a phase with gaps has their signals");
            let start = tau_a.max(phase.quiet);
            let upper = best.map_or(tau_b, |(_, t, _)| t);
            if start >= upper {
                continue;
            }
            if start.to_bits() == tau_a.to_bits() {
                self.e_march.copy_from_slice(&self.e);
            } else {
                fill_exps(&phase.lambda, start, &mut self.e_march);
            }
            let march = GapMarch {
                gap: *gap,
                q1,
                q6,
                lambda: &phase.lambda,
                order: &phase.order,
                t0: phase.t0,
            };
            let (found, steps) =
                march.first_crossing(start, upper, &mut self.e_march, &mut self.e_tmp)?;
            self.stats.event_evaluations += steps;
            if let Some(root) = found {
                best = Some((gap.index, root, GAP_DIRECTION));
            }
        }
        Ok(best)
    }
}

/// (W, A) at phase time τ from q1, the dissipation D = ∫η̇ᵀC̃η̇ and the integral of the
/// phase's hub signal (q1, or the holding torque when stuck).
fn quadratures(phase: &Phase, tau: f64, q1: f64, d: f64, hub_integral: f64) -> (f64, f64) {
    match phase.joint {
        j if j.is_locked() => (phase.w_start - d, phase.a_start + hub_integral),
        _ => {
            let (l, q10) = (phase.law, phase.q1_start);
            let int_q1 = if l.stiffness != 0.0 {
                hub_integral
            } else {
                0.0
            };
            (
                phase.w_start + l.torque * (q1 - q10)
                    - 0.5 * l.stiffness * (q1 * q1 - q10 * q10)
                    - d,
                phase.a_start + l.torque * tau - l.damping * (q1 - q10) - l.stiffness * int_q1,
            )
        }
    }
}

/// Σ w_i x_i² with four partial sums.
fn weighted_squares(w: &[f64], x: &[f64]) -> f64 {
    // Entry i into acc[i % 4], by whole chunks (vectorized) and the remainder.
    let mut acc = [0.0; 4];
    let n = w.len().min(x.len());
    let (cw, cx) = (w[..n].chunks_exact(4), x[..n].chunks_exact(4));
    let (rw, rx) = (cw.remainder(), cx.remainder());
    for (a, b) in cw.zip(cx) {
        for l in 0..4 {
            acc[l] += a[l] * b[l] * b[l];
        }
    }
    for (l, (a, b)) in rw.iter().zip(rx).enumerate() {
        acc[l] += a * b * b;
    }
    (acc[0] + acc[1]) + (acc[2] + acc[3])
}

/// The search for the first accepted zero crossing of one event signal.
struct March<'a> {
    signal: &'a Signal,
    lambda: &'a [C64],
    order: &'a [usize],
    /// Phase start (for the time in errors and the minimal step), s.
    t0: f64,
    direction: Direction,
    /// No term grows: the last safe step's reach holds beyond `upper` too.
    stable: bool,
}

impl March<'_> {
    /// The first crossing in (start, upper] that `direction` accepts, located to machine
    /// precision: (τ, direction) or None, the number of steps taken, and the phase time up
    /// to which the signal is proven not to change sign when none was found (the reach of
    /// the last safe step; −∞ otherwise). `e` holds e^{λ start} on entry (scratch after);
    /// `end` is e^{λ upper} if known.
    #[allow(clippy::type_complexity)]
    fn first_crossing(
        &self,
        start: f64,
        upper: f64,
        end: Option<&[C64]>,
        e: &mut Vec<C64>,
        tmp: &mut Vec<C64>,
    ) -> Result<(Option<(f64, Direction)>, u64, f64), ExactError> {
        let ends = MarchEnds { start, upper, end };
        march(
            self,
            self.lambda,
            self.t0,
            self.direction,
            self.stable,
            ends,
            e,
            tmp,
        )
    }
}

impl Marched for March<'_> {
    fn value_slope(&self, tau: f64, e: &[C64]) -> (f64, f64) {
        self.signal.value_slope(tau, e, self.lambda)
    }

    fn value(&self, tau: f64, e: &[C64]) -> f64 {
        self.signal.value(tau, e, self.lambda)
    }

    fn safe_step(&self, tau: f64, g: f64, sigma: f64, e: &[C64], span: f64) -> f64 {
        self.signal
            .safe_step(tau, g, sigma, e, self.lambda, self.order, span)
    }

    fn settled(&self, e: &[C64]) -> bool {
        self.signal.sign_settled(e)
    }
}

/// A function g(τ) of a phase searched for its first crossing: an affine event signal
/// ([`March`]) or a contact gap (`contacts::GapMarch`).
trait Marched {
    /// (g, g') at τ, with E = e^{λτ} in `e`.
    fn value_slope(&self, tau: f64, e: &[C64]) -> (f64, f64);
    fn value(&self, tau: f64, e: &[C64]) -> f64;
    /// A step from τ over which g, of value `g` and sign `sigma` there, cannot change
    /// sign (at most `span`).
    fn safe_step(&self, tau: f64, g: f64, sigma: f64, e: &[C64], span: f64) -> f64;
    /// Whether g keeps its sign at every later time of a stable phase.
    fn settled(&self, _e: &[C64]) -> bool {
        false
    }
}

/// The interval (start, upper] a march searches, and e^{λ upper} if known.
#[derive(Clone, Copy)]
struct MarchEnds<'a> {
    start: f64,
    upper: f64,
    end: Option<&'a [C64]>,
}

/// The march (module docs, "Events"): safe steps from `start`, the first crossing that
/// `direction` accepts refined by Brent's method. Returns (τ, direction) or None, the
/// steps taken, and — in a `stable` phase, when none was found — the phase time up to
/// which g is proven not to change sign (−∞ otherwise). `e` holds e^{λ start} on entry
/// (scratch after).
#[allow(clippy::too_many_arguments, clippy::type_complexity)]
fn march<M: Marched>(
    g: &M,
    lambda: &[C64],
    t0: f64,
    direction: Direction,
    stable: bool,
    ends: MarchEnds<'_>,
    e: &mut Vec<C64>,
    tmp: &mut Vec<C64>,
) -> Result<(Option<(f64, Direction)>, u64, f64), ExactError> {
    let MarchEnds { start, upper, end } = ends;
    let mut ta = start;
    let (mut ga, mut gpa) = g.value_slope(ta, e);
    let mut steps = 0u64;
    let mut clear = f64::NEG_INFINITY;
    while ta < upper {
        if stable && g.settled(e) {
            return Ok((None, steps, f64::INFINITY));
        }
        steps += 1;
        if steps > MAX_MARCH_STEPS {
            return Err(ExactError::TooManySteps {
                time: t0 + ta,
                steps: MAX_MARCH_STEPS,
            });
        }
        let sigma = if ga != 0.0 { ga.signum() } else { gpa.signum() };
        let h = g.safe_step(ta, ga, sigma, e, upper - ta);
        // g keeps its (non-zero) sign on [ta, ta + h]; for a stable phase the bound does
        // not depend on the span, so this holds past `upper` as well.
        clear = if stable && ga != 0.0 && h > 0.0 {
            ta + h
        } else {
            f64::NEG_INFINITY
        };
        let min_step = 4.0 * f64::EPSILON * (t0 + ta).abs().max(1.0);
        let tb = (ta + h.max(min_step)).min(upper);
        match end {
            Some(eb) if tb.to_bits() == upper.to_bits() => tmp.copy_from_slice(eb),
            _ => fill_exps(lambda, tb, tmp),
        }
        let (gb, gpb) = g.value_slope(tb, tmp);
        if ga != 0.0 && crosses(ga, gb) {
            let crossing = if ga < 0.0 {
                Direction::Rising
            } else {
                Direction::Falling
            };
            if direction.accepts(crossing) {
                let root = brent(
                    |tau| {
                        fill_exps(lambda, tau, tmp);
                        g.value(tau, tmp)
                    },
                    ta,
                    tb,
                    ga,
                    gb,
                    EVENT_TOL,
                );
                return Ok((Some((root, crossing)), steps, f64::NEG_INFINITY));
            }
        }
        ta = tb;
        ga = gb;
        gpa = gpb;
        std::mem::swap(e, tmp);
    }
    Ok((None, steps, clear))
}

/// The object's straight flight τ after `f` (c̈ = 0 in a free phase).
fn flight_at(f: &Flight, tau: f64) -> Flight {
    Flight {
        position: [
            f.position[0] + f.velocity[0] * tau,
            f.position[1] + f.velocity[1] * tau,
        ],
        velocity: f.velocity,
    }
}

/// E_j = e^{λ_j τ}.
fn fill_exps(lambda: &[C64], tau: f64, e: &mut [C64]) {
    for (e, &l) in e.iter_mut().zip(lambda) {
        *e = exp_at(l, tau);
    }
}

/// e^{λτ}.
fn exp_at(lambda: C64, tau: f64) -> C64 {
    let m = (lambda.re * tau).exp();
    let (s, c) = (lambda.im * tau).sin_cos();
    C64::new(m * c, m * s)
}

/// Whether no event search of the phase reads E again before the run's end (phase time
/// `end`): every event signal proven not to change sign beyond it, and no contact gaps.
fn samples_only(phase: &Phase, end: f64) -> bool {
    phase.gaps.is_empty() && phase.clear_until.iter().all(|&c| c > end)
}

/// Largest h with |g| + g'h − L₂h²/2 > 0 (g' taken towards zero as negative).
fn safe_step(abs_g: f64, slope_away: f64, l2: f64) -> f64 {
    if l2 <= 0.0 {
        return if slope_away >= 0.0 {
            f64::INFINITY
        } else {
            abs_g / -slope_away
        };
    }
    let disc = slope_away * slope_away + 2.0 * l2 * abs_g;
    let h = (slope_away + disc.sqrt()) / l2;
    // Where slope_away < 0 the formula cancels; use the conjugate form.
    if slope_away < 0.0 {
        2.0 * abs_g / (disc.sqrt() - slope_away)
    } else {
        h
    }
}

fn hub_law(sys: &ArmSystem, key: JointKey) -> HubLaw {
    let c = sys.control.unwrap_or_default();
    let mut law = HubLaw {
        torque: c.torque + c.stiffness * c.set_angle,
        stiffness: c.stiffness,
        damping: c.damping,
    };
    if let (JointKey::Slip(s), Some(f)) = (key, sys.friction) {
        law.torque -= s as f64 * f.coulomb_torque;
        law.damping += f.viscous;
    }
    law
}

/// A dissipation pair of terms from its joint mode alone: (Γ_ij, Γ'_ij), the exponents
/// s = λ_i + λ_j and s' = λ_i + λ̄_j, and ½Γ/s, ½Γ'/s' where the pair is summed in the
/// product form ([`product_form`]; None: through φ directly).
#[derive(Debug, Clone, Copy)]
struct PairWeights {
    i: usize,
    j: usize,
    gamma: (C64, C64),
    exponents: (C64, C64),
    product: (Option<C64>, Option<C64>),
}

/// What a phase's set-up takes from its joint mode alone, not from its start state:
/// the dissipation's pairs and the sampler's row functionals ([`sampler::row_functionals`]),
/// found once per joint mode of a run instead of at every phase start.
#[derive(Debug)]
struct Template {
    pairs: Vec<PairWeights>,
    rows: Vec<C64>,
}

impl Template {
    fn new(sol: &ModeSolution, basis: &Basis, tip: usize) -> Self {
        Template {
            pairs: pair_weights(sol),
            rows: sampler::row_functionals(sol, basis, tip),
        }
    }
}

/// The pairs (i, j) with Γ_ij or Γ'_ij non-zero and how each is summed.
fn pair_weights(sol: &ModeSolution) -> Vec<PairWeights> {
    let terms = &sol.terms;
    let nt = terms.len();
    let sizes: Vec<f64> = terms.iter().map(|t| t.lambda.norm()).collect();
    let mut pairs = Vec::new();
    for (i, ti) in terms.iter().enumerate() {
        for (j, tj) in terms.iter().enumerate() {
            let (g, gc) = sol.gamma[i * nt + j];
            let zero = |z: C64| z.re == 0.0 && z.im == 0.0;
            if zero(g) && zero(gc) {
                continue;
            }
            let s1 = ti.lambda + tj.lambda;
            let s2 = ti.lambda + tj.lambda.conj();
            let scale = sizes[i].max(sizes[j]);
            pairs.push(PairWeights {
                i,
                j,
                gamma: (g, gc),
                exponents: (s1, s2),
                product: (
                    product_form(s1, scale).then(|| g * 0.5 / s1),
                    (i != j && product_form(s2, scale)).then(|| gc * 0.5 / s2),
                ),
            });
        }
    }
    pairs
}

#[cfg(test)]
fn dissipation(sol: &ModeSolution, poly: &[[f64; 3]], coef: &[C64], k: usize) -> Dissipation {
    dissipation_of(sol, &pair_weights(sol), poly, coef, k)
}

fn dissipation_of(
    sol: &ModeSolution,
    pairs: &[PairWeights],
    poly: &[[f64; 3]],
    coef: &[C64],
    k: usize,
) -> Dissipation {
    let terms = &sol.terms;
    let cm = &sol.damping;
    // C̃ p_v (the pair weights Γ, Γ' of the terms are the solution's).
    let pv: Vec<f64> = (0..k).map(|i| poly[k + i][0]).collect();
    let cpv: Vec<f64> = (0..k)
        .map(|b| (0..k).map(|a| cm[b * k + a] * pv[a]).sum())
        .collect();
    let linear: f64 = pv.iter().zip(&cpv).map(|(a, b)| a * b).sum();
    let cross: Vec<C64> = terms
        .iter()
        .zip(coef)
        .map(|(t, c)| {
            let mut acc = C64::new(0.0, 0.0);
            for &(i, w) in &t.w {
                if i >= k {
                    acc += w * cpv[i - k];
                }
            }
            acc * c * 2.0
        })
        .collect();
    let mut products = Vec::with_capacity(pairs.len());
    let mut direct = Vec::new();
    let mut constant = 0.0;
    let zero = C64::new(0.0, 0.0);
    for p in pairs {
        let (i, j) = (p.i, p.j);
        let (ci, cj) = (coef[i], coef[j]);
        // R = a/s with a = ½c_i c_j Γ: (c_i c_j)(½Γ/s).
        let (cc, ccb) = (ci * cj, ci * cj.conj());
        let r1 = match p.product.0 {
            Some(h) => cc * h,
            None => {
                direct.push((i, j, cc * p.gamma.0 * 0.5, p.exponents.0, false));
                zero
            }
        };
        let r2 = match p.product.1 {
            Some(h) => ccb * h,
            None => {
                direct.push((i, j, ccb * p.gamma.1 * 0.5, p.exponents.1, true));
                zero
            }
        };
        constant += (r1 + r2).re;
        products.push((i, j, r1, r2));
    }
    let t = terms.len();
    let dense = (products.len() * 4 > t * t).then(|| {
        let mut r1 = vec![C64::new(0.0, 0.0); t * t];
        let mut r2 = r1.clone();
        for &(i, j, a, b) in &products {
            r1[i * t + j] += a;
            r2[i * t + j] += b;
        }
        (r1, r2)
    });
    Dissipation {
        linear,
        cross,
        products,
        dense,
        direct,
        constant,
    }
}

/// Whether a pair with exponent s (term scale |λ|) is summed in the product form
/// R (E_i E_j − 1), R = a/s. That form cancels where |sτ| is small, so slow exponents (the
/// joint's viscous decay, lightly damped self-pairs) go through φ directly instead:
/// |s| below 1e-6 of the terms' size or below [`SLOW_EXPONENT`].
fn product_form(s: C64, scale: f64) -> bool {
    // |s|² against the squared bounds: no square root (hypot) per pair.
    let size2 = s.norm_sqr();
    size2 > (1e-6 * scale).powi(2) && size2 > SLOW_EXPONENT * SLOW_EXPONENT
}

/// Exponents slower than this (1/s) are never put in the product form: over a phase
/// their e^{sτ} − 1 is small and would cancel.
const SLOW_EXPONENT: f64 = 100.0;

fn dissipated(d: &Dissipation, tau: f64, e: &[C64], lambda: &[C64]) -> f64 {
    let mut v = d.linear * tau - d.constant;
    for ((c, l), e) in d.cross.iter().zip(lambda).zip(e) {
        if c.re != 0.0 || c.im != 0.0 {
            v += (c * phi_given(*l, tau, *e)).re;
        }
    }
    match &d.dense {
        Some((r1, r2)) => {
            let t = e.len();
            for (i, ei) in e.iter().enumerate() {
                let (row1, row2) = (&r1[i * t..(i + 1) * t], &r2[i * t..(i + 1) * t]);
                let (mut re, mut im) = (0.0, 0.0);
                for ((a, b), ej) in row1.iter().zip(row2).zip(e) {
                    // a E_j + b Ē_j
                    re += (a.re + b.re) * ej.re - (a.im - b.im) * ej.im;
                    im += (a.im + b.im) * ej.re + (a.re - b.re) * ej.im;
                }
                v += ei.re * re - ei.im * im;
            }
        }
        None => {
            for &(i, j, r1, r2) in &d.products {
                v += (r1 * e[i] * e[j] + r2 * e[i] * e[j].conj()).re;
            }
        }
    }
    for &(i, j, a, s, conjugate) in &d.direct {
        let est = if conjugate {
            e[i] * e[j].conj()
        } else {
            e[i] * e[j]
        };
        v += (a * phi_given(s, tau, est)).re;
    }
    v
}

impl Propagator for ExactPropagator {
    fn advance(
        &mut self,
        sys: &mut ArmSystem,
        clock: &mut SampleClock,
        on_sample: &mut dyn FnMut(f64, Emitted<'_>),
    ) -> Result<Stop, PropagateError> {
        if self.pending_restart {
            self.start(sys)?;
        }
        let tol = |t: f64| 4.0 * f64::EPSILON * t.abs().max(1.0);
        let t0 = self.phase.as_ref().expect("phase").t0;
        // Samples come from the modal coordinates (the phase's sampler); the state y is
        // evaluated only where the driver needs it (events, the end).
        let truncated = self.modes.is_some();
        while let Some(ts) = clock.peek() {
            let d = ts - self.t;
            if d > tol(self.t) {
                break;
            }
            if d.abs() <= tol(self.t) {
                // `self.e` holds E at τ = t − t0 throughout.
                let o = self.outputs_at(sys, self.t - t0, true);
                on_sample(ts, Emitted::Outputs(o));
            }
            clock.pop();
        }
        // `self.y` lags: it holds the state at `self.t` only at stops.
        let mut state_stale = false;
        let mut buf = vec![0.0; self.y.len()];
        loop {
            if self.finished || self.t >= self.t_end {
                self.finished = true;
                if state_stale {
                    self.complete_exps(self.t - t0);
                    self.state_at(self.t - t0, &mut buf);
                    self.y.copy_from_slice(&buf);
                }
                return Ok(Stop::Finished);
            }
            let next = clock.peek().filter(|&ts| ts <= self.t_end);
            let t_next = next.unwrap_or(self.t_end);
            if let Some((index, tau, direction)) = self.find_event(self.t - t0, t_next - t0)? {
                let time = t0 + tau;
                let lambda = &self.phase.as_ref().expect("phase").lambda;
                fill_exps(lambda, tau, &mut self.e);
                self.state_at(tau, &mut buf);
                if !buf.iter().all(|x| x.is_finite()) {
                    return Err(ExactError::NonFinite { time }.into());
                }
                if truncated {
                    let o = self.outputs_at(sys, tau, true);
                    let (q, v) = (&buf[..self.n], &buf[self.n..2 * self.n]);
                    let e = sys.eq.kinetic_energy(q, v) + sys.eq.strain_energy(q);
                    self.end_defect = (
                        e - o.kinetic_energy - o.strain_energy,
                        sys.eq.angular_momentum(q, v) - o.angular_momentum,
                    );
                }
                // Samples up to and including the event time.
                while let Some(ts) = clock.peek() {
                    if ts > time {
                        break;
                    }
                    let o = self.outputs_at(sys, tau, true);
                    on_sample(ts, Emitted::Outputs(o));
                    clock.pop();
                }
                self.y.copy_from_slice(&buf);
                self.t = time;
                self.pending_restart = true;
                return Ok(Stop::Event {
                    index,
                    time,
                    direction,
                });
            }
            let tau = t_next - t0;
            std::mem::swap(&mut self.e, &mut self.e_next);
            if next.is_some() {
                let o = self.outputs_at(sys, tau, true);
                if ![o.joint_angle, o.tip_deflection, o.kinetic_energy, o.work]
                    .iter()
                    .all(|x| x.is_finite())
                {
                    return Err(ExactError::NonFinite { time: t_next }.into());
                }
                self.t = t_next;
                state_stale = true;
                on_sample(t_next, Emitted::Outputs(o));
                clock.pop();
                continue;
            }
            self.complete_exps(tau);
            self.state_at(tau, &mut buf);
            if !buf.iter().all(|x| x.is_finite()) {
                return Err(ExactError::NonFinite { time: t_next }.into());
            }
            self.y.copy_from_slice(&buf);
            self.t = t_next;
            state_stale = false;
            if t_next >= self.t_end {
                self.finished = true;
            }
        }
    }

    fn time(&self) -> f64 {
        self.t
    }

    fn state(&self) -> &[f64] {
        &self.y
    }

    fn restart(&mut self, sys: &mut ArmSystem, t: f64, y: &[f64]) -> Result<(), PropagateError> {
        self.t = t;
        self.y.copy_from_slice(y);
        self.start(sys)?;
        Ok(())
    }

    fn stats(&self) -> Stats {
        self.stats
    }

    fn truncation(&self) -> Option<(usize, f64, f64)> {
        self.modes
            .map(|m| (m, self.truncation.0, self.truncation.1))
    }

    /// The outputs of the current phase at time t, from its sampler (as its samples, so
    /// that on a truncated basis they are the same modal quantities), for the driver's
    /// extremes search: the functionals only, without the modal coordinates, the energies
    /// and the quadratures (NaN), the same values as a sample's to the bit. E(τ) goes
    /// into a scratch vector in place of `self.e`, which is restored, as are the
    /// evaluation counts.
    fn phase_outputs(&mut self, sys: &ArmSystem, t: f64) -> Option<ArmOutputs> {
        let phase = self.phase.as_ref()?;
        let tau = t - phase.t0;
        let mut e = vec![C64::new(0.0, 0.0); phase.lambda.len()];
        fill_exps(&phase.lambda, tau, &mut e);
        std::mem::swap(&mut self.e, &mut e);
        let evaluations = self.stats.evaluations;
        let o = self.outputs_at(sys, tau, false);
        self.stats.evaluations = evaluations;
        std::mem::swap(&mut self.e, &mut e);
        Some(o)
    }

    fn phase_tip_terms(&self, t0: f64, t1: f64) -> Option<Vec<(f64, f64)>> {
        let phase = self.phase.as_ref()?;
        Some(phase.sampler.tip_terms(t0 - phase.t0, t1 - phase.t0))
    }
}

/// Uniform draws in [−1, 1) from a xorshift generator seeded with `seed` (non-zero): the
/// random matrices and vectors of the module's unit tests, reproducible without a crate.
#[cfg(test)]
fn test_draws(mut seed: u64) -> impl FnMut() -> f64 {
    move || {
        seed ^= seed << 13;
        seed ^= seed >> 7;
        seed ^= seed << 17;
        (seed >> 11) as f64 / (1u64 << 53) as f64 * 2.0 - 1.0
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    use crate::dynamics::equations::{ArmEquations, Damping, Model};
    use crate::model::Arm;
    use std::f64::consts::TAU;

    /// z(τ) of a phase, evaluated directly.
    fn z_at(sol: &ModeSolution, poly: &[[f64; 3]], coef: &[C64], tau: f64) -> Vec<f64> {
        let mut z: Vec<f64> = poly
            .iter()
            .map(|p| p[0] + tau * (p[1] + tau * p[2]))
            .collect();
        let e: Vec<C64> = sol.terms.iter().map(|t| (t.lambda * tau).exp()).collect();
        for ((t, c), e) in sol.terms.iter().zip(coef).zip(&e) {
            for &(i, w) in &t.w {
                z[i] += (c * e * w).re;
            }
        }
        z[0] += sol.integrated_rate(coef, &e, tau);
        z
    }

    #[test]
    fn dissipation_matches_a_quadrature_of_the_closed_form() {
        let damping = Damping {
            mass_coefficient: 0.2,
            stiffness_coefficient: 2e-5,
        };
        let eq = ArmEquations::new(&Arm::paper(), 1.05, 6, Model::Linear, Some(damping)).unwrap();
        let basis = Basis::free(&eq, None).unwrap();
        let law = HubLaw {
            torque: -0.08,
            stiffness: 0.0,
            damping: 0.005,
        };
        for sol in [
            ModeSolution::moving(&basis, law, 0.2, 2e-5).unwrap(),
            ModeSolution::locked(&Basis::locked(&eq, None).unwrap(), 0.2, 2e-5).unwrap(),
        ] {
            let k = sol.k;
            let z0: Vec<f64> = (0..2 * k)
                .map(|i| 0.01 * ((i as f64) * 0.77).sin())
                .collect();
            let (poly, coef) = sol.phase(&z0).unwrap();
            let z = z_at(&sol, &poly, &coef, 0.0);
            for i in 0..2 * k {
                assert!((z[i] - z0[i]).abs() < 1e-11, "{i}: {} vs {}", z[i], z0[i]);
            }
            let d = dissipation(&sol, &poly, &coef, k);
            let lambda: Vec<C64> = sol.terms.iter().map(|t| t.lambda).collect();
            let power = |tau: f64| {
                let z = z_at(&sol, &poly, &coef, tau);
                let mut p = 0.0;
                for a in 0..k {
                    for b in 0..k {
                        p += z[k + a] * sol.damping[a * k + b] * z[k + b];
                    }
                }
                p
            };
            // Composite Gauss–Legendre (5 points) on a fine grid.
            let (xg, wg) = (
                [
                    0.0,
                    -0.538469310105683,
                    0.538469310105683,
                    -0.906179845938664,
                    0.906179845938664,
                ],
                [
                    0.568888888888889,
                    0.478628670499366,
                    0.478628670499366,
                    0.236926885056189,
                    0.236926885056189,
                ],
            );
            let tau = 0.01;
            let cells = 20000;
            let hcell = tau / cells as f64;
            let mut quad = 0.0;
            for c in 0..cells {
                let mid = (c as f64 + 0.5) * hcell;
                for (x, w) in xg.iter().zip(&wg) {
                    quad += 0.5 * hcell * w * power(mid + 0.5 * hcell * x);
                }
            }
            let e: Vec<C64> = lambda.iter().map(|l| (l * tau).exp()).collect();
            let closed = dissipated(&d, tau, &e, &lambda);
            eprintln!(
                "classical {}: rel {:e}",
                sol.classical,
                (closed - quad) / quad
            );
            assert!(
                (closed - quad).abs() < 1e-10 * quad.abs(),
                "classical {}: closed {closed:e} vs quadrature {quad:e}",
                sol.classical
            );
        }
    }

    #[test]
    fn modal_energy_balance_of_a_slip_phase() {
        let damping = Damping {
            mass_coefficient: 0.2,
            stiffness_coefficient: 2e-5,
        };
        let eq = ArmEquations::new(&Arm::paper(), 1.05, 10, Model::Linear, Some(damping)).unwrap();
        let basis = Basis::free(&eq, None).unwrap();
        let law = HubLaw {
            torque: -0.08,
            stiffness: 0.0,
            damping: 0.005,
        };
        let sol = ModeSolution::moving(&basis, law, 0.2, 2e-5).unwrap();
        let k = sol.k;
        // Energy spread over all modes, as after an impact.
        let z0: Vec<f64> = (0..2 * k)
            .map(|i| {
                let j = i % k;
                let w = basis.omega2[j].sqrt().max(1.0);
                if i < k { 0.01 / w } else { 0.01 }
            })
            .collect();
        let (poly, coef) = sol.phase(&z0).unwrap();
        let d = dissipation(&sol, &poly, &coef, k);
        let lambda: Vec<C64> = sol.terms.iter().map(|t| t.lambda).collect();
        let energy = |z: &[f64]| {
            let mut e = 0.0;
            for i in 0..k {
                e += 0.5 * z[k + i] * z[k + i];
                for j in 0..k {
                    e += 0.5 * z[i] * sol.stiffness[i * k + j] * z[j];
                }
            }
            e
        };
        let q1 = |z: &[f64]| (0..k).map(|i| basis.hub[i] * z[i]).sum::<f64>();
        let e0 = energy(&z0);
        for tau in [0.002, 0.0025, 0.003, 0.0035, 0.004, 0.01, 0.05, 0.3] {
            let z = z_at(&sol, &poly, &coef, tau);
            let e: Vec<C64> = lambda.iter().map(|l| (l * tau).exp()).collect();
            let work = law.torque * (q1(&z) - q1(&z0)) - dissipated(&d, tau, &e, &lambda);
            let err = (energy(&z) - e0 - work) / e0;
            // Observed ≤ 2.7e-13 (5e-12 while η_0 was a term entry W/λ plus an offset).
            assert!(err.abs() < 1e-12, "τ = {tau}: balance {err:e}");
        }
    }

    #[test]
    fn the_other_slip_direction_shares_the_decomposition() {
        let eq = ArmEquations::new(&Arm::paper(), 1.05, 5, Model::Linear, None).unwrap();
        let basis = Basis::free(&eq, None).unwrap();
        for damping in [0.0, 0.005] {
            let law = |torque| HubLaw {
                torque,
                stiffness: 0.0,
                damping,
            };
            let (alpha, beta) = (0.2, 2e-5);
            let fresh = ModeSolution::moving(&basis, law(0.08), alpha, beta).unwrap();
            let shared = ModeSolution::moving(&basis, law(-0.08), alpha, beta)
                .unwrap()
                .with_torque(&basis, 0.08)
                .unwrap();
            let z0: Vec<f64> = (0..2 * basis.k).map(|i| 0.01 * (i as f64).cos()).collect();
            for tau in [0.0, 0.01, 0.7] {
                let (pa, ca) = fresh.phase(&z0).unwrap();
                let (pb, cb) = shared.phase(&z0).unwrap();
                let (za, zb) = (z_at(&fresh, &pa, &ca, tau), z_at(&shared, &pb, &cb, tau));
                for (a, b) in za.iter().zip(&zb) {
                    assert!((a - b).abs() < 1e-12 * (1.0 + a.abs()), "{a} vs {b}");
                }
            }
        }
    }

    #[test]
    fn free_basis_is_orthonormal() {
        let eq = ArmEquations::new(&Arm::paper(), 1.05, 10, Model::Linear, None).unwrap();
        let basis = Basis::free(&eq, None).unwrap();
        let (n, k) = (eq.dofs(), basis.k);
        // P B = I and the modal energies against the physical ones.
        let mut worst_m = 0.0f64;
        let mut worst_k = 0.0f64;
        for i in 0..k {
            let mut e = vec![0.0; k];
            e[i] = 1.0;
            let mut q = vec![0.0; n];
            basis.expand(&e, &mut q);
            let u = eq.mesh().relative_to_absolute(&q);
            for j in 0..k {
                let mut f = vec![0.0; k];
                f[j] = 1.0;
                let mut r = vec![0.0; n];
                basis.expand(&f, &mut r);
                let w = eq.mesh().relative_to_absolute(&r);
                let m = eq.base_mass().bilinear(&u, &w) - if i == j { 1.0 } else { 0.0 };
                let kk =
                    eq.stiffness().bilinear(&u, &w) - if i == j { basis.omega2[i] } else { 0.0 };
                let scale = (basis.omega2[i].max(1.0) * basis.omega2[j].max(1.0)).sqrt();
                worst_m = worst_m.max(m.abs());
                worst_k = worst_k.max(kk.abs() / scale);
            }
        }
        // K in absolute coordinates: the rigid rotation's rᵀKr is the round-off of the
        // physical stiffness (the driver's strain energy uses relative coordinates).
        assert!(
            worst_m < 1e-13 && worst_k < 1e-9,
            "M {worst_m:e}, K {worst_k:e}"
        );
    }

    proptest::proptest! {
        #![proptest_config(proptest::prelude::ProptestConfig::with_cases(128))]
        /// A stable signal declared settled (`Signal::sign_settled`) keeps its constant
        /// part's sign at every later time (checked on a grid of 20 000 points over twenty
        /// times the slowest decay time), and its march reports no crossing and a reach
        /// without end; about half the cases (|p0| drawn around the bound) are settled.
        #[test]
        fn a_settled_signal_never_changes_sign(
            parts in proptest::collection::vec(
                (-3.0f64..0.0, -40.0f64..40.0, -1.0f64..1.0, -1.0f64..1.0), 1..6),
            ratio in 0.5f64..1.5,
            negative in proptest::bool::ANY,
            tau0 in 0.0f64..1.0,
        ) {
            let lambda: Vec<C64> = parts.iter().map(|p| C64::new(p.0, p.1)).collect();
            let s: Vec<C64> = parts.iter().map(|p| C64::new(p.2, p.3)).collect();
            let mut e = vec![C64::new(0.0, 0.0); lambda.len()];
            fill_exps(&lambda, tau0, &mut e);
            let bound: f64 = s.iter().zip(&e).map(|(s, e)| (s * e).re.abs() + (s * e).im.abs()).sum();
            let p0 = if negative { -ratio * bound } else { ratio * bound };
            let signal = Signal { poly: [p0, 0.0, 0.0], s, phi: Vec::new(), bound: Vec::new() };
            if !signal.sign_settled(&e) {
                return Ok(());
            }
            let slowest = lambda.iter().map(|l| -l.re).fold(f64::INFINITY, f64::min).max(0.05);
            let span = 20.0 / slowest;
            let mut at = e.clone();
            for i in 0..=20_000 {
                let tau = tau0 + span * i as f64 / 20_000.0;
                fill_exps(&lambda, tau, &mut at);
                let g = signal.value(tau, &at, &lambda);
                proptest::prop_assert!(g * p0 > 0.0, "g({tau}) = {g} against p0 = {p0}");
            }
            let order: Vec<usize> = (0..lambda.len()).collect();
            let march = March { signal: &signal, lambda: &lambda, order: &order, t0: 0.0, direction: Direction::Either, stable: true };
            let mut tmp = e.clone();
            let (found, _, clear) = march.first_crossing(tau0, tau0 + span, None, &mut e, &mut tmp).unwrap();
            proptest::prop_assert_eq!(found, None);
            proptest::prop_assert!(clear.is_infinite() && clear > 0.0, "reach {clear}");
        }
    }

    /// g(τ) = c0 + Re(s e^{iωτ}) = c0 + cos ωτ (s = 1, λ = iω) plus a fast term of tiny
    /// amplitude, searched over two periods.
    fn cosine_march(c0: f64, direction: Direction) -> (Option<(f64, Direction)>, u64) {
        let omega = 3.0;
        let lambda = [C64::new(0.0, omega), C64::new(-5.0, 2.0e4)];
        let signal = Signal {
            poly: [c0, 0.0, 0.0],
            s: vec![C64::new(1.0, 0.0), C64::new(1e-9, 0.0)],
            phi: Vec::new(),
            bound: Vec::new(),
        };
        let march = March {
            signal: &signal,
            lambda: &lambda,
            order: &[0, 1],
            t0: 0.0,
            direction,
            stable: true,
        };
        let mut e = vec![C64::new(1.0, 0.0); 2];
        let mut tmp = e.clone();
        let (found, steps, _) = march
            .first_crossing(0.0, 2.0 * TAU / omega, None, &mut e, &mut tmp)
            .unwrap();
        (found, steps)
    }

    #[test]
    fn a_signal_with_quadrature_terms_finds_its_root() {
        // g(τ) = −1 + Re(r φ(λ, τ)), r = 1, λ = −0.5 (a cyclic η₀'s slow decay):
        // g = −1 + 2(1 − e^{−τ/2}), the root at τ = 2 ln 2 (the gap of a joint stop).
        let lambda = [C64::new(-0.5, 0.0)];
        let signal = Signal {
            poly: [-1.0, 0.0, 0.0],
            s: vec![C64::new(0.0, 0.0)],
            phi: Vec::new(),
            bound: Vec::new(),
        }
        .with_phi(vec![C64::new(1.0, 0.0)], &lambda);
        let march = March {
            signal: &signal,
            lambda: &lambda,
            order: &[0],
            t0: 0.0,
            direction: Direction::Rising,
            stable: true,
        };
        let mut e = vec![C64::new(1.0, 0.0)];
        let mut tmp = e.clone();
        let (found, _, _) = march
            .first_crossing(0.0, 10.0, None, &mut e, &mut tmp)
            .unwrap();
        let (root, direction) = found.expect("a root");
        assert_eq!(direction, Direction::Rising);
        let exact = 2.0 * std::f64::consts::LN_2;
        assert!(
            (root - exact).abs() < 8.0 * f64::EPSILON + 2.0 * EVENT_TOL,
            "{root}"
        );
        // The value keeps φ (no cancellation near τ = 0): φ(−0.5, 1e-9) = 1e-9 (1 − 2.5e-10).
        let mut e = vec![C64::new(0.0, 0.0)];
        fill_exps(&lambda, 1e-9, &mut e);
        let mut offset = signal.clone();
        offset.poly = [0.0; 3];
        let g = offset.value(1e-9, &e, &lambda);
        assert!((g - 1e-9 * (1.0 - 2.5e-10)).abs() < 1e-24, "{g:e}");
    }

    #[test]
    fn a_tangency_is_passed_and_a_dip_is_found() {
        // 1 + cos ωτ − 1e-9 (the fast term's amplitude) touches zero from above at
        // ωτ = π without crossing (its minimum is ≥ 0 up to 2e-9 of slack): no event.
        let (found, steps) = cosine_march(1.0 + 2e-9, Direction::Falling);
        assert_eq!(found, None, "touch without crossing");
        assert!(steps < 2_000, "{steps} steps near the tangency");
        // Dipping below by 1e-8: the first crossing, just before ωτ = π, is found once.
        let (found, _) = cosine_march(1.0 - 1e-8, Direction::Falling);
        let (tau, direction) = found.expect("the dip is found");
        let exact = (-(1.0 - 1e-8f64)).acos() / 3.0;
        assert_eq!(direction, Direction::Falling);
        assert!((tau - exact).abs() < 1e-6, "{tau} vs {exact}");
        // Rising crossings only: the first accepted one is the way back up.
        let (found, _) = cosine_march(1.0 - 1e-8, Direction::Rising);
        let (tau_up, _) = found.expect("the rise is found");
        assert!(tau_up > tau && (tau_up - (TAU / 3.0 - exact)).abs() < 1e-6);
    }

    /// The run's samples and summary as bits (the wall time left out).
    fn fingerprint(s: &crate::scenario::Scenario) -> Vec<u64> {
        let r = crate::dynamics::simulate(&s.problem, s.elements, &s.motion, &mut |_| {})
            .expect("runs");
        let m = &r.summary;
        let mut bits: Vec<u64> = r
            .samples
            .iter()
            .flat_map(|x| x.numbers().map(f64::to_bits))
            .collect();
        bits.extend(
            [
                m.final_joint_angle,
                m.settle_time.unwrap_or(-1.0),
                m.peak_root_moment,
                m.energy_balance_error,
                m.momentum_balance_error,
                m.reset_impulse_total,
            ]
            .map(f64::to_bits),
        );
        bits.extend([m.stick_slip_switches as u64, m.phases]);
        bits
    }

    #[test]
    fn cached_decompositions_change_no_bit() {
        // Two approach speeds share the arm: the second run takes every decomposition
        // from the cache, and must give the same bits as a cold run of its own.
        let mut s = crate::scenario::Scenario::paper();
        s.motion.settings.integrator = crate::dynamics::Integrator::Exact;
        let mut other = s.clone();
        other.problem.object.velocity = [0.0, -1.37];
        clear_decomposition_cache();
        let cold = fingerprint(&other);
        clear_decomposition_cache();
        let first = fingerprint(&s);
        let warm = fingerprint(&other);
        assert!(decomposition_cache_size().0 >= 4);
        assert_eq!(cold, warm, "cached decompositions changed the run");
        assert_eq!(first, fingerprint(&s));
    }

    #[test]
    fn safe_step_keeps_the_sign() {
        // g = 1 − τ²/2 with |g''| = 1: the root is at √2.
        let h = safe_step(1.0, 0.0, 1.0);
        assert!((h - 2f64.sqrt()).abs() < 1e-15);
        // moving towards zero linearly: g = 1 − τ, L2 = 0 → h = 1.
        assert!((safe_step(1.0, -1.0, 0.0) - 1.0).abs() < 1e-15);
        // conjugate form agrees with the plain one
        let (g, s, l) = (0.3, -2.0, 5.0);
        let h = safe_step(g, s, l);
        assert!((g + s * h - l * h * h / 2.0).abs() < 1e-14);
    }

    #[test]
    fn phi_is_accurate_near_zero() {
        let s = C64::new(-1e-12, 3e-13);
        let v = phi(s, 2.0);
        assert!((v.re - 2.0).abs() < 1e-11 && v.im.abs() < 1e-11);
        let s = C64::new(-3.0, 40.0);
        let exact = ((s * 0.7).exp() - C64::new(1.0, 0.0)) / s;
        assert!((phi(s, 0.7) - exact).norm() < 1e-15);
    }
}
