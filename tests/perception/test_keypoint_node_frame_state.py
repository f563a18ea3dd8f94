"""keypoint_node tells which frames it holds: ``newest_pair_stamp_ns`` on /diagnostics is the
colour stamp of the newest complete colour/depth/camera_info triple, the one a task would
use now (the cell waits for it before it sends a task for a newly served frame)."""
from __future__ import annotations

from builtin_interfaces.msg import Time

from inprocess_nodes import keypoint_node, scene_frames
from mka_msgs_py.diagnostics import status_values


def _published_state(node) -> dict[str, str]:
    (diagnostics,) = [p for p in node.publishers if p.topic_name == "/diagnostics"]
    sent = []
    diagnostics.publish = sent.append
    node.diagnostics.publish()
    (status,) = sent[-1].status
    return status_values(status)


def test_newest_pair_stamp_is_the_newest_complete_triple():
    with keypoint_node() as node:
        now_ns = node.get_clock().now().nanoseconds
        first = Time(sec=now_ns // 10**9 - 1, nanosec=100)
        second = Time(sec=now_ns // 10**9 - 1, nanosec=200_000_100)
        color, depth, info = scene_frames(node, first)
        node._on_color(color)
        node._on_depth(depth)
        assert "newest_pair_stamp_ns" not in _published_state(node), "no camera_info yet"
        node._on_info(info)
        first_ns = first.sec * 10**9 + first.nanosec
        assert _published_state(node)["newest_pair_stamp_ns"] == str(first_ns)
        color, depth, info = scene_frames(node, second)
        node._on_color(color)
        assert _published_state(node)["newest_pair_stamp_ns"] == str(first_ns), \
            "a colour frame without its depth is not a complete pair"
        node._on_depth(depth)
        node._on_info(info)
        assert _published_state(node)["newest_pair_stamp_ns"] == str(
            second.sec * 10**9 + second.nanosec)
