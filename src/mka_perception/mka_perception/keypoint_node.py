"""keypoint_node: RGB-D frames + a task string -> three role-ordered 3D keypoints.

Subscribes colour, aligned depth and camera_info (RealSense topics, reliable QoS) and keeps
the last ``buffer_duration_s`` of each stream for pairing by stamp (the freshest complete
pair is used; no backlog is ever processed). Frames with an invalid stamp, or stamped more
than ``max_future_stamp_s`` ahead of the node clock, are dropped. Each ``/mka/task`` message
(or, with ``continuous``, each new pair at most ``max_rate_hz``) runs
:class:`~mka_perception.pipeline.KeypointPredictor` on the freshest pair; a task that
arrives before a complete fresh pair waits for one up to ``task_timeout_s``. CameraInfo is
checked against ``camera_info.*`` limits and the keypoints against the ``working_volume.*``
box (robot base frame). Results: ``/mka/keypoints`` (PoseArray, roles in contract order,
header = colour stamp + output frame), with ``far_side.enabled`` the same keypoints followed
by their far-side points on ``/mka/keypoints/with_far_side`` (6 poses, same header), a debug
overlay, markers and ``/diagnostics`` with per-stage timings and the roles that have a
far-side point (``far_side_estimated``); every status also carries ``newest_pair_stamp_ns``, the
colour stamp (integer ns) of the newest complete pair a task would use now, so a supervisor
can tell which frames the node holds before it sends a task. Any failure is a diagnostic and
no keypoints; the node keeps running.
"""
from __future__ import annotations

import sys
import time
from dataclasses import dataclass
from typing import Any, Callable

import numpy as np
from geometry_msgs.msg import PoseArray
from rclpy.executors import MultiThreadedExecutor
from rclpy.node import Node
from sensor_msgs.msg import CameraInfo, Image
from std_msgs.msg import String
from visualization_msgs.msg import Marker, MarkerArray

from mka_msgs_py.camera_info import CameraInfoLimits, intrinsics_from_camera_info
from mka_msgs_py.contract import (CAMERA_INFO_TOPIC, COLOR_TOPIC, DEPTH_TOPIC, KEYPOINTS_DEBUG_TOPIC,
                                  KEYPOINTS_TOPIC, KEYPOINTS_WITH_FAR_SIDE_TOPIC, MARKERS_TOPIC,
                                  TASK_TOPIC)
from mka_msgs_py.diagnostics import ERROR, OK, WARN
from mka_msgs_py.images import image_to_numpy, numpy_to_image, to_rgb
from mka_msgs_py.node_tools import (DiagnosticsReporter, age_s, camera_qos, declare_config,
                                    run_node_main)
from mka_msgs_py.pairing import FramePair, StampPairer
from mka_msgs_py.poses import (keypoints_to_pose_array, keypoints_with_far_side_to_pose_array,
                               transform_points)
from mka_msgs_py.stamps import stamp_to_ns, stamp_to_sec
from mka_msgs_py.tasks import Task

from .errors import PerceptionError
from .geometry.far_side import FarSideConfig
from .geometry.lifting import LiftingConfig
from .geometry.working_volume import WorkingVolume
from .masks.depth_masks import DepthMaskConfig
from .masks.sam_masks import SamMaskConfig
from .overlay import ROLE_COLOURS, draw_prediction
from .pipeline import KeypointPredictor, Prediction, PredictorConfig


