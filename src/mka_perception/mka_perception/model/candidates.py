"""LMSC candidate keypoints (paper Sec. III-A, Eq. 3-4): PCA + K-means per object region.

The dense map ``f_ms`` is reduced to ``pca_dims`` channels with PCA fitted on its grid
cells taken as a ``(cells, C)`` matrix (each row one cell's feature vector; see
:func:`flatten_feature_map`). For each of the ``S`` region masks the reduced features of
the region's pixels are gathered as ``(pixels, pca_dims)`` rows (:func:`sample_features`;
bilinear sampling commutes with the linear projection), clustered into ``J`` K-means
centres, and every centre is mapped to the member pixel nearest to it in PCA space. A region with too few pixels contributes its centroid
(snapped to the nearest member pixel so it lies on the object). Candidates closer than
``merge_radius_px`` (pixels of the input image) to an earlier one are merged. The result
always has ``N = S * J`` slots with a validity mask: nothing is padded with copies.
"""
from __future__ import annotations

from contextlib import contextmanager
from dataclasses import dataclass
from functools import lru_cache
from typing import Iterator

import cv2
import numpy as np
import torch
import torch.nn.functional as F
from threadpoolctl import ThreadpoolController


@dataclass
class CandidateConfig:
    """LMSC parameters. Pixel quantities are in pixels of the image given to the model.
    K-means: ``kmeans_n_init`` seeded attempts (best kept), each until the centres move
    less than ``kmeans_tolerance`` (PCA units) or ``kmeans_max_iterations``."""

    num_regions: int = 3
    clusters_per_region: int = 4
    pca_dims: int = 3
    min_region_pixels: int = 16
    max_pixels_per_region: int = 2048
    merge_radius_px: float = 6.0
    kmeans_n_init: int = 3
    kmeans_max_iterations: int = 100
    kmeans_tolerance: float = 1e-4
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


def top_principal_axes(centred: torch.Tensor, dims: int, iterations: int = 30,
                       oversample: int = 5, tolerance: float | None = None) -> torch.Tensor:
    """``(C, dims)`` top principal axes of centred rows ``(P, C)``, in decreasing variance,
    in the dtype and on the device of ``centred``.

    The covariance is formed in the rows' own precision (on the CPU by numpy, which runs
    ``X^T X`` as a symmetric rank-k update: half the work). Only ``dims`` axes are needed
    (a full eigendecomposition of a 512x512 matrix costs ~5x the covariance on the CPU), so
    they come from a deterministic subspace iteration on it, in float64 on the CPU, with a
    Rayleigh-Ritz step on every basis. It stops at the first basis whose top ``dims`` Ritz
    pairs ``(theta, v)`` satisfy ``|C v - theta v| <= tolerance * theta_max``, or after
    ``iterations`` steps. ``tolerance`` None: ``10 * eps`` for float32 rows (~1e-6: their
    covariance is not known more precisely, more steps would not move the axes) and 1e-13
    for float64 rows. Each axis is defined up to its sign.
    """
    if centred.device.type == "cpu":
        rows = centred.detach().numpy()
        covariance = (rows.T @ rows).astype(np.float64, copy=False)
    else:
        covariance = (centred.T @ centred).double().cpu().numpy()
    if tolerance is None:
        tolerance = 1e-13 if centred.dtype == torch.float64 else 10.0 * torch.finfo(centred.dtype).eps
    channels = covariance.shape[0]
    width = min(channels, dims + oversample)
    keep = min(dims, width)
    basis = np.linalg.qr(np.cos(np.arange(channels * width, dtype=np.float64)
                                .reshape(channels, width) * 0.618))[0]
    for step in range(iterations + 1):
        product = covariance @ basis                                   # C B
        values, ritz = np.linalg.eigh(basis.T @ product)               # ascending
        axes = basis @ ritz[:, -keep:]
        residual = np.linalg.norm(product @ ritz[:, -keep:] - axes * values[-keep:], axis=0)
        if step == iterations or bool((residual <= tolerance * abs(values[-1])).all()):
            break
        basis = np.linalg.qr(product)[0]
    return torch.from_numpy(np.ascontiguousarray(axes[:, ::-1])).to(centred)


