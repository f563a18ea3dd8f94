"""Part-aware backbone pretraining: per-patch part classification on rendered part masks.

A stand-in for DINOv2 where no DINOv2 weights exist: the backbone architecture of CMKA's
training configuration (random init, seeded) is trained, all of it, to tell the tool part
under each patch of an image, with one linear head per returned layer (a 1x1 conv on the
``(B, C, h, w)`` patch grid, i.e. a linear map of each patch token) and a cross-entropy
against the patch's part distribution (the mask's share of each part id inside the patch,
so a patch on a border is labelled by both sides). Class balance: each part's loss weight
is ``frequency ** -balance`` (0 = none, 1 = inverse frequency), normalised to weight 1 on
average over the training patches. Augmentation: horizontal flips, a random square crop
(side ``crop_scale`` of the image) and brightness / contrast / saturation jitter.

Data: ``parts.json`` of an ``mka-sim-fah --part-masks`` train root (part names by id, and
per ego image its mask). A seeded ``holdout_fraction`` of those images is held out of the
training and scored every epoch (patch accuracy and mean per-part accuracy); nothing else
is read. The result is the backbone's timm state dict (heads dropped), which
``backbone_weights`` (:func:`mka_perception.model.weights.load_backbone_weights`) loads.
"""
from __future__ import annotations

import json
import time
from dataclasses import asdict, dataclass
from pathlib import Path
from typing import Callable

import cv2
import numpy as np
import torch
import torch.nn.functional as F
from torch import nn
from tqdm import tqdm

from ..model.backbone import BackboneConfig, DinoBackbone
from .fah_dataset import read_gray, read_rgb

PARTS_FILE = "parts.json"


class PartDataError(ValueError):
    """The part-mask data is missing, unreadable or inconsistent."""


@dataclass(frozen=True)
class PretrainConfig:
    """Pretraining settings (defaults = ``config/pretrain.yaml``).

    epochs, batch_size; lr: AdamW peak learning rate (cosine decay to 0 after
    ``warmup_epochs`` of linear warm-up); weight_decay; balance: class-balance exponent
    (0..1); holdout_fraction: share of the images scored and never trained on (0 = none);
    flip: horizontal flips; crop_scale: (min, max) side of the random square crop / image
    side (1, 1 = no crop); colour_jitter: max relative change of brightness, contrast and
    saturation (0 = none); seed: backbone init, holdout, batches and augmentation.
    """

    epochs: int = 100
    batch_size: int = 16
    lr: float = 0.001
    weight_decay: float = 0.05
    warmup_epochs: int = 3
    balance: float = 0.5
    holdout_fraction: float = 0.125
    flip: bool = True
    crop_scale: tuple = (0.7, 1.0)
    colour_jitter: float = 0.3
    seed: int = 0

    def validate(self) -> None:
        if self.epochs < 1 or self.batch_size < 1:
            raise ValueError(f"epochs and batch_size must be >= 1, got {self.epochs}, {self.batch_size}")
        if self.lr <= 0 or self.weight_decay < 0 or self.warmup_epochs < 0:
            raise ValueError("lr must be > 0, weight_decay and warmup_epochs >= 0")
        if not 0.0 <= self.balance <= 1.0:
            raise ValueError(f"balance must be in [0, 1], got {self.balance}")
        if not 0.0 <= self.holdout_fraction < 1.0:
            raise ValueError(f"holdout_fraction must be in [0, 1), got {self.holdout_fraction}")
        low, high = self.crop_scale
        if not 0.0 < low <= high <= 1.0:
            raise ValueError(f"crop_scale must be 0 < min <= max <= 1, got {self.crop_scale}")
        if not 0.0 <= self.colour_jitter < 1.0:
            raise ValueError(f"colour_jitter must be in [0, 1), got {self.colour_jitter}")


@dataclass(frozen=True)
class PartSample:
    """One image and its part mask (uint8 ids, same height and width)."""

    image: Path
    mask: Path


