"""Far-side points: where a keypoint would lie if its contact is on the tool's hidden side.

A 2-D keypoint on a contact the camera cannot see (the little finger under a drill's grip,
the thumb behind a flashlight's barrel) is lifted onto the surface in front of it, up to a
tool's thickness from the contact. One RGB-D view cannot tell which keypoints are hidden,
but it can say where the hidden alternative would be: for a locally cylindrical part whose
axis lies across the view ray, a ray at lateral offset ``s`` from the axis leaves a part of
radius ``r`` a chord ``2 sqrt(r^2 - s^2)`` behind where it entered.

:class:`FarSideEstimator` measures ``r`` and ``s`` on the object mask around each keypoint:
the principal axis of the mask pixels in a ``(2 window_px + 1)^2`` window is the part's
local long axis; walking from the keypoint along its normal both ways until the mask ends
gives the part's width across it (``a + b + 1`` px) and the keypoint's offset from its
middle (``|a - b| / 2`` px), turned into metres at the keypoint's depth with ``fx``. The
far-side point is the lifted point moved along its camera ray by the chord. Which of the
near and far points a grasp uses is not decided here (the grasp planner chooses the
combination that fits its contact triangle). Camera optical frame, metres; pixels ``(u, v)``.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from mka_msgs_py.camera_info import Intrinsics

from .lifting import LiftedKeypoints


@dataclass
class FarSideConfig:
    """``enabled``: estimate far-side points (keypoint_node then also publishes them);
    ``window_px``: half-width of the mask window that gives the local long axis, px;
    ``min_window_pixels``: fewer mask pixels in that window give no estimate;
    ``max_walk_px``: the walk across the mask stops after this many pixels each way."""

    enabled: bool = True
    window_px: int = 25
    min_window_pixels: int = 5
    max_walk_px: int = 200

    def __post_init__(self) -> None:
        if self.window_px < 1 or self.min_window_pixels < 2 or self.max_walk_px < 1:
            raise ValueError(f"far_side needs window_px >= 1, min_window_pixels >= 2 and "
                             f"max_walk_px >= 1, got {self.window_px}, "
                             f"{self.min_window_pixels} and {self.max_walk_px}")


def _run_length(mask: np.ndarray, start: np.ndarray, step: np.ndarray, limit: int) -> int:
    """Consecutive mask pixels met walking from ``start`` (u, v) by ``step`` (px), at most
    ``limit``; leaving the image ends the walk."""
    height, width = mask.shape
    points = np.rint(start + np.arange(1, limit + 1)[:, None] * step).astype(int)
    inside = ((points[:, 0] >= 0) & (points[:, 0] < width)
              & (points[:, 1] >= 0) & (points[:, 1] < height))
    inside[inside] = mask[points[inside, 1], points[inside, 0]]
    return limit if inside.all() else int(np.argmin(inside))


def local_width(mask: np.ndarray, pixel: np.ndarray, config: FarSideConfig
                ) -> tuple[float, float] | None:
    """``(width_px, offset_px)`` of ``mask`` across its local long axis through ``pixel``
    (u, v): the number of mask pixels on that line and the pixel's distance from their
    middle; ``None`` when the window holds fewer than ``min_window_pixels``."""
    height, width = mask.shape
    u, v = float(pixel[0]), float(pixel[1])
    r = config.window_px
    r0, r1 = max(0, int(v) - r), min(height, int(v) + r + 1)
    c0, c1 = max(0, int(u) - r), min(width, int(u) + r + 1)
    rows, cols = np.nonzero(mask[r0:r1, c0:c1])
    if rows.size < config.min_window_pixels:
        return None
    spread = np.stack([cols + c0, rows + r0], axis=1).astype(float)
    spread -= spread.mean(axis=0)
    axis = np.linalg.eigh(spread.T @ spread)[1][:, 1]
    normal = np.array([-axis[1], axis[0]])
    start = np.array([u, v])
    ahead = _run_length(mask, start, normal, config.max_walk_px)
    behind = _run_length(mask, start, -normal, config.max_walk_px)
    return float(ahead + behind + 1), abs(ahead - behind) / 2.0


class FarSideEstimator:
    """Far-side points of lifted keypoints (see the module docstring)."""

    def __init__(self, config: FarSideConfig) -> None:
        self.config = config

    def estimate(self, pixels: np.ndarray, lifted: LiftedKeypoints, intrinsics: Intrinsics,
                 object_mask: np.ndarray) -> np.ndarray:
        """``(K, 3)`` far-side points in the camera frame (m) of ``lifted`` (the lift of
        ``pixels`` ``(K, 2)``); NaN rows where a keypoint is invalid, the window holds too
        little of ``object_mask`` or estimation is disabled."""
        pixels = np.asarray(pixels, dtype=float).reshape(-1, 2)
        far = np.full((len(pixels), 3), np.nan)
        if not self.config.enabled:
            return far
        mask = np.asarray(object_mask, dtype=bool)
        for index in np.flatnonzero(lifted.valid):
            measured = local_width(mask, pixels[index], self.config)
            if measured is None:
                continue
            width_px, offset_px = measured
            near = lifted.points[index]
            metres_per_px = near[2] / intrinsics.fx
            radius, offset = 0.5 * width_px * metres_per_px, offset_px * metres_per_px
            chord = 2.0 * np.sqrt(max(radius * radius - offset * offset, 0.0))
            far[index] = near + chord * near / np.linalg.norm(near)
        return far
