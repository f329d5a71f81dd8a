//! Time integration: Hairer's explicit Runge–Kutta codes DOPRI5 and DOP853 and his stiff
//! code RADAU5, with dense output, event location and sampled output.
//!
//! Written from Hairer's Fortran (`dopri5.f` of 11 Dec 2002, `dop853.f` of 25 Apr 1996 /
//! 4 Mar 2002, <http://www.unige.ch/~hairer/software.html>) and Hairer, Nørsett & Wanner,
//! *Solving Ordinary Differential Equations I*, 2nd ed., Springer 1993 (HNW), so that the
//! step sequence is the codes' own: on the Arenstorf orbit the accepted and rejected step
//! counts and the f-evaluation counts equal those of the Fortran codes
//! (`tests/hairer_arenstorf.rs`). The stiff integrator [`Radau5Stepper`] (Radau IIA of order
//! 5, Hairer's `radau5.f`; the module [`radau5`] gives the equations) is pinned the same way on
//! Van der Pol and Robertson (`tests/hairer_stiff.rs`).
//!
//! # The methods
//! For y' = f(t, y), a step from (t, y) of size h computes the stages
//! k_1 = f(t, y), k_s = f(t + c_s h, y + h Σ_{j<s} a_sj k_j) and
//! y_new = y + h Σ_s b_s k_s.
//! * [`Method::Dopri5`]: Dormand & Prince (1980), order 5 with an embedded order-4
//!   solution, 7 stages of which the last is f(t + h, y_new) and the next step's k_1
//!   (FSAL), so 6 evaluations per step. Tableau: `dopri5.f`, subroutine `CDOPRI`; HNW
//!   Sect. II.5, Table 5.2. Dense output of order 4 (Shampine 1986; HNW Sect. II.6).
//! * [`Method::Dop853`]: Dormand & Prince's 8(5,3) pair (HNW Sect. II.5 and II.10), 12
//!   stages + the FSAL stage, 12 evaluations per accepted step (11 per rejected one),
//!   with error estimators of orders 5 and 3 and a dense output of order 7 that needs 3
//!   more stages. Tableau: `dop853.f`, subroutine `DP86CO`, to 30 digits.
//! * RADAU5 ([`Radau5Stepper`], options [`Radau5Options`]): the 3-stage Radau IIA
//!   collocation method (HW 1996, Sect. IV.8), implicit, order 5, stage order 3, dense
//!   output of order 3 (the collocation polynomial). The simplified Newton iteration needs
//!   the system's linear algebra: [`StiffSystem`] (E1 = (γ/h) I − J real, E2 =
//!   ((α + iβ)/h) I − J complex, factored and solved by the system, in O(n) for a banded
//!   model); [`DenseJacobian`] supplies it for small systems (nalgebra LU, analytic or
//!   finite-difference Jacobian).
//!
//! The coefficient tables cite their source next to each table (`dopri5.rs`,
//! `dop853.rs`); unit tests check them as exact rationals against the order conditions
//! (all 200 rooted trees up to order 8 for DOP853), the embedded formulas' orders and the
//! dense outputs' conditions.
//!
//! # Error norm (explicit methods; RADAU5's: [`radau5`])
//! With sk_i = atol_i + rtol_i · max(|y_i|, |y_new,i|) (scalars or per-component vectors,
//! Hairer's ITOL = 0 / 1):
//! * DOPRI5: err = sqrt( (1/n) Σ_i ( h Σ_s e_s k_s,i / sk_i )² ), e = b − b̂.
//! * DOP853: with E5 = Σ_i ( Σ_s er_s k_s,i / sk_i )² (5th-order estimator) and
//!   E3 = Σ_i ( (Σ_s b_s k_s,i − bhh1 k_1,i − bhh2 k_9,i − bhh3 k_12,i) / sk_i )² (3rd-order
//!   estimator), err = |h| · E5 / sqrt( n · (E5 + 0.01 · E3) ).
//!
//! A step is accepted if err ≤ 1.
//!
//! # Step-size controller (explicit methods)
//! With q = 5 (DOPRI5) or 8 (DOP853) and β the stabilization ("Lund") parameter,
//! fac11 = err^(1/q − 0.75β) (DOPRI5) or err^(1/8 − 0.2β) (DOP853),
//!
//! h_new = h / max(1/fac2, min(1/fac1, fac11 / (err_old^β · safe))),
//!
//! err_old = max(err of the last accepted step, 1e-4) (initially 1e-4). Defaults (Hairer's):
//! DOPRI5 β = 0.04, fac1 = 0.2, fac2 = 10; DOP853 β = 0, fac1 = 0.333, fac2 = 6; safe = 0.9.
//! After an accepted step |h_new| ≤ hmax (default: the span |t_end − t0|), and if the
//! previous attempt was rejected, |h_new| ≤ |h| (no growth right after a rejection). After a
//! rejection h_new = h / min(1/fac1, fac11/safe). A step that would end within 1.01·h of
//! t_end is stretched or shortened to end on t_end. The integration fails with
//! [`IntegrateError::StepSizeTooSmall`] when 0.1 |h| ≤ uround · |t|, and with
//! [`IntegrateError::TooManySteps`] after `max_steps` steps. The first step is Hairer's
//! `HINIT` unless given. The codes' stiffness detection is omitted.
//!
//! # Dense output, events, samples
//! (The same for [`Radau5Stepper`]: the event and sample bookkeeping is one piece of code,
//! shared by both steppers.)
//! [`Stepper`] owns the state and the last step's continuous extension
//! ([`Stepper::dense`]). [`Stepper::advance`] integrates to t_end or to the first zero
//! crossing of an event function g_i(t, y) ([`OdeSystem::events`]), located by Brent's
//! method on the dense output; the caller then applies the impulsive reset and calls
//! [`Stepper::restart`]. Output at fixed times ([`SampleClock`], or any
//! [`SampleTimes`]) comes from the dense output; steps are never shortened for it.
//! Hairer's fixed-output loop without dense output is [`solve`].
//!
//! # Example
//! ```
//! use flexarm::integrate::{samples::FallingBody, OdeSystem, Options, SampleClock, Stepper, Stop};
//!
//! let mut ball = FallingBody { gravity: 9.81, restitution: 0.9 };
//! let mut stepper = Stepper::new(Options::dop853(1e-10, 1e-10), &mut ball, 0.0, &[1.0, 0.0], 3.0)?;
//! let mut clock = SampleClock::new(0.0, 0.01, 3.0)?;
//! let mut heights = Vec::new();
//! let mut bounces = 0;
//! loop {
//!     match stepper.advance(&mut ball, &mut clock, &mut |_t, y| heights.push(y[0]))? {
//!         Stop::Finished => break,
//!         Stop::Event { time, .. } => {
//!             bounces += 1;
//!             let mut y = stepper.state().to_vec();
//!             ball.bounce(&mut y); // the impulsive reset is the caller's act
//!             stepper.restart(&mut ball, time, &y)?;
//!         }
//!     }
//! }
//! assert_eq!(heights.len(), 301);
//! assert_eq!(bounces, 4); // at 0.45 s, 1.26 s, 2.00 s, 2.65 s
//! # Ok::<(), flexarm::integrate::IntegrateError>(())
//! ```

