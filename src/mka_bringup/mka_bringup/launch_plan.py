"""What ``cell.launch.py`` starts, for given launch arguments — pure Python, no ``launch``.

The launch file resolves its arguments and hands them to :func:`plan_cell`, which returns
the nodes (package, executable, parameter files in load order, parameter overrides) and
the included launch files of the real drivers. Keeping the decision here makes every
argument combination testable without the launch library, and the launch file a thin
translation into ``launch_ros`` actions.

Parameter files load in this order, later files winning: the node's own YAML from
``config_dir``, then ``params_file`` (an overlay such as ``cell_demo.yaml``, if given),
then the overrides from the command line (``bag_path``, ``frame_index``, ``checkpoint``,
``backbone_weights``, ``hand``) — an argument left empty changes nothing.

``arm:=mujoco`` starts sim_cell_node (the MuJoCo cell, placed as the recording ``bag_path``
was) instead of a UR driver, and points driver_node's hand at its Modbus port
(``hand_tcp_port`` of ``sim.yaml``, or of ``params_file`` when it sets one).
"""
from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path
from typing import Mapping, Sequence

import yaml

CAMERAS = ("realsense", "bag", "none")
ARMS = ("real", "external", "fake", "mujoco")
SIM_FILE, SIM_NODE, LOOPBACK = "sim.yaml", "sim_cell_node", "127.0.0.1"
HANDS = ("serial", "modbus", "sim")
UR_TYPES = ("ur5", "ur5e")


@dataclass(frozen=True)
class CellLaunchArgs:
    """The launch arguments, as strings resolved by the launch file.

    camera: ``realsense`` (includes realsense2_camera's rs_launch.py, aligned depth) |
        ``bag`` (fake_camera_node replays ``bag_path``) | ``none`` (camera started elsewhere).
    arm: ``real`` (includes ur_robot_driver's ur_control.launch.py for ``robot_ip``) |
        ``external`` (the UR driver runs elsewhere) | ``fake`` (fake_arm_node) | ``mujoco``
        (sim_cell_node: arm and hand of the MuJoCo cell; the hand over Modbus).
    hand: the Inspire transport of driver_node (``serial`` | ``modbus`` | ``sim``); empty =
        as in the parameter files (``arm:=mujoco``: modbus to the simulated cell).
    config_dir: folder holding the parameter YAML files.
    params_file: overlay YAML loaded after each node's own file (a name in ``config_dir``
        or a path); empty = none.
    bag_path / checkpoint / backbone_weights: keypoint_node and fake_camera_node overrides.
    frame_index: fake_camera_node's ``frame_index`` (an integer: -1 replays the whole
        recording, k >= 0 serves recorded frame k alone); empty = as in the parameter files.
    robot_ip / ur_type: for ``arm:=real``.
    rviz: start RViz with ``rviz/cell.rviz``.
    """

    config_dir: str
    camera: str = "realsense"
    arm: str = "real"
    hand: str = ""
    params_file: str = ""
    bag_path: str = ""
    frame_index: str = ""
    checkpoint: str = ""
    backbone_weights: str = ""
    robot_ip: str = "192.168.1.102"
    ur_type: str = "ur5"
    rviz: bool = False

    def __post_init__(self) -> None:
        for name, allowed in (("camera", CAMERAS), ("arm", ARMS), ("ur_type", UR_TYPES)):
            if getattr(self, name) not in allowed:
                raise ValueError(f"{name}:={getattr(self, name)!r} is not one of {allowed}")
        if self.hand and self.hand not in HANDS:
            raise ValueError(f"hand:={self.hand!r} is not one of {HANDS} (or empty)")
        if self.frame_index and not _is_frame_index(self.frame_index):
            raise ValueError(f"frame_index:={self.frame_index!r} is not an integer >= -1 (or empty)")
        if self.camera == "bag" and not self.bag_path and not self.params_file:
            raise ValueError("camera:=bag needs bag_path:=<rosbag2 folder> (or a params_file "
                             "that sets fake_camera_node.bag_path)")
        if self.arm == "mujoco" and self.hand not in ("", "modbus"):
            raise ValueError(f"arm:=mujoco serves the hand over Modbus: hand:={self.hand!r} "
                             f"cannot reach it (leave hand empty)")
        if self.arm == "mujoco" and not self.bag_path and not self.params_file:
            raise ValueError("arm:=mujoco needs bag_path:=<mka-sim-record recording> (its "
                             "placements), or a params_file that sets sim_cell_node.recording")


