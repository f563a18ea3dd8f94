"""Lifting 2D keypoints to 3D with aligned depth and the colour intrinsics.

Depth is in metres with NaN for invalid pixels (see ``mka_msgs_py.images.depth_to_metres``
for 16UC1 mm / 32FC1 m messages). Around each keypoint, the valid depth values of a
``(2r+1)^2`` window (restricted to the object mask when one is given) are reduced with the
median, ``r`` the smallest half-width from ``min_window_px`` to ``window_px`` at which at
least ``min_valid_fraction`` of the window is valid; none such makes the keypoint invalid,
with a reason. A lens model that does not invert over the image
(:func:`check_lens_model`) is refused with a ``ValueError``. Deprojection uses the full distortion model
(``cv2.undistortPoints`` iterated to 1e-14; ``cv2.fisheye`` for ``equidistant``), in the colour optical
frame (x right, y down, z forward), metres. Pixel ``(u, v)`` is the column/row index,
whose centre is the integer coordinate, as in ROS CameraInfo.
"""
from __future__ import annotations

from dataclasses import dataclass

import cv2
import numpy as np

from mka_msgs_py.calibration import CellCalibration
from mka_msgs_py.camera_info import Intrinsics
from mka_msgs_py.poses import transform_points

_UNDISTORT_CRITERIA = (cv2.TERM_CRITERIA_COUNT | cv2.TERM_CRITERIA_EPS, 100, 1e-14)


@dataclass
class LiftingConfig:
    """``min_window_px`` / ``window_px``: smallest / largest half-width of the depth window,
    pixels. The window grows from the smallest until ``min_valid_fraction`` of it is usable:
    a keypoint on the object reads the 3x3 median around it (``min_window_px`` 1, ~4 mm at
    0.9 m, small enough to stay on a 5 mm switch pad), one just off the object mask or on a
    hole reads a wider one (up to 9x9); depth limits in metres;
    ``max_undistortion_error_px``: largest pixel error of undistorting and re-distorting
    points over the image; ``max_distortion_scale``: largest factor by which distortion may
    stretch or shrink a pixel's distance from the principal point; beyond either the lens
    model is refused (see :func:`check_lens_model`)."""

    min_window_px: int = 1
    window_px: int = 4
    min_valid_fraction: float = 0.25
    min_depth_m: float = 0.1
    max_depth_m: float = 5.0
    max_undistortion_error_px: float = 0.5
    max_distortion_scale: float = 2.0

    def __post_init__(self) -> None:
        if not 0 <= self.min_window_px <= self.window_px:
            raise ValueError(f"lifting windows must satisfy 0 <= min_window_px "
                             f"({self.min_window_px}) <= window_px ({self.window_px})")


@dataclass(frozen=True)
class LiftedKeypoints:
    """``points`` ``(K, 3)`` metres in the camera frame (NaN where invalid), ``depth_m``
    ``(K,)``, ``valid`` ``(K,)`` and a ``reasons`` entry per keypoint (``""`` when valid)."""

    points: np.ndarray
    depth_m: np.ndarray
    valid: np.ndarray
    reasons: tuple[str, ...]

    @property
    def all_valid(self) -> bool:
        return bool(self.valid.all())

    def transformed(self, parent_from_camera: np.ndarray) -> np.ndarray:
        """The points expressed in another frame (``T_parent_camera`` 4x4)."""
        return transform_points(parent_from_camera, self.points)


def sample_depth(depth_m: np.ndarray, pixel: np.ndarray, config: LiftingConfig,
                 mask: np.ndarray | None = None) -> tuple[float, str]:
    """Median valid depth of the smallest window around ``pixel`` ``(u, v)`` (half-width
    ``min_window_px`` .. ``window_px``) that is at least ``min_valid_fraction`` usable;
    ``(nan, reason)`` when even the largest is not."""
    height, width = depth_m.shape
    u, v = int(round(float(pixel[0]))), int(round(float(pixel[1])))
    if not (0 <= u < width and 0 <= v < height):
        return float("nan"), f"pixel ({u}, {v}) is outside the {width}x{height} depth image"
    for r in range(config.min_window_px, config.window_px + 1):
        rows, cols = slice(max(0, v - r), v + r + 1), slice(max(0, u - r), u + r + 1)
        window = depth_m[rows, cols]
        usable = np.isfinite(window) & (window >= config.min_depth_m) & (window <= config.max_depth_m)
        if mask is not None:
            usable &= mask[rows, cols]
        needed = max(1, int(np.ceil(config.min_valid_fraction * (2 * r + 1) ** 2)))
        count = int(usable.sum())
        if count >= needed:
            return float(np.median(window[usable])), ""
    return float("nan"), (f"only {count} valid depth pixels around ({u}, {v}), need {needed} "
                          f"(holes, out of range {config.min_depth_m}-{config.max_depth_m} m"
                          f"{', or off the object mask' if mask is not None else ''})")


