"""Object regions from segment_anything (ViT-B/L/H, local checkpoint), prompted automatically.

The depth source (:mod:`.depth_masks`) locates the object; its centroid pixel is the
positive point prompt (plus the object's bounding box when ``use_box``), never a click.
SAM's multimask outputs whose area ratio lies in [``min_area_ratio``, ``max_area_ratio``]
become the regions, best score first (at most ``num_regions``). When none qualifies the
next prompt is the most interior object pixel not yet tried (distance transform), for at
most ``max_attempts`` prompts; then :class:`NoObjectError`. The encoder runs once per image.
SAM ViT-B takes ~18 s on two CPU cores: use ``device="cuda"`` in a real cell.
"""
from __future__ import annotations

import pickle
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import cv2
import numpy as np

from mka_msgs_py.camera_info import Intrinsics

from ..errors import NoObjectError
from .depth_masks import DepthMaskSource
from .regions import ObjectMasks, area_ratio_ok

SAM_MODELS = ("vit_b", "vit_l", "vit_h")


class SamWeightsError(ValueError):
    """The SAM checkpoint is missing, corrupt or of another model type."""


@dataclass
class SamMaskConfig:
    """``checkpoint``: local ``sam_vit_*.pth``; ratios are of the image area."""

    model_type: str = "vit_b"
    checkpoint: str = ""
    device: str = "cpu"
    num_regions: int = 3
    max_attempts: int = 3
    min_area_ratio: float = 0.002
    max_area_ratio: float = 0.4
    use_box: bool = True
    prompt_spacing_px: int = 15


def load_sam_predictor(config: SamMaskConfig) -> Any:
    """A ``segment_anything.SamPredictor`` with ``config.checkpoint`` loaded strictly."""
    import torch
    from segment_anything import SamPredictor, sam_model_registry

    if config.model_type not in SAM_MODELS:
        raise SamWeightsError(f"SAM model_type {config.model_type!r} is not one of {SAM_MODELS}")
    path = Path(config.checkpoint).expanduser()
    if not config.checkpoint or not path.is_file():
        raise SamWeightsError(f"SAM checkpoint {config.checkpoint!r} does not exist; the sam mask "
                              "source needs a local sam_vit_*.pth")
    try:
        state = torch.load(path, map_location="cpu", weights_only=True)
    except (RuntimeError, EOFError, pickle.UnpicklingError, ValueError, OSError) as error:
        raise SamWeightsError(f"SAM checkpoint {str(path)!r} is corrupt or truncated: {error}") from error
    sam = sam_model_registry[config.model_type](checkpoint=None)
    try:
        sam.load_state_dict(state, strict=True)
    except (RuntimeError, TypeError) as error:
        raise SamWeightsError(f"{str(path)!r} is not a SAM {config.model_type} checkpoint: "
                              f"{str(error)[:300]}") from error
    return SamPredictor(sam.to(config.device).eval())


def prompt_points(object_mask: np.ndarray, first: tuple[float, float], count: int,
                  spacing_px: int) -> list[tuple[float, float]]:
    """``first`` then the most interior object pixels, each ``spacing_px`` from earlier ones."""
    distance = cv2.distanceTransform(object_mask.astype(np.uint8), cv2.DIST_L2, 5)
    points = [first]
    while len(points) < count:
        for u, v in points:
            cv2.circle(distance, (int(u), int(v)), spacing_px, 0.0, -1)
        v, u = np.unravel_index(np.argmax(distance), distance.shape)
        if distance[v, u] <= 0:
            break
        points.append((float(u), float(v)))
    return points


class SamMaskSource:
    """:class:`~.regions.MaskSource` using SAM; ``predictor`` may be injected (tests)."""

    name = "sam"

    def __init__(self, config: SamMaskConfig, depth_source: DepthMaskSource,
                 predictor: Any = None) -> None:
        if config.max_attempts < 1:
            raise ValueError(f"max_attempts must be >= 1, got {config.max_attempts}")
        self.config = config
        self.depth_source = depth_source
        self.predictor = predictor if predictor is not None else load_sam_predictor(config)

    def masks(self, rgb: np.ndarray, depth_m: np.ndarray, intrinsics: Intrinsics) -> ObjectMasks:
        c = self.config
        located = self.depth_source.masks(rgb, depth_m, intrinsics)
        rows, cols = np.nonzero(located.object_mask)
        box = np.array([cols.min(), rows.min(), cols.max(), rows.max()], dtype=float)
        self.predictor.set_image(rgb, image_format="RGB")
        tried = prompt_points(located.object_mask, located.prompt, c.max_attempts, c.prompt_spacing_px)
        for point in tried:
            masks, scores, _ = self.predictor.predict(
                point_coords=np.array([point], dtype=float), point_labels=np.array([1]),
                box=box if c.use_box else None, multimask_output=True)
            keep = [i for i in np.argsort(-np.asarray(scores))
                    if area_ratio_ok(masks[i], c.min_area_ratio, c.max_area_ratio)]
            if keep:
                regions = np.stack([masks[i].astype(bool) for i in keep[:c.num_regions]])
                return ObjectMasks(regions[0], regions, point, self.name)
        raise NoObjectError(f"SAM gave no mask with an area ratio in [{c.min_area_ratio}, "
                            f"{c.max_area_ratio}] for {len(tried)} prompts {tried}")