@dataclass(frozen=True)
class PartData:
    """The part names (index = id, 0 = background) and the labelled images of a train root."""

    names: tuple
    samples: tuple

    @classmethod
    def read(cls, root: str | Path) -> "PartData":
        """Read ``<root>/parts.json``; raises :class:`PartDataError` naming what is wrong."""
        root = Path(root)
        index = root / PARTS_FILE
        if not index.is_file():
            raise PartDataError(f"{index} does not exist (render the train split with "
                                "mka-sim-fah --part-masks)")
        try:
            data = json.loads(index.read_text())
            parts = {int(key): str(value) for key, value in data["parts"].items()}
            images = dict(data["images"])
        except (ValueError, KeyError, TypeError, AttributeError) as error:
            raise PartDataError(f"{index} is not a parts index ({type(error).__name__}: {error})") from error
        if sorted(parts) != list(range(len(parts))) or len(parts) < 2:
            raise PartDataError(f"{index}: part ids must be 0..K with K >= 1, got {sorted(parts)}")
        samples = []
        for image, mask in sorted(images.items()):
            sample = PartSample(root / image, root / mask)
            for path in (sample.image, sample.mask):
                if not path.is_file():
                    raise PartDataError(f"{index}: {path} does not exist")
            samples.append(sample)
        if not samples:
            raise PartDataError(f"{index} lists no images")
        return cls(tuple(parts[i] for i in range(len(parts))), tuple(samples))

    def load(self, sample: PartSample) -> tuple[np.ndarray, np.ndarray]:
        """(RGB uint8 (H, W, 3), mask uint8 (H, W)); raises :class:`PartDataError`."""
        rgb, mask = read_rgb(sample.image), read_gray(sample.mask)
        if rgb.shape[:2] != mask.shape:
            raise PartDataError(f"{sample.mask} is {mask.shape}, its image {rgb.shape[:2]}")
        if int(mask.max()) >= len(self.names):
            raise PartDataError(f"{sample.mask} has part id {int(mask.max())}, the index only "
                                f"0..{len(self.names) - 1}")
        return rgb, mask


def augment(rgb: np.ndarray, mask: np.ndarray, config: PretrainConfig,
            rng: np.random.Generator) -> tuple[np.ndarray, np.ndarray]:
    """A random square crop, flip and colour jitter of an image and (crop, flip) its mask."""
    height, width = mask.shape
    side = int(round(min(height, width) * rng.uniform(*config.crop_scale)))
    top, left = int(rng.integers(0, height - side + 1)), int(rng.integers(0, width - side + 1))
    rgb, mask = rgb[top:top + side, left:left + side], mask[top:top + side, left:left + side]
    if config.flip and rng.random() < 0.5:
        rgb, mask = rgb[:, ::-1], mask[:, ::-1]
    if config.colour_jitter > 0:
        j = config.colour_jitter
        image = rgb.astype(np.float32)
        grey = image.mean(axis=2, keepdims=True)
        image = grey + (image - grey) * rng.uniform(1 - j, 1 + j)            # saturation
        image = image.mean() + (image - image.mean()) * rng.uniform(1 - j, 1 + j)   # contrast
        image = image * rng.uniform(1 - j, 1 + j)                            # brightness
        rgb = np.clip(np.round(image), 0, 255).astype(np.uint8)
    return np.ascontiguousarray(rgb), np.ascontiguousarray(mask)


def patch_targets(masks: np.ndarray, num_parts: int, grid: int) -> torch.Tensor:
    """(B, H, W) part ids -> (B, K, grid, grid) share of each part inside each patch."""
    one_hot = F.one_hot(torch.from_numpy(masks.astype(np.int64)), num_parts).permute(0, 3, 1, 2).float()
    return F.interpolate(one_hot, size=(grid, grid), mode="area")


