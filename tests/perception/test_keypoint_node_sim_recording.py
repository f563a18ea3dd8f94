"""keypoint_node (in-process, real callbacks) with the shipped sim-cell checkpoint on the
bundled MuJoCo-cell recording (tests/fixtures/recordings/demo, three drill placements seen
by the cell camera): the four RealSense encodings (rgb8 / bgr8 colour, 16UC1 mm / 32FC1 m
depth) give the same Press Drill keypoints, each lies on the drill's surface, and the
colour order reaches the model (the same bytes declared in the other order move them).

Where the functional keypoint lands is not asserted to be the trigger: it is not. From the
oblique cell camera the trigger contact is seen in frame 1 (behind the handle in frames 0
and 2, asserted below), yet on all three frames the functional keypoint lies on
``drill/body``, 95, 106 and 109 mm from the trigger contact (docs/learning.md, "Shipped").
"""
from __future__ import annotations

import json

import mujoco
import numpy as np
import pytest
from std_msgs.msg import String

from mka_msgs_py.camera_info import camera_info_from_intrinsics
from mka_msgs_py.contract import CAMERA_FRAME, KEYPOINTS_TOPIC
from mka_msgs_py.images import numpy_to_image
from mka_msgs_py.poses import pose_array_to_keypoints
from mka_msgs_py.recording import RgbdFrame, read_rgbd_frames
from mka_sim.physics import CellPhysics
from mka_sim.scene import SceneConfig, build_scene
from mka_sim.surface import nearest_surface_point, tool_geoms
from inprocess_nodes import feed, keypoint_node
from ros_harness import REPO

pytestmark = pytest.mark.ros
RECORDING = REPO / "tests" / "fixtures" / "recordings" / "demo"
CHECKPOINT = REPO / "models" / "cmka_sim_cell.pt"
ON_SURFACE_M = 0.005      # lifted keypoint to the nearest drill geom (measured <= 1.6 mm)
ENCODINGS = [("rgb8", "16UC1"), ("bgr8", "16UC1"), ("rgb8", "32FC1"), ("bgr8", "32FC1")]


def frame_messages(node, frame: RgbdFrame, colour: str, depth: str, declared: str | None = None):
    """(colour, depth, camera_info) of ``frame`` in the given encodings, stamped now.
    ``declared``: the colour encoding written in the message (default: the true one)."""
    pixels = frame.rgb if colour == "rgb8" else frame.rgb[..., ::-1].copy()
    depth_mm = np.nan_to_num(frame.depth_m * 1000.0).round().astype(np.uint16)
    depth_image = depth_mm if depth == "16UC1" else np.where(depth_mm > 0, depth_mm / 1000.0,
                                                                np.nan).astype(np.float32)
    messages = (numpy_to_image(pixels, declared or colour), numpy_to_image(depth_image, depth),
                camera_info_from_intrinsics(frame.intrinsics))
    stamp = node.get_clock().now().to_msg()
    for message in messages:
        message.header.stamp, message.header.frame_id = stamp, CAMERA_FRAME
    return messages


def press_drill(node, messages) -> np.ndarray:
    """The node's one answer to 'Press Drill' on these frames, (3, 3) in base_link (m)."""
    node.recorded.clear()
    feed(node, *messages)
    node._on_task(String(data="Press Drill"))
    answers = node.recorded.messages[KEYPOINTS_TOPIC]
    assert len(answers) == 1, node.diagnostics.message
    return pose_array_to_keypoints(answers[0])


@pytest.fixture(scope="module")
def frames() -> list[RgbdFrame]:
    return list(read_rgbd_frames(RECORDING))


@pytest.fixture(scope="module")
def drill_poses() -> list[np.ndarray]:
    truth = json.loads((RECORDING / "ground_truth.json").read_text())
    return [np.array(frame["tools"]["drill"]["pose_base"]) for frame in truth["frames"]]


def test_every_encoding_gives_the_same_keypoints_on_the_drill(frames, drill_poses):
    assert len(frames) == len(drill_poses) == 3
    physics = CellPhysics(build_scene(SceneConfig(tools=("drill",))))
    geoms = tool_geoms(physics, "drill")
    with keypoint_node(checkpoint=CHECKPOINT) as node:
        for frame, pose in zip(frames, drill_poses):
            points = [press_drill(node, frame_messages(node, frame, colour, depth))
                      for colour, depth in ENCODINGS]
            for other in points[1:]:
                np.testing.assert_allclose(other, points[0], atol=1e-6)
            physics.set_tool_pose("drill", pose)
            mujoco.mj_kinematics(physics.model, physics.data)
            for point in points[0]:
                nearest = nearest_surface_point(physics, point, geoms)
                assert abs(nearest.distance_m) <= ON_SURFACE_M, (point, nearest)


def test_colour_order_reaches_the_model(frames):
    """BGR bytes declared as rgb8 (the release fed BGR frames as RGB) give other keypoints."""
    with keypoint_node(checkpoint=CHECKPOINT) as node:
        for frame in frames:
            right = press_drill(node, frame_messages(node, frame, "bgr8", "16UC1"))
            swapped = press_drill(node, frame_messages(node, frame, "bgr8", "16UC1", declared="rgb8"))
            assert np.abs(right - swapped).max() > 0.01


def test_the_recording_shows_the_trigger_contact_in_one_frame():
    """The view does not hide the trigger everywhere: frame 1 sees Press Drill's functional
    contact (the camera's depth test of ground_truth.json), frames 0 and 2 do not."""
    truth = json.loads((RECORDING / "ground_truth.json").read_text())
    seen = [frame["tools"]["drill"]["tasks"]["press_drill"]["visible"][0] for frame in truth["frames"]]
    assert seen == [False, True, False]
