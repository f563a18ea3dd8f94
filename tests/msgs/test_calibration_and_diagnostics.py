"""Cell calibration loading/validation and diagnostics builders."""
from __future__ import annotations

import numpy as np
import pytest
import yaml

from mka_msgs_py.calibration import load_calibration, parse_calibration
from mka_msgs_py.config import load_yaml
from mka_msgs_py.diagnostics import ERROR, make_array, make_status, status_level, status_values


def test_shipped_calibration_loads():
    calibration = load_calibration()
    assert calibration.base_frame == "base_link"
    assert calibration.camera_frame == "camera_color_optical_frame"
    rotation = calibration.base_from_camera[:3, :3]
    np.testing.assert_allclose(rotation @ rotation.T, np.eye(3), atol=1e-9)
    index = calibration.triangle("index").as_array()
    assert np.linalg.norm(index[0] - index[2]) == pytest.approx(0.160, abs=1e-4)
    assert np.linalg.norm(index[0] - index[1]) == pytest.approx(0.070, abs=1e-4)
    with pytest.raises(ValueError, match="no hand triangle for functional finger 'ring'"):
        calibration.triangle("ring")


def _data() -> dict:
    return load_yaml("cell_calibration.yaml")


def test_missing_section():
    data = _data()
    del data["hand_mount"]
    with pytest.raises(ValueError, match="missing the 'hand_mount' section"):
        parse_calibration(data)


def test_bad_point_and_quaternion():
    data = _data()
    data["hand_triangles"]["index"]["little"] = [0.0, 1.0]
    with pytest.raises(ValueError, match="hand_triangles.index.little"):
        parse_calibration(data)
    data = _data()
    data["camera_extrinsic"]["quaternion_xyzw"] = [0, 0, 0, 0.5]
    with pytest.raises(ValueError, match="camera_extrinsic: quaternion"):
        parse_calibration(data)


def test_corrupt_yaml_names_file(tmp_path):
    bad = tmp_path / "bad.yaml"
    bad.write_text("a: [1, 2\n")
    with pytest.raises(ValueError, match="bad.yaml is not valid YAML"):
        load_calibration(str(bad))
    with pytest.raises(FileNotFoundError, match="nope.yaml"):
        load_calibration("nope.yaml")
    listing = tmp_path / "list.yaml"
    listing.write_text(yaml.safe_dump([1, 2]))
    with pytest.raises(ValueError, match="must hold a YAML mapping"):
        load_calibration(str(listing))


def test_diagnostics_builders():
    status = make_status("/grasp_node", ERROR, "degenerate keypoints", {"residual_m": 0.0123456789})
    assert status_level(status) == ERROR
    assert status_values(status) == {"residual_m": "0.0123457"}
    assert make_array([status]).status[0].message == "degenerate keypoints"
    with pytest.raises(ValueError, match="diagnostic level"):
        make_status("x", 7, "bad")


def test_config_from_parameters_matches_node_declaration():
    from dataclasses import dataclass

    from mka_msgs_py.config import config_from_parameters, node_parameters

    @dataclass(frozen=True)
    class Fit:
        max_residual_m: float = 0.02
        axis: tuple = (0.0, 0.0, 1.0)
        name: str = "x"

    params = {"fit": {"max_residual_m": 0.05, "axis": [1.0, 0.0, 0.0]}, "other": 3}
    assert config_from_parameters(Fit, params, "fit") == Fit(0.05, (1.0, 0.0, 0.0), "x")
    assert config_from_parameters(Fit, params, "fit", name="y").name == "y"
    assert config_from_parameters(Fit, params) == Fit()
    grasp = node_parameters("grasp.yaml", "grasp_node")
    assert grasp["calibration_file"] == "cell_calibration.yaml"
    with pytest.raises(ValueError, match="no 'nobody: ros__parameters:' section"):
        node_parameters("grasp.yaml", "nobody")