def normalised_rays(pixels: np.ndarray, intrinsics: Intrinsics) -> np.ndarray:
    """``(K, 2)`` pixels -> ``(K, 2)`` undistorted normalised coordinates ``(x/z, y/z)``."""
    pixels = np.asarray(pixels, dtype=np.float64).reshape(-1, 1, 2)
    if not intrinsics.has_distortion:
        return np.stack([(pixels[:, 0, 0] - intrinsics.cx) / intrinsics.fx,
                         (pixels[:, 0, 1] - intrinsics.cy) / intrinsics.fy], axis=1)
    if intrinsics.distortion_model == "equidistant":
        rays = cv2.fisheye.undistortPoints(pixels, intrinsics.k, intrinsics.distortion[:4],
                                           criteria=_UNDISTORT_CRITERIA)
    else:
        rays = cv2.undistortPoints(pixels, intrinsics.k, intrinsics.distortion, None, None, None,
                                   _UNDISTORT_CRITERIA)
    return rays.reshape(-1, 2)


def _distort(rays: np.ndarray, intrinsics: Intrinsics) -> np.ndarray:
    """``(K, 2)`` normalised coordinates -> ``(K, 2)`` distorted pixels."""
    points = np.hstack([rays, np.ones((len(rays), 1))]).reshape(-1, 1, 3)
    zero = np.zeros(3)
    if intrinsics.distortion_model == "equidistant":
        pixels, _ = cv2.fisheye.projectPoints(points, zero, zero, intrinsics.k,
                                              np.asarray(intrinsics.distortion[:4], float))
    else:
        pixels, _ = cv2.projectPoints(points, zero, zero, intrinsics.k,
                                      np.asarray(intrinsics.distortion, float))
    return pixels.reshape(-1, 2)


def check_lens_model(intrinsics: Intrinsics, config: LiftingConfig, grid: int = 9) -> None:
    """Raise ``ValueError`` unless the distortion model is plausible over the whole image.

    A ``grid`` x ``grid`` lattice of pixels spanning the image (for ``equidistant``, its
    part inside the circle inscribed around the principal point) is undistorted to rays and
    distorted back. A non-finite ray, a round trip off by more than
    ``config.max_undistortion_error_px`` (the coefficients fold the image), or a pixel whose
    distance from the principal point (in focal lengths; its angle for ``equidistant``)
    changes by more than ``config.max_distortion_scale`` either way (the whole image
    squeezed into a few degrees: keypoints would collapse) refuses the CameraInfo.
    """
    if not intrinsics.has_distortion:
        return
    u, v = np.meshgrid(np.linspace(0.0, intrinsics.width - 1.0, grid),
                       np.linspace(0.0, intrinsics.height - 1.0, grid))
    pixels = np.stack([u.ravel(), v.ravel()], axis=1)
    if intrinsics.distortion_model == "equidistant":  # a fisheye's corners may lie past 90 deg
        radius = min(intrinsics.cx, intrinsics.cy, intrinsics.width - 1.0 - intrinsics.cx,
                     intrinsics.height - 1.0 - intrinsics.cy)
        pixels = pixels[np.hypot(pixels[:, 0] - intrinsics.cx,
                                 pixels[:, 1] - intrinsics.cy) <= radius]
    try:
        rays = normalised_rays(pixels, intrinsics)
        back = _distort(rays, intrinsics) if np.all(np.isfinite(rays)) else None
    except cv2.error as error:
        raise ValueError(f"CameraInfo distortion {intrinsics.distortion_model!r} "
                         f"{intrinsics.distortion.tolist()} is unusable: {error}") from error
    if back is None or not np.all(np.isfinite(back)):
        raise ValueError(f"CameraInfo distortion {intrinsics.distortion.tolist()} maps image "
                         "pixels to non-finite rays")
    errors = np.linalg.norm(back - pixels, axis=1)
    worst = int(np.argmax(errors))
    if errors[worst] > config.max_undistortion_error_px:
        u, v = pixels[worst]
        raise ValueError(f"CameraInfo distortion {intrinsics.distortion.tolist()} is not "
                         f"invertible over the image: pixel ({u:.1f}, {v:.1f}) comes "
                         f"back {errors[worst]:.3g} px off (max_undistortion_error_px "
                         f"{config.max_undistortion_error_px})")
    distorted = np.hypot((pixels[:, 0] - intrinsics.cx) / intrinsics.fx,
                         (pixels[:, 1] - intrinsics.cy) / intrinsics.fy)
    undistorted = np.hypot(rays[:, 0], rays[:, 1])
    if intrinsics.distortion_model == "equidistant":
        undistorted = np.arctan(undistorted)
    away = distorted > 1e-3
    scale = undistorted[away] / distorted[away]
    if scale.size and not (1.0 / config.max_distortion_scale <= scale.min()
                           and scale.max() <= config.max_distortion_scale):
        extreme = scale.min() if scale.min() < 1.0 / scale.max() else scale.max()
        raise ValueError(f"CameraInfo distortion {intrinsics.distortion.tolist()} scales the "
                         f"image radius by {extreme:.3g} (max_distortion_scale "
                         f"{config.max_distortion_scale}): implausible lens model")


