"""The shipped reference checkpoint (docs/learning.md "Reference result") beats ReKep* on held-out data.

The split is the first 2 ego images per task of the documented held-out test split (the
cartoon generator at seed 1, ``test_ego=2``: unseen colours and poses, never used in training);
the checkpoint is evaluated through ``mka-eval`` like any other.
"""
from __future__ import annotations

import json
from dataclasses import replace
from pathlib import Path

import pytest

from mka_perception.evaluate import main as eval_main
from mka_perception.model.checkpoint import read_checkpoint

from .cartoon.fah_writer import SynthConfig, generate

CHECKPOINT = Path(__file__).parents[2] / "fixtures" / "checkpoints" / "cmka_synthetic_reference.pt"

pytestmark = pytest.mark.filterwarnings("ignore:NO BACKBONE WEIGHTS")


def test_reference_checkpoint_records_its_random_backbone():
    payload = read_checkpoint(CHECKPOINT)
    assert payload["backbone"]["included"] is True
    assert "RANDOM initialisation" in payload["extra"]["backbone_origin"]


def test_reference_checkpoint_beats_rekep_on_every_metric(tmp_path, capsys):
    data = tmp_path / "test"
    generate(data, replace(SynthConfig(), seed=1, train_ego=0, train_exo=0, test_ego=2))
    report_path = tmp_path / "report.json"
    assert eval_main(["--data", str(data), "--checkpoint", str(CHECKPOINT), "--json", str(report_path)]) == 0
    overall = json.loads(report_path.read_text())["overall"]
    cmka, rekep = overall["cmka"], overall["rekep"]
    assert cmka["n"] == rekep["n"] == 18
    assert cmka["kld"] < rekep["kld"]
    assert cmka["sim"] > rekep["sim"]
    assert cmka["nss"] > rekep["nss"]
