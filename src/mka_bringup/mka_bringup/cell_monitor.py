"""Follows one task through the cell and says when it is over, and how it ended.

Pure core (no rclpy): ``cell.py`` feeds it decoded messages — keypoints, grasp poses,
the planned trajectory, hand commands, joint states and every node's diagnostics — and
reads back a :class:`TaskOutcome`. A task is over when a node reports a failure for it,
when the driver planned without executing (disarmed or dry run), or when the driver's
grasp sequence reaches a terminal phase.

Every node's reports are read as structured status, never as log text. keypoint_node's and
grasp_node's count only when their ``task`` key names this task (the sentence, or its
normalised ``<affordance>_<tool>`` name); the level says failure or success, and the
``time_*_s`` / ``rms_residual_m`` / ``far_side_roles`` keys carry the figures. The driver's:
the ``request`` key (:class:`~mka_ur5_inspire.arm.grasp_request.RequestState`) and the
``phase`` key (:class:`~mka_ur5_inspire.arm.grasp_sequence.Phase`) of the reports whose
``request_stamp_ns`` is this task's (the stamp of its wrist pose), so a report about an
earlier task, or one republished while idle, never decides this one.

Each run ends with a :class:`RunResult`: completed, planned only, refused by a shipped
limit (grasp_node's structured ``reason`` names a plausibility or degeneracy check of
``config/grasp.yaml``, or the driver's ``refusal`` key says a safety limit of
``config/driver.yaml`` refused the pose), missed (the driver's failed sequence says
``cause: physical``: the robot ran the grasp and the world did not follow), or failed
(anything else: no keypoints, a dropped request, a driver that was not ready or busy, a
sequence failed for another cause, a timeout). Keypoints stamped before the run's
``min_stamp_ns`` (the first stamp of the camera frame the run was meant for) fail it.

In the MuJoCo cell (sim_cell_node) a run that moved the robot also gets the simulated
cell's :class:`~mka_sim.judgement.Judgement`: whether the tool was lifted and held and the functional
part pressed. It describes the grasp; it does not change the run's result (a completed run
that did not lift the tool is a result, not a failure of the software).
"""
from __future__ import annotations

import enum
import time
from dataclasses import dataclass, field
from typing import Mapping, Optional, Sequence

import numpy as np

from mka_msgs_py.diagnostics import WARN
from mka_msgs_py.tasks import parse_task
from mka_grasp.errors import KeypointError
from mka_sim.judgement import Judgement
from mka_ur5_inspire.arm.grasp_request import Refusal, RequestState
from mka_ur5_inspire.arm.grasp_sequence import FailureCause, Phase

TERMINAL_PHASES = (Phase.DONE, Phase.STOPPED, Phase.FAILED)
MOTION_PHASES = frozenset(phase.value for phase in (
    Phase.PRESHAPING, Phase.APPROACHING, Phase.DESCENDING, Phase.CLOSING, Phase.LIFTING,
    Phase.DONE))
"""Phases in which the robot was commanded to move (the hand starts open, so opening it
commands nothing new)."""

LIMIT_REASONS = frozenset({KeypointError.CONTACT_SPAN, KeypointError.TRIANGLE_ANGLE,
                           KeypointError.BELOW_TABLE, KeypointError.COINCIDENT,
                           KeypointError.COLLINEAR, KeypointError.RESIDUAL})
"""grasp_node rejection reasons that are its shipped keypoint limits (plausibility ranges,
degenerate triangles, the optional residual gate): a refusal with a stated reason."""


class RunResult(str, enum.Enum):
    """How one run (a task on one camera frame) ended."""

    RUNNING = "running"
    COMPLETED = "completed"  # the grasp sequence ended holding the tool
    PLANNED = "planned"      # the driver planned and did not execute (disarmed, dry run)
    REFUSED = "refused"      # a shipped keypoint or safety limit refused it, with the reason
    MISSED = "missed"        # the robot ran the grasp and the world did not follow: an arm leg
                             # blocked off its path or short of its goal, fingers stalled
    FAILED = "failed"        # anything else: the chain did not do its job

    @property
    def acceptable(self) -> bool:
        """The cell did what it is specified to do (the exit status rule): a grasp that
        moved and missed is a result, not a failure of the software."""
        return self in (RunResult.COMPLETED, RunResult.PLANNED, RunResult.REFUSED,
                        RunResult.MISSED)


