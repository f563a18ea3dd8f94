"""grasp_node fuzzed through its real callbacks: malformed keypoint PoseArrays and task
strings never raise out of a callback and never produce a pose, gesture or marker, in both
keypoint layouts (with far-side points, as shipped, and the keypoints alone)."""
from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings, strategies as st
from std_msgs.msg import String

from mka_msgs_py.contract import BASE_FRAME
from mka_msgs_py.poses import (keypoints_to_pose_array, keypoints_with_far_side_to_pose_array,
                               transform_points)
from inprocess_nodes import Recorded
from malformed import malformed_keypoint_arrays, stamp, task_strings
from ros_harness import ros_harness

pytestmark = pytest.mark.ros
FUZZ = settings.get_profile("fuzz")


def _flange() -> np.ndarray:
    pose = np.eye(4)
    pose[:3, :3] = [[1.0, 0.0, 0.0], [0.0, -1.0, 0.0], [0.0, 0.0, -1.0]]
    pose[:3, 3] = [0.45, -0.05, 0.25]
    return pose


@pytest.fixture(scope="module", params=[True, False], ids=["with_far_side", "keypoints_alone"])
def node(request):
    from rclpy.parameter import Parameter

    from mka_grasp.grasp_node import GraspNode

    with ros_harness() as harness:
        grasp = GraspNode(context=harness.context, parameter_overrides=[
            Parameter("far_side.enabled", value=request.param)])
        grasp.recorded = Recorded(grasp)
        grasp.valid_points = transform_points(_flange(), grasp.planner.hand_points("index"))
        try:
            yield grasp
        finally:
            grasp.destroy_node()


def _now(node) -> int:
    return node.get_clock().now().nanoseconds


def _valid(node, at: int):
    """The fixture's valid keypoints in the node's layout (far-side points = themselves)."""
    if node.far_side.enabled:
        return keypoints_with_far_side_to_pose_array(node.valid_points, node.valid_points,
                                                     BASE_FRAME, stamp(at))
    return keypoints_to_pose_array(node.valid_points, BASE_FRAME, stamp(at))


def test_the_fixture_answers_valid_keypoints(node):
    node._on_task(String(data="press drill"))
    node.recorded.clear()
    node._on_keypoints(_valid(node, _now(node)))
    assert node.recorded.count() > 0, node.diagnostics.message


@settings(FUZZ, max_examples=150)
@given(data=st.data())
def test_malformed_keypoints(node, data):
    node._on_task(String(data="press drill"))
    make = data.draw(malformed_keypoint_arrays(node.valid_points, BASE_FRAME,
                                               node.config.keypoint_timeout_s,
                                               node.far_side.enabled))
    node.recorded.clear()
    node._on_keypoints(make(_now(node)))
    assert node.recorded.count() == 0, node.diagnostics.message
    assert node.diagnostics.level > 0 and "internal_error" not in node.diagnostics.message


@settings(FUZZ)
@given(task=task_strings())
def test_task_strings_clear_the_task_and_give_no_output(node, task):
    node._on_task(String(data="press drill"))
    node._on_task(String(data=task))
    assert node.task is None
    node.recorded.clear()
    node._on_keypoints(_valid(node, _now(node)))
    assert node.recorded.count() == 0
