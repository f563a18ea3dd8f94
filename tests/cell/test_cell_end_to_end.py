"""The whole cell end to end: the installed ``cell`` executable replays a recording through
fake_camera_node → keypoint_node → grasp_node → driver_node (+ virtual hand) →
fake_arm_node, and its output recording and report are checked stage by stage.

The model is untrained (no weights can be downloaded), so its keypoints are arbitrary.
The test therefore opens the KGT residual bound and, before running the cell, picks the
first random-init seed whose keypoints give a reachable grasp for both tasks — computed
with the same core code and configuration the nodes use. What is under test is the chain:
messages, frames, stamps, KGT consistency, limits, execution and the failure paths.
"""
from __future__ import annotations

import dataclasses
import json
import os
import subprocess
from pathlib import Path

import numpy as np
import pytest
import yaml

from mka_msgs_py.contract import JOINT_TRAJECTORY_TOPIC
from mka_perception.recording import Recording, read_rgbd_frames
from ros_harness import REPO, executable

pytestmark = [pytest.mark.ros, pytest.mark.slow]

TASKS = ("Press Drill", "Hold Drill")
MAX_RESIDUAL_M = 0.5
PLANNED_TOPIC = "/driver_node/planned_trajectory"


def _params(name: str, node: str) -> dict:
    return yaml.safe_load((REPO / "config" / name).read_text())[node]["ros__parameters"]


def _config(cls, params: dict, prefix: str = "", **overrides):
    """A dataclass config filled from a ROS parameter mapping (nested = dotted prefix)."""
    section = params
    for part in filter(None, prefix.split(".")):
        section = section[part]
    values = {}
    for field in dataclasses.fields(cls):
        if field.name in section and not isinstance(section[field.name], dict):
            value = section[field.name]
            values[field.name] = tuple(value) if isinstance(value, list) else value
    return cls(**{**values, **overrides})


def _arm_planner():
    from mka_ur5_inspire.arm.ik import IkConfig, Ur5Ik
    from mka_ur5_inspire.arm.limits import ArmLimits, WorkspaceBox
    from mka_ur5_inspire.arm.planner import GraspPlanner, PlannerConfig
    from mka_ur5_inspire.arm.robot_model import RobotModelConfig, Ur5Model

    driver = _params("driver.yaml", "driver_node")
    model = Ur5Model(_config(RobotModelConfig, driver, "model"))
    limits = _config(ArmLimits, driver, "limits")
    return GraspPlanner(model, limits, _config(WorkspaceBox, driver, "workspace"),
                        _config(PlannerConfig, driver, "planner"),
                        Ur5Ik(model, limits, _config(IkConfig, driver, "ik")))


def _kgt_planner():
    from mka_grasp.fit import FitConfig
    from mka_grasp.planner import GraspPlanner
    from mka_grasp.wrist_target import ApproachConfig

    grasp = _params("grasp.yaml", "grasp_node")
    return GraspPlanner.from_files(grasp["calibration_file"], grasp["gestures_file"],
                                   fit=_config(FitConfig, grasp, "fit",
                                               max_residual_m=MAX_RESIDUAL_M),
                                   approach=_config(ApproachConfig, grasp, "approach"))


def _graspable_seed(frame) -> int:
    """First init_seed whose untrained keypoints give a plannable grasp for every task."""
    from mka_grasp.errors import KeypointError
    from mka_perception.errors import PerceptionError
    from mka_perception.geometry.lifting import LiftingConfig
    from mka_perception.masks.depth_masks import DepthMaskConfig
    from mka_perception.pipeline import KeypointPredictor, PredictorConfig
    from mka_ur5_inspire.arm.ik import IkError
    from mka_ur5_inspire.arm.trajectory_checks import TrajectoryRejected

    perception = _params("perception.yaml", "keypoint_node")
    home = np.array(_params("fake_arm.yaml", "fake_arm_node")["initial_positions"])
    kgt, arm = _kgt_planner(), _arm_planner()
    for seed in range(24):
        predictor = KeypointPredictor(_config(PredictorConfig, perception, init_seed=seed),
                                      depth_masks=_config(DepthMaskConfig, perception,
                                                          "depth_masks"),
                                      lifting=_config(LiftingConfig, perception, "lifting"))
        try:
            for task in TASKS:
                points = predictor.predict(frame.rgb, frame.depth_m, frame.intrinsics,
                                           task).require_valid().points
                plan = kgt.plan(points, "base_link", task)
                arm.plan_grasp(home, plan.pregrasp, plan.wrist)
        except (KeypointError, IkError, PerceptionError, TrajectoryRejected, ValueError):
            continue
        return seed
    pytest.fail("no init_seed in 0..23 gives a plannable grasp for the untrained model")


