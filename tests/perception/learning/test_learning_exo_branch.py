"""CAM head, Extract, PartSelect, losses and the prompt-region segmenter."""
from __future__ import annotations

from dataclasses import replace

import numpy as np
import pytest
import torch

from mka_perception.errors import NoObjectError
from mka_perception.learning.exo_branch import (CamHead, ExoConfig, extract_prototypes, occluded_part,
                                                 part_select)
from mka_perception.learning.losses import cosine_loss
from mka_perception.learning.prompt_regions import object_mask, prompt_regions
from .cartoon.render import SceneConfig, ScenePainter
from .cartoon.tool_templates import TEMPLATES


def test_cam_head_shapes():
    cams = CamHead(16, 6)(torch.randn(2, 16, 5, 5))
    assert cams.shape == (2, 6, 5, 5) and CamHead.class_scores(cams).shape == (2, 6)


def _feature_map(codes: np.ndarray) -> torch.Tensor:
    """(C, h, w) map whose location (i, j) holds basis vector codes[i, j]."""
    return torch.nn.functional.one_hot(torch.as_tensor(codes), 4).permute(2, 0, 1).float()


def test_extract_keeps_high_cam_locations_only():
    codes = np.array([[0, 1, 2, 3]] * 4)
    features = _feature_map(codes)[None].repeat(2, 1, 1, 1)
    cam = torch.zeros(2, 4, 4)
    cam[:, :, :3] = 1.0                             # code 3 (last column) below the threshold
    prototypes = extract_prototypes(features, cam, ExoConfig())
    assert prototypes.shape == (3, 4)
    assert torch.allclose(prototypes.norm(dim=-1), torch.ones(3))
    assert prototypes[:, 3].abs().max() < 1e-6     # no prototype from the low-CAM column
    cam[:] = 0.0
    cam[:, 0, 0] = 1.0
    assert extract_prototypes(features, cam, ExoConfig()) is None


def test_part_select_picks_the_prototype_on_the_salient_part():
    codes = np.zeros((4, 4), dtype=int)
    codes[:2, :2] = 1                               # the "object" has code 1
    ego = _feature_map(codes)
    saliency = torch.as_tensor((codes == 1).astype(np.float32))
    prototypes = torch.eye(4)[[0, 1, 2]]
    chosen, iou = part_select(prototypes, ego, saliency, ExoConfig())
    assert torch.equal(chosen, prototypes[1]) and iou[1] == pytest.approx(1.0)
    chosen, _ = part_select(prototypes[[0, 2]], ego, saliency, replace(ExoConfig(), part_threshold=0.9))
    assert chosen is None


def test_occluded_part_is_the_object_part_missing_from_the_exo_images():
    codes = np.zeros((4, 4), dtype=int)
    codes[:2, :2] = 1                               # object: code 1 ...
    codes[:2, 2:] = 2                               # ... and code 2, which the hand hides in exo
    ego = _feature_map(codes)
    saliency = torch.as_tensor((codes > 0).astype(np.float32))
    exo_codes = codes.copy()
    exo_codes[exo_codes == 2] = 3                   # the hand (code 3) covers the code-2 part
    exo = _feature_map(exo_codes)[None].repeat(2, 1, 1, 1)
    f_op = occluded_part(ego, saliency, exo, replace(ExoConfig(), occluded_fraction=0.5))
    assert torch.allclose(f_op, torch.eye(4)[2])
    assert occluded_part(ego, torch.zeros(4, 4), exo, ExoConfig()) is None


def test_exo_config_rejects_unknown_targets():
    with pytest.raises(ValueError, match="target"):
        ExoConfig(target="hand")
    with pytest.raises(ValueError, match="occluded_fraction"):
        ExoConfig(occluded_fraction=0.0)


def test_cosine_loss():
    a = torch.tensor([[1.0, 0.0], [0.0, 1.0]])
    assert cosine_loss(a, a).item() == pytest.approx(0.0)
    assert cosine_loss(a, -a).item() == pytest.approx(2.0)
    assert cosine_loss(a[:0], a[:0]).item() == 0.0
    with pytest.raises(ValueError, match="keypoint_feature_dim"):
        cosine_loss(a, torch.ones(2, 3))


@pytest.mark.parametrize("name", sorted(TEMPLATES))
def test_prompt_segmentation_matches_the_rendered_tool(name):
    painter = ScenePainter(replace(SceneConfig(), size=112))
    template = TEMPLATES[name]
    scene = painter.paint(template, next(iter(template.contacts)), "test", np.random.default_rng(5), False)
    mask = object_mask(scene.rgb, tuple(scene.prompt_xy))
    iou = (mask & scene.tool_mask).sum() / (mask | scene.tool_mask).sum()
    assert iou > 0.7
    regions = prompt_regions(scene.rgb, tuple(scene.prompt_xy))
    assert regions.shape == (3, 112, 112) and not (regions.sum(0) > 1).any()


def test_prompt_outside_image_is_an_error():
    with pytest.raises(NoObjectError, match="outside"):
        object_mask(np.zeros((20, 20, 3), np.uint8), (30.0, 2.0))


def test_prompt_regions_do_not_depend_on_opencvs_global_rng(tiny_root):
    """GrabCut draws from OpenCV's global RNG: without seeding it, the regions of an image
    depended on the images segmented before it in the process (half of the tiny set did),
    and so on how the data was split over training processes."""
    import cv2

    from mka_msgs_py.contract import TOOLS
    from mka_perception.learning.fah_dataset import ClassLists, TrainSet, read_rgb
    from mka_perception.model.cmka import CMKAConfig

    records = TrainSet(str(tiny_root), ClassLists(CMKAConfig().affordances, TOOLS), 3, 0).records
    for record in records:
        rgb, per_state = read_rgb(record.image), []
        for state in (1, 2, 3):
            cv2.setRNGSeed(state)
            per_state.append(prompt_regions(rgb, record.prompt_xy))
        assert all(np.array_equal(per_state[0], other) for other in per_state[1:]), record.image
