//! The contact problem at the tip, in forms that stay accurate for every object mass
//! m_ob ∈ [0, ∞] (the derivation, and how it was checked, is in the
//! [module docs](super), section *Mass ratios and mobilities*).
//!
//! * `lever`: one direction of the continuous arm, where the tip's mobility is
//!   diagonal and each direction is a generalized coordinate x of inertia D whose
//!   contact point moves at λ x (tangential: x = q̇1, D as in Eq. 20, λ = −q6;
//!   normal: x = u, D = m_e, λ = 1). Closed form in the mass fractions
//!   A = D/(D + m λ²) and c = m λ/(D + m λ²), both bounded as m → ∞.
//! * `solve`: the finite-element arm, with a 2×2 tip mobility W. For a light object
//!   (m ‖W‖ ≤ 1) the *mass form* (I + m W) Λ = m e − I_ob, for a heavy one the
//!   *mobility form* (β I + W) Λ = e − β I_ob with β = 1/m (β = 0 for a fixed object),
//!   so that neither m nor 1/m multiplies a quantity that then cancels.

use super::ImpulseError;
use crate::model::ObjectInertia;

/// One direction of the continuous arm's contact problem: the arm coordinate x (inertia
/// `inertia` D ≥ 0, its contact velocity `lever`·x) against the object along the same
/// direction.
pub(crate) struct Lever {
    /// D, the arm coordinate's inertia (kg m² for q̇1, kg for u).
    pub inertia: f64,
    /// λ: the contact point's velocity per unit of x (m for q̇1, 1 for u).
    pub lever: f64,
    /// x⁻.
    pub coordinate: f64,
    /// Impressed generalized impulse on x (N m s for q̇1, N s for u).
    pub impulse: f64,
    /// The object's velocity along the direction before the event, m/s.
    pub object_velocity: f64,
    /// Impressed impulse on the object along the direction, N s.
    pub object_impulse: f64,
    /// The object's inertia.
    pub object: ObjectInertia,
    /// Target of g⁺ = v⁺ − λ x⁺ (None: unconstrained).
    pub target: Option<f64>,
    /// Name of the arm's body in errors ("hub", "end effector").
    pub body: &'static str,
    /// Name of the direction in errors ("tangential", "normal").
    pub direction: &'static str,
}

/// The solution of one direction.
#[derive(Debug, Clone, Copy)]
pub(crate) struct LeverOutcome {
    /// x⁺.
    pub coordinate: f64,
    /// v⁺ of the object, m/s.
    pub object_velocity: f64,
    /// Λ, the contact impulse on the object, N s.
    pub impulse: f64,
}

/// Solves one direction of the continuous arm (mass-fraction form, Eqs. M1–M3 of the
/// module docs).
pub(crate) fn lever(p: &Lever) -> Result<LeverOutcome, ImpulseError> {
    let (d, lambda) = (p.inertia, p.lever);
    // An infinite mass is a fixed object (the limit the fractions below tend to).
    let object = match p.object {
        ObjectInertia::Mass(m) if m == f64::INFINITY => ObjectInertia::Fixed,
        other => other,
    };
    let free_arm = || -> Result<f64, ImpulseError> {
        if d > 0.0 {
            Ok(p.coordinate + p.impulse / d)
        } else if p.impulse == 0.0 {
            Ok(p.coordinate)
        } else {
            Err(ImpulseError::MasslessImpulse(p.body))
        }
    };
    let Some(r) = p.target else {
        // Unconstrained: each side takes its own impulse (a fixed object ignores it, the
        // m → ∞ limit of I/m).
        let v = match object {
            ObjectInertia::Fixed => p.object_velocity,
            ObjectInertia::Mass(m) if m > 0.0 => p.object_velocity + p.object_impulse / m,
            ObjectInertia::Mass(_) if p.object_impulse == 0.0 => p.object_velocity,
            ObjectInertia::Mass(_) => return Err(ImpulseError::MasslessImpulse("object")),
        };
        return Ok(LeverOutcome {
            coordinate: free_arm()?,
            object_velocity: v,
            impulse: 0.0,
        });
    };
    // e = r − g⁻, the change of the relative velocity the constraint demands.
    let e = r - (p.object_velocity - lambda * p.coordinate);
    match object {
        ObjectInertia::Fixed if lambda == 0.0 => {
            // Neither side can move along the direction: the constraint must already hold.
            if e.abs() > 1e-12 * (1.0 + p.object_velocity.abs() + r.abs()) {
                return Err(ImpulseError::Inconsistent(format!(
                    "the {} constraint cannot be met: neither the tip nor the fixed object can move along it",
                    p.direction
                )));
            }
            Ok(LeverOutcome {
                coordinate: free_arm()?,
                object_velocity: p.object_velocity,
                impulse: 0.0,
            })
        }
        ObjectInertia::Fixed => Ok(LeverOutcome {
            // (M1)–(M3) at m = ∞: A = 0, c = 1/λ, m A = D/λ², k = 0.
            coordinate: p.coordinate - e / lambda,
            object_velocity: p.object_velocity,
            impulse: d / (lambda * lambda) * e + p.impulse / lambda,
        }),
        ObjectInertia::Mass(m) => {
            let den = d + m * lambda * lambda;
            if den <= 0.0 {
                return Err(ImpulseError::Indeterminate(format!(
                    "the {} contact velocity: the {} has no inertia along it and the object none either",
                    p.direction, p.body
                )));
            }
            let a = d / den; // arm's share A ∈ [0, 1]
            let c = m * lambda / den; // → 1/λ as m → ∞
            let k = p.impulse + lambda * p.object_impulse;
            Ok(LeverOutcome {
                // (M2) Δx = −c e + (J + λ I)/(D + m λ²)
                coordinate: p.coordinate - c * e + k / den,
                // (M3) Δv = A e + λ (J + λ I)/(D + m λ²)
                object_velocity: p.object_velocity + a * e + lambda * k / den,
                // (M1) Λ = m A e − A I + c J
                impulse: m * a * e - a * p.object_impulse + c * p.impulse,
            })
        }
    }
}

