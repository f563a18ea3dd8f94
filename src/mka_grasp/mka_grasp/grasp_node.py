"""grasp_node: object keypoints + task -> flange targets and hand gestures (KGT).

Thin adapter over :class:`mka_grasp.planner.GraspPlanner`; see ``docs/grasp.md`` for
topics and parameters (``config/grasp.yaml``).
"""
from __future__ import annotations

import sys
from dataclasses import dataclass
from typing import Optional

import numpy as np
from geometry_msgs.msg import PoseArray, PoseStamped
from rclpy.node import Node
from sensor_msgs.msg import JointState
from std_msgs.msg import String
from visualization_msgs.msg import MarkerArray

from mka_msgs_py import contract
from mka_msgs_py.diagnostics import ERROR, OK, WARN
from mka_msgs_py.node_tools import (DiagnosticsReporter, age_s, declare_config, run_node_main,
                                    task_qos)
from mka_msgs_py.poses import (make_pose_stamped, pose_array_to_keypoints,
                               pose_array_to_keypoints_with_far_side)
from mka_msgs_py.tasks import Task

from .calibration_check import TriangleLimits
from .errors import GestureError, KeypointError
from .far_side_choice import FarSideChoiceConfig
from .fit import FitConfig
from .grasp_messages import hand_joint_state, triangle_markers
from .keypoint_frames import check_fresh
from .planner import GraspPlan, GraspPlanner
from .plausibility import PlausibilityLimits
from .wrist_target import ApproachConfig


@dataclass
class GraspNodeConfig:
    """grasp_node's topics, files and timing (the KGT settings are the ``far_side.``,
    ``fit.``, ``plausibility.``, ``approach.`` and ``hand_triangle.`` parameter groups; with
    ``far_side.enabled`` the node plans from ``far_side.keypoints_topic`` instead of
    ``keypoints_topic``).

    ``calibration_file`` / ``gestures_file``: YAML paths, or names in the config folder.
    ``contact_calibration_file``: optional overlay (path or config name) holding only
    ``contact_offsets``, replacing the calibration file's for the grasp types it lists;
    empty = none.
    ``base_frame`` / ``camera_frame``: frame ids of the calibration's base and camera
    frames; empty = as named in the calibration file. Outputs are in ``base_frame``.
    ``keypoint_timeout_s``: keypoints whose stamp differs from the node clock by more
    than this (s) are rejected as stale.
    ``marker_line_width_m``: line width (m) of the triangle markers.
    """

    calibration_file: str = "cell_calibration.yaml"
    gestures_file: str = "gestures.yaml"
    contact_calibration_file: str = ""
    keypoints_topic: str = contract.KEYPOINTS_TOPIC
    task_topic: str = contract.TASK_TOPIC
    wrist_pose_topic: str = contract.WRIST_POSE_TOPIC
    pregrasp_pose_topic: str = contract.PREGRASP_POSE_TOPIC
    hand_command_topic: str = contract.HAND_COMMAND_TOPIC
    hand_preshape_topic: str = "/mka/grasp/hand_preshape"
    markers_topic: str = "/mka/grasp/markers"
    diagnostics_topic: str = contract.DIAGNOSTICS_TOPIC
    base_frame: str = ""
    camera_frame: str = ""
    keypoint_timeout_s: float = 3.0
    marker_line_width_m: float = 0.005


