"""CMKA training losses: ``L = L_cls + L_cos`` (paper Eq. 6-7)."""
from __future__ import annotations

import torch
import torch.nn.functional as F


def classification_loss(class_scores: torch.Tensor, labels: torch.Tensor) -> torch.Tensor:
    """``L_cls``: cross-entropy of exo class scores (N, T) against affordance indices (N,)."""
    return F.cross_entropy(class_scores, labels)


def cosine_loss(f_op: torch.Tensor, f_gk: torch.Tensor) -> torch.Tensor:
    """``L_cos = 1 − cos(f_op, f_gk)`` averaged over the rows (M, C); zero for M = 0."""
    if f_op.shape[0] == 0:
        return f_gk.sum() * 0.0
    if f_op.shape != f_gk.shape:
        raise ValueError(f"f_op {tuple(f_op.shape)} and f_gk {tuple(f_gk.shape)} differ: the "
                         "selector's keypoint_feature_dim must equal the exo feature width")
    return (1.0 - F.cosine_similarity(f_op, f_gk, dim=-1)).mean()
