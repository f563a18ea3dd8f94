"""Mask sources: depth (RANSAC plane removal, component choice, S regions) and SAM
prompted automatically from the depth object with bounded retries (injected predictor)."""
from __future__ import annotations

import numpy as np
import pytest

from mka_perception.errors import NoObjectError
from tabletop_scene import TabletopSceneConfig, render_tabletop
from mka_perception.masks.depth_masks import DepthMaskConfig, DepthMaskSource
from mka_perception.masks.regions import split_along_principal_axis
from mka_perception.masks.sam_masks import (SamMaskConfig, SamMaskSource, SamWeightsError,
                                            load_sam_predictor)

SMALL = TabletopSceneConfig(width=160, height=120, focal_px=150.0)


def iou(a, b):
    return (a & b).sum() / (a | b).sum()


def test_depth_source_finds_the_box_on_a_tilted_table_and_splits_it():
    scene = render_tabletop(SMALL)
    masks = DepthMaskSource(DepthMaskConfig(num_regions=3)).masks(scene.rgb, scene.depth_m,
                                                                  scene.intrinsics)
    assert masks.source == "depth" and iou(masks.object_mask, scene.object_mask) > 0.8
    assert masks.regions.shape == (3, 120, 160)
    assert not (masks.regions.sum(axis=0) > 1).any()
    np.testing.assert_array_equal(masks.regions.any(axis=0), masks.object_mask)
    u, v = map(int, masks.prompt)
    assert masks.object_mask[v, u]


def test_depth_source_picks_by_centre_or_by_nearness():
    scene = render_tabletop(SMALL)
    depth = scene.depth_m.copy()
    depth[5:25, 5:30] -= 0.08                       # a second, nearer blob in the corner
    centre = DepthMaskSource(DepthMaskConfig(selection="center")).object_mask(depth, scene.intrinsics)
    nearest = DepthMaskSource(DepthMaskConfig(selection="nearest")).object_mask(depth, scene.intrinsics)
    assert iou(centre, scene.object_mask) > 0.8
    assert nearest[10:20, 10:25].all() and not nearest[scene.object_mask].any()


def test_empty_table_and_no_depth_are_clear_errors():
    scene = render_tabletop(TabletopSceneConfig(width=160, height=120, focal_px=150.0,
                                                box_size_m=(0.001, 0.001, 0.001)))
    with pytest.raises(NoObjectError, match="no object above the support plane"):
        DepthMaskSource().object_mask(scene.depth_m, scene.intrinsics)
    with pytest.raises(NoObjectError, match="valid depth points"):
        DepthMaskSource().object_mask(np.full((120, 160), np.nan, np.float32), scene.intrinsics)


def test_split_is_along_the_long_axis():
    mask = np.zeros((20, 60), bool)
    mask[8:12, 5:55] = True
    regions = split_along_principal_axis(mask, 2)
    assert regions[0][:, :30].sum() in (0, regions[0].sum())   # bands separate left/right


class FakePredictor:
    """Records prompts; returns masks from a list of answers, one per predict() call."""

    def __init__(self, answers):
        self.answers, self.prompts, self.images = list(answers), [], 0

    def set_image(self, image, image_format="RGB"):
        assert image_format == "RGB" and image.dtype == np.uint8
        self.images += 1

    def predict(self, point_coords, point_labels, box, multimask_output):
        self.prompts.append(tuple(point_coords[0]))
        masks = self.answers.pop(0)
        return masks, np.linspace(0.9, 0.5, len(masks)), None


def test_sam_prompted_from_depth_centroid_keeps_masks_within_area_limits():
    scene = render_tabletop(SMALL)
    full = np.ones((120, 160), bool)
    answer = np.stack([full, scene.object_mask, scene.object_mask & (np.arange(160) < 80)])
    fake = FakePredictor([answer])
    source = SamMaskSource(SamMaskConfig(num_regions=3), DepthMaskSource(), predictor=fake)
    masks = source.masks(scene.rgb, scene.depth_m, scene.intrinsics)
    assert masks.source == "sam" and masks.regions.shape[0] == 2     # full-frame mask skipped
    u, v = map(int, fake.prompts[0])
    assert scene.object_mask[v, u] and fake.images == 1


