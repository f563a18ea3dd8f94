"""Assemble the simulated cell as a MuJoCo model.

World frame = ``base_link`` of the robot (the frame every pose topic uses), so poses
read from the simulation are already base-frame poses. Placement (metres):

- robot: ``base_link`` at the world origin, mounted on the table top (``table_top_z``);
- table: a box whose top face is at ``table_top_z``, centred at ``table_center_xy``;
- tools: free bodies resting on the table top (their frame origin on the table);
- camera: the calibrated colour optical frame ``base_from_camera`` of
  ``config/cell_calibration.yaml`` (REP-103 optical converted to MuJoCo's camera axes),
  with the focal length of :class:`CameraConfig`.
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Mapping

import mujoco
import numpy as np
from mka_msgs_py.calibration import CellCalibration, load_calibration
from mka_msgs_py.contract import BASE_FRAME, FLANGE_FRAME, UR_JOINTS

from .hand import HandGeometry, add_hand
from .spec_tools import mujoco_camera_rotation, quat_wxyz
from .tools import ToolSpec, add_tool, load_tools
from .urdf_arm import ArmActuation, add_urdf_arm

CAMERA_NAME = "color_optical"
PROBE_BODY, PROBE_GEOM = "surface_probe", "surface_probe_geom"
PROBE_RADIUS_M = 1e-4   # the probe sphere's radius (m), added back to measured distances
PROBE_GROUP = 5         # a geom group the renderer does not draw


@dataclass(frozen=True)
class CameraConfig:
    """RealSense-like colour camera (aligned depth shares it).

    width/height: pixels; focal_px: fx = fy in pixels (principal point at the image
    centre, ``(w-1)/2, (h-1)/2``); min_depth_m/max_depth_m: valid depth range, metres
    (outside -> 0 = invalid); depth_noise_at_1m: depth noise std at 1 m, metres, growing
    with z² (0 = exact); hole_fraction: share of depth pixels dropped to 0 at random.
    Defaults: the sensor of config/sim.yaml (its recorder and its closed loop); a frame
    with noise or holes is rendered with a random generator (:class:`~.camera.RgbdRenderer`).
    """

    width: int = 640
    height: int = 480
    focal_px: float = 615.0
    min_depth_m: float = 0.15
    max_depth_m: float = 3.0
    depth_noise_at_1m: float = 0.001
    hole_fraction: float = 0.002

    @property
    def fovy_deg(self) -> float:
        return math.degrees(2.0 * math.atan(self.height / (2.0 * self.focal_px)))


@dataclass(frozen=True)
class SceneConfig:
    """What the cell holds and where (metres, seconds).

    calibration: cell calibration YAML (camera extrinsic, hand mount, hand triangles);
    tools_file: tool spec YAML ("" = packaged); tools: tools to put on the table;
    table_*: table top height, centre and half extents; timestep: physics step, s;
    impratio: friction-to-normal impedance ratio of MuJoCo's elliptic friction cones (>1
    makes held objects creep less under tangential load, as rubber fingertips do).
    """

    calibration: str = "cell_calibration.yaml"
    tools_file: str = ""
    tools: tuple = ("drill",)
    table_top_z: float = 0.0
    table_center_xy: tuple = (0.45, 0.0)
    table_half_xy: tuple = (0.55, 0.6)
    timestep: float = 0.002
    impratio: float = 10.0
    camera: CameraConfig = field(default_factory=CameraConfig)
    arm: ArmActuation = field(default_factory=ArmActuation)
    hand: HandGeometry = field(default_factory=HandGeometry)


@dataclass
class SimScene:
    """A compiled cell: the model plus the names code needs to address its parts."""

    config: SceneConfig
    calibration: CellCalibration
    model: mujoco.MjModel
    tools: Mapping[str, ToolSpec]
    arm_joints: tuple
    hand_actuators: tuple
    xml: str

    @property
    def camera_name(self) -> str:
        return CAMERA_NAME


def _add_environment(spec: mujoco.MjSpec, config: SceneConfig) -> None:
    spec.option.timestep = config.timestep
    spec.option.integrator = mujoco.mjtIntegrator.mjINT_IMPLICITFAST  # stiff servos, damped implicitly
    spec.option.cone = mujoco.mjtCone.mjCONE_ELLIPTIC
    spec.option.impratio = config.impratio
    spec.visual.global_.offwidth = max(config.camera.width, 640)
    spec.visual.global_.offheight = max(config.camera.height, 480)
    spec.visual.headlight.ambient = [0.35, 0.35, 0.35]
    world = spec.worldbody
    world.add_light(name="ceiling", pos=[0.4, 0.0, 2.0], dir=[0, 0, -1], diffuse=[0.6, 0.6, 0.6],
                    castshadow=False)
    half_x, half_y = config.table_half_xy
    world.add_geom(name="table", type=mujoco.mjtGeom.mjGEOM_BOX,
                   pos=[*config.table_center_xy, config.table_top_z - 0.025],
                   size=[half_x, half_y, 0.025], rgba=[0.55, 0.42, 0.3, 1.0],
                   friction=[1.0, 0.02, 0.001])
    world.add_geom(name="floor", type=mujoco.mjtGeom.mjGEOM_PLANE, pos=[0, 0, config.table_top_z - 0.75],
                   size=[3, 3, 0.1], rgba=[0.3, 0.3, 0.32, 1.0])


def add_surface_probe(spec: mujoco.MjSpec) -> None:
    """A tiny sphere on a mocap body that touches nothing and is never drawn: moved to a
    point, :func:`mujoco.mj_geomDistance` against it measures point-to-surface distances
    (:mod:`.surface`)."""
    probe = spec.worldbody.add_body(name=PROBE_BODY, mocap=True)
    probe.add_geom(name=PROBE_GEOM, type=mujoco.mjtGeom.mjGEOM_SPHERE, size=[PROBE_RADIUS_M, 0, 0],
                   contype=0, conaffinity=0, group=PROBE_GROUP, rgba=[0, 0, 0, 0], mass=0.0)


def _add_camera(spec: mujoco.MjSpec, calibration: CellCalibration, camera: CameraConfig) -> None:
    pose = calibration.base_from_camera
    spec.worldbody.add_camera(name=CAMERA_NAME, pos=pose[:3, 3],
                              quat=quat_wxyz(mujoco_camera_rotation(pose)), fovy=camera.fovy_deg)


def build_scene(config: SceneConfig = SceneConfig(), tool_poses: Mapping[str, np.ndarray] | None = None
                ) -> SimScene:
    """Build and compile the cell; ``tool_poses`` (4x4, world) default to a row on the table."""
    from mka_ur5_inspire.arm.robot_model import robot_data_share, ur5_urdf_path

    calibration = load_calibration(config.calibration)
    specs = load_tools(config.tools_file or None)
    unknown = [t for t in config.tools if t not in specs]
    if unknown:
        raise ValueError(f"unknown tools {unknown}; available: {sorted(specs)}")
    spec = mujoco.MjSpec()
    spec.modelname = "mka_cell"
    spec.compiler.degree = False
    _add_environment(spec, config)
    base = np.eye(4)
    base[2, 3] = config.table_top_z
    joints = add_urdf_arm(spec, spec.worldbody, ur5_urdf_path(), robot_data_share(),
                          BASE_FRAME, base, config.arm)
    if tuple(joints) != UR_JOINTS:
        raise ValueError(f"URDF arm joints {joints} differ from {UR_JOINTS}")
    flange = spec.body(FLANGE_FRAME)
    hand_actuators = add_hand(spec, flange, calibration, config.hand)
    for index, name in enumerate(config.tools):
        pose = (tool_poses or {}).get(name)
        if pose is None:
            pose = np.eye(4)
            pose[:3, 3] = [0.5, -0.2 + 0.2 * index, config.table_top_z]
            pose = pose @ specs[name].rest_pose
        add_tool(spec, specs[name], pose)
    add_surface_probe(spec)
    _add_camera(spec, calibration, config.camera)
    model = spec.compile()
    return SimScene(config, calibration, model, {t: specs[t] for t in config.tools},
                    tuple(joints), tuple(hand_actuators), spec.to_xml())