@dataclass(frozen=True)
class NodeSpec:
    """One node to start: ``parameters`` are YAML paths (load order) then ``overrides``."""

    package: str
    executable: str
    parameter_files: tuple[str, ...]
    overrides: Mapping[str, object] = field(default_factory=dict)
    arguments: tuple[str, ...] = ()


@dataclass(frozen=True)
class IncludeSpec:
    """Another package's launch file (``<share>/launch/<file>``) with its arguments."""

    package: str
    launch_file: str
    arguments: Mapping[str, str]


@dataclass(frozen=True)
class CellPlan:
    nodes: tuple[NodeSpec, ...]
    includes: tuple[IncludeSpec, ...]


def _config_path(config_dir: str, name: str) -> str:
    path = Path(name)
    return str(path if path.is_absolute() or name.startswith((".", "~")) else Path(config_dir) / name)


def _non_empty(**values: str) -> dict[str, str]:
    return {key: value for key, value in values.items() if value}


def _is_frame_index(text: str) -> bool:
    try:
        return int(text) >= -1
    except ValueError:
        return False


def sim_hand_port(sim_files: Sequence[str]) -> int:
    """sim_cell_node's ``hand_tcp_port`` as the node loads it from ``sim_files`` (its own
    YAML, then the overlay: a later file wins) — the port driver_node's hand must use: a
    launch runs the nodes in separate processes, so the port is fixed there."""
    port = None
    for path in sim_files:
        section = (yaml.safe_load(Path(path).read_text()) or {}).get(SIM_NODE) or {}
        port = (section.get("ros__parameters") or {}).get("hand_tcp_port", port)
    if not isinstance(port, int) or not 0 < port < 65536:
        raise ValueError(f"{', '.join(sim_files)}: {SIM_NODE}.hand_tcp_port must be a fixed "
                         f"TCP port for a launch, got {port!r}")
    return port


def plan_cell(args: CellLaunchArgs, rviz_config: str = "") -> CellPlan:
    """The nodes and includes for ``args`` (see the module docstring for the load order)."""
    def files(own: str) -> tuple[str, ...]:
        overlay = (_config_path(args.config_dir, args.params_file),) if args.params_file else ()
        return (_config_path(args.config_dir, own), *overlay)

    hand = {"hand.transport": args.hand} if args.hand else {}
    if args.arm == "mujoco":
        hand = {"hand.transport": "modbus", "hand.host": LOOPBACK,
                "hand.tcp_port": sim_hand_port(files(SIM_FILE))}
    nodes = [
        NodeSpec("mka_perception", "keypoint_node", files("perception.yaml"),
                 _non_empty(checkpoint=args.checkpoint, backbone_weights=args.backbone_weights)),
        NodeSpec("mka_grasp", "grasp_node", files("grasp.yaml")),
        NodeSpec("mka_ur5_inspire", "driver_node", files("driver.yaml"), hand),
    ]
    includes = []
    if args.camera == "bag":
        camera = _non_empty(bag_path=args.bag_path)
        if args.frame_index:
            camera["frame_index"] = int(args.frame_index)
        nodes.insert(0, NodeSpec("mka_perception", "fake_camera_node", files("fake_camera.yaml"),
                                 camera))
    elif args.camera == "realsense":
        includes.append(IncludeSpec("realsense2_camera", "rs_launch.py",
                                    {"align_depth.enable": "true", "enable_sync": "true"}))
    if args.arm == "fake":
        nodes.append(NodeSpec("mka_ur5_inspire", "fake_arm_node", files("fake_arm.yaml")))
    elif args.arm == "mujoco":
        nodes.append(NodeSpec("mka_sim", SIM_NODE, files(SIM_FILE),
                              {"recording": args.bag_path} if args.bag_path else {}))
    elif args.arm == "real":
        includes.append(IncludeSpec("ur_robot_driver", "ur_control.launch.py",
                                    {"ur_type": args.ur_type, "robot_ip": args.robot_ip,
                                     "launch_rviz": "false"}))
    if args.rviz:
        nodes.append(NodeSpec("rviz2", "rviz2", (), {}, ("-d", rviz_config)))
    return CellPlan(tuple(nodes), tuple(includes))
