"""Where the closed loop gets its 3 keypoints: ground truth (oracle), the ground truth's own
pixels lifted from the frame, a CMKA checkpoint, or the best of that checkpoint's own
candidates.

A source returns role-ordered ``(3, 3)`` keypoints in ``base_link`` (m) for one rendered
frame, with their far-side points where it reads the frame (as keypoint_node publishes them;
:mod:`mka_perception.geometry.far_side`). :class:`OracleKeypoints` returns the scene's
ground-truth triangle (tests KGT, planning and the hand without perception);
:class:`PixelOracleKeypoints` projects that triangle into the frame, optionally moves the
pixels by Gaussian noise, and lifts them as the predictor lifts its keypoints: what a
perfect (or a ``noise_px``-accurate) 2-D keypoint predictor would give from this camera;
:class:`CheckpointKeypoints` runs ``mka_perception``'s
:class:`~mka_perception.pipeline.KeypointPredictor` on the RGB-D frame;
:class:`CandidateOracleKeypoints` runs the same request but gives each role the LMSC
candidate nearest its ground truth: what a perfect selector would reach with these
candidates, which separates the proposal stage from the selector.
"""
from __future__ import annotations

from dataclasses import dataclass
from typing import Protocol

import numpy as np
from mka_msgs_py.camera_info import Intrinsics
from scipy.optimize import linear_sum_assignment


@dataclass(frozen=True)
class SourceKeypoints:
    """``points``: ``(3, 3)`` keypoints, base frame, m (NaN rows without usable depth);
    ``far_side``: their ``(3, 3)`` far-side points (NaN rows where none was estimated), or
    ``None`` for a source that has none."""

    points: np.ndarray
    far_side: np.ndarray | None = None


class KeypointSource(Protocol):
    """``needs_images``: whether :meth:`keypoints` reads the rendered frame."""

    needs_images: bool

    def keypoints(self, task: str, rgb: np.ndarray | None, depth_mm: np.ndarray | None,
                  intrinsics: Intrinsics, ground_truth_base: np.ndarray) -> SourceKeypoints: ...


class OracleKeypoints:
    """The ground-truth keypoints themselves."""

    needs_images = False

    def keypoints(self, task, rgb, depth_mm, intrinsics, ground_truth_base) -> SourceKeypoints:
        return SourceKeypoints(np.array(ground_truth_base, dtype=float))


class PixelOracleKeypoints:
    """The ground-truth contacts projected into the rendered frame (pinhole, the calibration's
    camera; a contact hidden behind the tool projects onto the surface in front of it, as a
    2-D annotation would), moved by ``noise_px`` (standard deviation per pixel coordinate,
    drawn in trial order from ``noise_seed``), then lifted with the predictor's own lifting
    (:class:`~mka_perception.geometry.lifting.KeypointLifter`: depth window, read on the
    depth object mask only, base frame), all from the shipped defaults
    (:class:`~mka_perception.pipeline.PredictorConfig`); ``calibration`` (a cell calibration
    file, empty = the predictor's) must place the camera the frame was rendered from. A
    pixel without usable depth comes back NaN, as the predictor's would. Far-side points
    are estimated as the predictor estimates them (shipped defaults)."""

    needs_images = True

    def __init__(self, noise_px: float = 0.0, noise_seed: int = 0, calibration: str = "") -> None:
        from mka_msgs_py.calibration import load_calibration
        from mka_perception.geometry.far_side import FarSideConfig, FarSideEstimator
        from mka_perception.geometry.lifting import KeypointLifter, LiftingConfig
        from mka_perception.masks.depth_masks import DepthMaskSource
        from mka_perception.pipeline import PredictorConfig

        if not (noise_px >= 0.0 and np.isfinite(noise_px)):
            raise ValueError(f"pixel noise must be a finite standard deviation >= 0 px, got {noise_px}")
        config = PredictorConfig()
        self._lifter = KeypointLifter(LiftingConfig(),
                                      load_calibration(calibration or config.calibration),
                                      config.output_frame, config.depth_on_object_only)
        self._masks = DepthMaskSource()
        self._far_side = FarSideEstimator(FarSideConfig())
        self.noise_px = float(noise_px)
        self._rng = np.random.default_rng(noise_seed)

    def pixels(self, ground_truth_base: np.ndarray, intrinsics: Intrinsics) -> np.ndarray:
        """``(3, 2)`` pixels ``(u, v)`` of the ground-truth points, noise added."""
        from .ground_truth import camera_pixels

        pixels = camera_pixels(np.asarray(ground_truth_base, dtype=float),
                               self._lifter.calibration, intrinsics)[1]
        return pixels + self._rng.normal(0.0, self.noise_px, pixels.shape) if self.noise_px else pixels

    def keypoints(self, task, rgb, depth_mm, intrinsics, ground_truth_base) -> SourceKeypoints:
        from mka_msgs_py.poses import transform_points
        from mka_perception.pipeline import depth_image_to_metres

        depth_m = depth_image_to_metres(depth_mm)
        mask = self._masks.object_mask(depth_m, intrinsics)
        pixels = self.pixels(ground_truth_base, intrinsics)
        lifted, points = self._lifter.lift(pixels, depth_m, intrinsics, mask)
        far = self._far_side.estimate(pixels, lifted, intrinsics, mask)
        return SourceKeypoints(points, transform_points(self._lifter.output_from_camera, far))


