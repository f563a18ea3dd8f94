"""Launch the MKA cell in a real ROS 2 Jazzy workspace, one process per node.

    # the real cell: RealSense + UR driver + Inspire hand on /dev/ttyUSB0
    ros2 launch mka_bringup cell.launch.py robot_ip:=192.168.1.102
    # the demo on the bundled recording: the MuJoCo cell as robot and hand, shipped checkpoint
    ros2 launch mka_bringup cell.launch.py camera:=bag arm:=mujoco params_file:=cell_demo.yaml

Arguments (``ros2 launch mka_bringup cell.launch.py --show-args``):
  camera            realsense | bag | none
  arm               real (includes ur_robot_driver) | external | fake (fake_arm_node) |
                    mujoco (sim_cell_node: the MuJoCo cell's arm and Modbus hand)
  hand              serial | modbus | sim   (driver_node's hand.transport; empty = YAML)
  params_file       overlay YAML loaded after every node's own file (e.g. cell_demo.yaml)
  bag_path          recording for camera:=bag
  frame_index       camera:=bag: -1 replays the whole recording, k serves frame k alone
  checkpoint        CMKA checkpoint for keypoint_node
  backbone_weights  local DINOv2 weights for keypoint_node
  robot_ip, ur_type for arm:=real
  rviz              true: start RViz with rviz/cell.rviz
  config_dir        folder of the parameter YAML files (default share/mka_bringup/config)

What starts for which arguments is decided by :mod:`mka_bringup.launch_plan` (pure Python,
tested for every combination); this file only turns that plan into launch actions. The
composed runner (``ros2 run mka_bringup cell``) reads the same YAML files.
"""
from __future__ import annotations

import os

from ament_index_python.packages import get_package_share_directory
from launch import LaunchDescription
from launch.actions import DeclareLaunchArgument, IncludeLaunchDescription, OpaqueFunction
from launch.launch_description_sources import PythonLaunchDescriptionSource
from launch.substitutions import LaunchConfiguration
from launch_ros.actions import Node

from mka_bringup.launch_plan import ARMS, CAMERAS, HANDS, UR_TYPES, CellLaunchArgs, plan_cell

SHARE = get_package_share_directory("mka_bringup")
ARGUMENTS = (
    ("camera", "realsense", CAMERAS, "colour + aligned depth source"),
    ("arm", "real", ARMS, "UR5 source: real includes ur_robot_driver, mujoco the MuJoCo cell"),
    ("hand", "", ("",) + HANDS, "driver_node hand.transport (empty: as in the YAML)"),
    ("params_file", "", None, "overlay YAML loaded after each node's own file"),
    ("bag_path", "", None, "rosbag2 folder replayed with camera:=bag"),
    ("frame_index", "", None, "camera:=bag: -1 whole recording, k >= 0 frame k alone (empty: YAML)"),
    ("checkpoint", "", None, "CMKA checkpoint for keypoint_node"),
    ("backbone_weights", "", None, "local DINOv2 weights for keypoint_node"),
    ("robot_ip", "192.168.1.102", None, "UR controller address (arm:=real)"),
    ("ur_type", "ur5", UR_TYPES, "UR model (arm:=real)"),
    ("rviz", "false", ("true", "false"), "start RViz with rviz/cell.rviz"),
    ("config_dir", os.path.join(SHARE, "config"), None, "folder of the parameter YAML files"),
)


def _actions(context):
    value = {name: LaunchConfiguration(name).perform(context) for name, *_ in ARGUMENTS}
    args = CellLaunchArgs(**{**value, "rviz": value["rviz"] == "true"})
    plan = plan_cell(args, os.path.join(SHARE, "rviz", "cell.rviz"))
    actions = []
    for include in plan.includes:
        source = os.path.join(get_package_share_directory(include.package), "launch",
                              include.launch_file)
        actions.append(IncludeLaunchDescription(PythonLaunchDescriptionSource(source),
                                                launch_arguments=include.arguments.items()))
    for spec in plan.nodes:
        parameters = [*spec.parameter_files, *([dict(spec.overrides)] if spec.overrides else [])]
        actions.append(Node(package=spec.package, executable=spec.executable,
                            name=spec.executable, output="screen", parameters=parameters,
                            arguments=list(spec.arguments)))
    return actions


def generate_launch_description() -> LaunchDescription:
    declared = [DeclareLaunchArgument(name, default_value=default, description=text,
                                      **({"choices": list(choices)} if choices else {}))
                for name, default, choices, text in ARGUMENTS]
    return LaunchDescription([*declared, OpaqueFunction(function=_actions)])