def class_weights(frequency: np.ndarray, balance: float) -> torch.Tensor:
    """Per-part loss weights ``frequency ** -balance`` (parts never seen get 0), scaled so
    the frequency-weighted mean weight is 1."""
    frequency = np.asarray(frequency, dtype=np.float64)
    weights = np.where(frequency > 0, np.maximum(frequency, 1e-12) ** -balance, 0.0)
    return torch.tensor(weights / max(float((weights * frequency).sum()), 1e-12), dtype=torch.float32)


def weighted_soft_cross_entropy(logits: torch.Tensor, targets: torch.Tensor,
                                weights: torch.Tensor) -> torch.Tensor:
    """Mean over patches of ``-sum_k w_k t_k log p_k`` / ``sum_k w_k t_k`` (logits and targets
    (B, K, h, w))."""
    weighted = targets * weights.view(1, -1, 1, 1)
    return -(weighted * F.log_softmax(logits, dim=1)).sum() / weighted.sum().clamp_min(1e-12)


class PartHeads(nn.Module):
    """One linear classifier of the patch tokens per returned backbone layer."""

    def __init__(self, embed_dim: int, num_layers: int, num_parts: int) -> None:
        super().__init__()
        self.heads = nn.ModuleList(nn.Conv2d(embed_dim, num_parts, 1) for _ in range(num_layers))

    def forward(self, layers: list[torch.Tensor]) -> list[torch.Tensor]:
        return [head(layer) for head, layer in zip(self.heads, layers)]


@dataclass
class EpochLog:
    """One epoch: mean training loss; holdout patch accuracy (argmax of the last layer's
    head vs the patch's majority part) and mean per-part accuracy over the parts present."""

    epoch: int
    loss: float
    lr: float
    seconds: float
    holdout_accuracy: float | None = None
    holdout_part_accuracy: float | None = None