class CheckpointKeypoints:
    """Keypoints predicted by a CMKA checkpoint from the colour and aligned depth frame."""

    needs_images = True

    def __init__(self, checkpoint: str, backbone_weights: str = "", calibration: str = "",
                 num_threads: int = 0) -> None:
        from mka_perception.pipeline import KeypointPredictor, PredictorConfig

        config = PredictorConfig(checkpoint=checkpoint, backbone_weights=backbone_weights,
                                 num_threads=num_threads)
        if calibration:
            config.calibration = calibration
        self._predictor = KeypointPredictor(config)

    def keypoints(self, task, rgb, depth_mm, intrinsics, ground_truth_base) -> SourceKeypoints:
        """Predicted points and their far-side points in the base frame (NaN rows where
        depth was invalid or no far side was estimated)."""
        prediction = self._predictor.predict(rgb, depth_mm, intrinsics, task)
        return SourceKeypoints(np.asarray(prediction.points, dtype=float),
                               np.asarray(prediction.far_points, dtype=float))


class CandidateOracleKeypoints(CheckpointKeypoints):
    """The checkpoint's own LMSC candidates of the frame, lifted like its keypoints (depth
    window, object pixels, base frame), with their far-side points, one candidate per role:
    the assignment of distinct candidates to roles with the least summed 3-D distance from
    the ground-truth keypoints to the candidate's seen point or its far-side point,
    whichever is nearer (the selector's hard assignment also never puts two roles on one
    candidate). A perfect selector picks the pixel; which of its two points the grasp
    uses stays the far-side choice's. A role left without a candidate with valid depth
    comes back NaN."""

    def keypoints(self, task, rgb, depth_mm, intrinsics, ground_truth_base) -> SourceKeypoints:
        from mka_perception.pipeline import depth_image_to_metres

        prediction = self._predictor.predict(rgb, depth_mm, intrinsics, task)
        candidates = prediction.candidates
        pixels = candidates.pixels[candidates.valid]
        mask = prediction.masks.regions.any(axis=0)
        lifted, points = self._predictor.lift(pixels, depth_image_to_metres(depth_mm),
                                              intrinsics, mask)
        far = self._predictor.far_side(pixels, lifted, intrinsics, mask)[1][lifted.valid]
        points = points[lifted.valid]                                               # (K, 3)
        truth = np.asarray(ground_truth_base, dtype=float)
        chosen, chosen_far = np.full_like(truth, np.nan), np.full_like(truth, np.nan)
        if len(points):
            distances = np.fmin(np.linalg.norm(truth[:, None] - points[None], axis=-1),
                                np.linalg.norm(truth[:, None] - far[None], axis=-1))  # (3, K)
            roles, picks = linear_sum_assignment(distances)
            chosen[roles], chosen_far[roles] = points[picks], far[picks]
        return SourceKeypoints(chosen, chosen_far)
