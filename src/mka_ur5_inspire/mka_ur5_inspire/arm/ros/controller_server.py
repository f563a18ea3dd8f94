"""The UR ROS 2 driver's interface over a :class:`~mka_ur5_inspire.arm.scaled_controller.ScaledController`.

What the UR driver offers a client, served from any joint plant: a
``control_msgs/action/FollowJointTrajectory`` server on ``action_name`` with the
scaled_joint_trajectory_controller's behaviour (speed scaling, path and goal tolerances,
goals that start away from the measured joints rejected, cancel holds position, a new goal
replaces the running one), ``/joint_states`` every control cycle, the speed scaling
(std_msgs/Float64) and whether the robot program runs (std_msgs/Bool, transient local).
Every acceptance, rejection and result goes to /diagnostics (with the goal id).

:class:`ControllerServer` is a part of a node, not a node: fake_arm_node puts it over a
kinematic plant, the MuJoCo cell's sim_cell_node over the simulated arm's servos, so the
two differ only in their plant. The owning node calls :meth:`ControllerServer.cycle`
from its control timer and routes its set-parameters callback through
:meth:`ControllerServer.apply_inputs`. One re-entrant lock, shared with the node,
serialises the control cycle, the goal callbacks and the run-time inputs, so a goal is
finished exactly once.
"""
from __future__ import annotations

import threading
import time
from dataclasses import dataclass
from typing import Callable, Mapping

import numpy as np
from control_msgs.action import FollowJointTrajectory
from rclpy.action import ActionServer, CancelResponse, GoalResponse
from rclpy.node import Node
from rclpy.task import Future
from sensor_msgs.msg import JointState
from std_msgs.msg import Bool, Float64

from mka_msgs_py.contract import (FOLLOW_JOINT_TRAJECTORY_ACTION, JOINT_STATES_TOPIC,
                                  PROGRAM_RUNNING_TOPIC, SPEED_SCALING_TOPIC)
from mka_msgs_py.diagnostics import ERROR, OK, WARN
from mka_msgs_py.node_tools import DiagnosticsReporter
from mka_msgs_py.stamps import stamp_to_sec

from ..motion_result import MotionOutcome, MotionResult
from ..scaled_controller import ControllerDefaults, ControllerStep, ScaledController
from ..trajectory_checks import TrajectoryRejected
from .follow_joint_trajectory import OUTCOME_CODES, goal_time_tolerance_s, goal_tolerances
from .messages import (duration_to_seconds, make_joint_state, msg_to_trajectory,
                       seconds_to_duration)
from .ur_driver_backend import PROGRAM_RUNNING_QOS


@dataclass(frozen=True)
class ControllerServerConfig:
    """``action_name``, ``joint_states_topic``, ``speed_scaling_topic``,
    ``program_running_topic``: the driver's interface. ``publish_rate_hz``: control and
    joint state rate (125 UR5). ``status_rate_hz``: speed scaling and action feedback rate.
    ``start_tolerance``: max |first point - measured| accepted, rad.
    ``path_tolerance`` / ``goal_tolerance``: rad, where a goal gives 0;
    ``goal_time_tolerance_s``: s, where a goal gives 0 (0 = no limit).
    ``speed_scaling`` (0..1, the pendant's speed slider) and ``robot_program_running``
    (false aborts the running goal and rejects new ones, like stopping External Control):
    run-time inputs, applied when set."""

    action_name: str = FOLLOW_JOINT_TRAJECTORY_ACTION
    joint_states_topic: str = JOINT_STATES_TOPIC
    speed_scaling_topic: str = SPEED_SCALING_TOPIC
    program_running_topic: str = PROGRAM_RUNNING_TOPIC
    publish_rate_hz: float = 125.0
    status_rate_hz: float = 25.0
    start_tolerance: float = 0.05
    path_tolerance: float = 0.2
    goal_tolerance: float = 0.1
    goal_time_tolerance_s: float = 0.0
    speed_scaling: float = 1.0
    robot_program_running: bool = True

    @property
    def defaults(self) -> ControllerDefaults:
        return ControllerDefaults(self.start_tolerance, self.path_tolerance,
                                  self.goal_tolerance, self.goal_time_tolerance_s)


LIVE_INPUTS = ("speed_scaling", "robot_program_running")
"""The run-time inputs of :class:`ControllerServerConfig` (every other field is read-only)."""


class _RunningGoal:
    """The goal being executed and the future (its result) its execute callback awaits."""

    def __init__(self, handle) -> None:
        self.handle = handle
        self.done: Future = Future()
        self.goal_id = goal_key(handle).hex()


