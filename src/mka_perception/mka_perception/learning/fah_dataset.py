"""Reading an FAH-layout dataset (docs/design.md section 7).

``<root>/Seen/trainset/exocentric/<aff>/<tool>/*.jpg``, ``<root>/Seen/trainset/egocentric/<aff>/<tool>/``
(image + LabelMe ``.json`` paired by file stem; the first point of the first shape is the
object prompt), ``<root>/Seen/testset/egocentric/<aff>/<tool>/`` and
``<root>/Seen/testset/GT/<aff>/<tool>/<stem>_heatmap.png``.

Weak supervision: :class:`TrainSet` yields images and image-level labels only; ground-truth
heatmaps are read by :class:`TestSet`, for evaluation. Images are returned as RGB uint8.
"""
from __future__ import annotations

import json
from dataclasses import dataclass
from pathlib import Path
from typing import Sequence

import cv2
import numpy as np

from mka_msgs_py.contract import AFFORDANCES, TOOLS

IMAGE_SUFFIXES = (".jpg", ".jpeg", ".png")


class FAHDataError(ValueError):
    """Base of every malformed-dataset error; the message names the offending path."""


class MissingFolderError(FAHDataError):
    """A folder the layout requires does not exist or holds no images."""


class PairingError(FAHDataError):
    """An ego image has no LabelMe file (or the reverse), or a test image has no GT heatmap."""


class UnreadableFileError(FAHDataError):
    """An image cannot be decoded or a LabelMe file holds no usable point."""


class UnknownClassError(FAHDataError):
    """A folder names an affordance or tool that is not in the class list."""


@dataclass(frozen=True)
class EgoRecord:
    """One ego image with its prompt point (pixels, x=column, y=row) and labels."""

    image: Path
    prompt_xy: tuple[float, float]
    affordance: str
    tool: str

    @property
    def stem(self) -> str:
        return self.image.stem

    @property
    def task(self) -> str:
        return f"{self.affordance}_{self.tool}"


@dataclass(frozen=True)
class ClassLists:
    """Affordance and tool names in index order (the order of the model's class outputs)."""

    affordances: tuple[str, ...] = AFFORDANCES
    tools: tuple[str, ...] = TOOLS

    @classmethod
    def from_folders(cls, affordances: Sequence[str], tools: Sequence[str]) -> "ClassLists":
        """The names found in the data, FAH order first and any other names after, sorted."""
        def order(names: Sequence[str], fah: Sequence[str]) -> tuple[str, ...]:
            found = set(names)
            return tuple(n for n in fah if n in found) + tuple(sorted(found - set(fah)))
        return cls(order(affordances, AFFORDANCES), order(tools, TOOLS))


def read_rgb(path: Path) -> np.ndarray:
    """Decode an image file to RGB uint8 (H, W, 3); raises :class:`UnreadableFileError`."""
    bgr = cv2.imread(str(path), cv2.IMREAD_COLOR)
    if bgr is None:
        raise UnreadableFileError(f"cannot decode image {path}")
    return cv2.cvtColor(bgr, cv2.COLOR_BGR2RGB)


def read_gray(path: Path) -> np.ndarray:
    """Decode a GT heatmap to uint8 (H, W); raises :class:`UnreadableFileError`."""
    gray = cv2.imread(str(path), cv2.IMREAD_GRAYSCALE)
    if gray is None:
        raise UnreadableFileError(f"cannot decode heatmap {path}")
    return gray


def labelme_json(image_name: str, point_xy: np.ndarray, label: str, size: int) -> dict:
    """A LabelMe document holding one point shape ``point_xy`` (x, y pixels) on a square
    ``size`` image: what :func:`read_labelme_point` reads back."""
    return {
        "version": "5.0.1", "flags": {}, "imagePath": image_name, "imageData": None,
        "imageHeight": size, "imageWidth": size,
        "shapes": [{"label": label, "points": [[float(point_xy[0]), float(point_xy[1])]],
                    "group_id": None, "shape_type": "point", "flags": {}}],
    }


def read_labelme_point(path: Path) -> tuple[float, float]:
    """First point of the first shape of a LabelMe file."""
    try:
        doc = json.loads(path.read_text())
        x, y = doc["shapes"][0]["points"][0][:2]
        point = (float(x), float(y))
    except (OSError, ValueError, KeyError, IndexError, TypeError) as error:
        raise UnreadableFileError(f"LabelMe file {path} has no usable first point: {error}") from error
    if not all(np.isfinite(point)):
        raise UnreadableFileError(f"LabelMe file {path} has a non-finite point {point}")
    return point


def _require_dir(path: Path) -> Path:
    if not path.is_dir():
        raise MissingFolderError(f"missing folder {path}")
    return path


def _images_in(folder: Path) -> list[Path]:
    return sorted(p for p in folder.iterdir() if p.suffix.lower() in IMAGE_SUFFIXES)


def _class_folders(view_dir: Path, classes: ClassLists | None) -> list[tuple[str, str, Path]]:
    """(affordance, tool, folder) for every <aff>/<tool> folder, checked against the class lists."""
    found = [(a.name, t.name, t) for a in sorted(_require_dir(view_dir).iterdir()) if a.is_dir()
             for t in sorted(a.iterdir()) if t.is_dir()]
    if not found:
        raise MissingFolderError(f"no <affordance>/<tool> folders under {view_dir}")
    if classes is not None:
        for affordance, tool, folder in found:
            if affordance not in classes.affordances:
                raise UnknownClassError(f"affordance {affordance!r} of {folder} is not in {classes.affordances}")
            if tool not in classes.tools:
                raise UnknownClassError(f"tool {tool!r} of {folder} is not in {classes.tools}")
    return found


