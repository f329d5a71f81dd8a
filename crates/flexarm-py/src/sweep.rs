//! `sweep`: the event (and with `simulate` the finite motion) over the Cartesian
//! product of swept keys, in parallel, with the rows of the CLI's `sweep.csv`.
//!
//! The grid and the columns are the library's [`flexarm::sweep`], as the CLI's: the
//! first key varies slowest, a point's index is its position in that order; every point
//! is applied with the library's `set_number` and validated before anything runs, and an
//! invalid point is an error naming the point, its values and the key.
//!
//! The points run on a rayon pool in a scoped thread while the calling thread, GIL
//! released, waits for them in slices of [`POLL`]: between slices it re-attaches,
//! reports progress and checks for Ctrl-C. On an exception it sets the cancel flag:
//! no new point starts, and a running simulation unwinds out at its next progress
//! report ([`Interrupted`]); the exception is raised once every worker has stopped.

use crate::convert::{f64_column, i64_column};
use crate::errors::{Interrupted, SolverError, key_error, panic_error, scenario_error_with};
use crate::scenario::{PyScenario, check_elements};
use flexarm::dynamics::simulate;
use flexarm::impulse::{solve_continuous, solve_fe};
use flexarm::scenario::{Scenario, ScenarioError, overrides::set_number};
use flexarm::sweep::{
    MAX_POINTS, OUTCOME_COLUMNS, SIMULATION_COLUMNS, grid_len, number, outcome_values,
    simulation_values,
};
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;
use pyo3::types::{PyList, PyTuple};
use rayon::prelude::*;
use std::panic::{AssertUnwindSafe, catch_unwind, resume_unwind};
use std::sync::atomic::{AtomicBool, AtomicUsize, Ordering};
use std::sync::mpsc;
use std::time::Duration;

/// How long the calling thread waits between two looks at Python (progress, Ctrl-C).
const POLL: Duration = Duration::from_millis(20);

/// The swept keys and their values; point `index`'s values, first key slowest.
struct Grid {
    keys: Vec<String>,
    values: Vec<Vec<f64>>,
    len: usize,
}

impl Grid {
    fn new(keys: Vec<String>, values: Vec<Vec<f64>>) -> PyResult<Self> {
        if keys.is_empty() {
            return Err(PyValueError::new_err(
                "sweep: give at least one key with its values",
            ));
        }
        if keys.len() != values.len() {
            return Err(PyValueError::new_err("sweep: one array of values per key"));
        }
        for (i, (key, v)) in keys.iter().zip(&values).enumerate() {
            if keys[..i].contains(key) {
                return Err(key_error(key, "the key is swept twice"));
            }
            if v.is_empty() {
                return Err(key_error(key, "no values to sweep"));
            }
            if let Some(x) = v.iter().find(|x| !x.is_finite()) {
                return Err(key_error(key, format!("{x} is not a finite number")));
            }
            if grid_len(values[..=i].iter().map(Vec::len)).is_none() {
                return Err(PyValueError::new_err(format!(
                    "sweep: the grid has more than {MAX_POINTS} points"
                )));
            }
        }
        let len = grid_len(values.iter().map(Vec::len)).expect("checked per key");
        Ok(Self { keys, values, len })
    }

    fn point(&self, index: usize) -> Vec<f64> {
        flexarm::sweep::point(&self.values, index)
    }

    /// `key = value, ...` of a point, for messages.
    fn assignments(&self, values: &[f64]) -> String {
        self.keys
            .iter()
            .zip(values)
            .map(|(k, v)| format!("{k} = {}", number(*v)))
            .collect::<Vec<_>>()
            .join(", ")
    }
}

/// One grid point, validated.
struct Point {
    index: usize,
    scenario: Scenario,
    elements: usize,
}

/// The simulation cells of a row (`--simulate`): the library's numbers, and the
/// failure's reason.
struct SimulationCells {
    values: [Option<f64>; 5],
    failure: Option<String>,
}

/// One row of `sweep.csv`, as numbers.
struct Row {
    continuous: [f64; 12],
    elements: usize,
    fe: [f64; 12],
    simulation: Option<SimulationCells>,
}

/// Why a sweep stopped.
enum Stop {
    /// An invalid point: the CLI's message and the library's error.
    Invalid(String, ScenarioError),
    /// A point's solution failed.
    Failed(String),
    /// Cancelled (Ctrl-C, or the progress callback raised).
    Cancelled,
}

