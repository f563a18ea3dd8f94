"""The one implementation of trajectory validation, used by the planner and the fake arm.

- :func:`check_controller_rules`: what the UR driver's joint_trajectory_controller
  rejects (joint names, increasing times, first point at t > 0, start near the measured
  state, zero final velocity, finite values).
- :func:`check_joint_limits`: position / velocity / acceleration / jerk at every sample.
- :func:`check_workspace`: tool0 and the keypoints of every calibrated hand triangle
  inside the Cartesian box at every sample.
Each raises :class:`TrajectoryRejected` naming the first violation. The last two take one
trajectory or a :class:`~.trajectory.LegStack` of several legs and check every sample of
every leg in one vectorised pass (the planner validates a whole grasp plan that way).
"""
from __future__ import annotations

from dataclasses import dataclass
from typing import Sequence

import numpy as np

from .limits import ArmLimits, WorkspaceBox
from .robot_model import Ur5Model
from .trajectory import LegStack, SampledTrajectory

class TrajectoryRejected(ValueError):
    """A trajectory breaks a controller rule, a joint limit or the workspace box.

    ``rule`` names the check (e.g. ``start_state``, ``velocity``, ``workspace``).
    """

    def __init__(self, rule: str, message: str):
        super().__init__(f"{rule}: {message}")
        self.rule = rule


@dataclass(frozen=True)
class ControllerTolerances:
    """``start_tolerance``: max |first point - measured joints| per joint (rad);
    ``final_velocity_tolerance``: largest accepted |velocity| of the last point (rad/s)."""

    start_tolerance: float = 0.05
    final_velocity_tolerance: float = 1e-6


def reorder_joints(trajectory: SampledTrajectory, expected: Sequence[str]) -> SampledTrajectory:
    """The same trajectory with columns in ``expected`` order; names must be a permutation."""
    names = tuple(trajectory.joint_names)
    if len(set(names)) != len(names) or sorted(names) != sorted(expected):
        raise TrajectoryRejected("joint_names", f"got {list(names)}, expected {list(expected)}")
    order = [names.index(name) for name in expected]
    return SampledTrajectory(
        joint_names=tuple(expected),
        start_positions=trajectory.start_positions[order],
        times=trajectory.times,
        positions=trajectory.positions[:, order],
        velocities=trajectory.velocities[:, order],
        accelerations=trajectory.accelerations[:, order],
    )


def check_controller_rules(trajectory: SampledTrajectory, expected: Sequence[str],
                           measured: np.ndarray,
                           tolerances: ControllerTolerances = ControllerTolerances()
                           ) -> SampledTrajectory:
    """Apply the joint_trajectory_controller's acceptance rules; returns the trajectory
    reordered to ``expected``. ``measured``: current joints (rad, ``expected`` order)."""
    trajectory = reorder_joints(trajectory, expected)
    times, positions = trajectory.times, trajectory.positions
    if len(times) == 0:
        raise TrajectoryRejected("empty", "trajectory has no points")
    if positions.shape != (len(times), len(expected)) or \
            trajectory.velocities.shape != positions.shape:
        raise TrajectoryRejected("shape", f"{len(times)} points need positions and velocities of "
                                          f"{len(expected)} joints")
    for name in ("times", "positions", "velocities", "accelerations"):
        if not np.all(np.isfinite(getattr(trajectory, name))):
            raise TrajectoryRejected("finite", f"{name} hold NaN or infinity")
    if times[0] <= 0.0:
        raise TrajectoryRejected("first_point_time", f"first point at t = {times[0]:.6f} s, "
                                                     "must be > 0")
    if np.any(np.diff(times) <= 0.0):
        index = int(np.argmax(np.diff(times) <= 0.0)) + 1
        raise TrajectoryRejected("increasing_times", f"point {index} at {times[index]:.6f} s is "
                                                     "not after the previous point")
    offset = np.abs(np.asarray(measured, dtype=float) - positions[0])
    if offset.max() > tolerances.start_tolerance:
        joint = expected[int(np.argmax(offset))]
        raise TrajectoryRejected("start_state", f"first point of {joint} is {offset.max():.4f} "
                                                f"rad from the measured state (tolerance "
                                                f"{tolerances.start_tolerance} rad)")
    final_speed = float(np.abs(trajectory.velocities[-1]).max())
    if final_speed > tolerances.final_velocity_tolerance:
        raise TrajectoryRejected("final_velocity", f"last point moves at {final_speed:.6f} rad/s")
    return trajectory


def _as_stack(trajectory: SampledTrajectory | LegStack) -> LegStack:
    return trajectory if isinstance(trajectory, LegStack) else LegStack.of([trajectory])


