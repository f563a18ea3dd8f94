"""Keypoint methods scored with one code path: CMKA, ReKep* (random candidates) and centroid.

Every method sees the same :class:`PreparedImage` — the ego image resized to the model
input, its prompt regions, dense features and LMSC candidates — and returns one or more
keypoint sets ``(K, 2)`` in model-input pixels (x = column, y = row). Several sets (ReKep*
seeds) are scored separately and their scores averaged.
"""
from __future__ import annotations

from dataclasses import dataclass
from typing import Callable, Sequence

import cv2
import numpy as np
import torch

from ..learning.prompt_regions import PromptRegionConfig, prompt_regions
from ..model.candidates import Candidates
from ..model.cmka import CMKA


@dataclass
class PreparedImage:
    """An ego image at model resolution with everything the methods share."""

    rgb: np.ndarray
    regions: np.ndarray
    features: torch.Tensor
    candidates: Candidates
    affordance_index: int


Method = Callable[[PreparedImage], list[np.ndarray]]


def prepare_image(model: CMKA, rgb: np.ndarray, prompt_xy: Sequence[float], affordance: str,
                  regions_config: PromptRegionConfig = PromptRegionConfig()) -> PreparedImage:
    """Resize to the model input, segment from the (rescaled) prompt, compute features and candidates."""
    side = model.config.backbone.image_size
    height, width = rgb.shape[:2]
    resized = cv2.resize(rgb, (side, side), interpolation=cv2.INTER_AREA)
    prompt = (prompt_xy[0] * side / width, prompt_xy[1] * side / height)
    regions = prompt_regions(resized, prompt, regions_config)
    with torch.no_grad():
        device = next(model.hff.parameters()).device
        features = model.features(model.backbone.preprocess(resized).to(device))[0]
    return PreparedImage(resized, regions, features, model.propose(features, regions),
                         model.affordance_index(affordance))


def cmka_method(model: CMKA) -> Method:
    """The trained selector: hard, distinct role assignment (functional, little, wrist)."""
    def run(image: PreparedImage) -> list[np.ndarray]:
        cand = image.candidates
        side = image.rgb.shape[0]
        with torch.no_grad():
            selection = model.select(image.features[None], torch.as_tensor(cand.pixels)[None],
                                     torch.as_tensor(cand.valid)[None],
                                     torch.tensor([image.affordance_index]), (side, side))
        return [cand.pixels[selection.index[0].cpu().numpy()]]
    return run


def rekep_method(seeds: Sequence[int] = (0, 1, 2, 3, 4), count: int = 3) -> Method:
    """ReKep*: ``count`` distinct valid candidates drawn uniformly at random, one set per seed."""
    def run(image: PreparedImage) -> list[np.ndarray]:
        valid = np.flatnonzero(image.candidates.valid)
        sets = []
        for seed in seeds:
            rng = np.random.default_rng(seed)
            sets.append(image.candidates.pixels[rng.choice(valid, min(count, len(valid)), replace=False)])
        return sets
    return run


def centroid_method() -> Method:
    """Centroid: one keypoint at the centroid of the object regions."""
    def run(image: PreparedImage) -> list[np.ndarray]:
        rows, cols = np.nonzero(image.regions.any(axis=0))
        return [np.array([[cols.mean(), rows.mean()]])]
    return run
