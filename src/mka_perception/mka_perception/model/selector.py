"""Affordance-conditioned, differentiable selection of one candidate per keypoint role.

Each candidate ``n`` gets the feature ``g_n``: the mean of the dense features ``f_ms``
over the grid cells whose centres lie in a disc of radius ``disc_radius_px`` around it
(the nearest cell when the disc holds none). For affordance class ``t`` and role ``r``
(functional finger, little finger, wrist) a learnable query ``q[t, r]`` scores every
candidate, ``logit[r, n] = <q[t, r], key(g_n)> / (sqrt(K) * temperature)``; invalid slots
get ``-inf``. ``probs = softmax_n(logit)`` is the trainable form of the paper's ``W[t]``
(Sec. III-A.2): a position-free weighting of candidates by their features.

Selection is hard and distinct: the role->candidate assignment maximising the summed
log-probabilities with no candidate used twice (Hungarian). In training, the one-hot
choice is made straight-through (forward hard, gradient of the softmax), so gradients
reach the queries, the key/projection layers and the features (HFF).
Keypoint features ``F_k[r] = sum_n w[r, n] g_n`` and ``f_gk = sum_r proj(F_k[r])`` (Eq. 5).
``F_k`` may be read from another map than the one that scores the candidates
(``keypoint_map``, e.g. the frozen backbone layer the exo prototypes live in) and ``proj``
may be the identity (``keypoint_feature_dim = 0``): then nothing trainable lies between
the selection and ``f_gk``, so ``L_cos`` can only fall by selecting other candidates.

Rows and columns: a candidate ``(u, v)`` (column, row) is compared with the centre of
grid cell (row ``i``, column ``j``) at ``((j + 0.5) * cell_w, (i + 0.5) * cell_h)``; see
:func:`disc_weights` (defect 2 of the authors' release swapped them).
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
import torch
from scipy.optimize import linear_sum_assignment
from torch import nn

from ..errors import NotEnoughCandidatesError


@dataclass
class SelectorConfig:
    """``disc_radius_px`` is in pixels of the model input (``image_size`` square).
    ``keypoint_feature_dim``: width of ``f_gk`` after ``proj``; 0 = no projection (``f_gk``
    is the sum of the keypoint features in the space of the map they are read from)."""

    key_dim: int = 128
    keypoint_feature_dim: int = 512
    disc_radius_px: float = 21.0
    temperature: float = 1.0


@dataclass
class Selection:
    """Selector output for a batch of ``B`` images, ``R`` roles and ``N`` candidates.

    ``logits``/``probs``/``weights`` ``(B, R, N)`` (``weights`` = straight-through one-hot
    when hard, else ``probs``); ``index`` ``(B, R)`` chosen candidate per role; ``scores``
    ``(B, R)`` probability of the chosen candidate; ``keypoint_features`` ``(B, R, D)``;
    ``f_gk`` ``(B, keypoint_feature_dim)``.
    """

    logits: torch.Tensor
    probs: torch.Tensor
    weights: torch.Tensor
    index: torch.Tensor
    scores: torch.Tensor
    keypoint_features: torch.Tensor
    f_gk: torch.Tensor


def disc_weights(pixels: torch.Tensor, grid_hw: tuple[int, int], image_hw: tuple[int, int],
                 radius_px: float) -> torch.Tensor:
    """Row-normalised ``(B, N, h*w)`` averaging weights of the grid cells in each disc.

    ``pixels`` ``(B, N, 2)`` are ``(u, v)`` in an ``image_hw`` image covered by an
    ``(h, w)`` grid; column ``i*w + j`` is cell (row ``i``, col ``j``), the order of
    :func:`~mka_perception.model.candidates.flatten_feature_map`.
    """
    (h, w), (height, width) = grid_hw, image_hw
    rows, cols = torch.meshgrid(torch.arange(h, device=pixels.device),
                                torch.arange(w, device=pixels.device), indexing="ij")
    centres = torch.stack([(cols.reshape(-1) + 0.5) * (width / w),
                           (rows.reshape(-1) + 0.5) * (height / h)], dim=-1)     # (hw, 2) (x, y)
    point = pixels.float() + 0.5                                                 # pixel centres
    distance = torch.cdist(point, centres[None].expand(len(pixels), -1, -1))     # (B, N, hw)
    inside = (distance <= radius_px).float()
    nearest = torch.nn.functional.one_hot(distance.argmin(-1), h * w).float()
    inside = torch.where(inside.sum(-1, keepdim=True) > 0, inside, nearest)
    return inside / inside.sum(-1, keepdim=True)


def assign_roles(log_probs: np.ndarray, valid: np.ndarray) -> np.ndarray:
    """Distinct candidate per role maximising the summed ``log_probs`` ``(R, N)``."""
    roles = log_probs.shape[0]
    columns = np.flatnonzero(valid)
    if len(columns) < roles:
        raise NotEnoughCandidatesError(f"{len(columns)} valid candidate keypoints, need at least "
                                       f"{roles} (one per role)")
    _, chosen = linear_sum_assignment(-log_probs[:, columns])
    return columns[chosen]


class KeypointSelector(nn.Module):
    """Per-(affordance, role) queries over candidate disc features; see the module doc."""

    def __init__(self, feature_dim: int, num_classes: int, num_roles: int = 3,
                 config: SelectorConfig | None = None) -> None:
        super().__init__()
        self.config = config or SelectorConfig()
        self.num_roles = num_roles
        self.queries = nn.Parameter(torch.randn(num_classes, num_roles, self.config.key_dim) * 0.1)
        self.key = nn.Linear(feature_dim, self.config.key_dim)
        dim = self.config.keypoint_feature_dim
        self.proj = nn.Linear(feature_dim, dim) if dim else nn.Identity()

    def candidate_features(self, features: torch.Tensor, pixels: torch.Tensor,
                           image_hw: tuple[int, int]) -> torch.Tensor:
        """Disc-averaged features ``(B, N, D)`` of candidates ``(B, N, 2)`` in ``image_hw`` px."""
        batch, dim, h, w = features.shape
        weights = disc_weights(pixels, (h, w), image_hw, self.config.disc_radius_px)
        flat = features.permute(0, 2, 3, 1).reshape(batch, h * w, dim)          # (B, hw, D)
        return weights @ flat

    def forward(self, features: torch.Tensor, pixels: torch.Tensor, valid: torch.Tensor,
                affordance: torch.Tensor, image_hw: tuple[int, int], hard: bool = True,
                keypoint_map: torch.Tensor | None = None) -> Selection:
        """Select keypoints. ``features`` ``(B, D, h, w)``; ``pixels`` ``(B, N, 2)`` in
        ``image_hw`` pixels (the model input, ``image_size`` square); ``valid`` ``(B, N)``
        bool; ``affordance`` ``(B,)`` class indices; ``keypoint_map`` ``(B, D', h', w')``
        the keypoint features are read from (default ``features``)."""
        valid = valid.bool()
        g = self.candidate_features(features, pixels, image_hw)                  # (B, N, D)
        keys = self.key(g)                                                        # (B, N, K)
        queries = self.queries[affordance]                                        # (B, R, K)
        scale = math.sqrt(self.config.key_dim) * self.config.temperature
        logits = (queries @ keys.transpose(1, 2)) / scale                        # (B, R, N)
        logits = logits.masked_fill(~valid[:, None, :], float("-inf"))
        probs = torch.softmax(logits, dim=-1)
        log_probs = torch.log_softmax(logits, dim=-1).detach().cpu().numpy()
        valid_np = valid.cpu().numpy()
        index = torch.as_tensor(np.stack([assign_roles(log_probs[b], valid_np[b])
                                          for b in range(len(log_probs))]), device=probs.device)
        one_hot = torch.nn.functional.one_hot(index, probs.shape[-1]).to(probs.dtype)
        weights = one_hot + probs - probs.detach() if hard else probs
        disc = g if keypoint_map is None else self.candidate_features(keypoint_map, pixels, image_hw)
        keypoint_features = weights @ disc                                        # (B, R, D)
        f_gk = self.proj(keypoint_features).sum(dim=1)
        scores = probs.gather(-1, index[..., None])[..., 0]
        return Selection(logits, probs, weights, index, scores, keypoint_features, f_gk)
