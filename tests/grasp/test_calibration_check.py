"""Hand-triangle calibration: the shipped file is plausible; bad triangles are refused."""
from __future__ import annotations

import numpy as np
import pytest

from mka_grasp.calibration_check import (TriangleLimits, check_calibration, check_hand_triangle,
                                         load_checked_calibration)
from mka_grasp.errors import CalibrationError
from mka_grasp.triangle import side_lengths
from mka_msgs_py.calibration import HandTriangle, load_calibration


def test_shipped_index_triangle_has_the_authors_measured_distances():
    calibration, triangles = load_checked_calibration("cell_calibration.yaml")
    assert set(triangles) == {"index", "thumb"}
    np.testing.assert_allclose(side_lengths(triangles["index"]), (0.160, 0.160, 0.070),
                               atol=1e-4)
    np.testing.assert_array_equal(triangles["index"], calibration.triangle("index").as_array())


def _triangle(points) -> HandTriangle:
    return HandTriangle(*(np.asarray(p, dtype=float) for p in points))


@pytest.mark.parametrize("points, match", [
    ([[0.0, 0.0, 0.16], [0.0, 0.0, 0.16], [0.0, 0.0, 0.0]], "degenerate"),
    ([[0.0, 0.0, 0.16], [0.0, 0.0, 0.08], [0.0, 0.0, 0.0]], "collinear"),
    ([[0.035, 0.0, 160.0], [-0.035, 0.0, 160.0], [0.0, 0.0, 0.0]], "units"),
    ([[0.005, 0.0, 0.01], [-0.005, 0.0, 0.01], [0.0, 0.0, 0.0]], "degenerate"),
])
def test_implausible_triangles_are_refused(points, match):
    with pytest.raises(CalibrationError, match=match):
        check_hand_triangle("index", _triangle(points))


def test_limits_are_configurable():
    small = _triangle([[0.0075, 0.0, 0.03], [-0.0075, 0.0, 0.03], [0.0, 0.0, 0.0]])
    with pytest.raises(CalibrationError):
        check_hand_triangle("index", small)
    check_hand_triangle("index", small, TriangleLimits(min_side_m=0.005, min_height_m=0.005))


def test_empty_calibration_is_refused():
    calibration = load_calibration("cell_calibration.yaml")
    empty = type(calibration)(**{**calibration.__dict__, "triangles": {}})
    with pytest.raises(CalibrationError, match="no hand triangle"):
        check_calibration(empty)
