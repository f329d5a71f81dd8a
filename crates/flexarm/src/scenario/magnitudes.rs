//! Magnitudes: a scenario whose derived quantities leave double precision is refused,
//! naming the keys involved, before any solver sees it.
//!
//! Every value of a file may be valid on its own (`arm.length = 1e300` is > 0) and still
//! make the solvers' numbers overflow or underflow: the link's inertia ρA l³/3 is then
//! 1e900, a Cholesky pivot NaN, an energy ∞ (issue 11 found "matrix is not positive
//! definite (pivot NaN at row 0)" and "simulation: integrator" for such files). The
//! solvers form products of two of the quantities below (energies from masses and
//! velocities, ω² = K/M, squared norms and Cholesky pivots), so each quantity must have
//! a square that is a normal double: a non-zero magnitude in [`SMALLEST`, `LARGEST`] =
//! [1e-150, 1e150] (2.2e-308 and 1.8e308 bound double precision). A quantity that is a
//! product of non-zero inputs must not underflow; one that can be zero (a deflection,
//! a velocity) need only not overflow.
//!
//! The quantities, each with the keys it depends on:
//! * the inputs themselves (lengths, masses, moduli, velocities, impulses, torques, rates);
//! * the arm: EI, the link mass ρA l and inertia ρA l³/3, the tip's inertia m_e l², the
//!   bending stiffness 3EI/l³, the frequency scale EI/(ρA l⁴), and per element
//!   (h = l/N): the stiffness 12EI/h³, the mass ρA h and inertia ρA h³, and the
//!   element frequency scale EI/(ρA h⁴);
//! * the object: ½ m_ob |v|² and its angular momentum m_ob |v| l;
//! * the pre-impact state: ½ J q̇1² for each inertia J of the arm, the tip speed l q̇1,
//!   for each field f ∈ {w, ẇ}: every term |c_k| l^k, f(l), ρA∫f², m_e f(l)², and the
//!   strain energy ½ EI ∫w''²;
//! * the impulses: each against the inertia it acts on (J²/2J_r, I_tip²/2ρA l,
//!   |I_ob|²/2m_ob, ∫I_w²/2ρA, the detachment impulse²/2m_ob);
//! * the finite motion: the duration in units of the frequency scale, torques against
//!   the arm's inertia, ½ J Ω² of a spin-up, the stiffness-proportional damping at
//!   the element frequency scale.

use super::reader::shown;
use super::{Scenario, ScenarioError};
use crate::dynamics::HubMotion;
use crate::impulse::Detachment;
use crate::model::{ObjectInertia, Polynomial};

/// Largest magnitude of a derived quantity (its square must not overflow).
pub(crate) const LARGEST: f64 = 1e150;
/// Smallest non-zero magnitude of a derived quantity (its square must stay normal).
pub(crate) const SMALLEST: f64 = 1e-150;