def _where(stack: LegStack, sample: int | None, leg: int = 0) -> str:
    """``t = ... s`` (and the leg, for several legs) of a sample; ``None``: a leg's start."""
    when = 0.0 if sample is None else float(stack.times[sample])
    leg = leg if sample is None else int(stack.leg[sample])
    return f"t = {when:.3f} s" + (f" of leg {leg}" if stack.leg_count > 1 else "")


def _first_row_major(bad: np.ndarray) -> tuple[int, int]:
    """``(sample, joint)`` of the first True of a joint-major ``(dof, n)`` mask, in sample
    order (then joint order), as a row-major ``(n, dof)`` scan finds it."""
    sample, joint = divmod(int(np.argmax(np.ascontiguousarray(bad.T))), bad.shape[0])
    return sample, joint


def check_joint_limits(trajectory: SampledTrajectory | LegStack, limits: ArmLimits,
                       relative_tolerance: float = 1e-6) -> None:
    """Every sample (and every leg's start) inside the position limits and within the
    *scaled* velocity, acceleration and jerk limits. Jerk is the finite difference of the
    accelerations, each leg starting from rest (zero acceleration at its t = 0).

    The checks run on joint-major ``(dof, n)`` views (the planner's samples are stored that
    way), each over all samples at once; a violation is reported at its first sample."""
    stack = _as_stack(trajectory)
    names, times = stack.joint_names, stack.times
    lower, upper = (limits.lower - 1e-9)[:, None], (limits.upper + 1e-9)[:, None]
    for positions, samples in ((stack.start_positions.T, False), (stack.positions.T, True)):
        outside = (positions < lower) | (positions > upper)
        if np.any(outside):
            row, joint = _first_row_major(outside)
            where = _where(stack, row) if samples else _where(stack, None, row)
            raise TrajectoryRejected("position", f"{names[joint]} = {positions[joint, row]:.4f} "
                                                 f"rad outside [{limits.lower[joint]:.4f}, "
                                                 f"{limits.upper[joint]:.4f}] at {where}")
    # |velocity|, |acceleration| and |jerk| in one buffer, compared with their bounds in one
    # pass; jerk is the finite difference of the accelerations
    velocities, accelerations = stack.velocities.T, stack.accelerations.T
    first = stack.first_samples()
    jerk = np.empty(accelerations.shape)
    np.subtract(accelerations[:, 1:], accelerations[:, :-1], out=jerk[:, 1:])
    jerk[:, first] = accelerations[:, first]                 # each leg starts from rest
    intervals = np.empty_like(times)
    np.subtract(times[1:], times[:-1], out=intervals[1:])
    intervals[first] = times[first]
    jerk /= intervals
    magnitudes = np.empty((3,) + jerk.shape)
    for row, values in enumerate((velocities, accelerations, jerk)):
        np.abs(values, out=magnitudes[row])
    bounds = np.stack((limits.scaled_velocity(), limits.scaled_acceleration(),
                       limits.scaled_jerk()))
    within = magnitudes <= (bounds * (1.0 + relative_tolerance) + 1e-9)[:, :, None]
    if within.all():
        return
    rule = int(np.argmax(~within.reshape(3, -1).all(axis=1)))
    sample, joint = _first_row_major(~within[rule])
    values = (velocities, accelerations, jerk)[rule]
    raise TrajectoryRejected(("velocity", "acceleration", "jerk")[rule],
                             f"{names[joint]} reaches {values[joint, sample]:.4f} at "
                             f"{_where(stack, sample)} (limit {bounds[rule, joint]:.4f})")


def check_workspace(trajectory: SampledTrajectory | LegStack, model: Ur5Model,
                    box: WorkspaceBox) -> None:
    """tool0 and the keypoints of every calibrated hand triangle inside ``box`` at every
    leg's start and every sample (forward kinematics batched over all of them)."""
    stack = _as_stack(trajectory)
    starts = stack.leg_count
    # joint rows in a joint-major buffer (the planner's samples are stored that way, and the
    # forward kinematics reads one row per joint): no transposing copy
    joints = np.hstack((stack.start_positions.T, stack.positions.T)).T
    columns = model.check_point_columns(joints)
    count = len(columns) // 3
    coordinates = columns.reshape(count, 3, -1)                        # (point, xyz, sample)
    low = np.asarray(box.min_xyz, dtype=float)[:, None]
    high = np.asarray(box.max_xyz, dtype=float)[:, None]
    if not np.any((coordinates < low) | (coordinates > high)):
        return
    points = columns.T.reshape(-1, count, 3)
    outside = box.outside(points)
    row, point = divmod(int(np.argmax(outside)), outside.shape[1])
    where = _where(stack, None, row) if row < starts else _where(stack, row - starts)
    names = ("tool0", *model.workspace_point_names)
    raise TrajectoryRejected("workspace", f"{names[point]} at "
                                          f"{np.round(points[row, point], 4).tolist()} m "
                                          f"leaves the box {box.min_xyz}..{box.max_xyz} at "
                                          f"{where}")