/// Applies and validates point `index`.
fn check(
    grid: &Grid,
    base: &toml::Table,
    source: &str,
    elements: Option<usize>,
    index: usize,
) -> Result<Point, Stop> {
    let values = grid.point(index);
    let at = || format!("{source}: point {index} ({})", grid.assignments(&values));
    let mut t = base.clone();
    for (key, &v) in grid.keys.iter().zip(&values) {
        set_number(&mut t, key, v)
            .map_err(|e| Stop::Invalid(format!("{}: {}: {}", at(), e.key, e.message), e))?;
    }
    let scenario = Scenario::from_table(&t, source).map_err(|e| {
        let message = if e.key.is_empty() {
            format!("{}: {}", at(), e.message)
        } else {
            format!("{}: {}: {}", at(), e.key, e.message)
        };
        Stop::Invalid(message, e)
    })?;
    Ok(Point {
        index,
        elements: elements.unwrap_or(scenario.elements),
        scenario,
    })
}

/// Both impulsive solutions of a point and, with `with_simulation`, its finite motion.
fn evaluate(
    grid: &Grid,
    p: &Point,
    with_simulation: bool,
    cancel: &AtomicBool,
) -> Result<Row, Stop> {
    let s = &p.scenario;
    let failed = |what: &str, e: &dyn std::fmt::Display| {
        Stop::Failed(format!(
            "{}: point {} ({}): {what}: {e}",
            s.source_name,
            p.index,
            grid.assignments(&grid.point(p.index))
        ))
    };
    let event = s.event_problem();
    let cont = solve_continuous(&event).map_err(|e| failed("continuous solution", &e))?;
    let fe = solve_fe(&event, p.elements).map_err(|e| failed("finite-element solution", &e))?;
    let simulation = if with_simulation {
        let run = catch_unwind(AssertUnwindSafe(|| {
            simulate(&s.problem, p.elements, &s.motion, &mut |_| {
                if cancel.load(Ordering::Relaxed) {
                    resume_unwind(Box::new(Interrupted));
                }
            })
        }));
        let run = match run {
            Ok(Ok(run)) => run,
            Ok(Err(e)) => return Err(failed("simulation", &e)),
            Err(payload) if payload.is::<Interrupted>() => return Err(Stop::Cancelled),
            Err(payload) => resume_unwind(payload),
        };
        let m = &run.summary;
        Some(SimulationCells {
            values: simulation_values(m),
            failure: m.failure.as_ref().map(|f| f.reason.clone()),
        })
    } else {
        None
    };
    Ok(Row {
        continuous: outcome_values(&cont.outcome),
        elements: p.elements,
        fe: outcome_values(&fe.outcome),
        simulation,
    })
}

/// Validates every point, then evaluates them; the rows in point order.
fn run(
    grid: &Grid,
    base: &toml::Table,
    source: &str,
    elements: Option<usize>,
    with_simulation: bool,
    cancel: &AtomicBool,
    done: &AtomicUsize,
) -> Result<Vec<Row>, Stop> {
    let points = (0..grid.len)
        .into_par_iter()
        .map(|i| {
            if cancel.load(Ordering::Relaxed) {
                return Err(Stop::Cancelled);
            }
            check(grid, base, source, elements, i)
        })
        .collect::<Result<Vec<Point>, Stop>>();
    let points = match points {
        Ok(p) => p,
        Err(Stop::Cancelled) => return Err(Stop::Cancelled),
        // Some point is invalid: report the first in index order, as the CLI does.
        Err(other) => {
            return Err((0..grid.len)
                .into_par_iter()
                .find_map_first(|i| check(grid, base, source, elements, i).err())
                .unwrap_or(other));
        }
    };
    points
        .par_iter()
        .map(|p| {
            if cancel.load(Ordering::Relaxed) {
                return Err(Stop::Cancelled);
            }
            let row = evaluate(grid, p, with_simulation, cancel);
            done.fetch_add(1, Ordering::Relaxed);
            row
        })
        .collect()
}

