"""The whole cell end to end: the installed ``cell`` executable replays a recording through
fake_camera_node → keypoint_node → grasp_node → driver_node (+ virtual hand) →
fake_arm_node, and its output recording and report are checked stage by stage.

The model is untrained, so the scenario (``cell_scenario.py``) picks, under the shipped KGT
limits, a random-init seed whose keypoints give a plausible, reachable grasp. What is under
test is the chain: messages, frames, stamps, KGT consistency, limits, execution and the
failure paths, and the loop that runs every task on every recorded frame (placement) in
turn, each on the keypoints of its own frame.
"""
from __future__ import annotations

import os
import queue
import signal
import subprocess
import threading
import time
from pathlib import Path

import numpy as np
import pytest

from cell_scenario import REPO, arm_planner, executable, graspable_init_seed, home_joints, \
    kgt_planner, planned_points, record_scene, run_cell, write_cell_config
from mka_msgs_py.poses import pose_array_to_keypoints, pose_array_to_keypoints_with_far_side
from mka_msgs_py.recording import Recording, read_rgbd_frames

pytestmark = [pytest.mark.ros, pytest.mark.slow]

TASKS = ("Press Drill", "Hold Drill")
PLANNED_TOPIC = "/driver_node/planned_trajectory"


@pytest.fixture(scope="module")
def recording(tmp_path_factory) -> Path:
    """A one-frame drill scene rendered by the simulator, replayed in a loop."""
    return record_scene(tmp_path_factory.mktemp("scene") / "drill")


@pytest.fixture(scope="module")
def seed(recording) -> int:
    return graspable_init_seed(next(read_rgbd_frames(recording)), TASKS)


def _messages(output: Path, topic: str) -> list:
    recording = Recording(output / "recording")
    with recording:
        if topic not in recording.topics:
            return []
        return [recording.decode(m) for m in recording.messages([topic])]


def _arm_goals(output: Path, text: str) -> set[str]:
    """Ids of the FollowJointTrajectory goals fake_arm_node reported with ``text``."""
    return {value.value for array in _messages(output, "/diagnostics") for status in array.status
            if "fake_arm_node" in status.name and status.message.startswith(text)
            for value in status.values if value.key == "goal"}


def _joint_positions(output: Path) -> np.ndarray:
    return np.array([list(m.position) for m in _messages(output, "/joint_states")])


@pytest.fixture(scope="module")
def armed_run(tmp_path_factory, recording, seed):
    return run_cell(tmp_path_factory.mktemp("armed"), recording, seed,
                     [*TASKS, "Press Banana"])


def test_two_tasks_run_through_every_stage(armed_run):
    report, _, returncode, log = armed_run
    first, second, unknown = report
    for outcome in (first, second):
        assert outcome["success"], (outcome, log[-3000:])
        assert outcome["summary"] == "sequence completed: hand closed, arm lifted"
        assert outcome["driver_phases"] == ["opening_hand", "preshaping_hand",
                                            "approaching_pregrasp", "descending_to_grasp",
                                            "closing_hand", "lifting", "done_holding"]
        points = np.array(outcome["keypoints"])
        assert points.shape == (3, 3) and np.all(np.isfinite(points))
        assert outcome["keypoints_frame"] == "base_link"
        assert outcome["goal_error_rad"] < 0.02
    assert first["hand_command"] != second["hand_command"], "each task has its own gesture"
    assert [outcome["frame"] for outcome in report] == [0, 0, 0], "one recorded frame"
    assert returncode == 1, "one task (Press Banana) failed, so the cell exits 1"
    assert not unknown["success"] and unknown["summary"] == "perception failed"
    assert "unknown tool 'banana'" in unknown["errors"][0]


