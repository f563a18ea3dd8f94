"""keypoint_node through real rclpy/DDS (installed executable, tiny checkpoint):
a task yields exactly one PoseArray of 3 finite points in the configured frame (and one of
the same points followed by their far-side points); missing
depth and bad tasks give diagnostics only; replayed by fake_camera_node from a recording."""
from __future__ import annotations

import numpy as np
import pytest
from diagnostic_msgs.msg import DiagnosticArray
from geometry_msgs.msg import PoseArray
from sensor_msgs.msg import CameraInfo, Image
from std_msgs.msg import String
from visualization_msgs.msg import MarkerArray

from mka_msgs_py.camera_info import camera_info_from_intrinsics
from mka_msgs_py.contract import (BASE_FRAME, CAMERA_FRAME, CAMERA_INFO_TOPIC, COLOR_TOPIC,
                                  DEPTH_TOPIC, KEYPOINTS_DEBUG_TOPIC, KEYPOINTS_TOPIC,
                                  KEYPOINTS_WITH_FAR_SIDE_TOPIC, MARKERS_TOPIC, TASK_TOPIC)
from mka_msgs_py.diagnostics import ERROR, OK, WARN, RepeatFilter, status_level, status_values
from mka_msgs_py.images import numpy_to_image
from mka_msgs_py.node_tools import camera_qos
from mka_msgs_py.calibration import load_calibration
from mka_msgs_py.poses import pose_array_to_keypoints, pose_array_to_keypoints_with_far_side
from tabletop_scene import TabletopSceneConfig, render_tabletop
from mka_perception.model.checkpoint import save_checkpoint
from perception_models import tiny_model
from ros_harness import ros_harness, run_node, wait_for

pytestmark = pytest.mark.ros
SCENE = render_tabletop(TabletopSceneConfig(width=160, height=120, focal_px=150.0))


@pytest.fixture(scope="module")
def checkpoint(tmp_path_factory):
    return save_checkpoint(tiny_model(merge_radius_px=2.0),
                           tmp_path_factory.mktemp("ck") / "tiny.pt", include_backbone=True)


class Listener:
    def __init__(self, ros):
        self.node = ros.node("keypoint_test_listener")
        self.keypoints, self.diagnostics, self.debug, self.markers = [], [], [], []
        self.with_far_side = []
        self.node.create_subscription(PoseArray, KEYPOINTS_WITH_FAR_SIDE_TOPIC,
                                      self.with_far_side.append, 10)
        self.changes = RepeatFilter()
        self.node.create_subscription(PoseArray, KEYPOINTS_TOPIC, self.keypoints.append, 10)
        self.node.create_subscription(DiagnosticArray, "/diagnostics", self._on_diag, 50)
        self.node.create_subscription(Image, KEYPOINTS_DEBUG_TOPIC, self.debug.append, 10)
        self.node.create_subscription(MarkerArray, MARKERS_TOPIC, self.markers.append, 10)
        self.task = self.node.create_publisher(String, TASK_TOPIC, 10)

    def _on_diag(self, msg):  # state changes only, not the node's 1 Hz repeats
        self.diagnostics.extend(s for s in msg.status
                                if "keypoint_node" in s.name and self.changes.is_new(s))

    def send(self, task: str) -> None:
        self.diagnostics.clear()
        self.task.publish(String(data=task))

    def wait_status(self, level: int, text: str, timeout: float = 30.0) -> bool:
        return wait_for(lambda: any(status_level(s) == level and text in s.message
                                    for s in self.diagnostics), timeout=timeout)

    def wait_ready(self) -> bool:
        """The node has started once it subscribes to the task topic."""
        return wait_for(lambda: self.task.get_subscription_count() > 0, timeout=60.0)


def publish_frame(node, publishers, with_depth=True):
    header_stamp = node.get_clock().now().to_msg()
    color = numpy_to_image(SCENE.rgb[..., ::-1].copy(), "bgr8")     # BGR on the wire
    depth = numpy_to_image(np.nan_to_num(SCENE.depth_m * 1000).round().astype(np.uint16), "16UC1")
    info = camera_info_from_intrinsics(SCENE.intrinsics)
    for msg in (color, depth, info):
        msg.header.stamp, msg.header.frame_id = header_stamp, CAMERA_FRAME
    publishers["color"].publish(color)
    publishers["info"].publish(info)
    if with_depth:
        publishers["depth"].publish(depth)


