"""LMSC candidates: pixel features are gathered correctly (defect 1), K-means picks member
pixels, centroid fallback, pixel-radius merging and validity instead of padding (defect 4)."""
from __future__ import annotations

import numpy as np
import pytest
import torch

from mka_perception.model.candidates import (CandidateConfig, flatten_feature_map,
                                             propose_candidates, sample_features)


def coordinate_map(h: int, w: int) -> torch.Tensor:
    """(3, h, w) features whose vector at (row i, col j) is (i, j, 1): it encodes its pixel."""
    rows, cols = torch.meshgrid(torch.arange(h).float(), torch.arange(w).float(), indexing="ij")
    return torch.stack([rows, cols, torch.ones(h, w)])


def test_flatten_rows_are_pixel_features_defect_1():
    fmap = coordinate_map(5, 7)
    flat = flatten_feature_map(fmap)
    assert flat.shape == (35, 3)
    for index, (i, j, one) in enumerate(flat.tolist()):
        assert (i, j, one) == (index // 7, index % 7, 1.0)
    scrambled = fmap.reshape(-1, 3)            # the release's view(-1, C)
    assert not torch.equal(scrambled, flat)


def test_sample_features_reads_each_pixel_at_its_own_row_and_column():
    fmap = coordinate_map(6, 10)               # one cell per pixel: image is 6 rows x 10 cols
    pixels = np.array([[0, 0], [9, 0], [3, 5], [7, 2]])   # (u, v)
    features = sample_features(fmap, pixels, (6, 10)).numpy()
    np.testing.assert_allclose(features[:, 0], pixels[:, 1], atol=1e-5)   # row = v
    np.testing.assert_allclose(features[:, 1], pixels[:, 0], atol=1e-5)   # col = u


def clustered_map(height: int, width: int, blocks: dict) -> torch.Tensor:
    """Per-pixel features constant inside given column bands (distinct per band)."""
    fmap = torch.zeros(8, height, width)
    for value, (c0, c1) in blocks.items():
        fmap[value, :, c0:c1] = 5.0
    return fmap


def test_kmeans_candidates_are_member_pixels_one_per_feature_cluster():
    height, width = 40, 64
    fmap = clustered_map(height, width, {0: (0, 16), 1: (16, 32), 2: (32, 48), 3: (48, 64)})
    region = np.zeros((1, height, width), bool)
    region[0, 10:30, 4:60] = True
    config = CandidateConfig(num_regions=1, clusters_per_region=4, merge_radius_px=2.0)
    cands = propose_candidates(fmap, region, config)
    assert cands.valid.all() and not cands.from_centroid.any()
    u, v = cands.pixels[:, 0].astype(int), cands.pixels[:, 1].astype(int)
    assert region[0, v, u].all()
    assert sorted(u // 16) == [0, 1, 2, 3]      # one candidate in each feature band


def test_small_region_falls_back_to_centroid_and_missing_regions_are_invalid():
    fmap = torch.randn(8, 30, 30)
    regions = np.zeros((2, 30, 30), bool)
    regions[0, 10:13, 20:23] = True             # 9 pixels < min_region_pixels
    config = CandidateConfig(num_regions=3, clusters_per_region=4, min_region_pixels=16)
    cands = propose_candidates(fmap, regions, config)
    assert cands.pixels.shape == (12, 2) and cands.valid.shape == (12,)
    assert cands.valid.tolist() == [True] + [False] * 11
    assert cands.from_centroid[0]
    np.testing.assert_array_equal(cands.pixels[0], [21, 11])


def test_duplicates_are_merged_by_pixel_radius_not_padded():
    fmap = torch.zeros(4, 20, 20)
    regions = np.zeros((3, 20, 20), bool)
    regions[:, 5:8, 5:8] = True                 # three identical tiny regions -> same centroid
    cands = propose_candidates(fmap, regions, CandidateConfig(merge_radius_px=3.0))
    assert cands.num_valid == 1
    valid_pixels = cands.pixels[cands.valid]
    assert len(np.unique(valid_pixels, axis=0)) == len(valid_pixels)


def test_too_many_regions_is_a_clear_error():
    with pytest.raises(ValueError, match="regions given"):
        propose_candidates(torch.zeros(4, 8, 8), np.ones((4, 8, 8), bool), CandidateConfig())


def test_pca_axes_match_an_exact_eigendecomposition():
    from mka_perception.model.candidates import pca_feature_map, top_principal_axes
    generator = torch.Generator().manual_seed(0)
    rows = torch.randn(300, 40, generator=generator, dtype=torch.float64) * torch.linspace(5, 0.1, 40)
    centred = rows - rows.mean(0)
    exact = torch.linalg.eigh(centred.T @ centred)[1][:, -3:].flip(-1)
    approx = top_principal_axes(centred, 3)
    torch.testing.assert_close(torch.abs(exact.T @ approx), torch.eye(3, dtype=torch.float64),
                               atol=1e-6, rtol=0)
    assert pca_feature_map(torch.randn(40, 6, 5), 3).shape == (3, 6, 5)


def test_distinct_rows_counts_whole_rows_not_single_columns():
    from mka_perception.model.candidates import distinct_rows
    corners = np.array([[a, b, c] for a in (0.0, 1.0) for b in (0.0, 1.0) for c in (0.0, 1.0)])
    assert distinct_rows(np.repeat(corners, 5, axis=0), 4) == 4     # 2 values per column, 8 rows
    assert distinct_rows(np.repeat(corners[:3], 5, axis=0), 4) == 3
    assert distinct_rows(corners + np.array([[1e-8, 0, 0]]), 9) == 8  # rounding to 1e-6
    assert distinct_rows(np.linspace(0, 1, 30)[:, None] * np.ones((1, 3)), 4) == 4


def test_pca_stops_once_converged_with_the_axes_of_the_full_iteration():
    from mka_perception.model.candidates import top_principal_axes
    generator = torch.Generator().manual_seed(1)
    scales = torch.cat([torch.tensor([40.0, 20.0, 10.0]), torch.full((61,), 0.5)])
    rows = torch.randn(500, 64, generator=generator, dtype=torch.float64) * scales
    centred = rows - rows.mean(0)
    calls = []
    original = np.linalg.qr

    def counting_qr(*args, **kwargs):
        calls.append(1)
        return original(*args, **kwargs)

    np.linalg.qr, steps = counting_qr, {}
    try:
        for tolerance in (None, 1e-13, 0.0):
            calls.clear()
            steps[tolerance] = (top_principal_axes(centred, 3, tolerance=tolerance), len(calls))
            calls.clear()
            steps[tolerance, "float32"] = (top_principal_axes(centred.float(), 3, tolerance=tolerance),
                                           len(calls))
    finally:
        np.linalg.qr = original
    (early, early_qr), (full, full_qr) = steps[1e-13], steps[0.0]
    assert full_qr == 31 and early_qr < 15               # 30 steps + the start basis
    torch.testing.assert_close(torch.abs(early.T @ full), torch.eye(3, dtype=torch.float64),
                               atol=1e-12, rtol=0)
    # the default tolerance follows the rows' precision: float64 rows go to ~1e-12 as
    # above, float32 rows stop sooner at axes as good as their covariance
    default, default_qr = steps[None]
    torch.testing.assert_close(torch.abs(default.T @ full), torch.eye(3, dtype=torch.float64),
                               atol=1e-12, rtol=0)
    single, single_qr = steps[None, "float32"]
    assert single.dtype == torch.float32 and single_qr < default_qr
    torch.testing.assert_close(torch.abs(single.double().T @ full),
                               torch.eye(3, dtype=torch.float64), atol=1e-5, rtol=0)


def test_single_threaded_holds_blas_and_torch_at_one_thread_and_restores_them():
    from threadpoolctl import threadpool_info
    from mka_perception.model.candidates import single_threaded
    before_torch = torch.get_num_threads()
    before = {lib["filepath"]: lib["num_threads"] for lib in threadpool_info()}
    for _ in range(2):                                   # the library list is found once
        with single_threaded():
            assert torch.get_num_threads() == 1
            assert all(lib["num_threads"] == 1 for lib in threadpool_info()
                       if lib["user_api"] == "blas")
        assert torch.get_num_threads() == before_torch
        assert {lib["filepath"]: lib["num_threads"] for lib in threadpool_info()} == before
