"""The exocentric branch of CMKA (paper Sec. III-A.3, after LOCATE): CAM head, Extract, PartSelect.

- :class:`CamHead` ``φ_cam``: a per-location feed-forward layer (residual MLP), two 3×3 conv
  layers and a 1×1 class-aware conv give the affordance maps ``P`` (B, T, h, w); their global
  average gives the class scores for ``L_cls``.
- :func:`extract_prototypes` (Extract): the frozen exo features at locations where the
  min-max normalised CAM of the true class exceeds ``cam_threshold``, pooled over the k exo
  images of a sample, clustered with K-means (k = ``num_prototypes``), L2-normalised.
- :func:`part_select` (PartSelect): for each prototype, the cosine-similarity map over the
  ego features is binarised at its mean and compared (IoU) with the binarised ego saliency;
  the best prototype is ``f_op`` if its IoU reaches ``part_threshold``, otherwise the sample
  has no prototype and skips ``L_cos``.
- :func:`occluded_part` (``target = "occluded"``, not in the paper): ``f_op`` is instead the
  mean ego feature of the object locations *least visible* in the sample's exo images — the
  part the hand covers there. With a random backbone the exo CAM does not isolate the
  contact, so Extract/PartSelect give no contact signal; what the hand hides does.
Feature maps are ``(C, h, w)`` (rows, columns); locations are gathered as ``(h*w, C)`` rows.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import torch
import torch.nn.functional as F
from sklearn.cluster import KMeans
from torch import nn

from ..model.candidates import flatten_feature_map


@dataclass(frozen=True)
class ExoConfig:
    """hidden_dim: width of the CAM head (0 = the backbone width).
    cam_threshold: min-max CAM level above which exo locations feed Extract (LOCATE 0.6).
    num_prototypes: K-means clusters of Extract (3).
    part_threshold: minimum IoU of a prototype's similarity map with the ego saliency.
    saliency_threshold: level at which the ego saliency map (0..1) is binarised.
    seed: K-means seed.
    target: where ``f_op`` comes from: "prototype" (Extract + PartSelect, the paper/LOCATE) or
    "occluded" (:func:`occluded_part`).
    occluded_fraction: share of the ego object locations (least visible in the exo images)
    that form the occluded part."""

    hidden_dim: int = 0
    cam_threshold: float = 0.6
    num_prototypes: int = 3
    part_threshold: float = 0.15
    saliency_threshold: float = 0.5
    seed: int = 0
    target: str = "prototype"
    occluded_fraction: float = 0.2

    def __post_init__(self) -> None:
        if self.target not in TARGETS:
            raise ValueError(f"exo target {self.target!r} is not one of {TARGETS}")
        if not 0.0 < self.occluded_fraction <= 1.0:
            raise ValueError(f"occluded_fraction {self.occluded_fraction} is not in (0, 1]")


TARGETS = ("prototype", "occluded")


class CamHead(nn.Module):
    """``φ_cam``: (B, C, h, w) frozen features -> (B, T, h, w) affordance maps."""

    def __init__(self, in_dim: int, num_classes: int, hidden_dim: int = 0) -> None:
        super().__init__()
        hidden = hidden_dim or in_dim
        self.ffl = nn.Sequential(nn.Linear(in_dim, hidden), nn.GELU(), nn.Linear(hidden, in_dim))
        self.convs = nn.Sequential(nn.Conv2d(in_dim, hidden, 3, padding=1), nn.ReLU(inplace=True),
                                   nn.Conv2d(hidden, hidden, 3, padding=1), nn.ReLU(inplace=True))
        self.classifier = nn.Conv2d(hidden, num_classes, 1)

    def forward(self, features: torch.Tensor) -> torch.Tensor:
        rows = features.permute(0, 2, 3, 1)
        projected = (rows + self.ffl(rows)).permute(0, 3, 1, 2)
        return self.classifier(self.convs(projected))

    @staticmethod
    def class_scores(cams: torch.Tensor) -> torch.Tensor:
        """Global average pooling: (B, T, h, w) -> (B, T) logits."""
        return cams.mean(dim=(2, 3))


def minmax_map(maps: torch.Tensor) -> torch.Tensor:
    """Min-max normalise each map over its last two dims."""
    flat = maps.flatten(-2)
    low, high = flat.min(-1, keepdim=True)[0], flat.max(-1, keepdim=True)[0]
    return ((flat - low) / (high - low + 1e-10)).view_as(maps)


def extract_prototypes(exo_features: torch.Tensor, true_class_cams: torch.Tensor,
                       config: ExoConfig = ExoConfig()) -> torch.Tensor | None:
    """Extract for one sample: ``exo_features`` (k, C, h, w), ``true_class_cams`` (k, h, w)
    -> L2-normalised prototypes (num_prototypes, C), or ``None`` with too few locations."""
    cams = minmax_map(true_class_cams.detach())
    rows = [flatten_feature_map(f)[c.reshape(-1) > config.cam_threshold]
            for f, c in zip(exo_features.detach(), cams)]
    pooled = torch.cat(rows).double().cpu().numpy()
    if len(np.unique(np.round(pooled, 9), axis=0)) < config.num_prototypes:
        return None
    kmeans = KMeans(n_clusters=config.num_prototypes, n_init=3, random_state=config.seed).fit(pooled)
    centres = torch.as_tensor(kmeans.cluster_centers_, dtype=exo_features.dtype, device=exo_features.device)
    return F.normalize(centres, dim=-1)


def part_select(prototypes: torch.Tensor, ego_features: torch.Tensor, ego_saliency: torch.Tensor,
                config: ExoConfig = ExoConfig()) -> tuple[torch.Tensor | None, torch.Tensor]:
    """PartSelect for one sample: prototypes (P, C), ego features (C, h, w), saliency (h, w) in
    [0, 1] -> (f_op (C,) or ``None``, IoU per prototype (P,))."""
    ego = F.normalize(flatten_feature_map(ego_features.detach()), dim=-1)           # (hw, C)
    similarity = minmax_map((prototypes @ ego.T)[:, None, :])[:, 0]                  # (P, hw)
    hard = similarity > similarity.mean(dim=-1, keepdim=True)
    salient = ego_saliency.reshape(-1) >= config.saliency_threshold
    inter = (hard & salient).sum(-1).float()
    union = (hard | salient).sum(-1).float().clamp_min(1.0)
    iou = inter / union
    best = int(iou.argmax())
    return (prototypes[best] if iou[best] >= config.part_threshold else None), iou


def occluded_part(ego_features: torch.Tensor, ego_saliency: torch.Tensor, exo_features: torch.Tensor,
                  config: ExoConfig = ExoConfig()) -> torch.Tensor | None:
    """The ego object part hidden in the exo images: ego features (C, h, w), saliency (h, w) in
    [0, 1], exo features (k, C, h', w') -> L2-normalised mean (C,) of the salient ego locations
    whose best cosine match among all exo locations is in the lowest ``occluded_fraction``,
    or ``None`` without salient locations."""
    ego = F.normalize(flatten_feature_map(ego_features.detach()), dim=-1)
    ego = ego[ego_saliency.reshape(-1) >= config.saliency_threshold]
    if len(ego) == 0:
        return None
    exo = F.normalize(torch.cat([flatten_feature_map(f) for f in exo_features.detach()]), dim=-1)
    visibility = (ego @ exo.T).max(dim=-1).values
    hidden = visibility <= torch.quantile(visibility, config.occluded_fraction)
    return F.normalize(ego[hidden].mean(dim=0), dim=0)
