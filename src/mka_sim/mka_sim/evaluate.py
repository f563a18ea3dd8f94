"""``mka-sim-eval``: closed-loop grasp evaluation (FGS, TPC) per task in the MuJoCo cell.

    mka-sim-eval --trials 5 --seed 0 --source oracle --output /tmp/sim_eval.json
    mka-sim-eval --tasks "Hold Drill" --source checkpoint --checkpoint ckpt.pt
    mka-sim-eval --tasks "Press Drill" --source candidates --checkpoint ckpt.pt
    mka-sim-eval --tasks "Press Drill" --source pixels --pixel-noise-px 8

Plans through the shipped grasp.yaml and driver.yaml (+ the sim's contact calibration
overlay), all named in ``config/sim.yaml``; prints the files it used, a table per task
(FGS with its bootstrap 95 % interval over trials) and the FGS / TPC pooled over all tasks
run and over the paper's three tasks, with intervals; writes one JSON document (files,
settings, per-trial results, per-task summary, ``pooled``) and, beside it, a PNG figure
(per-task FGS and TPC bars with failure reasons). Exit
status 0 when every trial ran (successful or not), 1 on bad input.
"""
from __future__ import annotations

import argparse
import json
import sys
import time
from dataclasses import asdict, replace
from pathlib import Path
from typing import Sequence

from mka_msgs_py.config import resolve_config

from .cell_config import far_side_choice
from .closed_loop import ClosedLoop, load_closed_loop_config, pooled, summarise
from .figure import write_summary_png
from .keypoint_source import (CandidateOracleKeypoints, CheckpointKeypoints, KeypointSource,
                              OracleKeypoints, PixelOracleKeypoints)
from .tools import ToolSpecError

TASKS = ("Press Drill", "Hold Drill", "Click Flashlight", "Hold Flashlight", "Press Spraybottle",
         "Hold Kettle", "Hold Bottle", "Hold Cup", "Hold Hammer", "Hold Screwdriver")
PAPER_TASKS = ("press_drill", "click_flashlight", "press_spraybottle")
"""The paper's real-robot tasks, whose mean FGS is the closed-loop goal (normalised names)."""


def format_table(summary: dict) -> str:
    """The per-task summary as a Markdown table."""
    lines = ["| task | trials | FGS % [95 % interval] | TPC % | failures |", "|---|---|---|---|---|"]
    for task, entry in summary.items():
        failures = "; ".join(f"{count}x {reason}" for reason, count in entry["failures"].items())
        low, high = entry["fgs_interval"]
        lines.append(f"| {task} | {entry['trials']} | {entry['fgs_percent']:.0f} "
                     f"[{low:.0f}, {high:.0f}] | {entry['tpc_percent']:.1f} | {failures or '-'} |")
    return "\n".join(lines)


def format_pooled(name: str, entry: dict) -> str:
    """One line: FGS and TPC of ``entry`` (:func:`~.closed_loop.pooled`) with their intervals."""
    return (f"{name}: FGS {entry['fgs_percent']:.1f} % [{entry['fgs_interval'][0]:.1f}, "
            f"{entry['fgs_interval'][1]:.1f}], TPC {entry['tpc_percent']:.1f} % "
            f"[{entry['tpc_interval'][0]:.1f}, {entry['tpc_interval'][1]:.1f}] over "
            f"{entry['trials']} trials (bootstrap 95 % intervals over trials)")


PERCEPTION_SOURCES = {"checkpoint": CheckpointKeypoints, "candidates": CandidateOracleKeypoints}
"""``--source`` values that run a checkpoint on the rendered frame (besides ``oracle``)."""


def add_placement_arguments(parser: argparse.ArgumentParser, trials: int) -> None:
    """``--tasks``, ``--trials`` (default ``trials``), ``--seed`` and ``--config``: which
    placements a command visits. Shared with ``mka-sim-visibility``, so both place the
    tools alike for the same options."""
    parser.add_argument("--tasks", nargs="+", default=list(TASKS), help="task sentences")
    parser.add_argument("--trials", type=int, default=trials,
                        help="randomised placements (trials) per task")
    parser.add_argument("--seed", type=int, default=0, help="placement seed")
    parser.add_argument("--config", default="sim.yaml",
                        help="sim YAML whose mka_sim_eval section names the cell's files and "
                             "the placement ranges")


def parse_args(argv: Sequence[str] | None) -> argparse.Namespace:
    parser = argparse.ArgumentParser(prog="mka-sim-eval", description=__doc__.splitlines()[0])
    add_placement_arguments(parser, trials=5)
    parser.add_argument("--source", choices=("oracle", "pixels", *PERCEPTION_SOURCES),
                        default="oracle",
                        help="keypoints: ground truth (oracle), the ground truth's pixels lifted "
                             "from the frame (pixels: what a perfect 2-D predictor would reach), "
                             "a CMKA checkpoint, or that checkpoint's candidates nearest the "
                             "ground truth (candidates: what a perfect selector would reach)")
    parser.add_argument("--pixel-noise-px", type=float, default=0.0,
                        help="source pixels: Gaussian noise added to each pixel coordinate, "
                             "standard deviation in pixels")
    parser.add_argument("--noise-seed", type=int, default=0,
                        help="source pixels: seed of the pixel noise (drawn in trial order)")
    parser.add_argument("--checkpoint", default="",
                        help="CMKA checkpoint (sources checkpoint and candidates)")
    parser.add_argument("--backbone-weights", default="", help="local DINOv2 weights file")
    parser.add_argument("--calibration", default="",
                        help="cell calibration YAML whose camera_extrinsic places the sim camera "
                             "and the extrinsic perception lifts with (default: the scene's, "
                             "config/cell_calibration.yaml): compare camera mounts")
    parser.add_argument("--hold-s", type=float, default=None,
                        help="hold time for FGS, simulated seconds (default: the config's)")
    parser.add_argument("--output", default="",
                        help="JSON output file; the PNG figure is written beside it (.png)")
    return parser.parse_args(argv)