@pytest.fixture(scope="module")
def recording(tmp_path_factory) -> Path:
    """A one-frame drill scene rendered by the simulator, replayed in a loop."""
    path = tmp_path_factory.mktemp("scene") / "drill"
    subprocess.run([str(executable("mka_ur5_inspire", "mka-sim-record")), "--output", str(path),
                    "--frames", "1", "--seed", "0", "--tools", "drill"], check=True,
                   cwd=REPO, env=dict(os.environ), capture_output=True, timeout=300)
    return path


@pytest.fixture(scope="module")
def seed(recording) -> int:
    return _graspable_seed(next(read_rgbd_frames(recording)))


def _run_cell(tmp_path: Path, recording: Path, seed: int, tasks, enable_motion: bool = True,
              camera_topics=None) -> tuple[list[dict], Path, int, str]:
    camera = {"bag_path": str(recording)}
    if camera_topics is not None:
        camera["topics"] = list(camera_topics)
    config = {
        "cell": {"ros__parameters": {
            "params_files": ["perception.yaml", "grasp.yaml", "driver.yaml", "fake_arm.yaml",
                             "fake_camera.yaml"],
            "tasks": list(tasks), "enable_motion": enable_motion, "task_timeout_s": 90.0,
            "startup_timeout_s": 60.0, "output_dir": str(tmp_path / "out")}},
        "fake_camera_node": {"ros__parameters": camera},
        "keypoint_node": {"ros__parameters": {"init_seed": seed}},
        # Perception may take seconds on a loaded CI machine; freshness has its own tests.
        "grasp_node": {"ros__parameters": {"fit": {"max_residual_m": MAX_RESIDUAL_M},
                                           "keypoint_timeout_s": 60.0}},
        "driver_node": {"ros__parameters": {"backend": "ros_ur_driver",
                                            "hand": {"transport": "sim"}}},
    }
    config_path = tmp_path / "cell.yaml"
    config_path.write_text(yaml.safe_dump(config))
    done = subprocess.run([str(executable("mka_grasp", "cell")), "--config", str(config_path)],
                          cwd=REPO, env=dict(os.environ), capture_output=True, text=True,
                          timeout=400)
    (output,) = (tmp_path / "out").iterdir()
    report = json.loads((output / "report.json").read_text())
    return report, output, done.returncode, done.stdout + done.stderr


def _messages(output: Path, topic: str) -> list:
    recording = Recording(output / "recording")
    with recording:
        if topic not in recording.topics:
            return []
        return [recording.decode(m) for m in recording.messages([topic])]


def _joint_positions(output: Path) -> np.ndarray:
    return np.array([list(m.position) for m in _messages(output, "/joint_states")])


@pytest.fixture(scope="module")
def armed_run(tmp_path_factory, recording, seed):
    return _run_cell(tmp_path_factory.mktemp("armed"), recording, seed,
                     [*TASKS, "Press Banana"])


def test_two_tasks_run_through_every_stage(armed_run):
    report, _, returncode, log = armed_run
    first, second, unknown = report
    for outcome in (first, second):
        assert outcome["success"], (outcome, log[-3000:])
        assert outcome["summary"] == "grasped and lifted"
        assert outcome["driver_phases"] == ["opening_hand", "preshaping_hand",
                                            "approaching_pregrasp", "descending_to_grasp",
                                            "closing_hand", "lifting", "done_holding"]
        points = np.array(outcome["keypoints"])
        assert points.shape == (3, 3) and np.all(np.isfinite(points))
        assert outcome["keypoints_frame"] == "base_link"
        assert outcome["goal_error_rad"] < 0.02
    assert first["hand_command"] != second["hand_command"], "each task has its own gesture"
    assert returncode == 1, "one task (Press Banana) failed, so the cell exits 1"
    assert not unknown["success"] and unknown["summary"] == "perception failed"
    assert "unknown tool 'banana'" in unknown["errors"][0]


