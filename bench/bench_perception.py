"""Perception request latency beside its floor, the backbone forward alone; prints one JSON object.

A request is ``KeypointPredictor.predict`` on a 640x480 synthetic RGB-D frame (masks,
crop, preprocessing, backbone, HFF, LMSC candidates, selection, depth lifting). The floor
is the backbone forward alone on the same preprocessed input, timed in the same loop
(alternating), so the ratio holds on a loaded machine. Every timed request gets a new
frame (the depth shifted by a few micrometres) so the mask reuse for a frame already seen
never hits; that case is timed separately (``same_frame_request_s``). The non-backbone share
is given both ways: ``1 - floor / request`` and, per request, the stages other than its own
backbone forward (``stage_non_backbone_fraction``, median over requests), which does not
move when the host's speed drifts between the floor's loop and the request's. ``--continuous-s``
also runs back-to-back requests on new frames for that long and reports the rate.
Random weights (architecture cost only): SAM with ``--mask-source sam``, the backbone
unless a checkpoint is given. Goal (issue 16): non-backbone work <= 10 % of the request,
i.e. request <= floor / 0.9.

    python bench/bench_perception.py [--runs 15] [--threads 2] [--device cpu|cuda]
        [--backbone vit_small_patch14_dinov2] [--mask-source depth|sam] [--continuous-s 5]
"""
from __future__ import annotations

import argparse
import json
import platform
import resource
import statistics
import sys
import time
import warnings
from pathlib import Path

import numpy as np
import torch

from mka_perception.errors import PerceptionError
from mka_perception.masks.sam_masks import SamMaskConfig
from mka_perception.pipeline import KeypointPredictor, PredictorConfig, square_crop

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "tests" / "perception"))
from tabletop_scene import TabletopSceneConfig, render_tabletop  # noqa: E402 (test helper)

GOAL_NON_BACKBONE_FRACTION = 0.10


def synchronise(device: str) -> None:
    if device.startswith("cuda"):
        torch.cuda.synchronize()


def clocks() -> tuple[float, float]:
    """Wall seconds and this process's CPU seconds (all threads)."""
    return time.perf_counter(), time.process_time()


def build(args) -> KeypointPredictor:
    sam_predictor = None
    if args.mask_source == "sam":
        from segment_anything import SamPredictor, sam_model_registry
        sam_predictor = SamPredictor(sam_model_registry[args.sam_model](checkpoint=None)
                                     .to(args.device).eval())
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        return KeypointPredictor(
            PredictorConfig(backbone=args.backbone, image_size=args.image_size, device=args.device,
                            mask_source=args.mask_source),
            sam=SamMaskConfig(model_type=args.sam_model, device=args.device),
            sam_predictor=sam_predictor)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--runs", type=int, default=15)
    parser.add_argument("--threads", type=int, default=2)
    parser.add_argument("--device", default="cpu")
    parser.add_argument("--backbone", default="vit_small_patch14_dinov2")
    parser.add_argument("--image-size", type=int, default=448)
    parser.add_argument("--mask-source", default="depth", choices=("depth", "sam"))
    parser.add_argument("--sam-model", default="vit_b")
    parser.add_argument("--continuous-s", type=float, default=0.0)
    args = parser.parse_args()
    torch.set_num_threads(args.threads)
    scene = render_tabletop(TabletopSceneConfig())
    predictor = build(args)
    task = "press drill"
    frame_index = [0]

    def new_depth() -> np.ndarray:
        frame_index[0] += 1
        return scene.depth_m + np.float32(1e-6 * frame_index[0])

    def request(depth: np.ndarray) -> dict:
        try:
            return predictor.predict(scene.rgb, depth, scene.intrinsics, task).timings_s
        except PerceptionError:   # random SAM weights may find no object: still a full request
            return {}

    masks = predictor.mask_source.masks(scene.rgb, scene.depth_m, scene.intrinsics)
    x0, y0, x1, y1 = square_crop(masks.regions.any(axis=0), predictor.config.crop_margin)
    pixels = predictor.model.backbone.preprocess(scene.rgb[y0:y1, x0:x1]).to(args.device)

    def backbone_alone() -> None:
        with torch.inference_mode():
            predictor.model.backbone(pixels)
        synchronise(args.device)

    backbone_alone()
    request(new_depth())                                                  # warm-up
    figure, floor, stages, failures = [], [], [], 0
    for _ in range(args.runs):
        wall, cpu = clocks()
        backbone_alone()
        wall_end, cpu_end = clocks()
        floor.append((wall_end - wall, cpu_end - cpu))
        wall, cpu = clocks()
        timings = request(new_depth())
        wall_end, cpu_end = clocks()
        figure.append((wall_end - wall, cpu_end - cpu))
        failures += not timings
        if timings:
            stages.append(timings)
    depth = new_depth()
    request(depth)
    started = time.perf_counter()
    request(depth)
    same_frame = time.perf_counter() - started
    request_s, floor_s = (statistics.median(f[0] for f in runs) for runs in (figure, floor))
    request_cpu, floor_cpu = (statistics.median(f[1] for f in runs) for runs in (figure, floor))
    # the same share read inside each request: its stages other than its own backbone
    # forward, so a floor timed slower or faster than the request's backbone cannot move it
    stage_fraction = (statistics.median(1.0 - s["backbone"] / s["total"] for s in stages)
                      if stages else None)
    result = {
        "benchmark": "perception", "machine": platform.processor() or platform.machine(),
        "device": args.device, "device_name": torch.cuda.get_device_name() if
        args.device.startswith("cuda") else platform.processor() or platform.machine(),
        "backbone": args.backbone, "image_size": args.image_size, "threads": args.threads,
        "mask_source": args.mask_source, "frame": [scene.intrinsics.width, scene.intrinsics.height],
        "runs": args.runs, "failed_requests": failures,
        "request_s": round(request_s, 4), "backbone_alone_s": round(floor_s, 4),
        "ratio_to_floor": round(request_s / floor_s, 3),
        "non_backbone_fraction": round(1.0 - floor_s / request_s, 3),
        "stage_non_backbone_fraction": None if stage_fraction is None else round(stage_fraction, 3),
        "cpu_ratio_to_floor": round(request_cpu / floor_cpu, 3) if floor_cpu > 0 else None,
        "same_frame_request_s": round(same_frame, 4),
        "median_stage_s": {k: round(statistics.median(s[k] for s in stages), 4)
                           for k in (stages[0] if stages else {})},
        "goal_non_backbone_fraction": GOAL_NON_BACKBONE_FRACTION,
        "meets_goal": 1.0 - floor_s / request_s <= GOAL_NON_BACKBONE_FRACTION,
        "meets_goal_stages": stage_fraction is not None
                             and stage_fraction <= GOAL_NON_BACKBONE_FRACTION,
        "peak_rss_mib": round(resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024, 1),
        "ratios": [{"figure": f"perception request ({args.backbone}, {args.mask_source} masks, "
                              f"{args.device})", "floor": "backbone forward alone",
                    "figure_ms": round(request_s * 1e3, 2), "floor_ms": round(floor_s * 1e3, 2),
                    "ratio": round(request_s / floor_s, 3),
                    "goal_ratio": round(1.0 / (1.0 - GOAL_NON_BACKBONE_FRACTION), 3)}],
    }
    if args.continuous_s > 0:
        count, started = 0, time.perf_counter()
        while time.perf_counter() - started < args.continuous_s:
            request(new_depth())
            count += 1
        result["continuous_rate_hz"] = round(count / (time.perf_counter() - started), 2)
    print(json.dumps(result, indent=2))


if __name__ == "__main__":
    main()
