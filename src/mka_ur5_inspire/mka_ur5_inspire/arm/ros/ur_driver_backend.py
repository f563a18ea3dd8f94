"""``ros_ur_driver`` backend: the UR ROS 2 driver's scaled_joint_trajectory_controller.

Sends each trajectory as a ``control_msgs/action/FollowJointTrajectory`` goal to
``action_name`` (the plain joint_trajectory_controller's action works too) and reads:

- ``/joint_states`` (sensor_msgs/JointState): the measured joints, stamped on receipt with
  ``time.monotonic``;
- ``speed_scaling_topic`` (std_msgs/Float64, 0..1): the controller's speed scaling. The
  backend integrates it into the running goal's trajectory time
  (``ArmState.time_from_start_s``), so progress checks and time-outs follow the pendant's
  speed slider; "" = no scaling topic (factor 1);
- ``program_running_topic`` (std_msgs/Bool, transient local like the driver's
  io_and_status_controller): whether the External Control program runs; "" = not checked.

:meth:`RosUrDriverBackend.execute` waits for the goal response (``goal_response_timeout_s``)
and raises :class:`~mka_ur5_inspire.arm.backend.MotionFailed` when the goal is rejected or
unanswered; afterwards ``state().result`` carries the typed outcome of the action result.
:meth:`stop` cancels the running goal (the controller then holds position); a goal whose
acceptance arrives after a stop is canceled at once. :meth:`ready` says why the arm cannot
move: no or stale joint states, robot program not running, action server not available.
The backend lives on the driver node (it needs its rclpy node), so it is built as
``RosUrDriverBackend(config, node=node)``.
"""
from __future__ import annotations

import threading
import time
from dataclasses import dataclass

import numpy as np
from control_msgs.action import FollowJointTrajectory
from rclpy.action import ActionClient
from rclpy.node import Node
from rclpy.qos import DurabilityPolicy, QoSProfile, ReliabilityPolicy
from sensor_msgs.msg import JointState
from std_msgs.msg import Bool, Float64

from mka_msgs_py.contract import (FOLLOW_JOINT_TRAJECTORY_ACTION, JOINT_STATES_TOPIC,
                                  PROGRAM_RUNNING_TOPIC, SPEED_SCALING_TOPIC, UR_JOINTS)

from ..backend import ArmBackend, ArmState, BackendError, MotionFailed
from ..motion_result import MotionOutcome, MotionResult
from ..scaled_time import ScaledTime
from ..trajectory import SampledTrajectory
from .follow_joint_trajectory import feedback_error, make_goal, result_from_action
from .messages import joint_state_arrays

PROGRAM_RUNNING_QOS = QoSProfile(depth=1, reliability=ReliabilityPolicy.RELIABLE,
                                 durability=DurabilityPolicy.TRANSIENT_LOCAL)


@dataclass(frozen=True)
class RosUrDriverConfig:
    """``action_name``: the controller's FollowJointTrajectory action. ``joint_states_topic``,
    ``speed_scaling_topic`` ("" = none), ``program_running_topic`` ("" = not checked).
    ``path_tolerance`` / ``goal_tolerance``: per-joint position tolerances sent with each
    goal, rad (the controller aborts beyond them). ``goal_time_tolerance_s``: how long after
    the trajectory's end the goal tolerance may still be reached, s (trajectory time).
    ``goal_response_timeout_s``: wait for acceptance, s. ``state_timeout_s``: joint states
    older than this make :meth:`ready` fail, s. ``server_grace_s``: how long the action
    server may be missing from the ROS graph, after it was seen, before :meth:`ready` fails
    and before :meth:`execute` gives up waiting for it, s (the graph can drop a live server
    for a moment under load; a dead arm still fails ``state_timeout_s`` first)."""

    action_name: str = FOLLOW_JOINT_TRAJECTORY_ACTION
    joint_states_topic: str = JOINT_STATES_TOPIC
    speed_scaling_topic: str = SPEED_SCALING_TOPIC
    program_running_topic: str = PROGRAM_RUNNING_TOPIC
    path_tolerance: float = 0.1
    goal_tolerance: float = 0.02
    goal_time_tolerance_s: float = 1.0
    goal_response_timeout_s: float = 2.0
    state_timeout_s: float = 0.5
    server_grace_s: float = 0.5


