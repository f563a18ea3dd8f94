"""A virtual Inspire RH56 hand: register bank, finger motion, contact force, stall, faults.

Pure Python and time-driven: every access first advances the fingers to "now" in
small steps, so no thread is needed. The wire servers (``sim_serial``, ``sim_modbus``)
put this bank behind the real byte protocol and Modbus TCP.

Per finger: it moves towards ANGLE_SET at ``max_rate * SPEED_SET / 1000`` units/s. A
set-point register value of -1 (hold) or outside 0..1000 leaves that finger's setting as
it was (ANGLE_SET, POS_SET, SPEED_SET and FORCE_SET alike, as in mka_sim's MuJoCo hand).
Closing (decreasing angle) towards a target past ``object_positions[i]`` it stops at
the object and presses on: force rises by ``contact_stiffness`` per unit of travel the
motor still makes, until FORCE_SET is reached (STATUS force_reached); the force
overshoot is one step of that rise, so it grows with speed. Closing past ``jam_positions[i]`` it is blocked without force and,
after ``stall_after_s``, reports STATUS stall and sets the ERROR stall bit, which only
CLEAR_ERROR resets. Opening always releases the contact.
"""
from __future__ import annotations

import math
import threading
import time
from dataclasses import dataclass
from typing import Callable, Sequence

from . import registers as regs
from .register_bank import RegisterBank
from .registers import ACTUATOR_COUNT, VALUE_HOLD, Register

NO_POSITION = -1
MAX_STEPS = 20000


@dataclass
class SimConfig:
    """Virtual hand settings. Angles/forces in the hand's 0..1000 units, times in seconds."""

    hand_id: int = 1
    max_rate: float = 2000.0
    """Finger speed in angle units/s at SPEED_SET = 1000 (scales linearly with SPEED_SET)."""
    object_positions: tuple[int, ...] = (NO_POSITION,) * ACTUATOR_COUNT
    """Angle at which each finger touches an object when closing; -1 = no object."""
    contact_stiffness: float = 4.0
    """Force units per angle unit the finger is driven beyond the contact."""
    jam_positions: tuple[int, ...] = (NO_POSITION,) * ACTUATOR_COUNT
    """Angle at which each finger is mechanically blocked without force; -1 = never."""
    stall_after_s: float = 0.2
    """Time blocked before STATUS stall and the ERROR stall bit."""
    step_s: float = 0.002
    """Physics step."""
    initial_angles: tuple[int, ...] = (1000,) * ACTUATOR_COUNT
    temperature_c: int = 35

    def __post_init__(self) -> None:
        for name in ("object_positions", "jam_positions", "initial_angles"):
            value = tuple(getattr(self, name))
            if len(value) != ACTUATOR_COUNT:
                raise ValueError(f"SimConfig.{name} needs {ACTUATOR_COUNT} values, got {len(value)}")
            setattr(self, name, value)
        if self.max_rate <= 0 or self.step_s <= 0 or self.contact_stiffness <= 0:
            raise ValueError("SimConfig.max_rate, step_s and contact_stiffness must be > 0")


@dataclass
class _Finger:
    angle: float
    target: int
    speed: int = 1000
    force_limit: int = 500
    pressed: float = 0.0
    blocked_s: float = 0.0
    status: int = regs.STATUS_POSITION_REACHED
    error: int = 0


@dataclass
class Fault:
    """One wire fault for the next ``count`` replies.

    kinds: ``drop_bytes`` (lose ``size`` bytes mid-reply), ``corrupt_checksum``,
    ``garbage`` (``size`` noise bytes before the reply), ``delay`` (``delay_s`` before
    replying), ``no_reply``, ``exception`` (Modbus exception response).
    """

    kind: str
    count: int = 1
    delay_s: float = 0.0
    size: int = 3


FAULT_KINDS = ("drop_bytes", "corrupt_checksum", "garbage", "delay", "no_reply", "exception")


class FaultInjector:
    """Queue of faults applied by the wire servers, plus a disconnected flag."""

    def __init__(self) -> None:
        self._lock = threading.Lock()
        self._faults: list[Fault] = []
        self.disconnected = False
        self.applied: list[str] = []

    def inject(self, kind: str, count: int = 1, delay_s: float = 0.0, size: int = 3) -> None:
        """Apply fault ``kind`` to the next ``count`` replies."""
        if kind not in FAULT_KINDS:
            raise ValueError(f"unknown fault {kind!r}; known: {FAULT_KINDS}")
        with self._lock:
            self._faults.append(Fault(kind, count, delay_s, size))

    def take(self) -> Fault | None:
        """The fault for the reply being sent now, if any."""
        with self._lock:
            if not self._faults:
                return None
            fault = self._faults[0]
            fault.count -= 1
            if fault.count <= 0:
                self._faults.pop(0)
            self.applied.append(fault.kind)
            return fault

    def clear(self) -> None:
        """Drop pending faults and reconnect."""
        with self._lock:
            self._faults.clear()
            self.disconnected = False


