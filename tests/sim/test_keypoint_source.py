"""The closed loop's keypoint sources that run perception: the checkpoint's keypoints, and
the candidate oracle (the checkpoint's own candidates nearest the ground truth)."""
from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from mka_msgs_py.poses import transform_points
from mka_msgs_py.recording.frames import read_rgbd_frames
from mka_perception.geometry.lifting import lift_keypoints
from mka_sim.keypoint_source import CandidateOracleKeypoints, CheckpointKeypoints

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
    lifted = lift_keypoints(pixels, frame.depth_m, frame.intrinsics, predictor.lifting,
                            prediction.masks.regions.any(axis=0))          # object pixels only
    return transform_points(predictor.output_from_camera, lifted.points[lifted.valid])


def test_each_role_gets_the_candidate_nearest_its_ground_truth(oracle, frame):
    candidates = lifted_candidates(oracle, frame)
    assert len(candidates) >= 3
    truth = candidates[[2, 0, 1]] + np.array([0.001, -0.001, 0.0005])   # near three of them
    chosen = oracle.keypoints("Press Drill", frame.rgb, frame.depth_m, frame.intrinsics, truth)
    np.testing.assert_array_equal(chosen, candidates[[2, 0, 1]])


def test_two_roles_never_share_a_candidate(oracle, frame):
    candidates = lifted_candidates(oracle, frame)
    truth = np.repeat(candidates[:1], 3, axis=0)                     # all nearest one candidate
    chosen = oracle.keypoints("Press Drill", frame.rgb, frame.depth_m, frame.intrinsics, truth)
    assert np.isfinite(chosen).all() and len(np.unique(chosen, axis=0)) == 3
    assert any(np.array_equal(row, candidates[0]) for row in chosen)


def test_the_checkpoint_source_returns_its_selected_keypoints_among_the_candidates(frame):
    source = CheckpointKeypoints(str(CHECKPOINT))
    points = source.keypoints("Press Drill", frame.rgb, frame.depth_m, frame.intrinsics, None)
    candidates = lifted_candidates(source, frame)
    assert points.shape == (3, 3)
    for point in points[np.isfinite(points).all(axis=1)]:
        assert np.min(np.linalg.norm(candidates - point, axis=1)) < 1e-9
