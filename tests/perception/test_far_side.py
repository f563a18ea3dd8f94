"""Far-side points: the width of a mask across its local axis, and on an analytic cylinder
(a tool's barrel seen across) the point where each keypoint's ray leaves the far side."""
from __future__ import annotations

import numpy as np
import pytest

from mka_msgs_py.camera_info import Intrinsics
from mka_perception.geometry.far_side import FarSideConfig, FarSideEstimator, local_width
from mka_perception.geometry.lifting import lift_keypoints

K = np.array([[610.0, 0, 320.0], [0, 610.0, 240.0], [0, 0, 1]])
INTRINSICS = Intrinsics(640, 480, K)


def cylinder(distance_m: float, radius_m: float, tilt_deg: float = 0.0):
    """Depth (front surface, NaN off the part) of a cylinder whose axis lies across the view
    at ``distance_m`` (camera frame: through (0, 0, distance), direction x turned by
    ``tilt_deg`` about the optical axis), and a function giving where a pixel's ray leaves."""
    cols, rows = np.meshgrid(np.arange(640.0), np.arange(480.0))
    rays = np.stack([(cols - K[0, 2]) / K[0, 0], (rows - K[1, 2]) / K[1, 1],
                     np.ones(cols.shape)], axis=-1)
    tilt = np.radians(tilt_deg)
    axis = np.array([np.cos(tilt), np.sin(tilt), 0.0])
    centre = np.array([0.0, 0.0, distance_m])

    def hits(ray):                 # ray parameters t of |(t ray - centre) x axis| = radius
        d = ray - (ray @ axis)[..., None] * axis
        c = -centre - (-centre @ axis) * axis
        a, b, cc = (d * d).sum(-1), 2 * (d * c).sum(-1), c @ c - radius_m ** 2
        disc = b * b - 4 * a * cc
        root = np.sqrt(np.where(disc >= 0, disc, np.nan))
        return (-b - root) / (2 * a), (-b + root) / (2 * a)

    front, _ = hits(rays)
    depth = front * rays[..., 2]
    back = lambda pixel: hits(np.array([(pixel[0] - K[0, 2]) / K[0, 0],
                                        (pixel[1] - K[1, 2]) / K[1, 1], 1.0]))[1] * \
        np.array([(pixel[0] - K[0, 2]) / K[0, 0], (pixel[1] - K[1, 2]) / K[1, 1], 1.0])
    return depth, back


def test_local_width_of_a_band_and_the_offset_from_its_middle():
    mask = np.zeros((100, 100), bool)
    mask[40:61, :] = True                                  # 21 px wide, rows 40..60
    width, offset = local_width(mask, np.array([50.0, 45.0]), FarSideConfig())
    assert (width, offset) == (21, 5.0)                   # 5 px from the middle row 50
    width, offset = local_width(mask, np.array([50.0, 50.0]), FarSideConfig())
    assert (width, offset) == (21, 0.0)
    assert local_width(np.zeros((100, 100), bool), np.array([50.0, 50.0]), FarSideConfig()) is None


@pytest.mark.parametrize("tilt_deg", [0.0, 35.0])
@pytest.mark.parametrize("row_offset_px", [0, 8, -12])
def test_far_side_points_lie_where_the_ray_leaves_a_cylinder(tilt_deg, row_offset_px):
    depth, back = cylinder(0.6, 0.02, tilt_deg)
    mask = np.isfinite(depth)
    tilt = np.radians(tilt_deg)
    pixel = np.array([320.0 - row_offset_px * np.sin(tilt), 240.0 + row_offset_px * np.cos(tilt)])
    lifted = lift_keypoints(pixel[None], np.nan_to_num(depth, nan=0.0), INTRINSICS, mask=mask)
    far = FarSideEstimator(FarSideConfig()).estimate(pixel[None], lifted, INTRINSICS, mask)
    truth = back(pixel)
    assert np.linalg.norm(far[0] - truth) < 0.002, (far[0], truth)
    # the far side lies behind the seen point on its ray, at most the diameter away
    shift = far[0] - lifted.points[0]
    assert 0.0 < np.linalg.norm(shift) <= 0.04 + 0.002
    np.testing.assert_allclose(np.cross(shift, lifted.points[0]), 0.0, atol=1e-9)


def test_no_far_side_point_for_an_invalid_keypoint_too_little_mask_or_when_disabled():
    depth, _ = cylinder(0.6, 0.02)
    mask = np.isfinite(depth)
    depth = np.nan_to_num(depth, nan=0.0)
    pixels = np.array([[320.0, 240.0], [320.0, 20.0]])    # on the part / on empty background
    lifted = lift_keypoints(pixels, depth, INTRINSICS, mask=mask)
    assert lifted.valid.tolist() == [True, False]
    far = FarSideEstimator(FarSideConfig()).estimate(pixels, lifted, INTRINSICS, mask)
    assert np.isfinite(far[0]).all() and np.isnan(far[1]).all()
    sparse = np.zeros_like(mask)
    sparse[240, 320] = True                              # one mask pixel in the window
    assert np.isnan(FarSideEstimator(FarSideConfig()).estimate(
        pixels, lifted, INTRINSICS, sparse)).all()
    disabled = FarSideEstimator(FarSideConfig(enabled=False))
    assert np.isnan(disabled.estimate(pixels, lifted, INTRINSICS, mask)).all()


@pytest.mark.parametrize("field, value", [("window_px", 0), ("min_window_pixels", 1),
                                          ("max_walk_px", 0)])
def test_config_refuses_values_that_measure_nothing(field, value):
    with pytest.raises(ValueError, match="far_side"):
        FarSideConfig(**{field: value})
