"""Weakly supervised CMKA training: ``L = L_cls + L_cos`` on FAH-layout data (paper Sec. III-A.3).

Per batch: the frozen backbone's layers of each ego image (cached, the backbone never
changes) go through HFF to ``f_ms``; LMSC candidates are proposed on ``f_ms`` inside the
prompt regions; the selector picks one candidate per role and gives ``f_gk``. The k exo
images of each sample go through the CAM head (``L_cls`` against the image-level
affordance label) and Extract/PartSelect give ``f_op``; ``L_cos = 1 − cos(f_op, f_gk)``
for samples with a prototype (the others are counted as skipped).

With ``selector.keypoint_feature_dim = 0`` (the reference configuration) ``f_gk`` is the sum
of the selected candidates' disc features read from the frozen last backbone layer — the
space ``f_op`` lives in — with no trainable map in between: ``L_cos`` then falls only when
the selector picks candidates that look like the exo contact prototype. With a trainable
projection of trainable HFF features, ``L_cos`` can be lowered by the projection alone
while the selection stays put (observed: ``L_cos`` 0.54 → 0.23 while KLD got worse).

Optimiser as in the authors' release: SGD with Nesterov momentum; parameter groups with
the base lr for weights, ×2 for biases, ×10 / ×20 for the head layers' weights / biases
(the selector and the CAM class conv); StepLR. Each epoch writes ``last.pt`` (inference
checkpoint format) plus ``train_state.pt`` (optimiser, scheduler, CAM head, epoch, step),
appends a JSON line and a CSV row to the logs, and copies ``best.pt`` when the validation
KLD improves. A run resumed from ``out_dir`` continues at the saved epoch and step.

Started by ``torchrun``, the same run is data-parallel (:class:`Trainer`,
:mod:`.distributed`): the trainable computation of a batch is one module
(:class:`TrainStep`) wrapped in ``DistributedDataParallel``, and the losses are
normalised by whole-batch counts so that N processes take the step one process would.
"""
from __future__ import annotations

import csv
import json
import logging
import time
from dataclasses import asdict, dataclass, field
from pathlib import Path

import cv2
import numpy as np
import torch
from torch.nn.parallel import DistributedDataParallel
from tqdm import tqdm

from mka_msgs_py.contract import TOOLS

from ..errors import PerceptionError
from ..evaluation.methods import cmka_method
from ..evaluation.report import evaluate
from ..model.candidates import Candidates
from ..model.checkpoint import build_model, load_checkpoint, save_checkpoint
from ..model.cmka import CMKA, CMKAConfig
from ..model.weights import file_sha256
from .distributed import DistributedContext, device_for
from .exo_branch import CamHead, ExoConfig, extract_prototypes, occluded_part, part_select
from .fah_dataset import ClassLists, TestSet, TrainSet, read_rgb
from .losses import classification_loss, cosine_loss
from .prompt_regions import PromptRegionConfig, prompt_regions

LOG = logging.getLogger(__name__)
STATE_FILE = "train_state.pt"


@dataclass
class OptimConfig:
    """SGD (Nesterov) and StepLR. lr: base learning rate; *_mult: multipliers of the groups;
    step_size: epochs between lr decays by gamma."""

    lr: float = 1e-3
    momentum: float = 0.9
    weight_decay: float = 5e-4
    bias_mult: float = 2.0
    head_mult: float = 10.0
    head_bias_mult: float = 20.0
    step_size: int = 6
    gamma: float = 0.1


@dataclass
class TrainConfig:
    """A training run. Paths are folders of FAH-layout datasets; ``val_root`` uses its testset
    (empty: no validation, ``best.pt`` follows the training loss). ``backbone_weights`` empty
    = random backbone seeded by ``seed`` (saved inside the checkpoints). ``init_checkpoint``
    starts from a CMKA checkpoint instead of from scratch. ``val_limit`` caps validation images
    (0 = all). ``mixed_precision``: bfloat16 autocast for the backbone and the trainable
    heads on CUDA (ignored on the CPU, where bfloat16 is slower)."""

    data_root: str = ""
    out_dir: str = "runs/cmka"
    val_root: str = ""
    epochs: int = 30
    batch_size: int = 16
    exo_per_ego: int = 3
    seed: int = 0
    device: str = "cpu"
    backbone_weights: str = ""
    init_checkpoint: str = ""
    val_limit: int = 0
    mixed_precision: bool = True
    progress: bool = True
    model: CMKAConfig = field(default_factory=CMKAConfig)
    optim: OptimConfig = field(default_factory=OptimConfig)
    exo: ExoConfig = field(default_factory=ExoConfig)
    regions: PromptRegionConfig = field(default_factory=PromptRegionConfig)