def test_poses_are_the_kgt_of_the_published_keypoints(armed_run):
    report, output, _, _ = armed_run
    kgt = _kgt_planner()
    keypoints = _messages(output, "/mka/keypoints")
    wrists = _messages(output, "/mka/grasp/wrist_pose")
    pregrasps = _messages(output, "/mka/grasp/pregrasp_pose")
    assert len(keypoints) == len(wrists) == len(pregrasps) == len(TASKS)
    for task, kp, wrist, pregrasp, outcome in zip(TASKS, keypoints, wrists, pregrasps, report):
        points = np.array([[p.position.x, p.position.y, p.position.z] for p in kp.poses])
        plan = kgt.plan(points, kp.header.frame_id, task)
        for msg, expected in ((wrist, plan.wrist), (pregrasp, plan.pregrasp)):
            assert msg.header.frame_id == "base_link"
            assert (msg.header.stamp.sec, msg.header.stamp.nanosec) == \
                (kp.header.stamp.sec, kp.header.stamp.nanosec)
            p = msg.pose.position
            np.testing.assert_allclose([p.x, p.y, p.z], expected[:3, 3], atol=1e-9)
        np.testing.assert_allclose(outcome["wrist"], plan.wrist, atol=1e-9)
        hand = _messages(output, "/mka/grasp/hand_command")
        assert [list(h.position) for h in hand] == [list(map(float, o["hand_command"]))
                                                     for o in report[:len(TASKS)]]


def test_planned_trajectories_respect_every_limit_and_were_executed(armed_run):
    from mka_ur5_inspire.arm.ros.messages import msg_to_trajectory
    from mka_ur5_inspire.arm.trajectory_checks import check_joint_limits, check_workspace

    _, output, _, _ = armed_run
    arm = _arm_planner()
    planned = _messages(output, PLANNED_TOPIC)
    assert len(planned) == len(TASKS)
    start = dict(zip(planned[0].joint_names,
                     _params("fake_arm.yaml", "fake_arm_node")["initial_positions"]))
    for msg in planned:
        trajectory = msg_to_trajectory(msg, start)
        assert trajectory.times[0] > 0.0 and np.all(np.diff(trajectory.times) > 0.0)
        assert np.allclose(trajectory.velocities[-1], 0.0)
        check_joint_limits(trajectory, arm.limits)
        check_workspace(trajectory, arm.model, arm.workspace)
        start = dict(zip(msg.joint_names, trajectory.final_positions))
    commands = _messages(output, JOINT_TRAJECTORY_TOPIC)
    assert len(commands) == 3 * len(TASKS), "approach, grasp and lift legs of each task"
    measured = _joint_positions(output)
    np.testing.assert_allclose(measured[-1], planned[-1].points[-1].positions, atol=0.02)


def test_disarmed_driver_plans_but_nothing_moves(tmp_path, recording, seed):
    report, output, returncode, log = _run_cell(tmp_path, recording, seed, TASKS[:1],
                                                enable_motion=False)
    (outcome,) = report
    assert outcome["success"] and outcome["summary"].startswith("planned only (disarmed"), log
    assert len(_messages(output, PLANNED_TOPIC)) == 1
    assert _messages(output, JOINT_TRAJECTORY_TOPIC) == []
    measured = _joint_positions(output)
    assert np.ptp(measured, axis=0).max() < 1e-9, "the arm must not move"
    assert returncode == 0


def test_depth_dropout_gives_diagnostics_and_no_motion(tmp_path, recording, seed):
    colour_only = ["/camera/camera/color/image_raw", "/camera/camera/color/camera_info"]
    report, output, returncode, log = _run_cell(tmp_path, recording, seed, TASKS[:1],
                                                camera_topics=colour_only)
    (outcome,) = report
    assert not outcome["success"] and outcome["summary"] == "perception failed", log
    assert "missing depth" in outcome["errors"][0]
    assert _messages(output, "/mka/keypoints") == []
    assert _messages(output, JOINT_TRAJECTORY_TOPIC) == []
    assert returncode == 1
