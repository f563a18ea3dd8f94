"""mka-ship-checkpoint: a checkpoint shipped with the provenance of its data, training and figures."""
from __future__ import annotations

import hashlib
import json
from pathlib import Path

import pytest
import torch

from mka_perception.learning.provenance import main
from mka_perception.model.checkpoint import load_checkpoint, read_checkpoint, save_checkpoint
from mka_perception.model.cmka import CMKA

from .conftest import tiny_model_config

pytestmark = pytest.mark.filterwarnings("ignore:NO BACKBONE WEIGHTS")
REPO = Path(__file__).resolve().parents[3]
COMMIT = "0123456789abcdef0123456789abcdef01234567"
TASKS = ("press_drill", "click_flashlight", "press_spraybottle")


def eval_report(kld: float) -> dict:
    """What ``mka-eval --json`` writes, reduced to the parts the provenance reads."""
    scores = {"n": 4, "kld": kld, "sim": 0.4, "nss": 1.1}
    interval = {"mean": -0.3, "low": -0.6, "high": -0.01, "excludes_zero": True, "relative": -0.1,
                "n": 4, "cmka": kld, "rekep": kld + 0.3}
    return {"overall": {"cmka": scores, "rekep": {**scores, "kld": kld + 0.3},
                        "centroid": {**scores, "kld": kld + 1.0}},
            "failures": [{"image": "x.jpg", "reason": "prompt segment too small"}],
            "differences": {"rekep": {"overall": {"all": {m: interval for m in ("kld", "sim", "nss")}}}}}


def sim_eval_report(seed: int, source: str = "checkpoint") -> dict:
    return {"source": source, "seed": seed, "trials": 2, "wall_s": 12.5,
            "summary": {task: {"trials": 2, "fgs_percent": 50.0, "tpc_percent": 33.333333,
                               "failures": {}} for task in TASKS}}


@pytest.fixture()
def round_outputs(tmp_path):
    """The files one round of the documented commands leaves: a run (best.pt = epoch 2 and its
    log), a dataset manifest, mka-eval and mka-sim-eval reports."""
    torch.manual_seed(0)
    run = tmp_path / "run"
    save_checkpoint(CMKA(tiny_model_config()), run / "best.pt", include_backbone=True,
                    extra={"epoch": 2, "step": 4, "backbone_origin": "RANDOM initialisation"})
    log = [{"epoch": e, "seconds": 10.0, "val_n": 5, "val_kld": k, "val_sim": 0.4, "val_nss": 1.0}
           for e, k in ((1, 2.0), (2, 1.5), (3, 1.8))]
    (run / "log.jsonl").write_text("".join(json.dumps(row) + "\n" for row in log))
    data = tmp_path / "simfah"
    data.mkdir()
    (data / "manifest.json").write_text(json.dumps({
        "seed": 0, "counts": {"train": 8, "val": 2, "test_seen": 4, "test_unseen": 4},
        "splits": {"train": list(TASKS), "test_unseen": ["hold_cup"]}, "wall_s": 3.0}))
    files = {}
    for name, kld in (("seen", 2.0), ("unseen", 2.5), ("sup_seen", 1.5), ("sup_unseen", 2.2)):
        files[name] = tmp_path / f"{name}.json"
        files[name].write_text(json.dumps(eval_report(kld)))
    for seed in (8111, 8222):
        files[seed] = tmp_path / f"loop_{seed}.json"
        files[seed].write_text(json.dumps(sim_eval_report(seed)))
    argv = ["--checkpoint", str(run / "best.pt"), "--run", str(run),
            "--train-config", str(REPO / "config" / "train.yaml"),
            "--train-command", "mka-train --config config/train.yaml ...",
            "--data", str(data), "--data-command", f"mka-sim-fah {data} --seed 0",
            "--data-commit", COMMIT, "--eval-seen", str(files["seen"]),
            "--eval-unseen", str(files["unseen"]), "--supervised-seen", str(files["sup_seen"]),
            "--supervised-unseen", str(files["sup_unseen"]),
            "--closed-loop", str(files[8111]), str(files[8222]), "--closed-loop-commit", COMMIT,
            "--commit", COMMIT, "--out", str(tmp_path / "models" / "shipped.pt")]
    return argv, tmp_path


