"""cell.launch.py: what it starts for every argument combination, and that it is valid.

:mod:`mka_bringup.launch_plan` decides the nodes, parameter files and includes (pure
Python, tested here for every combination); the launch file translates the plan into
launch actions. Where the real launch library is importable (a Jazzy install) the launch
file itself is evaluated for every combination; this pip environment has no launch wheels,
so that test is skipped with the reason.
"""
from __future__ import annotations

import ast
import itertools
from pathlib import Path

import pytest

from mka_bringup.launch_plan import ARMS, CAMERAS, HANDS, CellLaunchArgs, plan_cell

REPO = Path(__file__).resolve().parents[2]
LAUNCH_FILE = REPO / "src/mka_bringup/launch/cell.launch.py"
CONFIG = str(REPO / "config")
OWN_PACKAGES = ("mka_perception", "mka_grasp", "mka_ur5_inspire")
COMBINATIONS = [(camera, arm, hand, params_file, rviz) for camera, arm, hand, params_file, rviz
                in itertools.product(CAMERAS, ARMS, ("",) + HANDS, ("", "cell_demo.yaml"),
                                     (False, True))
                if arm != "mujoco" or (hand in ("", "modbus") and (camera == "bag" or params_file))]
SIM_HAND = {"hand.transport": "modbus", "hand.host": "127.0.0.1", "hand.tcp_port": 50600}


def _console_scripts(package: str) -> set[str]:
    text = (REPO / "src" / package / "setup.py").read_text()
    return {line.strip().strip('",').split("=")[0].strip() for line in text.splitlines()
            if " = " in line and ":" in line and line.strip().startswith('"')}


def _args(camera, arm, hand, params_file, rviz) -> CellLaunchArgs:
    return CellLaunchArgs(config_dir=CONFIG, camera=camera, arm=arm, hand=hand,
                          params_file=params_file, bag_path="/bags/demo" if camera == "bag" else "",
                          rviz=rviz)


@pytest.mark.parametrize("camera, arm, hand, params_file, rviz", COMBINATIONS)
def test_plan_for_every_argument_combination(camera, arm, hand, params_file, rviz):
    plan = plan_cell(_args(camera, arm, hand, params_file, rviz), "/share/rviz/cell.rviz")
    names = [spec.executable for spec in plan.nodes]
    expected = (["fake_camera_node"] if camera == "bag" else []) + [
        "keypoint_node", "grasp_node", "driver_node"] + (
        ["fake_arm_node"] if arm == "fake" else []) + (
        ["sim_cell_node"] if arm == "mujoco" else []) + (["rviz2"] if rviz else [])
    assert names == expected
    includes = {include.package: include for include in plan.includes}
    assert ("realsense2_camera" in includes) == (camera == "realsense")
    assert ("ur_robot_driver" in includes) == (arm == "real")
    if camera == "realsense":
        assert includes["realsense2_camera"].arguments["align_depth.enable"] == "true"
    for spec in plan.nodes:
        if spec.package in OWN_PACKAGES or spec.package == "mka_sim":
            assert spec.executable in _console_scripts(spec.package)
            own, *overlay = spec.parameter_files
            assert Path(own).is_file() and Path(own).parent == Path(CONFIG)
            assert overlay == ([str(Path(CONFIG) / params_file)] if params_file else [])
    driver = next(spec for spec in plan.nodes if spec.executable == "driver_node")
    assert driver.overrides == (SIM_HAND if arm == "mujoco" else
                                {"hand.transport": hand} if hand else {})
    if arm == "mujoco":
        sim = next(spec for spec in plan.nodes if spec.executable == "sim_cell_node")
        assert sim.overrides == ({"recording": "/bags/demo"} if camera == "bag" else {})
    if camera == "bag":
        assert plan.nodes[0].overrides == {"bag_path": "/bags/demo"}
    if rviz:
        assert plan.nodes[-1].arguments == ("-d", "/share/rviz/cell.rviz")


def test_empty_overrides_change_nothing_and_given_ones_reach_keypoint_node():
    plan = plan_cell(_args("none", "external", "", "", False))
    assert all(not spec.overrides for spec in plan.nodes)
    args = CellLaunchArgs(config_dir=CONFIG, camera="none", arm="external",
                          checkpoint="/ckpt.pt", backbone_weights="/w.pth")
    keypoint = plan_cell(args).nodes[0]
    assert keypoint.overrides == {"checkpoint": "/ckpt.pt", "backbone_weights": "/w.pth"}


