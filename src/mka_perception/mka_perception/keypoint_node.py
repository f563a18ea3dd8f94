"""keypoint_node: RGB-D frames + a task string -> three role-ordered 3D keypoints.

Subscribes colour, aligned depth and camera_info (RealSense topics, reliable QoS), pairs
them by stamp and keeps only bounded buffers (the freshest pair is used; no backlog is
ever processed). Each ``/mka/task`` message (or, with ``continuous``, each new pair at
most ``max_rate_hz``) runs :class:`~mka_perception.pipeline.KeypointPredictor` and
publishes ``/mka/keypoints`` (PoseArray, roles in contract order, header = colour stamp +
output frame), a debug overlay, markers and ``/diagnostics`` with per-stage timings.
Any failure is a diagnostic and no keypoints; the node keeps running.
"""
from __future__ import annotations

import sys
from dataclasses import dataclass
from typing import Any

from geometry_msgs.msg import PoseArray
from rclpy.node import Node
from sensor_msgs.msg import CameraInfo, Image
from std_msgs.msg import String
from visualization_msgs.msg import Marker, MarkerArray

from mka_msgs_py.camera_info import intrinsics_from_camera_info
from mka_msgs_py.contract import (CAMERA_INFO_TOPIC, COLOR_TOPIC, DEPTH_TOPIC, KEYPOINTS_DEBUG_TOPIC,
                                  KEYPOINTS_TOPIC, MARKERS_TOPIC, TASK_TOPIC)
from mka_msgs_py.diagnostics import ERROR, OK, WARN
from mka_msgs_py.images import image_to_numpy, numpy_to_image, to_rgb
from mka_msgs_py.node_tools import (DiagnosticsReporter, age_s, camera_qos, declare_config,
                                    run_node_main, stamp_to_sec)
from mka_msgs_py.pairing import FramePair, StampPairer
from mka_msgs_py.poses import keypoints_to_pose_array

from .errors import PerceptionError
from .geometry.lifting import LiftingConfig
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
    continuous: also predict on every new pair, at most ``max_rate_hz``, with the last task.
    buffer_size: frames kept per stream for pairing.
    """

    color_topic: str = COLOR_TOPIC
    depth_topic: str = DEPTH_TOPIC
    camera_info_topic: str = CAMERA_INFO_TOPIC
    task_topic: str = TASK_TOPIC
    keypoints_topic: str = KEYPOINTS_TOPIC
    debug_image_topic: str = KEYPOINTS_DEBUG_TOPIC
    markers_topic: str = MARKERS_TOPIC
    pair_tolerance_s: float = 0.02
    info_any_stamp: bool = False
    max_frame_age_s: float = 2.0
    buffer_size: int = 4
    continuous: bool = False
    max_rate_hz: float = 1.0


class KeypointNode(Node):
    def __init__(self, **kwargs: Any) -> None:
        super().__init__("keypoint_node", **kwargs)
        self.params = declare_config(self, KeypointNodeConfig)
        predictor_config = declare_config(self, PredictorConfig)
        self.diagnostics = DiagnosticsReporter(self)
        self.predictor = KeypointPredictor(
            predictor_config, depth_masks=declare_config(self, DepthMaskConfig, "depth_masks."),
            sam=declare_config(self, SamMaskConfig, "sam."),
            lifting=declare_config(self, LiftingConfig, "lifting."))
        p = self.params
        self.pairer = StampPairer(p.pair_tolerance_s, p.buffer_size, p.info_any_stamp)
        qos = camera_qos(depth=p.buffer_size)
        self.create_subscription(Image, p.color_topic, self._on_color, qos)
        self.create_subscription(Image, p.depth_topic, self._on_depth, qos)
        self.create_subscription(CameraInfo, p.camera_info_topic, self._on_info, qos)
        self.create_subscription(String, p.task_topic, self._on_task, 10)
        self.keypoints_pub = self.create_publisher(PoseArray, p.keypoints_topic, 10)
        self.debug_pub = self.create_publisher(Image, p.debug_image_topic, 2)
        self.markers_pub = self.create_publisher(MarkerArray, p.markers_topic, 2)
        self.task: str | None = None
        self.last_stamp: float | None = None
        if p.continuous:
            self.create_timer(1.0 / p.max_rate_hz, self._on_timer)
        self.diagnostics.report(OK, "ready: waiting for frames and a task")

    def _on_color(self, msg: Image) -> None:
        self.pairer.add_color(stamp_to_sec(msg.header.stamp), msg)

    def _on_depth(self, msg: Image) -> None:
        self.pairer.add_depth(stamp_to_sec(msg.header.stamp), msg)

    def _on_info(self, msg: CameraInfo) -> None:
        self.pairer.add_info(stamp_to_sec(msg.header.stamp), msg)

    def _on_task(self, msg: String) -> None:
        self.task = msg.data
        self._run(msg.data)

    def _on_timer(self) -> None:
        pair = self.pairer.latest()
        if self.task is not None and pair is not None and pair.stamp != self.last_stamp:
            self._run(self.task)

    def _fresh_pair(self) -> FramePair | None:
        pair = self.pairer.latest()
        if pair is None:
            missing = self.pairer.missing()
            self.diagnostics.report(WARN, "no frames yet: missing " + ", ".join(missing) if missing
                                    else "no colour/depth/camera_info triple within "
                                         f"{self.params.pair_tolerance_s} s")
            return None
        age = age_s(self, pair.color.msg.header.stamp)
        if self.params.max_frame_age_s > 0 and age > self.params.max_frame_age_s:
            self.diagnostics.report(WARN, f"frames are stale: newest pair is {age:.2f} s old "
                                          f"(max_frame_age_s {self.params.max_frame_age_s})")
            return None
        return pair

    def _run(self, task: str) -> None:
        pair = self._fresh_pair()
        if pair is None:
            return
        self.last_stamp = pair.stamp
        try:
            rgb = to_rgb(image_to_numpy(pair.color.msg), pair.color.msg.encoding)
            depth = image_to_numpy(pair.depth.msg)
            intrinsics = intrinsics_from_camera_info(pair.info.msg)
            prediction = self.predictor.predict(rgb, depth, intrinsics, task).require_valid()
        except (PerceptionError, ValueError) as error:
            self.diagnostics.report(ERROR, f"task {task!r}: {error}", {"stamp": pair.stamp})
            return
        except Exception as error:  # a node never dies on a message
            self.diagnostics.report(ERROR, f"task {task!r}: unexpected {type(error).__name__}: "
                                           f"{error}", {"stamp": pair.stamp})
            return
        self._publish(prediction, pair, rgb)

    def _publish(self, prediction: Prediction, pair: FramePair, rgb) -> None:
        header = pair.color.msg.header
        self.keypoints_pub.publish(keypoints_to_pose_array(prediction.points, prediction.frame_id,
                                                           header.stamp))
        overlay = numpy_to_image(draw_prediction(rgb, prediction), "rgb8", header)
        self.debug_pub.publish(overlay)
        self.markers_pub.publish(self._markers(prediction, header.stamp))
        values: dict[str, Any] = {f"time_{k}_s": v for k, v in prediction.timings_s.items()}
        values.update({f"score_{role}": float(s) for role, s in zip(prediction.roles,
                                                                    prediction.scores)})
        values["task"] = prediction.task.name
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
    return run_node_main(KeypointNode, "keypoint_node", args)


if __name__ == "__main__":
    sys.exit(main())
