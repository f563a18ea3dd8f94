"""``rtde`` backend: ur_rtde ``servoJ`` streaming at the controller rate, ``stopJ`` on any fault.

``ur_rtde`` (PyPI ``ur-rtde``) is optional: it is imported in :meth:`RtdeBackend.connect`,
which raises :class:`BackendError` naming the package when it is missing or the robot is
unreachable. The robot must be in remote control mode.
"""
from __future__ import annotations

import threading
import time
from dataclasses import dataclass
from typing import Any

import numpy as np

from .backend import ArmBackend, ArmState, BackendError
from .trajectory import SampledTrajectory


@dataclass(frozen=True)
class RtdeBackendConfig:
    """``host``: robot IP. ``control_rate_hz``: servoJ rate (125 CB3, 500 e-Series); the
    trajectory must be sampled at this rate. ``lookahead_time`` (s, 0.03..0.2) and
    ``gain`` (100..2000): servoJ smoothing. ``stop_deceleration``: stopJ, rad/s^2."""

    host: str = "192.168.1.102"
    control_rate_hz: float = 125.0
    lookahead_time: float = 0.1
    gain: float = 300.0
    stop_deceleration: float = 2.0


class RtdeBackend(ArmBackend):
    """Streams each trajectory sample with ``servoJ`` from one thread.

    ``interfaces``: optional ``(control, receive)`` objects with the ur_rtde
    ``RTDEControlInterface`` / ``RTDEReceiveInterface`` methods (tests pass fakes).
    """

    Config = RtdeBackendConfig

    def __init__(self, config: RtdeBackendConfig = RtdeBackendConfig(),
                 interfaces: tuple[Any, Any] | None = None):
        self.config = config
        self._interfaces = interfaces
        self._control = self._receive = None
        self._thread: threading.Thread | None = None
        self._halt = threading.Event()
        self.last_fault = ""

    def connect(self) -> None:
        if self._interfaces is not None:
            self._control, self._receive = self._interfaces
            return
        try:
            import rtde_control
            import rtde_receive
        except ImportError:
            raise BackendError("backend 'rtde' needs the ur_rtde package "
                               "(pip install ur-rtde)") from None
        try:
            self._control = rtde_control.RTDEControlInterface(self.config.host)
            self._receive = rtde_receive.RTDEReceiveInterface(self.config.host)
        except RuntimeError as error:
            raise BackendError(f"cannot reach the UR controller at {self.config.host}: "
                               f"{error}") from None

    def state(self) -> ArmState:
        if self._receive is None:
            raise BackendError("rtde backend is not connected")
        positions = np.asarray(self._receive.getActualQ(), dtype=float)
        velocities = np.asarray(self._receive.getActualQd(), dtype=float)
        active = self._thread is not None and self._thread.is_alive()
        return ArmState(positions, velocities, time.monotonic(), active)

    def execute(self, trajectory: SampledTrajectory) -> None:
        if self._control is None:
            raise BackendError("rtde backend is not connected")
        period = 1.0 / self.config.control_rate_hz
        spacing = np.diff(np.concatenate(([0.0], trajectory.times)))
        if not np.allclose(spacing[:-1], period, rtol=1e-3) or spacing[-1] > period * 1.001:
            raise BackendError(f"trajectory is not sampled at {self.config.control_rate_hz} Hz")
        self.stop()
        self._halt.clear()
        self._thread = threading.Thread(target=self._stream, args=(trajectory.positions,),
                                        daemon=True)
        self._thread.start()

    def _stream(self, positions: np.ndarray) -> None:
        config, control = self.config, self._control
        period = 1.0 / config.control_rate_hz
        try:
            for target in positions:
                if self._halt.is_set():
                    break
                started = control.initPeriod()
                control.servoJ(target.tolist(), 0.0, 0.0, period, config.lookahead_time,
                               config.gain)
                control.waitPeriod(started)
            control.servoStop()
        except Exception as error:  # any fault: stop the arm, remember why
            self.last_fault = f"servoJ streaming failed: {error}"
            control.stopJ(config.stop_deceleration)

    def stop(self) -> None:
        self._halt.set()
        if self._thread is not None:
            self._thread.join(timeout=1.0)
            self._thread = None
        if self._control is not None:
            self._control.stopJ(self.config.stop_deceleration)
