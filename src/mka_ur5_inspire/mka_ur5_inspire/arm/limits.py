"""Joint limits and the Cartesian workspace box the planner and the fake arm enforce."""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

TWO_PI = 2.0 * math.pi


class LimitsConfigError(ValueError):
    """A limits configuration is inconsistent (wrong length, non-positive, lower >= upper)."""


@dataclass(frozen=True)
class ArmLimits:
    """Per-joint limits in :data:`mka_msgs_py.contract.UR_JOINTS` order.

    ``position_lower`` / ``position_upper``: rad (UR5: +-2 pi, elbow +-pi).
    ``max_velocity``: rad/s, ``max_acceleration``: rad/s^2, ``max_jerk``: rad/s^3.
    ``speed_scale``: in (0, 1]; planning uses velocity x s, acceleration x s^2 and jerk x s^3,
    i.e. the same path slowed down in time by 1/s.
    """

    position_lower: tuple[float, ...] = (-TWO_PI, -TWO_PI, -math.pi, -TWO_PI, -TWO_PI, -TWO_PI)
    position_upper: tuple[float, ...] = (TWO_PI, TWO_PI, math.pi, TWO_PI, TWO_PI, TWO_PI)
    max_velocity: tuple[float, ...] = (math.pi,) * 6
    max_acceleration: tuple[float, ...] = (2.0,) * 6
    max_jerk: tuple[float, ...] = (10.0,) * 6
    speed_scale: float = 0.5

    def __post_init__(self) -> None:
        arrays = {name: np.asarray(getattr(self, name), dtype=float)
                  for name in ("position_lower", "position_upper", "max_velocity",
                               "max_acceleration", "max_jerk")}
        for name, value in arrays.items():
            if value.shape != (6,) or not np.all(np.isfinite(value)):
                raise LimitsConfigError(f"{name} needs 6 finite values, got {getattr(self, name)}")
        for name in ("max_velocity", "max_acceleration", "max_jerk"):
            if np.any(arrays[name] <= 0.0):
                raise LimitsConfigError(f"{name} must be > 0, got {getattr(self, name)}")
        if np.any(arrays["position_lower"] >= arrays["position_upper"]):
            raise LimitsConfigError("position_lower must be below position_upper for every joint")
        if not 0.0 < self.speed_scale <= 1.0:
            raise LimitsConfigError(f"speed_scale must be in (0, 1], got {self.speed_scale}")

    @property
    def lower(self) -> np.ndarray:
        return np.asarray(self.position_lower, dtype=float)

    @property
    def upper(self) -> np.ndarray:
        return np.asarray(self.position_upper, dtype=float)

    def scaled_velocity(self) -> np.ndarray:
        """Planning velocity limit, rad/s."""
        return np.asarray(self.max_velocity, dtype=float) * self.speed_scale

    def scaled_acceleration(self) -> np.ndarray:
        """Planning acceleration limit, rad/s^2."""
        return np.asarray(self.max_acceleration, dtype=float) * self.speed_scale ** 2

    def scaled_jerk(self) -> np.ndarray:
        """Planning jerk limit, rad/s^3."""
        return np.asarray(self.max_jerk, dtype=float) * self.speed_scale ** 3


@dataclass(frozen=True)
class WorkspaceBox:
    """Axis-aligned box in ``base_link`` (metres) that tool0 and every hand keypoint must stay in."""

    min_xyz: tuple[float, float, float] = (-0.95, -0.95, 0.0)
    max_xyz: tuple[float, float, float] = (0.95, 0.95, 1.1)

    def __post_init__(self) -> None:
        low, high = np.asarray(self.min_xyz, dtype=float), np.asarray(self.max_xyz, dtype=float)
        if low.shape != (3,) or high.shape != (3,) or np.any(low >= high):
            raise LimitsConfigError(f"workspace box needs min_xyz < max_xyz (3 values each), "
                                    f"got {self.min_xyz} / {self.max_xyz}")

    def outside(self, points: np.ndarray) -> np.ndarray:
        """Boolean mask over the leading axes of ``(..., 3)`` points: True where outside."""
        points = np.asarray(points, dtype=float)
        return np.any((points < np.asarray(self.min_xyz)) | (points > np.asarray(self.max_xyz)),
                      axis=-1)