/// Input of the finite-element contact solve (rotating components).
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

/// Solves the finite-element contact problem (at most a 2×2 linear system), in the mass
/// form (M4) for a light object and the mobility form (M5) for a heavy or fixed one.
pub(crate) fn solve(input: &ContactInput) -> Result<ContactOutput, ImpulseError> {
    let w = input.mobility;
    let imp = input.object_impulse;
    let constrained: Vec<usize> = (0..2).filter(|&c| input.targets[c].is_some()).collect();
    // e_c = r_c − (v_ob⁻ − v*)_c on the constrained directions.
    let e = |c: usize| {
        input.targets[c].unwrap_or(0.0) - (input.object_velocity[c] - input.tip_velocity[c])
    };
    let mut lambda = [0.0; 2];
    let mut dv = [0.0; 2];
    // Unconstrained directions: no contact impulse, the object takes its own.
    for c in 0..2 {
        if input.targets[c].is_none() {
            dv[c] = match input.object {
                ObjectInertia::Fixed => 0.0,
                ObjectInertia::Mass(m) if m > 0.0 => imp[c] / m,
                ObjectInertia::Mass(_) if imp[c] == 0.0 => 0.0,
                ObjectInertia::Mass(_) => return Err(ImpulseError::MasslessImpulse("object")),
            };
        }
    }
    let w_scale = w[0][0].abs().max(w[1][1].abs());
    match input.object {
        ObjectInertia::Mass(m) if m * w_scale <= 1.0 => {
            // (M4) mass form: (I + m W_CC) Λ = m e − I_C, β(Λ + I) = (I + m W_CC)⁻¹ (e + W_CC I_C).
            let s = |i: usize, j: usize| m * w[i][j] + if i == j { 1.0 } else { 0.0 };
            let wi = |c: usize| constrained.iter().map(|&j| w[c][j] * imp[j]).sum::<f64>();
            match constrained.as_slice() {
                [] => {}
                [c] => {
                    let c = *c;
                    lambda[c] = (m * e(c) - imp[c]) / s(c, c);
                    dv[c] = (e(c) + wi(c)) / s(c, c);
                }
                _ => {
                    // det(I + mW) ≥ 1 for a positive semi-definite W.
                    let det = s(0, 0) * s(1, 1) - s(0, 1) * s(1, 0);
                    let solve2 = |b: [f64; 2]| {
                        [
                            (b[0] * s(1, 1) - s(0, 1) * b[1]) / det,
                            (s(0, 0) * b[1] - s(1, 0) * b[0]) / det,
                        ]
                    };
                    lambda = solve2([m * e(0) - imp[0], m * e(1) - imp[1]]);
                    dv = solve2([e(0) + wi(0), e(1) + wi(1)]);
                }
            }
        }
        inertia => {
            // (M5) mobility form: (β I + W_CC) Λ = e − β I_C, Δv = β (Λ + I).
            let beta = match inertia {
                ObjectInertia::Mass(m) => 1.0 / m,
                ObjectInertia::Fixed => 0.0,
            };
            let a = |i: usize, j: usize| w[i][j] + if i == j { beta } else { 0.0 };
            let rhs = |c: usize| e(c) - beta * imp[c];
            // Only a fixed object (β = 0) can leave the system singular: β I + W is
            // positive definite otherwise.
            let fixed = beta == 0.0;
            let scale = a(0, 0).abs().max(a(1, 1).abs()).max(f64::MIN_POSITIVE);
            let singular = |x: f64| fixed && x.abs() <= 1e-14 * scale;
            let consistent = |c: usize| {
                rhs(c).abs()
                    <= 1e-12
                        * (1.0
                            + (input.object_velocity[c] - input.tip_velocity[c]).abs()
                            + input.targets[c].unwrap_or(0.0).abs())
            };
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
            for &c in &constrained {
                dv[c] = beta * (lambda[c] + imp[c]);
            }
        }
    }
    Ok(ContactOutput {
        impulse: lambda,
        object_velocity: [
            input.object_velocity[0] + dv[0],
            input.object_velocity[1] + dv[1],
        ],
    })
}