def test_poses_are_the_kgt_of_the_published_keypoints(armed_run):
    report, output, _, _ = armed_run
    kgt = kgt_planner()
    keypoints = _messages(output, "/mka/keypoints")
    with_far_side = _messages(output, "/mka/keypoints/with_far_side")
    wrists = _messages(output, "/mka/grasp/wrist_pose")
    pregrasps = _messages(output, "/mka/grasp/pregrasp_pose")
    assert len(keypoints) == len(with_far_side) == len(wrists) == len(pregrasps) == len(TASKS)
    for task, kp, both, wrist, pregrasp, outcome in zip(TASKS, keypoints, with_far_side, wrists,
                                                         pregrasps, report):
        assert both.header == kp.header
        near, far = pose_array_to_keypoints_with_far_side(both)
        np.testing.assert_array_equal(near, pose_array_to_keypoints(kp))
        plan = kgt.plan(planned_points(kgt, near, far, task), kp.header.frame_id, task)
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
    arm = arm_planner()
    planned = _messages(output, PLANNED_TOPIC)
    assert len(planned) == len(TASKS)
    start = dict(zip(planned[0].joint_names, home_joints()))
    for msg in planned:
        trajectory = msg_to_trajectory(msg, start)
        assert trajectory.times[0] > 0.0 and np.all(np.diff(trajectory.times) > 0.0)
        assert np.allclose(trajectory.velocities[-1], 0.0)
        check_joint_limits(trajectory, arm.limits)
        check_workspace(trajectory, arm.model, arm.workspace)
        start = dict(zip(msg.joint_names, trajectory.final_positions))
    accepted = _arm_goals(output, "goal accepted")
    assert len(accepted) == 3 * len(TASKS), "approach, grasp and lift legs of each task"
    assert _arm_goals(output, "goal succeeded") == accepted, "every leg ended SUCCESSFUL"
    np.testing.assert_allclose(_joint_positions(output)[-1], planned[-1].points[-1].positions,
                               atol=1e-6)


def test_disarmed_driver_plans_but_nothing_moves(tmp_path, recording, seed):
    report, output, returncode, log = run_cell(tmp_path, recording, seed, TASKS[:1],
                                                enable_motion=False)
    (outcome,) = report
    assert outcome["success"] and outcome["summary"].startswith("planned only (disarmed"), log
    assert len(_messages(output, PLANNED_TOPIC)) == 1
    assert _arm_goals(output, "goal accepted") == set()
    measured = _joint_positions(output)
    assert np.ptp(measured, axis=0).max() < 1e-9, "the arm must not move"
    assert returncode == 0


def test_the_mujoco_world_runs_the_grasp_in_physics_and_judges_its_hold(tmp_path, recording,
                                                                         seed):
    """cell.world mujoco: sim_cell_node executes the driver's goals in physics, its hand
    answers driver_node over Modbus, and a run that moved gets the simulated cell's
    judgement of the hold in the report."""
    report, output, returncode, log = run_cell(tmp_path, recording, seed, TASKS[:1],
                                                world="mujoco")
    (outcome,) = report
    assert outcome["result"] in ("completed", "missed"), log
    judgement = outcome["judgement"]
    assert set(judgement) >= {"lifted", "held", "pressed", "fgs", "reason"}, log
    assert all(isinstance(judgement[key], bool) for key in ("lifted", "held", "pressed", "fgs"))
    statuses = [status for array in _messages(output, "/diagnostics") for status in array.status
                if "sim_cell_node" in status.name]
    assert any(s.message.startswith("goal accepted") for s in statuses), "goals ran in physics"
    assert any(s.message.startswith("judged press_drill") for s in statuses)
    driver = [status for array in _messages(output, "/diagnostics") for status in array.status
              if "driver_node" in status.name]
    assert not any("hand not ready" in s.message for s in driver[-5:]), "the Modbus hand answered"
    assert returncode == 0, log
    assert "lifted" in (output / "report.txt").read_text()


def test_depth_dropout_sends_no_task_and_nothing_moves(tmp_path, recording, seed):
    """Without depth keypoint_node never holds a complete frame, so the cell never sends
    the task: the run fails with that reason."""
    colour_only = ["/camera/camera/color/image_raw", "/camera/camera/color/camera_info"]
    report, output, returncode, log = run_cell(tmp_path, recording, seed, TASKS[:1],
                                                camera_topics=colour_only)
    (outcome,) = report
    assert outcome["result"] == "failed" and outcome["summary"] == "not sent", log
    assert "keypoint_node held no complete colour/depth/camera_info frame" in outcome["errors"][0]
    assert _messages(output, "/mka/task") == []
    assert _messages(output, "/mka/keypoints") == []
    assert _arm_goals(output, "goal accepted") == set()
    assert returncode == 1


