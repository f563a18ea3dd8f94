"""Physics state of the cell: arm joints, hand commands, tool poses, contacts, stepping."""
from __future__ import annotations

from typing import Any, Callable, Sequence

import mujoco
import numpy as np
from mka_msgs_py.contract import HAND_ACTUATORS

from .hand import units_to_angles
from .scene import SimScene
from .spec_tools import quat_wxyz


class CellPhysics:
    """Owns the ``MjData`` of a :class:`SimScene`; every pose is in the world (= base_link)."""

    def __init__(self, scene: SimScene) -> None:
        self.scene = scene
        self.model = scene.model
        self.data = mujoco.MjData(scene.model)
        self._arm_qpos = [self.model.joint(j).qposadr[0] for j in scene.arm_joints]
        self._arm_dof = [self.model.joint(j).dofadr[0] for j in scene.arm_joints]
        self._arm_ctrl = [self.model.actuator(j).id for j in scene.arm_joints]
        self._hand_ctrl = [self.model.actuator(a).id for a in scene.hand_actuators]
        hand_joints = [self.model.actuator_trnid[i, 0] for i in self._hand_ctrl]
        self._hand_qpos = [self.model.jnt_qposadr[j] for j in hand_joints]
        self._hand_dof = [self.model.jnt_dofadr[j] for j in hand_joints]
        mujoco.mj_forward(self.model, self.data)

    @property
    def time(self) -> float:
        return float(self.data.time)

    def arm_positions(self) -> np.ndarray:
        return self.data.qpos[self._arm_qpos].copy()

    def arm_velocities(self) -> np.ndarray:
        return self.data.qvel[self._arm_dof].copy()

    def set_arm(self, positions: Sequence[float]) -> None:
        """Teleport the arm (and hold it there): joints in ``UR_JOINTS`` order, rad."""
        positions = np.asarray(positions, dtype=float)
        self.data.qpos[self._arm_qpos] = positions
        self.data.qvel[self._arm_dof] = 0.0
        self.command_arm(positions)
        mujoco.mj_forward(self.model, self.data)

    def command_arm(self, positions: Sequence[float]) -> None:
        """Servo targets of the arm joints, rad."""
        self.data.ctrl[self._arm_ctrl] = np.asarray(positions, dtype=float)

    def command_hand(self, units: Sequence[float]) -> None:
        """Hand targets in Inspire units (``HAND_ACTUATORS`` order, 0..1000, 1000 open)."""
        self.data.ctrl[self._hand_ctrl] = units_to_angles(units, self.scene.config.hand)

    def hand_angles(self) -> np.ndarray:
        """Measured angles of the hand actuators' joints (rad, ``HAND_ACTUATORS`` order)."""
        return self.data.qpos[self._hand_qpos].copy()

    def hand_forces(self) -> np.ndarray:
        """Servo torques of the hand actuators (N·m, ``HAND_ACTUATORS`` order)."""
        return self.data.actuator_force[self._hand_ctrl].copy()

    def hand_torque_fractions(self) -> np.ndarray:
        """|servo torque| of each hand actuator as a share of the servos' torque limit
        (``HandGeometry.force_limit``; 1 = pushing as hard as it can)."""
        return np.abs(self.hand_forces()) / self.scene.config.hand.force_limit

    def hand_velocities(self) -> np.ndarray:
        """Velocities of the hand actuators' joints (rad/s, ``HAND_ACTUATORS`` order)."""
        return self.data.qvel[self._hand_dof].copy()

    def open_hand(self) -> None:
        self.command_hand([1000] * len(HAND_ACTUATORS))

    def set_tool_pose(self, tool: str, pose: np.ndarray) -> None:
        """Place ``tool`` (4x4 world pose of its frame) at rest."""
        joint = self.model.joint(f"{tool}_free")
        address, dof = joint.qposadr[0], joint.dofadr[0]
        self.data.qpos[address:address + 3] = pose[:3, 3]
        self.data.qpos[address + 3:address + 7] = quat_wxyz(pose[:3, :3])
        self.data.qvel[dof:dof + 6] = 0.0
        mujoco.mj_forward(self.model, self.data)

    def tool_pose(self, tool: str) -> np.ndarray:
        """4x4 world pose of ``tool``'s frame."""
        body = self.data.body(tool)
        pose = np.eye(4)
        pose[:3, :3] = body.xmat.reshape(3, 3)
        pose[:3, 3] = body.xpos
        return pose

    def body_pose(self, name: str) -> np.ndarray:
        return self.tool_pose(name)

    def step(self, seconds: float) -> None:
        """Advance physics by ``seconds`` (rounded to whole timesteps)."""
        steps = max(1, int(round(seconds / self.model.opt.timestep)))
        mujoco.mj_step(self.model, self.data, nstep=steps)

    def contact_force(self, geom_a: str, geom_b: str) -> float:
        """Total normal force (N) of the contacts between the geoms named exactly ``geom_a``
        and ``geom_b`` (a geom ``drill/trigger_guard`` is not ``drill/trigger``)."""
        pair = {self.model.geom(geom_a).id, self.model.geom(geom_b).id}
        return self._normal_force(lambda contact: {contact.geom1, contact.geom2} == pair)

    def normal_force_on(self, geom_ids: frozenset[int]) -> float:
        """Total normal force (N) of the contacts that involve any geom in ``geom_ids``."""
        return self._normal_force(lambda contact: contact.geom1 in geom_ids
                                  or contact.geom2 in geom_ids)

    def _normal_force(self, selected: Callable[[Any], bool]) -> float:
        """Sum of |normal force| (N) over the current contacts ``selected`` accepts."""
        total, wrench = 0.0, np.zeros(6)
        for index in range(self.data.ncon):
            if selected(self.data.contact[index]):
                mujoco.mj_contactForce(self.model, self.data, index, wrench)
                total += abs(wrench[0])
        return total
