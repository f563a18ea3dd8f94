"""Plausibility of the calibrated hand-keypoint triangles (``config/cell_calibration.yaml``).

The triangles themselves are loaded by :func:`mka_msgs_py.calibration.load_calibration`;
this module checks that each is a usable hand triangle before any grasp is planned.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from mka_msgs_py.calibration import CellCalibration, HandTriangle, load_calibration

from .errors import CalibrationError, KeypointError
from .triangle import ShapeLimits, check_shape, side_lengths


@dataclass(frozen=True)
class TriangleLimits:
    """Plausible side lengths (m) of a hand triangle of an Inspire-sized hand.

    Every side |F-W|, |L-W|, |F-L| must lie in ``[min_side_m, max_side_m]`` and the
    smallest altitude must reach ``min_height_m``. The authors' index triangle has
    sides 0.160, 0.160 and 0.070 m.
    """

    min_side_m: float = 0.02
    max_side_m: float = 0.30
    min_height_m: float = 0.01


def check_hand_triangle(finger: str, triangle: HandTriangle,
                        limits: TriangleLimits = TriangleLimits()) -> np.ndarray:
    """The triangle's points ``(3, 3)`` in role order, or :class:`CalibrationError`."""
    try:
        points = check_shape(triangle.as_array(), ShapeLimits(limits.min_side_m,
                                                               limits.min_height_m))
    except KeypointError as error:
        raise CalibrationError(f"hand triangle {finger!r} is degenerate: {error}") from None
    sides = side_lengths(points)
    if max(sides) > limits.max_side_m:
        raise CalibrationError(
            f"hand triangle {finger!r} has sides |F-W|, |L-W|, |F-L| = "
            f"{[round(side, 4) for side in sides]} m; the longest exceeds {limits.max_side_m} m "
            f"(check the units: metres in tool0)")
    return points


def check_calibration(calibration: CellCalibration,
                      limits: TriangleLimits = TriangleLimits()) -> dict[str, np.ndarray]:
    """Check every calibrated triangle; return them as ``{finger: (3, 3) points in tool0}``."""
    if not calibration.triangles:
        raise CalibrationError("the calibration holds no hand triangle")
    return {finger: check_hand_triangle(finger, triangle, limits)
            for finger, triangle in calibration.triangles.items()}


def load_checked_calibration(name_or_path: str,
                             limits: TriangleLimits = TriangleLimits()
                             ) -> tuple[CellCalibration, dict[str, np.ndarray]]:
    """Load the calibration file and check its triangles."""
    calibration = load_calibration(name_or_path)
    return calibration, check_calibration(calibration, limits)
