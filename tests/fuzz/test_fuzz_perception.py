"""keypoint_node fuzzed through its real callbacks: malformed Image / CameraInfo / stamps /
task strings never raise out of a callback and never produce keypoints."""
from __future__ import annotations

import pytest
from hypothesis import given, settings, strategies as st
from std_msgs.msg import String

from mka_msgs_py.pairing import StampPairer
from inprocess_nodes import feed, keypoint_node, scene_frames
from malformed import (malformed_camera_infos, malformed_images, task_strings,
                       unusable_stamps)

pytestmark = pytest.mark.ros
FUZZ = settings.get_profile("fuzz")


@pytest.fixture(scope="module")
def node():
    with keypoint_node(task_timeout_s=0.0) as keypoint:
        yield keypoint


def _fresh(node):
    """Forget earlier examples' frames and outputs."""
    p = node.params
    node.pairer = StampPairer(p.pair_tolerance_s, p.buffer_duration_s, p.info_any_stamp,
                              p.buffer_max_messages)
    node.pending = None
    node.recorded.clear()


def _answer(node, color, depth, info, task="Press Drill") -> None:
    _fresh(node)
    feed(node, color, depth, info)
    node._on_task(String(data=task))
    assert node.recorded.count() == 0, node.diagnostics.message
    assert node.diagnostics.level > 0, "an invalid input is reported"
    assert "unexpected" not in node.diagnostics.message, node.diagnostics.message


def test_the_fixture_answers_valid_input(node):
    _fresh(node)
    feed(node, *scene_frames(node))
    node._on_task(String(data="Press Drill"))
    # keypoints, keypoints with far side, overlay, markers
    assert node.recorded.count() == 4, node.diagnostics.message


@settings(FUZZ)
@given(data=st.data(), which=st.sampled_from(["color", "depth"]))
def test_malformed_images(node, data, which):
    color, depth, info = scene_frames(node)
    bad = data.draw(malformed_images(info.width, info.height))
    bad.header = color.header
    _answer(node, bad if which == "color" else color, bad if which == "depth" else depth, info)


@settings(FUZZ)
@given(data=st.data())
def test_malformed_camera_info(node, data):
    color, depth, info = scene_frames(node)
    _answer(node, color, depth, data.draw(malformed_camera_infos(info)))


@settings(FUZZ)
@given(data=st.data(), which=st.sampled_from(["all", "color", "depth", "camera_info"]))
def test_unusable_stamps(node, data, which):
    make = data.draw(unusable_stamps(node.params.max_frame_age_s, node.params.max_future_stamp_s))
    bad = make(node.get_clock().now().nanoseconds)
    color, depth, info = scene_frames(node)
    for name, msg in (("color", color), ("depth", depth), ("camera_info", info)):
        if which in ("all", name):
            msg.header.stamp = bad
    _answer(node, color, depth, info)


@settings(FUZZ)
@given(task=task_strings())
def test_task_strings(node, task):
    _answer(node, *scene_frames(node), task=task)