def deproject(pixels: np.ndarray, depth_m: np.ndarray, intrinsics: Intrinsics) -> np.ndarray:
    """Pixels ``(K, 2)`` with depths ``(K,)`` (z, metres) -> camera-frame points ``(K, 3)``."""
    rays = normalised_rays(pixels, intrinsics)
    depth_m = np.asarray(depth_m, dtype=np.float64).reshape(-1, 1)
    return np.hstack([rays * depth_m, depth_m])


def lift_keypoints(pixels: np.ndarray, depth_m: np.ndarray, intrinsics: Intrinsics,
                   config: LiftingConfig | None = None, mask: np.ndarray | None = None
                   ) -> LiftedKeypoints:
    """Lift ``(K, 2)`` keypoints with a metres depth image aligned to the colour image."""
    config = config or LiftingConfig()
    depth_m = np.asarray(depth_m)
    if depth_m.ndim != 2 or not np.issubdtype(depth_m.dtype, np.floating):
        raise ValueError(f"depth must be a (H, W) float image in metres, got {depth_m.dtype} "
                         f"{depth_m.shape}")
    intrinsics.check_image_size(depth_m.shape[1], depth_m.shape[0])
    check_lens_model(intrinsics, config)
    pixels = np.asarray(pixels, dtype=np.float64).reshape(-1, 2)
    samples = [sample_depth(depth_m, pixel, config, mask) for pixel in pixels]
    depths = np.array([z for z, _ in samples])
    reasons = tuple(reason for _, reason in samples)
    valid = np.array([not reason for reason in reasons])
    points = np.full((len(pixels), 3), np.nan)
    if valid.any():
        points[valid] = deproject(pixels[valid], depths[valid], intrinsics)
    return LiftedKeypoints(points, depths, valid, reasons)


class KeypointLifter:
    """Colour-image pixels -> 3-D points in ``output_frame``, as the predictor lifts its
    keypoints: :func:`lift_keypoints` with ``config`` (the depth read only on the object
    mask's pixels when ``object_only``), then the calibration's extrinsic.
    ``output_frame`` is the calibration's base frame or its camera frame."""

    def __init__(self, config: LiftingConfig, calibration: CellCalibration, output_frame: str,
                 object_only: bool = True) -> None:
        if output_frame == calibration.camera_frame:
            self.output_from_camera = np.eye(4)
        elif output_frame == calibration.base_frame:
            self.output_from_camera = calibration.base_from_camera
        else:
            raise ValueError(f"output_frame {output_frame!r} must be the calibration's base "
                             f"frame {calibration.base_frame!r} or camera frame "
                             f"{calibration.camera_frame!r}")
        self.config, self.calibration, self.object_only = config, calibration, object_only

    def lift(self, pixels: np.ndarray, depth_m: np.ndarray, intrinsics: Intrinsics,
             object_mask: np.ndarray | None) -> tuple[LiftedKeypoints, np.ndarray]:
        """Pixels ``(K, 2)`` ``(u, v)`` on ``depth_m`` (metres, aligned to the colour image):
        the camera-frame lift and its ``(K, 3)`` points in the output frame (NaN where
        invalid)."""
        lifted = lift_keypoints(pixels, depth_m, intrinsics, self.config,
                                object_mask if self.object_only else None)
        return lifted, lifted.transformed(self.output_from_camera)
