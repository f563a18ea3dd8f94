"""``mka-sim-record``: render randomised tool scenes into a rosbag2 recording + GT sidecar.

Writes colour (rgb8), aligned depth (16UC1 mm), camera_info and joint_states on the
RealSense/UR default topics into an mcap (or sqlite3) rosbag2, metadata ``version=9``,
and ``ground_truth.json`` (tool poses and per-task GT contact keypoints in base_link, the
camera optical frame and pixels) inside the same folder. Deterministic for a seed.

    mka-sim-record --output /tmp/drill_bag --frames 10 --seed 0 --tools drill
"""
from __future__ import annotations

import argparse
import json
import sys
from dataclasses import asdict, dataclass, field, fields, replace
from pathlib import Path
from typing import Sequence

import numpy as np
from mka_msgs_py.config import load_yaml
from mka_msgs_py.contract import (BASE_FRAME, CAMERA_FRAME, CAMERA_INFO_TOPIC, COLOR_TOPIC,
                                  DEPTH_TOPIC, JOINT_STATES_TOPIC, UR_JOINTS)
from mka_msgs_py.poses import invert
from mka_msgs_py.recording import (RecordingWriter, camera_info_message, image_message,
                                      joint_state_message)

from .camera import RgbdRenderer
from .ground_truth import frame_ground_truth
from .physics import CellPhysics
from .placement import PlacementConfig, sample_tool_poses
from .scene import CameraConfig, SceneConfig, build_scene

GROUND_TRUTH_FILE = "ground_truth.json"
CONFIG_SECTION = "mka_sim_record"


@dataclass(frozen=True)
class RecordConfig:
    """One recording.

    frames: number of RGB-D frames; rate_hz: frame rate of the recorded stream;
    seed: RNG seed (placement, noise); start_time_ns: stamp of the first frame (ns since
    the epoch, fixed so a seed reproduces the bag exactly); settle_s: simulated seconds
    the tools fall/settle before each frame; arm_positions: the arm's joints while
    recording (rad, UR_JOINTS order; default: folded behind its base, so the oblique cell
    camera sees only the base, shoulder and upper arm's foot, at the image's edge, clear of
    the tools); storage:
    ``mcap`` or ``sqlite3``; topics and frame ids default to the contract's.
    """

    frames: int = 5
    rate_hz: float = 5.0
    seed: int = 0
    start_time_ns: int = 1_700_000_000_000_000_000
    settle_s: float = 0.3
    arm_positions: tuple = (3.14159, -1.5708, 1.5708, -1.5708, -1.5708, 0.0)
    storage: str = "mcap"
    color_topic: str = COLOR_TOPIC
    depth_topic: str = DEPTH_TOPIC
    info_topic: str = CAMERA_INFO_TOPIC
    joint_states_topic: str = JOINT_STATES_TOPIC
    camera_frame: str = CAMERA_FRAME
    scene: SceneConfig = field(default_factory=SceneConfig)
    placement: PlacementConfig = field(default_factory=PlacementConfig)


def config_from_mapping(values: dict) -> RecordConfig:
    """``RecordConfig`` from a flat parameter mapping (``camera.width``-style nested keys)."""
    nested: dict[str, dict] = {"scene": {}, "camera": {}, "placement": {}}
    top = {}
    for key, value in values.items():
        head, _, rest = key.partition(".")
        value = tuple(value) if isinstance(value, list) else value
        if rest and head in nested:
            nested[head][rest] = value
        else:
            top[key] = value
    known = {f.name for f in fields(RecordConfig)}
    unknown = set(top) - known
    if unknown:
        raise ValueError(f"unknown recorder parameters {sorted(unknown)}; known: {sorted(known)}")
    scene = replace(SceneConfig(), **nested["scene"], camera=replace(CameraConfig(), **nested["camera"]))
    return replace(RecordConfig(), **top, scene=scene,
                   placement=replace(PlacementConfig(), **nested["placement"]))


def load_record_config(name_or_path: str) -> RecordConfig:
    """Read the ``mka_sim_record`` section of a ROS-format parameter YAML."""
    data = load_yaml(name_or_path)
    try:
        values = data[CONFIG_SECTION]["ros__parameters"]
    except KeyError:
        raise ValueError(f"{name_or_path} has no '{CONFIG_SECTION}: ros__parameters:' section") from None
    return config_from_mapping(values)


