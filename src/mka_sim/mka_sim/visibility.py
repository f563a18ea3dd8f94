"""``mka-sim-visibility``: how often the cell camera sees each task's contact keypoints.

    mka-sim-visibility --trials 20 --seed 0
    mka-sim-visibility --calibration my_oblique_camera.yaml --output /tmp/visibility.json

Places each task's tool exactly as ``mka-sim-eval`` does (same placement per seed and
trial, same settling), renders the noise-free depth from the camera of the calibration
file and tests each ground-truth contact (functional, little, wrist) for visibility: in
the image and nothing in front of it within 1 cm. A keypoint predicted on the image and
lifted with the depth at its pixel lands on the visible surface, so a contact the camera
does not see is never reached within the TPC radius from that frame: the share printed
here bounds what any image-based keypoint source can score on TPC with this camera.
Exit status 0 when every trial was measured, 1 on bad input.
"""
from __future__ import annotations

import argparse
import json
import sys
from dataclasses import replace
from pathlib import Path
from typing import Sequence

import numpy as np
from mka_msgs_py.config import resolve_config
from mka_msgs_py.contract import KEYPOINT_ROLES
from mka_msgs_py.poses import transform_points

from .camera import RgbdRenderer
from .closed_loop import ClosedLoop, load_closed_loop_config
from .evaluate import add_placement_arguments
from .ground_truth import camera_view
from .keypoint_source import OracleKeypoints
from .tools import ToolSpecError


def seen_contacts(loop: ClosedLoop, renderers: dict[str, RgbdRenderer], task: str, trial: int,
                  seed: int) -> list[bool]:
    """Per role (KEYPOINT_ROLES order): whether the camera sees the task's contact in trial
    ``trial`` of seed ``seed``, after the tool settled. ``renderers`` caches one renderer
    per tool (filled here)."""
    tool, spec, pose = loop.placement(task, trial, seed)
    backend = loop.place(tool.name, pose)
    physics = backend.physics
    if tool.name not in renderers:
        renderers[tool.name] = RgbdRenderer(physics.scene)
    renderer = renderers[tool.name]
    contacts_base = transform_points(physics.tool_pose(tool.name), spec.contacts)
    with loop.arm_parked(physics):  # as the closed loop takes its frame
        depth = renderer.true_depth(physics.data)
    return camera_view(contacts_base, physics.scene.calibration, renderer.intrinsics, depth)[2]


def summarise_visibility(seen: Sequence[Sequence[bool]]) -> dict:
    """Share of trials (%) in which each role's contact, and all three, were seen."""
    table = np.asarray(seen, dtype=bool).reshape(-1, len(KEYPOINT_ROLES))
    return {"trials": int(table.shape[0]),
            "seen_percent": {role: float(100.0 * table[:, i].mean())
                             for i, role in enumerate(KEYPOINT_ROLES)},
            "all_seen_percent": float(100.0 * table.all(axis=1).mean())}


def format_table(summary: dict) -> str:
    """The per-task summary as a Markdown table."""
    roles = " | ".join(f"{role} seen %" for role in KEYPOINT_ROLES)
    lines = [f"| task | trials | {roles} | all three % |",
             "|---|---|" + "---|" * (len(KEYPOINT_ROLES) + 1)]
    for task, entry in summary.items():
        shares = " | ".join(f"{entry['seen_percent'][role]:.0f}" for role in KEYPOINT_ROLES)
        lines.append(f"| {task} | {entry['trials']} | {shares} | {entry['all_seen_percent']:.0f} |")
    return "\n".join(lines)


def parse_args(argv: Sequence[str] | None) -> argparse.Namespace:
    parser = argparse.ArgumentParser(prog="mka-sim-visibility", description=__doc__.splitlines()[0])
    add_placement_arguments(parser, trials=20)
    parser.add_argument("--calibration", default="",
                        help="cell calibration YAML whose camera_extrinsic places the camera "
                             "(default: the scene's, config/cell_calibration.yaml)")
    parser.add_argument("--output", default="", help="JSON output file")
    return parser.parse_args(argv)


def main(argv: Sequence[str] | None = None) -> int:
    args = parse_args(argv)
    if args.trials < 1:
        print("mka-sim-visibility: --trials must be >= 1", file=sys.stderr)
        return 1
    try:
        config = load_closed_loop_config(args.config)
        if args.calibration:
            config = replace(config, scene=replace(config.scene, calibration=args.calibration))
        files = {"config": str(resolve_config(args.config)),
                 "calibration": str(resolve_config(config.scene.calibration))}
        loop = ClosedLoop(OracleKeypoints(), config)
    except (OSError, ValueError, ToolSpecError) as error:
        print(f"mka-sim-visibility: {error}", file=sys.stderr)
        return 1
    for name, path in files.items():
        print(f"[visibility] {name}: {path}")
    renderers: dict[str, RgbdRenderer] = {}
    summary, trials = {}, {}
    try:
        for task in args.tasks:
            seen = [seen_contacts(loop, renderers, task, trial, args.seed)
                    for trial in range(args.trials)]
            trials[task] = seen
            summary[task] = summarise_visibility(seen)
    except (KeyError, ValueError, ToolSpecError) as error:
        print(f"mka-sim-visibility: {error}", file=sys.stderr)
        return 1
    finally:
        for renderer in renderers.values():
            renderer.close()
        loop.close()
    print(format_table(summary))
    if args.output:
        document = {"files": files, "seed": args.seed, "trials_per_task": args.trials,
                    "roles": list(KEYPOINT_ROLES), "summary": summary, "seen": trials}
        Path(args.output).write_text(json.dumps(document, indent=2))
    return 0


if __name__ == "__main__":
    sys.exit(main())