def test_sam_retries_are_bounded():
    scene = render_tabletop(SMALL)
    useless = np.ones((1, 120, 160), bool)
    fake = FakePredictor([useless] * 10)
    source = SamMaskSource(SamMaskConfig(max_attempts=3), DepthMaskSource(), predictor=fake)
    with pytest.raises(NoObjectError, match="3 prompts"):
        source.masks(scene.rgb, scene.depth_m, scene.intrinsics)
    assert len(fake.prompts) == 3 and len(set(fake.prompts)) == 3


def test_sam_checkpoint_errors(tmp_path):
    with pytest.raises(SamWeightsError, match="does not exist"):
        load_sam_predictor(SamMaskConfig(checkpoint=str(tmp_path / "sam.pth")))
    (tmp_path / "bad.pth").write_bytes(b"not a checkpoint")
    with pytest.raises(SamWeightsError, match="corrupt"):
        load_sam_predictor(SamMaskConfig(checkpoint=str(tmp_path / "bad.pth")))
    with pytest.raises(SamWeightsError, match="model_type"):
        load_sam_predictor(SamMaskConfig(model_type="vit_x"))


def one_at_a_time_ransac(points, threshold, iterations, rng):
    """The plane hypothesis RANSAC keeps, scored one hypothesis at a time (reference)."""
    from mka_perception.masks.depth_masks import refine_plane
    best_count, best = -1, None
    for _ in range(iterations):
        sample = points[rng.choice(len(points), 3, replace=False)]
        normal = np.cross(sample[1] - sample[0], sample[2] - sample[0])
        norm = np.linalg.norm(normal)
        if norm < 1e-12:
            continue
        normal /= norm
        count = int((np.abs(points @ normal - normal @ sample[0]) < threshold).sum())
        if count > best_count:
            best_count, best = count, (normal, -normal @ sample[0])
    normal, offset = best
    return refine_plane(points[np.abs(points @ normal + offset) < threshold])


@pytest.mark.parametrize("block", [1, 7, 8, 200])
def test_batched_ransac_scoring_keeps_the_hypothesis_scored_one_at_a_time(block):
    from mka_perception.masks.depth_masks import fit_plane_ransac
    rng = np.random.default_rng(4)
    table = np.column_stack([rng.uniform(-0.3, 0.3, (2, 1500)).T, 0.7 + rng.normal(0, 0.002, 1500)])
    clutter = rng.uniform((-0.3, -0.3, 0.4), (0.3, 0.3, 0.7), (600, 3))
    points = np.vstack([table, clutter, np.repeat(table[:1], 40, axis=0)])   # + duplicates
    expected = one_at_a_time_ransac(points, 0.008, 60, np.random.default_rng(0))
    normal, offset = fit_plane_ransac(points, 0.008, 60, np.random.default_rng(0), block=block)
    np.testing.assert_array_equal(normal, expected[0])
    assert offset == expected[1]
    points32 = points.astype(np.float32)                 # float32 points, as the mask source
    normal32, offset32 = fit_plane_ransac(points32, 0.008, 60, np.random.default_rng(0), block=block)
    expected32 = one_at_a_time_ransac(points32, 0.008, 60, np.random.default_rng(0))
    np.testing.assert_allclose(normal32, expected32[0], atol=1e-6)
    assert normal32.dtype == np.float64 and abs(offset32 - expected32[1]) < 1e-6


class CountingRng:
    """A numpy Generator that counts the hypotheses drawn from it (one ``choice`` each)."""

    def __init__(self, seed):
        self.rng, self.draws = np.random.default_rng(seed), 0

    def choice(self, *args, **kwargs):
        self.draws += 1
        return self.rng.choice(*args, **kwargs)


