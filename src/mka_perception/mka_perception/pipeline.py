"""Inference pipeline, usable from Python without ROS:
``KeypointPredictor.predict(rgb, depth, intrinsics, task) -> Prediction``.

Stages (each timed): object masks (depth or SAM; reused when the same frame comes again,
e.g. a second task on one image) -> crop around the object (optional) ->
preprocess -> backbone -> HFF -> LMSC candidates -> per-role selection -> depth lifting and
each keypoint's far-side point (:mod:`~mka_perception.geometry.far_side`) -> transform to
the output frame with the cell calibration's hand-eye extrinsic.
Failures that mean "no keypoints" raise a :class:`~mka_perception.errors.PerceptionError`
subclass; keypoints without usable depth come back with ``valid`` False and a reason
(:meth:`Prediction.require_valid` turns that into :class:`InvalidDepthError`).
"""
from __future__ import annotations

import time
from contextlib import contextmanager
from dataclasses import dataclass, field
from typing import Iterator

import numpy as np
import torch

from mka_msgs_py.calibration import CellCalibration, load_calibration
from mka_msgs_py.camera_info import Intrinsics
from mka_msgs_py.contract import BASE_FRAME, KEYPOINT_ROLES
from mka_msgs_py.images import depth_to_metres
from mka_msgs_py.poses import transform_points
from mka_msgs_py.tasks import Task, parse_task

from .errors import InvalidDepthError, UnknownTaskError
from .geometry.far_side import FarSideConfig, FarSideEstimator
from .geometry.lifting import KeypointLifter, LiftedKeypoints, LiftingConfig
from .masks.depth_masks import DepthMaskConfig, DepthMaskSource
from .masks.regions import MaskSource, ObjectMasks
from .masks.sam_masks import SamMaskConfig, SamMaskSource
from .model.backbone import BackboneConfig
from .model.candidates import Candidates
from .model.checkpoint import build_model, load_checkpoint
from .model.cmka import CMKA, CMKAConfig

MASK_SOURCES = ("depth", "sam")


@dataclass
class PredictorConfig:
    """Model, masks and output frame.

    checkpoint: CMKA checkpoint file; empty = an UNTRAINED model (loud warning) built from
        ``backbone`` and ``image_size`` (a checkpoint fixes both itself).
    backbone_weights: local DINOv2 weights (timm or original layout); empty = random.
    device: ``cpu`` or ``cuda``; num_threads: torch CPU threads (0 = torch default).
    mask_source: ``depth`` or ``sam``.
    crop_to_object: feed the model a square crop around the object (``crop_margin`` = extra
        fraction of the object's size on each side) instead of the whole frame.
    depth_on_object_only: read keypoint depth only from object-mask pixels.
    output_frame: frame of the 3D points: the calibration's base frame or camera frame.
    calibration: cell calibration YAML (name in config/ or path) holding the extrinsic.
    init_seed: torch seed of the random initialisation of an untrained model (no
        checkpoint), so that demos and tests give the same keypoints every run.
    """

    checkpoint: str = ""
    backbone_weights: str = ""
    backbone: str = "vit_small_patch14_dinov2"
    image_size: int = 448
    device: str = "cpu"
    num_threads: int = 0
    mask_source: str = "depth"
    crop_to_object: bool = True
    crop_margin: float = 0.15
    depth_on_object_only: bool = True
    output_frame: str = BASE_FRAME
    calibration: str = "cell_calibration.yaml"
    init_seed: int = 0