@dataclass
class TaskOutcome:
    """What the cell did for one task. Poses are 4x4 in ``base_frame``; times in seconds."""

    task: str
    sent_at: float
    frame: Optional[int] = None
    finished: bool = False
    result: RunResult = RunResult.RUNNING
    summary: str = "running"
    keypoints: Optional[np.ndarray] = None
    keypoints_frame: str = ""
    keypoints_stamp_ns: Optional[int] = None
    overlay_file: str = ""
    wrist: Optional[np.ndarray] = None
    pregrasp: Optional[np.ndarray] = None
    hand_command: Optional[list[int]] = None
    plan_duration_s: Optional[float] = None
    trajectory_goal: Optional[np.ndarray] = None
    final_joints: Optional[np.ndarray] = None
    rms_residual_m: Optional[float] = None
    far_side_roles: Optional[tuple[str, ...]] = None
    perception_timings_s: dict[str, float] = field(default_factory=dict)
    stage_latency_s: dict[str, float] = field(default_factory=dict)
    driver_phases: list[str] = field(default_factory=list)
    errors: list[str] = field(default_factory=list)
    judgement: Optional[Judgement] = None

    @property
    def moved(self) -> bool:
        """The driver's sequence commanded a motion of the arm or the hand."""
        return any(phase in MOTION_PHASES for phase in self.driver_phases)

    @property
    def success(self) -> bool:
        """The grasp chain did its job: completed, or planned where the driver may not move."""
        return self.result in (RunResult.COMPLETED, RunResult.PLANNED)

    @property
    def goal_error_rad(self) -> Optional[float]:
        """Largest |final measured joint - planned goal| (rad), once both are known."""
        if self.trajectory_goal is None or self.final_joints is None:
            return None
        return float(np.max(np.abs(self.final_joints - self.trajectory_goal)))


