"""Choosing, per keypoint, the seen surface point or its far-side point.

One camera view lifts a keypoint whose contact is on the tool's hidden side onto the
surface in front of it; perception can also give the point a tool's thickness behind it
along the same ray (its far-side point). Which of the two is the contact is decided here,
by the grasp itself: of the up to 2^3 combinations, the one whose side lengths are
nearest (sum of squared differences, m^2) to those of the grasp type's calibrated contact
triangle, the triangle KGT places on the keypoints anyway. A far-side point that is not
finite or lies within ``SAME_POINT_M`` of its keypoint is no alternative; a tie keeps the
seen points. The chosen triangle is then planned and checked like any keypoint triangle:
nothing here relaxes a check, but a badly placed keypoint set gets up to eight chances to
fit the contact triangle instead of one.
"""
from __future__ import annotations

import itertools
from dataclasses import dataclass

import numpy as np

from mka_msgs_py.contract import KEYPOINT_ROLES, KEYPOINTS_WITH_FAR_SIDE_TOPIC

from .errors import KeypointError
from .triangle import as_triangle, check_in_range, side_lengths

SAME_POINT_M = 1e-9


@dataclass
class FarSideChoiceConfig:
    """``enabled``: plan from ``keypoints_topic`` (6 poses: the keypoints, then their
    far-side points), choosing per role with :func:`choose_sides`; otherwise from the
    keypoints alone."""

    enabled: bool = True
    keypoints_topic: str = KEYPOINTS_WITH_FAR_SIDE_TOPIC


@dataclass(frozen=True)
class SideChoice:
    """``points``: the chosen ``(3, 3)`` triangle (role order, the frame of the input);
    ``from_far_side``: per role, whether its far-side point was taken; ``side_error_m``:
    RMS difference of its side lengths from the contact triangle's (m)."""

    points: np.ndarray
    from_far_side: tuple[bool, ...]
    side_error_m: float

    @property
    def far_side_roles(self) -> tuple[str, ...]:
        """Roles whose far-side point was taken."""
        return tuple(role for role, far in zip(KEYPOINT_ROLES, self.from_far_side) if far)


def choose_sides(keypoints: np.ndarray, far_side: np.ndarray,
                 contact_triangle: np.ndarray) -> SideChoice:
    """The combination of ``keypoints`` and ``far_side`` points (both ``(3, 3)``, one frame,
    m) whose side lengths best match ``contact_triangle`` (``(3, 3)``, any frame, m). A
    far-side row that is not finite means none was estimated.
    :class:`~mka_grasp.errors.KeypointError` for keypoints that are not a finite
    ``(3, 3)`` array, far-side points of another shape, or a coordinate of either beyond
    ``triangle.MAX_COORDINATE_M``."""
    near = as_triangle(keypoints)
    far = np.asarray(far_side, dtype=float)
    if far.shape != near.shape:
        raise KeypointError(KeypointError.WRONG_SHAPE,
                            f"far-side points must have shape {near.shape}, got {far.shape}")
    distinct = np.isfinite(far).all(axis=1)
    check_in_range(np.where(distinct[:, None], far, 0.0), "far-side points of")
    distinct[distinct] = np.linalg.norm(far[distinct] - near[distinct], axis=1) > SAME_POINT_M
    options = [(False, True) if alternative else (False,) for alternative in distinct]
    combinations = np.array(list(itertools.product(*options)))          # (C, 3), seen first
    candidates = np.where(combinations[..., None], far[None], near[None])   # (C, 3, 3)
    target = np.array(side_lengths(np.asarray(contact_triangle, dtype=float)))
    errors = np.array([((np.array(side_lengths(c)) - target) ** 2).sum() for c in candidates])
    best = int(np.argmin(errors))                                       # first of a tie
    return SideChoice(candidates[best].copy(), tuple(bool(f) for f in combinations[best]),
                      float(np.sqrt(errors[best] / 3.0)))
