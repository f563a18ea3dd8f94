"""fake_arm_node: stands in for the UR ROS 2 driver in tests and demos.

Speaks the driver's interface (:mod:`~mka_ur5_inspire.arm.ros.controller_server`: a
``control_msgs/action/FollowJointTrajectory`` server on ``action_name`` with the
scaled_joint_trajectory_controller's behaviour, ``/joint_states`` at ``publish_rate_hz``,
the speed scaling and whether the robot program runs) over a kinematic plant that is
exactly where the controller commands it. The MuJoCo cell's sim_cell_node serves the same
interface over simulated servos.

Inputs that stand for the pendant and the robot, as parameters that may be changed at run
time: ``speed_scaling`` (0..1, the speed slider), ``robot_program_running`` (false aborts
the running goal and rejects new ones, like stopping External Control) and
``disturbance`` (rad per joint added to the measured joints: an arm pushed off its path).
With ``replay_bag`` set it instead replays the joint states of a rosbag2 recording and
rejects every goal. Every acceptance, rejection and result goes to /diagnostics (with the goal id).

The run-time inputs may be set from any thread (``set_parameters`` from a test, or a
parameter service on a multi-threaded executor): one lock serialises them with the control
cycle and the goal callbacks, so a goal is finished exactly once.
"""
from __future__ import annotations

import sys
import threading
import time
from dataclasses import dataclass

import numpy as np
from rcl_interfaces.msg import SetParametersResult
from rclpy.node import Node

from mka_msgs_py.contract import JOINT_STATES_TOPIC, UR_JOINTS
from mka_msgs_py.diagnostics import ERROR, OK
from mka_msgs_py.node_tools import DiagnosticsReporter, declare_config, run_node_main

from .arm.joint_state_replay import ReplayError, load_joint_states
from .arm.ros.controller_server import LIVE_INPUTS, ControllerServer, ControllerServerConfig
from .arm.scaled_controller import KinematicPlant, ScaledController
from .arm.sim_backend import HOME_POSITIONS


@dataclass(frozen=True)
class FakeArmConfig:
    """What the fake arm adds to :class:`ControllerServerConfig` (the driver's interface).
    ``initial_positions``: rad, UR_JOINTS order. ``disturbance``: run-time input (module
    docstring). ``replay_bag``: rosbag2 folder to replay instead of simulating ("" =
    simulate); ``replay_topic``: JointState topic in it; ``replay_loop``: restart at the end."""

    initial_positions: tuple[float, ...] = HOME_POSITIONS
    disturbance: tuple[float, ...] = (0.0, 0.0, 0.0, 0.0, 0.0, 0.0)
    replay_bag: str = ""
    replay_topic: str = JOINT_STATES_TOPIC
    replay_loop: bool = False


LIVE_PARAMETERS = (*LIVE_INPUTS, "disturbance")
"""The run-time inputs: applied when set (every other parameter is read-only)."""


def _disturbance(values) -> np.ndarray:
    offsets = np.asarray(values, dtype=float)
    if offsets.shape != (len(UR_JOINTS),) or not np.all(np.isfinite(offsets)):
        raise ValueError(f"disturbance needs {len(UR_JOINTS)} finite values (rad)")
    return offsets


class FakeArmNode(Node):
    """Thin adapter: the UR driver's interface (:class:`ControllerServer`) over a
    :class:`KinematicPlant`, or over a replayed recording."""

    def __init__(self, **kwargs) -> None:
        super().__init__("fake_arm_node", **kwargs)
        self.config = config = declare_config(self, ControllerServerConfig, live=LIVE_INPUTS)
        self.fake = fake = declare_config(self, FakeArmConfig, live=("disturbance",))
        self._lock = threading.RLock()
        """Held by every callback that touches the controller or the running goal."""
        self.diagnostics = DiagnosticsReporter(self, hardware_id="fake_ur5")
        self.plant = KinematicPlant(fake.initial_positions)
        self.plant.disturbance = _disturbance(fake.disturbance)
        self.controller = ScaledController(UR_JOINTS, fake.initial_positions, config.defaults,
                                           self.plant)
        self.recording = None
        self._replay_start = time.monotonic()
        if fake.replay_bag:
            try:
                self.recording = load_joint_states(fake.replay_bag, fake.replay_topic, UR_JOINTS)
            except ReplayError as error:
                self.diagnostics.set_condition("replay", ERROR, f"replay disabled: {error}")
        self.server = ControllerServer(self, config, self.controller, self.diagnostics,
                                       self._lock, refuse_goals=self._refuse_goals)
        self.add_on_set_parameters_callback(self._on_set_parameters)
        self.create_timer(1.0 / config.publish_rate_hz, self._tick)
        mode = f"replaying {fake.replay_bag}" if self.recording else "simulating"
        self.diagnostics.report(OK, f"ready, {mode}")

    def _refuse_goals(self) -> str | None:
        return "replaying a recording" if self.recording is not None else None

    def _on_set_parameters(self, parameters) -> SetParametersResult:
        values = {p.name: p.value for p in parameters if p.name in LIVE_PARAMETERS}
        with self._lock:
            try:
                disturbance = _disturbance(values.pop("disturbance", self.plant.disturbance))
                self.server.apply_inputs(values)
            except (TypeError, ValueError) as error:
                return SetParametersResult(successful=False, reason=str(error))
            self.plant.disturbance = disturbance
        return SetParametersResult(successful=True)

    def destroy_node(self) -> None:
        """Destroy the action server with the node (:meth:`ControllerServer.destroy`)."""
        self.server.destroy()
        super().destroy_node()

    def _tick(self) -> None:
        with self._lock:
            override = None
            if self.recording is not None:
                index = self.recording.index_at(time.monotonic() - self._replay_start,
                                                self.fake.replay_loop)
                override = self.recording.positions[index], self.recording.velocities[index]
            self.server.cycle(time.monotonic(), override)


def main(args: list[str] | None = None) -> int:
    return run_node_main(FakeArmNode, "fake_arm_node", args)


if __name__ == "__main__":
    sys.exit(main())