def test_frame_index_reaches_fake_camera_node_as_an_integer():
    args = CellLaunchArgs(config_dir=CONFIG, camera="bag", arm="fake", bag_path="/bags/demo",
                          frame_index="2")
    camera = plan_cell(args).nodes[0]
    assert camera.executable == "fake_camera_node"
    assert camera.overrides == {"bag_path": "/bags/demo", "frame_index": 2}


@pytest.mark.parametrize("kwargs, match", [
    ({"camera": "kinect"}, "camera"), ({"arm": "ur10"}, "arm"), ({"hand": "usb"}, "hand"),
    ({"ur_type": "ur3"}, "ur_type"), ({"camera": "bag"}, "bag_path"),
    ({"frame_index": "two"}, "frame_index"), ({"frame_index": "-2"}, "frame_index"),
    ({"arm": "mujoco", "bag_path": "/bags/demo", "hand": "serial"}, "Modbus"),
    ({"arm": "mujoco", "camera": "none"}, "recording"),
])
def test_bad_arguments_are_refused_with_the_argument_named(kwargs, match):
    with pytest.raises(ValueError, match=match):
        CellLaunchArgs(config_dir=CONFIG, **kwargs)


def test_launch_file_compiles_and_uses_no_deprecated_condition():
    source = LAUNCH_FILE.read_text()
    compile(source, str(LAUNCH_FILE), "exec")
    tree = ast.parse(source)
    assert any(isinstance(n, ast.FunctionDef) and n.name == "generate_launch_description"
               for n in tree.body)
    assert "LaunchConfigurationEquals" not in source


def test_rviz_config_shows_the_cell_topics():
    import yaml

    from mka_msgs_py import contract

    rviz = yaml.safe_load((REPO / "src/mka_bringup/rviz/cell.rviz").read_text())
    manager = rviz["Visualization Manager"]
    assert manager["Global Options"]["Fixed Frame"] == contract.BASE_FRAME
    topics = {d["Topic"]["Value"] for d in manager["Displays"] if "Topic" in d}
    assert topics == {contract.MARKERS_TOPIC, contract.GRASP_MARKERS_TOPIC,
                      contract.WRIST_POSE_TOPIC, contract.PREGRASP_POSE_TOPIC,
                      contract.KEYPOINTS_DEBUG_TOPIC, contract.KEYPOINTS_WITH_FAR_SIDE_TOPIC}


def test_launch_file_with_the_real_launch_library():
    launch_ros = pytest.importorskip(
        "launch_ros", reason="the launch library is not installed (this pip environment has "
                             "no launch wheels); evaluated in a Jazzy workspace")
    import launch
    import launch.actions
    from launch.launch_description_sources import PythonLaunchDescriptionSource

    description = PythonLaunchDescriptionSource(str(LAUNCH_FILE)).get_launch_description(
        launch.LaunchContext())
    declared = {a.name for a in description.entities
                if isinstance(a, launch.actions.DeclareLaunchArgument)}
    assert {"camera", "arm", "hand", "params_file", "checkpoint", "backbone_weights"} <= declared
    opaque = [a for a in description.entities if isinstance(a, launch.actions.OpaqueFunction)]
    for camera, arm, hand, params_file, rviz in COMBINATIONS:
        if camera == "realsense" or arm == "real":
            continue  # includes need realsense2_camera / ur_robot_driver installed
        context = launch.LaunchContext()
        context.launch_configurations.update(
            {a.name: a.default_value[0].text for a in description.entities
             if isinstance(a, launch.actions.DeclareLaunchArgument)})
        context.launch_configurations.update(
            camera=camera, arm=arm, hand=hand, params_file=params_file,
            bag_path="/bags/demo", rviz=str(rviz).lower(), config_dir=CONFIG)
        actions = [action for function in opaque for action in function.execute(context)]
        nodes = [a for a in actions if isinstance(a, launch_ros.actions.Node)]
        expected = plan_cell(_args(camera, arm, hand, params_file, rviz), "x").nodes
        assert [n.node_executable for n in nodes] == [s.executable for s in expected]


def test_the_simulated_hand_port_follows_the_overlay_sim_cell_node_loads(tmp_path):
    overlay = tmp_path / "overlay.yaml"
    overlay.write_text("sim_cell_node:\n  ros__parameters:\n    hand_tcp_port: 50700\n")
    args = CellLaunchArgs(config_dir=CONFIG, camera="bag", arm="mujoco", bag_path="/bags/demo",
                          params_file=str(overlay))
    driver = next(spec for spec in plan_cell(args).nodes if spec.executable == "driver_node")
    assert driver.overrides == {**SIM_HAND, "hand.tcp_port": 50700}
    overlay.write_text("sim_cell_node:\n  ros__parameters:\n    hand_tcp_port: 0\n")
    with pytest.raises(ValueError, match="fixed TCP port"):
        plan_cell(args)
