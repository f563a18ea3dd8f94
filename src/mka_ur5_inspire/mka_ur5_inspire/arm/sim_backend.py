"""``sim`` backend: an in-process kinematic arm that follows trajectories in time."""
from __future__ import annotations

import math
import threading
import time
from dataclasses import dataclass
from typing import Callable

import numpy as np

from .backend import ArmBackend, ArmState, BackendError
from .trajectory import SampledTrajectory

HOME_POSITIONS = (0.0, -math.pi / 2, math.pi / 2, -math.pi / 2, -math.pi / 2, 0.0)


@dataclass(frozen=True)
class SimBackendConfig:
    """``initial_positions``: joints at start, rad, ``UR_JOINTS`` order."""

    initial_positions: tuple[float, ...] = HOME_POSITIONS


class SimBackend(ArmBackend):
    """Perfect tracking: the state is the trajectory sampled at the elapsed time.

    ``clock`` returns seconds (``time.monotonic`` by default; tests inject their own).
    ``stop()`` freezes the arm where it is at that instant.
    """

    Config = SimBackendConfig

    def __init__(self, config: SimBackendConfig = SimBackendConfig(),
                 clock: Callable[[], float] = time.monotonic):
        self._clock = clock
        self._lock = threading.Lock()
        self._positions = np.asarray(config.initial_positions, dtype=float)
        if self._positions.shape != (6,):
            raise BackendError(f"initial_positions needs 6 values, got {config.initial_positions}")
        self._trajectory: SampledTrajectory | None = None
        self._started = 0.0
        self._connected = False

    def connect(self) -> None:
        self._connected = True

    def _require_connected(self) -> None:
        if not self._connected:
            raise BackendError("sim backend is not connected")

    def _advance(self, now: float) -> np.ndarray:
        if self._trajectory is None:
            return np.zeros(6)
        position, velocity = self._trajectory.sample(now - self._started)
        self._positions = position
        if now - self._started >= self._trajectory.duration:
            self._trajectory = None
        return velocity

    def state(self) -> ArmState:
        self._require_connected()
        with self._lock:
            now = self._clock()
            velocity = self._advance(now)
            return ArmState(self._positions.copy(), velocity, now, self._trajectory is not None)

    def execute(self, trajectory: SampledTrajectory) -> None:
        self._require_connected()
        with self._lock:
            self._advance(self._clock())
            self._trajectory, self._started = trajectory, self._clock()

    def stop(self) -> None:
        with self._lock:
            self._advance(self._clock())
            self._trajectory = None
