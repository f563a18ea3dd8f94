"""``mka-sim-fah``: render an FAH-layout dataset of the simulated cell's tools and tasks.

Four dataset roots, each read unchanged by ``mka-train`` / ``mka-eval`` (FAH layout,
``mka_perception.learning.fah_dataset``), under the output folder:

- ``train/Seen/trainset/{egocentric,exocentric}/<aff>/<tool>/`` — seen tools only; ego
  images (tool alone on the table, LabelMe prompt point) and exo images (the simulated
  hand holding the tool in the task's working grasp), image-level labels only;
- ``val/Seen/testset/`` and ``test_seen/Seen/testset/`` — seen tools, ego images with
  ``GT/<aff>/<tool>/<stem>_heatmap.png``: the task's three contact keypoints (functional,
  little, wrist) drawn with the evaluation's keypoint renderer;
- ``test_unseen/Seen/testset/`` — the unseen tools (test only).

With ``--part-masks``, every train ego image also gets a part-label mask
``train/part_masks/<aff>/<tool>/<stem>.png`` (uint8: the id of the tool part drawn at each
pixel, from MuJoCo's segmentation render; 0 = background, table, robot, distractors) and
``train/parts.json`` names the ids (``<tool>/<part>`` of the seen tools). Only the train
split gets masks (they are the labels of ``mka-pretrain-backbone``); like ``keypoints.json``
they live outside ``Seen/``, so ``mka-train`` never reads them.

Every image has its own random stream from (seed, split, task, view, index), so a dataset
is a pure function of its configuration, and adding a task or images leaves the others
unchanged. ``manifest.json`` records the configuration, the seeds, the tools of each split
and, per ego image, the contact keypoint pixels and their visibility (depth test). The
training loader never reads the manifest: the keypoints of train images serve only the
"supervised on sim ground truth" upper bound.

    mka-sim-fah /tmp/simfah --seed 0
    mka-train --data /tmp/simfah/train --val /tmp/simfah/val --out /tmp/simfah/run
    mka-eval --data /tmp/simfah/test_seen --checkpoint /tmp/simfah/run/best.pt
"""
from __future__ import annotations

import argparse
import json
import sys
import time
import zlib
from dataclasses import asdict, dataclass, field, replace
from pathlib import Path
from typing import Mapping, Sequence

import cv2
import numpy as np
from mka_grasp.gestures import GestureTable, load_gestures
from mka_perception.evaluation.heatmaps import HeatmapConfig, heatmap_to_uint8, keypoints_to_heatmap
from mka_perception.learning.fah_dataset import labelme_json

from .fah_render import FahRenderer, RenderConfig, RenderedImage
from .tools import ToolSpec, load_tools, part_geom_name

SPLITS = ("train", "val", "test_seen", "test_unseen")
PART_MASK_DIR = "part_masks"
DEFAULT_SEEN_TOOLS = ("drill", "flashlight", "spraybottle", "kettle")


@dataclass(frozen=True)
class SimFahConfig:
    """What to render.

    seen_tools: tools of the train / val / test_seen splits; unseen_tools: tools of
    test_unseen (empty = every other tool of the tools file); tasks: restrict to these
    tasks (empty = every task of those tools); train_ego / train_exo / val_ego /
    test_ego / unseen_ego: images per task; seed: master seed; tools_file: tool spec YAML
    ("" = packaged); gestures_file: gesture table (closed shapes of the working grasps);
    jpeg_quality: 0..100; part_masks: also write the train ego images' part-label masks.
    """

    seen_tools: tuple = DEFAULT_SEEN_TOOLS
    unseen_tools: tuple = ()
    tasks: tuple = ()
    train_ego: int = 16
    train_exo: int = 16
    val_ego: int = 6
    test_ego: int = 12
    unseen_ego: int = 12
    seed: int = 0
    tools_file: str = ""
    gestures_file: str = "gestures.yaml"
    jpeg_quality: int = 95
    part_masks: bool = False
    render: RenderConfig = field(default_factory=RenderConfig)
    heatmap: HeatmapConfig = field(default_factory=HeatmapConfig)


