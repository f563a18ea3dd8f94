"""The core of sim_cell_node: recorded placements, the MuJoCo-backed hand registers and the
judgement of an attempt (an oracle grasp through the closed loop's own code, and a miss)."""
from __future__ import annotations

import json
from dataclasses import replace
from pathlib import Path

import numpy as np
import pytest
from mka_grasp.gestures import load_gestures
from mka_msgs_py.contract import BASE_FRAME
from mka_msgs_py.poses import transform_points

from mka_sim.backend import MujocoBackend, MujocoBackendConfig
from mka_sim.closed_loop import ClosedLoop, load_closed_loop_config
from mka_sim.grasp_metrics import FgsConfig
from mka_sim.hold_judge import AttemptState, HoldJudge, JudgeTarget
from mka_sim.keypoint_source import OracleKeypoints
from mka_sim.recorded_placements import PlacementError, load_placements
from mka_sim.sim_world import SimCellWorld, WorldConfig
from mka_ur5_inspire.hand import registers as regs

REPO = Path(__file__).resolve().parents[2]
DEMO = REPO / "tests" / "fixtures" / "recordings" / "demo"
ORACLE_SEED = 6  # test_closed_loop's regression seed: trial 0 of Press Drill grasps


def write_placements(folder: Path, frames: list[dict]) -> Path:
    """A minimal recording folder: rosbag2 metadata and the recorder's ground truth."""
    folder.mkdir(parents=True, exist_ok=True)
    (folder / "metadata.yaml").write_text("rosbag2_bagfile_information: {}\n")
    (folder / "ground_truth.json").write_text(json.dumps({"frames": frames}))
    return folder


def world_for(recording: Path, initial=None) -> SimCellWorld:
    judging = load_closed_loop_config()
    if initial is not None:
        judging = replace(judging, initial_arm=tuple(initial))
    return SimCellWorld(load_placements(recording), WorldConfig(), judging, load_gestures())


def test_a_recording_without_placements_is_refused_with_the_reason(tmp_path):
    (tmp_path / "bag").mkdir()
    (tmp_path / "bag" / "metadata.yaml").write_text("rosbag2_bagfile_information: {}\n")
    with pytest.raises(PlacementError, match="no ground_truth.json.*mka-sim-record"):
        load_placements(tmp_path / "bag")
    with pytest.raises(PlacementError, match="no rosbag2 recording"):
        load_placements(tmp_path / "nothing")
    broken = write_placements(tmp_path / "broken", [{"tools": {"drill": {}}}])
    with pytest.raises(PlacementError, match="frame 0 has no tools.<tool>.pose_base"):
        load_placements(broken)


def test_frame_indices_outside_the_recording_are_refused():
    placements = load_placements(DEMO)
    for bad in (-1, placements.count, "1", True):
        with pytest.raises(PlacementError, match=f"0..{placements.count - 1}"):
            placements.frame(bad)


@pytest.fixture(scope="module")
def demo_world():
    return world_for(DEMO)


def test_the_tool_stands_where_the_recording_placed_it_in_every_frame(demo_world):
    recorded = json.loads((DEMO / "ground_truth.json").read_text())["frames"]
    for index, frame in enumerate(recorded):
        demo_world.reset(index)
        for tool, entry in frame["tools"].items():
            pose = demo_world.tool_pose(tool)
            np.testing.assert_allclose(pose[:3, 3], np.array(entry["pose_base"])[:3, 3], atol=2e-3)
            np.testing.assert_allclose(pose[:3, :3], np.array(entry["pose_base"])[:3, :3], atol=2e-2)
        np.testing.assert_allclose(demo_world.arm_positions(), load_closed_loop_config().initial_arm,
                                   atol=1e-6)


def test_a_bad_reset_changes_nothing(demo_world):
    demo_world.reset(1, "Press Drill")
    before = demo_world.tool_pose("drill")
    with pytest.raises(ValueError, match="not simulated"):
        demo_world.reset(0, "Press Kettle")
    with pytest.raises(PlacementError):
        demo_world.reset(99, "Press Drill")
    assert (demo_world.frame_index, demo_world.task) == (1, "press_drill")
    np.testing.assert_allclose(demo_world.tool_pose("drill"), before)


@pytest.mark.parametrize("register", [regs.SPEED_SET, regs.FORCE_SET], ids=lambda r: r.name)
def test_both_simulated_hands_keep_a_setting_written_outside_0_to_1000(demo_world, register):
    """The MuJoCo hand and the byte-level virtual hand answer raw register writes alike:
    -1 (hold) and values outside 0..1000 leave that finger's setting unchanged."""
    from mka_ur5_inspire.hand.simulator import SimConfig, VirtualHand
    demo_world.reset(0)
    answers = set()
    for bank in (VirtualHand(SimConfig()), demo_world.hand):
        before = tuple(bank.read_words(register.address, 6))
        assert bank.write_words(register.address, [2000, -5, 300, -1, 1000, 0])
        answers.add((before, tuple(bank.read_words(register.address, 6))))
    demo_world.reset(0)
    assert len(answers) == 1, answers
    (before, after), = answers
    assert after == (before[0], before[1], 300, before[3], 1000, 0)