class RosUrDriverBackend(ArmBackend):
    """FollowJointTrajectory client with speed scaling and robot program state (see the
    module docstring). Callbacks run on the node's executor; ``execute`` and ``stop`` may
    be called from any other thread."""

    Config = RosUrDriverConfig

    def __init__(self, config: RosUrDriverConfig = RosUrDriverConfig(), node: Node | None = None):
        if node is None:
            raise BackendError("backend 'ros_ur_driver' needs the rclpy node (node=...)")
        for name in ("path_tolerance", "goal_tolerance", "goal_time_tolerance_s",
                     "goal_response_timeout_s", "state_timeout_s", "server_grace_s"):
            if not getattr(config, name) > 0.0:
                raise BackendError(f"ros_ur_driver.{name} must be > 0, got {getattr(config, name)}")
        self.config, self._node = config, node
        self._lock = threading.Lock()
        self._joints: tuple[np.ndarray, np.ndarray, float] | None = None
        self._scaling = 1.0
        self._program_running: bool | None = None
        self._client: ActionClient | None = None
        self._server_seen: float | None = None
        """time.monotonic() when the action server was last listed in the graph."""
        self._goal_handle = None
        self._active = False
        self._stop_requested = False
        self._time = ScaledTime()
        self._result: MotionResult | None = None
        self._tracking_error = 0.0
        self.last_error = ""

    def connect(self) -> None:
        node, config = self._node, self.config
        self._client = ActionClient(node, FollowJointTrajectory, config.action_name)
        node.create_subscription(JointState, config.joint_states_topic, self._on_joint_state, 50)
        if config.speed_scaling_topic:
            node.create_subscription(Float64, config.speed_scaling_topic, self._on_scaling, 10)
        if config.program_running_topic:
            node.create_subscription(Bool, config.program_running_topic, self._on_program,
                                     PROGRAM_RUNNING_QOS)

    # --- subscriptions -------------------------------------------------------------------

    def _on_joint_state(self, msg: JointState) -> None:
        try:
            positions, velocities = joint_state_arrays(msg, UR_JOINTS)
        except ValueError as error:
            self.last_error = str(error)
            return
        with self._lock:
            self._joints = (positions, velocities, time.monotonic())

    def _on_scaling(self, msg: Float64) -> None:
        value = float(msg.data)
        if not 0.0 <= value <= 1.0:  # NaN fails too
            self.last_error = f"speed scaling {value} outside 0..1: ignored"
            return
        with self._lock:
            self._advance_time()
            self._scaling = value

    def _on_program(self, msg: Bool) -> None:
        with self._lock:
            self._program_running = bool(msg.data)

    def _advance_time(self) -> float:
        """Trajectory time of the running goal (lock held)."""
        if self._active and self._time.running:
            return self._time.advance(time.monotonic(), self._scaling)
        return self._time.elapsed

    # --- ArmBackend ----------------------------------------------------------------------

    def state(self) -> ArmState:
        with self._lock:
            if self._joints is None:
                raise BackendError(f"no joint state received on {self.config.joint_states_topic}")
            positions, velocities, stamp = self._joints
            progress = self._advance_time() if self._time.running else None
            return ArmState(positions, velocities, stamp, self._active, self._scaling,
                            progress, self._result)

    def ready(self) -> str | None:
        config = self.config
        with self._lock:
            joints, program = self._joints, self._program_running
        if joints is None:
            return f"no joint state received on {config.joint_states_topic}"
        age = time.monotonic() - joints[2]
        if age > config.state_timeout_s:
            return f"joint states are {age:.2f} s old (timeout {config.state_timeout_s} s)"
        if config.program_running_topic and program is not True:
            seen = "no message yet" if program is None else "false"
            return (f"robot program is not running ({config.program_running_topic}: {seen}); "
                    "start the External Control program on the teach pendant")
        if not self._server_available():
            return f"action server {config.action_name} is not available ({self._server_graph()})"
        return None

    def _server_graph(self) -> str:
        """What the ROS graph lists of the action's endpoints, to tell "no controller" from
        "two controllers on one name" or "a server half torn down"."""
        base = f"{self.config.action_name.rstrip('/')}/_action/"
        node = self._node
        servers = ", ".join(f"{node.count_services(base + name)} {name}"
                            for name in ("send_goal", "cancel_goal", "get_result"))
        publishers = ", ".join(f"{node.count_publishers(base + name)} {name}"
                               for name in ("feedback", "status"))
        return f"servers listed: {servers}; publishers: {publishers}"

    def _server_available(self) -> bool:
        """The action server is listed now, or was within the last ``server_grace_s``."""
        if self._client is None:
            return False
        now = time.monotonic()
        if self._client.server_is_ready():
            self._server_seen = now
            return True
        return self._server_seen is not None and now - self._server_seen <= self.config.server_grace_s

    def execute(self, trajectory: SampledTrajectory) -> None:
        config = self.config
        if self._client is None:
            raise BackendError("ros_ur_driver backend is not connected")
        if not self._client.wait_for_server(timeout_sec=config.server_grace_s):  # at once if listed
            self._fail(MotionResult(MotionOutcome.LOST,
                                    f"action server {config.action_name} is not available"))
        with self._lock:
            self._goal_handle, self._result = None, None
            self._active, self._stop_requested = True, False
            self._tracking_error = 0.0
            self._time = ScaledTime()
        goal = make_goal(trajectory, config.path_tolerance, config.goal_tolerance,
                         config.goal_time_tolerance_s)
        answered, abandoned = threading.Event(), threading.Event()

        def on_response(done) -> None:
            answered.set()
            late = done.result()
            if abandoned.is_set() and late is not None and late.accepted:
                late.cancel_goal_async()  # accepted after we gave up: never let it run

        future = self._client.send_goal_async(goal, feedback_callback=self._on_feedback)
        future.add_done_callback(on_response)
        if not answered.wait(config.goal_response_timeout_s):
            abandoned.set()
            if future.done():  # answered between the time-out and the flag
                on_response(future)
            self._fail(MotionResult(MotionOutcome.LOST, f"no goal response from "
                                    f"{config.action_name} within "
                                    f"{config.goal_response_timeout_s} s"))
        handle = future.result()
        if handle is None or not handle.accepted:
            self._fail(MotionResult(MotionOutcome.REJECTED,
                                    f"{config.action_name} rejected the trajectory"))
        with self._lock:
            self._goal_handle = handle
            self._time.start(time.monotonic())
            cancel = self._stop_requested
        handle.get_result_async().add_done_callback(lambda f, h=handle: self._on_result(h, f))
        if cancel:  # a stop arrived while the goal was being accepted
            handle.cancel_goal_async()

    def _fail(self, result: MotionResult):
        with self._lock:
            self._active, self._result = False, result
        self._node.get_logger().error(f"trajectory not started: {result}")
        raise MotionFailed(result)

    def _on_feedback(self, msg) -> None:
        try:
            error = float(feedback_error(msg.feedback, UR_JOINTS).max())
        except ValueError as problem:
            self.last_error = f"bad feedback: {problem}"
            return
        with self._lock:
            self._tracking_error = max(self._tracking_error, error)

    def _on_result(self, handle, future) -> None:
        response = future.result()
        if response is None:
            result = MotionResult(MotionOutcome.LOST, "no result from the action server")
        else:
            result = result_from_action(response.status, response.result.error_code,
                                        response.result.error_string)
        with self._lock:
            if handle is not self._goal_handle:
                return  # a superseded goal
            if not result.succeeded and self.config.program_running_topic \
                    and self._program_running is False and \
                    result.outcome is not MotionOutcome.CANCELED:
                result = MotionResult(MotionOutcome.PROGRAM_STOPPED, result.message or
                                      "the robot program stopped during the motion")
            self._advance_time()
            self._active, self._result, self._goal_handle = False, result, None
            tracking = self._tracking_error
        text = f"trajectory {result} (largest tracking error {tracking:.4f} rad)"
        if result.succeeded:  # one call site per severity: rclpy refuses a site that changes it
            self._node.get_logger().info(text)
        else:
            self._node.get_logger().error(text)

    def stop(self) -> None:
        with self._lock:
            self._stop_requested = True
            handle = self._goal_handle if self._active else None
        if handle is not None:
            handle.cancel_goal_async()

    def close(self) -> None:
        """Cancel the running goal and destroy the action client. rclpy's
        ``Node.destroy_node`` does not destroy action clients: left alive, the client keeps
        the node, its DDS participant and its endpoints in the ROS graph until garbage
        collection."""
        self.stop()
        client, self._client = self._client, None
        if client is not None:
            client.destroy()
