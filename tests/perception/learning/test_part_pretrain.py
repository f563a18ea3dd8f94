"""mka-pretrain-backbone: per-patch part classification on part masks, weights that load."""
from __future__ import annotations

import dataclasses
import json
from pathlib import Path

import cv2
import numpy as np
import pytest
import torch
import yaml

from mka_perception.learning.part_pretrain import (PartData, PartDataError, PartPretrainer, PretrainConfig,
                                                   class_weights, patch_targets)
from mka_perception.model.backbone import BackboneConfig, DinoBackbone
from mka_perception.model.checkpoint import build_model
from mka_perception.model.weights import file_sha256, load_backbone_weights
from mka_perception.pretrain_backbone import main, pretrain_config_from_yaml
from mka_perception.train import config_from_yaml

TINY_BACKBONE = BackboneConfig(image_size=56, depth=2, embed_dim=48, num_heads=2, num_layers_out=2)
FAST = PretrainConfig(epochs=12, batch_size=4, lr=0.003, warmup_epochs=1, holdout_fraction=0.25)
REPO = Path(__file__).resolve().parents[3]


def write_parts(root: Path, count: int = 8, size: int = 64) -> Path:
    """``count`` images of a two-part 'tool' (red bar = part 1, blue square = part 2) on grey,
    their masks and parts.json."""
    rng = np.random.default_rng(0)
    images = {}
    for index in range(count):
        rgb = np.full((size, size, 3), 128, np.uint8)
        mask = np.zeros((size, size), np.uint8)
        x, y = (int(v) for v in rng.integers(4, size // 2, 2))
        rgb[y:y + 8, x:x + 28], mask[y:y + 8, x:x + 28] = (200, 30, 30), 1
        rgb[y + 8:y + 24, x:x + 16], mask[y + 8:y + 24, x:x + 16] = (30, 30, 200), 2
        (root / "img").mkdir(parents=True, exist_ok=True)
        (root / "masks").mkdir(exist_ok=True)
        cv2.imwrite(str(root / "img" / f"{index}.jpg"), cv2.cvtColor(rgb, cv2.COLOR_RGB2BGR))
        cv2.imwrite(str(root / "masks" / f"{index}.png"), mask)
        images[f"img/{index}.jpg"] = f"masks/{index}.png"
    (root / "parts.json").write_text(json.dumps(
        {"parts": {"0": "background", "1": "toy/bar", "2": "toy/box"}, "images": images}))
    return root


def test_patch_targets_are_part_shares_and_weights_balance():
    masks = np.zeros((1, 4, 4), np.uint8)
    masks[0, :2, :1] = 1
    targets = patch_targets(masks, 2, 2)
    assert targets.shape == (1, 2, 2, 2)
    assert torch.allclose(targets[0, :, 0, 0], torch.tensor([0.5, 0.5]))
    assert torch.allclose(targets.sum(1), torch.ones(1, 2, 2))
    weights = class_weights(np.array([0.9, 0.1, 0.0]), 1.0)
    assert weights[2] == 0 and torch.isclose(weights[1] / weights[0], torch.tensor(9.0))
    assert float((weights * torch.tensor([0.9, 0.1, 0.0])).sum()) == pytest.approx(1.0)
    assert torch.allclose(class_weights(np.array([0.9, 0.1]), 0.0), torch.ones(2))


def test_loss_decreases_and_holdout_is_never_trained_on(tmp_path):
    data = PartData.read(write_parts(tmp_path))
    trainer = PartPretrainer(TINY_BACKBONE, data, FAST)
    assert len(trainer.holdout) == 2 and not set(trainer.holdout) & set(trainer.train)
    logs = trainer.fit(progress=False)
    assert len(logs) == FAST.epochs
    assert logs[-1].loss < 0.7 * logs[0].loss
    assert logs[-1].holdout_accuracy is not None and 0.0 <= logs[-1].holdout_part_accuracy <= 1.0
    state = trainer.backbone_state()
    assert not any(key.startswith("heads") for key in state)


def test_same_seed_same_weights(tmp_path):
    data = PartData.read(write_parts(tmp_path))
    config = dataclasses.replace(FAST, epochs=2)
    first = PartPretrainer(TINY_BACKBONE, data, config)
    first.fit(progress=False)
    second = PartPretrainer(TINY_BACKBONE, data, config)
    second.fit(progress=False)
    for key, value in first.backbone_state().items():
        assert torch.equal(value, second.backbone_state()[key]), key


def test_cli_writes_weights_that_the_backbone_loader_loads(tmp_path):
    root = write_parts(tmp_path / "data")
    train_yaml = yaml.safe_load((REPO / "config" / "train.yaml").read_text())
    train_yaml["mka_train"]["ros__parameters"]["model"]["backbone"] = dataclasses.asdict(TINY_BACKBONE)
    (tmp_path / "train.yaml").write_text(yaml.safe_dump(train_yaml))
    out = tmp_path / "out" / "part_backbone.pt"
    assert main(["--data", str(root), "--out", str(out), "--train-config", str(tmp_path / "train.yaml"),
                 "--config", str(REPO / "config" / "pretrain.yaml"), "--epochs", "2",
                 "--batch-size", "4", "--no-progress"]) == 0
    sidecar = json.loads(out.with_name("part_backbone.pt.json").read_text())
    assert sidecar["sha256"] == file_sha256(out) and sidecar["parts"] == ["background", "toy/bar", "toy/box"]
    assert sidecar["config"]["epochs"] == 2 and len(sidecar["epochs"]) == 2
    assert len(out.with_name("part_backbone.pt.log.jsonl").read_text().splitlines()) == 2
    model = DinoBackbone(TINY_BACKBONE)
    info = load_backbone_weights(model.vit, out)
    assert (info.layout, info.sha256) == ("timm", sidecar["sha256"])
    saved = torch.load(out, weights_only=True)
    assert torch.equal(model.vit.state_dict()["blocks.0.attn.qkv.weight"], saved["blocks.0.attn.qkv.weight"])
    # the configured CMKA (the training YAML's model) takes it through backbone_weights
    cmka = build_model(config_from_yaml(str(tmp_path / "train.yaml")).model, str(out))
    assert torch.equal(cmka.backbone.vit.state_dict()["norm.weight"], saved["norm.weight"])


def test_shipped_yaml_equals_the_defaults():
    assert pretrain_config_from_yaml(str(REPO / "config" / "pretrain.yaml")) == PretrainConfig()


@pytest.mark.parametrize("field, value, match", [
    ("balance", 1.5, "balance"), ("epochs", 0, "epochs"), ("holdout_fraction", 1.0, "holdout"),
    ("crop_scale", (0.0, 1.0), "crop_scale"), ("colour_jitter", 1.0, "colour_jitter"), ("lr", 0.0, "lr")])
def test_bad_settings_are_refused(field, value, match):
    with pytest.raises(ValueError, match=match):
        dataclasses.replace(PretrainConfig(), **{field: value}).validate()


def test_bad_data_are_clear_errors(tmp_path, capsys):
    with pytest.raises(PartDataError, match="mka-sim-fah --part-masks"):
        PartData.read(tmp_path)
    root = write_parts(tmp_path / "data", count=2)
    cv2.imwrite(str(root / "masks" / "0.png"), np.full((64, 64), 7, np.uint8))
    data = PartData.read(root)
    with pytest.raises(PartDataError, match="part id 7"):
        PartPretrainer(TINY_BACKBONE, data, FAST)
    cv2.imwrite(str(root / "masks" / "0.png"), np.zeros((32, 64), np.uint8))
    with pytest.raises(PartDataError, match="is \\(32, 64\\)"):
        data.load(data.samples[0])
    (root / "masks" / "1.png").unlink()
    with pytest.raises(PartDataError, match="1.png does not exist"):
        PartData.read(root)
    (root / "parts.json").write_text(json.dumps({"parts": {"0": "background", "2": "x"}, "images": {}}))
    with pytest.raises(PartDataError, match="0..K"):
        PartData.read(root)
    (root / "parts.json").write_text("[]")
    with pytest.raises(PartDataError, match="not a parts index"):
        PartData.read(root)
    assert main(["--data", str(root), "--out", str(tmp_path / "w.pt")]) == 2
    assert "not a parts index" in capsys.readouterr().err
    (tmp_path / "bad.yaml").write_text("x:\n  ros__parameters:\n    epoch: 3\n")
    assert main(["--data", str(root), "--out", str(tmp_path / "w.pt"), "--config", str(tmp_path / "bad.yaml")]) == 2
    assert "unknown pretraining parameters ['epoch']" in capsys.readouterr().err
