"""The closed loop's keypoint sources that read the frame: the checkpoint's keypoints, the
candidate oracle (the checkpoint's own candidates nearest the ground truth) and the pixel
oracle (the ground truth's own pixels, lifted), each with its keypoints' far-side points."""
from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from mka_msgs_py.poses import transform_points
from mka_msgs_py.recording.frames import read_rgbd_frames
from mka_perception.geometry.lifting import lift_keypoints
from mka_sim.keypoint_source import (CandidateOracleKeypoints, CheckpointKeypoints,
                                    PixelOracleKeypoints)

REPO = Path(__file__).resolve().parents[2]
CHECKPOINT = REPO / "models" / "cmka_sim_cell.pt"
RECORDING = REPO / "tests" / "fixtures" / "recordings" / "demo"


@pytest.fixture(scope="module")
def frame():
    return next(iter(read_rgbd_frames(RECORDING)))


@pytest.fixture(scope="module")
def oracle():
    return CandidateOracleKeypoints(str(CHECKPOINT))


def lifted_candidates(source, frame) -> np.ndarray:
    """The frame's valid candidates lifted to the base frame, as the source lifts them."""
    predictor = source._predictor
    prediction = predictor.predict(frame.rgb, frame.depth_m, frame.intrinsics, "press drill")
    pixels = prediction.candidates.pixels[prediction.candidates.valid]
    lifted = lift_keypoints(pixels, frame.depth_m, frame.intrinsics, predictor.lifter.config,
                            prediction.masks.regions.any(axis=0))          # object pixels only
    return transform_points(predictor.lifter.output_from_camera, lifted.points[lifted.valid])


def test_each_role_gets_the_candidate_nearest_its_ground_truth(oracle, frame):
    candidates = lifted_candidates(oracle, frame)
    assert len(candidates) >= 3
    truth = candidates[[2, 0, 1]] + np.array([0.001, -0.001, 0.0005])   # near three of them
    found = oracle.keypoints("Press Drill", frame.rgb, frame.depth_m, frame.intrinsics, truth)
    np.testing.assert_array_equal(found.points, candidates[[2, 0, 1]])
    assert found.far_side.shape == (3, 3)          # behind each chosen candidate on its ray
    camera = oracle._predictor.calibration.base_from_camera[:3, 3]
    for near, far in zip(found.points, found.far_side[np.isfinite(found.far_side).all(axis=1)]):
        ray = (near - camera) / np.linalg.norm(near - camera)
        assert 0.0 < (far - near) @ ray < 0.1
        np.testing.assert_allclose(np.cross(far - near, ray), 0.0, atol=1e-9)


def test_a_hidden_contact_picks_the_candidate_whose_far_side_it_is(oracle, frame):
    found = oracle.keypoints("Press Drill", frame.rgb, frame.depth_m, frame.intrinsics,
                             lifted_candidates(oracle, frame)[:3])
    has_far = np.isfinite(found.far_side).all(axis=1)
    assert has_far.any()
    truth = np.where(has_far[:, None], found.far_side, found.points)   # behind where seen
    again = oracle.keypoints("Press Drill", frame.rgb, frame.depth_m, frame.intrinsics, truth)
    np.testing.assert_array_equal(again.points, found.points)
    np.testing.assert_array_equal(again.far_side[has_far], truth[has_far])


def test_two_roles_never_share_a_candidate(oracle, frame):
    candidates = lifted_candidates(oracle, frame)
    truth = np.repeat(candidates[:1], 3, axis=0)                     # all nearest one candidate
    chosen = oracle.keypoints("Press Drill", frame.rgb, frame.depth_m, frame.intrinsics,
                              truth).points
    assert np.isfinite(chosen).all() and len(np.unique(chosen, axis=0)) == 3
    assert any(np.array_equal(row, candidates[0]) for row in chosen)


