"""Hierarchical feature fusion (HFF) and the multi-scale sum of paper Sec. III-A (Eq. 1-2).

``F = sum_m alpha_m * LN(Linear_m(F_lm))`` over the last three DINOv2 layers with
``alpha = softmax(a)`` (learnable ``a``), ``f = MLP(F)``, and
``f_ms = f + f_up + f_down`` where ``f_up``/``f_down`` are ``f`` bilinearly resampled to
twice / half the grid and aligned back onto it (so that all three can be summed).
All parameters are trainable and saved in the CMKA checkpoint.
"""
from __future__ import annotations

from dataclasses import dataclass
from functools import lru_cache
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


@lru_cache(maxsize=32)
def round_trip_matrix(size: int, via: int, dtype: torch.dtype = torch.float32,
                      device: str = "cpu") -> torch.Tensor:
    """``(size, size)`` matrix of the 1-D linear resampling (``align_corners=False``) of a
    length-``size`` signal to ``via`` samples and back, built by resampling the identity
    with ``F.interpolate`` itself. Bilinear resampling is separable, so the 2-D round trip
    of a map ``f`` ``(h, w)`` is ``R_h f R_w^T``. The cached matrix is an ordinary tensor
    (never an inference-mode one), so it serves training and inference alike."""
    with torch.inference_mode(False), torch.no_grad():
        eye = torch.eye(size, dtype=torch.float64)[None]                  # (1, size, size)
        there = F.interpolate(eye, size=via, mode="linear", align_corners=False)
        back = F.interpolate(there, size=size, mode="linear", align_corners=False)
        return back[0].T.contiguous().to(dtype=dtype, device=device)      # out = R @ in


def _round_trip(rows: torch.Tensor, factor_h: torch.Tensor, factor_w: torch.Tensor) -> torch.Tensor:
    """``R_h f R_w^T`` for channels-last maps ``rows`` ``(B, h, w, D)``."""
    batch, h, w, depth = rows.shape
    along_h = (factor_h @ rows.reshape(batch, h, w * depth)).reshape(batch * h, w, depth)
    return (factor_w @ along_h).reshape(batch, h, w, depth)


def multi_scale(f: torch.Tensor) -> torch.Tensor:
    """``f + f_up + f_down`` for ``f`` of shape ``(B, D, h, w)``: ``f_up`` / ``f_down`` are ``f``
    bilinearly resampled to twice / half the grid and back (as ``F.interpolate`` does, via
    :func:`round_trip_matrix`: two small matrix products per term instead of four resizes
    of the whole map). Returned channels-last in memory, like the MLP output it sums."""
    h, w = f.shape[-2:]
    key = (f.dtype, str(f.device))
    rows = f.permute(0, 2, 3, 1)                                          # (B, h, w, D)
    up = _round_trip(rows, round_trip_matrix(h, 2 * h, *key), round_trip_matrix(w, 2 * w, *key))
    down = _round_trip(rows, round_trip_matrix(h, max(1, h // 2), *key),
                       round_trip_matrix(w, max(1, w // 2), *key))
    return (rows + up + down).permute(0, 3, 1, 2)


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
