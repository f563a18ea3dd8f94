"""LMSC candidate keypoints (paper Sec. III-A, Eq. 3-4): PCA + K-means per object region.

For each of the ``S`` region masks, the dense features of the region's pixels are
gathered as a ``(pixels, C)`` matrix (each row is one pixel's feature vector; see
:func:`flatten_feature_map` and :func:`sample_features`), reduced to ``pca_dims`` with PCA,
clustered into ``J`` K-means centres, and every centre is mapped to the member pixel
nearest to it in PCA space. A region with too few pixels contributes its centroid
(snapped to the nearest member pixel so it lies on the object). Candidates closer than
``merge_radius_px`` (pixels of the input image) to an earlier one are merged. The result
always has ``N = S * J`` slots with a validity mask: nothing is padded with copies.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import torch
import torch.nn.functional as F
from sklearn.cluster import KMeans


@dataclass
class CandidateConfig:
    """LMSC parameters. Pixel quantities are in pixels of the image given to the model."""

    num_regions: int = 3
    clusters_per_region: int = 4
    pca_dims: int = 3
    min_region_pixels: int = 16
    max_pixels_per_region: int = 4096
    merge_radius_px: float = 6.0
    kmeans_n_init: int = 3
    seed: int = 0

    @property
    def num_candidates(self) -> int:
        """``N = S * J``."""
        return self.num_regions * self.clusters_per_region


@dataclass
class Candidates:
    """``N`` candidate slots: ``pixels`` ``(N, 2)`` as ``(u, v)`` = (column, row), ``valid``
    ``(N,)``, the ``region`` index of each slot and whether it is a centroid fallback."""

    pixels: np.ndarray
    valid: np.ndarray
    region: np.ndarray
    from_centroid: np.ndarray

    @property
    def num_valid(self) -> int:
        return int(self.valid.sum())


def flatten_feature_map(feature_map: torch.Tensor) -> torch.Tensor:
    """``(C, h, w)`` -> ``(h*w, C)``; row ``i*w + j`` is the feature of grid cell (row i, col j).

    Permute first, then reshape: a plain ``view(-1, C)`` of a ``(C, h, w)`` tensor would
    mix pixels inside every row (defect 1 of the authors' release).
    """
    channels = feature_map.shape[0]
    return feature_map.permute(1, 2, 0).reshape(-1, channels)


def sample_features(feature_map: torch.Tensor, pixels: np.ndarray,
                    image_hw: tuple[int, int]) -> torch.Tensor:
    """Bilinear features ``(P, C)`` at integer pixels ``(P, 2)`` ``(u, v)`` of an
    ``image_hw`` image covered by ``feature_map`` ``(C, h, w)``."""
    height, width = image_hw
    pixels = torch.as_tensor(np.asarray(pixels, dtype=np.float32), device=feature_map.device)
    grid = torch.stack([(pixels[:, 0] + 0.5) / width * 2.0 - 1.0,
                        (pixels[:, 1] + 0.5) / height * 2.0 - 1.0], dim=-1)
    sampled = F.grid_sample(feature_map[None].float(), grid[None, None], mode="bilinear",
                            padding_mode="border", align_corners=False)   # (1, C, 1, P)
    return sampled[0, :, 0].transpose(0, 1)                                # (P, C)


def _pca(features: np.ndarray, dims: int) -> np.ndarray:
    centred = features - features.mean(axis=0, keepdims=True)
    _, _, vt = np.linalg.svd(centred, full_matrices=False)
    return centred @ vt[:dims].T


def _region_candidates(feature_map: torch.Tensor, mask: np.ndarray,
                       config: CandidateConfig) -> tuple[np.ndarray, np.ndarray]:
    """Pixels ``(k, 2)`` (``k <= J``) and centroid flags of one region."""
    rows, cols = np.nonzero(mask)
    if rows.size == 0:
        return np.zeros((0, 2)), np.zeros(0, dtype=bool)
    members = np.stack([cols, rows], axis=1)                              # (P, 2) as (u, v)
    if rows.size < max(config.min_region_pixels, config.clusters_per_region):
        centroid = members.mean(axis=0)
        nearest = members[np.argmin(np.sum((members - centroid) ** 2, axis=1))]
        return nearest[None].astype(float), np.ones(1, dtype=bool)
    if len(members) > config.max_pixels_per_region:
        members = members[np.linspace(0, len(members) - 1, config.max_pixels_per_region).astype(int)]
    features = sample_features(feature_map, members, mask.shape).detach().cpu().numpy()
    reduced = _pca(features.astype(np.float64), min(config.pca_dims, features.shape[1]))
    distinct = len(np.unique(np.round(reduced, 9), axis=0))
    clusters = min(config.clusters_per_region, distinct)
    kmeans = KMeans(n_clusters=clusters, n_init=config.kmeans_n_init, random_state=config.seed)
    kmeans.fit(reduced)
    distances = ((reduced[None] - kmeans.cluster_centers_[:, None]) ** 2).sum(-1)  # (J, P)
    return members[np.argmin(distances, axis=1)].astype(float), np.zeros(clusters, dtype=bool)


def propose_candidates(feature_map: torch.Tensor, regions: np.ndarray,
                       config: CandidateConfig) -> Candidates:
    """Candidates for one image from its ``(C, h, w)`` features and ``(S', H, W)`` masks.

    ``S'`` may be smaller than ``num_regions`` (missing regions give invalid slots) but
    not larger.
    """
    regions = np.asarray(regions, dtype=bool)
    if regions.ndim != 3:
        raise ValueError(f"regions must be (S, H, W) masks, got shape {regions.shape}")
    if regions.shape[0] > config.num_regions:
        raise ValueError(f"{regions.shape[0]} regions given, the model takes {config.num_regions}")
    slots, per_region = config.num_candidates, config.clusters_per_region
    pixels = np.zeros((slots, 2))
    valid = np.zeros(slots, dtype=bool)
    region = np.repeat(np.arange(config.num_regions), per_region)
    from_centroid = np.zeros(slots, dtype=bool)
    for index, mask in enumerate(regions):
        found, centroid = _region_candidates(feature_map, mask, config)
        start = index * per_region
        pixels[start:start + len(found)] = found
        valid[start:start + len(found)] = True
        from_centroid[start:start + len(found)] = centroid
    kept: list[np.ndarray] = []
    for slot in np.flatnonzero(valid):
        if any(np.hypot(*(pixels[slot] - other)) <= config.merge_radius_px for other in kept):
            valid[slot] = False
        else:
            kept.append(pixels[slot])
    return Candidates(pixels, valid, region, from_centroid)
