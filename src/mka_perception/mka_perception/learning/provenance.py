"""Shipping a trained checkpoint with its provenance: where its data, training and figures came from.

``mka-ship-checkpoint`` reads the outputs of one round of the documented commands
(docs/learning.md, "Learning the simulated cell") and writes

- ``<out>.pt``: the ``--checkpoint`` (``best.pt`` of ``mka-train``) read back with
  :func:`~mka_perception.model.checkpoint.read_checkpoint`, weights untouched, with
  ``extra.provenance`` added;
- ``<out>.json``: the same provenance plus the file name, its SHA-256 and its size.

The provenance holds: ``data`` (the ``mka-sim-fah`` command, seed and commit; counts and
tasks per split from the dataset's ``manifest.json``; its wall time), ``training`` (the
``mka-train`` command, the training configuration as loaded from the YAML without the
run's paths, the seed, the validation KLD per epoch from the run's ``log.jsonl`` and the
epoch chosen on it, the wall time), and ``metrics``: validation at the chosen epoch,
``mka-eval`` on test_seen / test_unseen (CMKA, ReKep*, centroid, the CMKA − ReKep*
intervals), the supervised upper bound, and ``mka-sim-eval --source checkpoint`` per seed
and task.

    mka-ship-checkpoint --checkpoint /tmp/learn/run/best.pt --run /tmp/learn/run \\
        --data /tmp/learn/simfah --data-command "mka-sim-fah /tmp/learn/simfah --seed 0" \\
        --data-commit <sha> --train-config config/train.yaml --train-command "mka-train ..." \\
        --eval-seen seen.json --eval-unseen unseen.json \\
        --supervised-seen sup_seen.json --supervised-unseen sup_unseen.json \\
        --closed-loop loop_8111.json loop_8222.json --closed-loop-commit <sha> \\
        --commit <sha> --out models/cmka_sim_cell.pt
"""
from __future__ import annotations

import argparse
import dataclasses
import hashlib
import json
import re
import sys
from pathlib import Path
from typing import Any, Mapping, Sequence

import torch

from ..model.checkpoint import CheckpointError, read_checkpoint

RUN_ONLY_FIELDS = ("data_root", "out_dir", "val_root", "progress")  # paths of one run, not its config
INTERVAL_METRICS = ("kld", "sim", "nss")
SUMMARY = ("CMKA trained weakly (images + image-level labels) on the MuJoCo cell's mka-sim-fah "
           "data; RANDOM small ViT backbone (no DINOv2 weights here), stored in the checkpoint")


class ProvenanceError(ValueError):
    """An input of the provenance is missing or does not say what it should."""


def read_json(path: Path, what: str) -> Any:
    try:
        return json.loads(Path(path).read_text())
    except (OSError, json.JSONDecodeError) as error:
        raise ProvenanceError(f"{what} {str(path)!r} cannot be read: {error}") from error


def check_commit(commit: str, what: str) -> str:
    if not re.fullmatch(r"[0-9a-f]{40}", commit):
        raise ProvenanceError(f"{what} must be a full 40-digit git commit, got {commit!r}")
    return commit


def data_section(root: Path, command: str, commit: str) -> dict:
    """The dataset's seed, counts and tasks per split (``manifest.json`` of ``mka-sim-fah``)."""
    manifest = read_json(root / "manifest.json", "dataset manifest")
    if not command.startswith("mka-sim-fah "):
        raise ProvenanceError(f"the data command must be the mka-sim-fah call, got {command!r}")
    return {"command": command, "seed": manifest["seed"],
            "commit": check_commit(commit, "--data-commit"),
            "counts": manifest["counts"], "splits": manifest["splits"],
            "wall_s": manifest["wall_s"]}


def training_log(run: Path) -> list[dict]:
    """The per-epoch rows of ``log.jsonl`` of a ``mka-train`` run."""
    path = run / "log.jsonl"
    try:
        rows = [json.loads(line) for line in path.read_text().splitlines() if line.strip()]
    except (OSError, json.JSONDecodeError) as error:
        raise ProvenanceError(f"training log {str(path)!r} cannot be read: {error}") from error
    if not rows or any("val_kld" not in row for row in rows):
        raise ProvenanceError(f"{path} has no validation KLD per epoch (was --val given?)")
    return rows


