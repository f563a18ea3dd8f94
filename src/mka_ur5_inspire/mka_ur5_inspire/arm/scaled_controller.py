"""The UR driver's scaled_joint_trajectory_controller over a joint plant (pure core).

What it reproduces, per control cycle (:meth:`ScaledController.step`):

- **Speed scaling**: trajectory time advances by ``scaling * dt``
  (:class:`~mka_ur5_inspire.arm.scaled_time.ScaledTime`), so a leg at 30 % takes 1/0.3 as long.
- **Acceptance** (:meth:`ScaledController.validate`): the controller's rules of
  :func:`~mka_ur5_inspire.arm.trajectory_checks.check_controller_rules`, including a first
  point within ``start_tolerance`` of the measured joints.
- **Path tolerance**: |measured - desired| above the goal's path tolerance on any joint
  aborts with PATH_TOLERANCE_VIOLATED and holds.
- **Goal tolerance**: after the last point the joints must be within the goal tolerance by
  ``goal_time_tolerance`` (0 = wait without limit, as the joint_trajectory_controller
  does), else GOAL_TOLERANCE_VIOLATED.
- **Cancel / abort**: hold where the arm is (CANCELED / ABORTED).

What the arm is, is the plant's business (:class:`JointPlant`): each cycle the controller
commands the desired joints to it and checks the tolerances against what it measures.
:class:`KinematicPlant` tracks the command perfectly, plus a ``disturbance`` (rad per
joint) added to the measured joints to model an arm pushed off its path (fake_arm_node;
tests use it to trip the tolerances); the MuJoCo cell's plant is its joint servos
(``mka_sim``). Tolerance values follow ``control_msgs/JointTolerance``: 0 = the
controller's default, negative = not checked.
"""
from __future__ import annotations

from dataclasses import dataclass
from typing import Mapping, Protocol, Sequence

import numpy as np

from .motion_result import MotionOutcome, MotionResult
from .scaled_time import ScaledTime
from .trajectory import SampledTrajectory
from .trajectory_checks import ControllerTolerances, check_controller_rules


class JointPlant(Protocol):
    """The arm behind the controller, in the controller's joint order."""

    def command(self, positions: np.ndarray, velocities: np.ndarray) -> None:
        """Servo set-point for this cycle: positions (rad) and velocities (rad/s)."""

    def measured(self) -> tuple[np.ndarray, np.ndarray]:
        """Joint positions (rad) and velocities (rad/s) as the encoders report them now."""


class KinematicPlant:
    """A plant that is exactly where it was commanded, plus ``disturbance`` (rad per joint)."""

    def __init__(self, initial_positions: Sequence[float]) -> None:
        self._positions = np.asarray(initial_positions, dtype=float).copy()
        self._velocities = np.zeros_like(self._positions)
        self.disturbance = np.zeros_like(self._positions)

    def command(self, positions: np.ndarray, velocities: np.ndarray) -> None:
        self._positions = np.asarray(positions, dtype=float).copy()
        self._velocities = np.asarray(velocities, dtype=float).copy()

    def measured(self) -> tuple[np.ndarray, np.ndarray]:
        return self._positions + self.disturbance, self._velocities.copy()


@dataclass(frozen=True)
class ControllerDefaults:
    """``start_tolerance``: max |first point - measured| accepted, rad. ``path_tolerance`` /
    ``goal_tolerance``: rad per joint where a goal gives 0. ``goal_time_tolerance_s``: s
    where a goal gives 0 (0 = no limit)."""

    start_tolerance: float = 0.05
    path_tolerance: float = 0.2
    goal_tolerance: float = 0.1
    goal_time_tolerance_s: float = 0.0


@dataclass(frozen=True)
class GoalTolerances:
    """Per-joint position tolerances (rad, ``inf`` = unchecked) and the goal time (s, 0 = none)."""

    path: np.ndarray
    goal: np.ndarray
    goal_time_s: float


def resolve_tolerances(joint_names: Sequence[str], requested: Mapping[str, float],
                       default: float) -> np.ndarray:
    """Per-joint tolerance: the requested value, ``default`` for 0 or a joint not named,
    unchecked (``inf``) for a negative value. Unknown joint names raise ValueError."""
    unknown = sorted(set(requested) - set(joint_names))
    if unknown:
        raise ValueError(f"tolerances name unknown joints {unknown}")
    values = []
    for name in joint_names:
        value = float(requested.get(name, 0.0))
        if not np.isfinite(value):
            raise ValueError(f"tolerance of {name} is not finite")
        values.append(np.inf if value < 0.0 else default if value == 0.0 else value)
    return np.array(values)


@dataclass(frozen=True)
class ControllerStep:
    """One cycle: measured ``positions``/``velocities`` (rad, rad/s), ``desired`` positions,
    ``time_from_start_s`` of the running goal (None when holding) and ``result`` when the
    running goal ended in this cycle."""

    positions: np.ndarray
    velocities: np.ndarray
    desired: np.ndarray
    time_from_start_s: float | None
    result: MotionResult | None = None


