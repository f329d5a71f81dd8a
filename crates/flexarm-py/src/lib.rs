//! The extension module `flexarm._flexarm`: conversions and errors over the `flexarm`
//! library, no physics. The Python layer (`python/flexarm`) wraps the raw columns in
//! NumPy arrays and a `Trajectory`; `_flexarm.pyi` there is the typed interface.
//!
//! Every call into the library runs with the GIL released where it can take long
//! (`simulate`, `sweep`, `convergence`, `modes`) and inside `catch_unwind`: a panic
//! becomes `flexarm.SolverError`, never an abort of the interpreter. The outputs are
//! built by the serde code the CLI uses for its JSON, so the dicts equal the CLI's
//! `--json` objects and `summary.json`.

mod convert;
mod errors;
mod modes;
mod scenario;
mod sweep;
mod trajectory;

use convert::to_py;
use errors::{guarded, solver_error};
use flexarm::impulse::convergence::study;
use flexarm::impulse::{Outcome, solve_continuous, solve_fe};
use flexarm::reference::TABLE_1;
use pyo3::intern;
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyList};
use scenario::{PyScenario, check_elements};

/// Element counts from which `impulse` releases the GIL.
const DETACH_ELEMENTS: usize = 1000;

/// The event's continuous and finite-element solutions: the fields of
/// `flexarm impulse --json`.
#[pyfunction]
#[pyo3(signature = (s, elements = None))]
fn impulse<'py>(
    py: Python<'py>,
    s: PyRef<'py, PyScenario>,
    elements: Option<i64>,
) -> PyResult<Bound<'py, PyDict>> {
    let n = check_elements(elements, s.valid.elements)?;
    let solve = |scenario: &flexarm::scenario::Scenario| {
        guarded(|| {
            let event = scenario.event_problem();
            let cont = solve_continuous(&event).map_err(|e| {
                solver_error(&format!("{}: continuous solution", scenario.source_name), e)
            })?;
            let fe = solve_fe(&event, n).map_err(|e| {
                solver_error(
                    &format!("{}: finite-element solution", scenario.source_name),
                    e,
                )
            })?;
            Ok((cont, fe))
        })
    };
    // Small meshes solve in microseconds, less than releasing the GIL costs; large
    // ones (0.27 ms at 1000 elements, 0.45 s at 10⁶) run detached, on a copy.
    let (cont, fe) = if n < DETACH_ELEMENTS {
        solve(&s.valid)?
    } else {
        let scenario = s.valid.clone();
        drop(s);
        py.detach(|| solve(&scenario))?
    };
    let c = outcome_dict(py, &cont.outcome)?;
    c.set_item(
        intern!(py, "deflection_rate"),
        &cont.deflection_rate.coefficients,
    )?;
    let f = outcome_dict(py, &fe.outcome)?;
    f.set_item(intern!(py, "elements"), n)?;
    let out = PyDict::new(py);
    out.set_item(intern!(py, "continuous"), c)?;
    out.set_item(intern!(py, "finite_element"), f)?;
    Ok(out)
}

/// An impulsive outcome as the dict of its JSON (the CLI's), built directly with
/// interned keys: the serde route costs more than the FE solve at 10 elements. The
/// tests check the keys and values against `flexarm impulse --json`.
fn outcome_dict<'py>(py: Python<'py>, o: &Outcome) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    let pair = |v: [f64; 2]| PyList::new(py, v);
    d.set_item(
        intern!(py, "angular_momentum_after"),
        o.angular_momentum_after,
    )?;
    d.set_item(
        intern!(py, "angular_momentum_before"),
        o.angular_momentum_before,
    )?;
    d.set_item(intern!(py, "contact_impulse"), pair(o.contact_impulse)?)?;
    d.set_item(intern!(py, "energy_after"), o.energy_after)?;
    d.set_item(intern!(py, "energy_before"), o.energy_before)?;
    d.set_item(intern!(py, "joint_rate"), o.joint_rate)?;
    d.set_item(
        intern!(py, "joint_reaction_impulse"),
        pair(o.joint_reaction_impulse)?,
    )?;
    d.set_item(intern!(py, "object_velocity"), pair(o.object_velocity)?)?;
    d.set_item(intern!(py, "tip_rate"), o.tip_rate)?;
    // Present only for a Coulomb collision, as in the JSON (serde skips `None`).
    if let Some(i) = &o.impact {
        let impact = PyDict::new(py);
        impact.set_item(intern!(py, "compression_impulse"), i.compression_impulse)?;
        impact.set_item(intern!(py, "energy_lost"), i.energy_lost)?;
        impact.set_item(intern!(py, "normal_impulse"), i.normal_impulse)?;
        impact.set_item(intern!(py, "regime"), i.regime.name())?;
        impact.set_item(intern!(py, "restitution_law"), i.restitution_law.name())?;
        impact.set_item(intern!(py, "tangential_impulse"), i.tangential_impulse)?;
        d.set_item(intern!(py, "impact"), impact)?;
    }
    Ok(d)
}

