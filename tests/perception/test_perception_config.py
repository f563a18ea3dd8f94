"""config/perception.yaml is in ROS format and names exactly the node's parameters."""
from __future__ import annotations

import dataclasses

from mka_msgs_py.camera_info import CameraInfoLimits
from mka_msgs_py.config import load_yaml
from mka_perception.geometry.far_side import FarSideConfig
from mka_perception.geometry.lifting import LiftingConfig
from mka_perception.geometry.working_volume import WorkingVolume
from mka_perception.masks.depth_masks import DepthMaskConfig
from mka_perception.masks.sam_masks import SamMaskConfig
from mka_perception.pipeline import PredictorConfig


def names(config_type, prefix=""):
    return {prefix + f.name for f in dataclasses.fields(config_type)}


def flatten(mapping, prefix=""):
    for key, value in mapping.items():
        if isinstance(value, dict):
            yield from flatten(value, f"{prefix}{key}.")
        else:
            yield prefix + key, value


def test_yaml_matches_the_declared_parameters_and_defaults():
    import mka_perception.keypoint_node as node_module   # rclpy import is fine here
    params = dict(flatten(load_yaml("perception.yaml")["keypoint_node"]["ros__parameters"]))
    expected = (names(node_module.KeypointNodeConfig) | names(PredictorConfig)
                | names(DepthMaskConfig, "depth_masks.") | names(SamMaskConfig, "sam.")
                | names(LiftingConfig, "lifting.") | names(CameraInfoLimits, "camera_info.")
                | names(WorkingVolume, "working_volume.") | names(FarSideConfig, "far_side."))
    assert set(params) == expected
    for prefix, config in (("", PredictorConfig()), ("depth_masks.", DepthMaskConfig()),
                           ("sam.", SamMaskConfig()), ("lifting.", LiftingConfig()),
                           ("", node_module.KeypointNodeConfig()),
                           ("camera_info.", CameraInfoLimits()),
                           ("working_volume.", WorkingVolume()),
                           ("far_side.", FarSideConfig())):
        for field in dataclasses.fields(config):
            default = getattr(config, field.name)
            default = list(default) if isinstance(default, tuple) else default
            assert params[prefix + field.name] == default, prefix + field.name