@pytest.fixture(scope="module")
def two_placements(tmp_path_factory) -> Path:
    """Two frames, each a new placement of the drill."""
    return record_scene(tmp_path_factory.mktemp("scenes") / "drill2", seed=3, frames=2)


def test_every_task_runs_on_every_frame_on_that_frames_keypoints(tmp_path, two_placements):
    """One task, two placements, disarmed: run i is frame i, and its keypoints are what the
    same model computes offline on recorded frame i (so they came from that frame)."""
    from mka_msgs_py.config import config_from_parameters, node_parameters
    from mka_perception.geometry.lifting import LiftingConfig
    from mka_perception.masks.depth_masks import DepthMaskConfig
    from mka_perception.pipeline import KeypointPredictor, PredictorConfig

    report, output, returncode, log = run_cell(tmp_path, two_placements, 0, TASKS[:1],
                                                enable_motion=False)
    assert [(run["frame"], run["task"]) for run in report] == [(0, TASKS[0]), (1, TASKS[0])], log
    perception = node_parameters("perception.yaml", "keypoint_node")
    predictor = KeypointPredictor(
        config_from_parameters(PredictorConfig, perception, init_seed=0),
        depth_masks=config_from_parameters(DepthMaskConfig, perception, "depth_masks"),
        lifting=config_from_parameters(LiftingConfig, perception, "lifting"))
    frames = list(read_rgbd_frames(two_placements))
    assert len(frames) == 2
    expected = [predictor.predict(f.rgb, f.depth_m, f.intrinsics, TASKS[0]).require_valid().points
                for f in frames]
    assert np.linalg.norm(expected[0] - expected[1], axis=1).max() > 0.01, "two placements"
    for run, points in zip(report, expected):
        np.testing.assert_allclose(run["keypoints"], points, atol=1e-4)
        assert run["result"] in ("planned", "refused", "failed"), run
    assert _arm_goals(output, "goal accepted") == set(), "disarmed: nothing moves"
    acceptable = all(run["result"] in ("planned", "refused") for run in report)
    assert returncode == (0 if acceptable else 1), log[-2000:]


def test_sigterm_while_waiting_shuts_the_cell_down(tmp_path, recording):
    """No depth or camera_info ever arrives, so the cell waits for keypoint_node to hold a
    frame; SIGTERM must end it."""
    config = write_cell_config(tmp_path, recording, 0, TASKS[:1], startup_timeout_s=300.0,
                               camera_topics=["/camera/camera/color/image_raw"])
    process = subprocess.Popen([executable("mka_bringup", "cell"), "--config", str(config)],
                               cwd=REPO, env=dict(os.environ), stdout=subprocess.PIPE,
                               stderr=subprocess.STDOUT, text=True)
    lines: queue.Queue = queue.Queue()
    threading.Thread(target=lambda: [lines.put(line) for line in process.stdout] + [lines.put("")],
                     daemon=True).start()
    try:
        seen = []
        while not any("waiting for keypoint_node to hold a complete frame" in line
                      for line in seen):
            seen.append(lines.get(timeout=300.0))  # however slow start-up is under load
            assert seen[-1] or process.poll() is None, "".join(seen)
        process.send_signal(signal.SIGTERM)
        try:
            process.wait(timeout=60.0)
        except subprocess.TimeoutExpired:               # say where it hangs, then fail
            process.send_signal(signal.SIGUSR1)
            time.sleep(2.0)
            process.kill()
        while seen[-1]:
            seen.append(lines.get(timeout=10.0))
        output = "".join(seen)
    finally:
        if process.poll() is None:
            process.kill()
    assert process.returncode == 130, output[-6000:]
    assert "interrupted, shutting down" in output