class GraspNode(Node):
    """Plans a grasp for every keypoint message once a task is known."""

    def __init__(self, **kwargs) -> None:
        super().__init__("grasp_node", **kwargs)
        self.config = declare_config(self, GraspNodeConfig)
        self.planner = GraspPlanner.from_files(
            self.config.calibration_file, self.config.gestures_file,
            fit=declare_config(self, FitConfig, prefix="fit."),
            approach=declare_config(self, ApproachConfig, prefix="approach."),
            base_frame=self.config.base_frame, camera_frame=self.config.camera_frame,
            limits=declare_config(self, TriangleLimits, prefix="hand_triangle."),
            contact_calibration_file=self.config.contact_calibration_file,
            plausibility=declare_config(self, PlausibilityLimits, prefix="plausibility."))
        self.task: Optional[Task] = None
        self.plans = self.rejected = 0
        self.diagnostics = DiagnosticsReporter(self, self.config.diagnostics_topic)
        publish = self.create_publisher
        self._wrist = publish(PoseStamped, self.config.wrist_pose_topic, 10)
        self._pregrasp = publish(PoseStamped, self.config.pregrasp_pose_topic, 10)
        self._closed = publish(JointState, self.config.hand_command_topic, 10)
        self._preshape = publish(JointState, self.config.hand_preshape_topic, 10)
        self._markers = publish(MarkerArray, self.config.markers_topic, 10)
        self.create_subscription(String, self.config.task_topic, self._on_task, task_qos())
        self.far_side = declare_config(self, FarSideChoiceConfig, prefix="far_side.")
        self.keypoints_topic = (self.far_side.keypoints_topic if self.far_side.enabled
                                else self.config.keypoints_topic)
        self.create_subscription(PoseArray, self.keypoints_topic, self._on_keypoints, 10)
        self.diagnostics.report(WARN, "waiting for a task", self._counts())

    def _counts(self) -> dict:
        return {"task": self.task.name if self.task else "", "plans": self.plans,
                "rejected": self.rejected, "keypoints_topic": self.keypoints_topic}

    def _on_task(self, msg: String) -> None:
        try:
            task = self.planner.gestures.parse(msg.data)
            gesture = self.planner.gestures.for_task(task)
        except GestureError as error:
            self.task = None
            self.diagnostics.report(ERROR, f"task rejected: {error}",
                                    {**self._counts(), "reason": "unknown_task"})
            return
        self.task = task
        self.diagnostics.report(OK, f"task {task.name}: grasp type {gesture.grasp_type} "
                                    f"({gesture.name}), functional finger {gesture.finger}",
                                self._counts())

    def _on_keypoints(self, msg: PoseArray) -> None:
        if self.task is None:
            self._reject("no task received yet", "no_task", WARN)
            return
        try:
            age = age_s(self, msg.header.stamp)
            check_fresh(age, self.config.keypoint_timeout_s)
            points, far_side_roles = self._read_keypoints(msg, self.task)
            plan = self.planner.plan(points, msg.header.frame_id, self.task)
        except ValueError as error:
            reason = getattr(error, "reason", "invalid_keypoints")
            self._reject(str(error), reason, WARN if reason == KeypointError.STALE else ERROR)
            return
        except Exception as error:  # a node never crashes on a message
            self.diagnostics.log_traceback(error)
            self._reject(f"{type(error).__name__}: {error}", "internal_error", ERROR)
            return
        self._publish(plan, msg.header.stamp)
        self.plans += 1
        self.diagnostics.report(OK, f"planned {plan.task} ({plan.adjustment.value}; keypoints "
                                    f"{plan.rms_residual * 1e3:.1f} mm RMS from the calibrated "
                                    f"contact triangle)", {
            **self._counts(), "grasp_type": plan.gesture.grasp_type,
            "finger": plan.gesture.finger, "adjustment": plan.adjustment.value,
            "far_side_roles": ", ".join(far_side_roles),
            "rms_residual_m": plan.rms_residual,
            "max_point_residual_m": float(plan.residuals.max()),
            "keypoints_frame": msg.header.frame_id, "keypoints_age_s": age})

    def _read_keypoints(self, msg: PoseArray, task: Task) -> tuple[np.ndarray, tuple[str, ...]]:
        """The keypoints to plan from and the roles that took their far-side point."""
        if not self.far_side.enabled:
            return pose_array_to_keypoints(msg), ()
        choice = self.planner.choose_far_side(*pose_array_to_keypoints_with_far_side(msg), task)
        return choice.points, choice.far_side_roles

    def _reject(self, message: str, reason: str, level: int) -> None:
        self.rejected += 1
        self.diagnostics.report(level, f"keypoints rejected: {message}",
                                {**self._counts(), "reason": reason})

    def _publish(self, plan: GraspPlan, stamp) -> None:
        frame = plan.frame_id
        self._preshape.publish(hand_joint_state(plan.gesture.preshape, stamp))
        self._closed.publish(hand_joint_state(plan.gesture.closed, stamp))
        self._pregrasp.publish(make_pose_stamped(plan.pregrasp, frame, stamp))
        self._markers.publish(triangle_markers(plan.object_points, plan.adjusted_points, frame,
                                               stamp, self.config.marker_line_width_m))
        self._wrist.publish(make_pose_stamped(plan.wrist, frame, stamp))


def main(args: Optional[list[str]] = None) -> int:
    return run_node_main(GraspNode, "grasp_node", args)


if __name__ == "__main__":
    sys.exit(main())
