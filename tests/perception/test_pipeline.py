"""KeypointPredictor end to end on a synthetic RGB-D tabletop scene (tiny model)."""
from __future__ import annotations

from types import SimpleNamespace

import numpy as np
import pytest

from mka_msgs_py.calibration import load_calibration
from mka_msgs_py.contract import CAMERA_FRAME, KEYPOINT_ROLES
from mka_msgs_py.poses import transform_points
from mka_perception.errors import InvalidDepthError, NoObjectError, UnknownTaskError
from mka_perception.geometry.lifting import LiftingConfig
from tabletop_scene import TabletopSceneConfig, render_tabletop
from mka_perception.model.checkpoint import save_checkpoint
from mka_perception.pipeline import KeypointPredictor, PredictorConfig, square_crop
from perception_models import tiny_model

SCENE = render_tabletop(TabletopSceneConfig(width=160, height=120, focal_px=150.0))


@pytest.fixture(scope="module")
def predictor():
    return KeypointPredictor(PredictorConfig(), model=tiny_model(merge_radius_px=2.0))


def test_predict_gives_three_distinct_role_ordered_points_on_the_object(predictor):
    prediction = predictor.predict(SCENE.rgb, SCENE.depth_m, SCENE.intrinsics, "Press Drill")
    assert prediction.ok and prediction.roles == KEYPOINT_ROLES
    assert prediction.task.name == "press_drill" and prediction.frame_id == "base_link"
    pixels = prediction.pixels.astype(int)
    assert len({tuple(p) for p in pixels}) == 3
    assert prediction.masks.object_mask[pixels[:, 1], pixels[:, 0]].all()
    np.testing.assert_allclose(prediction.points_camera[:, 2],
                               SCENE.depth_m[pixels[:, 1], pixels[:, 0]], atol=0.01)
    base_from_camera = load_calibration().base_from_camera
    np.testing.assert_allclose(prediction.points,
                               transform_points(base_from_camera, prediction.points_camera))
    assert set(prediction.timings_s) >= {"masks", "backbone", "hff", "candidates", "selector",
                                         "lifting", "total"}
    assert ((0 < prediction.scores) & (prediction.scores <= 1)).all()


def test_millimetre_depth_camera_frame_output_and_no_crop():
    predictor = KeypointPredictor(PredictorConfig(output_frame=CAMERA_FRAME, crop_to_object=False),
                                  model=tiny_model())
    depth_mm = np.nan_to_num(SCENE.depth_m * 1000).round().astype(np.uint16)
    prediction = predictor.predict(SCENE.rgb, depth_mm, SCENE.intrinsics, "hold_hammer")
    assert prediction.ok and prediction.frame_id == CAMERA_FRAME
    np.testing.assert_array_equal(prediction.points, prediction.points_camera)


def test_unknown_task_no_object_and_bad_input(predictor):
    with pytest.raises(UnknownTaskError, match="did you mean"):
        predictor.predict(SCENE.rgb, SCENE.depth_m, SCENE.intrinsics, "Prss Drill")
    flat = np.full_like(SCENE.depth_m, 0.7)
    with pytest.raises(NoObjectError):
        predictor.predict(SCENE.rgb, flat, SCENE.intrinsics, "press drill")
    with pytest.raises(ValueError, match="aligned"):
        predictor.predict(SCENE.rgb, SCENE.depth_m[:, :100], SCENE.intrinsics, "press drill")
    with pytest.raises(ValueError, match="uint8 RGB"):
        predictor.predict(SCENE.rgb.astype(float), SCENE.depth_m, SCENE.intrinsics, "press drill")
    with pytest.raises(ValueError, match="output_frame"):
        KeypointPredictor(PredictorConfig(output_frame="map"), model=tiny_model())


def test_hole_at_a_keypoint_gives_invalid_prediction_with_reason():
    predictor = KeypointPredictor(PredictorConfig(), lifting=LiftingConfig(min_window_px=0, window_px=0),
                                  model=tiny_model(merge_radius_px=2.0))
    first = predictor.predict(SCENE.rgb, SCENE.depth_m, SCENE.intrinsics, "press drill")
    # the same object masks again: a hole on the RANSAC sampling grid could otherwise move
    # the plane and the regions by a pixel, and with them the candidates
    predictor.mask_source = SimpleNamespace(masks=lambda rgb, depth_m, intrinsics: first.masks)
    depth = SCENE.depth_m.copy()
    u, v = first.pixels[1].astype(int)
    depth[v, u] = np.nan                     # one-pixel hole under the little finger
    again = predictor.predict(SCENE.rgb, depth, SCENE.intrinsics, "press drill")
    np.testing.assert_array_equal(again.pixels, first.pixels)
    assert again.valid.tolist() == [True, False, True] and "valid depth" in again.reasons[1]
    assert np.isnan(again.points[1]).all()
    with pytest.raises(InvalidDepthError, match="little_finger"):
        again.require_valid()


