"""Choosing per role between a keypoint and its far-side point: the hidden contact is taken
from behind, seen ones stay, ties keep what was seen, and malformed input is refused."""
from __future__ import annotations

import numpy as np
import pytest

from mka_grasp.errors import KeypointError
from mka_grasp.far_side_choice import choose_sides
from mka_grasp.planner import GraspPlanner
from mka_msgs_py.contract import KEYPOINT_ROLES

CAMERA = np.array([0.0, -0.6, 0.5])          # the rays run from here through each contact


@pytest.fixture(scope="module")
def planner():
    return GraspPlanner.from_files("cell_calibration.yaml", "gestures.yaml")


def seen_from_the_front(contacts: np.ndarray, hidden: list[int], depth_m: float):
    """Keypoints as one view lifts them (the ``hidden`` contacts ``depth_m`` nearer the camera
    along their ray) and far-side points ``depth_m`` behind every keypoint."""
    rays = (contacts - CAMERA) / np.linalg.norm(contacts - CAMERA, axis=1, keepdims=True)
    near = contacts - np.isin(np.arange(3), hidden)[:, None] * depth_m * rays
    return near, near + depth_m * rays


@pytest.mark.parametrize("hidden", [[], [1], [2], [0, 1]])
def test_the_hidden_contacts_come_from_the_far_side(planner, hidden):
    pose = np.eye(4)
    pose[:3, 3] = [0.45, -0.05, 0.1]
    contacts = planner.contact_points("press_drill") @ pose[:3, :3].T + pose[:3, 3]
    near, far = seen_from_the_front(contacts, hidden, 0.035)
    choice = planner.choose_far_side(near, far, "press_drill")
    assert choice.from_far_side == tuple(i in hidden for i in range(3))
    assert choice.far_side_roles == tuple(KEYPOINT_ROLES[i] for i in hidden)
    np.testing.assert_allclose(choice.points, contacts, atol=1e-12)
    assert choice.side_error_m < 1e-9


def test_a_far_side_point_that_is_missing_or_equal_is_no_alternative():
    triangle = np.array([[0.0, 0.0, 0.0], [0.1, 0.0, 0.0], [0.0, 0.08, 0.0]])
    near = triangle.copy()
    near[1, 0] = 0.07                             # seen 3 cm short
    far = np.array([[np.nan] * 3, near[1], [0.0, 0.08, 0.5]])    # the last one fits worse
    choice = choose_sides(near, far, triangle)
    assert choice.from_far_side == (False, False, False)
    np.testing.assert_array_equal(choice.points, near)


def test_an_exact_tie_keeps_the_seen_points():
    triangle = np.array([[0.0, 0.0, 0.0], [0.1, 0.0, 0.0], [0.0, 0.08, 0.0]])
    far = triangle + [0.0, 0.0, 0.03]            # all far sides: the same triangle, moved
    choice = choose_sides(triangle, far, triangle)
    assert choice.from_far_side == (False, False, False) and choice.side_error_m == 0.0


@pytest.mark.parametrize("near, far", [
    (np.full((3, 3), np.nan), np.zeros((3, 3))),
    (np.zeros((2, 3)), np.zeros((2, 3))),
    (np.eye(3), np.zeros((4, 3))),
    (np.eye(3) * 0.1, np.eye(3) * 1e308),        # finite, but no place in a cell
])
def test_malformed_input_is_a_keypoint_error(near, far):
    with pytest.raises(KeypointError):
        choose_sides(near, far, np.eye(3))
