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
from tqdm import tqdm

from mka_msgs_py.contract import TOOLS

from ..errors import PerceptionError
from ..evaluation.methods import cmka_method
from ..evaluation.report import evaluate
from ..model.checkpoint import load_checkpoint, save_checkpoint
from ..model.cmka import CMKA, CMKAConfig
from ..model.weights import file_sha256, load_backbone_weights, warn_random_init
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
    (0 = all)."""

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
    progress: bool = True
    model: CMKAConfig = field(default_factory=CMKAConfig)
    optim: OptimConfig = field(default_factory=OptimConfig)
    exo: ExoConfig = field(default_factory=ExoConfig)
    regions: PromptRegionConfig = field(default_factory=PromptRegionConfig)


@dataclass
class BatchResult:
    loss: torch.Tensor
    cls: float
    cos: float
    used: int
    skipped_prototype: int
    skipped_candidates: int


def build_model(config: TrainConfig) -> CMKA:
    """From ``init_checkpoint`` or from scratch (seeded), with the configured backbone weights."""
    if config.init_checkpoint:
        return load_checkpoint(config.init_checkpoint, config.backbone_weights)
    torch.manual_seed(config.seed)
    model = CMKA(config.model)
    if config.backbone_weights:
        load_backbone_weights(model.backbone.vit, config.backbone_weights)
    else:
        warn_random_init(config.model.backbone.name)
    return model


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
                self._layers[path] = torch.stack([layer[0] for layer in self.model.backbone(pixels)])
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
    """Runs :class:`TrainConfig`; see the module docstring."""

    def __init__(self, config: TrainConfig) -> None:
        self.config = config
        self.device = torch.device(config.device)
        self.out_dir = Path(config.out_dir)
        state_path = self.out_dir / STATE_FILE
        resume = state_path.is_file()
        if resume:
            self.model = load_checkpoint(self.out_dir / "last.pt", config.backbone_weights)
        else:
            self.model = build_model(config)
        self.model.to(self.device)
        self.weights_sha = file_sha256(config.backbone_weights) if config.backbone_weights else ""
        classes = ClassLists(self.model.config.affordances, TOOLS)
        self.train_set = TrainSet(config.data_root, classes, config.exo_per_ego, config.seed)
        self.val_set = TestSet(config.val_root, classes) if config.val_root else None
        torch.manual_seed(config.seed + 1)
        embed = self.model.backbone.embed_dim
        self.cam = CamHead(embed, len(self.model.config.affordances), config.exo.hidden_dim).to(self.device)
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

    def batch_loss(self, indices: list[int], epoch: int) -> BatchResult:
        """``L_cls + L_cos`` of the samples ``indices`` with the exo images drawn for ``epoch``."""
        side = self.model.config.backbone.image_size
        k = self.config.exo_per_ego
        exo, exo_labels, ego = [], [], []   # ego: (position in batch, layers, candidates, saliency)
        for position, index in enumerate(indices):
            record = self.train_set.records[index]
            label = self.model.affordance_index(record.affordance)
            exo.extend(self.store.layers(path)[-1] for path in self.train_set.exo_paths(index, epoch))
            exo_labels.extend([label] * k)
            regions = self.store.ego_regions(record.image, record.prompt_xy)
            if regions is None:
                continue
            layers = self.store.layers(record.image)
            with torch.no_grad():
                candidates = self.model.propose(self.model.hff(list(layers[:, None]))[0], regions)
            if candidates.num_valid < len(self.model.config.roles):
                continue
            grid = layers.shape[-2:]
            mask = cv2.resize(regions.any(axis=0).astype(np.float32), (grid[1], grid[0]),
                              interpolation=cv2.INTER_AREA)
            ego.append((position, label, layers, candidates, torch.as_tensor(mask, device=self.device)))
        exo_features = torch.stack(exo)
        cams = self.cam(exo_features)
        loss_cls = classification_loss(CamHead.class_scores(cams),
                                       torch.tensor(exo_labels, device=self.device))
        f_op, f_gk = [], []
        if ego:
            ego_layers = torch.stack([e[2] for e in ego])
            features = self.model.hff(list(ego_layers.transpose(0, 1)))
            unprojected = self.model.config.selector.keypoint_feature_dim == 0
            selection = self.model.select(
                features, torch.stack([torch.as_tensor(e[3].pixels) for e in ego]),
                torch.stack([torch.as_tensor(e[3].valid) for e in ego]),
                torch.tensor([e[1] for e in ego], device=self.device), (side, side),
                keypoint_map=ego_layers[:, -1] if unprojected else None)
            for row, (position, label, layers, _, saliency) in enumerate(ego):
                exo_rows = slice(position * k, (position + 1) * k)
                chosen = self._f_op(exo_features[exo_rows], cams[exo_rows, label], layers[-1], saliency)
                if chosen is not None:
                    f_op.append(chosen)
                    f_gk.append(selection.f_gk[row])
        loss_cos = cosine_loss(torch.stack(f_op), torch.stack(f_gk)) if f_op else loss_cls.new_zeros(())
        return BatchResult(loss_cls + loss_cos, loss_cls.item(), loss_cos.item(), len(f_op),
                           len(ego) - len(f_op), len(indices) - len(ego))

    def _f_op(self, exo_features: torch.Tensor, true_class_cams: torch.Tensor, ego_features: torch.Tensor,
              saliency: torch.Tensor) -> torch.Tensor | None:
        """``f_op`` of one sample (``exo.target``), or ``None`` when it has none."""
        if self.config.exo.target == "occluded":
            return occluded_part(ego_features, saliency, exo_features, self.config.exo)
        prototypes = extract_prototypes(exo_features, true_class_cams, self.config.exo)
        return None if prototypes is None else part_select(prototypes, ego_features, saliency,
                                                           self.config.exo)[0]

    def mean_loss(self, epoch: int = 0) -> float:
        """Mean batch loss over the training set without updating anything."""
        losses = []
        with torch.no_grad():
            for start in range(0, len(self.train_set), self.config.batch_size):
                indices = list(range(start, min(start + self.config.batch_size, len(self.train_set))))
                losses.append(float(self.batch_loss(indices, epoch).loss) * len(indices))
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
        """Train until ``config.epochs`` (or ``epochs`` more when given); returns this call's epoch logs."""
        end = self.config.epochs if epochs is None else self.epoch + epochs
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
            bar = tqdm(batches, desc=f"epoch {self.epoch + 1}/{end}", disable=not self.config.progress)
            for batch in bar:
                result = self.batch_loss(batch, self.epoch)
                self.optimizer.zero_grad()
                result.loss.backward()
                self.optimizer.step()
                self.step += 1
                for key, value in (("loss", result.loss.item() * len(batch)), ("loss_cls", result.cls * len(batch)),
                                   ("loss_cos", result.cos * len(batch)), ("cos_samples", result.used),
                                   ("skipped_no_prototype", result.skipped_prototype),
                                   ("skipped_no_candidates", result.skipped_candidates)):
                    totals[key] += value
                bar.set_postfix(loss=f"{result.loss.item():.3f}")
            self.scheduler.step()
            self.epoch += 1
            for key in ("loss", "loss_cls", "loss_cos"):
                totals[key] /= len(self.train_set)
            log = {"epoch": self.epoch, "step": self.step, "lr": self.optimizer.param_groups[0]["lr"],
                   "seconds": round(time.monotonic() - started, 2), **totals, **self.validate()}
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
            logs.append(log)
        return logs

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
