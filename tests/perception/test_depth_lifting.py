"""Depth lifting: exact 3D on analytic planes (with and without lens distortion), window
median over holes, a window that grows only as far as it must, NaN/zero/out-of-range depth
flagged with a reason, 16UC1 mm input."""
from __future__ import annotations

import cv2
import numpy as np
import pytest

from mka_msgs_py.camera_info import Intrinsics
from mka_perception.geometry.lifting import (LiftingConfig, check_lens_model, deproject,
                                           lift_keypoints)
from mka_perception.pipeline import depth_image_to_metres

K = np.array([[610.0, 0, 318.2], [0, 605.0, 241.7], [0, 0, 1]])


def plane_depth(intrinsics: Intrinsics, normal, offset) -> np.ndarray:
    """Exact z of the plane n.p = offset along every (undistorted pinhole) pixel ray."""
    cols, rows = np.meshgrid(np.arange(intrinsics.width), np.arange(intrinsics.height))
    rays = np.stack([(cols - intrinsics.cx) / intrinsics.fx, (rows - intrinsics.cy) / intrinsics.fy,
                     np.ones(cols.shape)], axis=-1)
    return (offset / (rays @ np.asarray(normal))).astype(np.float64)


def test_fronto_parallel_plane_exact_with_window_median():
    intrinsics = Intrinsics(640, 480, K)
    depth = np.full((480, 640), 0.8125)
    pixels = np.array([[100, 50], [318, 241], [600, 470]])
    lifted = lift_keypoints(pixels, depth, intrinsics, LiftingConfig(window_px=4))
    expected = np.column_stack([(pixels[:, 0] - K[0, 2]) / K[0, 0] * 0.8125,
                                (pixels[:, 1] - K[1, 2]) / K[1, 1] * 0.8125, np.full(3, 0.8125)])
    assert lifted.all_valid
    np.testing.assert_allclose(lifted.points, expected, atol=1e-9)


def test_tilted_plane_points_lie_on_the_plane_to_1e6():
    intrinsics = Intrinsics(640, 480, K)
    normal = np.array([0.0, 0.4, 1.0]) / np.linalg.norm([0.0, 0.4, 1.0])
    depth = plane_depth(intrinsics, normal, 0.7)
    pixels = np.array([[30, 20], [320, 240], [500, 400], [639, 479]])
    lifted = lift_keypoints(pixels, depth, intrinsics, LiftingConfig(min_window_px=0, window_px=0))
    np.testing.assert_allclose(lifted.points @ normal, 0.7, atol=1e-6)
    np.testing.assert_allclose(lifted.points[:, 2], depth[pixels[:, 1], pixels[:, 0]], atol=1e-12)


@pytest.mark.parametrize("model, coefficients", [
    ("plumb_bob", [-0.12, 0.05, 0.001, -0.0015, -0.01]),
    ("equidistant", [0.05, -0.01, 0.002, -0.0005]),
])
def test_distortion_aware_deprojection_recovers_3d_points(model, coefficients):
    intrinsics = Intrinsics(640, 480, K, model, np.array(coefficients))
    points = np.array([[-0.3, -0.2, 0.9], [0.0, 0.0, 0.6], [0.25, 0.18, 0.75], [0.1, -0.05, 1.2]])
    if model == "equidistant":
        pixels, _ = cv2.fisheye.projectPoints(points[:, None], np.zeros(3), np.zeros(3), K,
                                              intrinsics.distortion)
    else:
        pixels, _ = cv2.projectPoints(points, np.zeros(3), np.zeros(3), K, intrinsics.distortion)
    recovered = deproject(pixels.reshape(-1, 2), points[:, 2], intrinsics)
    np.testing.assert_allclose(recovered, points, atol=1e-6)


def test_holes_nan_zero_and_range_give_invalid_keypoints_with_reasons():
    intrinsics = Intrinsics(64, 48, np.array([[50.0, 0, 32], [0, 50.0, 24], [0, 0, 1]]))
    depth = np.full((48, 64), 0.5)
    depth[0:12, 0:12] = np.nan                      # NaN patch
    depth[30:40, 0:12] = 0.0                        # zero patch (16UC1-style invalid)
    depth[30:40, 50:60] = 9.0                       # beyond max range
    holes = np.random.default_rng(0).random((48, 64)) < 0.5
    depth[12:30, 30:50][holes[12:30, 30:50]] = np.nan   # sparse holes: median still works
    depth = depth_image_to_metres(depth.astype(np.float32))
    pixels = np.array([[5, 5], [5, 35], [55, 35], [40, 20], [70, 20]])
    lifted = lift_keypoints(pixels, depth, intrinsics, LiftingConfig(window_px=2))
    assert lifted.valid.tolist() == [False, False, False, True, False]
    assert "valid depth" in lifted.reasons[0] and "valid depth" in lifted.reasons[2]
    assert "outside" in lifted.reasons[4]
    assert np.isnan(lifted.points[~lifted.valid]).all()
    assert lifted.depth_m[3] == pytest.approx(0.5)


