"""The exceptions of flexarm (raised by the Rust extension and the Python layer)."""

from __future__ import annotations

from typing import TYPE_CHECKING, Optional

if TYPE_CHECKING:
    from ._trajectory import Trajectory


class ScenarioError(ValueError):
    """An invalid scenario: ``key`` is the dotted key (``""`` for the whole file),
    ``source`` the file or origin; the message is the CLI's, ``SOURCE: KEY: what``."""

    def __init__(self, message: str, key: str = "", source: str = "") -> None:
        super().__init__(message)
        self.key = key
        self.source = source


class ScenarioTypeError(ScenarioError, TypeError):
    """A scenario value of the wrong type (a string where a number belongs, say):
    both a :class:`ScenarioError` (a ``ValueError``) and a ``TypeError``."""


class SolverError(RuntimeError):
    """A solver failed (an indeterminate event, an unfactorizable matrix), or an
    internal error of flexarm was caught at the boundary."""


class SimulationError(SolverError):
    """The finite motion stopped early (``trajectory`` holds the samples computed up to
    ``time``, ``reason`` says why) or could not start (``trajectory`` is None)."""

    trajectory: Optional["Trajectory"] = None
    time: Optional[float] = None
    reason: str = ""