class VirtualHand(RegisterBank):
    """Register bank (:class:`~.register_bank.RegisterBank`) and finger physics of one
    simulated hand (thread-safe)."""

    def __init__(self, config: SimConfig | None = None, clock: Callable[[], float] = time.monotonic) -> None:
        self.config = config or SimConfig()
        super().__init__(self.config.hand_id)
        self._clock = clock
        self._last = clock()
        self._fingers = [_Finger(angle=float(a), target=int(a)) for a in self.config.initial_angles]

    # --- introspection for tests and benchmarks ---------------------------------------
    def angles(self) -> tuple[float, ...]:
        """Current finger angles (units)."""
        with self._lock:
            self._advance()
            return tuple(f.angle for f in self._fingers)

    def set_object_positions(self, positions: Sequence[int]) -> None:
        """Move the simulated object (per-finger contact angles, -1 = none)."""
        with self._lock:
            self._advance()
            self.config.object_positions = tuple(int(p) for p in positions)

    def set_jam_positions(self, positions: Sequence[int]) -> None:
        """Change where fingers jam (-1 = never)."""
        with self._lock:
            self._advance()
            self.config.jam_positions = tuple(int(p) for p in positions)

    # --- register bank hooks ----------------------------------------------------------
    def _live_values(self, register: Register) -> list[int] | None:
        """Live state for measured and set-point registers."""
        fingers, stiffness = self._fingers, self.config.contact_stiffness
        live = {
            "ANGLE_ACT": lambda: [round(f.angle) for f in fingers],
            "POS_ACT": lambda: [round(f.angle) for f in fingers],
            "FORCE_ACT": lambda: [round(stiffness * f.pressed) for f in fingers],
            "CURRENT": lambda: [round(stiffness * f.pressed / 2) for f in fingers],
            "ERROR": lambda: [f.error for f in fingers],
            "STATUS": lambda: [f.status for f in fingers],
            "TEMP": lambda: [self.config.temperature_c] * ACTUATOR_COUNT,
            "ANGLE_SET": lambda: [f.target for f in fingers],
            "SPEED_SET": lambda: [f.speed for f in fingers],
            "FORCE_SET": lambda: [f.force_limit for f in fingers],
        }
        return live[register.name]() if register.name in live else None

    def _apply(self, register: Register, values: tuple[int, ...]) -> bool:
        fingers = self._fingers
        if register.name in ("ANGLE_SET", "POS_SET"):
            for finger, value in zip(fingers, values):
                if value != VALUE_HOLD and 0 <= value <= 1000:
                    finger.target = value
                    finger.blocked_s = 0.0
                    if finger.status in (regs.STATUS_STALL, regs.STATUS_FORCE_REACHED,
                                         regs.STATUS_POSITION_REACHED):
                        finger.status = regs.STATUS_GRASPING
        elif register.name in ("SPEED_SET", "FORCE_SET"):   # -1 or outside 0..1000: unchanged
            attribute = "speed" if register.name == "SPEED_SET" else "force_limit"
            for finger, value in zip(fingers, values):
                if value != VALUE_HOLD and 0 <= value <= 1000:
                    setattr(finger, attribute, value)
        elif register.name == "CLEAR_ERROR" and values[0]:
            for finger in fingers:
                finger.error = 0
                finger.blocked_s = 0.0
                if finger.status == regs.STATUS_STALL:
                    finger.status = regs.STATUS_POSITION_REACHED
            return False
        return True

    def _advance(self) -> None:
        now = self._clock()
        elapsed = now - self._last
        self._last = now
        if elapsed <= 0:
            return
        steps = min(MAX_STEPS, max(1, math.ceil(elapsed / self.config.step_s)))
        dt = elapsed / steps
        for _ in range(steps):
            for index, finger in enumerate(self._fingers):
                self._step(index, finger, dt)

    def _step(self, index: int, finger: _Finger, dt: float) -> None:
        config = self.config
        if finger.status == regs.STATUS_STALL:
            return
        travel = config.max_rate * finger.speed / 1000.0 * dt
        if finger.target >= finger.angle:
            finger.pressed = 0.0
            finger.angle = min(float(finger.target), finger.angle + travel)
            finger.status = (regs.STATUS_POSITION_REACHED if finger.angle >= finger.target
                             else regs.STATUS_RELEASING)
            return
        contact = config.object_positions[index]
        jam = config.jam_positions[index]
        if jam != NO_POSITION and finger.angle <= jam and finger.target < jam:
            finger.blocked_s += dt
            if finger.blocked_s >= config.stall_after_s:
                finger.status = regs.STATUS_STALL
                finger.error |= regs.ERROR_STALL
            return
        if contact != NO_POSITION and finger.angle <= contact:
            force = config.contact_stiffness * finger.pressed
            if force >= finger.force_limit:
                finger.status = regs.STATUS_FORCE_REACHED
                return
            finger.pressed += travel
            finger.status = regs.STATUS_GRASPING
            return
        stops = [finger.target] + [p for p in (contact, jam) if p != NO_POSITION and p < finger.angle]
        finger.angle = max(float(max(stops)), finger.angle - travel)
        finger.status = regs.STATUS_POSITION_REACHED if finger.angle <= finger.target else regs.STATUS_GRASPING
