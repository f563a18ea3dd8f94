"""Hierarchical feature fusion (HFF) and the multi-scale sum of paper Sec. III-A (Eq. 1-2).

``F = sum_m alpha_m * LN(Linear_m(F_lm))`` over the last three DINOv2 layers with
``alpha = softmax(a)`` (learnable ``a``), ``f = MLP(F)``, and
``f_ms = f + f_up + f_down`` where ``f_up``/``f_down`` are ``f`` bilinearly resampled to
twice / half the grid and aligned back onto it (so that all three can be summed).
All parameters are trainable and saved in the CMKA checkpoint.
"""
from __future__ import annotations

from dataclasses import dataclass
from typing import Sequence

import torch
import torch.nn.functional as F
from torch import nn


@dataclass
class HFFConfig:
    """Widths of the fusion: ``proj_dim`` 0 = the backbone width; the release is 768->512->512."""

    proj_dim: int = 0
    mlp_dim: int = 512
    feature_dim: int = 512


def _resize(x: torch.Tensor, size: tuple[int, int]) -> torch.Tensor:
    return F.interpolate(x, size=size, mode="bilinear", align_corners=False)


def multi_scale(f: torch.Tensor) -> torch.Tensor:
    """``f + f_up + f_down`` for ``f`` of shape ``(B, D, h, w)``."""
    h, w = f.shape[-2:]
    f_up = _resize(_resize(f, (2 * h, 2 * w)), (h, w))
    f_down = _resize(_resize(f, (max(1, h // 2), max(1, w // 2))), (h, w))
    return f + f_up + f_down


class HierarchicalFeatureFusion(nn.Module):
    """Layers ``[(B, C, h, w)] * L`` -> dense multi-scale features ``(B, feature_dim, h, w)``."""

    def __init__(self, in_dim: int, num_layers: int = 3, config: HFFConfig | None = None) -> None:
        super().__init__()
        config = config or HFFConfig()
        proj_dim = config.proj_dim or in_dim
        self.num_layers = num_layers
        self.proj = nn.ModuleList(nn.Sequential(nn.Linear(in_dim, proj_dim), nn.LayerNorm(proj_dim))
                                  for _ in range(num_layers))
        self.alpha_logits = nn.Parameter(torch.zeros(num_layers))
        self.mlp = nn.Sequential(nn.Linear(proj_dim, config.mlp_dim), nn.GELU(),
                                 nn.Linear(config.mlp_dim, config.feature_dim))
        self.feature_dim = config.feature_dim

    @property
    def alpha(self) -> torch.Tensor:
        """The fusion weights ``alpha_m`` (softmax, sum to 1)."""
        return torch.softmax(self.alpha_logits, dim=0)

    def forward(self, layers: Sequence[torch.Tensor]) -> torch.Tensor:
        if len(layers) != self.num_layers:
            raise ValueError(f"HFF expects {self.num_layers} layers, got {len(layers)}")
        alpha = self.alpha
        fused = sum(alpha[m] * self.proj[m](layer.permute(0, 2, 3, 1))   # (B, h, w, C) rows
                    for m, layer in enumerate(layers))
        f = self.mlp(fused).permute(0, 3, 1, 2)                           # back to (B, D, h, w)
        return multi_scale(f)
