"""Keypoint adjustment: least-squares rigid fit of the hand triangle onto the object keypoints.

The paper adjusts the three predicted object points onto a triangle congruent with
the hand's before building the object frame. The principled form is the rigid
transform G (rotation + translation, no scale; Kabsch) minimising
``sum_i |G p_i - q_i|^2`` for hand points ``p_i`` and object points ``q_i``; the
adjusted object points are ``G p_i``. With isotropic noise of sigma per coordinate,
9 measurements minus 6 pose parameters leave 3 degrees of freedom, so the RMS
residual per point, ``sqrt(sum_i |G p_i - q_i|^2 / 3)``, estimates sigma.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from .errors import KeypointError
from .triangle import ShapeLimits, check_shape, cross


@dataclass(frozen=True)
class FitConfig:
    """Acceptance limits of the fit.

    ``max_residual_m``: largest RMS residual per point (m) accepted; above it the
    predicted keypoints do not match the hand triangle and no grasp is produced.
    ``min_side_m`` / ``min_height_m``: degeneracy limits of the object keypoints (m),
    see :class:`mka_grasp.triangle.ShapeLimits`.
    """

    max_residual_m: float = 0.02
    min_side_m: float = ShapeLimits.min_side_m
    min_height_m: float = ShapeLimits.min_height_m

    @property
    def shape_limits(self) -> ShapeLimits:
        return ShapeLimits(self.min_side_m, self.min_height_m)


@dataclass(frozen=True)
class TriangleFit:
    """Result of fitting hand points (frame A) onto object points (frame B).

    ``transform``: 4x4 ``T_B_A`` mapping the hand points onto the object points.
    ``adjusted``: ``(3, 3)`` adjusted object points ``T_B_A p_i`` in B (role order).
    ``residuals``: ``(3,)`` distance (m) of each object point from its adjusted point.
    ``rms_residual``: RMS residual per point (m).
    """

    transform: np.ndarray
    adjusted: np.ndarray
    residuals: np.ndarray
    rms_residual: float


def fit_triangle(hand_points: np.ndarray, object_points: np.ndarray,
                 config: FitConfig = FitConfig()) -> TriangleFit:
    """Kabsch fit of ``hand_points`` onto ``object_points`` (both ``(3, 3)``, role order, m).

    Raises :class:`KeypointError` for a wrong shape, non-finite values, coincident or
    collinear object points, or an RMS residual above ``config.max_residual_m``.
    The hand points are trusted (validated at calibration load).
    """
    target = check_shape(object_points, config.shape_limits)
    source = np.asarray(hand_points, dtype=float)
    source_centre, target_centre = source.sum(axis=0) / 3.0, target.sum(axis=0) / 3.0
    covariance = (source - source_centre).T @ (target - target_centre)
    u, _, vt = np.linalg.svd(covariance)
    rotation = (u @ vt).T
    if cross(rotation[0], rotation[1]) @ rotation[2] < 0.0:
        vt[2] = -vt[2]
        rotation = (u @ vt).T
    transform = np.empty((4, 4))
    transform[:3, :3] = rotation
    transform[:3, 3] = target_centre - rotation @ source_centre
    transform[3] = (0.0, 0.0, 0.0, 1.0)
    adjusted = source @ rotation.T + transform[:3, 3]
    offsets = adjusted - target
    squared = (offsets * offsets).sum(axis=1)
    rms = math.sqrt(squared.sum() / 3.0)
    if rms > config.max_residual_m:
        raise KeypointError(KeypointError.RESIDUAL,
                            f"keypoints do not match the hand triangle: RMS residual "
                            f"{rms * 1e3:.1f} mm > {config.max_residual_m * 1e3:.1f} mm")
    return TriangleFit(transform, adjusted, np.sqrt(squared), rms)