class TaskMonitor:
    """Accumulates the events of one task into a :class:`TaskOutcome`.

    ``node_names`` maps roles (``perception``, ``grasp``, ``driver``) to the fully
    qualified node names used in ``/diagnostics``. ``frame`` is the recorded camera frame
    the run is for (``None``: a live stream); keypoints stamped before ``min_stamp_ns``
    (integer ns) come from an earlier frame and fail the run.
    """

    def __init__(self, task: str, node_names: Mapping[str, str], clock=time.monotonic,
                 frame: Optional[int] = None, min_stamp_ns: int = 0) -> None:
        self._clock = clock
        self._roles = {name: role for role, name in node_names.items()}
        self._min_stamp_ns = int(min_stamp_ns)
        self.outcome = TaskOutcome(task=task, sent_at=clock(), frame=frame)
        try:
            self._task_names = {task, parse_task(task).name}
        except ValueError:  # an unknown task: the nodes report it under its sentence
            self._task_names = {task}
        self._request_stamp_ns: Optional[int] = None

    def _mark(self, stage: str) -> None:
        self.outcome.stage_latency_s.setdefault(stage, self._clock() - self.outcome.sent_at)

    def _finish(self, result: RunResult, summary: str) -> None:
        if not self.outcome.finished:
            self.outcome.finished, self.outcome.result = True, result
            self.outcome.summary = summary
            self._mark("finished")

    def on_keypoints(self, points: np.ndarray, frame_id: str, stamp_ns: int) -> None:
        """Keypoints in ``frame_id``, stamped ``stamp_ns`` (their colour frame's stamp)."""
        self.outcome.keypoints, self.outcome.keypoints_frame = np.asarray(points), frame_id
        self.outcome.keypoints_stamp_ns = int(stamp_ns)
        self._mark("keypoints")
        if stamp_ns < self._min_stamp_ns:
            self.outcome.errors.append(
                f"keypoints stamped {stamp_ns} ns come from a frame older than this run's "
                f"frame {self.outcome.frame} (served from {self._min_stamp_ns} ns)")
            self._finish(RunResult.FAILED, "keypoints from the wrong camera frame")

    def not_sent(self, reason: str) -> None:
        """The run could not start (its camera frame never reached perception)."""
        self.outcome.errors.append(reason)
        self._finish(RunResult.FAILED, "not sent")

    def on_pose(self, kind: str, matrix: np.ndarray, stamp_ns: int) -> None:
        """``kind`` is ``wrist`` or ``pregrasp``; ``stamp_ns`` the header stamp (the grasp
        request's stamp, integer nanoseconds)."""
        setattr(self.outcome, kind, np.asarray(matrix))
        if kind == "wrist":
            self._request_stamp_ns = int(stamp_ns)
        self._mark(kind)

    def on_hand_command(self, values: Sequence[float]) -> None:
        self.outcome.hand_command = [int(v) for v in values]

    def on_trajectory(self, duration_s: float, goal: Sequence[float]) -> None:
        self.outcome.plan_duration_s, self.outcome.trajectory_goal = duration_s, np.asarray(goal)
        self._mark("trajectory")

    def on_joint_state(self, positions: Sequence[float]) -> None:
        self.outcome.final_joints = np.asarray(positions, dtype=float)

    def on_diagnostic(self, node: str, level: int, message: str,
                      values: Mapping[str, str]) -> None:
        role = self._roles.get(node)
        if role is None or self.outcome.finished:
            return
        if role == "perception":
            self._on_perception(level, message, values)
        elif role == "grasp":
            self._on_grasp(level, message, values)
        elif role == "driver":
            self._on_driver(level, message, values)

    def _on_perception(self, level: int, message: str, values: Mapping[str, str]) -> None:
        if values.get("task") not in self._task_names:
            return  # readiness, frame conditions, an earlier task
        if level >= WARN:
            self.outcome.errors.append(f"perception: {message}")
            self._finish(RunResult.FAILED, "perception failed")
            return
        timings = {key[len("time_"):-len("_s")]: float(value) for key, value in values.items()
                   if key.startswith("time_") and key.endswith("_s")}
        if timings:
            self.outcome.perception_timings_s = timings

    def _on_grasp(self, level: int, message: str, values: Mapping[str, str]) -> None:
        if values.get("task") not in self._task_names:
            return
        if "rms_residual_m" in values:
            self.outcome.rms_residual_m = float(values["rms_residual_m"])
        if "far_side_roles" in values:
            self.outcome.far_side_roles = tuple(filter(None, values["far_side_roles"].split(", ")))
        if level >= WARN and self.outcome.keypoints is not None:
            self.outcome.errors.append(f"grasp: {message}")
            if values.get("reason") in LIMIT_REASONS:
                self._finish(RunResult.REFUSED, f"keypoints refused by grasp_node "
                                                f"({values['reason']})")
            else:
                self._finish(RunResult.FAILED, "grasp planning failed")

    def _on_driver(self, level: int, message: str, values: Mapping[str, str]) -> None:
        if self._request_stamp_ns is None or values.get("request_stamp_ns") != str(
                self._request_stamp_ns):
            return  # not about this task's request
        request = values.get("request")
        if request == RequestState.DROPPED.value:
            self.outcome.errors.append(f"driver: {message}")
            self._finish(RunResult.FAILED, "driver dropped the grasp request")
        elif request == RequestState.REFUSED.value:
            self.outcome.errors.append(f"driver: {message}")
            if values.get("refusal") == Refusal.LIMIT.value:
                self._finish(RunResult.REFUSED, "driver refused the grasp (a safety limit)")
            else:
                self._finish(RunResult.FAILED, "driver refused the grasp")
        elif request == RequestState.PLANNED.value:
            self._finish(RunResult.PLANNED, f"planned only ({values.get('reason', '?')}, not executing)")
        elif request is None and values.get("phase") in {p.value for p in Phase}:
            self._on_phase(Phase(values["phase"]), message, values.get("cause"))

    def _on_phase(self, phase: Phase, message: str, cause: Optional[str]) -> None:
        if phase is Phase.IDLE:
            return
        if phase.value not in self.outcome.driver_phases:
            self.outcome.driver_phases.append(phase.value)
        if phase is Phase.DONE:
            self._finish(RunResult.COMPLETED, "sequence completed: hand closed, arm lifted")
        elif phase is Phase.FAILED and cause == FailureCause.PHYSICAL.value:
            self.outcome.errors.append(f"driver: {message}")
            self._finish(RunResult.MISSED, "the grasp missed: the world did not follow the "
                                           "commanded motion")
        elif phase in TERMINAL_PHASES:
            self.outcome.errors.append(f"driver: {message}")
            self._finish(RunResult.FAILED, f"grasp sequence {phase.value}")

    def timeout(self) -> None:
        self.outcome.errors.append("timed out waiting for the cell")
        self._finish(RunResult.FAILED, "timed out")