def pca_feature_map(feature_map: torch.Tensor, dims: int) -> torch.Tensor:
    """``(C, h, w)`` -> ``(dims, h, w)``: the map projected on its top principal axes, in the
    map's precision but at least float32 (float32 features: covariance and projection in
    float32, as accurate as the features; half-precision maps are promoted)."""
    h, w = feature_map.shape[1:]
    rows = flatten_feature_map(feature_map.detach())
    rows = rows.to(torch.promote_types(rows.dtype, torch.float32))
    centred = rows - rows.mean(dim=0, keepdim=True)
    return (centred @ top_principal_axes(centred, dims)).reshape(h, w, -1).permute(2, 0, 1)


def _region_candidates(reduced_map: torch.Tensor, mask: np.ndarray,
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
    reduced = np.ascontiguousarray(sample_features(reduced_map, members, mask.shape).cpu().numpy(),
                                   dtype=np.float32)
    clusters = distinct_rows(reduced, config.clusters_per_region)
    centres = kmeans_centres(reduced, clusters, config)
    distances = ((reduced[None] - centres[:, None]) ** 2).sum(-1)                 # (J, P)
    return members[np.argmin(distances, axis=1)].astype(float), np.zeros(clusters, dtype=bool)


def distinct_rows(rows: np.ndarray, at_most: int, decimals: int = 6) -> int:
    """``min(at_most, number of distinct rows)`` of ``rows`` ``(P, D)`` rounded to
    ``decimals``. A row set has at least as many distinct rows as any of its columns has
    distinct values, so one column usually settles it without sorting whole rows."""
    rounded = np.round(rows, decimals)
    for column in rounded.T:
        if len(np.unique(column)) >= at_most:
            return at_most
    return min(at_most, len(np.unique(rounded, axis=0)))


def kmeans_centres(rows: np.ndarray, clusters: int, config: CandidateConfig) -> np.ndarray:
    """``(clusters, D)`` K-means centres of float32 ``rows`` ``(P, D)`` (OpenCV, k-means++
    seeding, best of ``kmeans_n_init`` attempts). OpenCV draws the seeding from the calling
    thread's RNG; it is reset to ``config.seed`` first, so the result depends on the rows
    alone."""
    cv2.setRNGSeed(config.seed)
    criteria = (cv2.TERM_CRITERIA_EPS + cv2.TERM_CRITERIA_MAX_ITER, config.kmeans_max_iterations,
                config.kmeans_tolerance)
    _, _, centres = cv2.kmeans(rows, clusters, None, criteria, config.kmeans_n_init,
                               cv2.KMEANS_PP_CENTERS)
    return centres


@lru_cache(maxsize=1)
def _thread_pools() -> ThreadpoolController:
    """The BLAS/OpenMP libraries of this process, found once (a scan of the loaded shared
    libraries costs ~0.8 ms; by the first request numpy, torch, OpenCV and SciPy are loaded)."""
    return ThreadpoolController()


@contextmanager
def single_threaded() -> Iterator[None]:
    """Run small linear algebra on one thread: on a busy 2-core CPU, thread hand-offs cost
    10-30x the work itself for 512x8 products and 4096x3 K-means. The BLAS summation
    order is then also the same in every process, whatever else it runs."""
    threads = torch.get_num_threads()
    torch.set_num_threads(1)
    try:
        with _thread_pools().limit(limits=1):
            yield
    finally:
        torch.set_num_threads(threads)


def propose_candidates(feature_map: torch.Tensor, regions: np.ndarray,
                       config: CandidateConfig) -> Candidates:
    """Candidates for one image from its ``(C, h, w)`` features and ``(S', H, W)`` masks.

    ``S'`` may be smaller than ``num_regions`` (missing regions give invalid slots) but
    not larger.
    """
    with single_threaded():
        return _propose(feature_map, regions, config)


def _propose(feature_map: torch.Tensor, regions: np.ndarray, config: CandidateConfig) -> Candidates:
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
    reduced_map = pca_feature_map(feature_map, config.pca_dims)
    for index, mask in enumerate(regions):
        found, centroid = _region_candidates(reduced_map, mask, config)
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