/// The columns of `sweep.csv` as `[(name, bytes or list, dtype), ...]`.
fn columns<'py>(
    py: Python<'py>,
    grid: &Grid,
    rows: &[Row],
    with_simulation: bool,
) -> PyResult<Bound<'py, PyList>> {
    let list = PyList::empty(py);
    let n = rows.len();
    let push = |name: &str, payload: Bound<'py, PyAny>, dtype: &str| {
        list.append(PyTuple::new(
            py,
            [
                name.into_pyobject(py)?.into_any(),
                payload,
                dtype.into_pyobject(py)?.into_any(),
            ],
        )?)
    };
    push("point", i64_column(py, n, |i| i as i64)?.into_any(), "i8")?;
    for (k, key) in grid.keys.iter().enumerate() {
        push(
            key,
            f64_column(py, n, |i| grid.point(i)[k])?.into_any(),
            "f8",
        )?;
    }
    for (k, name) in OUTCOME_COLUMNS.iter().enumerate() {
        let column = f64_column(py, n, |i| rows[i].continuous[k])?;
        push(&format!("continuous_{name}"), column.into_any(), "f8")?;
    }
    push(
        "fe_elements",
        i64_column(py, n, |i| rows[i].elements as i64)?.into_any(),
        "i8",
    )?;
    for (k, name) in OUTCOME_COLUMNS.iter().enumerate() {
        let column = f64_column(py, n, |i| rows[i].fe[k])?;
        push(&format!("fe_{name}"), column.into_any(), "f8")?;
    }
    if with_simulation {
        let sim = |i: usize| rows[i].simulation.as_ref().expect("simulated rows");
        let [numbers @ .., failure] = SIMULATION_COLUMNS;
        for (k, name) in numbers.iter().enumerate() {
            let column = f64_column(py, n, |i| sim(i).values[k].unwrap_or(f64::NAN))?;
            push(name, column.into_any(), "f8")?;
        }
        let failures = PyList::empty(py);
        for i in 0..n {
            failures.append(sim(i).failure.as_deref())?;
        }
        push(failure, failures.into_any(), "O")?;
    }
    Ok(list)
}

/// The sweep's columns; the Python layer makes them NumPy arrays.
#[pyfunction]
#[pyo3(signature = (s, keys, values, simulate = false, threads = None, elements = None, progress = None))]
#[allow(clippy::too_many_arguments)]
pub fn sweep_raw<'py>(
    py: Python<'py>,
    s: PyRef<'py, PyScenario>,
    keys: Vec<String>,
    values: Vec<Vec<f64>>,
    simulate: bool,
    threads: Option<i64>,
    elements: Option<i64>,
    progress: Option<Py<PyAny>>,
) -> PyResult<Bound<'py, PyList>> {
    let grid = Grid::new(keys, values)?;
    let elements = match elements {
        None => None,
        Some(n) => {
            if grid.keys.iter().any(|k| k == "discretization.elements") {
                return Err(key_error(
                    "elements",
                    "elements= and the swept key discretization.elements: give one of them",
                ));
            }
            Some(check_elements(Some(n), 0)?)
        }
    };
    let cores = std::thread::available_parallelism().map_or(1, |n| n.get());
    let threads = match threads {
        None => cores,
        Some(t) if t >= 1 => (t as usize).min(cores),
        Some(t) => return Err(key_error("threads", format!("= {t}: must be ≥ 1"))),
    }
    .min(grid.len)
    .max(1);
    let base = s.table.clone();
    let source = s.valid.source_name.clone();
    drop(s);
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()
        .map_err(|e| SolverError::new_err(format!("cannot start the worker threads: {e}")))?;

    let cancel = AtomicBool::new(false);
    let done = AtomicUsize::new(0);
    let mut stopped: Option<PyErr> = None;
    let total = grid.len;
    let outcome = py.detach(|| {
        std::thread::scope(|scope| {
            let (tx, rx) = mpsc::channel();
            let (grid, base, source, cancel, done) = (&grid, &base, &source, &cancel, &done);
            let worker = scope.spawn(move || {
                let result = catch_unwind(AssertUnwindSafe(|| {
                    pool.install(|| run(grid, base, source, elements, simulate, cancel, done))
                }));
                let _ = tx.send(());
                result
            });
            let mut reported = usize::MAX;
            while rx.recv_timeout(POLL).is_err() && !worker.is_finished() {
                if stopped.is_some() {
                    continue;
                }
                let d = done.load(Ordering::Relaxed);
                let looked = Python::attach(|py| {
                    if let Some(callback) = &progress {
                        if d != reported {
                            callback.call1(py, (d, total))?;
                        }
                    }
                    py.check_signals()
                });
                reported = d;
                if let Err(e) = looked {
                    stopped = Some(e);
                    cancel.store(true, Ordering::Relaxed);
                }
            }
            worker.join().unwrap_or_else(Err)
        })
    });
    if let Some(e) = stopped {
        return Err(e);
    }
    let rows = match outcome {
        Ok(Ok(rows)) => rows,
        Ok(Err(Stop::Invalid(message, e))) => return Err(scenario_error_with(message, &e)),
        Ok(Err(Stop::Failed(message))) => return Err(SolverError::new_err(message)),
        Ok(Err(Stop::Cancelled)) => {
            return Err(SolverError::new_err("sweep: cancelled"));
        }
        Err(payload) => return Err(panic_error(&*payload)),
    };
    if let Some(callback) = &progress {
        callback.call1(py, (total, total))?;
    }
    columns(py, &grid, &rows, simulate)
}