def test_the_window_stays_on_a_small_part_and_grows_only_off_the_object():
    intrinsics = Intrinsics(64, 48, np.array([[50.0, 0, 32], [0, 50.0, 24], [0, 0, 1]]))
    depth = np.full((48, 64), 0.80)
    depth[18:23, 28:33] = 0.75                      # a 5x5-pixel part 5 cm in front
    mask = np.zeros((48, 64), bool)
    mask[10:40, 10:50] = True
    part, off_object = np.array([[30, 20]]), np.array([[51, 20]])   # 2 px right of the mask
    growing = lift_keypoints(part, depth, intrinsics, LiftingConfig(min_window_px=1, window_px=4), mask)
    fixed = lift_keypoints(part, depth, intrinsics, LiftingConfig(min_window_px=4, window_px=4), mask)
    assert growing.depth_m[0] == pytest.approx(0.75) and fixed.depth_m[0] == pytest.approx(0.80)
    reached = lift_keypoints(off_object, depth, intrinsics, LiftingConfig(min_window_px=1, window_px=4), mask)
    assert reached.valid[0] and reached.depth_m[0] == pytest.approx(0.80)
    small = lift_keypoints(off_object, depth, intrinsics, LiftingConfig(min_window_px=1, window_px=1), mask)
    assert not small.valid[0] and "off the object mask" in small.reasons[0]


def test_lifting_windows_must_be_ordered():
    with pytest.raises(ValueError, match="min_window_px"):
        LiftingConfig(min_window_px=3, window_px=2)
    with pytest.raises(ValueError, match="min_window_px"):
        LiftingConfig(min_window_px=-1)


def test_16uc1_millimetres_and_object_mask_restriction():
    intrinsics = Intrinsics(32, 32, np.array([[40.0, 0, 16], [0, 40.0, 16], [0, 0, 1]]))
    depth_mm = np.full((32, 32), 900, np.uint16)
    depth_mm[:, 16:] = 650                          # object on the right half
    mask = np.zeros((32, 32), bool)
    mask[:, 16:] = True
    metres = depth_image_to_metres(depth_mm)
    edge = np.array([[16, 16]])                     # window straddles table and object
    on_object = lift_keypoints(edge, metres, intrinsics, LiftingConfig(window_px=3), mask)
    assert on_object.depth_m[0] == pytest.approx(0.65)
    assert on_object.points[0, 2] == pytest.approx(0.65)
    with pytest.raises(ValueError, match="uint16"):
        depth_image_to_metres(depth_mm.astype(np.int32))
    with pytest.raises(ValueError, match="CameraInfo"):
        lift_keypoints(edge, metres[:, :30], intrinsics)


@pytest.mark.parametrize("model, d, match", [
    ("plumb_bob", [1e3, -1e3, 0, 0, 0], r"scales the image radius by 0.1\d"),  # image in 5 deg
    ("plumb_bob", [50.0, -50.0, 0, 0, 0], "scales the image radius"),
    ("plumb_bob", [-0.5, 0, 0, 0, 0], "not invertible over the image"),         # folds at corners
    ("equidistant", [100.0, 0, 0, 0], "implausible lens model"),
])
def test_implausible_lens_models_are_refused_before_lifting(model, d, match):
    """Distortion [1e3, -1e3, ...] collapsed three keypoints within millimetres; now it
    is refused with the reason."""
    intrinsics = Intrinsics(640, 480, K, model, np.array(d, dtype=float))
    with pytest.raises(ValueError, match=match):
        lift_keypoints(np.array([[100.0, 50.0]]), np.full((480, 640), 0.8), intrinsics)
    with pytest.raises(ValueError, match=match):
        check_lens_model(intrinsics, LiftingConfig())


@pytest.mark.parametrize("model, d", [
    ("plumb_bob", [0.1, -0.2, 0.001, 0.0005, 0.05]),
    ("plumb_bob", [-0.3, 0.1, 0, 0, 0]),
    ("rational_polynomial", [0.1, -0.2, 0, 0, 0.05, 0.01, 0, 0]),
    ("equidistant", [-0.01, 0.04, -0.04, 0.007]),
])
def test_real_lens_models_pass_the_check(model, d):
    check_lens_model(Intrinsics(640, 480, K, model, np.array(d, dtype=float)), LiftingConfig())
