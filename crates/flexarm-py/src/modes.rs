//! `modes`: the natural frequencies after the event, exact and FE, with errors and
//! observed orders: the object of `flexarm modes --json`.
//!
//! Glue: the comparison (FE at N and N/2 against the exact frequencies) is the CLI's
//! `commands/modes.rs` `compare`, which belongs in the library (see the crate's report).

use crate::errors::{guarded, key_error, solver_error};
use crate::scenario::{PyScenario, check_elements};
use flexarm::impulse::Contact;
use flexarm::impulse::convergence::observed_order;
use flexarm::modes::{
    FeModes, FeProblem, ModalBeam, Root, fe_modes, natural_frequencies, rotating_frequencies,
};
use pyo3::prelude::*;
use serde_json::{Value, json};

/// Largest dimensionless spin of `spin_rate` (the CLI's `MAX_SPIN_PARAMETER`).
const MAX_SPIN_PARAMETER: f64 = 100.0;

/// Errors at or below this are the exact frequencies' own rounding: no order from them.
const ROUND_OFF: f64 = 1e-13;

/// One eigenproblem: exact and FE frequencies, errors and orders.
struct Comparison {
    exact: Vec<f64>,
    fe: FeModes,
    errors: Vec<f64>,
    orders: Vec<Option<f64>>,
}

impl Comparison {
    fn json(&self) -> Value {
        json!({
            "continuous": self.exact,
            "finite_element": self.fe.frequencies_hz(),
            "relative_error": self.errors,
            "order": self.orders,
        })
    }
}

/// FE frequencies at `n` and `n/2` elements against the exact ones.
fn compare(
    beam: &ModalBeam,
    problem: FeProblem,
    exact: Vec<f64>,
    n: usize,
    count: usize,
) -> Result<Comparison, String> {
    let fe = fe_modes(beam, problem, n, count).map_err(|e| e.to_string())?;
    let f = fe.frequencies_hz();
    let errors: Vec<f64> = f.iter().zip(&exact).map(|(a, b)| (a - b) / b).collect();
    let half = n / 2;
    let coarse = if half >= 1 {
        Some(
            fe_modes(beam, problem, half, count.min(2 * half))
                .map_err(|e| e.to_string())?
                .frequencies_hz(),
        )
    } else {
        None
    };
    let orders = (0..count)
        .map(|i| {
            let coarse = coarse.as_ref()?.get(i)?;
            if errors[i].abs() <= ROUND_OFF {
                return None;
            }
            observed_order(half, (coarse - exact[i]) / exact[i], n, errors[i])
        })
        .collect();
    Ok(Comparison {
        exact,
        fe,
        errors,
        orders,
    })
}

/// The modes study as the CLI's JSON object.
fn study(
    scenario: &flexarm::scenario::Scenario,
    n: usize,
    count: usize,
    spin_rate: Option<f64>,
    without_object: bool,
) -> PyResult<Value> {
    let problem = &scenario.problem;
    let source = &scenario.source_name;
    let end_effector = problem.arm.tip_mass;
    let (tip_mass, carried) =
        if without_object || !matches!(problem.event.contact, Contact::Capture) {
            (end_effector, false)
        } else {
            match problem.object.mass() {
                Some(m) => (end_effector + m, true),
                None => {
                    return Err(key_error(
                        "object.fixed",
                        format!(
                            "{source}: the arm captures a fixed environment, so its tip is held \
                             after the event (a boundary condition `modes` does not model); use \
                             without_object=True for the free arm"
                        ),
                    ));
                }
            }
        };
    let arm = &problem.arm;
    let beam = ModalBeam {
        length: arm.length,
        linear_density: arm.linear_density,
        flexural_rigidity: arm.flexural_rigidity(),
        hub_inertia: arm.hub_inertia,
        tip_mass,
    };
    if let Some(omega) = spin_rate {
        let lambda = beam.spin_parameter(omega);
        if lambda.is_nan() || lambda > MAX_SPIN_PARAMETER {
            return Err(key_error(
                "spin_rate",
                format!(
                    "= {omega}: the dimensionless spin λ = Ω sqrt(ρA l⁴/EI) = {lambda:.4} of \
                     {source} exceeds {MAX_SPIN_PARAMETER}, the most the rotating-beam solver \
                     resolves (at most Ω = {:.4} rad/s for this arm)",
                    MAX_SPIN_PARAMETER * beam.frequency_scale()
                ),
            ));
        }
    }
    let failed = |what: &str| {
        let context = format!("{source}: {what}");
        move |e: String| solver_error(&context, e)
    };
    let exact = |root: Root, what: &str| {
        natural_frequencies(&beam, root, count).map_err(|e| failed(what)(e.to_string()))
    };
    let locked = compare(
        &beam,
        FeProblem::Locked,
        exact(Root::Locked, "exact Locked frequencies")?,
        n,
        count,
    )
    .map_err(failed("joint-locked FE modes"))?;
    let free = compare(
        &beam,
        FeProblem::Free,
        exact(Root::Free, "exact Free frequencies")?,
        n,
        count,
    )
    .map_err(failed("joint-free FE modes"))?;
    let mut v = json!({
        "scenario": source,
        "elements": n,
        "order_elements": (n >= 2).then_some(n / 2),
        "tip_mass": tip_mass,
        "object_carried": carried,
        "joint_locked": locked.json(),
        "joint_free": free.json(),
    });
    if let Some(r) = free.fe.rigid_mode() {
        v["joint_free"]["rigid_mode"] = json!({
            "eigenvalue": r.eigenvalue,
            "dense_eigenvalue": r.dense_eigenvalue,
            "ratio": r.ratio,
            "alignment": r.alignment,
        });
    }
    if let Some(spin_rate) = spin_rate {
        let exact = rotating_frequencies(&beam, spin_rate, count)
            .map_err(|e| failed("exact rotating-beam frequencies")(e.to_string()))?;
        let s = compare(&beam, FeProblem::Spinning { spin_rate }, exact, n, count)
            .map_err(failed("spinning FE modes"))?;
        let mut o = s.json();
        o["spin_rate"] = json!(spin_rate);
        o["spin_parameter"] = json!(beam.spin_parameter(spin_rate));
        v["spinning"] = o;
    }
    Ok(v)
}

/// Natural frequencies of the arm after the event (joint locked and joint free, exact
/// and FE, errors and observed orders; with `spin_rate` the steadily spinning arm).
#[pyfunction]
#[pyo3(signature = (s, count = 5, elements = None, spin_rate = None, without_object = false))]
pub fn modes<'py>(
    py: Python<'py>,
    s: PyRef<'py, PyScenario>,
    count: i64,
    elements: Option<i64>,
    spin_rate: Option<f64>,
    without_object: bool,
) -> PyResult<Bound<'py, PyAny>> {
    if count < 1 {
        return Err(key_error(
            "count",
            format!("= {count}: give at least one mode"),
        ));
    }
    if let Some(omega) = spin_rate {
        if !(omega.is_finite() && omega >= 0.0) {
            return Err(key_error(
                "spin_rate",
                format!("= {omega}: must be a finite, non-negative spin rate in rad/s"),
            ));
        }
    }
    let n = check_elements(elements, s.valid.elements)?;
    let scenario = s.valid.clone();
    drop(s);
    let count = count as usize;
    let v = py.detach(|| guarded(|| study(&scenario, n, count, spin_rate, without_object)))?;
    crate::convert::json_to_py(py, &v)
}
