//! The hybrid-parameter model of Section 2 of the paper: a rigid hub (rotor) on a
//! revolute joint, a uniform Euler–Bernoulli link clamped to it in the rotating frame
//! (q4 = q5 = 0), a point end-effector mass at x = l and a point object, all moving in
//! the horizontal plane.
//!
//! Frames: x0y0 is inertial; xy rotates with the hub, x along the undeformed link.
//! The joint angle q1 is the angle from x0 to x. The link's deflection w(x) is along y.
//! The object's position and velocity (q2, q3) are inertial.
//!
//! These structs hold validated physical values; [`crate::scenario`] builds them from
//! files and checks ranges, and the constructors here are plain.

mod polynomial;

pub use polynomial::Polynomial;
use serde::{Deserialize, Serialize};

/// The arm: hub, flexible link and end effector.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Arm {
    /// Link length l, m. Paper: 0.725.
    pub length: f64,
    /// Linear mass density ρA, kg/m. Paper: 0.874.
    pub linear_density: f64,
    /// Young's modulus E, Pa. Paper: 6.5e10.
    pub youngs_modulus: f64,
    /// Second moment of area I of the cross-section, m⁴. Paper: 2.67e-10.
    pub area_moment: f64,
    /// Cross-sectional area A, m² (informational: only ρA and EI enter the model). Paper: 3.175e-4.
    pub area: Option<f64>,
    /// Moment of inertia J_r of the hub (rotor) about the joint axis, kg m². Paper: 1.3233e-4.
    pub hub_inertia: f64,
    /// End-effector point mass m_e at x = l, kg (zero allowed). Paper: 0.55.
    pub tip_mass: f64,
}

impl Arm {
    /// The experimental arm of the paper (Section 5, after Refs. [3, 13]).
    pub fn paper() -> Self {
        Self {
            length: 0.725,
            linear_density: 0.874,
            youngs_modulus: 6.5e10,
            area_moment: 2.67e-10,
            area: Some(3.175e-4),
            hub_inertia: 1.3233e-4,
            tip_mass: 0.55,
        }
    }

    /// Flexural rigidity EI, N m².
    pub fn flexural_rigidity(&self) -> f64 {
        self.youngs_modulus * self.area_moment
    }

    /// Mass of the link m_l = ρA l, kg.
    pub fn link_mass(&self) -> f64 {
        self.linear_density * self.length
    }

    /// Moment of inertia of the undeformed link about the joint, J_l = ρA l³/3, kg m².
    pub fn link_inertia(&self) -> f64 {
        self.linear_density * self.length.powi(3) / 3.0
    }

    /// Moment of inertia of the undeformed arm about the joint, J_r + J_l + m_e l², kg m².
    pub fn rigid_inertia(&self) -> f64 {
        self.hub_inertia + self.link_inertia() + self.tip_mass * self.length * self.length
    }

    /// The same arm with `extra` kg added to the tip (a captured object moves with it).
    pub fn with_added_tip_mass(&self, extra: f64) -> Self {
        Self {
            tip_mass: self.tip_mass + extra,
            ..self.clone()
        }
    }
}

/// The centrifugal axial force per unit spin rate squared of an inextensible link with a
/// tip mass, P̂(x) = ρA(l² − x²)/2 + m_tip l (N s², times q̇1² gives N): the integral of the
/// mass outboard of x times its radius. Its geometric stiffness ∫P̂ w'² is the
/// foreshortening term of the `stiffened` model (derived in [`crate::dynamics::equations`]
/// and [`crate::modes::rotating`]).
pub fn centrifugal_axial_force(length: f64, linear_density: f64, tip_mass: f64) -> Polynomial {
    Polynomial::new(vec![
        linear_density * length * length / 2.0 + tip_mass * length,
        0.0,
        -linear_density / 2.0,
    ])
}

