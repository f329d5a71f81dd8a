//! The contact problem of a discretized arm: given the arm's tip mobility W (the
//! 2×2 map from an impulse on the tip to the change of the tip's velocity, in
//! rotating (t, n) components), the tip velocity v* the arm would have without the
//! contact, and the object, find the contact impulse Λ on the object that meets the
//! velocity targets of the contact law.
//!
//! With β = 1/m_ob (0 for a fixed object), g = v_ob − v_tip and the arm receiving −Λ:
//!   g⁺ = g* + (β·I + W) Λ,   g* = v_ob⁻ + β I_ob − v*,
//! and for each constrained direction c: g⁺_c = r_c, while Λ_c = 0 elsewhere. A
//! massless object (m_ob = 0) carries no momentum: Λ = −I_ob on the constrained
//! directions and its velocity follows the constraint.

use super::ImpulseError;
use crate::model::ObjectInertia;

/// Input of the contact solve (rotating components).
pub(crate) struct ContactInput {
    /// Tip mobility W, m/(N s).
    pub mobility: [[f64; 2]; 2],
    /// Tip velocity without contact, m/s.
    pub tip_velocity: [f64; 2],
    /// Object velocity before the event, m/s.
    pub object_velocity: [f64; 2],
    /// Impressed impulse on the object, N s.
    pub object_impulse: [f64; 2],
    /// Object inertia.
    pub object: ObjectInertia,
    /// Velocity targets of g⁺ (None: unconstrained).
    pub targets: [Option<f64>; 2],
}

/// Output: contact impulse on the object and its post-event velocity.
pub(crate) struct ContactOutput {
    /// Λ, N s.
    pub impulse: [f64; 2],
    /// v_ob⁺, m/s.
    pub object_velocity: [f64; 2],
}

/// Solves the contact problem (at most a 2×2 linear system).
pub(crate) fn solve(input: &ContactInput) -> Result<ContactOutput, ImpulseError> {
    let w = input.mobility;
    let constrained: Vec<usize> = (0..2).filter(|&c| input.targets[c].is_some()).collect();
    match input.object {
        ObjectInertia::Mass(0.0) => {
            let mut lambda = [0.0; 2];
            for c in 0..2 {
                if input.targets[c].is_some() {
                    lambda[c] = -input.object_impulse[c];
                } else if input.object_impulse[c] != 0.0 {
                    return Err(ImpulseError::MasslessImpulse("object"));
                }
            }
            let mut v = input.object_velocity;
            for c in 0..2 {
                if let Some(r) = input.targets[c] {
                    let tip = input.tip_velocity[c] - (w[c][0] * lambda[0] + w[c][1] * lambda[1]);
                    v[c] = r + tip;
                }
            }
            Ok(ContactOutput {
                impulse: lambda,
                object_velocity: v,
            })
        }
        inertia => {
            let beta = match inertia {
                ObjectInertia::Mass(m) => 1.0 / m,
                ObjectInertia::Fixed => 0.0,
            };
            let g_star = [
                input.object_velocity[0] + beta * input.object_impulse[0] - input.tip_velocity[0],
                input.object_velocity[1] + beta * input.object_impulse[1] - input.tip_velocity[1],
            ];
            let a = |i: usize, j: usize| w[i][j] + if i == j { beta } else { 0.0 };
            let rhs = |c: usize| input.targets[c].unwrap_or(0.0) - g_star[c];
            let scale = a(0, 0).abs().max(a(1, 1).abs()).max(f64::MIN_POSITIVE);
            let singular = |x: f64| x.abs() <= 1e-14 * scale;
            let consistent = |c: usize| {
                rhs(c).abs()
                    <= 1e-12 * (1.0 + g_star[c].abs() + input.targets[c].unwrap_or(0.0).abs())
            };
            let mut lambda = [0.0; 2];
            match constrained.as_slice() {
                [] => {}
                [c] => {
                    let c = *c;
                    if singular(a(c, c)) {
                        if !consistent(c) {
                            return Err(inconsistent(c));
                        }
                    } else {
                        lambda[c] = rhs(c) / a(c, c);
                    }
                }
                _ => {
                    let det = a(0, 0) * a(1, 1) - a(0, 1) * a(1, 0);
                    if !singular(det / scale) {
                        lambda[0] = (rhs(0) * a(1, 1) - a(0, 1) * rhs(1)) / det;
                        lambda[1] = (a(0, 0) * rhs(1) - a(1, 0) * rhs(0)) / det;
                    } else {
                        // A direction the arm cannot move along and the fixed object cannot
                        // either: solve the other one alone if the degenerate one is satisfied.
                        let (keep, drop) = if singular(a(0, 0)) { (1, 0) } else { (0, 1) };
                        if !consistent(drop) {
                            return Err(inconsistent(drop));
                        }
                        if !singular(a(keep, keep)) {
                            lambda[keep] = rhs(keep) / a(keep, keep);
                        }
                    }
                }
            }
            let v = [
                input.object_velocity[0] + beta * (lambda[0] + input.object_impulse[0]),
                input.object_velocity[1] + beta * (lambda[1] + input.object_impulse[1]),
            ];
            Ok(ContactOutput {
                impulse: lambda,
                object_velocity: v,
            })
        }
    }
}

fn inconsistent(c: usize) -> ImpulseError {
    let dir = if c == 0 { "tangential" } else { "normal" };
    ImpulseError::Inconsistent(format!(
        "the {dir} constraint cannot be met: neither the tip nor the fixed object can move along it"
    ))
}
