"""4x4 <-> (xyz, quaternion), keypoints <-> PoseArray, PoseStamped helpers."""
from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings, strategies as st
from scipy.spatial.transform import Rotation

from mka_msgs_py.contract import KEYPOINT_ROLES
from mka_msgs_py.poses import (invert, keypoints_to_pose_array,
                               keypoints_with_far_side_to_pose_array, make_pose_stamped,
                               matrix_from_xyz_quat, pose_array_to_keypoints,
                               pose_array_to_keypoints_with_far_side, pose_to_matrix,
                               transform_points, xyz_quat_from_matrix)


def _random_transform(seed: int) -> np.ndarray:
    rng = np.random.default_rng(seed)
    return matrix_from_xyz_quat(rng.uniform(-1, 1, 3), Rotation.random(random_state=seed).as_quat())


@settings(max_examples=50, deadline=None)
@given(st.integers(0, 2**31))
def test_matrix_round_trips(seed):
    matrix = _random_transform(seed)
    np.testing.assert_allclose(matrix_from_xyz_quat(*xyz_quat_from_matrix(matrix)), matrix, atol=1e-12)
    np.testing.assert_allclose(pose_to_matrix(make_pose_stamped(matrix, "base_link").pose), matrix,
                               atol=1e-12)
    np.testing.assert_allclose(invert(matrix) @ matrix, np.eye(4), atol=1e-12)


def test_transform_points_matches_homogeneous_product():
    matrix = _random_transform(3)
    points = np.random.default_rng(0).normal(size=(5, 3))
    homogeneous = (matrix @ np.c_[points, np.ones(5)].T).T[:, :3]
    np.testing.assert_allclose(transform_points(matrix, points), homogeneous, atol=1e-12)


def test_bad_quaternion_rejected():
    with pytest.raises(ValueError, match="not unit length"):
        matrix_from_xyz_quat([0, 0, 0], [0, 0, 0, 2])
    with pytest.raises(ValueError, match="non-finite"):
        matrix_from_xyz_quat([np.nan, 0, 0], [0, 0, 0, 1])


def test_keypoints_round_trip_in_role_order():
    points = np.array([[0.1, 0.2, 0.3], [0.4, 0.5, 0.6], [0.7, 0.8, 0.9]])
    msg = keypoints_to_pose_array(points, "camera_color_optical_frame")
    assert msg.header.frame_id == "camera_color_optical_frame" and len(msg.poses) == 3
    assert all(p.orientation.w == 1.0 for p in msg.poses)
    np.testing.assert_array_equal(pose_array_to_keypoints(msg), points)


def test_keypoints_wrong_count_and_nan_rejected():
    with pytest.raises(ValueError, match="need 3 keypoints"):
        keypoints_to_pose_array(np.zeros((2, 3)), "base_link")
    msg = keypoints_to_pose_array(np.zeros((3, 3)), "base_link")
    msg.poses.pop()
    with pytest.raises(ValueError, match="exactly 3 poses"):
        pose_array_to_keypoints(msg)
    msg = keypoints_to_pose_array(np.zeros((3, 3)), "base_link")
    msg.poses[1].position.x = float("nan")
    with pytest.raises(ValueError, match=KEYPOINT_ROLES[1]):
        pose_array_to_keypoints(msg)


def test_keypoints_with_far_side_round_trip_and_a_missing_far_side_repeats_its_keypoint():
    near = np.array([[0.1, 0.2, 0.3], [0.4, 0.5, 0.6], [0.7, 0.8, 0.9]])
    far = near + [0.0, 0.0, 0.03]
    far[1] = np.nan                                   # no far side estimated for L
    msg = keypoints_with_far_side_to_pose_array(near, far, "base_link")
    assert msg.header.frame_id == "base_link" and len(msg.poses) == 6
    back_near, back_far = pose_array_to_keypoints_with_far_side(msg)
    np.testing.assert_array_equal(back_near, near)
    np.testing.assert_array_equal(back_far, np.where(np.isnan(far), near, far))
    np.testing.assert_array_equal(pose_array_to_keypoints(keypoints_to_pose_array(near, "b")),
                                  back_near)


def test_keypoints_with_far_side_wrong_count_shape_and_nan_rejected():
    near = np.zeros((3, 3))
    with pytest.raises(ValueError, match="far-side points must have shape"):
        keypoints_with_far_side_to_pose_array(near, np.zeros((2, 3)), "base_link")
    with pytest.raises(ValueError, match="exactly 6 poses"):
        pose_array_to_keypoints_with_far_side(keypoints_to_pose_array(near, "base_link"))
    msg = keypoints_with_far_side_to_pose_array(near, near, "base_link")
    msg.poses[4].position.z = float("inf")
    with pytest.raises(ValueError, match=KEYPOINT_ROLES[1]):
        pose_array_to_keypoints_with_far_side(msg)