def training_section(config_file: str, command: str, log: Sequence[Mapping], best_epoch: int,
                     wall_s: float) -> dict:
    """The training configuration as loaded (without the run's paths), the validation KLD per
    epoch and the epoch ``best.pt`` holds."""
    from ..train import config_from_yaml   # the CLI module; imported here to keep learning/ free of it

    config = dataclasses.asdict(config_from_yaml(config_file))
    for field in RUN_ONLY_FIELDS:
        config.pop(field)
    val_kld = [round(float(row["val_kld"]), 4) for row in log]
    chosen = min(range(len(log)), key=lambda i: log[i]["val_kld"]) + 1
    if chosen != best_epoch:
        raise ProvenanceError(f"the checkpoint holds epoch {best_epoch}, but the lowest validation "
                              f"KLD of the log is epoch {chosen}: not the run's best.pt")
    return {"command": command, "config_file": config_file, "seed": config["seed"],
            "config": json.loads(json.dumps(config)), "best_epoch": best_epoch,
            "selected_by": f"validation KLD (val split, n = {log[chosen - 1]['val_n']})",
            "val_kld_per_epoch": val_kld, "wall_s": round(wall_s)}


def evaluation_section(report: Mapping) -> dict:
    """One ``mka-eval`` JSON: mean scores per method, failures and the CMKA − ReKep* intervals."""
    try:
        out: dict[str, Any] = {method: dict(scores) for method, scores in report["overall"].items()}
        out["failures"] = len(report["failures"])
        overall = report["differences"]["rekep"]["overall"]["all"]
    except KeyError as error:
        raise ProvenanceError(f"an mka-eval report lacks {error} (run it with the default methods "
                              "and --json)") from error
    out["cmka_minus_rekep"] = {
        metric: {"mean": round(overall[metric]["mean"], 4), "low": round(overall[metric]["low"], 4),
                 "high": round(overall[metric]["high"], 4),
                 "excludes_zero": bool(overall[metric]["excludes_zero"]),
                 "relative": round(overall[metric]["relative"], 4)}
        for metric in INTERVAL_METRICS}
    return out


def closed_loop_section(documents: Sequence[Mapping], command: str, commit: str) -> dict:
    """``mka-sim-eval --source checkpoint`` per seed and task: trials, FGS and TPC (%)."""
    seeds, wall_s = {}, {}
    for document in documents:
        if document.get("source") != "checkpoint":
            raise ProvenanceError(f"closed-loop report of seed {document.get('seed')} has source "
                                  f"{document.get('source')!r}, expected 'checkpoint'")
        seed = str(document["seed"])
        seeds[seed] = {task: {"trials": entry["trials"], "fgs_percent": round(entry["fgs_percent"], 1),
                              "tpc_percent": round(entry["tpc_percent"], 1)}
                       for task, entry in document["summary"].items()}
        wall_s[seed] = document["wall_s"]
    return {"command": command, "commit": check_commit(commit, "--closed-loop-commit"),
            "seeds": seeds, "wall_s": wall_s}


def ship(checkpoint: Path, provenance: Mapping, out: Path) -> dict:
    """Write ``out`` (the checkpoint with ``extra.provenance``) and its JSON sidecar; returns the
    sidecar."""
    payload = read_checkpoint(checkpoint)
    payload["extra"] = {**payload.get("extra", {}), "provenance": dict(provenance)}
    out.parent.mkdir(parents=True, exist_ok=True)
    torch.save(payload, out)
    blob = out.read_bytes()
    sidecar = {"file": out.name, "sha256": hashlib.sha256(blob).hexdigest(), "bytes": len(blob),
               **provenance}
    out.with_suffix(".json").write_text(json.dumps(sidecar, indent=2) + "\n")
    return sidecar