def test_angle_set_moves_the_mujoco_fingers_and_angle_act_reads_them(demo_world):
    demo_world.reset(0)
    bank = demo_world.hand
    assert bank.read_words(regs.ANGLE_ACT.address, 6) == [1000] * 6
    target = [200, 300, 400, 500, 600, 700]
    assert bank.write_words(regs.ANGLE_SET.address, target)
    demo_world.advance(1.5)
    angles = bank.read_words(regs.ANGLE_ACT.address, 6)
    assert all(abs(a - t) <= 15 for a, t in zip(angles, target)), angles
    expected = demo_world.physics.hand_angles()
    assert np.all(expected > 0.1), "the MuJoCo finger joints closed"
    status = bank.read_bytes(regs.STATUS.address, 6)
    assert list(status) == [regs.STATUS_POSITION_REACHED] * 6
    assert not bank.write_words(regs.ANGLE_ACT.address, [0] * 6), "ANGLE_ACT is read-only"


@pytest.fixture(scope="module")
def oracle_grasp(tmp_path_factory):
    """Press Drill at the closed loop's regression placement, grasped by the closed loop's
    own planning and grasp sequence from ground-truth contacts, then held by the registers
    (the gesture written to ANGLE_SET, as driver_node's hand does)."""
    judging = load_closed_loop_config()
    loop = ClosedLoop(OracleKeypoints(), judging)
    tool, spec, pose = loop.placement("Press Drill", 0, ORACLE_SEED)
    recording = write_placements(tmp_path_factory.mktemp("oracle"),
                                 [{"tools": {tool.name: {"pose_base": pose.tolist()}}}])
    world = world_for(recording, judging.initial_arm)
    world.reset(0, "Press Drill")
    truth = transform_points(world.tool_pose(tool.name), spec.contacts)
    kgt = loop.kgt.plan(truth, BASE_FRAME, spec.name)
    backend = MujocoBackend(MujocoBackendConfig(initial_positions=tuple(world.arm_positions()),
                                                tools=(tool.name,), realtime=False),
                            world.physics)
    backend.connect()
    phase, _ = loop.execute(backend, kgt.pregrasp, kgt.wrist, kgt.gesture.preshape,
                            kgt.gesture.closed)
    assert phase.value == "done_holding"
    world.hand.write_words(regs.ANGLE_SET.address, list(kgt.gesture.closed))
    yield world, kgt.gesture
    loop.close()


def test_a_finger_on_the_part_reports_force_and_force_reached(oracle_grasp):
    world, gesture = oracle_grasp
    world.advance(0.5)
    index = 3  # HAND_ACTUATORS order: little, ring, middle, index, thumb_bend, thumb_rotation
    forces = world.hand.read_words(regs.FORCE_ACT.address, 6)
    assert forces[index] > 100, forces  # > 1 N on the index finger
    assert world.hand.read_bytes(regs.STATUS.address, 6)[index] == regs.STATUS_FORCE_REACHED


def test_an_oracle_grasp_is_judged_lifted_held_and_pressed(oracle_grasp):
    world, _ = oracle_grasp
    assert world.attempt is AttemptState.HOLDING
    judgement = None
    for _ in range(25):
        judgement = world.advance(0.5) or judgement
    assert world.attempt is AttemptState.JUDGED
    assert judgement is not None and judgement.task == "press_drill"
    assert (judgement.lifted, judgement.held, judgement.pressed, judgement.fgs) == \
        (True, True, True, True), judgement
    assert judgement.held_s >= 10.0 - 1e-6 and judgement.reason == ""


def test_a_miss_is_judged_not_lifted_with_the_reason(demo_world):
    demo_world.reset(0, "Press Drill")
    demo_world.hand.write_words(regs.ANGLE_SET.address, [0] * 6)  # closes on nothing
    judgement = demo_world.advance(10.5)
    assert judgement is not None
    assert (judgement.lifted, judgement.held, judgement.pressed, judgement.fgs) == \
        (False, False, False, False)
    assert "dropped" in judgement.reason


def test_a_new_command_restarts_the_hold_window():
    judge = HoldJudge(FgsConfig(hold_s=1.0), sample_period_s=0.1, min_contact_force_n=1.0)
    judge.reset(JudgeTarget("press_drill", "drill", "drill/trigger", "index"), 0.0)
    assert judge.state is AttemptState.IDLE
    judge.motion_ended(0.0)
    assert judge.state is AttemptState.HOLDING
    judge.motion_started()
    assert judge.state is AttemptState.MOVING, "a goal closes the window until it ends"
    with pytest.raises(ValueError):
        HoldJudge(FgsConfig(), sample_period_s=0.0, min_contact_force_n=1.0)
