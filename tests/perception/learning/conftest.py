"""A tiny cartoon FAH-format dataset generated once per test session (seconds)."""
from __future__ import annotations

from dataclasses import replace

import pytest

from .cartoon.fah_writer import SynthConfig, generate
from .cartoon.render import SceneConfig

TINY = SynthConfig(pairs=("press_drill", "click_flashlight", "hold_hammer"), train_ego=4, train_exo=4,
                   test_ego=3, seed=7, scene=replace(SceneConfig(), size=112))


@pytest.fixture(scope="session")
def tiny_root(tmp_path_factory):
    root = tmp_path_factory.mktemp("fah_tiny")
    generate(root, TINY)
    return root


def tiny_model_config():
    """A very small random ViT + heads at 112 px (8x8 grid) for fast CPU tests."""
    from mka_perception.model.backbone import BackboneConfig
    from mka_perception.model.cmka import CMKAConfig
    from mka_perception.model.hff import HFFConfig
    from mka_perception.model.selector import SelectorConfig
    return CMKAConfig(backbone=BackboneConfig(image_size=112, depth=3, embed_dim=48, num_heads=2),
                      hff=HFFConfig(mlp_dim=64, feature_dim=64),
                      selector=SelectorConfig(key_dim=32, keypoint_feature_dim=0, disc_radius_px=10.0))