@dataclass
class BatchResult:
    """One optimisation step's loss over the whole (global) batch. ``loss``: what this
    process back-propagates (see :meth:`Trainer.batch_loss`); ``total``, ``cls``, ``cos``:
    batch means over every process; counts are summed over every process."""

    loss: torch.Tensor
    total: float
    cls: float
    cos: float
    used: int
    skipped_prototype: int
    skipped_candidates: int


@dataclass
class EgoSample:
    """An ego image of the local batch ready for selection: its affordance ``label``,
    frozen backbone ``layers`` (L, C, h, w), LMSC ``candidates`` and object ``saliency``
    (h, w), and its ``position`` in the local batch (its exo images are rows
    ``position * k .. (position + 1) * k``)."""

    position: int
    label: int
    layers: torch.Tensor
    candidates: Candidates
    saliency: torch.Tensor


class TrainStep(torch.nn.Module):
    """The trainable computation of one batch, as one module so that
    ``DistributedDataParallel`` can wrap it: HFF + selector (inside ``model``) and the CAM
    head. ``forward`` returns the *sums* of the per-image losses and the number of
    ``L_cos`` terms, which the trainer normalises by the global counts."""

    def __init__(self, model: CMKA, cam: CamHead, exo: ExoConfig) -> None:
        super().__init__()
        self.model, self.cam, self.exo = model, cam, exo

    def forward(self, exo_features: torch.Tensor, exo_labels: torch.Tensor, ego: list[EgoSample],
                exo_per_ego: int) -> tuple[torch.Tensor, torch.Tensor, int]:
        model = self.model
        cams = self.cam(exo_features)
        if not len(exo_labels):  # no sample here: a zero that still reaches the CAM head
            return cams.sum(), cams.sum(), 0
        cls_sum = classification_loss(CamHead.class_scores(cams), exo_labels) * len(exo_labels)
        f_op, f_gk = [], []
        if ego:
            side = model.config.backbone.image_size
            ego_layers = torch.stack([e.layers for e in ego])
            features = model.hff(list(ego_layers.transpose(0, 1)))
            unprojected = model.config.selector.keypoint_feature_dim == 0
            selection = model.select(
                features, torch.stack([torch.as_tensor(e.candidates.pixels) for e in ego]),
                torch.stack([torch.as_tensor(e.candidates.valid) for e in ego]),
                torch.tensor([e.label for e in ego], device=exo_features.device), (side, side),
                keypoint_map=ego_layers[:, -1] if unprojected else None)
            for row, sample in enumerate(ego):
                exo_rows = slice(sample.position * exo_per_ego, (sample.position + 1) * exo_per_ego)
                chosen = self._f_op(exo_features[exo_rows], cams[exo_rows, sample.label],
                                    sample.layers[-1], sample.saliency)
                if chosen is not None:
                    f_op.append(chosen)
                    f_gk.append(selection.f_gk[row])
        cos_sum = cosine_loss(torch.stack(f_op), torch.stack(f_gk)) * len(f_op) if f_op \
            else cls_sum.new_zeros(())
        return cls_sum, cos_sum, len(f_op)

    def _f_op(self, exo_features: torch.Tensor, true_class_cams: torch.Tensor,
              ego_features: torch.Tensor, saliency: torch.Tensor) -> torch.Tensor | None:
        """``f_op`` of one sample (``exo.target``), or ``None`` when it has none."""
        if self.exo.target == "occluded":
            return occluded_part(ego_features, saliency, exo_features, self.exo)
        prototypes = extract_prototypes(exo_features, true_class_cams, self.exo)
        return None if prototypes is None else part_select(prototypes, ego_features, saliency,
                                                           self.exo)[0]


def initial_model(config: TrainConfig) -> CMKA:
    """The model a new run starts from: ``init_checkpoint``, or built from scratch seeded
    by ``config.seed``, with the configured backbone weights either way."""
    if config.init_checkpoint:
        return load_checkpoint(config.init_checkpoint, config.backbone_weights)
    return build_model(config.model, config.backbone_weights, seed=config.seed)


