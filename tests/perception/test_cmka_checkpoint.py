"""Checkpoint format: round trip of config, classes and every trainable weight; clear
errors for corrupt, foreign, wrong-version and mismatched files."""
from __future__ import annotations

import numpy as np
import pytest
import torch

from mka_perception.model.checkpoint import (CheckpointError, FORMAT, load_checkpoint,
                                             read_checkpoint, save_checkpoint)
from perception_models import tiny_model


def selection(model):
    torch.manual_seed(0)
    pixel_values = torch.randn(1, 3, 56, 56)
    pixels = torch.tensor([[[5.0, 5.0], [20.0, 30.0], [40.0, 12.0], [50.0, 50.0]]])
    with torch.no_grad():
        return model(pixel_values, pixels, torch.ones(1, 4, dtype=torch.bool), torch.tensor([2]),
                     (56, 56))


def test_round_trip_restores_hff_and_selector(tmp_path):
    model = tiny_model()
    with torch.no_grad():
        model.hff.alpha_logits.copy_(torch.tensor([0.5, -1.0, 2.0]))
    path = save_checkpoint(model, tmp_path / "ck" / "cmka.pt", include_backbone=True,
                           extra={"epoch": 3})
    loaded = load_checkpoint(path)
    assert loaded.config == model.config
    torch.testing.assert_close(loaded.hff.alpha, model.hff.alpha)
    a, b = selection(model), selection(loaded)
    torch.testing.assert_close(a.f_gk, b.f_gk)
    assert torch.equal(a.index, b.index)
    assert read_checkpoint(path)["extra"] == {"epoch": 3}


def test_checkpoint_without_backbone_holds_only_trainable_weights(tmp_path):
    model = tiny_model()
    path = save_checkpoint(model, tmp_path / "cmka.pt")
    state = read_checkpoint(path)["state_dict"]
    assert state and not any(key.startswith("backbone.") for key in state)
    assert {"hff.alpha_logits", "selector.queries"} <= set(state)
    with pytest.warns(RuntimeWarning, match="RANDOM"):
        load_checkpoint(path)


def test_corrupt_foreign_and_wrong_version_files(tmp_path):
    path = save_checkpoint(tiny_model(), tmp_path / "cmka.pt")
    data = path.read_bytes()
    (tmp_path / "cut.pt").write_bytes(data[:100])
    with pytest.raises(CheckpointError, match="corrupt or truncated"):
        load_checkpoint(tmp_path / "cut.pt")
    torch.save({"weights": torch.zeros(1)}, tmp_path / "foreign.pt")
    with pytest.raises(CheckpointError, match="not a CMKA checkpoint"):
        load_checkpoint(tmp_path / "foreign.pt")
    content = torch.load(path, weights_only=True)
    content["version"] = 99
    torch.save(content, tmp_path / "v99.pt")
    with pytest.raises(CheckpointError, match="version 99"):
        load_checkpoint(tmp_path / "v99.pt")
    with pytest.raises(CheckpointError, match="does not exist"):
        load_checkpoint(tmp_path / "absent.pt")


def test_weights_that_do_not_fit_the_config(tmp_path):
    path = save_checkpoint(tiny_model(), tmp_path / "cmka.pt")
    content = torch.load(path, weights_only=True)
    content["state_dict"]["selector.queries"] = torch.zeros(2, 3, 16)
    torch.save(content, tmp_path / "bad.pt")
    with pytest.raises(CheckpointError, match="shape mismatch.*selector.queries"):
        load_checkpoint(tmp_path / "bad.pt")
    content = torch.load(path, weights_only=True)
    content["config"]["hff"]["colour"] = 1
    torch.save(content, tmp_path / "badcfg.pt")
    with pytest.raises(CheckpointError, match="invalid model config.*colour"):
        load_checkpoint(tmp_path / "badcfg.pt")
    assert read_checkpoint(path)["format"] == FORMAT
    assert np.isfinite(read_checkpoint(path)["state_dict"]["hff.alpha_logits"].numpy()).all()