class PartPretrainer:
    """Trains a :class:`DinoBackbone` (``backbone``) on the part masks of ``data``."""

    def __init__(self, backbone: BackboneConfig, data: PartData, config: PretrainConfig,
                 device: str = "cpu") -> None:
        config.validate()
        self.config, self.data, self.device = config, data, torch.device(device)
        torch.manual_seed(config.seed)
        self.backbone = DinoBackbone(backbone).to(self.device)
        self.backbone.vit.requires_grad_(True)
        self.heads = PartHeads(self.backbone.embed_dim, backbone.num_layers_out, len(data.names)).to(self.device)
        order = np.random.default_rng([config.seed, 1]).permutation(len(data.samples))
        held = int(round(config.holdout_fraction * len(order)))
        if held and len(order) - held < 1:
            raise PartDataError("holdout_fraction leaves no training image")
        self.holdout = [data.samples[i] for i in sorted(order[:held])]
        self.train = [data.samples[i] for i in sorted(order[held:])]
        self._cache = {sample: data.load(sample) for sample in data.samples}
        self.grid = backbone.grid_size
        frequency = np.bincount(np.concatenate([self._cache[s][1].ravel() for s in self.train]),
                                minlength=len(data.names)) / sum(self._cache[s][1].size for s in self.train)
        self.frequency = frequency
        self.weights = class_weights(frequency, config.balance).to(self.device)
        parameters = list(self.backbone.parameters()) + list(self.heads.parameters())
        self.optimizer = torch.optim.AdamW(parameters, lr=config.lr, weight_decay=config.weight_decay)
        self.logs: list[EpochLog] = []

    def _lr(self, step: int, steps_per_epoch: int) -> float:
        total = self.config.epochs * steps_per_epoch
        warm = self.config.warmup_epochs * steps_per_epoch
        if step < warm:
            return self.config.lr * (step + 1) / warm
        return self.config.lr * 0.5 * (1 + np.cos(np.pi * (step - warm) / max(total - warm, 1)))

    def _batch(self, samples: list[PartSample], rng: np.random.Generator | None):
        side = self.backbone.config.image_size
        images, masks = [], []
        for sample in samples:
            rgb, mask = self._cache[sample]
            if rng is not None:
                rgb, mask = augment(rgb, mask, self.config, rng)
            images.append(rgb)
            masks.append(cv2.resize(mask, (side, side), interpolation=cv2.INTER_NEAREST))
        pixels = self.backbone.preprocess(images)
        return pixels, patch_targets(np.stack(masks), len(self.data.names), self.grid).to(self.device)

    def _loss(self, pixels: torch.Tensor, targets: torch.Tensor) -> tuple[torch.Tensor, torch.Tensor]:
        logits = self.heads(self.backbone(pixels))
        loss = sum(weighted_soft_cross_entropy(layer, targets, self.weights) for layer in logits) / len(logits)
        return loss, logits[-1]

    def score_holdout(self) -> tuple[float, float] | tuple[None, None]:
        """(patch accuracy, mean per-part accuracy) on the holdout images, no augmentation."""
        if not self.holdout:
            return None, None
        self.backbone.eval()
        predicted, truth = [], []
        with torch.no_grad():
            for start in range(0, len(self.holdout), self.config.batch_size):
                pixels, targets = self._batch(self.holdout[start:start + self.config.batch_size], None)
                _, logits = self._loss(pixels, targets)
                predicted.append(logits.argmax(1).flatten().cpu())
                truth.append(targets.argmax(1).flatten().cpu())
        predicted, truth = torch.cat(predicted), torch.cat(truth)
        per_part = [float((predicted[truth == k] == k).float().mean()) for k in truth.unique().tolist()]
        return float((predicted == truth).float().mean()), float(np.mean(per_part))

    def fit(self, on_epoch: Callable[[EpochLog], None] | None = None, progress: bool = True) -> list[EpochLog]:
        steps_per_epoch = (len(self.train) + self.config.batch_size - 1) // self.config.batch_size
        step = 0
        for epoch in range(self.config.epochs):
            started = time.monotonic()
            self.backbone.train()
            rng = np.random.default_rng([self.config.seed, 2, epoch])
            order = rng.permutation(len(self.train))
            total = 0.0
            batches = [order[i:i + self.config.batch_size] for i in range(0, len(order), self.config.batch_size)]
            bar = tqdm(batches, desc=f"pretrain {epoch + 1}/{self.config.epochs}", disable=not progress,
                       leave=False)
            for batch in bar:
                lr = self._lr(step, steps_per_epoch)
                for group in self.optimizer.param_groups:
                    group["lr"] = lr
                pixels, targets = self._batch([self.train[i] for i in batch], rng)
                loss, _ = self._loss(pixels, targets)
                self.optimizer.zero_grad()
                loss.backward()
                self.optimizer.step()
                total += float(loss.detach()) * len(batch)
                step += 1
                bar.set_postfix(loss=f"{float(loss.detach()):.3f}")
            accuracy, part_accuracy = self.score_holdout()
            log = EpochLog(epoch + 1, total / len(self.train), lr, round(time.monotonic() - started, 2),
                           accuracy, part_accuracy)
            self.logs.append(log)
            if on_epoch is not None:
                on_epoch(log)
        self.backbone.eval()
        return self.logs

    def backbone_state(self) -> dict[str, torch.Tensor]:
        """The trained ViT's timm state dict (what ``backbone_weights`` loads; no heads)."""
        return {key: value.detach().cpu().clone() for key, value in self.backbone.vit.state_dict().items()}

    def summary(self) -> dict:
        """What the run saw and did (for the weights file's JSON sidecar)."""
        return {"config": asdict(self.config), "backbone": asdict(self.backbone.config),
                "parts": list(self.data.names), "train_images": len(self.train),
                "holdout_images": len(self.holdout),
                "part_frequency": [round(float(f), 6) for f in self.frequency],
                "class_weights": [round(float(w), 4) for w in self.weights.cpu()],
                "epochs": [asdict(log) for log in self.logs]}