def scan_ego(view_dir: Path, classes: ClassLists | None) -> list[EgoRecord]:
    """Ego records of a view folder, each image paired with the LabelMe file of the same stem."""
    records = []
    for affordance, tool, folder in _class_folders(view_dir, classes):
        images = {p.stem: p for p in _images_in(folder)}
        labels = {p.stem: p for p in folder.glob("*.json")}
        if not images:
            raise MissingFolderError(f"no images in {folder}")
        if images.keys() != labels.keys():
            lonely = sorted(images.keys() - labels.keys())
            orphan = sorted(labels.keys() - images.keys())
            raise PairingError(f"in {folder}: images without LabelMe file {lonely}, "
                               f"LabelMe files without image {orphan}")
        for stem in sorted(images):
            records.append(EgoRecord(images[stem], read_labelme_point(labels[stem]), affordance, tool))
    return records


def discover_classes(root: Path) -> ClassLists:
    """Class lists from the train and test folders of ``root`` (FAH order first)."""
    seen = Path(root) / "Seen"
    pairs = [(a, t) for view in ("trainset/egocentric", "trainset/exocentric", "testset/egocentric")
             if (seen / view).is_dir() for a, t, _ in _class_folders(seen / view, None)]
    if not pairs:
        raise MissingFolderError(f"no FAH class folders under {seen}")
    return ClassLists.from_folders([a for a, _ in pairs], [t for _, t in pairs])


@dataclass(frozen=True)
class TrainItem:
    """One weakly labelled training sample: ego image + prompt, k exo images, class indices."""

    ego_rgb: np.ndarray
    prompt_xy: tuple[float, float]
    exo_rgbs: tuple[np.ndarray, ...]
    affordance_index: int
    tool_index: int
    record: EgoRecord


class TrainSet:
    """``Seen/trainset``: ego samples, each with ``exo_per_ego`` exo images of its affordance/tool.

    Exo images are drawn without replacement (with replacement when the folder holds fewer)
    from a stream seeded by (seed, epoch, index), so an epoch's draw is reproducible.
    """

    def __init__(self, root: Path, classes: ClassLists = ClassLists(), exo_per_ego: int = 3,
                 seed: int = 0) -> None:
        if exo_per_ego < 1:
            raise ValueError(f"exo_per_ego must be >= 1, got {exo_per_ego}")
        base = Path(root) / "Seen" / "trainset"
        self.classes = classes
        self.exo_per_ego = exo_per_ego
        self.seed = seed
        self.records = scan_ego(base / "egocentric", classes)
        exo_dir = _require_dir(base / "exocentric")
        self.exo: dict[str, list[Path]] = {}
        for task in sorted({r.task for r in self.records}):
            record = next(r for r in self.records if r.task == task)
            folder = exo_dir / record.affordance / record.tool
            images = _images_in(_require_dir(folder))
            if not images:
                raise MissingFolderError(f"no exocentric images in {folder}")
            self.exo[task] = images

    def __len__(self) -> int:
        return len(self.records)

    def exo_paths(self, index: int, epoch: int) -> list[Path]:
        """The exo images drawn for sample ``index`` in ``epoch``."""
        pool = self.exo[self.records[index].task]
        rng = np.random.default_rng([self.seed, epoch, index])
        chosen = rng.choice(len(pool), self.exo_per_ego, replace=len(pool) < self.exo_per_ego)
        return [pool[i] for i in chosen]

    def item(self, index: int, epoch: int) -> TrainItem:
        record = self.records[index]
        return TrainItem(read_rgb(record.image), record.prompt_xy,
                         tuple(read_rgb(p) for p in self.exo_paths(index, epoch)),
                         self.classes.affordances.index(record.affordance),
                         self.classes.tools.index(record.tool), record)


@dataclass(frozen=True)
class TestItem:
    """One test sample: ego image + prompt, labels and the GT heatmap (uint8, evaluation only)."""

    ego_rgb: np.ndarray
    prompt_xy: tuple[float, float]
    gt: np.ndarray
    record: EgoRecord


class TestSet:
    """``Seen/testset``: ego samples with their ``GT/<aff>/<tool>/<stem>_heatmap.png``."""

    __test__ = False  # not a pytest class

    def __init__(self, root: Path, classes: ClassLists = ClassLists()) -> None:
        base = Path(root) / "Seen" / "testset"
        self.classes = classes
        self.records = scan_ego(base / "egocentric", classes)
        gt_dir = _require_dir(base / "GT")
        self.gt_paths: list[Path] = []
        missing = []
        for record in self.records:
            path = gt_dir / record.affordance / record.tool / f"{record.stem}_heatmap.png"
            if not path.is_file():
                missing.append(str(path))
            self.gt_paths.append(path)
        if missing:
            raise PairingError(f"{len(missing)} test images have no GT heatmap, e.g. {missing[:3]}")

    def __len__(self) -> int:
        return len(self.records)

    def item(self, index: int) -> TestItem:
        record = self.records[index]
        return TestItem(read_rgb(record.image), record.prompt_xy, read_gray(self.gt_paths[index]), record)
