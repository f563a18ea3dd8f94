"""keypoint_node in-process through its real callbacks: invalid, future-stamped or
implausible inputs give a diagnostic and no keypoints (the node never raises); a task that
arrives before its frames is answered once they pair, or after ``task_timeout_s`` with the
reason."""
from __future__ import annotations

import time

import numpy as np
import pytest
from builtin_interfaces.msg import Time
from std_msgs.msg import String

from mka_msgs_py.contract import KEYPOINT_ROLES, KEYPOINTS_TOPIC, KEYPOINTS_WITH_FAR_SIDE_TOPIC
from mka_msgs_py.poses import pose_array_to_keypoints_with_far_side
from mka_msgs_py.diagnostics import ERROR, OK, WARN
from inprocess_nodes import feed, keypoint_node, scene_frames

pytestmark = pytest.mark.ros


def _keypoints(node) -> list:
    return node.recorded.messages[KEYPOINTS_TOPIC]


def test_valid_frames_then_task_publish_keypoints():
    with keypoint_node() as node:
        feed(node, *scene_frames(node))
        node._on_task(String(data="Press Drill"))
        assert len(_keypoints(node)) == 1, node.diagnostics.message
        assert node.diagnostics.level == OK


@pytest.mark.parametrize("stamp", [Time(sec=-5, nanosec=0), Time(sec=-2**31, nanosec=0),
                                   Time(sec=3, nanosec=1_500_000_000)])
def test_invalid_stamps_never_raise_and_give_no_keypoints(stamp):
    """A stamp with negative seconds killed the node (Time.from_msg raised in the age
    check, outside the try)."""
    with keypoint_node(task_timeout_s=0.0) as node:
        feed(node, *scene_frames(node, stamp))
        node._on_task(String(data="Press Drill"))
        assert _keypoints(node) == []
        assert "color_stamps" in node.diagnostics.conditions
        assert "invalid header stamp" in node.diagnostics.conditions["color_stamps"][1]


@pytest.mark.parametrize("ahead_s", [3600, 30 * 86400])
def test_frames_stamped_in_the_future_are_refused(ahead_s):
    with keypoint_node(task_timeout_s=0.0) as node:
        now = node.get_clock().now().to_msg()
        feed(node, *scene_frames(node, Time(sec=now.sec + ahead_s, nanosec=now.nanosec)))
        node._on_task(String(data="Press Drill"))
        assert _keypoints(node) == []
        assert "in the future" in node.diagnostics.message
        feed(node, *scene_frames(node))            # good frames clear the condition
        assert node.diagnostics.conditions == {}
        node._on_task(String(data="Press Drill"))
        assert len(_keypoints(node)) == 1


