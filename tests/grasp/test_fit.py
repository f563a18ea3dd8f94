"""Kabsch fit of the hand triangle onto object keypoints: exactness, noise statistics, errors."""
from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from scipy import stats

from grasp_helpers import apply, height, poses, rotation_from_quaternion, triangles
from mka_grasp.errors import KeypointError
from mka_grasp.fit import FitConfig, fit_triangle
from mka_grasp.triangle import side_lengths, triangle_frame
from mka_grasp.wrist_target import wrist_targets


@settings(max_examples=200, deadline=None)
@given(triangles(), poses())
def test_exact_keypoints_give_back_the_flange_pose(hand, flange):
    fit = fit_triangle(hand, apply(flange, hand))
    np.testing.assert_allclose(fit.transform, flange, atol=1e-9)
    wrist = wrist_targets(triangle_frame(fit.adjusted), triangle_frame(hand)).wrist
    np.testing.assert_allclose(wrist, flange, atol=1e-9)
    assert fit.rms_residual < 1e-9
    np.testing.assert_allclose(fit.adjusted, apply(flange, hand), atol=1e-9)


@settings(max_examples=100, deadline=None)
@given(triangles(), triangles(), poses())
def test_fit_is_a_proper_rigid_least_squares_solution(hand, obj, pose):
    fit = fit_triangle(hand, obj, FitConfig(max_residual_m=np.inf))
    rotation = fit.transform[:3, :3]
    np.testing.assert_allclose(rotation.T @ rotation, np.eye(3), atol=1e-12)
    assert np.linalg.det(rotation) == pytest.approx(1.0)
    np.testing.assert_allclose(side_lengths(fit.adjusted), side_lengths(hand), atol=1e-12)
    # The centroids coincide, and no nearby rigid motion does better.
    np.testing.assert_allclose(fit.adjusted.mean(axis=0), obj.mean(axis=0), atol=1e-12)
    cost = np.sum((fit.adjusted - obj) ** 2)
    rng = np.random.default_rng(0)
    for _ in range(10):
        perturb = np.eye(4)
        perturb[:3, :3] = rotation_from_quaternion(np.r_[rng.normal(0, 0.02, 3), 1.0])
        perturb[:3, 3] = rng.normal(0, 0.002, 3)
        assert np.sum((apply(perturb @ fit.transform, hand) - obj) ** 2) >= cost - 1e-12
    assert fit.rms_residual == pytest.approx(np.sqrt(cost / 3))
    np.testing.assert_allclose(fit.residuals, np.linalg.norm(fit.adjusted - obj, axis=1))


def test_noise_gives_rms_residual_per_point_of_sigma():
    # sum |r_i|^2 / sigma^2 follows chi^2 with 9 - 6 = 3 degrees of freedom, so the RMS
    # residual per point sqrt(sum |r_i|^2 / 3) estimates sigma.
    rng = np.random.default_rng(12345)
    sigma, draws = 1e-3, 3000
    scaled = []
    while len(scaled) < draws:
        hand = rng.uniform(-0.15, 0.15, (3, 3))
        if min(side_lengths(hand)) < 0.06 or height(hand) < 0.04:
            continue
        flange = np.eye(4)
        flange[:3, :3] = rotation_from_quaternion(rng.normal(size=4))
        flange[:3, 3] = rng.uniform(-1, 1, 3)
        noisy = apply(flange, hand) + rng.normal(0.0, sigma, (3, 3))
        fit = fit_triangle(hand, noisy)
        scaled.append(3 * fit.rms_residual ** 2 / sigma ** 2)
    scaled = np.array(scaled)
    assert np.mean(scaled / 3) == pytest.approx(1.0, abs=0.08)
    assert np.sqrt(np.mean(scaled / 3)) * sigma == pytest.approx(sigma, rel=0.04)
    assert stats.kstest(scaled, stats.chi2(df=3).cdf).pvalue > 1e-3


def test_residual_above_the_bound_is_rejected():
    hand = np.array([[0.035, 0, 0.156], [-0.035, 0, 0.156], [0, 0, 0]])
    stretched = hand * [1.0, 1.0, 1.3]
    with pytest.raises(KeypointError) as caught:
        fit_triangle(hand, stretched, FitConfig(max_residual_m=0.01))
    assert caught.value.reason == KeypointError.RESIDUAL
    assert "mm" in str(caught.value)
    assert fit_triangle(hand, stretched, FitConfig(max_residual_m=0.05)).rms_residual > 0.01


@pytest.mark.parametrize("obj, reason", [
    (np.zeros((2, 3)), KeypointError.WRONG_SHAPE),
    (np.zeros(9), KeypointError.WRONG_SHAPE),
    ([[0.1, 0, 0], [0, 0.1, np.nan], [0, 0, 0]], KeypointError.NON_FINITE),
    ([[0.1, 0, 0], [0.1, 0, 0], [0, 0, 0]], KeypointError.COINCIDENT),
    ([[0.1, 0, 0], [0.2, 0, 0], [0, 0, 0]], KeypointError.COLLINEAR),
])
def test_unusable_object_points_are_rejected(obj, reason):
    hand = np.array([[0.035, 0, 0.156], [-0.035, 0, 0.156], [0, 0, 0]])
    with pytest.raises(KeypointError) as caught:
        fit_triangle(hand, obj, FitConfig(max_residual_m=np.inf))
    assert caught.value.reason == reason
