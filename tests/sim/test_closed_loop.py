"""Closed loop in the MuJoCo cell: oracle keypoints -> KGT -> IK -> sequence -> hold -> FGS."""
from __future__ import annotations

import json
from dataclasses import replace

import numpy as np
import pytest
import yaml
from mka_msgs_py.calibration import load_calibration
from mka_msgs_py.config import resolve_config

from mka_sim.closed_loop import (ClosedLoop, ClosedLoopConfig, TrialResult, load_closed_loop_config,
                                  pooled, sensor_rng, summarise)
from mka_sim.evaluate import TASKS, main
from mka_sim.keypoint_source import OracleKeypoints, SourceKeypoints
from mka_sim.calibrate import main as calibrate_main, reference_pose
from mka_sim.camera import RgbdRenderer
from mka_sim.tools import find_task
from mka_msgs_py.poses import transform_points


REGRESSION_SEED = 6


@pytest.fixture(scope="module")
def loop():
    closed_loop = ClosedLoop(OracleKeypoints(), load_closed_loop_config())
    yield closed_loop
    closed_loop.close()


def test_a_trial_reports_a_scored_outcome(loop):
    result = loop.run_trial("Hold Kettle", 0, 0)
    assert result.task == "hold_kettle" and result.tpc == 1.0
    assert result.fgs or result.reason


def test_sim_yaml_equals_the_closed_loop_defaults():
    assert load_closed_loop_config() == ClosedLoopConfig()


def test_the_closed_loop_frame_has_the_recorders_sensor():
    from mka_sim.record import load_record_config
    assert load_closed_loop_config().scene.camera == load_record_config("sim.yaml").scene.camera


def test_shipped_contact_calibration_is_what_the_sim_measures(tmp_path):
    output = tmp_path / "contacts.yaml"
    assert calibrate_main(["--output", str(output)]) == 0
    measured = yaml.safe_load(output.read_text())["contact_offsets"]
    shipped = yaml.safe_load(resolve_config("sim_contact_calibration.yaml").read_text())["contact_offsets"]
    assert measured.keys() == shipped.keys()
    for grasp_type, roles in measured.items():
        for role, offset in roles.items():
            np.testing.assert_allclose(offset, shipped[grasp_type][role], atol=1e-3)


@pytest.mark.parametrize("task", TASKS)
def test_every_task_grasps_from_ground_truth_contacts(loop, task):
    """Regression: two seeded trials of each task (seed 6) succeed."""
    results = [loop.run_trial(task, trial, REGRESSION_SEED) for trial in range(2)]
    assert all(r.fgs for r in results), [r.reason for r in results]
    assert all(r.tpc == 1.0 for r in results), "the oracle's TPC is 100 % by construction"



# Tuning-seed placements at which the shipped click grasp failed before the shorter final
# approach and the click gesture's thumb rotation 400: trials 3, 8 and 19 knocked the
# standing flashlight over during the descent (the open thumb hit the barrel above the
# switch), trial 2 lost the switch in the hold (thumb on it in 89 % of the hold).
CLICK_TUNING_SEED, CLICK_TRIALS_THAT_FAILED = 77, (2, 3, 8, 19)


def test_click_flashlight_neither_knocks_the_barrel_nor_loses_the_switch(loop):
    results = [loop.run_trial("Click Flashlight", trial, CLICK_TUNING_SEED)
               for trial in CLICK_TRIALS_THAT_FAILED]
    assert all(r.fgs for r in results), [r.reason for r in results]

