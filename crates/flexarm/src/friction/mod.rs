//! Joint friction: Karnopp's stick–slip model (D. Karnopp, *Computer simulation of
//! stick-slip friction in mechanical dynamic systems*, ASME J. Dyn. Syst. Meas. Control
//! 107 (1985) 100–103) with Coulomb and viscous friction while slipping.
//!
//! * Slipping (|q̇1| outside the band, or after a breakaway): τ_f = −sign(q̇1)·τ_c − b·q̇1,
//!   the sign taken from the slip direction.
//! * Stuck (inside the band |q̇1| < Δ): the friction torque is whatever holds the joint,
//!   τ_f = τ_hold, computed from the other equations with q̈1 = 0, as long as
//!   |τ_hold| ≤ τ_s; beyond it the joint breaks away and slips in the direction of the
//!   driving torque −τ_hold.
//!
//! Not a smoothed (tanh) law: the switches are discontinuities of the right-hand side,
//! located as events by the integrator (see [`crate::dynamics`]). On entering the band
//! the residual joint rate (at most Δ) is removed by a small friction impulse, so a
//! stuck joint stays exactly still — Karnopp's band without its drift.

use serde::{Deserialize, Serialize};

/// Default width Δ of Karnopp's velocity band, rad/s.
pub const DEFAULT_STICK_BAND: f64 = 1e-3;

/// Friction parameters of the joint.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Friction {
    /// Coulomb (kinetic) friction torque τ_c, N m (≥ 0).
    pub coulomb_torque: f64,
    /// Static (breakaway) torque τ_s, N m (≥ τ_c).
    pub static_torque: f64,
    /// Viscous coefficient b, N m s/rad (≥ 0).
    pub viscous: f64,
    /// Half-width Δ of the stick band, rad/s (> 0). Default [`DEFAULT_STICK_BAND`].
    pub stick_band: f64,
}

/// The state of the frictional joint.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub enum JointMode {
    /// Slipping with the given direction (+1 or −1).
    Slip(i8),
    /// Stuck: q̇1 = 0 and q̈1 = 0.
    Stick,
}

impl Friction {
    /// Kinetic friction torque while slipping in direction `sign` at rate q̇1, N m.
    pub fn slip_torque(&self, sign: i8, joint_rate: f64) -> f64 {
        -(sign as f64) * self.coulomb_torque - self.viscous * joint_rate
    }

    /// Whether a joint whose holding torque is `holding` stays stuck.
    pub fn holds(&self, holding: f64) -> bool {
        holding.abs() <= self.static_torque
    }

    /// The mode a joint takes at rate q̇1 given the torque that would hold it: stuck if
    /// inside the band and the torque is below breakaway, else slipping (in the
    /// direction of motion, or of the driving torque −holding at rest).
    pub fn mode_for(&self, joint_rate: f64, holding: f64) -> JointMode {
        if joint_rate.abs() >= self.stick_band {
            JointMode::Slip(if joint_rate > 0.0 { 1 } else { -1 })
        } else if self.holds(holding) {
            JointMode::Stick
        } else {
            JointMode::Slip(if holding < 0.0 { 1 } else { -1 })
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn f() -> Friction {
        Friction {
            coulomb_torque: 0.08,
            static_torque: 0.1,
            viscous: 0.01,
            stick_band: 1e-3,
        }
    }

    #[test]
    fn slip_torque_opposes_motion() {
        assert!((f().slip_torque(1, 2.0) - (-0.08 - 0.02)).abs() < 1e-15);
        assert!((f().slip_torque(-1, -2.0) - (0.08 + 0.02)).abs() < 1e-15);
    }

    #[test]
    fn modes_follow_karnopp() {
        let f = f();
        assert_eq!(f.mode_for(0.5, 0.0), JointMode::Slip(1));
        assert_eq!(f.mode_for(-0.5, 0.0), JointMode::Slip(-1));
        assert_eq!(f.mode_for(1e-4, 0.09), JointMode::Stick);
        // holding torque −0.2 means the drive pushes forward with 0.2 > τ_s
        assert_eq!(f.mode_for(0.0, -0.2), JointMode::Slip(1));
        assert_eq!(f.mode_for(0.0, 0.2), JointMode::Slip(-1));
    }
}
