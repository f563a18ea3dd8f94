"""``mka-train``: weakly supervised CMKA training on an FAH-layout dataset.

Defaults come from ``config/train.yaml`` (``mka_train.ros__parameters``); flags override them.
A run resumes automatically when ``--out`` already holds ``train_state.pt``. After training,
``losses.png`` and ``validation.png`` (per-epoch curves) are written next to ``log.jsonl``.

Data-parallel training on several GPUs (or CPU processes) is started by ``torchrun``, which
sets the process-group variables this command reads::

    torchrun --standalone --nproc-per-node 4 --no-python mka-train --device cuda ...

Every process trains on its share of each batch; the main process (rank 0) validates,
writes the run folder and prints the last epoch's log.
"""
from __future__ import annotations

import argparse
import dataclasses
import json
import sys
from typing import Any

from mka_msgs_py.config import load_yaml

from .errors import PerceptionError
from .learning.exo_branch import ExoConfig
from .learning.distributed import DistributedError, init_from_environment
from .learning.fah_dataset import FAHDataError
from .learning.curves import write_training_plots
from .learning.trainer import OptimConfig, TrainConfig, Trainer
from .model.checkpoint import CheckpointError
from .model.cmka import CMKAConfig


def tool_parameters(path: str, config_type: type, what: str) -> dict[str, Any]:
    """The ``ros__parameters`` of the first (only) section of a ROS-layout YAML (``<node>:
    ros__parameters: {...}``); ``ValueError`` naming the ``what`` parameters it has that
    ``config_type`` (a dataclass) does not."""
    data = load_yaml(path)
    params: dict[str, Any] = dict(next(iter(data.values()))["ros__parameters"])
    unknown = set(params) - {f.name for f in dataclasses.fields(config_type)}
    if unknown:
        raise ValueError(f"{path}: unknown {what} parameters {sorted(unknown)}")
    return params


def config_from_yaml(path: str) -> TrainConfig:
    """A :class:`TrainConfig` from a ROS-layout YAML (``<node>: ros__parameters: {...}``)."""
    params = tool_parameters(path, TrainConfig, "training")
    nested = {"model": lambda v: CMKAConfig.from_dict(v), "optim": lambda v: OptimConfig(**v),
              "exo": lambda v: ExoConfig(**v)}
    return TrainConfig(**{k: nested[k](v) if k in nested else v for k, v in params.items()})


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(prog="mka-train", description=__doc__)
    parser.add_argument("--data", required=True, help="FAH-layout root with Seen/trainset")
    parser.add_argument("--out", required=True, help="run folder (checkpoints, logs, resume state)")
    parser.add_argument("--val", default="", help="FAH-layout root whose Seen/testset validates each epoch")
    parser.add_argument("--config", default="train.yaml", help="YAML defaults (config/train.yaml)")
    parser.add_argument("--init-checkpoint", default="", help="start from this CMKA checkpoint")
    parser.add_argument("--backbone-weights", default=None, help="timm/DINOv2 state dict file")
    for name, kind in (("epochs", int), ("batch-size", int), ("seed", int), ("lr", float),
                       ("device", str), ("val-limit", int)):
        parser.add_argument(f"--{name}", type=kind, default=None)
    parser.add_argument("--no-progress", action="store_true")
    args = parser.parse_args(argv)
    try:
        config = config_from_yaml(args.config)
        overrides = {k: v for k, v in (("epochs", args.epochs), ("batch_size", args.batch_size),
                                       ("seed", args.seed), ("device", args.device),
                                       ("val_limit", args.val_limit),
                                       ("backbone_weights", args.backbone_weights)) if v is not None}
        config = dataclasses.replace(config, data_root=args.data, out_dir=args.out, val_root=args.val,
                                     init_checkpoint=args.init_checkpoint, progress=not args.no_progress,
                                     **overrides)
        if args.lr is not None:
            config = dataclasses.replace(config, optim=dataclasses.replace(config.optim, lr=args.lr))
        context = init_from_environment(config.device)
    except (DistributedError, ValueError, FileNotFoundError) as error:
        print(f"mka-train: {error}", file=sys.stderr)
        return 2
    try:
        logs = Trainer(config, context).fit()
    except (FAHDataError, CheckpointError, PerceptionError, DistributedError, ValueError,
            FileNotFoundError) as error:
        print(f"mka-train: {error}", file=sys.stderr)
        return 2
    finally:
        context.close()
    if context.is_main:
        write_training_plots(config.out_dir)
        print(json.dumps(logs[-1] if logs else {"note": "already trained to the requested epochs"}))
    return 0


if __name__ == "__main__":
    sys.exit(main())
