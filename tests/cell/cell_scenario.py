"""Builds and runs composed-cell scenarios for the end-to-end test and the benchmark.

The model is untrained (no weights can be downloaded here), so its keypoints are
arbitrary; :func:`graspable_init_seed` picks the first random-init seed whose keypoints
give a plannable grasp for every task, computed with the same core code and parameter
files the nodes use. What the scenarios exercise is the chain, not perception quality.
"""
from __future__ import annotations

import json
import os
import subprocess
from pathlib import Path
from typing import Sequence

import numpy as np
import yaml

from mka_msgs_py.config import config_from_parameters, node_parameters

REPO = Path(__file__).resolve().parents[2]
NODE_FILES = ["perception.yaml", "grasp.yaml", "driver.yaml", "fake_arm.yaml", "fake_camera.yaml",
              "sim.yaml"]


def executable(package: str, name: str) -> str:
    """An installed console script, where ``ros2 run`` finds it."""
    return str(REPO / "install" / package / "lib" / package / name)


def record_scene(path: Path, tools: Sequence[str] = ("drill",), seed: int = 0,
                 frames: int = 1) -> Path:
    """Render a simulated scene (each frame a new placement) into a new rosbag2 folder."""
    subprocess.run([executable("mka_sim", "mka-sim-record"), "--output", str(path),
                    "--frames", str(frames), "--seed", str(seed), "--tools", *tools], check=True,
                   cwd=REPO, env=dict(os.environ), capture_output=True, timeout=300)
    return path


def kgt_planner():
    """mka_grasp's planner configured like grasp_node, with the shipped limits (the grasp
    file's own contact calibration, as the cell runs it)."""
    from mka_sim.cell_config import CellFiles, kgt_planner as configured

    return configured(CellFiles(contact_calibration=""))


def planned_points(kgt, keypoints: np.ndarray, far_side: np.ndarray, task: str) -> np.ndarray:
    """The points grasp_node plans from, with the shipped grasp.yaml's ``far_side`` group."""
    from mka_sim.cell_config import CellFiles, far_side_choice, points_to_plan

    return points_to_plan(kgt, far_side_choice(CellFiles()), keypoints, far_side, task)


def arm_planner():
    """The arm planner configured like driver_node."""
    from mka_ur5_inspire.arm.ik import IkConfig, Ur5Ik
    from mka_ur5_inspire.arm.limits import ArmLimits, WorkspaceBox
    from mka_ur5_inspire.arm.planner import GraspPlanner, PlannerConfig
    from mka_ur5_inspire.arm.robot_model import RobotModelConfig, Ur5Model

    driver = node_parameters("driver.yaml", "driver_node")
    model = Ur5Model(config_from_parameters(RobotModelConfig, driver, "model"))
    limits = config_from_parameters(ArmLimits, driver, "limits")
    return GraspPlanner(model, limits, config_from_parameters(WorkspaceBox, driver, "workspace"),
                        config_from_parameters(PlannerConfig, driver, "planner"),
                        Ur5Ik(model, limits, config_from_parameters(IkConfig, driver, "ik")))


def home_joints() -> np.ndarray:
    return np.array(node_parameters("fake_arm.yaml", "fake_arm_node")["initial_positions"])


def graspable_init_seed(frame, tasks: Sequence[str], seeds: range = range(24)) -> int:
    """First untrained-model seed whose keypoints on ``frame`` plan for every task."""
    from mka_grasp.errors import KeypointError
    from mka_perception.errors import PerceptionError
    from mka_perception.geometry.far_side import FarSideConfig
    from mka_perception.geometry.lifting import LiftingConfig
    from mka_perception.masks.depth_masks import DepthMaskConfig
    from mka_perception.pipeline import KeypointPredictor, PredictorConfig
    from mka_ur5_inspire.arm.ik import IkError
    from mka_ur5_inspire.arm.trajectory_checks import TrajectoryRejected

    perception = node_parameters("perception.yaml", "keypoint_node")
    kgt, arm, home = kgt_planner(), arm_planner(), home_joints()
    for seed in seeds:
        predictor = KeypointPredictor(
            config_from_parameters(PredictorConfig, perception, init_seed=seed),
            depth_masks=config_from_parameters(DepthMaskConfig, perception, "depth_masks"),
            lifting=config_from_parameters(LiftingConfig, perception, "lifting"),
            far_side=config_from_parameters(FarSideConfig, perception, "far_side"))
        try:
            for task in tasks:
                prediction = predictor.predict(frame.rgb, frame.depth_m, frame.intrinsics,
                                               task).require_valid()
                points = planned_points(kgt, prediction.points, prediction.far_points, task)
                plan = kgt.plan(points, "base_link", task)
                arm.plan_grasp(home, plan.pregrasp, plan.wrist)
        except (KeypointError, IkError, PerceptionError, TrajectoryRejected, ValueError):
            continue
        return seed
    raise RuntimeError(f"no init_seed in {seeds} gives a plannable grasp for {list(tasks)}")


def write_cell_config(folder: Path, recording: Path, seed: int, tasks: Sequence[str],
                      enable_motion: bool = True, camera_topics: Sequence[str] | None = None,
                      startup_timeout_s: float = 60.0, world: str = "fake_arm") -> Path:
    """A cell YAML in ``folder`` for ``recording``; outputs go to ``folder/out``; ``world``:
    ``fake_arm`` (fast) or ``mujoco`` (sim_cell_node)."""
    camera: dict = {"bag_path": str(recording)}
    if camera_topics is not None:
        camera["topics"] = list(camera_topics)
    config = {
        "cell": {"ros__parameters": {
            "params_files": NODE_FILES, "tasks": list(tasks), "enable_motion": enable_motion,
            "world": world,
            "task_timeout_s": 90.0, "startup_timeout_s": startup_timeout_s,
            "output_dir": str(folder / "out")}},
        "fake_camera_node": {"ros__parameters": camera},
        "keypoint_node": {"ros__parameters": {"init_seed": seed}},
        # Perception may take seconds on a loaded machine; freshness has its own tests.
        "grasp_node": {"ros__parameters": {"keypoint_timeout_s": 60.0}},
        # Joint states may reach the driver late while perception holds both cores (0.64 s
        # once, beside another suite: the driver disarmed, as it must, and nothing moved);
        # staleness refusals and disarming have their own tests (tests/arm).
        "driver_node": {"ros__parameters": {"backend": "ros_ur_driver",
                                            "hand": {"transport": "sim"},
                                            "sequence": {"state_timeout_s": 5.0},
                                            "ros_ur_driver": {"state_timeout_s": 5.0}}},
    }
    path = folder / "cell.yaml"
    path.write_text(yaml.safe_dump(config))
    return path


def run_cell(folder: Path, recording: Path, seed: int, tasks: Sequence[str],
             enable_motion: bool = True, camera_topics: Sequence[str] | None = None,
             world: str = "fake_arm") -> tuple[list[dict], Path, int, str]:
    """Run the installed ``cell`` on ``recording``; returns (report, output folder,
    exit code, console output); the report is the list of runs of ``report.json``."""
    config_path = write_cell_config(folder, recording, seed, tasks, enable_motion, camera_topics,
                                    world=world)
    done = subprocess.run([executable("mka_bringup", "cell"), "--config", str(config_path)],
                          cwd=REPO, env=dict(os.environ), capture_output=True, text=True,
                          timeout=600)
    (output,) = (folder / "out").iterdir()
    report = json.loads((output / "report.json").read_text())["runs"]
    return report, output, done.returncode, done.stdout + done.stderr
