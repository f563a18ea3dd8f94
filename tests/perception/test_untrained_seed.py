"""An untrained predictor (no checkpoint) is reproducible: same init_seed, same weights."""
from __future__ import annotations

import torch

from mka_perception.pipeline import KeypointPredictor, PredictorConfig


def _weights(seed: int) -> dict[str, torch.Tensor]:
    predictor = KeypointPredictor(PredictorConfig(image_size=56, init_seed=seed))
    return predictor.model.state_dict()


def test_same_seed_same_model_other_seed_other_model():
    first, again, other = _weights(0), _weights(0), _weights(1)
    assert all(torch.equal(first[k], again[k]) for k in first)
    assert any(not torch.equal(first[k], other[k]) for k in first)


def test_seeding_leaves_the_global_generator_alone():
    torch.manual_seed(123)
    expected = torch.rand(3)
    torch.manual_seed(123)
    _weights(0)
    assert torch.equal(torch.rand(3), expected)