def test_small_clock_offsets_are_tolerated():
    with keypoint_node(max_future_stamp_s=0.5) as node:
        ahead = node.get_clock().now().nanoseconds + 200_000_000
        feed(node, *scene_frames(node, Time(sec=ahead // 10**9, nanosec=ahead % 10**9)))
        node._on_task(String(data="Press Drill"))
        assert len(_keypoints(node)) == 1


@pytest.mark.parametrize("field, value, reason", [
    ("k", [1e-3, 0, 80, 0, 1e-3, 60, 0, 0, 1], "implausible"),
    ("k", [1e-300, 0, 80, 0, 1e-300, 60, 0, 0, 1], "implausible"),
    ("d", [1e6, -1e6, 0, 0, 0], "max_abs_distortion"),
    ("d", [0.001] * 1000, "1000 coefficients"),
    ("d", [50.0, -50.0, 0, 0, 0], "implausible lens model"),
])
def test_absurd_camera_info_is_refused_with_a_reason(field, value, reason):
    """fx = 1e-3 gave a keypoint 60 km away; 1000 coefficients reached an OpenCV assertion."""
    with keypoint_node() as node:
        color, depth, info = scene_frames(node)
        setattr(info, field, value)
        feed(node, color, depth, info)
        node._on_task(String(data="Press Drill"))
        assert _keypoints(node) == []
        assert node.diagnostics.level == ERROR and reason in node.diagnostics.message
        assert "unexpected" not in node.diagnostics.message


def test_keypoints_outside_the_working_volume_are_refused():
    with keypoint_node(**{"working_volume.min_xyz": [0.6, -1.0, -0.2],
                          "working_volume.max_xyz": [1.0, 1.0, 1.0]}) as node:
        feed(node, *scene_frames(node))
        node._on_task(String(data="Press Drill"))
        assert _keypoints(node) == []
        assert "outside the working volume" in node.diagnostics.message


def test_far_side_points_outside_the_working_volume_refuse_both_messages():
    with keypoint_node() as node:                     # where this scene's points lie
        feed(node, *scene_frames(node))
        node._on_task(String(data="Press Drill"))
        near, far = pose_array_to_keypoints_with_far_side(
            node.recorded.messages[KEYPOINTS_WITH_FAR_SIDE_TOPIC][0])
    # a box face between the keypoints and one far-side point (the far sides lie behind the
    # keypoints along the camera's rays, so some axis separates one of them)
    low, high = [-1.0, -1.0, -0.2], [1.0, 1.0, 1.2]
    role, axis = next((i, a) for i in range(3) for a in range(3)
                      if abs(far[i, a] - near[i, a]) > 1e-3
                      and (far[i, a] < near[:, a].min() or far[i, a] > near[:, a].max()))
    if far[role, axis] < near[:, axis].min():
        low[axis] = float(far[role, axis] + near[:, axis].min()) / 2.0
    else:
        high[axis] = float(far[role, axis] + near[:, axis].max()) / 2.0
    with keypoint_node(**{"working_volume.min_xyz": low, "working_volume.max_xyz": high}) as node:
        feed(node, *scene_frames(node))
        node._on_task(String(data="Press Drill"))
        assert _keypoints(node) == [] and node.recorded.count() == 0
        assert f"{KEYPOINT_ROLES[role]} far side at" in node.diagnostics.message
        assert f"{KEYPOINT_ROLES[role]} at" not in node.diagnostics.message


def test_task_before_frames_is_answered_when_the_pair_completes():
    """The first task after start-up got no answer when it came before the frames."""
    with keypoint_node(task_timeout_s=30.0) as node:
        node._on_task(String(data="Press Drill"))
        assert _keypoints(node) == [] and node.pending is not None
        color, depth, info = scene_frames(node)
        node._on_color(color)
        node._on_info(info)
        assert _keypoints(node) == []
        node._on_depth(depth)
        assert len(_keypoints(node)) == 1 and node.pending is None
        feed(node, *scene_frames(node))            # answered once, not again per frame
        assert len(_keypoints(node)) == 1


def test_task_without_frames_times_out_with_the_missing_streams():
    with keypoint_node(task_timeout_s=0.05) as node:
        color, _, info = scene_frames(node)
        node._on_color(color)
        node._on_task(String(data="Press Drill"))
        node._on_info(info)
        node._on_pending_timer()
        assert node.pending is not None, "not before the timeout"
        time.sleep(0.1)
        node._on_pending_timer()
        assert node.pending is None and _keypoints(node) == []
        assert node.diagnostics.level == WARN
        assert node.diagnostics.message == "task press_drill: no frames yet: missing depth"


def test_bad_task_is_refused_at_once():
    with keypoint_node() as node:
        node._on_task(String(data="Prss Drill"))
        assert node.pending is None and node.diagnostics.level == ERROR
        assert "did you mean" in node.diagnostics.message


def test_state_keeps_going_out_during_a_long_inference():
    """The diagnostics repeat has its own callback group: with the node's multi-threaded
    executor it is not blocked behind a task callback that runs inference for seconds."""
    from diagnostic_msgs.msg import DiagnosticArray
    from rclpy.parameter import Parameter

    from mka_perception.keypoint_node import KeypointNode
    from ros_harness import ros_harness, wait_for
    from inprocess_nodes import CHECKPOINT, Recorded

    with ros_harness(threads=2) as harness:  # as keypoint_node's main spins
        node = harness.add(KeypointNode(context=harness.context, parameter_overrides=[
            Parameter("checkpoint", value=str(CHECKPOINT))]))
        node.recorded = Recorded(node)
        feed(node, *scene_frames(node))
        stamps: list[float] = []
        probe = harness.node("inference_probe")
        probe.create_subscription(DiagnosticArray, "/diagnostics", lambda msg: stamps.extend(
            time.monotonic() for s in msg.status if s.name == "/keypoint_node"), 50)
        predict = node.predictor.predict
        busy = []

        def slow_predict(*args, **kwargs):
            busy.append(time.monotonic())
            time.sleep(3.0)
            return predict(*args, **kwargs)
        node.predictor.predict = slow_predict
        task = probe.create_publisher(String, "/mka/task", 10)
        assert wait_for(lambda: task.get_subscription_count() > 0, 10.0)
        task.publish(String(data="Press Drill"))
        assert wait_for(lambda: busy, 10.0)
        assert wait_for(lambda: len(_keypoints(node)) == 1, 20.0)
        during = [t for t in stamps if busy[0] + 0.2 < t < busy[0] + 2.9]
    assert len(during) >= 2, "no /diagnostics while the task callback ran"