@dataclass(frozen=True)
class Job:
    """One folder of images: split, task, view (egocentric/exocentric), count."""

    split: str
    tool: str
    task: str
    view: str
    count: int

    @property
    def affordance(self) -> str:
        return self.task.split("_", 1)[0]


def split_tools(config: SimFahConfig, tools: Mapping[str, ToolSpec]) -> dict[str, tuple[str, ...]]:
    """Seen and unseen tool names; raises ``ValueError`` for unknown or shared tools."""
    seen = tuple(config.seen_tools)
    unseen = tuple(config.unseen_tools) or tuple(sorted(set(tools) - set(seen)))
    unknown = sorted(set(seen + unseen) - set(tools))
    if unknown:
        raise ValueError(f"unknown tools {unknown}; the tools file has {sorted(tools)}")
    both = sorted(set(seen) & set(unseen))
    if both:
        raise ValueError(f"tools {both} are both seen and unseen")
    if not seen:
        raise ValueError("no seen tools")
    return {"seen": seen, "unseen": unseen}


def plan_jobs(config: SimFahConfig, tools: Mapping[str, ToolSpec]) -> list[Job]:
    """The folders to render, in order (the order does not change any image)."""
    groups = split_tools(config, tools)
    known = {task for spec in tools.values() for task in spec.tasks}
    missing = sorted(set(config.tasks) - known)
    if missing:
        raise ValueError(f"unknown tasks {missing}; the tools have {sorted(known)}")
    for name, value in (("train_ego", config.train_ego), ("train_exo", config.train_exo),
                        ("val_ego", config.val_ego), ("test_ego", config.test_ego),
                        ("unseen_ego", config.unseen_ego)):
        if value < 0:
            raise ValueError(f"{name} must be >= 0, got {value}")
    jobs = []
    for group, splits in (("seen", (("train", "egocentric", config.train_ego),
                                     ("train", "exocentric", config.train_exo),
                                     ("val", "egocentric", config.val_ego),
                                     ("test_seen", "egocentric", config.test_ego))),
                          ("unseen", (("test_unseen", "egocentric", config.unseen_ego),))):
        for tool in groups[group]:
            for task in sorted(tools[tool].tasks):
                if config.tasks and task not in config.tasks:
                    continue
                jobs.extend(Job(split, tool, task, view, count)
                            for split, view, count in splits if count > 0)
    return jobs


def part_ids(seen_tools: Sequence[str], tools: Mapping[str, ToolSpec]) -> dict[str, int]:
    """Part-label ids: ``<tool>/<part>`` -> 1.. in the order of ``seen_tools`` and of each
    tool's parts (0 is everything that is not a seen tool's part)."""
    names = [part_geom_name(tool, part.name) for tool in seen_tools for part in tools[tool].parts]
    if len(names) > 255:
        raise ValueError(f"{len(names)} parts do not fit a uint8 mask (at most 255)")
    return {name: index for index, name in enumerate(names, start=1)}


def write_part_mask(out: Path, image_file: str, mask: np.ndarray) -> str:
    """Write the part mask of the train ego image ``image_file`` (relative to ``out``, as in
    the manifest) as ``train/part_masks/<aff>/<tool>/<stem>.png``; returns that path
    relative to ``train/``."""
    image = Path(image_file).relative_to("train/Seen/trainset/egocentric")
    path = out / "train" / PART_MASK_DIR / image.with_suffix(".png")
    path.parent.mkdir(parents=True, exist_ok=True)
    if not cv2.imwrite(str(path), mask):
        raise OSError(f"cannot write {path}")
    return str(path.relative_to(out / "train"))


def image_stream(seed: int, job: Job, index: int) -> np.random.Generator:
    """The generator of one image: (seed, split, task, view, index); the task enters by a
    stable hash of its name, so adding tasks changes no other image."""
    return np.random.default_rng(np.random.SeedSequence(
        [seed, SPLITS.index(job.split), zlib.crc32(job.task.encode()),
         ("egocentric", "exocentric").index(job.view), index]))


def _write_image(path: Path, rgb: np.ndarray, quality: int) -> None:
    if not cv2.imwrite(str(path), cv2.cvtColor(rgb, cv2.COLOR_RGB2BGR), [cv2.IMWRITE_JPEG_QUALITY, quality]):
        raise OSError(f"cannot write {path}")


