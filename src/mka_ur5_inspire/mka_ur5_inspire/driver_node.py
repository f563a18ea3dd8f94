"""driver_node: plans and (when armed) executes the grasp on the UR5 with the Inspire hand.

Subscribes the pre-grasp and wrist (flange) targets (geometry_msgs/PoseStamped in
``base_frame``), the closed hand gesture and the pre-shape (sensor_msgs/JointState,
HAND_ACTUATORS, 0..1000; the hand is driven when ``hand.enabled``, with the
HandConfig fields as ``hand.<field>``) and, through the ``ros_ur_driver`` backend,
``/joint_states``. The parts of one grasp request share one exact stamp
(:mod:`~mka_ur5_inspire.arm.grasp_request`, rules ``request.<field>``): one invalid,
missing, late, stale or future-stamped part drops the whole request with a diagnostic. A
complete request is planned at once and the plan published on ``~/planned_trajectory``.

It is executed only when armed (``~/enable_motion``, std_srvs/SetBool; disarmed at
start) and ``dry_run`` is false. Arming checks the arm (``ArmBackend.ready()`` and a
fresh joint state) and the hand, and fails with the reason. ``~/stop`` (std_srvs/Trigger),
a disarm, SIGINT/SIGTERM (:meth:`DriverNode.halt`), a failed grasp or a lost arm or hand
(checked every ``health_period_s`` and on every state error) halts arm and hand and
disarms; motion then needs a fresh enable. The node's state on /diagnostics is its worst
standing condition: OK only while nothing is wrong. Planning, checks and sequencing live
in ``arm/``.
"""
from __future__ import annotations

import sys
import threading
import traceback
from dataclasses import dataclass

from geometry_msgs.msg import PoseStamped
from rclpy.node import Node
from sensor_msgs.msg import JointState
from std_srvs.srv import SetBool, Trigger
from trajectory_msgs.msg import JointTrajectory

from mka_msgs_py.contract import (BASE_FRAME, HAND_COMMAND_TOPIC, PREGRASP_POSE_TOPIC, UR_JOINTS,
                                  WRIST_POSE_TOPIC)
from mka_msgs_py.diagnostics import ERROR, OK, WARN
from mka_msgs_py.node_tools import (DiagnosticsReporter, declare_config, declare_typed,
                                    run_node_main)
from mka_msgs_py.poses import pose_to_matrix
from mka_msgs_py.stamps import stamp_to_ns

from .arm.backend import BackendError, backend_class
from .arm.grasp_request import (GraspRequest, GraspRequestAssembler, RequestConfig,
                                Refusal, RequestDropped, RequestState)
from .arm.grasp_sequence import GraspSequence, Phase, SequenceConfig, SequenceError
from .arm.ik import IkConfig, IkError, Ur5Ik
from .arm.limits import ArmLimits, WorkspaceBox
from .arm.planner import GraspPlanner, PlannerConfig
from .arm.robot_model import RobotModelConfig, Ur5Model
from .arm.ros.messages import trajectory_to_msg
from .arm.trajectory_checks import TrajectoryRejected
from .hand.commands import command_from_arrays

ROS_BACKEND = "ros_ur_driver"
POSE_NAMES = {"pregrasp": "pre-grasp pose", "wrist": "wrist pose"}
GESTURE_NAMES = {"close": "hand close gesture", "preshape": "hand preshape gesture"}


@dataclass(frozen=True)
class DriverConfig:
    """Topics, backend and safety switches of driver_node.

    ``backend``: ``ros_ur_driver`` | ``sim`` | ``rtde`` (or any registered name); its own
    parameters are ``<backend>.<field>``. ``motion_enabled``: arm once, at the first
    passing health check (keep false; the check is the one ``~/enable_motion`` runs, and
    after any disarm only the service arms again). ``dry_run``:
    plan and publish only, never execute. ``base_frame``: required header frame of the
    targets. ``health_period_s``: how often arm and hand health is checked, s (a lost
    arm or hand disarms).
    """

    backend: str = ROS_BACKEND
    motion_enabled: bool = False
    dry_run: bool = False
    pregrasp_topic: str = PREGRASP_POSE_TOPIC
    wrist_pose_topic: str = WRIST_POSE_TOPIC
    hand_command_topic: str = HAND_COMMAND_TOPIC
    hand_preshape_topic: str = "/mka/grasp/hand_preshape"
    planned_trajectory_topic: str = "~/planned_trajectory"
    base_frame: str = BASE_FRAME
    health_period_s: float = 0.2


