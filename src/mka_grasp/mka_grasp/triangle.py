"""Keypoint triangles: shape checks, the paper's triangle frame and relative transform.

A triangle is a ``(3, 3)`` array of points in contract role order
(functional finger F, little finger L, wrist W), in metres, in one frame.
The frame built on it (paper Sec. III-B) has its origin at W,
x = (F-W)/|F-W|, z = (F-W)x(L-W)/|...|, y = z x x.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from mka_msgs_py.contract import KEYPOINT_ROLES

from .errors import KeypointError


@dataclass(frozen=True)
class ShapeLimits:
    """Smallest triangle accepted as non-degenerate.

    ``min_side_m``: two points closer than this (m) are coincident.
    ``min_height_m``: a triangle whose smallest altitude is below this (m) is collinear.
    """

    min_side_m: float = 0.005
    min_height_m: float = 0.002


def cross(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Cross product of two 3-vectors (``np.cross`` is ten times slower on one pair)."""
    return np.array([a[1] * b[2] - a[2] * b[1],
                     a[2] * b[0] - a[0] * b[2],
                     a[0] * b[1] - a[1] * b[0]])


MAX_COORDINATE_M = 1000.0
"""Largest coordinate (m) a keypoint may have in any frame: no cell keypoint is a kilometre
away, and far beyond it the triangle's squared lengths overflow float64."""


def as_triangle(points: np.ndarray) -> np.ndarray:
    """``points`` as a finite ``(3, 3)`` float array with every coordinate within
    ``MAX_COORDINATE_M``, or :class:`KeypointError`."""
    points = np.asarray(points, dtype=float)
    if points.shape != (3, 3):
        raise KeypointError(KeypointError.WRONG_SHAPE,
                            f"need 3 points {KEYPOINT_ROLES} of 3 coordinates, got shape "
                            f"{points.shape}")
    if not np.isfinite(points).all():
        bad = [KEYPOINT_ROLES[i] for i in np.flatnonzero(~np.isfinite(points).all(axis=1))]
        raise KeypointError(KeypointError.NON_FINITE, f"keypoints {bad} are not finite")
    check_in_range(points)
    return points


def check_in_range(points: np.ndarray, what: str = "keypoints") -> None:
    """:class:`KeypointError` (``out_of_range``) naming the roles of the finite ``(3, 3)``
    ``points`` that have a coordinate beyond ``MAX_COORDINATE_M``; ``what`` names them in
    the message."""
    too_far = np.abs(points).max(axis=1) > MAX_COORDINATE_M
    if too_far.any():
        bad = [KEYPOINT_ROLES[i] for i in np.flatnonzero(too_far)]
        raise KeypointError(KeypointError.OUT_OF_RANGE,
                            f"{what} {bad} have coordinates beyond {MAX_COORDINATE_M:g} m")


def side_lengths(points: np.ndarray) -> tuple[float, float, float]:
    """``|F-W|, |L-W|, |F-L|`` in metres."""
    f, l, w = points
    wf, wl, lf = f - w, l - w, f - l
    return math.sqrt(wf @ wf), math.sqrt(wl @ wl), math.sqrt(lf @ lf)


def check_shape(points: np.ndarray, limits: ShapeLimits = ShapeLimits()) -> np.ndarray:
    """Validate a triangle (shape, finiteness, coincident and collinear points) and return it."""
    points = as_triangle(points)
    sides = side_lengths(points)
    shortest = sides.index(min(sides))
    if sides[shortest] < limits.min_side_m:
        pair = (("functional_finger", "wrist"), ("little_finger", "wrist"),
                ("functional_finger", "little_finger"))[shortest]
        raise KeypointError(KeypointError.COINCIDENT,
                            f"{pair[0]} and {pair[1]} are {sides[shortest] * 1e3:.2f} mm apart "
                            f"(< {limits.min_side_m * 1e3:.2f} mm)")
    f, l, w = points
    normal = cross(f - w, l - w)
    height = math.sqrt(normal @ normal) / max(sides)
    if height < limits.min_height_m:
        raise KeypointError(KeypointError.COLLINEAR,
                            f"keypoints are collinear: smallest triangle height "
                            f"{height * 1e3:.2f} mm (< {limits.min_height_m * 1e3:.2f} mm)")
    return points


def triangle_frame(points: np.ndarray) -> np.ndarray:
    """4x4 pose of the paper's triangle frame in the points' frame.

    ``points`` must already be a valid triangle (:func:`check_shape`).
    """
    f, l, w = points
    return plane_frame(w, f - w, l - w)


def plane_frame(origin: np.ndarray, along: np.ndarray, towards: np.ndarray) -> np.ndarray:
    """4x4 frame at ``origin`` with x along ``along``, z = normalised ``along × towards``
    and y = z × x (``towards`` has y > 0). The vectors must span a plane."""
    x = along / math.sqrt(along @ along)
    z = cross(along, towards)
    z /= math.sqrt(z @ z)
    frame = np.empty((4, 4))
    frame[:3, 0] = x
    frame[:3, 1] = cross(z, x)
    frame[:3, 2] = z
    frame[:3, 3] = origin
    frame[3] = (0.0, 0.0, 0.0, 1.0)
    return frame


def relative_transform(object_points: np.ndarray,
                       hand_points: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """The paper's hand-object relative pose, both triangles in one world frame I.

    Returns ``(R, T)`` with ``R = (R_O^I)^-1 R_H^I`` and ``T = (T_O^I)^-1 (W - W_o)``,
    the difference ``W - W_o`` being a vector (so only the rotation of ``T_O^I`` acts):
    the hand frame H expressed in the object frame O.
    """
    object_frame = triangle_frame(check_shape(object_points))
    hand_frame = triangle_frame(check_shape(hand_points))
    rotation_o_t = object_frame[:3, :3].T
    rotation = rotation_o_t @ hand_frame[:3, :3]
    translation = rotation_o_t @ (hand_frame[:3, 3] - object_frame[:3, 3])
    return rotation, translation