def write_image(out: Path, job: Job, index: int, image: RenderedImage, config: SimFahConfig) -> dict:
    """Write one rendered image (+ LabelMe prompt, + GT heatmap for test splits) under the
    job's dataset root; returns its manifest record (keypoints of every ego image)."""
    group = "trainset" if job.split == "train" else "testset"
    folder = out / job.split / "Seen" / group / job.view / job.affordance / job.tool
    folder.mkdir(parents=True, exist_ok=True)
    stem = f"{job.tool}_{job.view[:3]}_{index:04d}"
    _write_image(folder / f"{stem}.jpg", image.rgb, config.jpeg_quality)
    record = {"file": str((folder / f"{stem}.jpg").relative_to(out)), "view": image.view,
              "tool_pixels": image.tool_pixels}
    if job.view == "egocentric":
        doc = labelme_json(f"{stem}.jpg", np.asarray(image.prompt_xy), job.tool, config.render.image_size)
        (folder / f"{stem}.json").write_text(json.dumps(doc, indent=1))
    else:
        record["occluded"] = round(image.occluded, 4)
    if group == "testset":
        gt_dir = out / job.split / "Seen" / "testset" / "GT" / job.affordance / job.tool
        gt_dir.mkdir(parents=True, exist_ok=True)
        heat = keypoints_to_heatmap(image.keypoints_xy, image.rgb.shape[:2], config.heatmap)
        cv2.imwrite(str(gt_dir / f"{stem}_heatmap.png"), heatmap_to_uint8(heat))
    if image.keypoints_xy is not None:
        record["keypoints_xy"] = np.round(image.keypoints_xy, 2).tolist()
        record["visible"] = list(image.visible)
    return record


def generate(out: Path, config: SimFahConfig = SimFahConfig(), progress=None) -> dict:
    """Render the dataset under ``out``; returns the manifest (also written as
    ``out/manifest.json``). ``progress(done, total)`` is called after every image."""
    out = Path(out)
    tools = load_tools(config.tools_file or None)
    gestures: GestureTable = load_gestures(config.gestures_file)
    jobs = plan_jobs(config, tools)
    total, done = sum(j.count for j in jobs), 0
    records: dict[str, dict[str, list]] = {}
    ids = part_ids(split_tools(config, tools)["seen"], tools) if config.part_masks else {}
    masks: dict[str, str] = {}
    started = time.monotonic()
    renderers: dict[str, FahRenderer] = {}
    try:
        for job in jobs:
            if job.tool not in renderers:
                renderers[job.tool] = FahRenderer(tools[job.tool], config=config.render)
            renderer = renderers[job.tool]
            closed = gestures.for_task(job.task).closed
            folder = records.setdefault(job.split, {}).setdefault(f"{job.view}/{job.task}", [])
            for index in range(job.count):
                rng = image_stream(config.seed, job, index)
                image = (renderer.exo(rng, job.task, closed) if job.view == "exocentric"
                         else renderer.ego(rng, job.task))
                record = write_image(out, job, index, image, config)
                if ids and job.split == "train" and job.view == "egocentric":
                    masks[str(Path(record["file"]).relative_to("train"))] = write_part_mask(
                        out, record["file"], renderer.part_mask(image.geom_ids, ids))
                folder.append(record)
                done += 1
                if progress is not None:
                    progress(done, total)
    finally:
        for renderer in renderers.values():
            renderer.close()
    groups = split_tools(config, tools)
    manifest = {
        "config": asdict(config), "seed": config.seed,
        "streams": "image rng = SeedSequence([seed, split index in %s, crc32(task), view index "
                   "(egocentric 0, exocentric 1), image index])" % (SPLITS,),
        "tools": {"seen": list(groups["seen"]), "unseen": list(groups["unseen"])},
        "splits": {split: sorted({j.task for j in jobs if j.split == split}) for split in SPLITS},
        "counts": {split: sum(len(v) for v in records.get(split, {}).values()) for split in SPLITS},
        "wall_s": round(time.monotonic() - started, 1),
        "images": records,
    }
    out.mkdir(parents=True, exist_ok=True)
    (out / "manifest.json").write_text(json.dumps(manifest, indent=1))
    write_train_keypoints(out, records.get("train", {}))
    if masks:
        write_parts_index(out, ids, masks)
    return manifest


