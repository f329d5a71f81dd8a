"""The finite motion's samples: one NumPy array per column of the CLI's trajectory.csv."""

from __future__ import annotations

from typing import Any, Dict, Iterator, List, Tuple

import numpy as np

from ._flexarm import COLUMNS as _NATIVE_COLUMNS

#: The columns of ``trajectory.csv``, in its order (SI units: see :class:`Trajectory`):
#: the library's ``Sample::COLUMNS``, from the extension.
COLUMNS: Tuple[str, ...] = tuple(_NATIVE_COLUMNS)


def _array(payload: Any, dtype: str) -> np.ndarray:
    """A column from the extension: bytes viewed as an array, or a list of objects."""
    if dtype == "O":
        out = np.empty(len(payload), dtype=object)
        out[:] = payload
        return out
    return np.frombuffer(payload, dtype=np.dtype(dtype))


class Trajectory:
    """The finite motion after the event, sampled at ``simulation.sample_rate``.

    One NumPy array per column of ``flexarm simulate``'s ``trajectory.csv``, the same
    doubles bit for bit: ``t`` s, ``joint_angle`` rad, ``joint_rate`` rad/s,
    ``tip_deflection`` m, ``tip_rate`` m/s, ``kinetic_energy`` J, ``strain_energy`` J,
    ``angular_momentum`` kg m²/s, ``friction_torque`` N m, ``stuck`` (bool),
    ``motor_torque`` N m, ``root_moment`` N m, ``tip_shear`` N, ``object_x``,
    ``object_y`` m, ``energy_balance`` J, ``momentum_balance`` kg m²/s, ``impacts``
    (impacts on the joint stops and the wall so far), ``stop_torque`` N m (a joint stop's
    reaction while it holds the joint, plus the wall's moment about the joint while it
    holds the tip). ``summary`` is the dict of ``summary.json``.
    """

    t: np.ndarray
    joint_angle: np.ndarray
    joint_rate: np.ndarray
    tip_deflection: np.ndarray
    tip_rate: np.ndarray
    kinetic_energy: np.ndarray
    strain_energy: np.ndarray
    angular_momentum: np.ndarray
    friction_torque: np.ndarray
    stuck: np.ndarray
    motor_torque: np.ndarray
    root_moment: np.ndarray
    tip_shear: np.ndarray
    object_x: np.ndarray
    object_y: np.ndarray
    energy_balance: np.ndarray
    momentum_balance: np.ndarray
    impacts: np.ndarray
    stop_torque: np.ndarray
    summary: Dict[str, Any]

    def __init__(self, columns: Tuple[List[str], bytearray, bytearray], summary: Dict[str, Any]) -> None:
        # From the extension: the numeric columns' names, their values one column after
        # the other in one buffer (each array is a view of its row), `stuck` as bytes.
        names, block, stuck = columns
        self.stuck = np.frombuffer(stuck, dtype=np.bool_)
        values = np.frombuffer(block, dtype=np.float64).reshape(len(names), len(self.stuck))
        for name, row in zip(names, values):
            setattr(self, name, row)
        self._names = COLUMNS
        self.summary = summary

    @property
    def columns(self) -> Tuple[str, ...]:
        """The column names, in the order of ``trajectory.csv``."""
        return self._names

    def __getitem__(self, name: str) -> np.ndarray:
        if name not in self._names:
            raise KeyError(name)
        return getattr(self, name)

    def __iter__(self) -> Iterator[str]:
        return iter(self._names)

    def __len__(self) -> int:
        return len(self.t)

    def __repr__(self) -> str:
        end = float(self.t[-1]) if len(self.t) else 0.0
        failure = self.summary.get("failure")
        note = f", stopped: {failure['reason']!r}" if failure else ""
        return (
            f"Trajectory({len(self)} samples, t = 0 to {end:g} s, "
            f"integrator {self.summary.get('integrator')!r}{note})"
        )

    def to_dict(self) -> Dict[str, np.ndarray]:
        """The columns as a dict of arrays (the arrays themselves, not copies)."""
        return {name: getattr(self, name) for name in self._names}

    def to_pandas(self) -> Any:
        """The columns as a ``pandas.DataFrame`` (pandas is optional: ImportError without it)."""
        try:
            import pandas as pd
        except ImportError as e:  # pragma: no cover - depends on the environment
            raise ImportError(
                "Trajectory.to_pandas needs pandas: pip install pandas"
            ) from e
        return pd.DataFrame(self.to_dict(), columns=list(self._names))
