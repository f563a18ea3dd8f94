"""KLD/SIM/NSS against maps whose scores are computed by hand."""
from __future__ import annotations

import math

import numpy as np
import pytest

from mka_perception.evaluation.heatmaps import HeatmapConfig, heatmap_to_uint8, keypoints_to_heatmap
from mka_perception.evaluation.metrics import HeatmapShapeError, score

N = 16  # 4x4 maps


def delta(row: int, col: int, value: float = 255.0) -> np.ndarray:
    m = np.zeros((4, 4))
    m[row, col] = value
    return m


def test_identical_delta_maps():
    s = score(delta(1, 2, 1.0), delta(1, 2))
    assert s.sim == pytest.approx(1.0)
    # Q = P = 1 at one pixel: 1 * ln(1/(1+1e-12) + 1e-12) ~ 0
    assert s.kld == pytest.approx(0.0, abs=1e-9)
    # z at the delta = (1 - 1/16) / sqrt(15/256) = sqrt(15); G marks one pixel
    assert s.nss == pytest.approx(math.sqrt(15), rel=1e-9)


def test_disjoint_delta_maps():
    s = score(delta(0, 0, 1.0), delta(3, 3))
    assert s.sim == pytest.approx(0.0, abs=1e-12)
    assert s.kld == pytest.approx(math.log(1.0 / 1e-12 + 1e-12), rel=1e-9)
    # z off the delta = (0 - 1/16) / sqrt(15/256) = -1/sqrt(15)
    assert s.nss == pytest.approx(-1.0 / math.sqrt(15), rel=1e-9)


def test_delta_prediction_on_uniform_gt():
    s = score(delta(2, 2, 5.0), np.full((4, 4), 255.0))
    q = 1.0 / N
    expected_kld = q * math.log(q / (1 + 1e-12) + 1e-12) + (N - 1) * q * math.log(q / 1e-12 + 1e-12)
    assert s.kld == pytest.approx(expected_kld, rel=1e-9)
    assert s.sim == pytest.approx(q)
    # uniform GT min-maxes to 0 everywhere: no fixation pixel, NSS = 0
    assert s.nss == pytest.approx(0.0, abs=1e-9)


def test_uniform_prediction_scores_as_empty():
    s = score(np.full((4, 4), 3.0), delta(1, 1))
    assert s.sim == pytest.approx(0.0, abs=1e-12)
    assert s.nss == 0.0
    assert s.kld == pytest.approx(math.log(1.0 / 1e-12 + 1e-12), rel=1e-9)


def test_prediction_is_resized_to_gt():
    pred = np.zeros((8, 8))
    pred[4:, 4:] = 1.0
    gt = np.zeros((4, 4))
    gt[2:, 2:] = 255
    assert score(pred, gt).sim > 0.9


def test_bad_maps_are_refused():
    with pytest.raises(HeatmapShapeError, match="2D"):
        score(np.zeros(4), np.zeros((4, 4)))
    with pytest.raises(HeatmapShapeError, match="NaN"):
        score(np.full((4, 4), np.nan), np.zeros((4, 4)))


def test_keypoint_heatmap_peaks_at_the_points_and_scales_with_size():
    config = HeatmapConfig()
    small = keypoints_to_heatmap(np.array([[20.0, 30.0]]), (112, 112), config)
    assert small.max() == pytest.approx(1.0)
    assert np.unravel_index(small.argmax(), small.shape) == pytest.approx((30, 20), abs=2)
    big = keypoints_to_heatmap(np.array([[80.0, 120.0]]), (448, 448), config)
    # same relative geometry at 4x the size: fraction above half maximum is equal
    assert (small > 0.5).mean() == pytest.approx((big > 0.5).mean(), rel=0.15)
    assert keypoints_to_heatmap(np.zeros((0, 2)), (10, 10)).max() == 0.0
    assert heatmap_to_uint8(big).dtype == np.uint8 and heatmap_to_uint8(big).max() == 255


def test_self_rendered_keypoints_score_perfectly():
    pts = np.array([[30.0, 40.0], [80.0, 60.0], [50.0, 100.0]])
    gt = heatmap_to_uint8(keypoints_to_heatmap(pts, (128, 128)))
    same = score(keypoints_to_heatmap(pts, (128, 128)), gt)
    other = score(keypoints_to_heatmap(pts[:, ::-1] + 20, (128, 128)), gt)
    assert same.sim > 0.99 and same.kld < 0.01
    assert other.sim < same.sim and other.kld > same.kld and other.nss < same.nss
