"""The Inspire register bank with the MuJoCo cell's hand behind it (pure core, no rclpy).

:class:`MujocoHandBank` is a :class:`~mka_ur5_inspire.hand.register_bank.RegisterBank`,
so the hand's own wire servers put it behind Modbus TCP (or the byte protocol) and
driver_node's ``InspireHand`` talks to it as to the real hand. Registers <-> physics:

- **ANGLE_SET** (0..1000, 1000 open, -1 hold) is the target of each actuator's set-point,
  which starts from where the finger is and moves towards it at
  ``max_rate * SPEED_SET / 1000`` units/s; every
  :meth:`MujocoHandBank.control_step` commands the set-points to the MuJoCo finger servos
  (:meth:`~.physics.CellPhysics.command_hand`).
- **ANGLE_ACT** / **POS_ACT**: the measured joint angles in units (:func:`~.hand.angles_to_units`).
- **FORCE_ACT**: the normal contact force on the actuator's finger (its phalanx geoms,
  against anything), ``units_per_newton`` units per newton, as the Inspire's fingertip force
  sensors read it; **CURRENT**: the servo torque in per mille of its limit.
- **FORCE_SET**: the force threshold. A closing finger whose FORCE_ACT reaches it — or
  whose servo pushes with at least ``blocked_torque_fraction`` of its torque limit while
  slower than ``blocked_velocity`` (blocked by a part) — reports *force reached*. The
  threshold does not stop the simulated servo: it presses on towards its target with at
  most its own torque limit (``HandGeometry.force_limit``), exactly as the hand of
  mka-sim-eval does, so an attempt here is judged on the physics the closed loop's figures
  come from. (The real hand stops a finger at FORCE_SET.)
- **STATUS**: force reached (3), position reached within ``reached_tolerance`` (2),
  closing (1) or opening (0). **ERROR** is 0: the simulated hand never faults.

Every access and every control step runs under the lock the bank shares with whoever
steps physics (the simulated cell), so a register read never sees half a physics step.
"""
from __future__ import annotations

import threading
from dataclasses import dataclass
from typing import Callable

import numpy as np
from mka_msgs_py.contract import HAND_ACTUATORS, HAND_OPEN

from mka_ur5_inspire.hand import registers as regs
from mka_ur5_inspire.hand.register_bank import RegisterBank
from mka_ur5_inspire.hand.registers import VALUE_HOLD, Register

from .hand import ACTUATOR_FINGERS, angles_to_units, finger_geoms
from .physics import CellPhysics


@dataclass(frozen=True)
class HandBankConfig:
    """hand_id: Modbus unit / RS485 id; max_rate: set-point speed at SPEED_SET 1000
    (units/s, the real hand closes fully in about 0.5 s); units_per_newton: FORCE_ACT
    units per newton of contact force; reached_tolerance: |ANGLE_ACT - ANGLE_SET| (units)
    within which a finger has reached its target; blocked_torque_fraction /
    blocked_velocity (rad/s): a closing finger pushing with at least this share of its
    servo's torque limit while slower than this is blocked (force reached);
    temperature_c: TEMP register value."""

    hand_id: int = 1
    max_rate: float = 2000.0
    units_per_newton: float = 100.0
    reached_tolerance: int = 15
    blocked_torque_fraction: float = 0.95
    blocked_velocity: float = 0.2
    temperature_c: int = 35

    def __post_init__(self) -> None:
        if not 0 <= self.hand_id <= 255:
            raise ValueError(f"hand_id must be in 0..255, got {self.hand_id}")
        for name in ("max_rate", "units_per_newton", "blocked_velocity"):
            if not getattr(self, name) > 0.0:
                raise ValueError(f"{name} must be > 0, got {getattr(self, name)}")
        if not 0.0 < self.blocked_torque_fraction <= 1.0:
            raise ValueError(f"blocked_torque_fraction must be in (0, 1], got "
                             f"{self.blocked_torque_fraction}")