/// Declares f64 coefficient constants `NAME = literal` or `NAME = num / den` (a correctly
/// rounded quotient, as Fortran's `19372.D0/6561.D0`), and for the tests a table of the
/// decimals as written, so they can be checked as exact rationals.
macro_rules! coefficients {
    ($($name:ident = $num:literal $(/ $den:literal)?;)*) => {
        $(pub(crate) const $name: f64 = $num $(/ $den)?;)*
        /// (name, numerator, denominator) as written in the source.
        #[cfg(test)]
        pub(crate) const DECIMALS: &[(&str, &str, &str)] = &[
            $((stringify!($name), stringify!($num), coefficients!(@den $($den)?))),*
        ];
    };
    (@den) => {
        "1"
    };
    (@den $den:literal) => {
        stringify!($den)
    };
}

mod dop853;
mod dopri5;
mod error;
pub(crate) mod events;
mod options;
mod output;
pub mod radau5;
pub mod samples;
mod stepper;
mod stiff;
mod system;
#[cfg(test)]
mod tests;
mod tracking;

pub use error::IntegrateError;
pub use options::{Method, Options, Radau5Options, Stats};
pub use output::{NoSamples, SampleClock, SampleTimes};
pub use radau5::{Radau5Stepper, solve_radau5};
pub use stepper::{Stepper, Stop, solve};
pub use stiff::{DenseJacobian, FiniteDifferences, JacobianSource, SingularMatrix, StiffSystem};
pub use system::{Direction, OdeSystem};
