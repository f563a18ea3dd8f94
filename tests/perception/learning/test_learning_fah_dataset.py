"""The FAH loader on a generated tiny dataset, and each malformed-data error."""
from __future__ import annotations

import shutil

import numpy as np
import pytest

from mka_perception.learning.fah_dataset import (
    ClassLists, MissingFolderError, PairingError, TestSet, TrainSet, UnknownClassError,
    UnreadableFileError, discover_classes)


@pytest.fixture()
def copy_root(tiny_root, tmp_path):
    root = tmp_path / "fah"
    shutil.copytree(tiny_root, root)
    return root


def test_train_items_carry_images_and_labels_only(tiny_root):
    train = TrainSet(tiny_root, exo_per_ego=3, seed=1)
    assert len(train) == 12
    item = train.item(0, epoch=0)
    assert item.ego_rgb.dtype == np.uint8 and item.ego_rgb.shape == (112, 112, 3)
    assert len(item.exo_rgbs) == 3
    assert ClassLists().affordances[item.affordance_index] == item.record.affordance
    assert not any("heatmap" in name or "gt" == name for name in vars(item))
    assert train.exo_paths(2, epoch=4) == train.exo_paths(2, epoch=4)
    assert {p.parent.name for p in train.exo_paths(2, epoch=4)} == {train.records[2].tool}


def test_pairs_by_stem_not_listing_order(copy_root):
    folder = copy_root / "Seen" / "trainset" / "egocentric" / "press" / "drill"
    (folder / "drill_ego_0000.json").rename(folder / "zzz.json")
    (folder / "drill_ego_0000.jpg").rename(folder / "zzz.jpg")
    records = {r.stem: r for r in TrainSet(copy_root).records}
    assert "zzz" in records and records["zzz"].image.name == "zzz.jpg"


def test_test_set_reads_gt(tiny_root):
    test = TestSet(tiny_root)
    item = test.item(len(test) - 1)
    assert item.gt.dtype == np.uint8 and item.gt.max() == 255
    assert discover_classes(tiny_root).affordances == ("hold", "press", "click")


def test_missing_folder(copy_root):
    shutil.rmtree(copy_root / "Seen" / "trainset" / "exocentric" / "hold")
    with pytest.raises(MissingFolderError, match="exocentric/hold/hammer"):
        TrainSet(copy_root)
    with pytest.raises(MissingFolderError, match="missing folder"):
        TrainSet(copy_root / "nowhere")


def test_image_without_json(copy_root):
    (copy_root / "Seen/trainset/egocentric/press/drill/drill_ego_0001.json").unlink()
    with pytest.raises(PairingError, match="drill_ego_0001"):
        TrainSet(copy_root)


def test_json_without_image(copy_root):
    (copy_root / "Seen/testset/egocentric/press/drill/drill_ego_0001.jpg").unlink()
    with pytest.raises(PairingError, match="without image"):
        TestSet(copy_root)


def test_missing_gt(copy_root):
    (copy_root / "Seen/testset/GT/press/drill/drill_ego_0002_heatmap.png").unlink()
    with pytest.raises(PairingError, match="GT heatmap"):
        TestSet(copy_root)


def test_unreadable_files(copy_root):
    folder = copy_root / "Seen/trainset/egocentric/press/drill"
    (folder / "drill_ego_0002.jpg").write_bytes(b"not a jpeg")
    train = TrainSet(copy_root)
    index = next(i for i, r in enumerate(train.records) if r.stem == "drill_ego_0002")
    with pytest.raises(UnreadableFileError, match="drill_ego_0002.jpg"):
        train.item(index, epoch=0)
    (folder / "drill_ego_0003.json").write_text('{"shapes": []}')
    with pytest.raises(UnreadableFileError, match="drill_ego_0003.json"):
        TrainSet(copy_root)


def test_unknown_class(copy_root):
    (copy_root / "Seen/trainset/egocentric/press/drill").rename(copy_root / "Seen/trainset/egocentric/press/teapot")
    with pytest.raises(UnknownClassError, match="teapot"):
        TrainSet(copy_root)
