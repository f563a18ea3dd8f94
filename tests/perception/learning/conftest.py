"""A tiny synthetic FAH-format dataset generated once per test session (seconds)."""
from __future__ import annotations

from dataclasses import replace

import pytest

from mka_perception.synthetic.fah_writer import SynthConfig, generate
from mka_perception.synthetic.render import SceneConfig

TINY = SynthConfig(pairs=("press_drill", "click_flashlight", "hold_hammer"), train_ego=4, train_exo=4,
                   test_ego=3, seed=7, scene=replace(SceneConfig(), size=112))


@pytest.fixture(scope="session")
def tiny_root(tmp_path_factory):
    root = tmp_path_factory.mktemp("fah_tiny")
    generate(root, TINY)
    return root
