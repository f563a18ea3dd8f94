"""``mka-pretrain-backbone``: a part-aware backbone from rendered part masks (stand-in for DINOv2).

Trains the backbone architecture of CMKA's training configuration (``model.backbone`` of
``--train-config``, random init seeded by ``seed``) on per-patch part classification of the
part masks that ``mka-sim-fah --part-masks`` writes for the train split
(:mod:`mka_perception.learning.part_pretrain`). Settings come from ``config/pretrain.yaml``
(``mka_pretrain_backbone.ros__parameters``); flags override them. Writes:

- ``--out`` (e.g. ``part_backbone.pt``): the backbone's timm state dict, which
  ``mka-train --backbone-weights`` and the ``backbone_weights`` parameter load unchanged;
- ``<out>.json``: its SHA-256, the settings, the parts, per-epoch logs and the wall time;
- ``<out>.log.jsonl``: one JSON line per epoch, written as training goes.

    mka-pretrain-backbone --data /tmp/simfah/train --out /tmp/simfah/part_backbone.pt
"""
from __future__ import annotations

import argparse
import dataclasses
import json
import sys
import time
from pathlib import Path

import torch

from .learning.fah_dataset import FAHDataError
from .learning.part_pretrain import EpochLog, PartData, PartDataError, PartPretrainer, PretrainConfig
from .model.weights import file_sha256
from .train import config_from_yaml, tool_parameters


def pretrain_config_from_yaml(path: str) -> PretrainConfig:
    """A :class:`PretrainConfig` from a ROS-layout YAML (``<node>: ros__parameters: {...}``)."""
    params = tool_parameters(path, PretrainConfig, "pretraining")
    return PretrainConfig(**{k: tuple(v) if isinstance(v, list) else v for k, v in params.items()})


def parse_args(argv: list[str] | None) -> argparse.Namespace:
    parser = argparse.ArgumentParser(prog="mka-pretrain-backbone", description=__doc__.splitlines()[0])
    parser.add_argument("--data", required=True, help="train root of mka-sim-fah --part-masks (has parts.json)")
    parser.add_argument("--out", required=True, type=Path, help="weights file to write (.pt)")
    parser.add_argument("--config", default="pretrain.yaml", help="pretraining settings (config/pretrain.yaml)")
    parser.add_argument("--train-config", default="train.yaml",
                        help="CMKA training YAML whose model.backbone is trained (config/train.yaml)")
    for name, kind in (("epochs", int), ("batch-size", int), ("lr", float), ("balance", float),
                       ("seed", int)):
        parser.add_argument(f"--{name}", type=kind, default=None)
    parser.add_argument("--device", default="cpu")
    parser.add_argument("--no-progress", action="store_true")
    return parser.parse_args(argv)


def main(argv: list[str] | None = None) -> int:
    args = parse_args(argv)
    started = time.monotonic()
    try:
        config = pretrain_config_from_yaml(args.config)
        overrides = {key: value for key, value in (("epochs", args.epochs), ("batch_size", args.batch_size),
                                                   ("lr", args.lr), ("balance", args.balance),
                                                   ("seed", args.seed)) if value is not None}
        config = dataclasses.replace(config, **overrides)
        backbone = config_from_yaml(args.train_config).model.backbone
        data = PartData.read(args.data)
        trainer = PartPretrainer(backbone, data, config, device=args.device)
    except (PartDataError, FAHDataError, ValueError, FileNotFoundError) as error:
        print(f"mka-pretrain-backbone: {error}", file=sys.stderr)
        return 2
    args.out.parent.mkdir(parents=True, exist_ok=True)
    log_path = args.out.with_name(args.out.name + ".log.jsonl")
    log_path.write_text("")

    def on_epoch(log: EpochLog) -> None:
        with open(log_path, "a") as handle:
            handle.write(json.dumps(dataclasses.asdict(log)) + "\n")

    try:
        trainer.fit(on_epoch, progress=not args.no_progress)
    except PartDataError as error:
        print(f"mka-pretrain-backbone: {error}", file=sys.stderr)
        return 2
    torch.save(trainer.backbone_state(), args.out)
    sha = file_sha256(args.out)
    sidecar = {"weights": args.out.name, "sha256": sha, "layout": "timm", "data": str(args.data),
               "wall_s": round(time.monotonic() - started, 1), "device": args.device,
               "made_by": "mka-pretrain-backbone " + " ".join(sys.argv[1:] if argv is None else argv),
               **trainer.summary()}
    args.out.with_name(args.out.name + ".json").write_text(json.dumps(sidecar, indent=1))
    last = trainer.logs[-1]
    print(json.dumps({"weights": str(args.out), "sha256": sha, "wall_s": sidecar["wall_s"],
                      **dataclasses.asdict(last)}))
    return 0


if __name__ == "__main__":
    sys.exit(main())
