"""``ros_ur_driver`` backend: the UR ROS 2 driver's scaled_joint_trajectory_controller.

Publishes ``trajectory_msgs/JointTrajectory`` on the controller topic and reads
``/joint_states``. It lives on the driver node (it needs its rclpy node), so it is built
as ``RosUrDriverBackend(config, node=node)``.
"""
from __future__ import annotations

import threading
import time
from dataclasses import dataclass

import numpy as np
from rclpy.node import Node
from sensor_msgs.msg import JointState
from trajectory_msgs.msg import JointTrajectory

from mka_msgs_py.contract import JOINT_STATES_TOPIC, JOINT_TRAJECTORY_TOPIC, UR_JOINTS

from ..backend import ArmBackend, ArmState, BackendError
from ..trajectory import SampledTrajectory
from .messages import joint_state_arrays, trajectory_to_msg


@dataclass(frozen=True)
class RosUrDriverConfig:
    """``trajectory_topic``: controller command topic; ``joint_states_topic``: measured joints;
    ``stop_hold_s``: time_from_start of the single hold point sent by ``stop()`` (s)."""

    trajectory_topic: str = JOINT_TRAJECTORY_TOPIC
    joint_states_topic: str = JOINT_STATES_TOPIC
    stop_hold_s: float = 0.05


class RosUrDriverBackend(ArmBackend):
    """State = the latest ``/joint_states`` (stamped with ``time.monotonic`` on receipt);
    ``active`` until the running trajectory's duration has elapsed. ``stop()`` replaces the
    running trajectory by one point holding the measured position."""

    Config = RosUrDriverConfig

    def __init__(self, config: RosUrDriverConfig = RosUrDriverConfig(), node: Node | None = None):
        if node is None:
            raise BackendError("backend 'ros_ur_driver' needs the rclpy node (node=...)")
        self.config, self._node = config, node
        self._lock = threading.Lock()
        self._state: ArmState | None = None
        self._busy_until = 0.0
        self._publisher = None
        self.last_error = ""

    def connect(self) -> None:
        self._publisher = self._node.create_publisher(JointTrajectory,
                                                      self.config.trajectory_topic, 10)
        self._node.create_subscription(JointState, self.config.joint_states_topic,
                                       self._on_joint_state, 50)

    def _on_joint_state(self, msg: JointState) -> None:
        try:
            positions, velocities = joint_state_arrays(msg, UR_JOINTS)
        except ValueError as error:
            self.last_error = str(error)
            return
        with self._lock:
            self._state = ArmState(positions, velocities, time.monotonic())

    def state(self) -> ArmState:
        with self._lock:
            if self._state is None:
                raise BackendError(f"no joint state received on {self.config.joint_states_topic}")
            active = time.monotonic() < self._busy_until
            return ArmState(self._state.positions, self._state.velocities, self._state.stamp_s,
                            active)

    def execute(self, trajectory: SampledTrajectory) -> None:
        if self._publisher is None:
            raise BackendError("ros_ur_driver backend is not connected")
        self._publisher.publish(trajectory_to_msg(trajectory))
        with self._lock:
            self._busy_until = time.monotonic() + trajectory.duration

    def stop(self) -> None:
        with self._lock:
            self._busy_until = 0.0
            state = self._state
        if self._publisher is None or state is None:
            return
        hold = trajectory_to_msg(SampledTrajectory(
            UR_JOINTS, state.positions, np.array([self.config.stop_hold_s]),
            state.positions[None], np.zeros((1, 6)), np.zeros((1, 6))))
        self._publisher.publish(hold)