/// The value of an input key, shown for the message, and how far it is from 1 (to
/// name the most extreme key first).
fn input(s: &Scenario, key: &str) -> (String, f64) {
    let p = &s.problem;
    let (arm, st, imp) = (&p.arm, &p.state, &p.event.impulses);
    let m = &s.motion;
    let poly = |f: &Polynomial| {
        let big = f.coefficients.iter().fold(0.0f64, |a, c| a.max(c.abs()));
        (format!("[…] (largest |c_k| {})", shown(big)), big)
    };
    let pair = |v: [f64; 2]| {
        (
            format!("[{}, {}]", shown(v[0]), shown(v[1])),
            v[0].hypot(v[1]),
        )
    };
    let scalar = |x: f64| (shown(x), x);
    let (text, value) = match key {
        "arm.length" => scalar(arm.length),
        "arm.linear_density" => scalar(arm.linear_density),
        "arm.youngs_modulus" => scalar(arm.youngs_modulus),
        "arm.area_moment" => scalar(arm.area_moment),
        "arm.hub_inertia" => scalar(arm.hub_inertia),
        "arm.tip_mass" => scalar(arm.tip_mass),
        "object.mass" => scalar(p.object.mass().unwrap_or(0.0)),
        "object.velocity" => pair(p.object.velocity),
        "pre_impact.joint_rate" => scalar(st.joint_rate),
        "pre_impact.deflection" => poly(&st.deflection),
        "pre_impact.deflection_rate" => poly(&st.deflection_rate),
        "event.impulses.joint" => scalar(imp.joint),
        "event.impulses.tip" => scalar(imp.tip),
        "event.impulses.object" => pair(imp.object),
        "event.impulses.distributed" => poly(&imp.distributed),
        "event.detachment.impulse" => match p.event.detachment {
            Some(Detachment::Impulse { magnitude }) => scalar(magnitude),
            _ => scalar(0.0),
        },
        "discretization.elements" => scalar(s.elements as f64),
        "simulation.duration" => scalar(m.settings.duration),
        "hub.spin_rate" => match m.hub {
            HubMotion::SpinUp { spin_rate, .. } => scalar(spin_rate),
            HubMotion::Free => scalar(0.0),
        },
        "hub.spin_up_time" => match m.hub {
            HubMotion::SpinUp { spin_up_time, .. } => scalar(spin_up_time),
            HubMotion::Free => scalar(0.0),
        },
        other => {
            let value = torque_key(s, other).unwrap_or(0.0);
            scalar(value)
        }
    };
    let distance = if value == 0.0 || !value.is_finite() {
        0.0
    } else {
        value.abs().log10().abs()
    };
    (text, distance)
}

/// The values of the `[friction]`, `[control]` and `[damping]` keys checked here.
fn torque_key(s: &Scenario, key: &str) -> Option<f64> {
    let m = &s.motion;
    let f = m.friction;
    let c = m.control;
    let d = m.damping;
    match key {
        "friction.coulomb_torque" => f.map(|f| f.coulomb_torque),
        "friction.static_torque" => f.map(|f| f.static_torque),
        "friction.viscous" => f.map(|f| f.viscous),
        "control.torque" => c.map(|c| c.torque),
        "control.stiffness" => c.map(|c| c.stiffness),
        "control.damping" => c.map(|c| c.damping),
        "damping.mass_coefficient" => d.map(|d| d.mass_coefficient),
        "damping.stiffness_coefficient" => d.map(|d| d.stiffness_coefficient),
        _ => None,
    }
}

/// One derived quantity: what it is, its unit, its value, the keys it depends on, and
/// whether it is a product of the keys' values (then it is zero only if one of them is).
struct Quantity {
    what: String,
    unit: &'static str,
    value: f64,
    keys: Vec<&'static str>,
    product: bool,
}

fn check_one(s: &Scenario, q: &Quantity) -> Result<(), ScenarioError> {
    let inputs: Vec<(&str, String, f64)> = q
        .keys
        .iter()
        .map(|k| {
            let (text, distance) = input(s, k);
            (*k, text, distance)
        })
        .collect();
    let any_zero = q.keys.iter().any(|k| input_is_zero(s, k));
    let a = q.value.abs();
    let problem = if !q.value.is_finite() {
        "is not a finite number".to_string()
    } else if a > LARGEST {
        format!("exceeds {}", shown(LARGEST))
    } else if q.product && !any_zero && a < SMALLEST {
        format!("is below {}", shown(SMALLEST))
    } else {
        return Ok(());
    };
    // The most extreme input first: it names the error.
    let mut order: Vec<usize> = (0..inputs.len()).collect();
    order.sort_by(|&i, &j| inputs[j].2.total_cmp(&inputs[i].2));
    let first = &inputs[order[0]];
    let others: Vec<String> = order[1..]
        .iter()
        .map(|&i| format!("{} = {}", inputs[i].0, inputs[i].1))
        .collect();
    let with = if others.is_empty() {
        String::new()
    } else {
        format!(" with {}", others.join(", "))
    };
    let unit = if q.unit.is_empty() {
        String::new()
    } else {
        format!(" {}", q.unit)
    };
    Err(ScenarioError::new(
        &s.source_name,
        first.0.to_string(),
        format!(
            "= {}{with}: {} = {}{unit} {problem}: the solvers need every such quantity in [{}, {}], where its square is a normal double",
            first.1,
            q.what,
            shown(q.value),
            shown(SMALLEST),
            shown(LARGEST),
        ),
    ))
}