def goal_key(handle) -> bytes:
    return bytes(handle.goal_id.uuid)


GoalListener = Callable[[str, Mapping[str, object]], None]
"""Told ``("started", values)`` when a goal starts and ``("finished", values)`` when it ends."""


class ControllerServer:
    """FollowJointTrajectory goals -> ScaledController -> JointState, results, diagnostics.

    ``refuse_goals``: returns why goals are refused now (a replaying fake arm), or None.
    ``on_goal_event``: see :data:`GoalListener`. Both are called under ``lock``.
    ``clock``: the controller's time in seconds — wall time for fake_arm_node, the
    simulated time for the MuJoCo cell (a slow simulation then slows its trajectories
    down instead of falling behind them); :meth:`cycle` is given the same clock's time.
    """

    def __init__(self, node: Node, config: ControllerServerConfig, controller: ScaledController,
                 diagnostics: DiagnosticsReporter, lock: threading.RLock,
                 refuse_goals: Callable[[], str | None] = lambda: None,
                 on_goal_event: GoalListener = lambda event, values: None,
                 clock: Callable[[], float] = time.monotonic) -> None:
        self.node, self.config, self.controller = node, config, controller
        self._clock = clock
        self.diagnostics, self.lock = diagnostics, lock
        self._refuse_goals, self._on_goal_event = refuse_goals, on_goal_event
        self.joint_names = controller.joint_names
        self._running: _RunningGoal | None = None
        self._results: dict[bytes, Future] = {}
        self._joints = node.create_publisher(JointState, config.joint_states_topic, 50)
        self._scaling = node.create_publisher(Float64, config.speed_scaling_topic, 10)
        self._program = node.create_publisher(Bool, config.program_running_topic,
                                              PROGRAM_RUNNING_QOS)
        self.speed_scaling = 1.0
        self.program_running = bool(config.robot_program_running)
        self.apply_inputs({"speed_scaling": config.speed_scaling})
        self._program.publish(Bool(data=self.program_running))
        self._server = ActionServer(node, FollowJointTrajectory, config.action_name,
                                    execute_callback=self._execute,
                                    goal_callback=self._on_goal,
                                    handle_accepted_callback=self._on_accepted,
                                    cancel_callback=lambda handle: CancelResponse.ACCEPT)
        self._status_every = max(1, round(config.publish_rate_hz / config.status_rate_hz))
        self._ticks = 0

    # --- run-time inputs -----------------------------------------------------------------

    def apply_inputs(self, values: Mapping[str, object]) -> None:
        """Apply the :data:`LIVE_INPUTS` named in ``values`` (the others stay); raises
        ValueError, changing nothing, for a bad value. Call under ``lock``."""
        scaling = values.get("speed_scaling", self.speed_scaling)
        program_running = values.get("robot_program_running", self.program_running)
        if not (isinstance(scaling, (int, float)) and not isinstance(scaling, bool)
                and 0.0 <= scaling <= 1.0):
            raise ValueError(f"speed_scaling must be in 0..1, got {scaling!r}")
        if not isinstance(program_running, bool):
            raise ValueError(f"robot_program_running must be a bool, got {program_running!r}")
        self.speed_scaling = float(scaling)
        if self.program_running and not program_running:
            self.abort("robot program stopped")
        changed = self.program_running != program_running
        self.program_running = program_running
        if changed:
            self._program.publish(Bool(data=self.program_running))

    def abort(self, message: str) -> None:
        """End the running goal ABORTED with ``message`` (the arm holds); no-op when idle."""
        if self._running is not None:
            self._finish(self.controller.abort(message))

    def reset(self, positions) -> None:
        """The arm was put at ``positions`` (rad) by something else than a goal: the
        running goal ends ABORTED and the controller holds there."""
        result = self.controller.reset(positions)
        if result is not None:
            self._finish(result)

    # --- action server -------------------------------------------------------------------

    def _reject(self, reason: str) -> GoalResponse:
        self.diagnostics.report(ERROR, f"goal rejected: {reason}")
        return GoalResponse.REJECT

    def _on_goal(self, goal: FollowJointTrajectory.Goal) -> GoalResponse:
        with self.lock:
            return self._check_goal(goal)

    def _check_goal(self, goal: FollowJointTrajectory.Goal) -> GoalResponse:
        refusal = self._refuse_goals()
        if refusal:
            return self._reject(refusal)
        if not self.program_running:
            return self._reject("robot program is not running")
        stamp = goal.trajectory.header.stamp
        if stamp.sec or stamp.nanosec:
            points = goal.trajectory.points
            end = stamp_to_sec(stamp) + (duration_to_seconds(points[-1].time_from_start)
                                         if points else 0.0)
            if end < self.node.get_clock().now().nanoseconds * 1e-9:
                return self._reject("trajectory ends in the past (old header timestamp)")
        try:
            self._validated(goal)
        except (TrajectoryRejected, ValueError) as error:
            return self._reject(str(error))
        except Exception as error:  # a node never dies on a message
            self.diagnostics.log_traceback(error)
            return self._reject(f"unexpected {type(error).__name__}: {error}")
        return GoalResponse.ACCEPT

    def _validated(self, goal: FollowJointTrajectory.Goal):
        start = dict(zip(self.joint_names, self.controller.measured()))
        trajectory = self.controller.validate(msg_to_trajectory(goal.trajectory, start))
        tolerances = self.controller.tolerances(goal_tolerances(goal.path_tolerance),
                                                goal_tolerances(goal.goal_tolerance),
                                                goal_time_tolerance_s(goal))
        return trajectory, tolerances

    def _on_accepted(self, handle) -> None:
        with self.lock:
            self._start(handle)

    def _start(self, handle) -> None:
        if self._running is not None:
            self._finish(self.controller.abort("replaced by a new goal"))
        try:  # checked in _on_goal; the arm may have moved since (a world reset)
            trajectory, tolerances = self._validated(handle.request)
        except (TrajectoryRejected, ValueError) as error:
            self._begin(handle)
            self._finish(MotionResult(MotionOutcome.INVALID_GOAL, str(error)))
            return
        self.controller.start(trajectory, tolerances, self._clock())
        self._begin(handle)
        values = {"goal": self._running.goal_id, "points": len(trajectory.times),
                  "duration_s": round(trajectory.duration, 3),
                  "speed_scaling": self.speed_scaling}
        self.diagnostics.report(OK, "goal accepted, executing", values)
        self._on_goal_event("started", values)

    def _begin(self, handle) -> None:
        self._running = _RunningGoal(handle)
        self._results[goal_key(handle)] = self._running.done
        handle.execute()

    async def _execute(self, handle) -> FollowJointTrajectory.Result:
        result: MotionResult = await self._results[goal_key(handle)]
        del self._results[goal_key(handle)]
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
        values = {"goal": running.goal_id, "outcome": result.outcome.value}
        self.diagnostics.report(level, f"goal {result}", values)
        self._on_goal_event("finished", values)
        running.done.set_result(result)

    def destroy(self) -> None:
        """Destroy the action server. rclpy's ``Node.destroy_node`` does not destroy action
        servers: left alive, the server (which answers no more goals) stays listed in the
        ROS graph, with the node and its DDS participant, until garbage collection, and a
        client of the next server on that name sees two."""
        with self.lock:
            self._server.destroy()

    # --- control cycle -------------------------------------------------------------------

    def cycle(self, now: float, joints_override: tuple[np.ndarray, np.ndarray] | None = None
              ) -> ControllerStep:
        """One control cycle at time ``now`` (s, the ``clock``'s): cancel requests, the controller step,
        feedback and speed scaling every ``status_rate_hz``, and the joint state — the
        measured one, or ``joints_override`` (positions, velocities; a replayed recording).
        Call under ``lock``."""
        running = self._running
        if running is not None and running.handle.is_cancel_requested:
            self._finish(self.controller.cancel())
        step = self.controller.step(now, self.speed_scaling)
        if step.result is not None:
            self._finish(step.result)
        self._ticks += 1
        if self._ticks % self._status_every == 0:
            self._scaling.publish(Float64(data=self.speed_scaling))
            if self._running is not None and step.time_from_start_s is not None:
                self._running.handle.publish_feedback(self._feedback(step))
        positions, velocities = joints_override or (step.positions, step.velocities)
        stamp = self.node.get_clock().now().to_msg()
        self._joints.publish(make_joint_state(self.joint_names, positions, velocities, stamp))
        return step

    def _feedback(self, step: ControllerStep) -> FollowJointTrajectory.Feedback:
        feedback = FollowJointTrajectory.Feedback(joint_names=list(self.joint_names))
        feedback.header.stamp = self.node.get_clock().now().to_msg()
        feedback.desired.positions = step.desired.tolist()
        feedback.actual.positions = step.positions.tolist()
        feedback.actual.velocities = step.velocities.tolist()
        feedback.error.positions = (step.positions - step.desired).tolist()
        feedback.desired.time_from_start = seconds_to_duration(step.time_from_start_s)
        return feedback