def parameter_groups(model: CMKA, cam: CamHead, optim: OptimConfig) -> list[dict]:
    """Body weights ×1, body biases ×bias_mult, head weights ×head_mult, head biases ×head_bias_mult."""
    heads = [("selector", model.selector), ("cam.classifier", cam.classifier)]
    bodies = [("hff", model.hff), ("cam.ffl", cam.ffl), ("cam.convs", cam.convs)]
    groups = []
    for modules, weight_mult, bias_mult in ((bodies, 1.0, optim.bias_mult),
                                            (heads, optim.head_mult, optim.head_bias_mult)):
        named = [(f"{prefix}.{n}", p) for prefix, m in modules for n, p in m.named_parameters()]
        for is_bias, mult in ((False, weight_mult), (True, bias_mult)):
            params = [p for n, p in named if n.endswith("bias") == is_bias]
            groups.append({"params": params, "lr": optim.lr * mult})
    return groups


class FeatureStore:
    """Frozen-backbone outputs and prompt regions per image file, computed once per run."""

    def __init__(self, model: CMKA, regions: PromptRegionConfig, device: torch.device) -> None:
        self.model, self.regions, self.device = model, regions, device
        self.side = model.config.backbone.image_size
        self._layers: dict[Path, torch.Tensor] = {}
        self._regions: dict[Path, np.ndarray | None] = {}

    def _resized(self, path: Path) -> np.ndarray:
        return cv2.resize(read_rgb(path), (self.side, self.side), interpolation=cv2.INTER_AREA)

    def layers(self, path: Path) -> torch.Tensor:
        """(L, C, h, w) backbone layers of an image."""
        if path not in self._layers:
            with torch.no_grad():
                pixels = self.model.backbone.preprocess(self._resized(path)).to(self.device)
                layers = torch.stack([layer[0] for layer in self.model.backbone(pixels)])
                self._layers[path] = layers.float()  # float32 cache, also under autocast
        return self._layers[path]

    def ego_regions(self, path: Path, prompt_xy: tuple[float, float]) -> np.ndarray | None:
        """Prompt regions at model resolution, or ``None`` when no object is found."""
        if path not in self._regions:
            rgb = read_rgb(path)
            height, width = rgb.shape[:2]
            resized = cv2.resize(rgb, (self.side, self.side), interpolation=cv2.INTER_AREA)
            prompt = (prompt_xy[0] * self.side / width, prompt_xy[1] * self.side / height)
            try:
                self._regions[path] = prompt_regions(resized, prompt, self.regions)
            except PerceptionError as error:
                LOG.warning("skipping %s: %s", path, error)
                self._regions[path] = None
        return self._regions[path]