def test_cli_writes_json_and_a_table(tmp_path, capsys):
    output = tmp_path / "eval.json"
    assert main(["--tasks", "Hold Kettle", "--trials", "1", "--output", str(output)]) == 0
    document = json.loads(output.read_text())
    assert document["summary"]["hold_kettle"]["trials"] == 1 and len(document["results"]) == 1
    assert {"grasp", "driver", "contact_calibration", "sim"} <= set(document["files"])
    assert output.with_suffix(".png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    out = capsys.readouterr().out
    assert "| hold_kettle | 1 |" in out and "config grasp:" in out and "sim_contact_calibration.yaml" in out
    assert document["far_side"] is True and "hidden contacts: per keypoint the seen or its " \
        "far-side point" in out and "(grasp far_side.enabled true)" in out


@pytest.mark.parametrize("source", ["checkpoint", "candidates"])
def test_cli_perception_sources_need_a_checkpoint(capsys, source):
    assert main(["--tasks", "Hold Kettle", "--trials", "1", "--source", source]) == 1
    assert f"--source {source} needs --checkpoint" in capsys.readouterr().err


def test_cli_pixel_source_runs_a_trial_and_records_its_noise(tmp_path, capsys):
    output = tmp_path / "eval.json"
    assert main(["--tasks", "Hold Kettle", "--trials", "1", "--source", "pixels",
                 "--pixel-noise-px", "2", "--noise-seed", "5", "--output", str(output)]) == 0
    document = json.loads(output.read_text())
    assert (document["source"], document["pixel_noise_px"], document["noise_seed"]) == ("pixels", 2.0, 5)
    assert document["camera"]["depth_noise_at_1m"] == 0.001 and document["camera"]["hole_fraction"] == 0.002
    out = capsys.readouterr().out
    assert len(document["results"]) == 1 and "| hold_kettle | 1 |" in out
    assert document["pooled"]["all tasks run"]["trials"] == 1 and "paper tasks" not in document["pooled"]
    assert "all tasks run: FGS" in out and "over 1 trials (bootstrap 95 % intervals over trials)" in out
    assert "sensor: 640x480 px, depth noise 1 mm at 1 m (x z²), holes 0.2%" in out


def test_cli_calibration_places_the_camera_for_scene_and_source(tmp_path, capsys):
    camera = tmp_path / "camera.yaml"
    document = yaml.safe_load(resolve_config("cell_calibration.yaml").read_text())
    document["camera_extrinsic"]["xyz"][2] += 0.05                       # 5 cm higher
    camera.write_text(yaml.safe_dump(document))
    output = tmp_path / "eval.json"
    assert main(["--tasks", "Hold Kettle", "--trials", "1", "--source", "pixels",
                 "--calibration", str(camera), "--output", str(output)]) == 0
    assert json.loads(output.read_text())["files"]["camera"] == str(camera)
    assert f"config camera: {camera}" in capsys.readouterr().out
    assert main(["--tasks", "Hold Kettle", "--trials", "1", "--calibration",
                 str(tmp_path / "missing.yaml")]) == 1


def test_cli_pixel_noise_needs_the_pixel_source(capsys):
    assert main(["--tasks", "Hold Kettle", "--trials", "1", "--pixel-noise-px", "3"]) == 1
    assert "--pixel-noise-px applies to --source pixels" in capsys.readouterr().err


def test_cli_rejects_an_unsimulated_task(capsys):
    assert main(["--tasks", "Hold Scissors", "--trials", "1"]) == 1
    assert "not simulated" in capsys.readouterr().err


@pytest.mark.parametrize("task", ["Hold Drill", "Press Drill"])
def test_kgt_on_the_ground_truth_reproduces_the_calibration_grasp(loop, task):
    """GT contacts + the measured contact calibration give back the grasp they were
    measured at, for parts heavy enough not to move during the approach (the drill);
    light parts are pushed by the approach, and the calibration holds the hand pose
    relative to where the part was pushed to (the hammer: 57 mm)."""
    tool, spec = find_task(loop.tools, task)
    pose = reference_pose(tool.rest_pose, 0.5, 0.0, 0.0)
    plan = loop.kgt.plan(transform_points(pose, spec.contacts), "base_link", task)
    expected = pose @ spec.calibration_grasp
    assert np.linalg.norm(plan.wrist[:3, 3] - expected[:3, 3]) < 0.01
    cos_angle = (np.trace(plan.wrist[:3, :3].T @ expected[:3, :3]) - 1.0) / 2.0
    assert np.degrees(np.arccos(np.clip(cos_angle, -1.0, 1.0))) < 8.0


class FrameRecorder:
    """A keypoint source that keeps each trial's depth frame and then refuses it."""

    needs_images = True

    def __init__(self) -> None:
        self.frames: list[np.ndarray] = []

    def keypoints(self, task, rgb, depth_mm, intrinsics, ground_truth_base):
        self.frames.append(depth_mm.copy())
        raise ValueError("frame recorded")


def test_the_frame_is_taken_with_the_arm_parked_out_of_the_cameras_view():
    """The arm at ``initial_arm`` stands in the oblique camera's view (its depth joined the
    tool's object mask in some placements); the trial's frame is taken with it parked."""
    config = load_closed_loop_config()
    recorder = FrameRecorder()
    loop = ClosedLoop(recorder, config)
    renderer = None
    try:
        assert loop.run_trial("Press Drill", 0, 0).reason == "perception: frame recorded"
        tool, _, pose = loop.placement("Press Drill", 0, 0)
        physics = loop.place(tool.name, pose).physics
        renderer = RgbdRenderer(physics.scene)
        with loop.arm_parked(physics):
            np.testing.assert_allclose(physics.arm_positions(), config.observe_arm)
            parked = renderer.render(physics.data, sensor_rng(0, 0))[1]
        np.testing.assert_allclose(physics.arm_positions(), config.initial_arm)
        in_view = renderer.render(physics.data, sensor_rng(0, 0))[1]
    finally:
        if renderer is not None:
            renderer.close()
        loop.close()
    np.testing.assert_array_equal(recorder.frames[0], parked)
    assert np.count_nonzero(in_view != parked) > 1000, "the arm at initial_arm is not in view"


def test_the_trials_frame_carries_the_sensors_noise_and_holes_repeatably():
    recorder = FrameRecorder()
    loop = ClosedLoop(recorder, load_closed_loop_config())
    renderer = None
    try:
        for _ in range(2):
            loop.run_trial("Press Drill", 0, 0)
        tool, _, pose = loop.placement("Press Drill", 0, 0)
        physics = loop.place(tool.name, pose).physics
        renderer = RgbdRenderer(physics.scene)
        with loop.arm_parked(physics):
            exact = np.rint(renderer.true_depth(physics.data) * 1000.0)
    finally:
        if renderer is not None:
            renderer.close()
        loop.close()
    frames = recorder.frames
    np.testing.assert_array_equal(frames[0], frames[1])          # the same trial: the same frame
    seen = (exact > 0) & (exact < 3000)
    holes = seen & (frames[0] == 0)
    assert 0.001 < holes.sum() / seen.sum() < 0.004              # hole_fraction 0.002
    moved = seen & (frames[0] > 0) & (frames[0] != exact)
    assert moved.sum() > 0.3 * seen.sum()                        # ~1 mm noise at ~1 m
    assert np.abs(frames[0][moved].astype(float) - exact[moved]).max() < 10.0


class HiddenLittleFinger:
    """Ground-truth contacts as one view would give them: the little-finger contact lifted
    3 cm nearer the camera along its ray, with every keypoint's point 3 cm behind it as its
    far side (only the little finger's is the true contact)."""

    needs_images = False

    def __init__(self, camera: np.ndarray) -> None:
        self.camera = camera

    def keypoints(self, task, rgb, depth_mm, intrinsics, ground_truth_base):
        truth = np.asarray(ground_truth_base, dtype=float)
        rays = (truth - self.camera) / np.linalg.norm(truth - self.camera, axis=1, keepdims=True)
        near = truth - [[0.0], [0.03], [0.0]] * rays
        return SourceKeypoints(near, near + 0.03 * rays)


@pytest.mark.parametrize("far_side", [True, False])
def test_the_loop_chooses_far_side_points_as_grasp_yaml_says(tmp_path, far_side):
    config = load_closed_loop_config()
    if not far_side:                      # the shipped grasp.yaml with far_side.enabled false
        grasp = yaml.safe_load(resolve_config("grasp.yaml").read_text())
        grasp["grasp_node"]["ros__parameters"]["far_side"]["enabled"] = False
        (tmp_path / "grasp.yaml").write_text(yaml.safe_dump(grasp))
        config = replace(config, files=replace(config.files, grasp=str(tmp_path / "grasp.yaml")))
    camera = load_calibration().base_from_camera[:3, 3]
    loop = ClosedLoop(HiddenLittleFinger(camera), config)
    try:
        assert loop.far_side.enabled is far_side
        result = loop.run_trial("Press Drill", 0, REGRESSION_SEED)
    finally:
        loop.close()
    if far_side:       # the true contacts were chosen: the ground truth's own grasp
        assert result.tpc == 1.0 and result.fgs, result.reason
    else:              # the lifted little-finger contact is 3 cm off its region
        assert result.tpc == pytest.approx(2.0 / 3.0)


def _trial(task: str, fgs: bool, tpc: float) -> TrialResult:
    return TrialResult(task, 0, 0, fgs, tpc, "" if fgs else "dropped", "", 0.0, 0.0, 0.0, 0.0, [])


def test_pooled_figures_carry_bootstrap_intervals_over_trials():
    results = ([_trial("press_drill", True, 1.0)] * 6 + [_trial("press_drill", False, 1 / 3)] * 4
               + [_trial("hold_cup", True, 1.0)] * 10)
    drill = pooled(results, {"press_drill"})
    assert drill["trials"] == 10 and drill["fgs_percent"] == pytest.approx(60.0)
    low, high = drill["fgs_interval"]
    assert 20.0 < low < 60.0 < high < 95.0
    assert pooled(results, {"hold_cup"})["fgs_interval"] == [100.0, 100.0]
    everything = pooled(results)
    assert everything["trials"] == 20 and everything["fgs_percent"] == pytest.approx(80.0)
    assert everything["tpc_percent"] == pytest.approx(100.0 * (16 + 4 / 3) / 20)
    assert pooled(results, {"click_flashlight"}) is None
    assert summarise(results)["press_drill"]["fgs_interval"] == [low, high]
