"""Selector: rows/columns at keypoints (defect 2), distinct roles, differentiability, and
that training moves the choice (defect 3)."""
from __future__ import annotations

import numpy as np
import pytest
import torch

from mka_perception.errors import NotEnoughCandidatesError
from mka_perception.model.selector import (KeypointSelector, SelectorConfig, assign_roles,
                                           disc_weights)
from perception_models import tiny_model


def test_disc_weights_read_row_from_v_and_column_from_u_defect_2():
    h, w = 4, 9                                     # non-square grid, 10 px cells
    rows, cols = torch.meshgrid(torch.arange(h).float(), torch.arange(w).float(), indexing="ij")
    fmap = torch.stack([rows, cols])[None]          # (1, 2, h, w): (row, col) per cell
    pixels = torch.tensor([[[85.0, 5.0], [5.0, 35.0], [42.0, 21.0]]])   # (u, v)
    weights = disc_weights(pixels, (h, w), (40, 90), radius_px=1.0)
    flat = fmap.flatten(2).transpose(1, 2)
    read = (weights @ flat)[0]
    np.testing.assert_allclose(read.numpy(), [[0, 8], [3, 0], [2, 4]])


def test_assignment_never_puts_two_roles_on_one_candidate():
    log_probs = np.log(np.array([[0.9, 0.05, 0.05], [0.8, 0.1, 0.1], [0.7, 0.2, 0.1]]))
    chosen = assign_roles(log_probs, np.ones(3, bool))
    assert len(set(chosen.tolist())) == 3
    with pytest.raises(NotEnoughCandidatesError):
        assign_roles(log_probs, np.array([True, True, False]))


def fixed_input(model, n=6):
    torch.manual_seed(0)
    pixel_values = torch.randn(2, 3, 56, 56)
    pixels = torch.tensor([[[8.0 * k + 4, 6.0 * k + 3] for k in range(n)]] * 2)
    valid = torch.ones(2, n, dtype=torch.bool)
    valid[1, -1] = False
    return pixel_values, pixels, valid, torch.tensor([1, 4])


def test_gradients_reach_queries_keys_projection_and_hff():
    model = tiny_model()
    selection = model(*fixed_input(model), image_hw=(56, 56))
    assert selection.index.shape == (2, 3) and selection.f_gk.shape == (2, 16)
    assert (selection.index[1] != 5).all()          # invalid slot never chosen
    target = torch.randn(2, 16)
    loss = (1 - torch.cosine_similarity(selection.f_gk, target)).mean()
    loss.backward()
    for name, parameter in [("queries", model.selector.queries), ("key", model.selector.key.weight),
                            ("proj", model.selector.proj.weight),
                            ("hff alpha", model.hff.alpha_logits),
                            ("hff mlp", model.hff.mlp[0].weight)]:
        assert parameter.grad is not None and parameter.grad.abs().sum() > 0, name
    assert all(p.grad is None for p in model.backbone.parameters())


def test_optimisation_moves_the_functional_finger_to_a_target_candidate():
    model = tiny_model()
    inputs = fixed_input(model)
    with torch.no_grad():
        start = model(*inputs, image_hw=(56, 56)).index[0, 0].item()
    target = (start + 2) % 6
    params = [p for p in model.parameters() if p.requires_grad]
    optimiser = torch.optim.SGD(params, lr=0.5)
    for _ in range(30):
        optimiser.zero_grad()
        selection = model(*inputs, image_hw=(56, 56))
        loss = -torch.log(selection.probs[0, 0, target] + 1e-9)
        loss.backward()
        optimiser.step()
    with torch.no_grad():
        assert model(*inputs, image_hw=(56, 56)).index[0, 0].item() == target


def test_selection_depends_on_the_affordance_class():
    selector = KeypointSelector(4, num_classes=2, config=SelectorConfig(key_dim=4, disc_radius_px=1.0))
    with torch.no_grad():
        selector.key.weight.copy_(torch.eye(4))
        selector.key.bias.zero_()
        selector.queries.copy_(torch.tensor([[[9.0, 0, 0, 0], [0, 9, 0, 0], [0, 0, 9, 0]],
                                             [[0, 0, 0, 9.0], [0, 0, 9, 0], [0, 9, 0, 0]]]))
    features = torch.zeros(1, 4, 1, 4)
    for k in range(4):
        features[0, k, 0, k] = 1.0                  # cell k holds basis vector k
    pixels = torch.tensor([[[5.0, 5.0], [15.0, 5.0], [25.0, 5.0], [35.0, 5.0]]])
    valid = torch.ones(1, 4, dtype=torch.bool)
    first = selector(features, pixels, valid, torch.tensor([0]), (10, 40)).index
    second = selector(features, pixels, valid, torch.tensor([1]), (10, 40)).index
    assert first.tolist() == [[0, 1, 2]] and second.tolist() == [[3, 2, 1]]