@dataclass
class KeypointNodeConfig:
    """Topics, pairing and triggering.

    pair_tolerance_s: max colour/depth(/info) stamp difference, seconds.
    info_any_stamp: use the newest camera_info whatever its stamp (latched drivers).
    max_frame_age_s: a pair older than this (node clock) is stale; 0 disables the check.
    max_future_stamp_s: frames stamped more than this ahead of the node clock are refused, s.
    buffer_duration_s: each stream keeps the frames of this last stretch of time for
        pairing, seconds (by stamp, relative to the stream's newest frame).
    buffer_max_messages: memory bound per stream, whatever their stamps.
    qos_depth: subscription queue depth of the camera topics.
    task_timeout_s: a task that finds no complete fresh pair waits this long for one before
        it is answered with a diagnostic, seconds (0 = answer at once).
    continuous: also predict on every new pair, at most ``max_rate_hz``, with the last task.
    """

    color_topic: str = COLOR_TOPIC
    depth_topic: str = DEPTH_TOPIC
    camera_info_topic: str = CAMERA_INFO_TOPIC
    task_topic: str = TASK_TOPIC
    keypoints_topic: str = KEYPOINTS_TOPIC
    keypoints_with_far_side_topic: str = KEYPOINTS_WITH_FAR_SIDE_TOPIC
    debug_image_topic: str = KEYPOINTS_DEBUG_TOPIC
    markers_topic: str = MARKERS_TOPIC
    pair_tolerance_s: float = 0.02
    info_any_stamp: bool = False
    max_frame_age_s: float = 2.0
    max_future_stamp_s: float = 0.05
    buffer_duration_s: float = 0.5
    buffer_max_messages: int = 64
    qos_depth: int = 5
    task_timeout_s: float = 1.0
    continuous: bool = False
    max_rate_hz: float = 1.0

    def __post_init__(self) -> None:
        for name in ("pair_tolerance_s", "max_frame_age_s", "max_future_stamp_s",
                     "buffer_duration_s", "task_timeout_s"):
            if not getattr(self, name) >= 0.0:
                raise ValueError(f"{name} must be >= 0, got {getattr(self, name)}")
        if not self.max_rate_hz > 0.0:
            raise ValueError(f"max_rate_hz must be > 0, got {self.max_rate_hz}")
        if self.qos_depth < 1 or self.buffer_max_messages < 1:
            raise ValueError(f"qos_depth and buffer_max_messages must be >= 1, got "
                             f"{self.qos_depth} and {self.buffer_max_messages}")


@dataclass(frozen=True)
class PendingTask:
    """A task waiting for a complete fresh pair until ``deadline`` (``time.monotonic``, s)."""

    task: Task
    deadline: float