class ScaledController:
    """One goal at a time over ``plant``; all times are wall-clock seconds passed in by the
    caller. ``initial_positions`` (rad) is where the controller holds before the first goal."""

    def __init__(self, joint_names: Sequence[str], initial_positions: Sequence[float],
                 defaults: ControllerDefaults = ControllerDefaults(),
                 plant: JointPlant | None = None):
        self.joint_names = tuple(joint_names)
        self.defaults = defaults
        self._hold = np.asarray(initial_positions, dtype=float)
        if self._hold.shape != (len(self.joint_names),):
            raise ValueError(f"initial_positions needs {len(self.joint_names)} values")
        self.plant: JointPlant = plant if plant is not None else KinematicPlant(self._hold)
        self._trajectory: SampledTrajectory | None = None
        self._tolerances: GoalTolerances | None = None
        self._time = ScaledTime()
        self._reached_end_at: float | None = None

    @property
    def active(self) -> bool:
        return self._trajectory is not None

    def measured(self) -> np.ndarray:
        """Joints now (rad), as the plant's encoders report them."""
        return self.plant.measured()[0]

    def _desired_now(self) -> np.ndarray:
        if self._trajectory is None:
            return self._hold.copy()
        return self._trajectory.sample(self._time.elapsed)[0]

    def reset(self, positions: Sequence[float]) -> MotionResult | None:
        """Hold at ``positions`` (rad) from now, as after a robot that was moved by hand
        (the MuJoCo world reset); a running goal ends ABORTED and is returned."""
        result = self.abort("the arm was reset") if self._trajectory is not None else None
        self._hold = np.asarray(positions, dtype=float).copy()
        return result

    def validate(self, trajectory: SampledTrajectory) -> SampledTrajectory:
        """The trajectory reordered to the controller's joints; raises TrajectoryRejected."""
        return check_controller_rules(
            trajectory, self.joint_names, self.measured(),
            ControllerTolerances(start_tolerance=self.defaults.start_tolerance))

    def tolerances(self, path: Mapping[str, float], goal: Mapping[str, float],
                   goal_time_s: float) -> GoalTolerances:
        """A goal's tolerances with the defaults filled in (see :func:`resolve_tolerances`)."""
        if not np.isfinite(goal_time_s) or goal_time_s < 0.0:
            raise ValueError(f"goal_time_tolerance must be >= 0 s, got {goal_time_s}")
        return GoalTolerances(
            resolve_tolerances(self.joint_names, path, self.defaults.path_tolerance),
            resolve_tolerances(self.joint_names, goal, self.defaults.goal_tolerance),
            goal_time_s or self.defaults.goal_time_tolerance_s)

    def start(self, trajectory: SampledTrajectory, tolerances: GoalTolerances,
              now: float) -> None:
        """Follow a validated trajectory from ``now`` (replaces a running one)."""
        self._hold = self._desired_now()
        self._trajectory, self._tolerances = trajectory, tolerances
        self._time.start(now)
        self._reached_end_at = None

    def _finish(self, outcome: MotionOutcome, message: str) -> MotionResult:
        self._hold = self._desired_now()
        self._trajectory = self._tolerances = None
        return MotionResult(outcome, message)

    def cancel(self) -> MotionResult:
        """Hold where the arm is; the running goal ends CANCELED."""
        return self._finish(MotionOutcome.CANCELED, "canceled, holding position")

    def abort(self, message: str) -> MotionResult:
        """Hold where the arm is; the running goal ends ABORTED with ``message``."""
        return self._finish(MotionOutcome.ABORTED, message)

    def step(self, now: float, scaling: float) -> ControllerStep:
        """Advance to wall time ``now`` at speed ``scaling`` (0..1), command the plant and
        check the tolerances against what it measures."""
        if self._trajectory is None:
            desired = self._hold.copy()
            self.plant.command(desired, np.zeros_like(desired))
            positions, velocities = self.plant.measured()
            return ControllerStep(positions, velocities, desired, None)
        trajectory, tolerances = self._trajectory, self._tolerances
        elapsed = self._time.advance(now, scaling)
        desired, velocity = trajectory.sample(elapsed)
        self.plant.command(desired, velocity * scaling)
        measured, measured_velocity = self.plant.measured()
        result = None
        error = np.abs(measured - desired)
        if elapsed < trajectory.duration:
            if np.any(error > tolerances.path):
                result = self._finish(MotionOutcome.PATH_TOLERANCE_VIOLATED,
                                      self._violation(error, tolerances.path, "path"))
        else:
            if self._reached_end_at is None:
                self._reached_end_at = now
            final_error = np.abs(measured - trajectory.final_positions)
            if np.all(final_error <= tolerances.goal):
                result = self._finish(MotionOutcome.SUCCEEDED, "")
            elif tolerances.goal_time_s > 0.0 and \
                    now - self._reached_end_at > tolerances.goal_time_s:
                result = self._finish(MotionOutcome.GOAL_TOLERANCE_VIOLATED,
                                      self._violation(final_error, tolerances.goal, "goal"))
        return ControllerStep(measured, measured_velocity, desired, elapsed, result)

    def _violation(self, error: np.ndarray, bound: np.ndarray, what: str) -> str:
        joint = int(np.argmax(error - bound))
        return (f"{self.joint_names[joint]} is {error[joint]:.4f} rad off, {what} tolerance "
                f"{bound[joint]:.4f} rad")