def test_checkpoint_through_the_config_path(tmp_path):
    model = tiny_model()
    path = save_checkpoint(model, tmp_path / "cmka.pt", include_backbone=True)
    loaded = KeypointPredictor(PredictorConfig(checkpoint=str(path)))
    assert loaded.model.config == model.config
    assert loaded.predict(SCENE.rgb, SCENE.depth_m, SCENE.intrinsics, "click flashlight").ok


def test_square_crop_stays_inside_the_image():
    mask = np.zeros((50, 80), bool)
    mask[40:49, 70:79] = True
    x0, y0, x1, y1 = square_crop(mask, 0.5)
    assert x1 - x0 == y1 - y0 and 0 <= x0 and x1 <= 80 and 0 <= y0 and y1 <= 50
    assert mask[y0:y1, x0:x1].sum() == mask.sum()


class CountingMasks:
    """Wraps a mask source and counts the frames it segments."""

    def __init__(self, source):
        self.source, self.calls = source, 0

    def masks(self, rgb, depth_m, intrinsics):
        self.calls += 1
        return self.source.masks(rgb, depth_m, intrinsics)


def test_masks_of_a_frame_already_seen_are_reused():
    predictor = KeypointPredictor(PredictorConfig(), model=tiny_model(merge_radius_px=2.0))
    counting = predictor.mask_source = CountingMasks(predictor.mask_source)
    first = predictor.predict(SCENE.rgb, SCENE.depth_m, SCENE.intrinsics, "press drill")
    again = predictor.predict(SCENE.rgb.copy(), SCENE.depth_m.copy(), SCENE.intrinsics,
                              "hold drill")
    assert counting.calls == 1 and again.masks is first.masks
    changed = SCENE.depth_m.copy()
    changed[0, 0] += 0.001
    predictor.predict(SCENE.rgb, changed, SCENE.intrinsics, "press drill")
    assert counting.calls == 2


def test_a_frame_seen_again_is_recognised_by_its_bytes_holes_and_intrinsics_included():
    predictor = KeypointPredictor(PredictorConfig(), model=tiny_model(merge_radius_px=2.0))
    counting = predictor.mask_source = CountingMasks(predictor.mask_source)
    depth = SCENE.depth_m.copy()
    depth[:3, :3] = np.nan                                    # holes equal themselves
    rgb = SCENE.rgb.copy()
    predictor.predict(rgb, depth, SCENE.intrinsics, "press drill")
    predictor.predict(rgb, depth.copy(), SCENE.intrinsics, "hold drill")
    assert counting.calls == 1
    rgb[0, 0] ^= 1                                            # the caller reuses its buffer
    predictor.predict(rgb, depth, SCENE.intrinsics, "press drill")
    assert counting.calls == 2
    k = SCENE.intrinsics.k.copy()
    k[0, 2] += 0.5
    moved = type(SCENE.intrinsics)(SCENE.intrinsics.width, SCENE.intrinsics.height, k)
    predictor.predict(rgb, depth, moved, "press drill")
    assert counting.calls == 3


@pytest.mark.parametrize("source, masks", [("depth", 2), ("depth", 4), ("sam", 2)])
def test_mask_sources_must_split_into_the_models_region_count(source, masks):
    from mka_perception.masks.depth_masks import DepthMaskConfig
    from mka_perception.masks.sam_masks import SamMaskConfig
    model = tiny_model()                                  # candidates.num_regions = 3
    depth = DepthMaskConfig(num_regions=masks if source == "depth" else 3)
    sam = SamMaskConfig(num_regions=masks if source == "sam" else 3)
    with pytest.raises(ValueError, match=f"{source if source == 'sam' else 'depth_masks'}"
                                         f".num_regions is {masks} .* = 3"):
        KeypointPredictor(PredictorConfig(mask_source=source), depth_masks=depth, sam=sam,
                          model=model, sam_predictor=SimpleNamespace())
    assert KeypointPredictor(PredictorConfig(), depth_masks=DepthMaskConfig(num_regions=3),
                             model=model).mask_source.config.num_regions == 3
