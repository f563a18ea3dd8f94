"""The fast paths of the request (batched RANSAC scoring, byte comparison of frames already
seen, in-place preprocessing, the covariance as a rank-k update, the distinct-row
shortcut) give the keypoints of the code they replaced on fixed inputs.

The expected values were recorded with the earlier implementation (per-hypothesis RANSAC
loop, blake2b frame digests, ``np.unique`` over whole rows, ``X^T X`` through torch) on
the same seeded tiny model and scenes: masks, candidates and keypoints must match
exactly, not within a tolerance.
"""
from __future__ import annotations

import numpy as np
import pytest
import torch

from mka_perception.pipeline import KeypointPredictor, PredictorConfig
from perception_models import tiny_model
from tabletop_scene import TabletopSceneConfig, render_tabletop

SCENES = {
    "bench": TabletopSceneConfig(),
    "yaw": TabletopSceneConfig(box_yaw_deg=-35.0, box_offset_m=(0.05, -0.03), tilt_deg=10.0,
                               seed=3),
}
EXPECTED = {
    "bench": {
        "keypoints": [[414, 234], [344, 253], [392, 220]],
        "candidates": [[392, 220], [360, 214], [414, 234], [366, 224], [344, 253], [313, 254],
                       [292, 241], [321, 277], [227, 279], [250, 257], [278, 274], [272, 292]],
        "region_sizes": [4172, 4172, 4171], "prompt": (320.0, 251.0)},
    "yaw": {
        "keypoints": [[452, 310], [280, 240], [400, 264]],
        "candidates": [[280, 240], [321, 220], [339, 238], [320, 209], [374, 255], [357, 242],
                       [400, 264], [391, 276], [439, 304], [452, 310], [418, 303], [409, 279]],
        "region_sizes": [3823, 3823, 3823], "prompt": (364.0, 271.0)},
}


@pytest.fixture(scope="module")
def predictor():
    with torch.random.fork_rng(devices=[]):
        torch.manual_seed(1)
        model = tiny_model(112)
    return KeypointPredictor(PredictorConfig(), model=model)


@pytest.mark.parametrize("name", sorted(SCENES))
def test_fast_path_gives_the_recorded_masks_candidates_and_keypoints(predictor, name):
    scene = render_tabletop(SCENES[name])
    expected = EXPECTED[name]
    prediction = predictor.predict(scene.rgb, scene.depth_m, scene.intrinsics, "press drill")
    assert prediction.masks.regions.sum(axis=(1, 2)).tolist() == expected["region_sizes"]
    assert prediction.masks.prompt == expected["prompt"]
    assert prediction.candidates.valid.all()
    np.testing.assert_array_equal(prediction.candidates.pixels, expected["candidates"])
    np.testing.assert_array_equal(prediction.pixels, expected["keypoints"])
    again = predictor.predict(scene.rgb, scene.depth_m, scene.intrinsics, "press drill")
    assert again.masks is prediction.masks          # the frame was seen: masks reused
    np.testing.assert_array_equal(again.pixels, prediction.pixels)