/// How the object resists motion.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub enum ObjectInertia {
    /// A free point mass, kg (zero allowed: it then takes whatever velocity the constraints give).
    Mass(f64),
    /// An environment that cannot move (infinite mass): q̇2 = q̇3 = const, the paper's remark after Eq. (6).
    Fixed,
}

/// The object (q2, q3), a point mass with negligible moment of inertia.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Object {
    /// Mass or fixed environment.
    pub inertia: ObjectInertia,
    /// Inertial velocity (q̇2, q̇3) just before the event, m/s. Paper: (0, −0.76).
    pub velocity: [f64; 2],
}

impl Object {
    /// The paper's object: 0.5 kg approaching at −0.76 m/s along y0.
    pub fn paper() -> Self {
        Self {
            inertia: ObjectInertia::Mass(0.5),
            velocity: [0.0, -0.76],
        }
    }

    /// Mass in kg, or `None` for a fixed environment.
    pub fn mass(&self) -> Option<f64> {
        match self.inertia {
            ObjectInertia::Mass(m) => Some(m),
            ObjectInertia::Fixed => None,
        }
    }

    /// 1/m in 1/kg (0 for a fixed environment, +∞ for a massless object).
    pub fn inverse_mass(&self) -> f64 {
        match self.inertia {
            ObjectInertia::Mass(m) => 1.0 / m,
            ObjectInertia::Fixed => 0.0,
        }
    }
}

/// The arm's configuration and velocities at one instant (the pre-impact state t1 − ε).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ArmState {
    /// Joint angle q1, rad.
    pub joint_angle: f64,
    /// Joint rate q̇1, rad/s.
    pub joint_rate: f64,
    /// Deflection w(x) in the rotating frame, m (c_0 = c_1 = 0: clamped at the hub).
    pub deflection: Polynomial,
    /// Deflection rate ẇ(x), m/s (c_0 = c_1 = 0).
    pub deflection_rate: Polynomial,
}

impl ArmState {
    /// The undeformed arm at rest at joint angle q1 = 0 (the paper's experiment).
    pub fn at_rest() -> Self {
        Self {
            joint_angle: 0.0,
            joint_rate: 0.0,
            deflection: Polynomial::zero(),
            deflection_rate: Polynomial::zero(),
        }
    }
}

/// Rotation of a vector from inertial (x0, y0) to rotating (x, y) components at angle q1.
pub fn to_rotating(q1: f64, v: [f64; 2]) -> [f64; 2] {
    let (s, c) = q1.sin_cos();
    [c * v[0] + s * v[1], -s * v[0] + c * v[1]]
}

/// Rotation of a vector from rotating (x, y) to inertial (x0, y0) components at angle q1.
pub fn to_inertial(q1: f64, v: [f64; 2]) -> [f64; 2] {
    rotate_to_inertial(q1.sin_cos(), v)
}

/// [`to_inertial`] with the angle given as (sin q1, cos q1).
pub fn rotate_to_inertial((s, c): (f64, f64), v: [f64; 2]) -> [f64; 2] {
    [c * v[0] - s * v[1], s * v[0] + c * v[1]]
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn rotations_are_inverse_and_match_unit_vectors() {
        let q1 = 0.7;
        let v = [0.3, -1.1];
        let back = to_inertial(q1, to_rotating(q1, v));
        assert!((back[0] - v[0]).abs() < 1e-15 && (back[1] - v[1]).abs() < 1e-15);
        // e_y (rotating) = (−sin q1, cos q1) inertial.
        let ey = to_inertial(q1, [0.0, 1.0]);
        assert!((ey[0] + q1.sin()).abs() < 1e-15 && (ey[1] - q1.cos()).abs() < 1e-15);
    }

    #[test]
    fn paper_arm_derived_quantities() {
        let arm = Arm::paper();
        assert!((arm.flexural_rigidity() - 17.355).abs() < 1e-12);
        assert!((arm.link_inertia() - 0.874 * 0.725f64.powi(3) / 3.0).abs() < 1e-15);
    }
}
