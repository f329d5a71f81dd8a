"""flexarm: impulsive and finite motion of a flexible robot arm, from Python.

A rigid hub on a revolute joint, a uniform Euler–Bernoulli link clamped to it and an
end-effector mass capture or hit an object (J. Kövecses, W. L. Cleghorn, J. Sound
Vib. 269 (2004) 183–195). The Rust library ``flexarm`` computes; this package converts.

>>> import flexarm
>>> s = flexarm.Scenario.paper()          # the paper's capture at 0.76 m/s
>>> round(flexarm.impulse(s)["continuous"]["tip_rate"], 10)
-0.3619047619
>>> s["object.velocity.1"] = -1.2         # dotted keys, as `flexarm sweep --set`
>>> traj = flexarm.simulate(s)            # NumPy arrays: traj.t, traj.tip_deflection, ...

The outputs are those of the CLI: ``impulse`` the object of ``flexarm impulse --json``,
``convergence`` of ``flexarm convergence --json``, ``modes`` of ``flexarm modes --json``,
``simulate`` the columns of ``trajectory.csv`` and ``summary.json``, ``sweep`` the
columns of ``sweep.csv``. Invalid input raises :class:`ScenarioError` (a
``ValueError``) or :class:`ScenarioTypeError` (also a ``TypeError``) naming the key.
Long computations release the GIL, and Ctrl-C interrupts ``simulate`` and ``sweep``.
"""

from __future__ import annotations

import math
import sys
from typing import Any, Callable, Dict, Mapping, Optional, Union

import numpy as np

from ._errors import ScenarioError, ScenarioTypeError, SimulationError, SolverError
from ._flexarm import PAPER_SCENARIO, Scenario, convergence, impulse, modes
from ._flexarm import simulate_raw as _simulate_raw
from ._flexarm import sweep_raw as _sweep_raw
from ._trajectory import COLUMNS, Trajectory, _array

__all__ = [
    "COLUMNS",
    "PAPER_SCENARIO",
    "Scenario",
    "ScenarioError",
    "ScenarioTypeError",
    "SimulationError",
    "SolverError",
    "Trajectory",
    "convergence",
    "impulse",
    "modes",
    "simulate",
    "sweep",
]

__version__ = "0.1.0"

Progress = Union[None, bool, Callable[[float], Any]]


class _Bar:
    """``progress=True``: a tqdm bar over simulated time, or a line on stderr without tqdm."""

    def __init__(self, total: float, unit: str) -> None:
        self.total = total
        self.unit = unit
        try:
            from tqdm.auto import tqdm
        except ImportError:
            self.bar = None
        else:
            self.bar = tqdm(total=total, unit=unit)
        self.last = 0.0

    def __call__(self, done: float, total: Optional[float] = None) -> None:
        if self.bar is not None:
            self.bar.update(done - self.last)
        else:
            print(f"\rflexarm: {done:g} of {self.total:g} {self.unit}", end="", file=sys.stderr)
        self.last = done

    def close(self) -> None:
        if self.bar is not None:
            self.bar.close()
        else:
            print(file=sys.stderr)


def simulate(
    s: Scenario,
    elements: Optional[int] = None,
    integrator: Optional[str] = None,
    progress: Progress = None,
) -> Trajectory:
    """The finite motion after the event (the paper's Figs. 2–3), as ``flexarm simulate``.

    ``elements`` overrides ``discretization.elements``, ``integrator`` the scenario's
    ``simulation.integrator`` ("auto", "exact", "dopri5", "dop853"). ``progress`` is
    called with the simulated time reached (s) at each stick/slip switch and at the end;
    ``progress=True`` shows a tqdm bar (a line on stderr without tqdm). An exception
    raised by it, or Ctrl-C, stops the run and propagates (``KeyboardInterrupt``).

    Raises :class:`SimulationError` when the integration stops early: its
    ``trajectory`` holds the samples computed, ``time`` and ``reason`` say where and why.
    """
    bar = _Bar(s.duration, "s") if progress is True else None
    callback = bar if bar is not None else (progress or None)
    try:
        columns, summary, failure = _simulate_raw(s, elements, integrator, callback)
    finally:
        if bar is not None:
            bar.close()
    trajectory = Trajectory(columns, summary)
    if failure is not None:
        time, reason = failure
        e = SimulationError(
            f"{summary['scenario']}: integration stopped at t = {time:g} s: {reason}"
        )
        e.trajectory = trajectory
        e.time = time
        e.reason = reason
        raise e
    return trajectory


def _values(key: str, values: Any) -> list:
    """The values of one swept key as a list of floats (TypeError naming the key)."""
    if isinstance(values, (str, bytes)):
        raise ScenarioTypeError(
            f"{key}: expected numbers to sweep, found a {type(values).__name__}", key
        )
    try:
        array = np.asarray(values, dtype=np.float64)
    except (TypeError, ValueError) as e:
        raise ScenarioTypeError(f"{key}: expected numbers to sweep ({e})", key) from None
    if array.dtype.kind not in "fiu":  # pragma: no cover - asarray(dtype=float) guarantees
        raise ScenarioTypeError(f"{key}: expected numbers to sweep", key)
    return array.ravel().tolist()


def sweep(
    s: Scenario,
    grid: Mapping[str, Any],
    simulate: bool = False,
    threads: Optional[int] = None,
    elements: Optional[int] = None,
    progress: Union[None, bool, Callable[[int, int], Any]] = None,
) -> Dict[str, np.ndarray]:
    """The event (and with ``simulate=True`` the finite motion) over a grid of keys.

    ``grid`` maps dotted keys to arrays of values (``{"object.velocity.1":
    np.linspace(-1.5, -0.1, 50)}``); several keys give their Cartesian product, the
    first varying slowest. Returns the columns of ``flexarm sweep``'s ``sweep.csv`` as
    arrays, one row per point: ``point``, the swept keys, ``continuous_*``,
    ``fe_elements``, ``fe_*`` and with ``simulate`` ``peak_tip_deflection``,
    ``peak_root_moment``, ``settle_time`` (NaN unless the joint ends stuck),
    ``final_joint_angle``, ``impacts`` (their number) and ``simulation_failure`` (None
    or the reason). Every point
    is validated first (:class:`ScenarioError` naming the point and the key). Points
    run on ``threads`` threads (all cores by default), GIL released; ``progress`` is
    called with (points done, points); Ctrl-C stops the sweep (``KeyboardInterrupt``).
    ``pandas.DataFrame(result)`` makes it a table.
    """
    if not isinstance(grid, Mapping):
        raise TypeError(f"sweep: grid must be a mapping of keys to values, found a {type(grid).__name__}")
    keys = [str(k) for k in grid]
    values = [_values(k, grid[k]) for k in grid]
    bar = None
    if progress is True:
        bar = _Bar(math.prod(len(v) for v in values), "points")
        callback: Any = lambda done, total: bar(done)  # noqa: E731
    else:
        callback = progress or None
    try:
        columns = _sweep_raw(s, keys, values, simulate, threads, elements, callback)
    finally:
        if bar is not None:
            bar.close()
    return {name: _array(payload, dtype) for name, payload, dtype in columns}
