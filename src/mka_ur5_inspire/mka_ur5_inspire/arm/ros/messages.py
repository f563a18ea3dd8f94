"""Conversions between the arm core types and trajectory_msgs / sensor_msgs messages."""
from __future__ import annotations

from typing import Mapping, Sequence

import numpy as np
from builtin_interfaces.msg import Duration
from sensor_msgs.msg import JointState
from trajectory_msgs.msg import JointTrajectory, JointTrajectoryPoint

from ..trajectory import SampledTrajectory


def seconds_to_duration(seconds: float) -> Duration:
    nanoseconds = int(round(seconds * 1e9))
    return Duration(sec=nanoseconds // 1_000_000_000, nanosec=nanoseconds % 1_000_000_000)


def duration_to_seconds(duration: Duration) -> float:
    return duration.sec + duration.nanosec * 1e-9


def trajectory_to_msg(trajectory: SampledTrajectory, frame_id: str = "") -> JointTrajectory:
    """A ``JointTrajectory`` with zero header stamp (= start on receipt)."""
    msg = JointTrajectory()
    msg.header.frame_id = frame_id
    msg.joint_names = list(trajectory.joint_names)
    for t, q, v, a in zip(trajectory.times, trajectory.positions, trajectory.velocities,
                          trajectory.accelerations):
        msg.points.append(JointTrajectoryPoint(positions=q.tolist(), velocities=v.tolist(),
                                               accelerations=a.tolist(),
                                               time_from_start=seconds_to_duration(float(t))))
    return msg


def msg_to_trajectory(msg: JointTrajectory, start: Mapping[str, float]) -> SampledTrajectory:
    """Core trajectory from a message, starting from the joint values in ``start`` (by
    name; names it lacks start at 0 and are rejected by the joint-name check later).
    Missing velocities / accelerations are zeros; ragged points raise ValueError."""
    count, dof = len(msg.points), len(msg.joint_names)

    def column(name: str, required: bool) -> np.ndarray:
        rows = []
        for index, point in enumerate(msg.points):
            values = list(getattr(point, name))
            if not values and not required:
                values = [0.0] * dof
            if len(values) != dof:
                raise ValueError(f"point {index} has {len(values)} {name} for {dof} joints")
            rows.append(values)
        return np.asarray(rows, dtype=float).reshape(count, dof)

    return SampledTrajectory(
        joint_names=tuple(msg.joint_names),
        start_positions=np.array([start.get(name, 0.0) for name in msg.joint_names], dtype=float),
        times=np.array([duration_to_seconds(p.time_from_start) for p in msg.points]),
        positions=column("positions", True),
        velocities=column("velocities", False),
        accelerations=column("accelerations", False),
    )


def joint_state_arrays(msg: JointState, names: Sequence[str]) -> tuple[np.ndarray, np.ndarray]:
    """Positions and velocities of ``names`` (in that order) from a ``JointState``.

    Raises ValueError when a joint is missing or values are not finite; absent velocities
    are zeros.
    """
    index = {name: i for i, name in enumerate(msg.name)}
    missing = [name for name in names if name not in index]
    if missing or len(msg.position) != len(msg.name):
        raise ValueError(f"joint state lacks positions for {missing or 'some joints'}")
    positions = np.array([msg.position[index[name]] for name in names], dtype=float)
    velocities = (np.array([msg.velocity[index[name]] for name in names], dtype=float)
                  if len(msg.velocity) == len(msg.name) else np.zeros(len(names)))
    if not (np.all(np.isfinite(positions)) and np.all(np.isfinite(velocities))):
        raise ValueError("joint state holds NaN or infinite values")
    return positions, velocities


def make_joint_state(names: Sequence[str], positions: np.ndarray, velocities: np.ndarray,
                     stamp) -> JointState:
    msg = JointState(name=list(names), position=[float(x) for x in positions],
                     velocity=[float(x) for x in velocities])
    msg.header.stamp = stamp
    return msg
