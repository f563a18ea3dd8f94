"""The cartoon FAH generator (a test helper): layout, determinism, contacts on the tool,
split separation."""
from __future__ import annotations

import filecmp
import json
from dataclasses import replace

import numpy as np
import pytest

from .cartoon.fah_writer import generate
from .cartoon.render import SceneConfig, ScenePainter, _binned_uniform
from .cartoon.tool_templates import TEMPLATES, template_for
from .conftest import TINY


def test_layout_and_counts(tiny_root):
    seen = tiny_root / "Seen"
    drill = seen / "trainset" / "egocentric" / "press" / "drill"
    assert len(list(drill.glob("*.jpg"))) == 4 and len(list(drill.glob("*.json"))) == 4
    assert len(list((seen / "trainset" / "exocentric" / "hold" / "hammer").glob("*.jpg"))) == 4
    gts = sorted((seen / "testset" / "GT" / "click" / "flashlight").glob("*_heatmap.png"))
    assert len(gts) == 3
    doc = json.loads(next(drill.glob("*.json")).read_text())
    assert doc["shapes"][0]["shape_type"] == "point"


def test_generation_is_deterministic(tmp_path, tiny_root):
    generate(tmp_path, TINY)
    for rel in ("Seen/trainset/exocentric/press/drill/drill_exo_0002.jpg",
                "Seen/testset/GT/hold/hammer/hammer_ego_0001_heatmap.png",
                "Seen/trainset/egocentric/click/flashlight/flashlight_ego_0003.json"):
        assert filecmp.cmp(tmp_path / rel, tiny_root / rel, shallow=False)


@pytest.mark.parametrize("name", sorted(TEMPLATES))
def test_contacts_and_prompt_lie_on_the_tool(name):
    template = TEMPLATES[name]
    painter = ScenePainter(replace(SceneConfig(), size=112))
    for affordance in template.contacts:
        assert len(template.contacts[affordance]) == 3
        for seed in range(3):
            scene = painter.paint(template, affordance, "train", np.random.default_rng(seed), with_hand=False)
            for x, y in np.vstack([scene.contacts_xy, scene.prompt_xy]):
                r, c = int(round(y)), int(round(x))
                assert scene.tool_mask[max(r - 2, 0):r + 3, max(c - 2, 0):c + 3].any(), (name, x, y)


def test_hand_changes_the_image_near_contacts():
    template = template_for("press", "drill")
    painter = ScenePainter(replace(SceneConfig(), size=112))
    bare = painter.paint(template, "press", "train", np.random.default_rng(3), with_hand=False)
    hand = painter.paint(template, "press", "train", np.random.default_rng(3), with_hand=True)
    x, y = np.round(hand.contacts_xy[0]).astype(int)
    assert np.abs(hand.rgb.astype(int) - bare.rgb.astype(int))[y - 3:y + 4, x - 3:x + 4].mean() > 10


def test_train_and_test_bins_are_disjoint():
    train = [_binned_uniform(np.random.default_rng(i), 24.0, 6.0, "train") for i in range(200)]
    test = [_binned_uniform(np.random.default_rng(i), 24.0, 6.0, "test") for i in range(200)]
    train_bins = {int((v + 24) // 6) for v in train}
    test_bins = {int((v + 24) // 6) for v in test}
    assert train_bins and test_bins and not train_bins & test_bins


def test_unknown_pair_is_a_clear_error(tmp_path):
    with pytest.raises(KeyError, match="press"):
        generate(tmp_path, replace(TINY, pairs=("press_kettle",), train_ego=1))
    with pytest.raises(KeyError, match="no synthetic template"):
        template_for("hold", "teapot")