def test_shipped_checkpoint_carries_the_provenance_and_the_sidecar_describes_it(round_outputs):
    argv, root = round_outputs
    assert main(argv) == 0
    shipped = root / "models" / "shipped.pt"
    provenance = read_checkpoint(shipped)["extra"]["provenance"]
    assert provenance["data"]["seed"] == 0 and provenance["data"]["commit"] == COMMIT
    assert provenance["data"]["counts"]["test_unseen"] == 4
    training = provenance["training"]
    assert training["best_epoch"] == 2 and training["val_kld_per_epoch"] == [2.0, 1.5, 1.8]
    assert training["wall_s"] == 30 and "data_root" not in training["config"]
    assert training["config"]["epochs"] > 0 and training["seed"] == training["config"]["seed"]
    metrics = provenance["metrics"]
    assert metrics["val"] == {"val_n": 5, "val_kld": 1.5, "val_sim": 0.4, "val_nss": 1.0}
    assert metrics["test_seen"]["cmka"]["kld"] == 2.0 and metrics["test_seen"]["failures"] == 1
    assert metrics["test_unseen"]["cmka_minus_rekep"]["kld"]["excludes_zero"] is True
    assert metrics["supervised_upper_bound"]["test_unseen"]["kld"] == 2.2
    loop = metrics["closed_loop"]
    assert set(loop["seeds"]) == {"8111", "8222"} and loop["wall_s"]["8111"] == 12.5
    assert loop["seeds"]["8222"]["press_drill"] == {"trials": 2, "fgs_percent": 50.0,
                                                    "tpc_percent": 33.3}
    sidecar = json.loads(shipped.with_suffix(".json").read_text())
    assert sidecar["sha256"] == hashlib.sha256(shipped.read_bytes()).hexdigest()
    assert sidecar["bytes"] == shipped.stat().st_size and sidecar["file"] == "shipped.pt"
    assert {key: sidecar[key] for key in provenance} == provenance
    original, again = load_checkpoint(root / "run" / "best.pt"), load_checkpoint(shipped)
    for (name, a), (_, b) in zip(original.state_dict().items(), again.state_dict().items()):
        assert torch.equal(a, b), f"{name} changed: the weights must stay untouched"


def test_a_checkpoint_that_is_not_the_logs_best_epoch_is_refused(round_outputs, capsys):
    argv, root = round_outputs
    log = root / "run" / "log.jsonl"
    log.write_text(log.read_text().replace('"val_kld": 1.8', '"val_kld": 1.0'))
    assert main(argv) == 2
    assert "lowest validation KLD of the log is epoch 3" in capsys.readouterr().err
    assert not (root / "models" / "shipped.pt").exists()


@pytest.mark.parametrize("option, value, message", [
    ("--data-commit", "aca5756", "full 40-digit git commit"),
    ("--data-command", "python render.py", "must be the mka-sim-fah call"),
    ("--eval-seen", "/no/such/report.json", "cannot be read"),
])
def test_bad_inputs_are_clear_errors(round_outputs, capsys, option, value, message):
    argv, root = round_outputs
    argv[argv.index(option) + 1] = value
    assert main(argv) == 2
    assert message in capsys.readouterr().err


def test_an_oracle_closed_loop_report_is_refused(round_outputs, capsys):
    argv, root = round_outputs
    (root / "loop_8222.json").write_text(json.dumps(sim_eval_report(8222, source="oracle")))
    assert main(argv) == 2
    assert "expected 'checkpoint'" in capsys.readouterr().err
