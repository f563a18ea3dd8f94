"""Hand commands as named arrays (what a ``sensor_msgs/JointState`` carries) -> the six
actuator values the driver takes, in ``HAND_ACTUATORS`` order."""
from __future__ import annotations

from dataclasses import dataclass
from typing import Sequence

from mka_msgs_py.contract import HAND_ACTUATORS

from .protocol import check_actuator_values
from .registers import ACTUATOR_COUNT, VALUE_HOLD


@dataclass(frozen=True)
class HandCommand:
    """Six ANGLE_SET values and optional SPEED_SET / FORCE_SET (``None`` = leave as is)."""

    angles: tuple[int, ...]
    speeds: tuple[int, ...] | None = None
    forces: tuple[int, ...] | None = None


def command_from_arrays(names: Sequence[str], positions: Sequence[float],
                        velocities: Sequence[float] = (), efforts: Sequence[float] = ()) -> HandCommand:
    """Map a JointState-like command to a :class:`HandCommand`.

    ``names`` selects actuators by name (missing ones hold = -1); with no names the six
    positions are taken in ``HAND_ACTUATORS`` order. ``velocities`` (when given) become
    SPEED_SET and ``efforts`` FORCE_SET for the same actuators. Values are rounded to
    integers and must be 0..1000 or -1. Raises ``ValueError`` naming the problem.
    """
    names = list(names) or list(HAND_ACTUATORS[:len(positions)])
    if len(positions) != len(names):
        raise ValueError(f"command has {len(names)} names but {len(positions)} positions")
    unknown = [n for n in names if n not in HAND_ACTUATORS]
    if unknown:
        raise ValueError(f"unknown hand actuators {unknown}; expected names from {HAND_ACTUATORS}")
    if len(set(names)) != len(names):
        raise ValueError(f"duplicate actuator names in command: {names}")
    return HandCommand(_arrange(names, positions, "position"),
                       _arrange(names, velocities, "velocity") if len(velocities) else None,
                       _arrange(names, efforts, "effort") if len(efforts) else None)


def _arrange(names: Sequence[str], values: Sequence[float], what: str) -> tuple[int, ...]:
    if len(values) != len(names):
        raise ValueError(f"command has {len(names)} names but {len(values)} {what} values")
    ordered = [VALUE_HOLD] * ACTUATOR_COUNT
    for name, value in zip(names, values):
        value = float(value)
        if value != value:
            raise ValueError(f"{what} of {name} is NaN")
        ordered[HAND_ACTUATORS.index(name)] = round(value)
    return check_actuator_values(ordered, what)
