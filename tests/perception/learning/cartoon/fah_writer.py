"""Writing a cartoon dataset in the FAH folder layout (docs/design.md section 7).

``<root>/Seen/trainset/{exocentric,egocentric}/<aff>/<tool>/``, ``<root>/Seen/testset/egocentric/...``
and ``<root>/Seen/testset/GT/<aff>/<tool>/<stem>_heatmap.png``. Ego images carry a LabelMe
``.json`` whose first point (on the tool's largest part) is the SAM prompt. The GT heatmaps
are drawn from the three known contact points with the evaluation's keypoint renderer.
Each image has its own random stream derived from (seed, split, pair, view, index), so a
dataset is a pure function of its config and growing one count leaves the others unchanged.
"""
from __future__ import annotations

import json
from dataclasses import asdict, dataclass, field
from pathlib import Path

import cv2
import numpy as np

from mka_perception.evaluation.heatmaps import HeatmapConfig, heatmap_to_uint8, keypoints_to_heatmap
from mka_perception.learning.fah_dataset import labelme_json

from .render import SceneConfig, ScenePainter
from .tool_templates import DEFAULT_PAIRS, template_for

VIEWS = ("egocentric", "exocentric")


@dataclass(frozen=True)
class SynthConfig:
    """What to generate.

    pairs: ``<affordance>_<tool>`` tasks to generate (each tool needs a template).
    train_ego / train_exo: ego and exo training images per pair.
    test_ego: test ego images per pair (unseen colour and pose bins), each with a GT heatmap.
    seed: master seed; jpeg_quality: 0..100.
    """

    pairs: tuple[str, ...] = DEFAULT_PAIRS
    train_ego: int = 20
    train_exo: int = 20
    test_ego: int = 10
    seed: int = 0
    jpeg_quality: int = 95
    scene: SceneConfig = field(default_factory=SceneConfig)
    heatmap: HeatmapConfig = field(default_factory=HeatmapConfig)


def _split_pair(pair: str) -> tuple[str, str]:
    affordance, _, tool = pair.partition("_")
    if not tool:
        raise ValueError(f"pair {pair!r} must be '<affordance>_<tool>'")
    return affordance, tool


def generate(out_root: Path, config: SynthConfig = SynthConfig()) -> dict[str, int]:
    """Write the dataset under ``out_root``; returns the number of files written per kind."""
    out_root = Path(out_root)
    painter = ScenePainter(config.scene)
    counts = {"train_ego": 0, "train_exo": 0, "test_ego": 0}
    encode = [cv2.IMWRITE_JPEG_QUALITY, int(config.jpeg_quality)]
    for pair_index, pair in enumerate(config.pairs):
        affordance, tool = _split_pair(pair)
        template = template_for(affordance, tool)
        jobs = [("trainset", "train", "egocentric", config.train_ego, "train_ego"),
                ("trainset", "train", "exocentric", config.train_exo, "train_exo"),
                ("testset", "test", "egocentric", config.test_ego, "test_ego")]
        for split_dir, split, view, count, key in jobs:
            folder = out_root / "Seen" / split_dir / view / affordance / tool
            folder.mkdir(parents=True, exist_ok=True)
            for index in range(count):
                stream = np.random.SeedSequence(
                    [config.seed, ("trainset", "testset").index(split_dir), pair_index,
                     VIEWS.index(view), index])
                scene = painter.paint(template, affordance, split, np.random.default_rng(stream),
                                      with_hand=view == "exocentric")
                stem = f"{tool}_{view[:3]}_{index:04d}"
                cv2.imwrite(str(folder / f"{stem}.jpg"), cv2.cvtColor(scene.rgb, cv2.COLOR_RGB2BGR), encode)
                if view == "egocentric":
                    doc = labelme_json(f"{stem}.jpg", scene.prompt_xy, tool, config.scene.size)
                    (folder / f"{stem}.json").write_text(json.dumps(doc, indent=1))
                if split_dir == "testset":
                    gt_dir = out_root / "Seen" / "testset" / "GT" / affordance / tool
                    gt_dir.mkdir(parents=True, exist_ok=True)
                    heat = keypoints_to_heatmap(scene.contacts_xy, scene.rgb.shape[:2], config.heatmap)
                    cv2.imwrite(str(gt_dir / f"{stem}_heatmap.png"), heatmap_to_uint8(heat))
                counts[key] += 1
    (out_root / "synth_config.json").write_text(json.dumps(asdict(config), indent=1))
    return counts