fn inconsistent(c: usize) -> ImpulseError {
    let dir = if c == 0 { "tangential" } else { "normal" };
    ImpulseError::Inconsistent(format!(
        "the {dir} constraint cannot be met: neither the tip nor the fixed object can move along it"
    ))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn normal(m_e: f64, object: ObjectInertia, impulse: f64, object_impulse: f64) -> Lever {
        Lever {
            inertia: m_e,
            lever: 1.0,
            coordinate: 0.0,
            impulse,
            object_velocity: -0.76,
            object_impulse,
            object,
            target: Some(0.0),
            body: "end effector",
            direction: "normal",
        }
    }

    #[test]
    fn lever_capture_of_a_heavy_object_keeps_its_impulse() {
        // Regression (issue 11): at m_ob = 1e16 the momentum form gave Λ = 0 (the
        // object's velocity change m_e v/(m_e + m_ob) is below its ulp); the fixed
        // object's answer is m_e·0.76 = 0.418 N s.
        for m in [1e15, 1e16, 1e20, 1e100] {
            let s = lever(&normal(0.55, ObjectInertia::Mass(m), 0.0, 0.0)).unwrap();
            let exact = 0.55 * 0.76 * m / (m + 0.55);
            assert!(
                (s.impulse - exact).abs() <= 4.0 * f64::EPSILON * exact,
                "{m}: {s:?}"
            );
        }
        let fixed = lever(&normal(0.55, ObjectInertia::Fixed, 0.0, 0.0)).unwrap();
        assert!((fixed.impulse - 0.418).abs() <= 4.0 * f64::EPSILON);
        assert!((fixed.coordinate - -0.76).abs() <= 4.0 * f64::EPSILON);
    }

    #[test]
    fn lever_massless_sides_pass_impulses_through() {
        // A massless object passes its impressed impulse on to the tip: Λ = −I.
        let s = lever(&normal(0.5, ObjectInertia::Mass(0.0), 0.0, 0.1)).unwrap();
        assert!((s.impulse - -0.1).abs() < 1e-16);
        assert!((s.coordinate - 0.2).abs() < 1e-16 && (s.object_velocity - 0.2).abs() < 1e-16);
        // A massless tip passes its impulse on to the object: Λ = I_tip.
        let s = lever(&normal(0.0, ObjectInertia::Mass(2.0), 0.3, 0.0)).unwrap();
        assert!((s.impulse - 0.3).abs() < 1e-16);
        assert!((s.object_velocity - (-0.76 + 0.15)).abs() < 1e-15);
        assert!(matches!(
            lever(&normal(0.0, ObjectInertia::Mass(0.0), 0.0, 0.0)),
            Err(ImpulseError::Indeterminate(_))
        ));
    }

    #[test]
    fn fe_forms_agree_where_they_meet() {
        // The mass form (m‖W‖ ≤ 1) and the mobility form (m‖W‖ > 1) on either side of
        // the switch give one answer to rounding.
        let w = [[0.3, -0.1], [-0.1, 2.0]];
        let run = |m: f64| {
            solve(&ContactInput {
                mobility: w,
                tip_velocity: [0.1, -0.2],
                object_velocity: [0.05, -0.76],
                object_impulse: [0.01, -0.02],
                object: ObjectInertia::Mass(m),
                targets: [Some(0.0), Some(0.1)],
            })
            .unwrap()
        };
        let below = run(0.5 * (1.0 - 1e-15));
        let above = run(0.5 * (1.0 + 1e-15));
        for c in 0..2 {
            assert!((below.impulse[c] - above.impulse[c]).abs() < 1e-14);
            assert!((below.object_velocity[c] - above.object_velocity[c]).abs() < 1e-14);
        }
    }
}