def make_source(args: argparse.Namespace, camera_calibration: str) -> KeypointSource:
    """The keypoint source ``--source`` names, with its options; a source that reads the
    frame lifts with ``camera_calibration``, the file the scene's camera comes from."""
    if args.source in PERCEPTION_SOURCES:
        return PERCEPTION_SOURCES[args.source](args.checkpoint, args.backbone_weights,
                                               camera_calibration)
    if args.source == "pixels":
        return PixelOracleKeypoints(args.pixel_noise_px, args.noise_seed, camera_calibration)
    return OracleKeypoints()


def main(argv: Sequence[str] | None = None) -> int:
    args = parse_args(argv)
    if args.trials < 1:
        print("mka-sim-eval: --trials must be >= 1", file=sys.stderr)
        return 1
    if args.source in PERCEPTION_SOURCES and not args.checkpoint:
        print(f"mka-sim-eval: --source {args.source} needs --checkpoint", file=sys.stderr)
        return 1
    if args.source != "pixels" and args.pixel_noise_px:
        print("mka-sim-eval: --pixel-noise-px applies to --source pixels only", file=sys.stderr)
        return 1
    try:
        config = load_closed_loop_config(args.config)
        if args.calibration:
            config = replace(config, scene=replace(config.scene, calibration=args.calibration))
        files = {"sim": str(resolve_config(args.config)), **config.files.resolved(),
                 "camera": str(resolve_config(config.scene.calibration))}
    except (FileNotFoundError, ValueError) as error:
        print(f"mka-sim-eval: {error}", file=sys.stderr)
        return 1
    if args.hold_s is not None:
        config = replace(config, fgs=replace(config.fgs, hold_s=args.hold_s))
    for role, path in files.items():
        print(f"config {role}: {path}")
    camera = config.scene.camera
    print(f"sensor: {camera.width}x{camera.height} px, depth noise {camera.depth_noise_at_1m * 1e3:g} mm "
          f"at 1 m (x z²), holes {camera.hole_fraction:.1%} (mka_sim_eval camera)")
    far_side = far_side_choice(config.files).enabled
    print("hidden contacts: " + ("per keypoint the seen or its far-side point, whichever fits "
                                 "the contact triangle" if far_side else "keypoints as lifted")
          + f" (grasp far_side.enabled {str(far_side).lower()})")
    results = []
    started = time.monotonic()
    try:
        loop = ClosedLoop(make_source(args, config.scene.calibration), config)
    except (FileNotFoundError, ValueError) as error:
        print(f"mka-sim-eval: {error}", file=sys.stderr)
        return 1
    try:
        for task in args.tasks:
            for trial in range(args.trials):
                results.append(loop.run_trial(task, trial, args.seed))
    except ToolSpecError as error:
        print(f"mka-sim-eval: {error}", file=sys.stderr)
        return 1
    finally:
        loop.close()
    wall_s = time.monotonic() - started
    summary = summarise(results)
    overall = {name: entry for name, entry in (("all tasks run", pooled(results)),
                                               ("paper tasks", pooled(results, PAPER_TASKS)))
               if entry is not None}
    document = {"source": args.source, "checkpoint": args.checkpoint,
                "pixel_noise_px": args.pixel_noise_px, "noise_seed": args.noise_seed,
                "seed": args.seed,
                "trials": args.trials, "hold_s": config.fgs.hold_s,
                "min_contact_force_n": config.min_contact_force_n,
                "tpc_radius_m": config.tpc_radius_m, "wall_s": round(wall_s, 1),
                "files": files, "camera": asdict(camera), "far_side": far_side,
                "summary": summary, "pooled": overall,
                "results": [r.to_dict() for r in results]}
    if args.output:
        output = Path(args.output)
        output.write_text(json.dumps(document, indent=1))
        noise = f" ({args.pixel_noise_px:g} px noise)" if args.pixel_noise_px else ""
        write_summary_png(summary, f"mka-sim-eval {args.source}{noise}, seed {args.seed}, "
                                   f"{args.trials} trials/task, {wall_s:.0f} s wall",
                          output.with_suffix(".png"))
    print(format_table(summary))
    for name, entry in overall.items():
        print(format_pooled(name, entry))
    print(f"{len(results)} trials in {wall_s:.1f} s wall")
    return 0


if __name__ == "__main__":
    sys.exit(main())