fn input_is_zero(s: &Scenario, key: &str) -> bool {
    let (text, _) = input(s, key);
    // Polynomials and pairs show their largest entry; scalars themselves.
    match key {
        "pre_impact.deflection" => s.problem.state.deflection.is_zero(),
        "pre_impact.deflection_rate" => s.problem.state.deflection_rate.is_zero(),
        "event.impulses.distributed" => s.problem.event.impulses.distributed.is_zero(),
        "object.velocity" => s.problem.object.velocity == [0.0, 0.0],
        "event.impulses.object" => s.problem.event.impulses.object == [0.0, 0.0],
        _ => text == "0" || text == "-0",
    }
}

/// Checks every derived quantity of the module docs.
pub(crate) fn check(s: &Scenario) -> Result<(), ScenarioError> {
    let p = &s.problem;
    let (arm, st, imp) = (&p.arm, &p.state, &p.event.impulses);
    let l = arm.length;
    let rho_a = arm.linear_density;
    let ei = arm.youngs_modulus * arm.area_moment;
    let h = l / s.elements as f64;
    let mut quantities: Vec<Quantity> = Vec::new();
    let mut add = |what: &str, unit: &'static str, value: f64, keys: &[&'static str], product| {
        quantities.push(Quantity {
            what: what.to_string(),
            unit,
            value,
            keys: keys.to_vec(),
            product,
        });
    };
    const L: &str = "arm.length";
    const RHO: &str = "arm.linear_density";
    const E: &str = "arm.youngs_modulus";
    const I: &str = "arm.area_moment";
    const JR: &str = "arm.hub_inertia";
    const ME: &str = "arm.tip_mass";
    const N: &str = "discretization.elements";

    // The arm.
    add("the link length l", "m", l, &[L], true);
    add("the linear density ρA", "kg/m", rho_a, &[RHO], true);
    add(
        "the hub inertia J_r",
        "kg m^2",
        arm.hub_inertia,
        &[JR],
        true,
    );
    add("the tip mass m_e", "kg", arm.tip_mass, &[ME], true);
    add("Young's modulus E", "Pa", arm.youngs_modulus, &[E], true);
    add("the area moment I", "m^4", arm.area_moment, &[I], true);
    add("the flexural rigidity EI", "N m^2", ei, &[E, I], true);
    add("the link mass ρA l", "kg", rho_a * l, &[RHO, L], true);
    let j_link = rho_a * l.powi(3) / 3.0;
    add(
        "the link inertia ρA l³/3",
        "kg m^2",
        j_link,
        &[RHO, L],
        true,
    );
    let j_tip = arm.tip_mass * l * l;
    add("the tip inertia m_e l²", "kg m^2", j_tip, &[ME, L], true);
    add(
        "the bending stiffness 3EI/l³",
        "N/m",
        3.0 * ei / l.powi(3),
        &[E, I, L],
        true,
    );
    let omega2 = ei / (rho_a * l.powi(4));
    add(
        "the frequency scale EI/(ρA l⁴)",
        "1/s^2",
        omega2,
        &[E, I, RHO, L],
        true,
    );
    add(
        "the element stiffness 12EI/h³",
        "N/m",
        12.0 * ei / h.powi(3),
        &[E, I, L, N],
        true,
    );
    add("the element mass ρA h", "kg", rho_a * h, &[RHO, L, N], true);
    add(
        "the element inertia ρA h³",
        "kg m^2",
        rho_a * h.powi(3),
        &[RHO, L, N],
        true,
    );
    let omega2_h = ei / (rho_a * h.powi(4));
    add(
        "the element frequency scale EI/(ρA h⁴)",
        "1/s^2",
        omega2_h,
        &[E, I, RHO, L, N],
        true,
    );
    let j_arm = arm.hub_inertia + j_link + j_tip;

    // The object.
    const MOB: &str = "object.mass";
    const VOB: &str = "object.velocity";
    let v = p.object.velocity;
    let speed = v[0].hypot(v[1]);
    add("the object's speed", "m/s", speed, &[VOB], true);
    if let ObjectInertia::Mass(m) = p.object.inertia {
        add("the object mass", "kg", m, &[MOB], true);
        add(
            "the object's kinetic energy ½ m |v|²",
            "J",
            0.5 * m * speed * speed,
            &[MOB, VOB],
            true,
        );
        add(
            "the object's angular momentum m |v| l",
            "kg m^2/s",
            m * speed * l,
            &[MOB, VOB, L],
            true,
        );
    }

    // The pre-impact state.
    const Q1D: &str = "pre_impact.joint_rate";
    let q1d = st.joint_rate;
    add("the joint rate", "rad/s", q1d, &[Q1D], true);
    add("the tip speed l q̇1", "m/s", l * q1d, &[L, Q1D], true);
    add(
        "the hub's kinetic energy ½ J_r q̇1²",
        "J",
        0.5 * arm.hub_inertia * q1d * q1d,
        &[JR, Q1D],
        true,
    );
    add(
        "the link's rigid kinetic energy ½ (ρA l³/3) q̇1²",
        "J",
        0.5 * j_link * q1d * q1d,
        &[RHO, L, Q1D],
        true,
    );
    add(
        "the tip's rigid kinetic energy ½ m_e l² q̇1²",
        "J",
        0.5 * j_tip * q1d * q1d,
        &[ME, L, Q1D],
        true,
    );
    for (key, field, what, unit, sq_unit) in [
        ("pre_impact.deflection", &st.deflection, "w", "m", "kg m^2"),
        (
            "pre_impact.deflection_rate",
            &st.deflection_rate,
            "ẇ",
            "m/s",
            "kg m^2/s^2",
        ),
    ] {
        let mut power = 1.0;
        let mut largest_term = 0.0f64;
        for c in &field.coefficients {
            largest_term = largest_term.max((c * power).abs());
            power *= l;
        }
        let terms = format!("the largest term |c_k| l^k of {what}");
        add(&terms, unit, largest_term, &[key, L], false);
        let at_tip = field.eval(l);
        add(&format!("{what}(l)"), unit, at_tip, &[key, L], false);
        let sq = rho_a * field.mul(field).integral(l);
        add(&format!("ρA∫{what}²"), sq_unit, sq, &[RHO, key, L], false);
        let tip = arm.tip_mass * at_tip * at_tip;
        add(
            &format!("m_e {what}(l)²"),
            sq_unit,
            tip,
            &[ME, key, L],
            false,
        );
    }
    let curvature = st.deflection.derivative().derivative();
    let strain = 0.5 * ei * curvature.mul(&curvature).integral(l);
    add(
        "the strain energy ½ EI ∫w''²",
        "J",
        strain,
        &[E, I, "pre_impact.deflection", L],
        false,
    );

    // The impulses, each against what it acts on.
    const IJ: &str = "event.impulses.joint";
    add("the joint impulse", "N m s", imp.joint, &[IJ], true);
    add(
        "the joint impulse's energy J²/2J_r",
        "J",
        imp.joint * imp.joint / (2.0 * arm.hub_inertia),
        &[IJ, JR],
        true,
    );
    const IT: &str = "event.impulses.tip";
    add("the tip impulse", "N s", imp.tip, &[IT], true);
    add(
        "the tip impulse's energy I²/2ρA l",
        "J",
        imp.tip * imp.tip / (2.0 * rho_a * l),
        &[IT, RHO, L],
        true,
    );
    const IO: &str = "event.impulses.object";
    let i_ob = imp.object[0].hypot(imp.object[1]);
    add("the object impulse", "N s", i_ob, &[IO], true);
    const IW: &str = "event.impulses.distributed";
    let mut power = 1.0;
    let mut largest_term = 0.0f64;
    for c in &imp.distributed.coefficients {
        largest_term = largest_term.max((c * power).abs());
        power *= l;
    }
    add(
        "the largest term |c_k| l^k of I_w",
        "N s/m",
        largest_term,
        &[IW, L],
        false,
    );
    let iw_energy = imp.distributed.mul(&imp.distributed).integral(l) / (2.0 * rho_a);
    add(
        "the distributed impulse's energy ∫I_w²/2ρA",
        "J",
        iw_energy,
        &[IW, RHO, L],
        false,
    );
    const ID: &str = "event.detachment.impulse";
    let detachment = match p.event.detachment {
        Some(Detachment::Impulse { magnitude }) => magnitude,
        _ => 0.0,
    };
    add("the detachment impulse", "N s", detachment, &[ID], true);
    if let ObjectInertia::Mass(m) = p.object.inertia {
        if m > 0.0 {
            add(
                "the object impulse's energy |I|²/2m_ob",
                "J",
                i_ob * i_ob / (2.0 * m),
                &[IO, MOB],
                true,
            );
            add(
                "the detachment impulse's energy I²/2m_ob",
                "J",
                detachment * detachment / (2.0 * m),
                &[ID, MOB],
                true,
            );
        }
    }

    // The finite motion.
    let motion = &s.motion;
    let periods = motion.settings.duration * omega2.sqrt();
    add(
        "the duration in units of the frequency scale",
        "rad",
        periods,
        &["simulation.duration", E, I, RHO, L],
        true,
    );
    for key in [
        "friction.coulomb_torque",
        "friction.static_torque",
        "friction.viscous",
        "control.torque",
        "control.stiffness",
        "control.damping",
        "damping.mass_coefficient",
        "damping.stiffness_coefficient",
    ] {
        if let Some(x) = torque_key(s, key) {
            add(key, "", x, &[key], true);
        }
    }
    for key in [
        "friction.coulomb_torque",
        "friction.static_torque",
        "control.torque",
    ] {
        if let Some(x) = torque_key(s, key) {
            add(
                "the torque over the arm's inertia about the joint",
                "rad/s^2",
                x / j_arm,
                &[key, JR, RHO, L, ME],
                true,
            );
        }
    }
    for key in ["friction.viscous", "control.damping"] {
        if let Some(x) = torque_key(s, key) {
            add(
                "the rate gain over the arm's inertia about the joint",
                "1/s",
                x / j_arm,
                &[key, JR, RHO, L, ME],
                true,
            );
        }
    }
    if let Some(k) = torque_key(s, "control.stiffness") {
        add(
            "the control stiffness over the arm's inertia",
            "1/s^2",
            k / j_arm,
            &["control.stiffness", JR, RHO, L, ME],
            true,
        );
    }
    if let Some(c) = torque_key(s, "damping.stiffness_coefficient") {
        add(
            "the damping rate at the element frequency scale",
            "1/s",
            c * omega2_h,
            &["damping.stiffness_coefficient", E, I, RHO, L, N],
            true,
        );
    }
    if let HubMotion::SpinUp {
        spin_rate,
        spin_up_time,
    } = motion.hub
    {
        const OMEGA: &str = "hub.spin_rate";
        const T: &str = "hub.spin_up_time";
        add("the spin rate", "rad/s", spin_rate, &[OMEGA], true);
        add("the spin-up time", "s", spin_up_time, &[T], true);
        let alpha = spin_rate / spin_up_time;
        add(
            "the spin-up's angular acceleration Ω/T",
            "rad/s^2",
            alpha,
            &[OMEGA, T],
            true,
        );
        let energy = 0.5 * j_arm * spin_rate * spin_rate;
        add(
            "the spun-up arm's kinetic energy ½ J Ω²",
            "J",
            energy,
            &[OMEGA, JR, RHO, L, ME],
            true,
        );
    }

    for q in &quantities {
        check_one(s, q)?;
    }
    Ok(())
}
