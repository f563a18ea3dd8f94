"""The CMKA keypoint model: backbone -> HFF -> LMSC candidates -> per-role selector.

Typical use (inference, one image)::

    model = CMKA(CMKAConfig())            # or checkpoint.load_checkpoint(path, weights)
    pixel_values = model.backbone.preprocess(rgb)        # (1, 3, S, S)
    features = model.features(pixel_values)              # (1, D, S/14, S/14) f_ms
    candidates = model.propose(features[0], regions)     # regions (S_r, H, W) of rgb
    selection = model.select(features, candidates_pixels, valid, affordance, image_hw)

Training (batch, learning engineer): images resized to ``image_size`` square so that all
pixel coordinates of a batch share ``image_hw``; ``model(pixel_values, pixels, valid,
affordance, image_hw)`` gives a :class:`~.selector.Selection` whose ``f_gk`` feeds
``L_cos`` and whose gradients reach ``hff`` and ``selector``. ``features()`` of exocentric
images gives the dense maps for the CAM / LOCATE branch. The backbone is frozen.

Pixel coordinates passed in are ``(u, v)`` of the image the caller holds (``image_hw``);
the model rescales them to its ``image_size`` input for the disc features.
"""
from __future__ import annotations

import dataclasses
from dataclasses import dataclass, field
from typing import Any, Mapping

import numpy as np
import torch
from torch import nn

from mka_msgs_py.contract import AFFORDANCES, KEYPOINT_ROLES

from ..errors import UnknownTaskError
from .backbone import BackboneConfig, DinoBackbone
from .candidates import CandidateConfig, Candidates, propose_candidates
from .hff import HFFConfig, HierarchicalFeatureFusion
from .selector import KeypointSelector, Selection, SelectorConfig


@dataclass
class CMKAConfig:
    """Everything that defines a CMKA model; stored verbatim in its checkpoint."""

    backbone: BackboneConfig = field(default_factory=BackboneConfig)
    hff: HFFConfig = field(default_factory=HFFConfig)
    candidates: CandidateConfig = field(default_factory=CandidateConfig)
    selector: SelectorConfig = field(default_factory=SelectorConfig)
    affordances: tuple[str, ...] = AFFORDANCES
    roles: tuple[str, ...] = KEYPOINT_ROLES

    def to_dict(self) -> dict[str, Any]:
        return dataclasses.asdict(self)

    @classmethod
    def from_dict(cls, data: Mapping[str, Any]) -> "CMKAConfig":
        """Inverse of :meth:`to_dict`; unknown keys raise ``ValueError`` naming them."""
        parts = {"backbone": BackboneConfig, "hff": HFFConfig, "candidates": CandidateConfig,
                 "selector": SelectorConfig}
        known = {f.name for f in dataclasses.fields(cls)}
        if set(data) - known:
            raise ValueError(f"unknown CMKA config keys {sorted(set(data) - known)}")
        values: dict[str, Any] = {}
        for key, value in data.items():
            if key in parts:
                names = {f.name for f in dataclasses.fields(parts[key])}
                if set(value) - names:
                    raise ValueError(f"unknown {key} config keys {sorted(set(value) - names)}")
                values[key] = parts[key](**{k: tuple(v) if isinstance(v, list) else v
                                            for k, v in value.items()})
            else:
                values[key] = tuple(value)
        return cls(**values)


class CMKA(nn.Module):
    """Backbone (frozen), HFF and selector; see the module docstring for the call order."""

    def __init__(self, config: CMKAConfig | None = None) -> None:
        super().__init__()
        self.config = config or CMKAConfig()
        self.backbone = DinoBackbone(self.config.backbone)
        self.hff = HierarchicalFeatureFusion(self.backbone.embed_dim,
                                             self.config.backbone.num_layers_out, self.config.hff)
        self.selector = KeypointSelector(self.hff.feature_dim, len(self.config.affordances),
                                         len(self.config.roles), self.config.selector)

    def affordance_index(self, affordance: str) -> int:
        """Class index of ``affordance``; raises :class:`UnknownTaskError` if unknown."""
        try:
            return self.config.affordances.index(affordance)
        except ValueError:
            raise UnknownTaskError(f"affordance {affordance!r} is not a class of this model "
                                   f"{self.config.affordances}") from None

    def features(self, pixel_values: torch.Tensor) -> torch.Tensor:
        """Normalised images ``(B, 3, S, S)`` -> dense multi-scale features ``(B, D, h, w)``."""
        return self.hff(self.backbone(pixel_values))

    def propose(self, features: torch.Tensor, regions: np.ndarray) -> Candidates:
        """LMSC candidates of one image: ``features`` ``(D, h, w)``, masks ``(S, H, W)``."""
        return propose_candidates(features, regions, self.config.candidates)

    def select(self, features: torch.Tensor, pixels: torch.Tensor, valid: torch.Tensor,
               affordance: torch.Tensor, image_hw: tuple[int, int], hard: bool = True,
               keypoint_map: torch.Tensor | None = None) -> Selection:
        """Per-role selection for candidates ``(B, N, 2)`` given in ``image_hw`` pixels;
        ``keypoint_map`` (optional) is the map the keypoint features / ``f_gk`` are read from."""
        side = float(self.config.backbone.image_size)
        scale = torch.tensor([side / image_hw[1], side / image_hw[0]], device=features.device)
        model_pixels = (pixels.to(features.device).float() + 0.5) * scale - 0.5
        return self.selector(features, model_pixels, valid.to(features.device),
                             affordance.to(features.device), (int(side), int(side)), hard=hard,
                             keypoint_map=keypoint_map)

    def forward(self, pixel_values: torch.Tensor, pixels: torch.Tensor, valid: torch.Tensor,
                affordance: torch.Tensor, image_hw: tuple[int, int], hard: bool = True) -> Selection:
        """Batch forward for training: features, then selection of given candidates."""
        return self.select(self.features(pixel_values), pixels, valid, affordance, image_hw, hard)

    def trainable_state_dict(self) -> dict[str, torch.Tensor]:
        """All parameters and buffers except the frozen backbone's (what a checkpoint holds)."""
        return {key: value for key, value in self.state_dict().items()
                if not key.startswith("backbone.")}