def test_task_to_keypoints_and_failures_as_diagnostics(checkpoint):
    with ros_harness() as ros:
        listener = Listener(ros)
        camera = ros.node("keypoint_test_camera")
        publishers = {"color": camera.create_publisher(Image, COLOR_TOPIC, camera_qos()),
                      "depth": camera.create_publisher(Image, DEPTH_TOPIC, camera_qos()),
                      "info": camera.create_publisher(CameraInfo, CAMERA_INFO_TOPIC, camera_qos())}
        args = ["--ros-args", "-p", f"checkpoint:={checkpoint}", "-p", f"output_frame:={BASE_FRAME}"]
        with run_node("mka_perception", "keypoint_node", args) as process:
            assert listener.wait_ready(), "keypoint_node did not start"
            assert wait_for(lambda: publishers["color"].get_subscription_count() > 0, timeout=60.0)
            publish_frame(camera, publishers, with_depth=False)
            listener.send("press drill")
            # whichever of colour/camera_info reached the node before the task timed out,
            # depth is reported missing (no assumption on arrival order across topics)
            assert listener.wait_status(WARN, "no frames yet: missing")
            missing = [status_values(s)["missing"] for s in listener.diagnostics
                       if "no frames yet" in s.message]
            assert "depth" in missing[0].split(", ")
            publish_frame(camera, publishers)
            listener.send("Prss Drill")
            assert listener.wait_status(ERROR, "did you mean")
            listener.send("Press Drill")
            assert listener.wait_status(OK, "press_drill: keypoints published"), \
                [s.message for s in listener.diagnostics]
            assert wait_for(lambda: listener.debug and listener.markers
                            and listener.with_far_side, timeout=10.0)
            assert process.poll() is None, "node must keep running"
        keypoints, with_far_side = list(listener.keypoints), list(listener.with_far_side)
    assert len(keypoints) == 1
    assert keypoints[0].header.frame_id == BASE_FRAME
    points = pose_array_to_keypoints(keypoints[0])
    assert points.shape == (3, 3) and np.isfinite(points).all()
    assert len(listener.markers[0].markers) == 3
    # the same keypoints, then each one's far-side point: deeper along its camera ray, or
    # the keypoint itself where none was estimated
    assert len(with_far_side) == 1 and with_far_side[0].header == keypoints[0].header
    near, far = pose_array_to_keypoints_with_far_side(with_far_side[0])
    np.testing.assert_array_equal(near, points)
    camera = load_calibration().base_from_camera[:3, 3]
    for seen, behind in zip(near, far):
        ray = (seen - camera) / np.linalg.norm(seen - camera)
        assert 0.0 <= (behind - seen) @ ray < 0.5
        np.testing.assert_allclose(np.cross(behind - seen, ray), 0.0, atol=1e-9)


def test_on_a_recording_replayed_by_fake_camera_node(checkpoint, tmp_path):
    from mka_msgs_py.recording import RecordingWriter, camera_info_message, image_message

    depth_mm = np.nan_to_num(SCENE.depth_m * 1000).round().astype(np.uint16)
    bag = tmp_path / "tabletop"
    with RecordingWriter(bag, storage="mcap") as writer:
        for index in range(3):
            stamp = 1_700_000_000_000_000_000 + index * 100_000_000
            writer.write(COLOR_TOPIC, image_message(SCENE.rgb, "rgb8", CAMERA_FRAME, stamp), stamp)
            writer.write(DEPTH_TOPIC, image_message(depth_mm, "16UC1", CAMERA_FRAME, stamp), stamp)
            writer.write(CAMERA_INFO_TOPIC, camera_info_message(SCENE.intrinsics, CAMERA_FRAME, stamp),
                         stamp)
    with ros_harness() as ros:
        listener = Listener(ros)
        node_args = ["--ros-args", "-p", f"checkpoint:={checkpoint}",
                     "-p", f"output_frame:={CAMERA_FRAME}"]
        camera_args = ["--ros-args", "-p", f"bag_path:={bag}", "-p", "loop:=true"]
        with run_node("mka_perception", "keypoint_node", node_args), \
                run_node("mka_perception", "fake_camera_node", camera_args):
            assert listener.wait_ready()
            for _ in range(20):                 # until frames arrived at the node
                listener.send("click flashlight")
                if listener.wait_status(OK, "click_flashlight", timeout=5.0):
                    break
            assert wait_for(lambda: listener.keypoints, timeout=30.0)
        keypoints = listener.keypoints[0]
    assert keypoints.header.frame_id == CAMERA_FRAME
    points = pose_array_to_keypoints(keypoints)
    assert np.isfinite(points).all() and (points[:, 2] > 0.4).all() and (points[:, 2] < 1.0).all()


def test_bundled_recording_one_task_gives_exactly_one_pose_array(checkpoint):
    """The repo's demo recording through fake_camera_node: one task message, one answer."""
    from ros_harness import REPO

    bag = REPO / "tests" / "fixtures" / "recordings" / "demo"
    with ros_harness() as ros:
        listener = Listener(ros)
        infos = []
        listener.node.create_subscription(CameraInfo, CAMERA_INFO_TOPIC, infos.append,
                                          camera_qos())
        node_args = ["--ros-args", "-p", f"checkpoint:={checkpoint}"]
        camera_args = ["--ros-args", "-p", f"bag_path:={bag}", "-p", "loop:=true"]
        with run_node("mka_perception", "keypoint_node", node_args), \
                run_node("mka_perception", "fake_camera_node", camera_args):
            assert listener.wait_ready()
            assert wait_for(lambda: len(infos) >= 3, timeout=30.0), "recording not replayed"
            for _ in range(20):  # until the node's own subscriptions have frames
                listener.send("Press Drill")
                if listener.wait_status(OK, "press_drill", timeout=5.0):
                    break
            else:
                pytest.fail(f"no keypoints: {[s.message for s in listener.diagnostics]}")
            wait_for(lambda: False, timeout=2.0)
        assert len(listener.keypoints) == 1, "a refused request publishes nothing, one answers once"
        keypoints = listener.keypoints[0]
    assert keypoints.header.frame_id == BASE_FRAME
    points = pose_array_to_keypoints(keypoints)
    assert np.isfinite(points).all()
    assert (points[:, 2] > -0.01).all() and (points[:, 2] < 0.5).all(), "on the tool, above the table"
