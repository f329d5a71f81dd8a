"""Type stubs of the extension module flexarm._flexarm (the Rust engine's interface).

Public names are re-exported by ``flexarm``; ``simulate_raw`` and ``sweep_raw`` are
wrapped there by :func:`flexarm.simulate` and :func:`flexarm.sweep`.
"""

import os
from typing import Any, Callable, Dict, List, Optional, Sequence, Tuple, Union

#: The built-in paper scenario's TOML text (``scenarios/paper-capture.toml``).
PAPER_SCENARIO: str
COLUMNS: Tuple[str, ...]

class Scenario:
    """A validated scenario: the TOML file's table and the model it defines.

    Keys are the scenario file's, addressed by dotted paths as ``flexarm sweep --set``
    addresses them: ``s["arm.length"]``, ``s["object.velocity.1"]`` (the approach
    speed), ``s["friction"]`` (a whole section, as a dict). Every assignment or deletion
    is validated at once; a rejected one raises :class:`flexarm.ScenarioError` (a
    ``ValueError``; :class:`flexarm.ScenarioTypeError`, also a ``TypeError``, for a
    value of the wrong type) naming the key, and leaves the scenario unchanged.
    """

    @staticmethod
    def paper() -> Scenario:
        """The paper's experiment: capture of 0.5 kg approaching at 0.76 m/s."""
    @staticmethod
    def from_toml(source: Union[str, os.PathLike[str]]) -> Scenario:
        """A scenario from a TOML file (a path) or TOML text (a str with a newline or ``=``)."""
    @staticmethod
    def from_dict(d: Dict[str, Any]) -> Scenario:
        """A scenario from a dict of the TOML file's shape."""
    def to_dict(self) -> Dict[str, Any]:
        """The scenario as a dict of the TOML file's shape (a copy)."""
    def to_toml(self) -> str:
        """The scenario as TOML text; ``Scenario.from_toml`` reads it back equal."""
    def copy(self) -> Scenario:
        """An independent copy."""
    def __copy__(self) -> Scenario: ...
    def __deepcopy__(self, memo: Any) -> Scenario: ...
    def __getitem__(self, key: str) -> Any:
        """The value at a dotted key; ``KeyError`` when the scenario does not set it."""
    def __setitem__(self, key: str, value: Any) -> None:
        """Sets (creating missing sections) and validates the value at a dotted key."""
    def __delitem__(self, key: str) -> None:
        """Removes a key or a whole section and validates."""
    def __contains__(self, key: str) -> bool: ...
    def __eq__(self, other: object) -> bool: ...
    def __reduce__(self) -> Tuple[Any, ...]: ...
    @property
    def source_name(self) -> str:
        """Where it came from: a path, "<string>", "<dict>" or "built-in paper scenario"."""
    @property
    def elements(self) -> int:
        """Finite elements N (``discretization.elements``, default 10)."""
    @property
    def duration(self) -> float:
        """Simulated time after the event, s (``simulation.duration``, default 10)."""
    @property
    def sample_rate(self) -> float:
        """Samples per second (``simulation.sample_rate``, default 500)."""

def impulse(s: Scenario, elements: Optional[int] = None) -> Dict[str, Dict[str, Any]]:
    """Both solutions of the event: ``{"continuous": {...}, "finite_element": {...}}``,
    the object of ``flexarm impulse --json``: ``joint_rate`` rad/s, ``tip_rate`` m/s,
    ``object_velocity`` [x0, y0] m/s, ``contact_impulse`` and ``joint_reaction_impulse``
    [x0, y0] N s, ``energy_before``/``energy_after`` J,
    ``angular_momentum_before``/``angular_momentum_after`` kg m²/s; the continuous
    solution adds ``deflection_rate`` (coefficients of ẇ⁺(x)), the FE one ``elements``.
    A Coulomb collision (``tangential = "coulomb"``) adds ``impact``: ``regime``
    ("slip", "stick" or "reversal"), ``restitution_law``, ``normal_impulse``,
    ``tangential_impulse`` and ``compression_impulse`` N s (on the object, rotating
    frame), ``energy_lost`` J."""

def convergence(s: Scenario, elements: Sequence[int] = (5, 10, 15, 20)) -> Dict[str, Any]:
    """The FE solution per element count against the continuous one (``continuous``,
    ``finite_element`` rows with ``error``, ``order``, ``richardson``): the object of
    ``flexarm convergence --json``, with ``paper_table_1`` for the paper's scenario."""

def modes(
    s: Scenario,
    count: int = 5,
    elements: Optional[int] = None,
    spin_rate: Optional[float] = None,
    without_object: bool = False,
) -> Dict[str, Any]:
    """Natural frequencies after the event (Hz), joint locked and free, exact and FE,
    with relative errors and observed orders; ``spin_rate`` (rad/s) adds the steadily
    spinning arm: the object of ``flexarm modes --json``."""

def simulate_raw(
    s: Scenario,
    elements: Optional[int] = None,
    integrator: Optional[str] = None,
    progress: Optional[Callable[[float], Any]] = None,
) -> Tuple[List[Tuple[str, bytearray, str]], Dict[str, Any], Optional[Tuple[float, str]]]:
    """The finite motion's raw columns, summary and failure (see :func:`flexarm.simulate`)."""

def sweep_raw(
    s: Scenario,
    keys: List[str],
    values: List[List[float]],
    simulate: bool = False,
    threads: Optional[int] = None,
    elements: Optional[int] = None,
    progress: Optional[Callable[[int, int], Any]] = None,
) -> List[Tuple[str, Any, str]]:
    """A sweep's raw columns (see :func:`flexarm.sweep`)."""

def _bench_impulse(s: Scenario, elements: int, iterations: int) -> float:
    """Benchmark hook: seconds per call of the library's two solves alone."""

def _bench_conversion(s: Scenario, iterations: int) -> Tuple[float, float, float]:
    """Benchmark hook: seconds per conversion of a run (columns, summary) and of the run."""