def table_with_clutter(inliers, outliers, seed=4):
    rng = np.random.default_rng(seed)
    table = np.column_stack([rng.uniform(-0.3, 0.3, (2, inliers)).T,
                             0.7 + rng.normal(0, 0.002, inliers)])
    return np.vstack([table, rng.uniform((-0.3, -0.3, 0.4), (0.3, 0.3, 0.7), (outliers, 3))])


def test_hypotheses_needed_is_the_adaptive_ransac_bound():
    from mka_perception.masks.depth_masks import hypotheses_needed
    # 50 % inliers, 3-point samples, 99 %: log(0.01) / log(1 - 0.125) = 34.5
    assert hypotheses_needed(0.5, 0.99) == pytest.approx(34.4875, abs=1e-4)
    needed = [hypotheses_needed(ratio, 0.999) for ratio in (0.9, 0.6, 0.3)]
    assert needed == sorted(needed) and len(set(needed)) == 3
    assert hypotheses_needed(0.5, 1.0) == float("inf")
    assert hypotheses_needed(0.0, 0.999) == float("inf")
    assert hypotheses_needed(1.0, 0.999) == 1.0


def test_ransac_stops_once_confident_and_keeps_the_hypothesis_of_the_scored_ones():
    from mka_perception.masks.depth_masks import fit_plane_ransac, hypotheses_needed
    points = table_with_clutter(1800, 200)                    # 90 % inliers: one block is enough
    rng = CountingRng(0)
    normal, offset = fit_plane_ransac(points, 0.008, 150, rng, block=8, confidence=0.999)
    assert hypotheses_needed(0.9, 0.999) < 8 and rng.draws == 8
    expected = one_at_a_time_ransac(points, 0.008, 8, np.random.default_rng(0))
    np.testing.assert_array_equal(normal, expected[0])
    assert offset == expected[1]
    assert abs(normal[2]) > 0.999 and offset == pytest.approx(0.7, abs=1e-3)
    everything = CountingRng(0)
    fit_plane_ransac(points, 0.008, 150, everything, block=8, confidence=1.0)
    assert everything.draws == 150


def test_ransac_draws_more_hypotheses_when_the_plane_holds_fewer_points():
    from mka_perception.masks.depth_masks import fit_plane_ransac
    few, many = CountingRng(0), CountingRng(0)
    fit_plane_ransac(table_with_clutter(1800, 200), 0.008, 150, many, confidence=0.999)
    normal, offset = fit_plane_ransac(table_with_clutter(600, 1400), 0.008, 150, few,
                                      confidence=0.999)
    assert many.draws < few.draws <= 150
    assert abs(normal[2]) > 0.999 and offset == pytest.approx(0.7, abs=1e-3)


@pytest.mark.parametrize("confidence", [0.0, -0.5, 1.5])
def test_ransac_confidence_outside_its_range_is_refused(confidence):
    from mka_perception.masks.depth_masks import DepthMaskConfig, DepthMaskSource
    with pytest.raises(ValueError, match="ransac_confidence"):
        DepthMaskSource(DepthMaskConfig(ransac_confidence=confidence))


def test_refined_plane_is_the_least_squares_plane_with_the_camera_on_its_positive_side():
    from mka_perception.masks.depth_masks import refine_plane
    rng = np.random.default_rng(3)
    xy = rng.uniform(-0.2, 0.2, (400, 2))
    points = np.column_stack([xy, 0.6 + 0.1 * xy[:, 0] + rng.normal(0, 1e-4, 400)])
    normal, offset = refine_plane(points)
    centred = points - points.mean(axis=0)
    expected = np.linalg.svd(centred, full_matrices=False)[2][-1]
    np.testing.assert_allclose(abs(normal @ expected), 1.0, atol=1e-12)
    assert offset > 0 and np.isclose(np.linalg.norm(normal), 1.0)
    assert np.abs(points @ normal + offset).max() < 1e-3