def write_parts_index(out: Path, ids: Mapping[str, int], masks: Mapping[str, str]) -> None:
    """``train/parts.json``: the part names by id and, per train ego image (path relative
    to ``train/``), its mask."""
    names = {"0": "background"} | {str(index): name for name, index in ids.items()}
    (out / "train" / "parts.json").write_text(json.dumps(
        {"parts": names, "images": dict(sorted(masks.items()))}, indent=1))


def write_train_keypoints(out: Path, train_records: Mapping[str, list]) -> None:
    """``train/keypoints.json``: the contact keypoints of the train ego images, by path
    relative to the train root, for the supervised upper bound (``mka-train-supervised``);
    outside ``Seen/``, so weakly supervised training never sees it."""
    images = {str(Path(r["file"]).relative_to("train")): r["keypoints_xy"]
              for folder, rows in sorted(train_records.items()) if folder.startswith("egocentric/")
              for r in rows}
    if images:
        (out / "train" / "keypoints.json").write_text(json.dumps(
            {"roles": ["functional", "little", "wrist"], "images": images}, indent=1))


def parse_args(argv: Sequence[str] | None) -> argparse.Namespace:
    d = SimFahConfig()
    parser = argparse.ArgumentParser(prog="mka-sim-fah", description=__doc__.splitlines()[0])
    parser.add_argument("out", type=Path, help="output folder (gets train/ val/ test_seen/ test_unseen/)")
    parser.add_argument("--seed", type=int, default=d.seed)
    parser.add_argument("--seen-tools", nargs="+", default=list(d.seen_tools))
    parser.add_argument("--unseen-tools", nargs="*", default=list(d.unseen_tools),
                        help="default: every tool of the tools file that is not seen")
    parser.add_argument("--tasks", nargs="*", default=list(d.tasks), help="default: every task")
    for name in ("train_ego", "train_exo", "val_ego", "test_ego", "unseen_ego"):
        parser.add_argument(f"--{name.replace('_', '-')}", type=int, default=getattr(d, name),
                            help="images per task")
    parser.add_argument("--size", type=int, default=d.render.image_size, help="image side (px)")
    parser.add_argument("--tools-file", default=d.tools_file)
    parser.add_argument("--part-masks", action="store_true",
                        help="also write part-label masks of the train ego images (train/parts.json)")
    parser.add_argument("--quiet", action="store_true", help="no progress bar")
    return parser.parse_args(argv)


def main(argv: Sequence[str] | None = None) -> int:
    args = parse_args(argv)
    d = SimFahConfig()
    config = replace(d, seed=args.seed, seen_tools=tuple(args.seen_tools),
                     unseen_tools=tuple(args.unseen_tools), tasks=tuple(args.tasks),
                     train_ego=args.train_ego, train_exo=args.train_exo, val_ego=args.val_ego,
                     test_ego=args.test_ego, unseen_ego=args.unseen_ego, tools_file=args.tools_file,
                     part_masks=args.part_masks, render=replace(d.render, image_size=args.size))
    bar = None
    if not args.quiet:
        from tqdm import tqdm
        bar = tqdm(unit="img", desc="mka-sim-fah")

        def progress(done: int, total: int) -> None:
            bar.total = total
            bar.update(1)
    try:
        manifest = generate(args.out, config, progress if bar is not None else None)
    except (KeyError, ValueError) as error:
        print(f"mka-sim-fah: {error}", file=sys.stderr)
        return 2
    finally:
        if bar is not None:
            bar.close()
    if not manifest["tools"]["unseen"]:
        print("mka-sim-fah: no unseen tools in the tools file: test_unseen is empty", file=sys.stderr)
    print(json.dumps({"root": str(args.out), "counts": manifest["counts"], "wall_s": manifest["wall_s"]}))
    return 0


if __name__ == "__main__":
    sys.exit(main())
