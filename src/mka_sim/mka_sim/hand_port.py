"""The simulated hand behind the grasp sequence's hand port (``open`` / ``close_to``).

:class:`~mka_ur5_inspire.arm.grasp_sequence.GraspSequence` drives a hand through
``open()`` and ``close_to(target, force_limit, timeout_s)`` and reads the ``outcome`` of
the result, as it does with :class:`~mka_ur5_inspire.hand.driver.InspireHand`. Here the
hand is the MuJoCo hand of a caller-driven :class:`~.backend.MujocoBackend`: a command
steps physics until every finger has stopped or pushes at its force limit. A finger that
settles away from its target was stopped by contact (``force_limited``); the servo force is the scene's
``HandGeometry.force_limit``, so ``force_limit`` of the call is not used.
"""
from __future__ import annotations

from dataclasses import dataclass
from typing import Sequence

import numpy as np
from mka_msgs_py.contract import HAND_ACTUATORS, HAND_OPEN

from .backend import MujocoBackend
from .hand import units_to_angles
from .physics import CellPhysics


@dataclass(frozen=True)
class HandPortConfig:
    """check_period_s: simulated time between settle checks (s); settle_velocity: an
    actuated joint slower than this has settled (rad/s); force_reached_fraction /
    creep_velocity: a joint whose servo pushes with at least this share of its force limit
    while slower than ``creep_velocity`` (rad/s) has settled too, like the Inspire's
    "force reached" status (a finger pressing on a part that slides on the table creeps
    on without ever stopping); reached_tolerance: |angle - target| below this is
    ``reached`` (rad)."""

    check_period_s: float = 0.02
    settle_velocity: float = 0.05
    force_reached_fraction: float = 0.95
    creep_velocity: float = 0.2
    reached_tolerance: float = 0.05


@dataclass(frozen=True)
class SimHandResult:
    """``outcome``: ``reached``, ``force_limited`` or ``timeout``; ``angles``: final joint
    angles (rad); ``elapsed_s``: simulated seconds the motion took."""

    outcome: str
    angles: tuple[float, ...]
    elapsed_s: float


def fingers_settled(physics: CellPhysics, config: HandPortConfig) -> bool:
    """Every actuated hand joint is slower than ``settle_velocity``, or pushes with at least
    ``force_reached_fraction`` of the servo force limit while slower than ``creep_velocity``
    (blocked by a part that gives way slowly, not accelerating through free space)."""
    speed = np.abs(physics.hand_velocities())
    pressing = physics.hand_torque_fractions() >= config.force_reached_fraction
    return bool(np.all((speed < config.settle_velocity)
                       | (pressing & (speed < config.creep_velocity))))


class MujocoHandPort:
    """The hand port of the grasp sequence over the MuJoCo cell's hand."""

    def __init__(self, backend: MujocoBackend, config: HandPortConfig = HandPortConfig()) -> None:
        self.backend = backend
        self.config = config

    def open(self) -> SimHandResult:
        return self.close_to([HAND_OPEN] * len(HAND_ACTUATORS), HAND_OPEN, 3.0)

    def close_to(self, target: Sequence[int], force_limit: int, timeout_s: float) -> SimHandResult:
        """Command ``target`` (Inspire units) and step physics until the fingers settle."""
        physics = self.backend.physics
        goal = units_to_angles(target, physics.scene.config.hand)
        self.backend.command_hand(target)
        start = physics.time
        while physics.time - start < timeout_s:
            self.backend.advance(self.config.check_period_s)
            if fingers_settled(physics, self.config):
                break
        else:
            return SimHandResult("timeout", tuple(physics.hand_angles()), physics.time - start)
        error = np.abs(physics.hand_angles() - goal)
        outcome = "reached" if error.max() < self.config.reached_tolerance else "force_limited"
        return SimHandResult(outcome, tuple(physics.hand_angles()), physics.time - start)