def test_the_checkpoint_source_returns_its_selected_keypoints_among_the_candidates(frame):
    source = CheckpointKeypoints(str(CHECKPOINT))
    found = source.keypoints("Press Drill", frame.rgb, frame.depth_m, frame.intrinsics, None)
    points = found.points
    prediction = source._predictor.predict(frame.rgb, frame.depth_m, frame.intrinsics,
                                           "press drill")
    np.testing.assert_array_equal(found.far_side, prediction.far_points)
    np.testing.assert_array_equal(prediction.has_far_side,
                                  np.isfinite(prediction.far_points).all(axis=1))
    candidates = lifted_candidates(source, frame)
    assert points.shape == (3, 3)
    for point in points[np.isfinite(points).all(axis=1)]:
        assert np.min(np.linalg.norm(candidates - point, axis=1)) < 1e-9


def object_points(source: PixelOracleKeypoints, frame, pixels) -> np.ndarray:
    """``pixels`` of the frame's object lifted to the base frame as the source lifts them."""
    mask = source._masks.object_mask(frame.depth_m, frame.intrinsics)
    return source._lifter.lift(np.asarray(pixels, float), frame.depth_m, frame.intrinsics, mask)[1]


def test_the_pixel_oracle_lifts_the_ground_truths_own_pixels(frame):
    source = PixelOracleKeypoints()
    mask = source._masks.object_mask(frame.depth_m, frame.intrinsics)
    rows, cols = np.nonzero(mask)
    picks = np.linspace(0, len(rows) - 1, 5).astype(int)[1:4]            # inside the object
    truth = object_points(source, frame, np.stack([cols[picks], rows[picks]], axis=1))
    assert np.isfinite(truth).all()
    np.testing.assert_allclose(source.pixels(truth, frame.intrinsics),
                               np.stack([cols[picks], rows[picks]], axis=1), atol=1e-6)
    points = source.keypoints("Press Drill", frame.rgb, frame.depth_m, frame.intrinsics,
                              truth).points
    np.testing.assert_allclose(points, truth, atol=1e-9)


def test_a_hidden_contact_comes_back_on_the_surface_in_front_of_it(frame):
    source = PixelOracleKeypoints()
    mask = source._masks.object_mask(frame.depth_m, frame.intrinsics)
    rows, cols = np.nonzero(mask)
    pixel = np.array([[cols[len(cols) // 2], rows[len(rows) // 2]]], float)
    surface = object_points(source, frame, pixel)[0]
    camera = source._lifter.calibration.base_from_camera[:3, 3]
    behind = surface + 0.03 * (surface - camera) / np.linalg.norm(surface - camera)   # 3 cm deeper
    found = source.keypoints("Press Drill", frame.rgb, frame.depth_m, frame.intrinsics,
                             np.stack([behind, surface, surface]))
    np.testing.assert_allclose(found.points[0], surface, atol=1e-6)
    # its far-side point lies deeper on the same ray, within the tool's width
    depth = (found.far_side[0] - surface) @ (surface - camera) / np.linalg.norm(surface - camera)
    assert 0.005 < depth < 0.1
    np.testing.assert_allclose(np.cross(found.far_side[0] - surface, surface - camera), 0.0,
                               atol=1e-9)


def test_pixel_noise_has_its_standard_deviation_and_repeats_for_a_seed(frame):
    truth = np.array([[0.5, 0.0, 0.1], [0.45, 0.05, 0.1], [0.55, -0.05, 0.12]])
    exact = PixelOracleKeypoints().pixels(truth, frame.intrinsics)
    noisy = [PixelOracleKeypoints(5.0, seed) for seed in (3, 3, 4)]
    draws = [np.concatenate([s.pixels(truth, frame.intrinsics) - exact for _ in range(400)])
             for s in noisy]
    np.testing.assert_array_equal(draws[0], draws[1])
    assert not np.array_equal(draws[0], draws[2])
    assert abs(draws[0].std() - 5.0) < 0.3 and abs(draws[0].mean()) < 0.3


@pytest.mark.parametrize("noise", [-1.0, float("nan"), float("inf")])
def test_the_pixel_oracle_refuses_a_bad_noise(noise):
    with pytest.raises(ValueError, match="pixel noise"):
        PixelOracleKeypoints(noise)