class MujocoHandBank(RegisterBank):
    """The registers of the MuJoCo hand of ``physics``; ``lock`` is the one that guards
    physics stepping. ``on_command`` is called (under the lock) after every ANGLE_SET
    write that changes a target."""

    def __init__(self, physics: CellPhysics, config: HandBankConfig = HandBankConfig(),
                 lock: threading.RLock | None = None,
                 on_command: Callable[[], None] = lambda: None) -> None:
        super().__init__(config.hand_id, lock if lock is not None else threading.RLock())
        self.physics, self.config = physics, config
        self.on_command = on_command
        self._geometry = physics.scene.config.hand
        self._finger_geoms = [frozenset(physics.model.geom(g).id
                                        for g in finger_geoms(ACTUATOR_FINGERS[actuator]))
                              for actuator in HAND_ACTUATORS]
        self.reset()

    def reset(self) -> None:
        """Open hand, full speed, FORCE_SET 500 (the hand's power-on state)."""
        with self._lock:
            count = len(HAND_ACTUATORS)
            self.targets = np.full(count, float(HAND_OPEN))
            self.setpoints = np.full(count, float(HAND_OPEN))
            self.speeds = np.full(count, 1000.0)
            self.force_limits = np.full(count, 500.0)
            self.physics.command_hand(self.setpoints)

    # --- physics side ------------------------------------------------------------------
    def forces(self) -> np.ndarray:
        """FORCE_ACT per actuator: contact force on its finger (units)."""
        return np.array([self.config.units_per_newton * self.physics.normal_force_on(ids)
                         for ids in self._finger_geoms])

    def measured_units(self) -> np.ndarray:
        """ANGLE_ACT per actuator (units, float)."""
        return angles_to_units(self.physics.hand_angles(), self._geometry)

    def control_step(self, dt: float) -> None:
        """Move the set-points ``dt`` seconds towards their targets and command them to the
        servos."""
        with self._lock:
            step = self.config.max_rate * self.speeds / 1000.0 * dt
            self.setpoints += np.clip(self.targets - self.setpoints, -step, step)
            self.physics.command_hand(np.clip(self.setpoints, 0.0, HAND_OPEN))

    def force_reached(self) -> np.ndarray:
        """Per actuator: closing and pressing at FORCE_SET, or blocked (module docstring)."""
        closing = self.targets < self.measured_units() - self.config.reached_tolerance
        blocked = (self.physics.hand_torque_fractions() >= self.config.blocked_torque_fraction) & \
            (np.abs(self.physics.hand_velocities()) < self.config.blocked_velocity)
        return closing & ((self.forces() >= self.force_limits) | blocked)

    def status(self) -> list[int]:
        """STATUS per actuator."""
        measured = self.measured_units()
        pressing = self.force_reached()
        codes = []
        for index in range(len(HAND_ACTUATORS)):
            if pressing[index]:
                codes.append(regs.STATUS_FORCE_REACHED)
            elif abs(measured[index] - self.targets[index]) <= self.config.reached_tolerance:
                codes.append(regs.STATUS_POSITION_REACHED)
            elif self.targets[index] < measured[index]:
                codes.append(regs.STATUS_GRASPING)
            else:
                codes.append(regs.STATUS_RELEASING)
        return codes

    # --- register bank hooks ----------------------------------------------------------
    def _live_values(self, register: Register) -> list[int] | None:
        count = len(HAND_ACTUATORS)
        name = register.name
        if name in ("ANGLE_ACT", "POS_ACT"):
            return [int(round(v)) for v in self.measured_units()]
        if name == "FORCE_ACT":
            return [int(round(min(v, 32767))) for v in self.forces()]
        if name == "CURRENT":
            return [int(round(1000 * t)) for t in self.physics.hand_torque_fractions()]
        if name == "STATUS":
            return self.status()
        if name == "ERROR":
            return [0] * count
        if name == "TEMP":
            return [self.config.temperature_c] * count
        if name in ("ANGLE_SET", "POS_SET"):
            return [int(v) for v in self.targets]
        if name == "SPEED_SET":
            return [int(v) for v in self.speeds]
        if name == "FORCE_SET":
            return [int(v) for v in self.force_limits]
        return None

    def _apply(self, register: Register, values: tuple[int, ...]) -> bool:
        name = register.name
        given = np.array([v != VALUE_HOLD and 0 <= v <= 1000 for v in values])
        new = np.array(values, dtype=float)
        if name in ("ANGLE_SET", "POS_SET"):
            changed = given & (new != self.targets)
            self.setpoints = np.where(changed, self.measured_units(), self.setpoints)
            self.targets = np.where(given, new, self.targets)
            if changed.any():
                self.on_command()
        elif name == "SPEED_SET":
            self.speeds = np.where(given, new, self.speeds)
        elif name == "FORCE_SET":
            self.force_limits = np.where(given, new, self.force_limits)
        elif name == "CLEAR_ERROR":
            return False  # nothing latches in the simulated hand
        return True
