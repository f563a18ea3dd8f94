"""L_cos reaches the selection: with no projection, f_gk is the sum of the chosen candidates'
features of the frozen map, and its gradient reaches the queries; checkpoints that carry their
backbone load without the random-initialisation warning."""
from __future__ import annotations

import warnings

import pytest
import torch

from mka_perception.model.checkpoint import load_checkpoint, save_checkpoint
from mka_perception.model.cmka import CMKA
from mka_perception.model.selector import KeypointSelector, SelectorConfig

from .conftest import tiny_model_config


def test_unprojected_f_gk_is_the_sum_of_the_chosen_keypoint_map_features():
    torch.manual_seed(0)
    selector = KeypointSelector(8, num_classes=2, config=SelectorConfig(key_dim=4, keypoint_feature_dim=0,
                                                                       disc_radius_px=1.0))
    assert isinstance(selector.proj, torch.nn.Identity)
    features = torch.randn(1, 8, 4, 4)
    frozen = torch.randn(1, 5, 4, 4)                 # another width: the exo prototype space
    pixels = torch.tensor([[[5.0, 5.0], [15.0, 5.0], [25.0, 25.0], [35.0, 15.0]]])
    selection = selector(features, pixels, torch.ones(1, 4, dtype=torch.bool), torch.tensor([1]),
                         (40, 40), keypoint_map=frozen)
    cells = [(int(v) // 10, int(u) // 10) for u, v in pixels[0].tolist()]
    chosen = sum(frozen[0, :, cells[n][0], cells[n][1]] for n in selection.index[0].tolist())
    torch.testing.assert_close(selection.f_gk[0], chosen)
    target = torch.randn(5)
    (1 - torch.cosine_similarity(selection.f_gk, target[None])).sum().backward()
    assert selector.queries.grad is not None and selector.queries.grad[1].abs().sum() > 0
    assert selector.queries.grad[0].abs().sum() == 0          # other affordance untouched


def test_checkpoint_with_its_backbone_loads_without_the_random_warning(tmp_path):
    path = save_checkpoint(CMKA(tiny_model_config()), tmp_path / "with.pt", include_backbone=True)
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        load_checkpoint(path)
    bare = save_checkpoint(CMKA(tiny_model_config()), tmp_path / "bare.pt")
    with pytest.warns(RuntimeWarning, match="NO BACKBONE WEIGHTS"):
        load_checkpoint(bare)
