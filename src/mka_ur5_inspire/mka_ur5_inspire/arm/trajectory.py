"""A sampled joint trajectory, the form the controllers and every backend consume."""
from __future__ import annotations

from dataclasses import dataclass
from typing import Sequence

import numpy as np


@dataclass(frozen=True)
class SampledTrajectory:
    """Joint trajectory ready for ``trajectory_msgs/JointTrajectory``.

    ``times``: ``(n,)`` seconds from the start of execution, strictly increasing, first > 0.
    ``positions`` / ``velocities`` / ``accelerations``: ``(n, dof)`` in rad, rad/s, rad/s^2,
    columns in ``joint_names`` order. The implicit point at t = 0 is the start state
    ``start_positions`` (the measured joints the plan started from).
    """

    joint_names: tuple[str, ...]
    start_positions: np.ndarray
    times: np.ndarray
    positions: np.ndarray
    velocities: np.ndarray
    accelerations: np.ndarray

    @property
    def duration(self) -> float:
        """Seconds until the last point."""
        return float(self.times[-1]) if len(self.times) else 0.0

    @property
    def final_positions(self) -> np.ndarray:
        return self.positions[-1] if len(self.times) else self.start_positions

    def sample(self, t: float) -> tuple[np.ndarray, np.ndarray]:
        """Positions and velocities at ``t`` seconds (linear between points, held after the end)."""
        times = np.concatenate(([0.0], self.times))
        positions = np.vstack((self.start_positions, self.positions))
        velocities = np.vstack((np.zeros_like(self.start_positions), self.velocities))
        if t >= times[-1]:
            return positions[-1].copy(), np.zeros_like(positions[-1])
        if t <= 0.0:
            return positions[0].copy(), np.zeros_like(positions[0])
        index = int(np.searchsorted(times, t, side="right")) - 1
        weight = (t - times[index]) / (times[index + 1] - times[index])
        position = positions[index] + weight * (positions[index + 1] - positions[index])
        velocity = velocities[index] + weight * (velocities[index + 1] - velocities[index])
        return position, velocity


def concatenate(segments: Sequence[SampledTrajectory]) -> SampledTrajectory:
    """Chain segments in time (each must start where the previous one ended)."""
    if not segments:
        raise ValueError("nothing to concatenate")
    offset, times = 0.0, []
    for segment in segments:
        times.append(segment.times + offset)
        offset += segment.duration
    first = segments[0]
    return SampledTrajectory(
        joint_names=first.joint_names,
        start_positions=first.start_positions,
        times=np.concatenate(times),
        positions=np.vstack([s.positions for s in segments]),
        velocities=np.vstack([s.velocities for s in segments]),
        accelerations=np.vstack([s.accelerations for s in segments]),
    )
