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


def keypoints_to_pose_array(points: np.ndarray, frame_id: str, stamp: Any = None) -> Any:
    """Role-ordered ``(3, 3)`` points (m, in ``frame_id``) -> ``PoseArray`` with identity orientations."""
    from geometry_msgs.msg import Pose, PoseArray

    points = check_keypoints(points)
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


def pose_array_to_keypoints(msg: Any) -> np.ndarray:
    """``PoseArray`` -> role-ordered ``(3, 3)`` points; raises on a wrong count or NaN."""
    if len(msg.poses) != len(KEYPOINT_ROLES):
        raise ValueError(f"keypoint PoseArray must hold exactly {len(KEYPOINT_ROLES)} poses "
                         f"{KEYPOINT_ROLES}, got {len(msg.poses)}")
    points = np.array([[p.position.x, p.position.y, p.position.z] for p in msg.poses])
    return check_keypoints(points)
