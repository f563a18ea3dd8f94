"""fake_arm_node: stands in for the UR ROS 2 driver in tests and demos.

Speaks the driver's interface: a ``control_msgs/action/FollowJointTrajectory`` server on
``action_name`` with the scaled_joint_trajectory_controller's behaviour
(:mod:`~mka_ur5_inspire.arm.scaled_controller`: speed scaling, path and goal tolerances,
goals that start away from the measured joints rejected, cancel holds position, a new goal
replaces the running one), ``/joint_states`` at ``publish_rate_hz``, the speed scaling
(std_msgs/Float64) and whether the robot program runs (std_msgs/Bool, transient local).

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

import math
import sys
import threading
import time
from dataclasses import dataclass

import numpy as np
from control_msgs.action import FollowJointTrajectory
from rcl_interfaces.msg import SetParametersResult
from rclpy.action import ActionServer, CancelResponse, GoalResponse
from rclpy.node import Node
from rclpy.task import Future
from sensor_msgs.msg import JointState
from std_msgs.msg import Bool, Float64

from mka_msgs_py.contract import (FOLLOW_JOINT_TRAJECTORY_ACTION, JOINT_STATES_TOPIC,
                                  PROGRAM_RUNNING_TOPIC, SPEED_SCALING_TOPIC, UR_JOINTS)
from mka_msgs_py.diagnostics import ERROR, OK, WARN
from mka_msgs_py.node_tools import DiagnosticsReporter, declare_config, run_node_main

from .arm.joint_state_replay import ReplayError, load_joint_states
from .arm.motion_result import MotionOutcome, MotionResult
from .arm.ros.follow_joint_trajectory import (OUTCOME_CODES, goal_time_tolerance_s,
                                              goal_tolerances)
from .arm.ros.messages import make_joint_state, msg_to_trajectory
from .arm.ros.ur_driver_backend import PROGRAM_RUNNING_QOS
from .arm.scaled_controller import ControllerDefaults, ScaledController
from .arm.sim_backend import HOME_POSITIONS
from .arm.trajectory_checks import TrajectoryRejected


@dataclass(frozen=True)
class FakeArmConfig:
    """``action_name``, ``joint_states_topic``, ``speed_scaling_topic``,
    ``program_running_topic``: the driver's interface. ``publish_rate_hz``: control and
    joint state rate (125 UR5). ``status_rate_hz``: speed scaling and action feedback rate.
    ``initial_positions``: rad, UR_JOINTS order. ``start_tolerance``: max |first point -
    measured| accepted, rad. ``path_tolerance`` / ``goal_tolerance``: rad, where a goal
    gives 0; ``goal_time_tolerance_s``: s, where a goal gives 0 (0 = no limit).
    ``speed_scaling``, ``robot_program_running``, ``disturbance``: run-time inputs (module
    docstring). ``replay_bag``: rosbag2 folder to replay instead of simulating ("" =
    simulate); ``replay_topic``: JointState topic in it; ``replay_loop``: restart at the end."""

    action_name: str = FOLLOW_JOINT_TRAJECTORY_ACTION
    joint_states_topic: str = JOINT_STATES_TOPIC
    speed_scaling_topic: str = SPEED_SCALING_TOPIC
    program_running_topic: str = PROGRAM_RUNNING_TOPIC
    publish_rate_hz: float = 125.0
    status_rate_hz: float = 25.0
    initial_positions: tuple[float, ...] = HOME_POSITIONS
    start_tolerance: float = 0.05
    path_tolerance: float = 0.2
    goal_tolerance: float = 0.1
    goal_time_tolerance_s: float = 0.0
    speed_scaling: float = 1.0
    robot_program_running: bool = True
    disturbance: tuple[float, ...] = (0.0, 0.0, 0.0, 0.0, 0.0, 0.0)
    replay_bag: str = ""
    replay_topic: str = JOINT_STATES_TOPIC
    replay_loop: bool = False


LIVE_PARAMETERS = ("speed_scaling", "robot_program_running", "disturbance")
"""The run-time inputs: applied when set (every other parameter is read-only)."""


class _RunningGoal:
    """The goal being executed and the future (its result) its execute callback awaits."""

    def __init__(self, handle) -> None:
        self.handle = handle
        self.done: Future = Future()
        self.goal_id = _goal_key(handle).hex()


def _goal_key(handle) -> bytes:
    return bytes(handle.goal_id.uuid)


class FakeArmNode(Node):
    """Thin adapter: FollowJointTrajectory goals -> ScaledController -> JointState + results."""

    def __init__(self, **kwargs) -> None:
        super().__init__("fake_arm_node", **kwargs)
        self.config = config = declare_config(self, FakeArmConfig, live=LIVE_PARAMETERS)
        self._lock = threading.RLock()
        """Held by every callback that touches the controller or the running goal."""
        self.diagnostics = DiagnosticsReporter(self, hardware_id="fake_ur5")
        self.controller = ScaledController(UR_JOINTS, config.initial_positions, ControllerDefaults(
            config.start_tolerance, config.path_tolerance, config.goal_tolerance,
            config.goal_time_tolerance_s))
        self._running: _RunningGoal | None = None
        self._results: dict[bytes, Future] = {}
        self._joints = self.create_publisher(JointState, config.joint_states_topic, 50)
        self._scaling = self.create_publisher(Float64, config.speed_scaling_topic, 10)
        self._program = self.create_publisher(Bool, config.program_running_topic,
                                              PROGRAM_RUNNING_QOS)
        self.speed_scaling = 1.0
        self.program_running = bool(config.robot_program_running)
        self._apply_inputs(config.speed_scaling, config.robot_program_running, config.disturbance)
        self._program.publish(Bool(data=self.program_running))
        self.add_on_set_parameters_callback(self._on_set_parameters)
        self.recording = None
        self._replay_start = time.monotonic()
        if config.replay_bag:
            try:
                self.recording = load_joint_states(config.replay_bag, config.replay_topic,
                                                   UR_JOINTS)
            except ReplayError as error:
                self.diagnostics.set_condition("replay", ERROR, f"replay disabled: {error}")
        self._server = ActionServer(self, FollowJointTrajectory, config.action_name,
                                    execute_callback=self._execute,
                                    goal_callback=self._on_goal,
                                    handle_accepted_callback=self._on_accepted,
                                    cancel_callback=lambda handle: CancelResponse.ACCEPT)
        self._status_every = max(1, round(config.publish_rate_hz / config.status_rate_hz))
        self._ticks = 0
        self.create_timer(1.0 / config.publish_rate_hz, self._tick)
        mode = f"replaying {config.replay_bag}" if self.recording else "simulating"
        self.diagnostics.report(OK, f"ready, {mode}")

    # --- run-time inputs -----------------------------------------------------------------

    def _apply_inputs(self, scaling: float, program_running: bool, disturbance) -> None:
        if not (isinstance(scaling, (int, float)) and 0.0 <= scaling <= 1.0):
            raise ValueError(f"speed_scaling must be in 0..1, got {scaling}")
        offsets = np.asarray(disturbance, dtype=float)
        if offsets.shape != (len(UR_JOINTS),) or not np.all(np.isfinite(offsets)):
            raise ValueError(f"disturbance needs {len(UR_JOINTS)} finite values (rad)")
        self.speed_scaling, self.controller.disturbance = float(scaling), offsets
        if self.program_running and not program_running and self._running is not None:
            self._finish(self.controller.abort("robot program stopped"))
        changed = self.program_running != bool(program_running)
        self.program_running = bool(program_running)
        if changed:
            self._program.publish(Bool(data=self.program_running))

    def _on_set_parameters(self, parameters) -> SetParametersResult:
        with self._lock:
            return self._set_inputs(parameters)

    def _set_inputs(self, parameters) -> SetParametersResult:
        values = {"speed_scaling": self.speed_scaling,
                  "robot_program_running": self.program_running,
                  "disturbance": tuple(self.controller.disturbance)}
        for parameter in parameters:
            if parameter.name in values:
                values[parameter.name] = parameter.value
        try:
            self._apply_inputs(values["speed_scaling"], values["robot_program_running"],
                               values["disturbance"])
        except (TypeError, ValueError) as error:
            return SetParametersResult(successful=False, reason=str(error))
        return SetParametersResult(successful=True)

    # --- action server -------------------------------------------------------------------

    def _reject(self, reason: str) -> GoalResponse:
        self.diagnostics.report(ERROR, f"goal rejected: {reason}")
        return GoalResponse.REJECT

    def _on_goal(self, goal: FollowJointTrajectory.Goal) -> GoalResponse:
        with self._lock:
            return self._check_goal(goal)

    def _check_goal(self, goal: FollowJointTrajectory.Goal) -> GoalResponse:
        if self.recording is not None:
            return self._reject("replaying a recording")
        if not self.program_running:
            return self._reject("robot program is not running")
        stamp = goal.trajectory.header.stamp
        if stamp.sec or stamp.nanosec:
            end = stamp.sec + stamp.nanosec * 1e-9 + (
                goal.trajectory.points[-1].time_from_start.sec +
                goal.trajectory.points[-1].time_from_start.nanosec * 1e-9
                if goal.trajectory.points else 0.0)
            if end < self.get_clock().now().nanoseconds * 1e-9:
                return self._reject("trajectory ends in the past (old header timestamp)")
        try:
            start = dict(zip(UR_JOINTS, self.controller.measured()))
            self.controller.validate(msg_to_trajectory(goal.trajectory, start))
            self.controller.tolerances(goal_tolerances(goal.path_tolerance),
                                       goal_tolerances(goal.goal_tolerance),
                                       goal_time_tolerance_s(goal))
        except (TrajectoryRejected, ValueError) as error:
            return self._reject(str(error))
        except Exception as error:  # a node never dies on a message
            self.diagnostics.log_traceback(error)
            return self._reject(f"unexpected {type(error).__name__}: {error}")
        return GoalResponse.ACCEPT

    def _on_accepted(self, handle) -> None:
        with self._lock:
            self._start(handle)

    def _start(self, handle) -> None:
        if self._running is not None:
            self._finish(self.controller.abort("replaced by a new goal"))
        goal = handle.request
        start = dict(zip(UR_JOINTS, self.controller.measured()))
        try:  # checked in _on_goal; the arm has not moved since
            trajectory = self.controller.validate(msg_to_trajectory(goal.trajectory, start))
            tolerances = self.controller.tolerances(goal_tolerances(goal.path_tolerance),
                                                    goal_tolerances(goal.goal_tolerance),
                                                    goal_time_tolerance_s(goal))
        except (TrajectoryRejected, ValueError) as error:
            self._begin(handle)
            self._finish(MotionResult(MotionOutcome.INVALID_GOAL, str(error)))
            return
        self.controller.start(trajectory, tolerances, time.monotonic())
        self._begin(handle)
        self.diagnostics.report(OK, "goal accepted, executing",
                                {"goal": self._running.goal_id,
                                 "points": len(trajectory.times),
                                 "duration_s": round(trajectory.duration, 3),
                                 "speed_scaling": self.speed_scaling})

    def _begin(self, handle) -> None:
        self._running = _RunningGoal(handle)
        self._results[_goal_key(handle)] = self._running.done
        handle.execute()

    async def _execute(self, handle) -> FollowJointTrajectory.Result:
        result: MotionResult = await self._results[_goal_key(handle)]
        del self._results[_goal_key(handle)]
        code = OUTCOME_CODES.get(result.outcome, FollowJointTrajectory.Result.SUCCESSFUL)
        message = FollowJointTrajectory.Result(error_code=code, error_string=result.message)
        if result.outcome is MotionOutcome.SUCCEEDED:
            handle.succeed()
        elif result.outcome is MotionOutcome.CANCELED:
            handle.canceled()
        else:
            handle.abort()
        return message

    def _finish(self, result: MotionResult) -> None:
        running, self._running = self._running, None
        if running is None:
            return
        level = OK if result.succeeded else WARN if result.outcome is MotionOutcome.CANCELED \
            else ERROR
        self.diagnostics.report(level, f"goal {result}", {"goal": running.goal_id})
        running.done.set_result(result)

    def destroy_node(self) -> None:
        """Destroy the action server with the node. rclpy's ``Node.destroy_node`` does not
        destroy action servers: left alive, the server (which answers no more goals) stays
        listed in the ROS graph, with the node and its DDS participant, until garbage
        collection, and a client of the next server on that name sees two."""
        with self._lock:
            self._server.destroy()
        super().destroy_node()

    # --- control cycle -------------------------------------------------------------------

    def _tick(self) -> None:
        with self._lock:
            self._control_cycle()

    def _control_cycle(self) -> None:
        now = time.monotonic()
        running = self._running
        if running is not None and running.handle.is_cancel_requested:
            self._finish(self.controller.cancel())
            running = None
        step = self.controller.step(now, self.speed_scaling)
        if step.result is not None:
            self._finish(step.result)
        self._ticks += 1
        if self._ticks % self._status_every == 0:
            self._scaling.publish(Float64(data=self.speed_scaling))
            if self._running is not None and step.time_from_start_s is not None:
                self._running.handle.publish_feedback(self._feedback(step))
        self._publish_joints(step.positions, step.velocities)

    def _feedback(self, step) -> FollowJointTrajectory.Feedback:
        feedback = FollowJointTrajectory.Feedback(joint_names=list(UR_JOINTS))
        feedback.header.stamp = self.get_clock().now().to_msg()
        feedback.desired.positions = step.desired.tolist()
        feedback.actual.positions = step.positions.tolist()
        feedback.actual.velocities = step.velocities.tolist()
        feedback.error.positions = (step.positions - step.desired).tolist()
        seconds = step.time_from_start_s
        feedback.desired.time_from_start.sec = int(math.floor(seconds))
        feedback.desired.time_from_start.nanosec = int((seconds % 1.0) * 1e9)
        return feedback

    def _publish_joints(self, positions: np.ndarray, velocities: np.ndarray) -> None:
        if self.recording is not None:
            index = self.recording.index_at(time.monotonic() - self._replay_start,
                                            self.config.replay_loop)
            positions, velocities = self.recording.positions[index], self.recording.velocities[index]
        stamp = self.get_clock().now().to_msg()
        self._joints.publish(make_joint_state(UR_JOINTS, positions, velocities, stamp))


def main(args: list[str] | None = None) -> int:
    return run_node_main(FakeArmNode, "fake_arm_node", args)


if __name__ == "__main__":
    sys.exit(main())
