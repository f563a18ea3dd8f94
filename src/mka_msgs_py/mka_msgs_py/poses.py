"""Rigid transforms (4x4, metres) and the keypoint / pose message forms.

Quaternions are ``(x, y, z, w)`` as in ``geometry_msgs``.
"""
from __future__ import annotations

from typing import Any, Sequence

import numpy as np
from scipy.spatial.transform import Rotation

from .contract import KEYPOINT_ROLES


def matrix_from_xyz_quat(xyz: Sequence[float], quat_xyzw: Sequence[float]) -> np.ndarray:
    """4x4 homogeneous transform from a translation (m) and a unit quaternion (xyzw)."""
    xyz = np.asarray(xyz, dtype=float)
    quat = np.asarray(quat_xyzw, dtype=float)
    if xyz.shape != (3,) or quat.shape != (4,):
        raise ValueError(f"need xyz of 3 and quaternion of 4 values, got {xyz.shape} and {quat.shape}")
    if not (np.all(np.isfinite(xyz)) and np.all(np.isfinite(quat))):
        raise ValueError("transform holds non-finite values")
    norm = np.linalg.norm(quat)
    if abs(norm - 1.0) > 1e-3:
        raise ValueError(f"quaternion {quat.tolist()} is not unit length (norm {norm:.6f})")
    matrix = np.eye(4)
    matrix[:3, :3] = Rotation.from_quat(quat / norm).as_matrix()
    matrix[:3, 3] = xyz
    return matrix


def xyz_quat_from_matrix(matrix: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Split a 4x4 rigid transform into translation (m) and quaternion (xyzw, w >= 0)."""
    matrix = np.asarray(matrix, dtype=float)
    quat = Rotation.from_matrix(matrix[:3, :3]).as_quat()
    if quat[3] < 0.0:
        quat = -quat
    return matrix[:3, 3].copy(), quat


def invert(matrix: np.ndarray) -> np.ndarray:
    """Inverse of a 4x4 rigid transform."""
    inverse = np.eye(4)
    rotation_t = matrix[:3, :3].T
    inverse[:3, :3] = rotation_t
    inverse[:3, 3] = -rotation_t @ matrix[:3, 3]
    return inverse


def transform_points(matrix: np.ndarray, points: np.ndarray) -> np.ndarray:
    """Apply a 4x4 transform to an ``(n, 3)`` array of points."""
    points = np.asarray(points, dtype=float)
    return points @ matrix[:3, :3].T + matrix[:3, 3]


def pose_to_matrix(pose: Any) -> np.ndarray:
    """``geometry_msgs/Pose`` -> 4x4."""
    p, q = pose.position, pose.orientation
    return matrix_from_xyz_quat((p.x, p.y, p.z), (q.x, q.y, q.z, q.w))


def matrix_to_pose(matrix: np.ndarray) -> Any:
    """4x4 -> ``geometry_msgs/Pose``."""
    from geometry_msgs.msg import Pose

    xyz, quat = xyz_quat_from_matrix(matrix)
    pose = Pose()
    pose.position.x, pose.position.y, pose.position.z = (float(v) for v in xyz)
    pose.orientation.x, pose.orientation.y, pose.orientation.z, pose.orientation.w = (
        float(v) for v in quat)
    return pose


def make_pose_stamped(matrix: np.ndarray, frame_id: str, stamp: Any = None) -> Any:
    """4x4 in ``frame_id`` -> ``geometry_msgs/PoseStamped``."""
    from geometry_msgs.msg import PoseStamped

    msg = PoseStamped()
    msg.header.frame_id = frame_id
    if stamp is not None:
        msg.header.stamp = stamp
    msg.pose = matrix_to_pose(matrix)
    return msg


def check_keypoints(points: np.ndarray) -> np.ndarray:
    """Return ``points`` as a finite ``(3, 3)`` float array in role order, or raise."""
    points = np.asarray(points, dtype=float)
    if points.shape != (len(KEYPOINT_ROLES), 3):
        raise ValueError(f"need {len(KEYPOINT_ROLES)} keypoints {KEYPOINT_ROLES} of 3 coordinates, "
                         f"got shape {points.shape}")
    if not np.all(np.isfinite(points)):
        bad = [KEYPOINT_ROLES[i] for i in np.where(~np.all(np.isfinite(points), axis=1))[0]]
        raise ValueError(f"keypoints {bad} are not finite")
    return points


def _points_to_pose_array(points: np.ndarray, frame_id: str, stamp: Any) -> Any:
    from geometry_msgs.msg import Pose, PoseArray

    msg = PoseArray()
    msg.header.frame_id = frame_id
    if stamp is not None:
        msg.header.stamp = stamp
    for x, y, z in points:
        pose = Pose()
        pose.position.x, pose.position.y, pose.position.z = float(x), float(y), float(z)
        pose.orientation.w = 1.0
        msg.poses.append(pose)
    return msg


def _pose_array_points(msg: Any, count: int, layout: str) -> np.ndarray:
    if len(msg.poses) != count:
        raise ValueError(f"{layout} PoseArray must hold exactly {count} poses, got "
                         f"{len(msg.poses)}")
    return np.array([[p.position.x, p.position.y, p.position.z] for p in msg.poses],
                    dtype=float).reshape(count, 3)


def keypoints_to_pose_array(points: np.ndarray, frame_id: str, stamp: Any = None) -> Any:
    """Role-ordered ``(3, 3)`` points (m, in ``frame_id``) -> ``PoseArray`` with identity orientations."""
    return _points_to_pose_array(check_keypoints(points), frame_id, stamp)


def pose_array_to_keypoints(msg: Any) -> np.ndarray:
    """``PoseArray`` -> role-ordered ``(3, 3)`` points; raises on a wrong count or NaN."""
    return check_keypoints(_pose_array_points(msg, len(KEYPOINT_ROLES),
                                              f"keypoint {KEYPOINT_ROLES}"))


def keypoints_with_far_side_to_pose_array(near: np.ndarray, far: np.ndarray, frame_id: str,
                                          stamp: Any = None) -> Any:
    """Role-ordered near-surface keypoints and their far-side points (both ``(3, 3)``, m,
    in ``frame_id``) -> one ``PoseArray`` of 6 poses: the three keypoints, then the three
    far-side points; a far-side row that is NaN (none estimated) repeats its keypoint."""
    near = check_keypoints(near)
    far = np.asarray(far, dtype=float)
    if far.shape != near.shape:
        raise ValueError(f"far-side points must have shape {near.shape}, got {far.shape}")
    far = np.where(np.isfinite(far).all(axis=1, keepdims=True), far, near)
    return _points_to_pose_array(np.vstack([near, far]), frame_id, stamp)


def pose_array_to_keypoints_with_far_side(msg: Any) -> tuple[np.ndarray, np.ndarray]:
    """A 6-pose ``PoseArray`` of :func:`keypoints_with_far_side_to_pose_array` -> the
    ``(3, 3)`` keypoints and the ``(3, 3)`` far-side points; raises on a wrong count or NaN."""
    points = _pose_array_points(msg, 2 * len(KEYPOINT_ROLES),
                                f"keypoints-with-far-side {KEYPOINT_ROLES} x (near, far)")
    count = len(KEYPOINT_ROLES)
    return check_keypoints(points[:count]), check_keypoints(points[count:])