class Trainer:
    """Runs :class:`TrainConfig`; see the module docstring.

    Under ``torchrun`` (``context.distributed``) every process holds the whole model, takes
    the samples of each global batch whose dataset index is ``rank`` modulo the world size,
    and ``DistributedDataParallel`` averages the gradients; only the main process
    validates, writes checkpoints and logs.
    """

    def __init__(self, config: TrainConfig, context: DistributedContext = DistributedContext()) -> None:
        self.config, self.context = config, context
        self.device = device_for(config.device, context)
        self.autocast = config.mixed_precision and self.device.type == "cuda"
        self.out_dir = Path(config.out_dir)
        state_path = self.out_dir / STATE_FILE
        resume = state_path.is_file()
        if resume:
            self.model = load_checkpoint(self.out_dir / "last.pt", config.backbone_weights)
        else:
            self.model = initial_model(config)
        self.model.to(self.device)
        self.weights_sha = file_sha256(config.backbone_weights) if config.backbone_weights else ""
        classes = ClassLists(self.model.config.affordances, TOOLS)
        self.train_set = TrainSet(config.data_root, classes, config.exo_per_ego, config.seed)
        self.val_set = TestSet(config.val_root, classes) if config.val_root else None
        torch.manual_seed(config.seed + 1)
        embed = self.model.backbone.embed_dim
        self.cam = CamHead(embed, len(self.model.config.affordances), config.exo.hidden_dim).to(self.device)
        self.train_step = TrainStep(self.model, self.cam, config.exo)
        self._forward = self.train_step
        if context.distributed:
            self._forward = DistributedDataParallel(
                self.train_step, device_ids=[self.device] if self.device.type == "cuda" else None,
                find_unused_parameters=True)
        self.optimizer = torch.optim.SGD(parameter_groups(self.model, self.cam, config.optim),
                                         momentum=config.optim.momentum, nesterov=True,
                                         weight_decay=config.optim.weight_decay)
        self.scheduler = torch.optim.lr_scheduler.StepLR(self.optimizer, config.optim.step_size,
                                                         config.optim.gamma)
        self.store = FeatureStore(self.model, config.regions, self.device)
        self.epoch, self.step, self.best = 0, 0, float("inf")
        if resume:
            state = torch.load(state_path, map_location=self.device, weights_only=True)
            self.cam.load_state_dict(state["cam"])
            self.optimizer.load_state_dict(state["optimizer"])
            self.scheduler.load_state_dict(state["scheduler"])
            self.epoch, self.step, self.best = state["epoch"], state["step"], state["best"]

    def _autocast(self):
        return torch.autocast("cuda", dtype=torch.bfloat16, enabled=self.autocast)

    def local_indices(self, indices: list[int]) -> list[int]:
        """This process's share of a global batch (dataset index modulo the world size, so a
        process sees the same images every epoch and its feature cache stays small)."""
        world, rank = self.context.world_size, self.context.rank
        return [index for index in indices if index % world == rank]

    def _prepare(self, indices: list[int], epoch: int
                 ) -> tuple[torch.Tensor | None, torch.Tensor, list[EgoSample]]:
        """Frozen exo features (rows of k per sample), their labels and the ego samples that
        have enough candidates, for the local ``indices``."""
        exo, exo_labels, ego = [], [], []
        for position, index in enumerate(indices):
            record = self.train_set.records[index]
            label = self.model.affordance_index(record.affordance)
            with self._autocast():
                exo.extend(self.store.layers(path)[-1]
                           for path in self.train_set.exo_paths(index, epoch))
            exo_labels.extend([label] * self.config.exo_per_ego)
            regions = self.store.ego_regions(record.image, record.prompt_xy)
            if regions is None:
                continue
            with self._autocast():
                layers = self.store.layers(record.image)
                with torch.no_grad():
                    candidates = self.model.propose(self.model.hff(list(layers[:, None]))[0], regions)
            if candidates.num_valid < len(self.model.config.roles):
                continue
            grid = layers.shape[-2:]
            mask = cv2.resize(regions.any(axis=0).astype(np.float32), (grid[1], grid[0]),
                              interpolation=cv2.INTER_AREA)
            ego.append(EgoSample(position, label, layers, candidates,
                                 torch.as_tensor(mask, device=self.device)))
        labels = torch.tensor(exo_labels, dtype=torch.long, device=self.device)
        return (torch.stack(exo) if exo else None), labels, ego

    def batch_loss(self, indices: list[int], epoch: int) -> BatchResult:
        """``L_cls + L_cos`` of the global batch ``indices`` with the exo images of ``epoch``.

        ``L_cls`` is the mean over every exo image of the batch and ``L_cos`` the mean over
        every sample with a prototype, counted over all processes: each process
        back-propagates ``world_size * (its sums / global counts)``, so the gradients
        ``DistributedDataParallel`` averages equal those of one process with the whole batch.
        A process without a sample in the batch still runs an empty forward (a zero loss on
        the CAM head) so that it joins the gradient all-reduce.
        """
        local = self.local_indices(indices)
        exo, labels, ego = self._prepare(local, epoch)
        if exo is None:
            grid = self.model.config.backbone.grid_size
            exo = torch.zeros((0, self.model.backbone.embed_dim, grid, grid), device=self.device)
        with self._autocast():
            cls_sum, cos_sum, used = self._forward(exo, labels, ego, self.config.exo_per_ego)
        cls_sum, cos_sum = cls_sum.float(), cos_sum.float()
        counts = self.context.all_reduce_sum(torch.tensor(
            [cls_sum.item(), cos_sum.item(), len(labels), used, len(ego) - used,
             len(local) - len(ego)], dtype=torch.float64, device=self.device)).tolist()
        cls_total, cos_total, exo_count, used_all, no_prototype, no_candidates = counts
        loss = self.context.world_size * (cls_sum / max(exo_count, 1.0)
                                          + cos_sum / max(used_all, 1.0))
        cls_mean, cos_mean = cls_total / max(exo_count, 1.0), cos_total / max(used_all, 1.0)
        return BatchResult(loss, cls_mean + cos_mean, cls_mean, cos_mean, int(used_all),
                           int(no_prototype), int(no_candidates))

    def mean_loss(self, epoch: int = 0) -> float:
        """Mean batch loss over the training set without updating anything."""
        losses = []
        with torch.no_grad():
            for start in range(0, len(self.train_set), self.config.batch_size):
                indices = list(range(start, min(start + self.config.batch_size, len(self.train_set))))
                losses.append(self.batch_loss(indices, epoch).total * len(indices))
        return sum(losses) / len(self.train_set)

    def validate(self) -> dict[str, float]:
        """Mean CMKA scores on the validation test split (empty without one)."""
        if self.val_set is None:
            return {}
        self.model.eval()
        report = evaluate(self.model, self.val_set, {"cmka": cmka_method(self.model)},
                          regions=self.config.regions, limit=self.config.val_limit or None)
        summary = report.summary()
        return {f"val_{m}": v for m, v in summary["all"]["cmka"].items()} if report.rows else {}

    def _save(self, name: str, extra: dict) -> None:
        save_checkpoint(self.model, self.out_dir / name, include_backbone=not self.config.backbone_weights,
                        weights_sha256=self.weights_sha, extra=extra)

    def _backbone_origin(self) -> str:
        if self.config.backbone_weights:
            return f"loaded from {self.config.backbone_weights} (sha256 {self.weights_sha})"
        if self.config.init_checkpoint:
            return f"from checkpoint {self.config.init_checkpoint}"
        return (f"RANDOM initialisation, torch.manual_seed({self.config.seed}) before CMKA(config) "
                f"(torch {torch.__version__}); weights stored in this checkpoint")

    def fit(self, epochs: int | None = None) -> list[dict]:
        """Train until ``config.epochs`` (or ``epochs`` more when given); returns this call's
        epoch logs (every process returns the same training figures; validation figures
        only on the main process)."""
        end = self.config.epochs if epochs is None else self.epoch + epochs
        if self.context.is_main:
            self.out_dir.mkdir(parents=True, exist_ok=True)
        logs = []
        while self.epoch < end:
            self.model.train()
            order = np.random.default_rng([self.config.seed, self.epoch]).permutation(len(self.train_set))
            batches = [order[i:i + self.config.batch_size].tolist()
                       for i in range(0, len(order), self.config.batch_size)]
            totals = {"loss": 0.0, "loss_cls": 0.0, "loss_cos": 0.0, "cos_samples": 0,
                      "skipped_no_prototype": 0, "skipped_no_candidates": 0}
            started = time.monotonic()
            bar = tqdm(batches, desc=f"epoch {self.epoch + 1}/{end}",
                       disable=not (self.config.progress and self.context.is_main))
            for batch in bar:
                result = self.batch_loss(batch, self.epoch)
                self.optimizer.zero_grad()
                result.loss.backward()
                self.optimizer.step()
                self.step += 1
                for key, value in (("loss", result.total * len(batch)), ("loss_cls", result.cls * len(batch)),
                                   ("loss_cos", result.cos * len(batch)), ("cos_samples", result.used),
                                   ("skipped_no_prototype", result.skipped_prototype),
                                   ("skipped_no_candidates", result.skipped_candidates)):
                    totals[key] += value
                bar.set_postfix(loss=f"{result.total:.3f}")
            self.scheduler.step()
            self.epoch += 1
            for key in ("loss", "loss_cls", "loss_cos"):
                totals[key] /= len(self.train_set)
            log = {"epoch": self.epoch, "step": self.step, "lr": self.optimizer.param_groups[0]["lr"],
                   "seconds": round(time.monotonic() - started, 2), "processes": self.context.world_size,
                   **totals}
            if self.context.is_main:
                log.update(self.validate())
                self._write_epoch(log)
            self.context.barrier()
            logs.append(log)
        return logs

    def _write_epoch(self, log: dict) -> None:
        """Checkpoints (``last.pt``, ``best.pt`` on improvement), resume state and logs."""
        key = log.get("val_kld", log["loss"])
        extra = {"epoch": self.epoch, "step": self.step, "backbone_origin": self._backbone_origin(),
                 "metrics": {k: v for k, v in log.items() if isinstance(v, (int, float))}}
        self._save("last.pt", extra)
        if key < self.best:
            self.best = key
            self._save("best.pt", extra)
        torch.save({"epoch": self.epoch, "step": self.step, "best": self.best, "cam": self.cam.state_dict(),
                    "optimizer": self.optimizer.state_dict(), "scheduler": self.scheduler.state_dict(),
                    "config": json.dumps(asdict(self.config))}, self.out_dir / STATE_FILE)
        self._append_logs(log)

    def _append_logs(self, log: dict) -> None:
        with open(self.out_dir / "log.jsonl", "a") as handle:
            handle.write(json.dumps(log) + "\n")
        csv_path = self.out_dir / "log.csv"
        new = not csv_path.is_file()
        with open(csv_path, "a", newline="") as handle:
            writer = csv.DictWriter(handle, fieldnames=list(log))
            if new:
                writer.writeheader()
            writer.writerow(log)