class KeypointNode(Node):
    def __init__(self, **kwargs: Any) -> None:
        super().__init__("keypoint_node", **kwargs)
        self.params = declare_config(self, KeypointNodeConfig)
        predictor_config = declare_config(self, PredictorConfig)
        self.camera_info_limits = declare_config(self, CameraInfoLimits, "camera_info.")
        self.working_volume = declare_config(self, WorkingVolume, "working_volume.")
        self.diagnostics = DiagnosticsReporter(self)
        self.predictor = KeypointPredictor(
            predictor_config, depth_masks=declare_config(self, DepthMaskConfig, "depth_masks."),
            sam=declare_config(self, SamMaskConfig, "sam."),
            lifting=declare_config(self, LiftingConfig, "lifting."),
            far_side=declare_config(self, FarSideConfig, "far_side."))
        p = self.params
        self.pairer = StampPairer(p.pair_tolerance_s, p.buffer_duration_s, p.info_any_stamp,
                                  p.buffer_max_messages)
        qos = camera_qos(depth=p.qos_depth)
        self.create_subscription(Image, p.color_topic, self._on_color, qos)
        self.create_subscription(Image, p.depth_topic, self._on_depth, qos)
        self.create_subscription(CameraInfo, p.camera_info_topic, self._on_info, qos)
        self.create_subscription(String, p.task_topic, self._on_task, 10)
        self.keypoints_pub = self.create_publisher(PoseArray, p.keypoints_topic, 10)
        self.far_side_pub = (self.create_publisher(PoseArray, p.keypoints_with_far_side_topic, 10)
                             if self.predictor.far_side_estimator.config.enabled else None)
        self.debug_pub = self.create_publisher(Image, p.debug_image_topic, 2)
        self.markers_pub = self.create_publisher(MarkerArray, p.markers_topic, 2)
        self.task: Task | None = None
        self.pending: PendingTask | None = None
        self.last_stamp: float | None = None
        self.create_timer(min(0.1, max(p.task_timeout_s, 0.01)), self._on_pending_timer)
        if p.continuous:
            self.create_timer(1.0 / p.max_rate_hz, self._on_continuous_timer)
        self.diagnostics.report(OK, "ready: waiting for frames and a task")

    def _on_color(self, msg: Image) -> None:
        self._add_frame("color", self.pairer.add_color, msg)

    def _on_depth(self, msg: Image) -> None:
        self._add_frame("depth", self.pairer.add_depth, msg)

    def _on_info(self, msg: CameraInfo) -> None:
        self._add_frame("camera_info", self.pairer.add_info, msg)

    def _add_frame(self, stream: str, add: Callable[[float, Any], None], msg: Any) -> None:
        """Buffer a frame whose stamp is usable, then answer a waiting task if it can be."""
        try:
            problem = self._stamp_problem(msg.header.stamp)
            condition = f"{stream}_stamps"
            if problem:
                self.diagnostics.set_condition(condition, WARN, f"dropping {stream} frames: "
                                               f"{problem}")
                return
            self.diagnostics.clear_condition(condition)
            add(stamp_to_sec(msg.header.stamp), msg)
            newest = self.pairer.latest()
            if newest is not None:
                self.diagnostics.set_state("newest_pair_stamp_ns",
                                           stamp_to_ns(newest.color.msg.header.stamp))
            if self.pending is not None:
                self._answer_pending(final=False)
        except Exception as error:  # a node never dies on a message
            self.diagnostics.report_exception(f"{stream} frame", error)

    def _stamp_problem(self, stamp: Any) -> str:
        """Why a frame with ``stamp`` cannot be used ("" when it can)."""
        try:
            age = age_s(self, stamp)
        except ValueError as error:
            return str(error)
        if age < -self.params.max_future_stamp_s:
            return (f"stamped {-age:.3f} s in the future (max_future_stamp_s "
                    f"{self.params.max_future_stamp_s})")
        return ""

    def _on_task(self, msg: String) -> None:
        try:
            task, _ = self.predictor.parse(msg.data)
        except (PerceptionError, ValueError) as error:
            self.diagnostics.report(ERROR, f"task {msg.data!r}: {error}", {"task": msg.data})
            return
        except Exception as error:  # a node never dies on a message
            self.diagnostics.report_exception(f"task {msg.data!r}", error, {"task": msg.data})
            return
        self.task = task
        self.pending = PendingTask(task, time.monotonic() + self.params.task_timeout_s)
        self._answer_pending(final=self.params.task_timeout_s == 0.0)

    def _on_pending_timer(self) -> None:
        if self.pending is not None and time.monotonic() >= self.pending.deadline:
            self._answer_pending(final=True)

    def _on_continuous_timer(self) -> None:
        pair = self.pairer.latest()
        if self.task is not None and pair is not None and pair.stamp != self.last_stamp:
            fresh, _ = self._fresh_pair()
            if fresh is not None:
                self._run(self.task, fresh)

    def _answer_pending(self, final: bool) -> None:
        """Run the waiting task on a complete fresh pair; with ``final``, report why there
        is none and drop the task."""
        pending = self.pending
        if pending is None:
            return
        pair, problem = self._fresh_pair()
        if pair is None:
            if final:
                self.pending = None
                self.diagnostics.report(WARN, f"task {pending.task.name}: {problem}",
                                        {"task": pending.task.name,
                                         "missing": ", ".join(self.pairer.missing()),
                                         "task_timeout_s": self.params.task_timeout_s,
                                         **{f"buffered_{k}": v
                                            for k, v in self.pairer.sizes().items()}})
            return
        self.pending = None
        self._run(pending.task, pair)

    def _fresh_pair(self) -> tuple[FramePair | None, str]:
        """The freshest complete pair, or ``None`` and why there is none."""
        pair = self.pairer.latest()
        if pair is None:
            missing = self.pairer.missing()
            return None, ("no frames yet: missing " + ", ".join(missing) if missing
                          else "no colour/depth/camera_info triple within "
                               f"{self.params.pair_tolerance_s} s")
        problem = self._stamp_problem(pair.color.msg.header.stamp)
        if problem:
            return None, f"newest pair unusable: {problem}"
        age = age_s(self, pair.color.msg.header.stamp)
        if self.params.max_frame_age_s > 0 and age > self.params.max_frame_age_s:
            return None, (f"frames are stale: newest pair is {age:.2f} s old "
                          f"(max_frame_age_s {self.params.max_frame_age_s})")
        return pair, ""

    def _run(self, task: Task, pair: FramePair) -> None:
        self.last_stamp = pair.stamp
        try:
            rgb = to_rgb(image_to_numpy(pair.color.msg), pair.color.msg.encoding)
            depth = image_to_numpy(pair.depth.msg)
            intrinsics = intrinsics_from_camera_info(pair.info.msg, self.camera_info_limits)
            prediction = self.predictor.predict(rgb, depth, intrinsics, task).require_valid()
            estimated = prediction.has_far_side
            self.working_volume.check(
                transform_points(self.predictor.calibration.base_from_camera,
                                 np.vstack([prediction.points_camera,
                                            prediction.far_points_camera[estimated]])),
                prediction.roles + tuple(f"{role} far side" for role, ok
                                         in zip(prediction.roles, estimated) if ok))
            self._publish(prediction, pair, rgb)
        except (PerceptionError, ValueError) as error:
            self.diagnostics.report(ERROR, f"task {task.name!r}: {error}",
                                    {"task": task.name, "stamp": pair.stamp})
        except Exception as error:  # a node never dies on a message
            self.diagnostics.report_exception(f"task {task.name!r}", error,
                                              {"task": task.name, "stamp": pair.stamp})

    def _publish(self, prediction: Prediction, pair: FramePair, rgb) -> None:
        header = pair.color.msg.header
        self.keypoints_pub.publish(keypoints_to_pose_array(prediction.points, prediction.frame_id,
                                                           header.stamp))
        if self.far_side_pub is not None:
            self.far_side_pub.publish(keypoints_with_far_side_to_pose_array(
                prediction.points, prediction.far_points, prediction.frame_id, header.stamp))
        overlay = numpy_to_image(draw_prediction(rgb, prediction), "rgb8", header)
        self.debug_pub.publish(overlay)
        self.markers_pub.publish(self._markers(prediction, header.stamp))
        values: dict[str, Any] = {f"time_{k}_s": v for k, v in prediction.timings_s.items()}
        values.update({f"score_{role}": float(s) for role, s in zip(prediction.roles,
                                                                    prediction.scores)})
        values["task"] = prediction.task.name
        values["far_side_estimated"] = ", ".join(
            role for role, ok in zip(prediction.roles, prediction.has_far_side) if ok)
        self.diagnostics.report(OK, f"{prediction.task.name}: keypoints published in "
                                    f"{prediction.timings_s['total']:.3f} s", values)

    def _markers(self, prediction: Prediction, stamp) -> MarkerArray:
        markers = MarkerArray()
        for index, (point, role, colour) in enumerate(zip(prediction.points, prediction.roles,
                                                          ROLE_COLOURS)):
            marker = Marker()
            marker.header.frame_id, marker.header.stamp = prediction.frame_id, stamp
            marker.ns, marker.id, marker.type, marker.action = "mka_keypoints", index, Marker.SPHERE, Marker.ADD
            marker.pose.position.x, marker.pose.position.y, marker.pose.position.z = map(float, point)
            marker.pose.orientation.w = 1.0
            marker.scale.x = marker.scale.y = marker.scale.z = 0.02
            marker.color.r, marker.color.g, marker.color.b = (c / 255.0 for c in colour)
            marker.color.a = 1.0
            marker.text = role
            markers.markers.append(marker)
        return markers


def main(args: list[str] | None = None) -> int:
    # two threads: the node's callbacks stay serialised (one callback group), while the
    # diagnostics repeat keeps going during a long inference
    return run_node_main(KeypointNode, "keypoint_node", args,
                         executor_type=lambda: MultiThreadedExecutor(num_threads=2))


if __name__ == "__main__":
    sys.exit(main())
