"""One source of truth per parameter: every node's shipped YAML section equals the defaults
the node declares — every key, nested groups included, in both directions.

Each node is built as it ships (its YAML loaded) while ``Node.declare_parameter`` is
watched, so the defaults compared are exactly those the code passes to ROS, whatever
dataclass or call declares them. A key in the YAML that the node never declares would be
ignored silently by rclpy; a declared key missing from the YAML is a default nobody can
see; a different value means code and YAML drift.
"""
from __future__ import annotations

import math
from pathlib import Path
from typing import Any

import pytest
import rclpy
from rclpy.node import Node

REPO = Path(__file__).resolve().parents[2]
CONFIG = REPO / "config"
RCLPY_OWN = {"use_sim_time", "start_type_description_service"}


def _nodes() -> list[tuple[str, str, str, list[dict]]]:
    """(node name, "module:Class", YAML file, one parameter-override set per build).

    A node built several times (the driver once per arm backend that has a YAML section:
    it declares only the active backend's group) is compared on the union of what it
    declared. Overrides only let a node start here (a bag to replay, the virtual hand).
    """
    return [
        ("keypoint_node", "mka_perception.keypoint_node:KeypointNode", "perception.yaml", [{}]),
        ("fake_camera_node", "mka_perception.fake_camera_node:FakeCameraNode", "fake_camera.yaml",
         [{"bag_path": str(REPO / "tests/fixtures/recordings/demo")}]),
        ("grasp_node", "mka_grasp.grasp_node:GraspNode", "grasp.yaml", [{}]),
        ("driver_node", "mka_ur5_inspire.driver_node:DriverNode", "driver.yaml",
         [{"hand.transport": "sim"}, {"hand.transport": "sim", "backend": "rtde"}]),
        ("fake_arm_node", "mka_ur5_inspire.fake_arm_node:FakeArmNode", "fake_arm.yaml", [{}]),
        ("sim_cell_node", "mka_sim.sim_cell_node:SimCellNode", "sim.yaml",
         [{"recording": str(REPO / "tests/fixtures/recordings/demo"), "hand_tcp_port": 0}]),
        ("hand_node", "mka_ur5_inspire.hand_node:HandNode", "hand.yaml", [{"transport": "sim"}]),
        ("cell", "mka_bringup.cell:CellSupervisor", "cell.yaml", [{}]),
    ]


def flatten(section: dict, prefix: str = "") -> dict[str, Any]:
    """``{"a": {"b": 1}}`` -> ``{"a.b": 1}`` (ROS parameter names of nested YAML groups)."""
    out = {}
    for key, value in section.items():
        name = f"{prefix}{key}"
        if isinstance(value, dict):
            out.update(flatten(value, f"{name}."))
        else:
            out[name] = value
    return out


def same_value(a: Any, b: Any) -> bool:
    if isinstance(a, (list, tuple)) and isinstance(b, (list, tuple)):
        return len(a) == len(b) and all(same_value(x, y) for x, y in zip(a, b))
    if isinstance(a, bool) or isinstance(b, bool):
        return a is b
    if isinstance(a, (int, float)) and isinstance(b, (int, float)):
        return math.isclose(float(a), float(b), rel_tol=1e-12, abs_tol=1e-12)
    return a == b


def drift(declared: dict[str, Any], shipped: dict[str, Any]) -> list[str]:
    """Human-readable differences between declared defaults and the shipped YAML values."""
    problems = [f"{k}: in the YAML, never declared by the node" for k in sorted(set(shipped) - set(declared))]
    problems += [f"{k}: declared (default {declared[k]!r}), missing from the YAML"
                 for k in sorted(set(declared) - set(shipped))]
    problems += [f"{k}: code default {declared[k]!r} != YAML {shipped[k]!r}"
                 for k in sorted(set(declared) & set(shipped))
                 if not same_value(declared[k], shipped[k])]
    return problems


def test_drift_names_every_kind_of_difference():
    assert drift({"a": 1.0, "b.c": [1, 2], "d": True}, {"a": 1, "b.c": [1.0, 2.0], "d": True}) == []
    assert drift({"a": 1.0, "only_code": 2}, {"a": 3.0, "only_yaml": 4}) == [
        "only_yaml: in the YAML, never declared by the node",
        "only_code: declared (default 2), missing from the YAML",
        "a: code default 1.0 != YAML 3.0"]


@pytest.mark.ros
@pytest.mark.parametrize("node_name, target, yaml_file, builds", _nodes(),
                         ids=[n[0] for n in _nodes()])
def test_node_defaults_equal_the_shipped_yaml(node_name, target, yaml_file, builds,
                                              monkeypatch):
    import importlib

    import yaml
    from rclpy.parameter import Parameter

    shipped = flatten(yaml.safe_load((CONFIG / yaml_file).read_text())[node_name]["ros__parameters"])
    declared: dict[str, Any] = {}
    original = Node.declare_parameter

    def watching(self, name, value=None, *args, **kwargs):
        if self.get_name() == node_name and name not in RCLPY_OWN:
            declared[name] = value
        return original(self, name, value, *args, **kwargs)

    monkeypatch.setattr(Node, "declare_parameter", watching)
    module_name, class_name = target.split(":")
    cls = getattr(importlib.import_module(module_name), class_name)
    for overrides in builds:
        context = rclpy.Context()
        rclpy.init(args=["--ros-args", "--params-file", str(CONFIG / yaml_file)], context=context)
        node = None
        try:
            node = cls(context=context, parameter_overrides=[Parameter(k, value=v)
                                                             for k, v in overrides.items()])
        finally:
            if node is not None:
                node.destroy_node()
            rclpy.try_shutdown(context=context)
    assert drift(declared, shipped) == []
