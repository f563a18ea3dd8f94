"""The result every mask source returns, and splitting one object mask into S regions."""
from __future__ import annotations

from dataclasses import dataclass
from typing import Protocol

import numpy as np

from mka_msgs_py.camera_info import Intrinsics


@dataclass(frozen=True)
class ObjectMasks:
    """``object_mask`` ``(H, W)`` bool, ``regions`` ``(S, H, W)`` bool (LMSC input),
    ``prompt`` ``(u, v)`` pixel that located the object, and the producing ``source``."""

    object_mask: np.ndarray
    regions: np.ndarray
    prompt: tuple[float, float]
    source: str


class MaskSource(Protocol):
    """``masks(rgb, depth_m, intrinsics) -> ObjectMasks``; raises ``NoObjectError``."""

    def masks(self, rgb: np.ndarray, depth_m: np.ndarray, intrinsics: Intrinsics) -> ObjectMasks:
        ...


def split_along_principal_axis(mask: np.ndarray, parts: int,
                               pixels: tuple[np.ndarray, np.ndarray] | None = None) -> np.ndarray:
    """``(parts, H, W)`` masks slicing ``mask`` into equal-area bands along its long axis.

    ``pixels``: ``np.nonzero(mask)`` when the caller has it already (saves a pass)."""
    rows, cols = np.nonzero(mask) if pixels is None else pixels
    regions = np.zeros((parts, *mask.shape), dtype=bool)
    if rows.size == 0:
        return regions
    points = np.stack([cols, rows], axis=1).astype(float)
    centred = points - points.mean(axis=0)
    axis = np.linalg.svd(centred, full_matrices=False)[2][0] if rows.size > 1 else np.array([1.0, 0])
    order = np.argsort(centred @ axis, kind="stable")
    for index, chunk in enumerate(np.array_split(order, parts)):
        regions[index, rows[chunk], cols[chunk]] = True
    return regions


def area_ratio_ok(mask: np.ndarray, min_ratio: float, max_ratio: float) -> bool:
    """Whether ``mask`` covers between ``min_ratio`` and ``max_ratio`` of the image."""
    ratio = float(mask.sum()) / mask.size
    return min_ratio <= ratio <= max_ratio
