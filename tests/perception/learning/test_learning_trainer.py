"""One epoch on a tiny split learns something; a resumed run continues from its epoch and step."""
from __future__ import annotations

import json
from dataclasses import replace

import pytest
import torch

from mka_perception.learning.trainer import OptimConfig, TrainConfig, Trainer, parameter_groups
from mka_perception.model.checkpoint import load_checkpoint

from .conftest import tiny_model_config

pytestmark = pytest.mark.filterwarnings("ignore:NO BACKBONE WEIGHTS")


def _config(root, out, **kw):
    return TrainConfig(data_root=str(root), out_dir=str(out), epochs=1, batch_size=6, seed=3,
                       model=tiny_model_config(), optim=OptimConfig(lr=1e-2), progress=False, **kw)


def test_one_epoch_decreases_the_loss_and_moves_the_selector(tiny_root, tmp_path):
    trainer = Trainer(_config(tiny_root, tmp_path / "run"))
    before = trainer.mean_loss()
    queries = trainer.model.selector.queries.detach().clone()
    key = trainer.model.selector.key.weight.detach().clone()
    trainer.fit()
    assert trainer.mean_loss() < before
    assert not torch.equal(queries, trainer.model.selector.queries) or \
        not torch.equal(key, trainer.model.selector.key.weight)
    log = json.loads((tmp_path / "run" / "log.jsonl").read_text().splitlines()[0])
    assert {"loss_cls", "loss_cos", "skipped_no_prototype", "cos_samples"} <= set(log)
    assert (tmp_path / "run" / "log.csv").is_file() and (tmp_path / "run" / "best.pt").is_file()
    reloaded = load_checkpoint(tmp_path / "run" / "last.pt")
    assert torch.equal(reloaded.selector.queries, trainer.model.selector.queries.cpu())
    assert torch.equal(reloaded.backbone.vit.pos_embed, trainer.model.backbone.vit.pos_embed)


def test_resume_continues_from_saved_epoch_and_step(tiny_root, tmp_path):
    out = tmp_path / "run"
    first = Trainer(_config(tiny_root, out))
    first.fit()
    steps = first.step
    resumed = Trainer(replace(_config(tiny_root, out), epochs=2))
    assert (resumed.epoch, resumed.step) == (1, steps)
    assert torch.equal(resumed.model.selector.queries, first.model.selector.queries)
    logs = resumed.fit()
    assert [log["epoch"] for log in logs] == [2] and logs[0]["step"] == 2 * steps
    assert len((out / "log.jsonl").read_text().splitlines()) == 2


def test_parameter_groups_follow_the_release_multipliers(tiny_root, tmp_path):
    trainer = Trainer(_config(tiny_root, tmp_path / "run"))
    lrs = sorted({g["lr"] for g in trainer.optimizer.param_groups})
    assert lrs == pytest.approx([1e-2, 2e-2, 1e-1, 2e-1])
    grouped = sum(len(g["params"]) for g in parameter_groups(trainer.model, trainer.cam, OptimConfig()))
    trainable = [p for p in list(trainer.model.hff.parameters()) + list(trainer.model.selector.parameters())
                 + list(trainer.cam.parameters())]
    assert grouped == len(trainable)
    assert trainer.optimizer.defaults["nesterov"]
