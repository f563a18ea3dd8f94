"""Shared hypothesis strategies and helpers of the grasp tests: rigid poses and triangles."""
from __future__ import annotations

import numpy as np
from hypothesis import assume
from hypothesis import strategies as st

from mka_grasp.triangle import side_lengths

coordinate = st.floats(-0.25, 0.25, allow_nan=False)
quaternion_part = st.floats(-1.0, 1.0, allow_nan=False)


def rotation_from_quaternion(q: np.ndarray) -> np.ndarray:
    x, y, z, w = q / np.linalg.norm(q)
    return np.array([
        [1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)],
        [2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)],
        [2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)],
    ])


@st.composite
def poses(draw) -> np.ndarray:
    """A random 4x4 rigid transform (any rotation, translation within 2 m)."""
    q = np.array(draw(st.lists(quaternion_part, min_size=4, max_size=4)))
    assume(np.linalg.norm(q) > 0.1)
    pose = np.eye(4)
    pose[:3, :3] = rotation_from_quaternion(q)
    pose[:3, 3] = draw(st.lists(st.floats(-2.0, 2.0, allow_nan=False), min_size=3, max_size=3))
    return pose


def height(points: np.ndarray) -> float:
    f, l, w = points
    return float(np.linalg.norm(np.cross(f - w, l - w)) / max(side_lengths(points)))


@st.composite
def triangles(draw, min_side: float = 0.03, min_height: float = 0.015) -> np.ndarray:
    """A random non-degenerate ``(3, 3)`` triangle (role order), metres."""
    points = np.array(draw(st.lists(coordinate, min_size=9, max_size=9))).reshape(3, 3)
    assume(min(side_lengths(points)) >= min_side and height(points) >= min_height)
    return points


def apply(pose: np.ndarray, points: np.ndarray) -> np.ndarray:
    return points @ pose[:3, :3].T + pose[:3, 3]