class DriverNode(Node):
    """Thin adapter: messages/services -> GraspPlanner + GraspSequence; results -> topics."""

    def __init__(self, **kwargs) -> None:
        super().__init__("driver_node", **kwargs)
        self.config = declare_config(self, DriverConfig)
        if not self.config.health_period_s > 0.0:
            raise ValueError(f"health_period_s must be > 0 s, got {self.config.health_period_s}")
        self.diagnostics = DiagnosticsReporter(self, hardware_id=f"ur5:{self.config.backend}")
        model = Ur5Model(declare_config(self, RobotModelConfig, prefix="model."))
        limits = declare_config(self, ArmLimits, prefix="limits.")
        self.planner = GraspPlanner(model, limits, declare_config(self, WorkspaceBox, "workspace."),
                                    declare_config(self, PlannerConfig, "planner."),
                                    Ur5Ik(model, limits, declare_config(self, IkConfig, "ik.")))
        self.sequence_config = declare_config(self, SequenceConfig, prefix="sequence.")
        self.armed = False
        self._lock = threading.RLock()
        """Serialises arming against starting a grasp (never taken by :meth:`halt`);
        re-entrant so that a request handled inside another (a test hook) is refused as
        busy instead of dead-locking."""
        self._worker: threading.Thread | None = None
        self._active_stamp_ns: int | None = None
        """Stamp of the request the grasp sequence runs (its phases carry it)."""
        self._problem: str | None = None
        """The standing health problem (None = healthy); it raises every report to ERROR."""
        self._arm_when_ready = bool(self.config.motion_enabled)
        """``motion_enabled``: arm at the first passing health check (once)."""
        self.backend = self._make_backend()
        self.hand_enabled = declare_typed(self, "hand.enabled", True)
        self.hand = self._open_hand() if self.hand_enabled else None
        self.requests = GraspRequestAssembler(declare_config(self, RequestConfig, "request."),
                                              need_gestures=self.hand_enabled)
        self.sequence = GraspSequence(self.backend, self.hand, UR_JOINTS, self.sequence_config,
                                      on_phase=self._on_phase, on_exception=self._log_exception)
        self._planned = self.create_publisher(JointTrajectory,
                                              self.config.planned_trajectory_topic, 10)
        for part, topic in (("pregrasp", self.config.pregrasp_topic),
                            ("wrist", self.config.wrist_pose_topic)):
            self.create_subscription(PoseStamped, topic,
                                     lambda msg, part=part: self._on_part(part, msg), 10)
        for part, topic in (("close", self.config.hand_command_topic),
                            ("preshape", self.config.hand_preshape_topic)):
            self.create_subscription(JointState, topic,
                                     lambda msg, part=part: self._on_part(part, msg), 10)
        self.create_service(SetBool, "~/enable_motion", self._on_enable)
        self.create_service(Trigger, "~/stop", self._on_stop)
        self.create_timer(self.config.health_period_s, self._on_health_timer)
        self._problem = self._health_problem()
        self._arm_if_wanted()
        self._report(OK, self._ready_message())

    # --- set-up -------------------------------------------------------------------------
    def _make_backend(self):
        name = self.config.backend
        cls = backend_class(name)
        backend_config = declare_config(self, cls.Config, prefix=f"{name}.")
        backend = cls(backend_config, node=self) if name == ROS_BACKEND else cls(backend_config)
        try:
            backend.connect()
        except BackendError as error:
            self.diagnostics.report(ERROR, f"backend {name} not connected: {error}")
        return backend

    def _open_hand(self):
        from .hand.factory import HandConfig, open_hand

        hand_config = declare_config(self, HandConfig, prefix="hand.")
        try:
            return open_hand(hand_config)
        except Exception as error:  # the node must come up and report, whatever the bus says
            self._log_exception(error)
            self.diagnostics.report(ERROR, f"hand not available ({hand_config.transport}): {error}")
            return None

    # --- health and reports -------------------------------------------------------------
    def _health_problem(self) -> str | None:
        """Why the cell cannot move now (arm, its state, the hand), or None."""
        try:
            reason = self.backend.ready()
            if reason is None:
                self.sequence.fresh_state()
        except (BackendError, SequenceError) as error:
            reason = str(error)
        except Exception as error:  # a backend bug is a health problem, not a crash
            self._log_exception(error)
            reason = f"{type(error).__name__}: {error}"
        if reason is not None:
            return f"arm not ready: {reason}"
        if self.hand_enabled:
            if self.hand is None:
                return "hand enabled but not connected"
            if not self.sequence.busy:  # while a grasp runs, the sequence watches the hand
                hand_reason = self.hand.ready()
                if hand_reason is not None:
                    return f"hand not ready: {hand_reason}"
        return None

    def _ready_message(self) -> str:
        state = "ARMED" if self.armed else "disarmed"
        return state if self._problem is not None else f"ready, {state}"

    def _arm_if_wanted(self) -> None:
        """Arm for ``motion_enabled`` once the arm and the hand are first ready."""
        if self._arm_when_ready and self._problem is None and self._arm() is None:
            self._arm_when_ready = False
            self._report(WARN, "motion armed (motion_enabled)")

    def _report(self, level: int, message: str, **values: object) -> None:
        """Report an event without hiding a standing problem: while one stands, the level
        is at least ERROR and the message says what it is."""
        if self._problem is not None:
            level = max(level, ERROR)
            message = f"{message} | not ready: {self._problem}"
        self.diagnostics.report(level, message, self._status(**values))

    def _status(self, **values) -> dict:
        active = {} if self._active_stamp_ns is None else {"request_stamp_ns": self._active_stamp_ns}
        return {"armed": self.armed, "dry_run": self.config.dry_run,
                "backend": self.config.backend, "phase": self.sequence.phase.value,
                **active, **values}

    def _report_request(self, level: int, message: str, state: RequestState, stamp: int,
                        **values: object) -> None:
        """Report what happened to the request stamped ``stamp`` (structured: the
        ``request`` and ``request_stamp_ns`` keys)."""
        self._report(level, message, request=state.value, request_stamp_ns=stamp, **values)

    def _log_exception(self, error: BaseException) -> None:
        self.get_logger().debug("".join(traceback.format_exception(error)))

    def _on_health_timer(self) -> None:
        try:
            for dropped in self.requests.expire(self._now_s()):
                self._report_request(ERROR, str(dropped), RequestState.DROPPED, dropped.stamp_ns)
            problem = self._health_problem()
            if problem is not None and self.armed:
                self._problem = problem
                self._disarm(f"disarmed: {problem}")
            elif problem != self._problem:
                self._problem = problem
                self._report(OK, self._ready_message())
            self._arm_if_wanted()
        except Exception as error:  # the watchdog itself must never stop
            self._log_exception(error)
            self.diagnostics.report(ERROR, f"health check failed: {type(error).__name__}: {error}")

    # --- arming and stopping ------------------------------------------------------------
    def _arm(self) -> str | None:
        """Arm after a fresh health check; returns why not, or None when armed."""
        with self._lock:
            self._problem = self._health_problem()
            if self._problem is not None:
                return self._problem
            try:
                self.sequence.rearm()
            except SequenceError as error:
                return str(error)
            self.armed = True
            if self.sequence.stopped:  # a halt came in between: it wins
                self.armed = False
                return "stopped while arming"
        return None

    def _disarm(self, message: str) -> None:
        errors = self.halt()
        self._report(WARN, "; ".join([message, *errors]))

    def halt(self) -> list[str]:
        """Disarm and halt arm and hand now; safe from a signal handler (takes no lock).
        Returns the errors of halting (empty when both halted)."""
        self.armed = False
        self._arm_when_ready = False
        return self.sequence.stop()

    def _on_enable(self, request: SetBool.Request, response: SetBool.Response):
        if request.data:
            reason = self._arm()
            response.success = reason is None
            response.message = "armed" if reason is None else f"cannot arm: {reason}"
            self._report(WARN if reason is None else ERROR, f"motion {response.message}")
        else:
            self._disarm("motion disarmed")
            response.success, response.message = True, "disarmed"
        return response

    def _on_stop(self, request: Trigger.Request, response: Trigger.Response):
        self._disarm("stopped and disarmed")
        response.success, response.message = True, "stopped and disarmed"
        return response

    def _on_phase(self, phase: Phase, message: str, values) -> None:
        if phase is Phase.FAILED:
            errors = self.halt()
            self._report(ERROR, "; ".join([f"{phase.value}: {message}; disarmed", *errors]),
                         **values)
        else:
            self._report(WARN if phase is Phase.STOPPED else OK, f"{phase.value}: {message}",
                         **values)

    # --- requests -----------------------------------------------------------------------
    def _now_s(self) -> float:
        return self.get_clock().now().nanoseconds * 1e-9

    def _on_part(self, part: str, msg) -> None:
        """Any message on a request topic; never raises."""
        try:
            self._take_part(part, msg)
        except Exception as error:  # a node never dies on a message
            self._log_exception(error)
            self._report(ERROR, f"{part} message refused: {type(error).__name__}: {error}")

    def _take_part(self, part: str, msg) -> None:
        try:
            stamp = stamp_to_ns(msg.header.stamp)
        except ValueError as error:
            self._report(ERROR, f"{part} refused: {error}")
            return
        now = self._now_s()
        try:
            try:
                value = self._parse(part, msg)
            except ValueError as error:
                self.requests.reject(part, stamp, str(error), now)
            request = self.requests.add(part, stamp, value, now)
        except RequestDropped as dropped:
            self._report_request(ERROR, str(dropped), RequestState.DROPPED, dropped.stamp_ns)
            return
        if request is not None:
            self._execute(request)
        elif part == "wrist" and self.requests.missing(stamp):
            self._report_request(OK, f"wrist pose received, waiting for "
                                     f"{', '.join(self.requests.missing(stamp))} with its stamp",
                                 RequestState.WAITING, stamp)

    def _parse(self, part: str, msg):
        """The 4x4 target of a pose part or the six values of a gesture; ``ValueError``."""
        if part in POSE_NAMES:
            what = POSE_NAMES[part]
            if msg.header.frame_id != self.config.base_frame:
                raise ValueError(f"{what} in frame {msg.header.frame_id!r}, expected "
                                 f"{self.config.base_frame!r}")
            try:
                return pose_to_matrix(msg.pose)
            except ValueError as error:
                raise ValueError(f"bad {what}: {error}") from None
        try:
            return command_from_arrays(msg.name, msg.position).angles
        except ValueError as error:
            raise ValueError(f"bad {GESTURE_NAMES[part]}: {error}") from None

    def _execute(self, request: GraspRequest) -> None:
        """Plan a complete request, publish the plan, and run it when armed."""
        stamp = request.stamp_ns

        def refused(level: int, message: str, why: Refusal) -> None:
            self._report_request(level, message, RequestState.REFUSED, stamp,
                                 refusal=why.value)

        with self._lock:
            if self.sequence.busy:
                refused(WARN, "grasp running: new request refused", Refusal.BUSY)
                return
            try:
                state = self.sequence.fresh_state()
                plan = self.planner.plan_grasp(state.positions, request.pregrasp, request.wrist)
            except (BackendError, SequenceError) as error:
                errors = []
                if self.armed:
                    self._problem = f"arm not ready: {error}"
                    errors = ["disarmed", *self.halt()]
                refused(ERROR, "; ".join([f"grasp refused: {error}", *errors]),
                        Refusal.NOT_READY)
                return
            except (IkError, TrajectoryRejected, ValueError) as error:
                refused(ERROR, f"grasp refused: {error}", Refusal.LIMIT)
                return
            self._planned.publish(trajectory_to_msg(plan.combined(), self.config.base_frame))
            summary = {"duration_s": round(sum(s.duration for s in plan.segments), 3)}
            if self.config.dry_run or not self.armed:
                reason = "dry run" if self.config.dry_run else "disarmed"
                self._report_request(OK, f"planned ({reason}, not executing)",
                                     RequestState.PLANNED, stamp, reason=reason, **summary)
                return
            if self.hand_enabled and self.hand is None:
                refused(ERROR, "grasp refused: hand enabled but not connected",
                        Refusal.NOT_READY)
                return
            try:
                self.sequence.reserve()
            except SequenceError as error:
                refused(WARN, f"grasp refused: {error}", Refusal.BUSY)
                return
            self._active_stamp_ns = stamp
            self._report_request(OK, "planned, executing", RequestState.EXECUTING, stamp,
                                 **summary)
            self._worker = threading.Thread(
                target=self.sequence.run_reserved, daemon=True, name="grasp-sequence",
                args=(plan, request.preshape, request.close))
            try:
                self._worker.start()
            except RuntimeError as error:
                self.sequence.release()
                refused(ERROR, f"grasp refused: cannot start its thread: {error}",
                        Refusal.INTERNAL)

    def destroy_node(self) -> None:
        if self.context.ok():
            self.halt()
        if self._worker is not None:
            self._worker.join(timeout=2.0)
        if self.hand is not None:
            self.hand.close()
        self.backend.close()  # its ROS entities too: rclpy's destroy_node leaves action clients
        super().destroy_node()


def main(args: list[str] | None = None) -> int:
    # Single-threaded (run_node_main's default): every driver callback is short (planning
    # runs in ms, the grasp runs in its own thread), and rclpy 7.1.6's MultiThreadedExecutor
    # re-queues ready callbacks that have not started yet, which delayed /joint_states past
    # the state timeout (docs/arm.md, "Threading").
    return run_node_main(DriverNode, "driver_node", args)


if __name__ == "__main__":
    sys.exit(main())