/// Benchmark hook: seconds per call of the library's two solves alone (the Rust side
/// of `impulse`), over `iterations` calls, for the overhead benchmark.
#[pyfunction]
fn _bench_impulse(s: PyRef<'_, PyScenario>, elements: usize, iterations: usize) -> f64 {
    let problem = &s.valid.problem;
    let started = std::time::Instant::now();
    for _ in 0..iterations {
        let c = solve_continuous(std::hint::black_box(problem));
        let f = solve_fe(std::hint::black_box(problem), elements);
        std::hint::black_box((c.is_ok(), f.is_ok()));
    }
    started.elapsed().as_secs_f64() / iterations.max(1) as f64
}

/// The FE solution for each element count against the continuous one (errors,
/// observed orders, Richardson estimates): `flexarm convergence --json`.
#[pyfunction]
#[pyo3(signature = (s, elements = vec![5, 10, 15, 20]))]
fn convergence<'py>(
    py: Python<'py>,
    s: PyRef<'py, PyScenario>,
    elements: Vec<i64>,
) -> PyResult<Bound<'py, PyAny>> {
    if elements.is_empty() {
        return Err(errors::key_error(
            "elements",
            "give at least one element count",
        ));
    }
    let counts = elements
        .iter()
        .map(|&n| check_elements(Some(n), 0))
        .collect::<PyResult<Vec<usize>>>()?;
    let scenario = s.valid.clone();
    let paper = s.table == PyScenario::paper()?.table;
    // Not borrowed while detached: another thread may edit the scenario meanwhile.
    drop(s);
    let result = py.detach(|| {
        guarded(|| {
            study(&scenario.event_problem(), &counts).map_err(|e| {
                solver_error(&format!("{}: convergence study", scenario.source_name), e)
            })
        })
    })?;
    let v = to_py(py, &result)?;
    if paper {
        let rows = PyList::empty(py);
        for r in TABLE_1 {
            let row = PyDict::new(py);
            row.set_item("elements", r.elements)?;
            row.set_item("joint_rate", r.joint_rate)?;
            row.set_item("tip_rate", r.tip_rate)?;
            rows.append(row)?;
        }
        v.set_item("paper_table_1", rows)?;
    }
    Ok(v)
}

/// The extension module.
#[pymodule]
fn _flexarm(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_class::<PyScenario>()?;
    m.add_function(wrap_pyfunction!(impulse, m)?)?;
    m.add_function(wrap_pyfunction!(convergence, m)?)?;
    m.add_function(wrap_pyfunction!(modes::modes, m)?)?;
    m.add_function(wrap_pyfunction!(trajectory::simulate_raw, m)?)?;
    m.add_function(wrap_pyfunction!(sweep::sweep_raw, m)?)?;
    m.add_function(wrap_pyfunction!(_bench_impulse, m)?)?;
    m.add_function(wrap_pyfunction!(trajectory::_bench_conversion, m)?)?;
    m.add("PAPER_SCENARIO", flexarm::scenario::PAPER_SCENARIO)?;
    m.add(
        "COLUMNS",
        pyo3::types::PyTuple::new(m.py(), flexarm::dynamics::Sample::COLUMNS)?,
    )?;
    Ok(())
}