def parse_args(argv: Sequence[str] | None) -> argparse.Namespace:
    parser = argparse.ArgumentParser(prog="mka-ship-checkpoint", description=__doc__.splitlines()[0])
    parser.add_argument("--checkpoint", required=True, type=Path, help="best.pt of the mka-train run")
    parser.add_argument("--run", required=True, type=Path, help="the mka-train --out folder (log.jsonl)")
    parser.add_argument("--train-config", required=True, help="the training YAML it ran with")
    parser.add_argument("--train-command", required=True, help="the mka-train command line")
    parser.add_argument("--train-wall-s", type=float, default=None,
                        help="training wall time (s); default: the sum of the log's epoch seconds")
    parser.add_argument("--data", required=True, type=Path, help="the mka-sim-fah output root")
    parser.add_argument("--data-command", required=True, help="the mka-sim-fah command line")
    parser.add_argument("--data-commit", required=True, help="commit the data was rendered at")
    parser.add_argument("--eval-seen", required=True, type=Path, help="mka-eval --json of test_seen")
    parser.add_argument("--eval-unseen", required=True, type=Path, help="mka-eval --json of test_unseen")
    parser.add_argument("--supervised-seen", required=True, type=Path,
                        help="mka-eval --json of the supervised upper bound on test_seen")
    parser.add_argument("--supervised-unseen", required=True, type=Path,
                        help="... and on test_unseen")
    parser.add_argument("--closed-loop", required=True, nargs="+", type=Path,
                        help="mka-sim-eval --source checkpoint --output JSONs (one per seed)")
    parser.add_argument("--closed-loop-command", default="mka-sim-eval --source checkpoint "
                        "--checkpoint <this file> --trials 20 --seed <seed> --tasks <7 tasks>")
    parser.add_argument("--closed-loop-commit", required=True, help="commit the closed loop ran at")
    parser.add_argument("--commit", required=True, help="commit of the code that trained it")
    parser.add_argument("--docs", default="docs/learning.md, 'Learning the simulated cell'")
    parser.add_argument("--out", required=True, type=Path, help="checkpoint to write (.json beside it)")
    return parser.parse_args(argv)


def main(argv: Sequence[str] | None = None) -> int:
    args = parse_args(argv)
    try:
        extra = read_checkpoint(args.checkpoint).get("extra", {})
        log = training_log(args.run)
        wall = args.train_wall_s if args.train_wall_s is not None else sum(r["seconds"] for r in log)
        training = training_section(args.train_config, args.train_command, log,
                                    int(extra.get("epoch", 0)), wall)
        best = log[training["best_epoch"] - 1]
        metrics = {"val": {key: best[key] for key in ("val_n", "val_kld", "val_sim", "val_nss")},
                   "test_seen": evaluation_section(read_json(args.eval_seen, "--eval-seen")),
                   "test_unseen": evaluation_section(read_json(args.eval_unseen, "--eval-unseen"))}
        metrics["supervised_upper_bound"] = {
            split: dict(read_json(path, f"--supervised-{split[5:]}")["overall"]["cmka"])
            for split, path in (("test_seen", args.supervised_seen),
                                ("test_unseen", args.supervised_unseen))}
        metrics["closed_loop"] = closed_loop_section(
            [read_json(path, "--closed-loop") for path in args.closed_loop],
            args.closed_loop_command, args.closed_loop_commit)
        provenance = {"summary": SUMMARY, "commit": check_commit(args.commit, "--commit"),
                      "data": data_section(args.data, args.data_command, args.data_commit),
                      "training": training, "metrics": metrics, "docs": args.docs}
        sidecar = ship(args.checkpoint, provenance, args.out)
    except (ProvenanceError, CheckpointError, OSError, KeyError, ValueError) as error:
        print(f"mka-ship-checkpoint: {error}", file=sys.stderr)
        return 2
    print(json.dumps({"out": str(args.out), "sha256": sidecar["sha256"], "bytes": sidecar["bytes"],
                      "best_epoch": training["best_epoch"]}))
    return 0


if __name__ == "__main__":
    sys.exit(main())
