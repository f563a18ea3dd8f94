"""Tiny CMKA configurations for fast tests (a 3-block, 48-wide ViT of the DINOv2 family)."""
from __future__ import annotations

from mka_perception.model.backbone import BackboneConfig
from mka_perception.model.candidates import CandidateConfig
from mka_perception.model.cmka import CMKA, CMKAConfig
from mka_perception.model.hff import HFFConfig
from mka_perception.model.selector import SelectorConfig


def tiny_config(image_size: int = 56, **candidates) -> CMKAConfig:
    return CMKAConfig(
        backbone=BackboneConfig(image_size=image_size, depth=3, embed_dim=48, num_heads=6),
        hff=HFFConfig(mlp_dim=32, feature_dim=32),
        candidates=CandidateConfig(**candidates),
        selector=SelectorConfig(key_dim=16, keypoint_feature_dim=16, disc_radius_px=10.0))


def tiny_model(image_size: int = 56, **candidates) -> CMKA:
    return CMKA(tiny_config(image_size, **candidates)).eval()
