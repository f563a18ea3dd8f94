"""Keypoints to a heatmap, as the FAH annotation and the authors' scoring draw them.

Each keypoint becomes a filled regular polygon (5 vertices, radius ≈ 50 px at 448 px)
and the sum is Gaussian-blurred (σ ≈ 22.7 px at 448 px). Both lengths are given as a
fraction of the image's shorter side so that any image size draws the same shape.
``mka-sim-fah`` renders its ground truth with the same function.
"""
from __future__ import annotations

from dataclasses import dataclass

import cv2
import numpy as np


@dataclass(frozen=True)
class HeatmapConfig:
    """Shape of one drawn keypoint.

    polygon_vertices: vertices of the regular polygon drawn per keypoint.
    radius_frac: polygon radius as a fraction of the shorter image side (50/448 at 448 px).
    sigma_frac: Gaussian blur σ as a fraction of the shorter image side (22.7/448).
    """

    polygon_vertices: int = 5
    radius_frac: float = 50.0 / 448.0
    sigma_frac: float = 22.7 / 448.0


def keypoints_to_heatmap(points_xy: np.ndarray, shape: tuple[int, int],
                         config: HeatmapConfig = HeatmapConfig()) -> np.ndarray:
    """Render keypoints (K×2, pixel x/y = column/row) into a float map in [0, 1] of ``shape`` (H, W).

    Points outside the image still contribute the part of their polygon that is inside.
    An empty point list gives an all-zero map.
    """
    points = np.asarray(points_xy, dtype=np.float64).reshape(-1, 2)
    if not np.all(np.isfinite(points)):
        raise ValueError("keypoints must be finite pixel coordinates")
    height, width = int(shape[0]), int(shape[1])
    side = min(height, width)
    canvas = np.zeros((height, width), dtype=np.float32)
    angles = 2.0 * np.pi * np.arange(config.polygon_vertices) / config.polygon_vertices - np.pi / 2
    offsets = config.radius_frac * side * np.stack([np.cos(angles), np.sin(angles)], axis=1)
    for point in points:
        layer = np.zeros_like(canvas)
        polygon = np.round(point + offsets).astype(np.int32)
        cv2.fillPoly(layer, [polygon], 1.0)
        canvas += layer
    sigma = config.sigma_frac * side
    if sigma > 0:
        canvas = cv2.GaussianBlur(canvas, (0, 0), sigmaX=sigma, sigmaY=sigma,
                                  borderType=cv2.BORDER_CONSTANT)
    peak = float(canvas.max())
    return canvas / peak if peak > 0 else canvas


def heatmap_to_uint8(heatmap: np.ndarray) -> np.ndarray:
    """A [0, 1] map stored the FAH way: uint8 0..255."""
    return np.clip(np.round(np.asarray(heatmap) * 255.0), 0, 255).astype(np.uint8)