def record(config: RecordConfig, output: Path) -> dict:
    """Render and write the recording; returns the ground-truth document (also written)."""
    if config.frames < 1 or config.rate_hz <= 0.0:
        raise ValueError(f"need frames >= 1 and rate_hz > 0, got {config.frames}, {config.rate_hz}")
    rng = np.random.default_rng(config.seed)
    scene = build_scene(config.scene)
    physics = CellPhysics(scene)
    renderer = RgbdRenderer(scene)
    intrinsics = renderer.intrinsics
    period_ns = round(1e9 / config.rate_hz)
    frames = []
    try:
        with RecordingWriter(output, storage=config.storage) as writer:
            for index in range(config.frames):
                poses = sample_tool_poses({n: t.rest_pose for n, t in scene.tools.items()},
                                          config.scene.table_top_z,
                                          config.placement, rng)
                physics.set_arm(config.arm_positions)
                physics.open_hand()
                for tool, pose in poses.items():
                    physics.set_tool_pose(tool, pose)
                physics.step(config.settle_s)
                settled = {tool: physics.tool_pose(tool) for tool in poses}
                rgb, depth = renderer.render(physics.data, rng)
                true_depth_m = renderer.true_depth(physics.data)  # noise-free, for visibility
                stamp = config.start_time_ns + index * period_ns
                writer.write(config.color_topic,
                             image_message(rgb, "rgb8", config.camera_frame, stamp), stamp)
                writer.write(config.depth_topic,
                             image_message(depth, "16UC1", config.camera_frame, stamp), stamp)
                writer.write(config.info_topic,
                             camera_info_message(intrinsics, config.camera_frame, stamp), stamp)
                writer.write(config.joint_states_topic,
                             joint_state_message(UR_JOINTS, physics.arm_positions(), stamp,
                                                 physics.arm_velocities()), stamp)
                frames.append({"index": index, "stamp_ns": stamp,
                               "tools": frame_ground_truth(scene.tools, settled,
                                                           scene.calibration, intrinsics,
                                                           true_depth_m)})
    finally:
        renderer.close()
    document = {
        "seed": config.seed, "base_frame": BASE_FRAME, "camera_frame": config.camera_frame,
        "topics": {"color": config.color_topic, "depth": config.depth_topic,
                   "camera_info": config.info_topic, "joint_states": config.joint_states_topic},
        "intrinsics": {"width": intrinsics.width, "height": intrinsics.height,
                       "k": intrinsics.k.tolist()},
        "base_from_camera": scene.calibration.base_from_camera.tolist(),
        "camera_from_base": invert(scene.calibration.base_from_camera).tolist(),
        "config": asdict(config), "frames": frames}
    (output / GROUND_TRUTH_FILE).write_text(json.dumps(document, indent=1))
    return document


def main(argv: Sequence[str] | None = None) -> int:
    parser = argparse.ArgumentParser(prog="mka-sim-record", description=__doc__.split("\n\n")[0])
    parser.add_argument("--output", required=True, type=Path, help="new rosbag2 folder to write")
    parser.add_argument("--config", default="sim.yaml",
                        help="parameter YAML with a mka_sim_record section (name in config/ or path)")
    parser.add_argument("--frames", type=int)
    parser.add_argument("--seed", type=int)
    parser.add_argument("--rate-hz", type=float)
    parser.add_argument("--tools", nargs="+", help="tools on the table, e.g. drill kettle")
    parser.add_argument("--storage", choices=("mcap", "sqlite3"))
    args = parser.parse_args(argv)
    try:
        config = load_record_config(args.config)
        overrides = {k: v for k, v in (("frames", args.frames), ("seed", args.seed),
                                       ("rate_hz", args.rate_hz), ("storage", args.storage))
                     if v is not None}
        config = replace(config, **overrides)
        if args.tools:
            config = replace(config, scene=replace(config.scene, tools=tuple(args.tools)))
        document = record(config, args.output)
    except (ValueError, FileNotFoundError, OSError) as error:
        print(f"mka-sim-record: {error}", file=sys.stderr)
        return 1
    print(json.dumps({"output": str(args.output), "frames": len(document["frames"]),
                      "tools": list(config.scene.tools), "seed": config.seed}))
    return 0


if __name__ == "__main__":
    sys.exit(main())