@dataclass
class Prediction:
    """Keypoints of one request, in contract role order.

    ``pixels`` ``(3, 2)`` ``(u, v)`` in the colour image; ``scores`` ``(3,)`` selector
    probabilities; ``points_camera``/``points`` ``(3, 3)`` metres in the camera frame /
    ``frame_id`` (NaN where invalid); ``valid``/``reasons`` per keypoint;
    ``far_points_camera``/``far_points`` ``(3, 3)`` each keypoint's far-side point, same
    frames (NaN where none was estimated); ``timings_s`` seconds per stage plus ``total``.
    """

    task: Task
    roles: tuple[str, ...]
    pixels: np.ndarray
    scores: np.ndarray
    points_camera: np.ndarray
    points: np.ndarray
    frame_id: str
    valid: np.ndarray
    reasons: tuple[str, ...]
    masks: ObjectMasks
    candidates: Candidates
    far_points_camera: np.ndarray
    far_points: np.ndarray
    timings_s: dict[str, float] = field(default_factory=dict)

    @property
    def ok(self) -> bool:
        return bool(self.valid.all())

    @property
    def has_far_side(self) -> np.ndarray:
        """``(3,)`` whether each keypoint has a far-side point."""
        return np.isfinite(self.far_points_camera).all(axis=1)

    def require_valid(self) -> "Prediction":
        """``self``, or :class:`InvalidDepthError` naming each invalid keypoint's reason."""
        if not self.ok:
            bad = [f"{role}: {reason}" for role, reason, ok in zip(self.roles, self.reasons, self.valid)
                   if not ok]
            raise InvalidDepthError("invalid depth at keypoints: " + "; ".join(bad))
        return self


class _Timer:
    def __init__(self) -> None:
        self.timings: dict[str, float] = {}

    @contextmanager
    def stage(self, name: str) -> Iterator[None]:
        start = time.perf_counter()
        yield
        self.timings[name] = time.perf_counter() - start


def depth_image_to_metres(depth: np.ndarray) -> np.ndarray:
    """``uint16`` millimetres (0 invalid) or float metres -> float32 metres, NaN invalid."""
    depth = np.asarray(depth)
    if depth.dtype == np.uint16:
        return depth_to_metres(depth, "16UC1")
    if np.issubdtype(depth.dtype, np.floating):
        return depth_to_metres(depth, "32FC1")
    raise ValueError(f"depth must be uint16 (mm) or float (m), got {depth.dtype}")


def same_bytes(first: np.ndarray, second: np.ndarray) -> bool:
    """Whether two arrays hold the same shape, dtype and bytes (NaN equals the same NaN)."""
    if first.shape != second.shape or first.dtype != second.dtype:
        return False
    first, second = np.ascontiguousarray(first), np.ascontiguousarray(second)
    return bool(np.array_equal(first.reshape(-1).view(np.uint8), second.reshape(-1).view(np.uint8)))


def same_intrinsics(first: Intrinsics, second: Intrinsics) -> bool:
    """Whether two intrinsics are equal field by field (the camera matrix and distortion
    compared as values)."""
    return first is second or (
        (first.width, first.height, first.distortion_model)
        == (second.width, second.height, second.distortion_model)
        and np.array_equal(first.k, second.k) and np.array_equal(first.distortion, second.distortion))


@dataclass(frozen=True)
class _SeenFrame:
    """The last frame whose masks were computed (own copies) and those masks."""

    rgb: np.ndarray
    depth_m: np.ndarray
    intrinsics: Intrinsics
    masks: ObjectMasks

    def matches(self, rgb: np.ndarray, depth_m: np.ndarray, intrinsics: Intrinsics) -> bool:
        return (same_bytes(self.depth_m, depth_m) and same_bytes(self.rgb, rgb)
                and same_intrinsics(self.intrinsics, intrinsics))


def square_crop(mask: np.ndarray, margin: float) -> tuple[int, int, int, int]:
    """``(x0, y0, x1, y1)`` square box around ``mask`` grown by ``margin``, inside the image."""
    height, width = mask.shape
    rows, cols = np.flatnonzero(mask.any(axis=1)), np.flatnonzero(mask.any(axis=0))
    side = int(np.ceil(max(cols[-1] - cols[0] + 1, rows[-1] - rows[0] + 1) * (1.0 + 2.0 * margin)))
    side = min(side, height, width)
    centre_x, centre_y = (cols[0] + cols[-1]) / 2.0, (rows[0] + rows[-1]) / 2.0
    x0 = int(np.clip(round(centre_x - side / 2.0), 0, width - side))
    y0 = int(np.clip(round(centre_y - side / 2.0), 0, height - side))
    return x0, y0, x0 + side, y0 + side


