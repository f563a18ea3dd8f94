"""Backbone weights: timm and original DINOv2 layouts load through the real path; truncated,
mismatched and missing files give clear errors; no weights warns loudly."""
from __future__ import annotations

import pytest
import torch
from timm.layers import resample_abs_pos_embed

from mka_perception.model.backbone import BackboneConfig, DinoBackbone
from mka_perception.model.checkpoint import build_model
from mka_perception.model.weights import WeightsError, load_backbone_weights
from perception_models import tiny_config

TINY = dict(depth=3, embed_dim=48, num_heads=6)


def source_backbone(image_size=56) -> DinoBackbone:
    torch.manual_seed(1)
    backbone = DinoBackbone(BackboneConfig(image_size=image_size, **TINY))
    for parameter in backbone.vit.parameters():
        parameter.data.normal_()
    return backbone


def assert_same_output(a: DinoBackbone, b: DinoBackbone) -> None:
    x = torch.randn(1, 3, 56, 56)
    with torch.no_grad():
        for left, right in zip(a(x), b(x)):
            torch.testing.assert_close(left, right)


def test_timm_layout_round_trip(tmp_path):
    source = source_backbone()
    torch.save(source.vit.state_dict(), tmp_path / "timm.pth")
    target = DinoBackbone(BackboneConfig(image_size=56, **TINY))
    info = load_backbone_weights(target.vit, tmp_path / "timm.pth")
    assert info.layout == "timm" and len(info.sha256) == 64
    assert_same_output(source, target)


def test_original_dinov2_layout_with_mask_token_and_518px_pos_embed(tmp_path):
    source = source_backbone()
    state = dict(source.vit.state_dict())
    state["mask_token"] = torch.zeros(1, 48)
    # the released checkpoints are 518 px (37 x 37 grid): store an embed that resamples back
    state["pos_embed"] = resample_abs_pos_embed(state["pos_embed"], new_size=[37, 37],
                                                num_prefix_tokens=1)
    torch.save({"teacher": {f"backbone.{k}": v for k, v in state.items()}}, tmp_path / "d.pth")
    target = DinoBackbone(BackboneConfig(image_size=56, **TINY))
    assert load_backbone_weights(target.vit, tmp_path / "d.pth").layout == "dinov2"
    assert target.vit.pos_embed.shape == source.vit.pos_embed.shape
    torch.testing.assert_close(target.vit.blocks[2].mlp.fc1.weight, source.vit.blocks[2].mlp.fc1.weight)


def test_truncated_file_is_a_clear_error(tmp_path):
    torch.save(source_backbone().vit.state_dict(), tmp_path / "w.pth")
    data = (tmp_path / "w.pth").read_bytes()
    (tmp_path / "w.pth").write_bytes(data[: len(data) // 2])
    with pytest.raises(WeightsError, match="corrupt or truncated"):
        load_backbone_weights(DinoBackbone(BackboneConfig(image_size=56, **TINY)).vit,
                              tmp_path / "w.pth")


def test_wrong_architecture_and_missing_file_are_clear_errors(tmp_path):
    torch.save(source_backbone().vit.state_dict(), tmp_path / "small.pth")
    bigger = DinoBackbone(BackboneConfig(image_size=56, depth=4, embed_dim=48, num_heads=6))
    with pytest.raises(WeightsError, match="missing.*blocks.3"):
        load_backbone_weights(bigger.vit, tmp_path / "small.pth")
    wider = DinoBackbone(BackboneConfig(image_size=56, depth=3, embed_dim=60, num_heads=6))
    with pytest.raises(WeightsError, match="pos_embed"):
        load_backbone_weights(wider.vit, tmp_path / "small.pth")
    torch.save({"foo": torch.zeros(2)}, tmp_path / "other.pth")
    with pytest.raises(WeightsError, match="not a DINOv2 ViT"):
        load_backbone_weights(bigger.vit, tmp_path / "other.pth")
    with pytest.raises(WeightsError, match="does not exist"):
        load_backbone_weights(bigger.vit, tmp_path / "absent.pth")


def test_no_weights_warns_loudly():
    with pytest.warns(RuntimeWarning, match="RANDOM initialisation"):
        build_model(tiny_config())


def test_preprocess_normalises_rgb_once_and_checks_input():
    backbone = DinoBackbone(BackboneConfig(image_size=28, **TINY))
    red = torch.zeros(28, 28, 3, dtype=torch.uint8).numpy()
    red[..., 0] = 255
    x = backbone.preprocess(red)
    assert x.shape == (1, 3, 28, 28)
    expected = [(1 - 0.485) / 0.229, (0 - 0.456) / 0.224, (0 - 0.406) / 0.225]
    torch.testing.assert_close(x[0, :, 5, 5], torch.tensor(expected))
    with pytest.raises(ValueError, match="RGB uint8"):
        backbone.preprocess(red.astype(float))
    with pytest.raises(ValueError, match="multiple of 14"):
        BackboneConfig(image_size=50).validate()
