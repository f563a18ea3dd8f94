"""Message forms of a plan: hand JointState and triangle markers."""
from __future__ import annotations

import numpy as np
import pytest
from visualization_msgs.msg import Marker

from mka_grasp.grasp_messages import hand_joint_state, triangle_markers
from mka_msgs_py.contract import HAND_ACTUATORS


def test_hand_joint_state_names_the_actuators_in_order():
    msg = hand_joint_state([1000, 900, 800, 700, 600, 0])
    assert list(msg.name) == list(HAND_ACTUATORS)
    assert list(msg.position) == [1000.0, 900.0, 800.0, 700.0, 600.0, 0.0]
    with pytest.raises(ValueError, match="6 hand values"):
        hand_joint_state([0, 0, 0])


def test_triangle_markers_are_closed_line_strips():
    obj = np.array([[0.1, 0.0, 0.0], [0.0, 0.1, 0.0], [0.0, 0.0, 0.0]])
    array = triangle_markers(obj, obj + 0.01, "base_link", line_width_m=0.004)
    assert [m.id for m in array.markers] == [0, 1]
    for marker, points in zip(array.markers, (obj, obj + 0.01)):
        assert marker.type == Marker.LINE_STRIP and marker.header.frame_id == "base_link"
        assert marker.scale.x == pytest.approx(0.004)
        xyz = np.array([[p.x, p.y, p.z] for p in marker.points])
        np.testing.assert_allclose(xyz, np.vstack([points, points[:1]]))
