"""Object masks from aligned depth alone: RANSAC support plane, blobs above it, one object.

1. Back-project valid depth (every ``stride``-th pixel) and fit the dominant plane with
   RANSAC (``plane_threshold_m`` inlier distance; at most ``ransac_iterations`` hypotheses,
   fewer once ``ransac_confidence`` is reached for the best inlier fraction found), refined
   by least squares on its inliers. The height above it is computed per pixel from the
   camera rays, without building a full point cloud.
2. Pixels whose points lie between ``min_height_m`` and ``max_height_m`` on the camera
   side of the plane are object candidates; opening/closing (``*_kernel_px``) cleans them.
3. 8-connected components whose area ratio is within [``min_area_ratio``,
   ``max_area_ratio``] are kept; the one nearest the image centre (``selection="center"``)
   or the camera (``"nearest"``, median depth) is the object.
4. The object is split into ``num_regions`` equal-area bands along its long axis.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import cv2
import numpy as np

from mka_msgs_py.camera_info import Intrinsics

from ..errors import NoObjectError
from .regions import ObjectMasks, split_along_principal_axis

SELECTIONS = ("center", "nearest")


@dataclass
class DepthMaskConfig:
    """Depth mask source parameters (metres, pixels, ratios of the image area)."""

    num_regions: int = 3
    stride: int = 4
    ransac_iterations: int = 150
    ransac_confidence: float = 0.999
    plane_threshold_m: float = 0.008
    min_height_m: float = 0.012
    max_height_m: float = 0.4
    min_depth_m: float = 0.1
    max_depth_m: float = 3.0
    open_kernel_px: int = 3
    close_kernel_px: int = 5
    min_area_ratio: float = 0.002
    max_area_ratio: float = 0.4
    selection: str = "center"
    seed: int = 0

    def validate(self) -> None:
        if self.selection not in SELECTIONS:
            raise ValueError(f"depth mask selection {self.selection!r} is not one of {SELECTIONS}")
        if self.num_regions < 1 or self.stride < 1 or self.ransac_iterations < 1:
            raise ValueError("num_regions, stride and ransac_iterations must be >= 1")
        if not 0.0 < self.ransac_confidence <= 1.0:
            raise ValueError(f"ransac_confidence must be in (0, 1], got {self.ransac_confidence} "
                             "(1 scores all ransac_iterations hypotheses)")


def pixel_rays(intrinsics: Intrinsics, height: int, width: int) -> tuple[np.ndarray, np.ndarray]:
    """``x / z`` per column ``(W,)`` and ``y / z`` per row ``(H,)`` of the camera rays
    (float32, the precision of the depth image); a
    pixel's point is ``depth * (rx[u], ry[v], 1)``. Lens distortion is ignored, which only
    matters for segmentation at the image borders."""
    return (((np.arange(width) - intrinsics.cx) / intrinsics.fx).astype(np.float32),
            ((np.arange(height) - intrinsics.cy) / intrinsics.fy).astype(np.float32))


def refine_plane(inliers: np.ndarray) -> tuple[np.ndarray, float]:
    """Least-squares plane ``n . p + d = 0`` through ``inliers`` ``(P, 3)``: ``n`` is the
    eigenvector of the smallest eigenvalue of their 3x3 scatter (float64), ``d > 0``."""
    inliers = np.asarray(inliers, dtype=np.float64)
    centroid = inliers.mean(axis=0)
    centred = inliers - centroid
    normal = np.linalg.eigh(centred.T @ centred)[1][:, 0]
    offset = -normal @ centroid
    return (normal, offset) if offset > 0 else (-normal, -offset)


def hypotheses_needed(inlier_ratio: float, confidence: float, sample_size: int = 3) -> float:
    """Hypotheses after which, with probability ``confidence``, at least one was drawn from
    inliers alone when a fraction ``inlier_ratio`` of the points are inliers:
    ``log(1 - confidence) / log(1 - inlier_ratio ** sample_size)`` (the adaptive stop of
    Hartley & Zisserman, Multiple View Geometry, 2nd ed., Sec. 4.7.1); ``inf`` for
    ``confidence`` 1 or no inliers, 1 when every point is an inlier."""
    all_inliers = inlier_ratio ** sample_size
    if confidence >= 1.0 or all_inliers <= 0.0:
        return math.inf
    if all_inliers >= 1.0:
        return 1.0
    return math.log(1.0 - confidence) / math.log(1.0 - all_inliers)


def fit_plane_ransac(points: np.ndarray, threshold: float, iterations: int,
                     rng: np.random.Generator, block: int = 8,
                     confidence: float = 1.0) -> tuple[np.ndarray, float]:
    """Plane ``n . p + d = 0`` (unit ``n``, ``d > 0``: camera on the positive side).

    Hypotheses are planes through 3 distinct points drawn in turn from ``rng``, scored
    ``block`` at a time as one ``(block, P)`` residual matrix in the points' dtype (float32
    points: half the memory traffic; the block stays in the CPU cache). After each block
    the best inlier fraction so far gives :func:`hypotheses_needed` for ``confidence``;
    drawing stops once that many (or ``iterations``) were scored, so ``confidence`` 1
    scores all ``iterations``. The first hypothesis with the most points closer than
    ``threshold`` wins (the counts are those of one hypothesis at a time) and is refined
    by least squares (:func:`refine_plane`) on its inliers.
    """
    if len(points) < 3:
        raise NoObjectError(f"only {len(points)} valid depth points: cannot fit the support plane")
    columns = np.ascontiguousarray(points.T)                           # (3, P)
    residuals = np.empty((min(block, iterations), len(points)), dtype=points.dtype)
    inside = np.empty(residuals.shape, dtype=bool)
    best_count, best = -1, None
    scored, needed = 0, float(iterations)
    while scored < min(iterations, needed):
        size = min(block, iterations - scored)
        samples = points[np.array([rng.choice(len(points), 3, replace=False)
                                   for _ in range(size)])]           # (size, 3, 3)
        scored += size
        normals = np.cross(samples[:, 1] - samples[:, 0], samples[:, 2] - samples[:, 0])
        norms = np.linalg.norm(normals, axis=1)
        usable = norms >= 1e-12
        if not usable.any():
            continue
        normals, samples = normals[usable] / norms[usable, None], samples[usable]
        offsets = np.einsum("ij,ij->i", normals, samples[:, 0])
        residual, near = residuals[:len(normals)], inside[:len(normals)]
        np.matmul(normals, columns, out=residual)
        residual -= offsets[:, None]
        np.abs(residual, out=residual)
        np.less(residual, threshold, out=near)
        counts = [np.count_nonzero(row) for row in near]             # 1-D counts are SIMD
        winner = int(np.argmax(counts))
        if counts[winner] > best_count:
            best_count, best = counts[winner], (normals[winner], offsets[winner])
            needed = hypotheses_needed(best_count / len(points), confidence)
    if best is None:
        raise NoObjectError("RANSAC found no support plane (degenerate depth)")
    normal, offset = best
    return refine_plane(points[np.abs(points @ normal - offset) < threshold])


class DepthMaskSource:
    """:class:`~.regions.MaskSource` from depth; see the module docstring."""

    name = "depth"

    def __init__(self, config: DepthMaskConfig | None = None) -> None:
        self.config = config or DepthMaskConfig()
        self.config.validate()

    def object_mask(self, depth_m: np.ndarray, intrinsics: Intrinsics) -> np.ndarray:
        """The selected object's ``(H, W)`` mask; raises :class:`NoObjectError` with a reason."""
        return self._object(depth_m, intrinsics)[0]

    def _object(self, depth_m: np.ndarray, intrinsics: Intrinsics
                ) -> tuple[np.ndarray, tuple[slice, slice]]:
        """The object's mask and its bounding box as ``(rows, columns)`` slices (from the
        connected components' stats, so later passes need not scan the whole frame)."""
        c = self.config
        ray_x, ray_y = pixel_rays(intrinsics, *depth_m.shape)
        with np.errstate(invalid="ignore"):
            usable = np.isfinite(depth_m) & (depth_m >= c.min_depth_m) & (depth_m <= c.max_depth_m)
        step = c.stride
        coarse, coarse_usable = depth_m[::step, ::step], usable[::step, ::step]
        sampled = np.stack([coarse * ray_x[None, ::step], coarse * ray_y[::step, None], coarse],
                           axis=-1)[coarse_usable]
        normal, offset = fit_plane_ransac(sampled, c.plane_threshold_m, c.ransac_iterations,
                                          np.random.default_rng(c.seed),
                                          confidence=c.ransac_confidence)
        n_x, n_y, n_z = normal.astype(depth_m.dtype)                      # float32 depth: float32
        height = n_x * ray_x[None, :] + n_y * ray_y[:, None]   # height > 0 on the camera side,
        height += n_z                                           # computed in place
        with np.errstate(invalid="ignore"):
            np.multiply(depth_m, height, out=height)
        height += offset
        above = usable & (height >= c.min_height_m) & (height <= c.max_height_m)
        mask = above.astype(np.uint8)
        if c.open_kernel_px > 1:
            mask = cv2.morphologyEx(mask, cv2.MORPH_OPEN, np.ones((c.open_kernel_px,) * 2, np.uint8))
        if c.close_kernel_px > 1:
            mask = cv2.morphologyEx(mask, cv2.MORPH_CLOSE, np.ones((c.close_kernel_px,) * 2, np.uint8))
        count, labels, stats, centroids = cv2.connectedComponentsWithStats(mask, connectivity=8)
        ratios = stats[:, cv2.CC_STAT_AREA] / mask.size
        blobs = [label for label in range(1, count)
                 if c.min_area_ratio <= ratios[label] <= c.max_area_ratio]
        if not blobs:
            raise NoObjectError(f"no object above the support plane: {count - 1} blobs, none with "
                                f"an area ratio in [{c.min_area_ratio}, {c.max_area_ratio}]")
        if c.selection == "center":
            centre = np.array([(depth_m.shape[1] - 1) / 2, (depth_m.shape[0] - 1) / 2])
            best = min(blobs, key=lambda label: np.linalg.norm(centroids[label] - centre))
        else:
            best = min(blobs, key=lambda label: float(np.nanmedian(depth_m[labels == label])))
        left, top, box_width, box_height = (int(stats[best, field]) for field in (
            cv2.CC_STAT_LEFT, cv2.CC_STAT_TOP, cv2.CC_STAT_WIDTH, cv2.CC_STAT_HEIGHT))
        box = (slice(top, top + box_height), slice(left, left + box_width))
        mask = np.zeros(labels.shape, dtype=bool)
        np.equal(labels[box], best, out=mask[box])
        return mask, box

    def masks(self, rgb: np.ndarray, depth_m: np.ndarray, intrinsics: Intrinsics) -> ObjectMasks:
        intrinsics.check_image_size(depth_m.shape[1], depth_m.shape[0])
        mask, (box_rows, box_cols) = self._object(depth_m, intrinsics)
        rows, cols = np.nonzero(mask[box_rows, box_cols])   # row-major, as over the frame
        rows += box_rows.start
        cols += box_cols.start
        centroid = np.array([cols.mean(), rows.mean()])
        nearest = np.argmin((cols - centroid[0]) ** 2 + (rows - centroid[1]) ** 2)
        return ObjectMasks(mask, split_along_principal_axis(mask, self.config.num_regions,
                                                            (rows, cols)),
                           (float(cols[nearest]), float(rows[nearest])), self.name)