def check_region_count(source: str, masks: int, model: int) -> None:
    """``ValueError`` unless a mask source splits the object into the ``model``'s S regions:
    fewer would silently drop candidate slots, more would fail every request."""
    if masks != model:
        raise ValueError(f"{source}.num_regions is {masks} but the model was built for "
                         f"candidates.num_regions = {model} regions: set {source}.num_regions "
                         f"to {model}")


class KeypointPredictor:
    """Holds the model, mask source and calibration; :meth:`predict` answers one request."""

    def __init__(self, config: PredictorConfig | None = None,
                 depth_masks: DepthMaskConfig | None = None, sam: SamMaskConfig | None = None,
                 lifting: LiftingConfig | None = None, model: CMKA | None = None,
                 calibration: CellCalibration | None = None, sam_predictor=None,
                 far_side: FarSideConfig | None = None) -> None:
        self.config = config or PredictorConfig()
        c = self.config
        if c.mask_source not in MASK_SOURCES:
            raise ValueError(f"mask_source {c.mask_source!r} is not one of {MASK_SOURCES}")
        if c.num_threads > 0:
            torch.set_num_threads(c.num_threads)
        self.calibration = calibration or load_calibration(c.calibration)
        self.lifter = KeypointLifter(lifting or LiftingConfig(), self.calibration,
                                     c.output_frame, c.depth_on_object_only)
        self.far_side_estimator = FarSideEstimator(far_side or FarSideConfig())
        self.model = model if model is not None else self._load_model()
        self.model.to(c.device).eval()
        if tuple(self.model.config.roles) != KEYPOINT_ROLES:
            raise ValueError(f"model roles {self.model.config.roles} differ from the contract "
                             f"order {KEYPOINT_ROLES}")
        regions = self.model.config.candidates.num_regions
        depth_masks = depth_masks or DepthMaskConfig(num_regions=regions)
        check_region_count("depth_masks", depth_masks.num_regions, regions)
        depth_source = DepthMaskSource(depth_masks)
        self.mask_source: MaskSource = depth_source
        if c.mask_source == "sam":
            sam_config = sam or SamMaskConfig(num_regions=regions)
            check_region_count("sam", sam_config.num_regions, regions)
            self.mask_source = SamMaskSource(sam_config, depth_source, sam_predictor)
        self._seen: _SeenFrame | None = None

    def _masks(self, rgb: np.ndarray, depth_m: np.ndarray, intrinsics: Intrinsics) -> ObjectMasks:
        """The mask source's answer, reused for a frame byte-identical to the previous one
        (``depth_m`` is this request's own array; ``rgb`` is copied, the caller owns it)."""
        if self._seen is not None and self._seen.matches(rgb, depth_m, intrinsics):
            return self._seen.masks
        masks = self.mask_source.masks(rgb, depth_m, intrinsics)
        self._seen = _SeenFrame(rgb.copy(), depth_m, intrinsics, masks)
        return masks

    def _load_model(self) -> CMKA:
        c = self.config
        if c.checkpoint:
            return load_checkpoint(c.checkpoint, c.backbone_weights, c.device)
        config = CMKAConfig(backbone=BackboneConfig(name=c.backbone, image_size=c.image_size))
        with torch.random.fork_rng(devices=[]):
            torch.manual_seed(c.init_seed)
            return build_model(config, c.backbone_weights, c.device)

    def lift(self, pixels: np.ndarray, depth_m: np.ndarray, intrinsics: Intrinsics,
             object_mask: np.ndarray) -> tuple[LiftedKeypoints, np.ndarray]:
        """Pixels ``(K, 2)`` ``(u, v)`` of the colour image lifted as keypoints are: the
        lifting window on ``depth_m`` (metres), read only on ``object_mask`` pixels when
        ``depth_on_object_only``. Returns the camera-frame lift and its ``(K, 3)`` points in
        ``output_frame`` (NaN where invalid)."""
        return self.lifter.lift(pixels, depth_m, intrinsics, object_mask)

    def far_side(self, pixels: np.ndarray, lifted: LiftedKeypoints, intrinsics: Intrinsics,
                 object_mask: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """The far-side points of ``lifted`` (the :meth:`lift` of ``pixels``) measured on
        ``object_mask``: ``(K, 3)`` in the camera frame and in ``output_frame`` (NaN rows
        where none was estimated)."""
        far = self.far_side_estimator.estimate(pixels, lifted, intrinsics, object_mask)
        return far, transform_points(self.lifter.output_from_camera, far)

    def parse(self, task: str | Task) -> tuple[Task, int]:
        """Task and affordance class index; :class:`UnknownTaskError` when not usable."""
        if not isinstance(task, Task):
            try:
                task = parse_task(task)
            except ValueError as error:
                raise UnknownTaskError(str(error)) from error
        return task, self.model.affordance_index(task.affordance)

    def predict(self, rgb: np.ndarray, depth: np.ndarray, intrinsics: Intrinsics,
                task: str | Task) -> Prediction:
        """Keypoints for one aligned RGB (uint8 RGB order) + depth frame and a task."""
        timer = _Timer()
        start = time.perf_counter()
        task, affordance = self.parse(task)
        rgb = np.asarray(rgb)
        if rgb.ndim != 3 or rgb.shape[2] != 3 or rgb.dtype != np.uint8:
            raise ValueError(f"rgb must be a (H, W, 3) uint8 RGB image, got {rgb.dtype} {rgb.shape}")
        depth_m = depth_image_to_metres(depth)
        if depth_m.shape != rgb.shape[:2]:
            raise ValueError(f"depth {depth_m.shape} is not aligned with colour {rgb.shape[:2]}")
        intrinsics.check_image_size(rgb.shape[1], rgb.shape[0])
        with timer.stage("masks"):
            masks = self._masks(rgb, depth_m, intrinsics)
        with timer.stage("preprocess"):
            union = masks.regions.any(axis=0)                  # the object, for crop and depth
            x0, y0, x1, y1 = (square_crop(union, self.config.crop_margin)
                              if self.config.crop_to_object else (0, 0, rgb.shape[1], rgb.shape[0]))
            crop_rgb = rgb[y0:y1, x0:x1]
            crop_regions = masks.regions[:, y0:y1, x0:x1]
            pixel_values = self.model.backbone.preprocess(crop_rgb).to(self.config.device)
        with torch.inference_mode():
            with timer.stage("backbone"):
                layers = self.model.backbone(pixel_values)
            with timer.stage("hff"):
                features = self.model.hff(layers)
            with timer.stage("candidates"):
                candidates = self.model.propose(features[0], crop_regions)
            with timer.stage("selector"):
                selection = self.model.select(
                    features, torch.as_tensor(candidates.pixels)[None],
                    torch.as_tensor(candidates.valid)[None], torch.tensor([affordance]),
                    crop_rgb.shape[:2])
        index = selection.index[0].cpu().numpy()
        offset = np.array([x0, y0], dtype=float)
        image_candidates = Candidates(candidates.pixels + offset, candidates.valid,
                                      candidates.region, candidates.from_centroid)
        pixels = image_candidates.pixels[index]
        with timer.stage("lifting"):
            lifted, points = self.lift(pixels, depth_m, intrinsics, union)
            far_camera, far = self.far_side(pixels, lifted, intrinsics, union)
        timer.timings["total"] = time.perf_counter() - start
        return Prediction(task, tuple(self.model.config.roles), pixels,
                          selection.scores[0].cpu().numpy(), lifted.points, points,
                          self.config.output_frame, lifted.valid, lifted.reasons, masks,
                          image_candidates, far_camera, far, timer.timings)
