"""TaskMonitor: when a run (a task on a camera frame) is over and how it ended; the report
built from it, with its summary line and exit status rule."""
from __future__ import annotations

import numpy as np
import pytest

from mka_bringup.cell_monitor import RunResult, TaskMonitor
from mka_bringup.cell_report import exit_status, format_report, outcome_to_json, report_to_json
from mka_msgs_py.diagnostics import ERROR, OK, WARN
from mka_sim.judgement import Judgement

NAMES = {"perception": "/keypoint_node", "grasp": "/grasp_node", "driver": "/driver_node"}
STAMP = 1_700_000_000_123_456_789
THIS = {"request_stamp_ns": str(STAMP)}
EARLIER = {"request_stamp_ns": str(STAMP - 10**9)}


def test_an_unknown_task_is_followed_under_its_sentence():
    monitor = TaskMonitor("Juggle Drill", NAMES)
    monitor.on_diagnostic("/keypoint_node", ERROR, "task 'Juggle Drill': unknown affordance",
                          {"task": "Juggle Drill"})
    assert monitor.outcome.finished and monitor.outcome.summary == "perception failed"


def _monitor(task: str = "Press Drill", frame=None, min_stamp_ns: int = 0) -> TaskMonitor:
    return TaskMonitor(task, NAMES, clock=iter(np.arange(0.0, 100.0, 0.5)).__next__,
                       frame=frame, min_stamp_ns=min_stamp_ns)


def _through_planning(monitor: TaskMonitor) -> None:
    monitor.on_diagnostic("/keypoint_node", OK, "keypoints published",
                          {"time_backbone_s": "0.4", "time_total_s": "0.6", "task": "press_drill"})
    monitor.on_keypoints(np.eye(3), "base_link", STAMP)
    monitor.on_diagnostic("/grasp_node", OK, "planned press_drill",
                          {"rms_residual_m": "0.004", "task": "press_drill",
                           "far_side_roles": "little_finger, wrist"})
    monitor.on_pose("pregrasp", np.eye(4), STAMP)
    monitor.on_pose("wrist", np.eye(4), STAMP)
    monitor.on_trajectory(3.5, [0.1] * 6)


def test_full_grasp_succeeds_only_after_this_sequence_ends():
    monitor = _monitor()
    _through_planning(monitor)
    monitor.on_diagnostic("/driver_node", OK, "done_holding: ...",
                          {"phase": "done_holding", **EARLIER})
    monitor.on_diagnostic("/driver_node", OK, "ready, ARMED", {"phase": "done_holding"})
    assert not monitor.outcome.finished, "an earlier request's terminal phase must not count"
    monitor.on_diagnostic("/driver_node", OK, "planned, executing",
                          {"phase": "idle", "request": "executing", **THIS})
    assert not monitor.outcome.finished
    for phase in ("opening_hand", "approaching_pregrasp", "closing_hand", "lifting", "done_holding"):
        monitor.on_diagnostic("/driver_node", OK, f"{phase}: ...", {"phase": phase, **THIS})
    monitor.on_joint_state([0.1] * 5 + [0.12])
    outcome = monitor.outcome
    assert outcome.finished and outcome.success and outcome.result is RunResult.COMPLETED
    assert outcome.summary == "sequence completed: hand closed, arm lifted"
    assert outcome.driver_phases[-1] == "done_holding"
    assert outcome.rms_residual_m == 0.004
    assert outcome.far_side_roles == ("little_finger", "wrist")
    assert outcome.perception_timings_s == {"backbone": 0.4, "total": 0.6}
    assert abs(outcome.goal_error_rad - 0.02) < 1e-12
    assert set(outcome.stage_latency_s) >= {"keypoints", "wrist", "trajectory", "finished"}


def test_perception_failure_ends_the_task_but_reports_about_nothing_or_another_task_do_not():
    monitor = _monitor()
    monitor.on_diagnostic("/keypoint_node", WARN, "dropping color frames: bad stamp", {})
    monitor.on_diagnostic("/keypoint_node", ERROR, "task 'hold_kettle': no object",
                          {"task": "hold_kettle"})
    assert not monitor.outcome.finished
    monitor.on_diagnostic("/keypoint_node", ERROR, "task 'press drill': no object",
                          {"task": "press_drill"})
    assert monitor.outcome.finished and not monitor.outcome.success
    assert monitor.outcome.errors == ["perception: task 'press drill': no object"]


def test_grasp_rejection_after_keypoints_ends_the_task_but_startup_warning_does_not():
    monitor = _monitor()
    monitor.on_diagnostic("/grasp_node", WARN, "waiting for a task", {})
    assert not monitor.outcome.finished
    monitor.on_keypoints(np.eye(3), "base_link", STAMP)
    monitor.on_diagnostic("/grasp_node", ERROR, "keypoints rejected: no task", {"task": ""})
    assert not monitor.outcome.finished
    monitor.on_diagnostic("/grasp_node", ERROR, "keypoints rejected: internal",
                          {"task": "press_drill", "reason": "internal_error"})
    assert monitor.outcome.finished and monitor.outcome.summary == "grasp planning failed"
    assert monitor.outcome.result is RunResult.FAILED


@pytest.mark.parametrize("reason", ["triangle_angle_out_of_range", "contact_span_out_of_range",
                                    "below_table", "collinear", "coincident"])
def test_a_shipped_keypoint_limit_refuses_with_its_reason(reason):
    monitor = _monitor()
    monitor.on_keypoints(np.eye(3), "base_link", STAMP)
    monitor.on_diagnostic("/grasp_node", ERROR, f"keypoints rejected: {reason}: ...",
                          {"task": "press_drill", "reason": reason})
    outcome = monitor.outcome
    assert outcome.finished and outcome.result is RunResult.REFUSED and not outcome.success
    assert outcome.summary == f"keypoints refused by grasp_node ({reason})"
    assert outcome.errors == [f"grasp: keypoints rejected: {reason}: ..."]


@pytest.mark.parametrize("reason", ["stale", "unknown_frame", "internal_error", "no_task"])
def test_other_grasp_rejections_are_failures(reason):
    monitor = _monitor()
    monitor.on_keypoints(np.eye(3), "base_link", STAMP)
    monitor.on_diagnostic("/grasp_node", WARN, f"keypoints rejected: {reason}",
                          {"task": "press_drill", "reason": reason})
    assert monitor.outcome.result is RunResult.FAILED


def test_keypoints_stamped_before_the_runs_frame_fail_the_run():
    """The run is for frame 1, served from STAMP on: keypoints of an older frame fail it."""
    monitor = _monitor(frame=1, min_stamp_ns=STAMP)
    monitor.on_keypoints(np.eye(3), "base_link", STAMP - 1)
    outcome = monitor.outcome
    assert outcome.finished and outcome.result is RunResult.FAILED
    assert outcome.summary == "keypoints from the wrong camera frame"
    assert "older than this run's frame 1" in outcome.errors[0]
    current = _monitor(frame=1, min_stamp_ns=STAMP)
    current.on_keypoints(np.eye(3), "base_link", STAMP)
    assert not current.outcome.finished and current.outcome.keypoints_stamp_ns == STAMP


def test_a_run_not_sent_fails_with_its_reason():
    monitor = _monitor(frame=2)
    monitor.not_sent("keypoint_node reported no complete frame pair")
    assert monitor.outcome.result is RunResult.FAILED and monitor.outcome.summary == "not sent"
    assert monitor.outcome.errors == ["keypoint_node reported no complete frame pair"]


def test_disarmed_driver_plans_only_and_earlier_driver_reports_are_ignored():
    monitor = _monitor()
    monitor.on_diagnostic("/driver_node", WARN, "motion armed", {"phase": "idle"})
    assert not monitor.outcome.finished
    _through_planning(monitor)
    monitor.on_diagnostic("/driver_node", OK, "planned (disarmed, not executing)",
                          {"phase": "idle", "request": "planned", **EARLIER})
    assert not monitor.outcome.finished
    monitor.on_diagnostic("/driver_node", OK, "planned (disarmed, not executing)",
                          {"phase": "idle", "request": "planned", "reason": "disarmed", **THIS})
    assert monitor.outcome.finished and monitor.outcome.success
    assert monitor.outcome.result is RunResult.PLANNED
    assert monitor.outcome.summary == "planned only (disarmed, not executing)"


def test_driver_refusal_and_stop_fail_the_task():
    refused = _monitor()
    _through_planning(refused)
    refused.on_diagnostic("/driver_node", ERROR, "health: not ready", {"phase": "idle"})
    assert not refused.outcome.finished, "a standing error about no request decides nothing"
    refused.on_diagnostic("/driver_node", ERROR, "grasp refused: arm not ready",
                          {"phase": "idle", "request": "refused", "refusal": "not_ready", **THIS})
    assert refused.outcome.finished and not refused.outcome.success
    assert refused.outcome.summary == "driver refused the grasp"
    assert refused.outcome.result is RunResult.FAILED
    limit = _monitor()
    _through_planning(limit)
    limit.on_diagnostic("/driver_node", ERROR, "grasp refused: unreachable",
                        {"phase": "idle", "request": "refused", "refusal": "limit", **THIS})
    assert limit.outcome.result is RunResult.REFUSED
    assert limit.outcome.summary == "driver refused the grasp (a safety limit)"
    dropped = _monitor()
    _through_planning(dropped)
    dropped.on_diagnostic("/driver_node", ERROR, "grasp request ... dropped: stale",
                          {"phase": "idle", "request": "dropped", **THIS})
    assert dropped.outcome.summary == "driver dropped the grasp request"
    stopped = _monitor()
    _through_planning(stopped)
    stopped.on_diagnostic("/driver_node", OK, "planned, executing",
                          {"phase": "idle", "request": "executing", **THIS})
    stopped.on_diagnostic("/driver_node", OK, "approaching",
                          {"phase": "approaching_pregrasp", **THIS})
    stopped.on_diagnostic("/driver_node", WARN, "stopped: on request", {"phase": "stopped", **THIS})
    assert stopped.outcome.finished and stopped.outcome.summary == "grasp sequence stopped"
    assert stopped.outcome.driver_phases == ["approaching_pregrasp", "stopped"]


def test_unrelated_nodes_and_timeout():
    monitor = _monitor()
    monitor.on_diagnostic("/fake_camera_node", ERROR, "bag gone", {})
    assert not monitor.outcome.finished
    monitor.timeout()
    assert monitor.outcome.finished and monitor.outcome.errors == ["timed out waiting for the cell"]


def test_report_names_every_stage_and_json_is_plain():
    monitor = _monitor()
    _through_planning(monitor)
    monitor.on_hand_command([100, 100, 100, 0, 500, 900])
    monitor.on_diagnostic("/driver_node", OK, "planned (dry run, not executing)",
                          {"phase": "idle", "request": "planned", "reason": "dry run", **THIS})
    text = format_report([monitor.outcome], "base_link")
    for expected in ("Task 'Press Drill' on the live camera: PLANNED", "functional_finger",
                     "KGT residual       4.0 mm", "plan duration      3.50 s",
                     "far-side points    little_finger, wrist (planned from the far side",
                     "hand closed shape  [100, 100, 100, 0, 500, 900]",
                     "perception         backbone 400 ms",
                     "0/1 runs completed the grasp chain, 1 planned only"):
        assert expected in text
    data = outcome_to_json(monitor.outcome)
    assert data["keypoints"] == np.eye(3).tolist() and data["plan_duration_s"] == 3.5
    assert data["result"] == "planned" and data["success"] is True
    assert data["far_side_roles"] == ["little_finger", "wrist"]


def _ended(task: str, frame: int, result: RunResult) -> TaskMonitor:
    monitor = _monitor(task, frame=frame)
    if result is RunResult.COMPLETED:
        _through_planning(monitor)
        monitor.on_diagnostic("/driver_node", OK, "done", {"phase": "done_holding", **THIS})
    elif result is RunResult.REFUSED:
        monitor.on_keypoints(np.eye(3), "base_link", STAMP)
        monitor.on_diagnostic("/grasp_node", ERROR, "keypoints rejected: triangle_angle_out_"
                              "of_range: 8.7 deg", {"task": task, "reason": "triangle_angle_out_of_range"})
    else:
        monitor.timeout()
    assert monitor.outcome.result is result
    return monitor


def test_report_lists_every_run_with_its_frame_and_states_the_exit_status():
    runs = [_ended("Press Drill", 0, RunResult.COMPLETED).outcome,
            _ended("Hold Drill", 0, RunResult.REFUSED).outcome,
            _ended("Press Drill", 1, RunResult.COMPLETED).outcome]
    text = format_report(runs, "base_link")
    assert "Task 'Hold Drill' on frame 0: REFUSED" in text
    table = text.split("Runs:\n", 1)[1].splitlines()
    assert table[1].split()[:3] == ["0", "Press", "Drill"] and "completed" in table[1]
    assert "refused" in table[2] and "triangle_angle_out_of_range: 8.7 deg" in table[2]
    assert "2/3 runs completed the grasp chain, 0 planned only, 1 refused by a shipped limit, " \
           "0 failed" in text
    assert exit_status(runs) == 0 and text.endswith(
        "exit status 0 (every run completed or was refused by a shipped limit)")
    data = report_to_json(runs)
    assert [run["frame"] for run in data["runs"]] == [0, 0, 1]
    assert data["counts"] == {"completed": 2, "planned": 0, "refused": 1, "missed": 0, "failed": 0}
    assert data["exit_status"] == 0


def test_any_failed_run_or_no_run_makes_the_exit_status_1():
    runs = [_ended("Press Drill", 0, RunResult.COMPLETED).outcome,
            _ended("Press Drill", 1, RunResult.FAILED).outcome]
    assert exit_status(runs) == 1 and report_to_json(runs)["exit_status"] == 1
    assert format_report(runs, "base_link").endswith("exit status 1 (a run failed)")
    assert exit_status([]) == 1


def test_real_cell_loads_no_fake_or_demo_parameters():
    from mka_bringup.cell import params_files
    from mka_msgs_py.config import resolve_config

    config = resolve_config("cell.yaml")
    demo = [path.name for path in params_files(config, real=False)]
    real = [path.name for path in params_files(config, real=True)]
    assert demo[-2:] == ["cell_demo.yaml", "cell.yaml"] and "fake_camera.yaml" in demo
    assert real == ["perception.yaml", "grasp.yaml", "driver.yaml", "cell.yaml"]


JUDGED = {"judged_task": "press_drill", "lifted": "True", "held": "False", "pressed": "False",
          "fgs": "False", "judgement_reason": "tool slipped 0.031 m in the hand (> 0.02 m)",
          "min_lift_m": "0.061", "slip_m": "0.031", "contact_fraction": "0.4", "held_s": "10.0"}


def test_a_sequence_the_world_did_not_follow_is_missed_not_failed():
    """In the MuJoCo cell an arm blocked by the tool ends the driver's sequence FAILED with
    ``cause: physical``: the grasp missed, the software worked (exit status 0)."""
    monitor = _monitor(frame=2)
    _through_planning(monitor)
    for phase in ("opening_hand", "preshaping_hand", "approaching_pregrasp"):
        monitor.on_diagnostic("/driver_node", OK, f"{phase}: ...", {"phase": phase, **THIS})
    monitor.on_diagnostic("/driver_node", ERROR, "failed: descending_to_grasp ended "
                          "goal_tolerance_violated; disarmed",
                          {"phase": "failed", "failed_in": "descending_to_grasp",
                           "cause": "physical", **THIS})
    outcome = monitor.outcome
    assert outcome.result is RunResult.MISSED and outcome.moved
    assert exit_status([outcome]) == 0
    other = _monitor(frame=2)
    _through_planning(other)
    other.on_diagnostic("/driver_node", ERROR, "failed: joint states are stale",
                        {"phase": "failed", "cause": "other", **THIS})
    assert other.outcome.result is RunResult.FAILED and exit_status([other.outcome]) == 1


def test_only_runs_that_commanded_a_motion_count_as_moved():
    monitor = _monitor()
    _through_planning(monitor)
    monitor.on_diagnostic("/driver_node", OK, "opening_hand: ...", {"phase": "opening_hand", **THIS})
    assert not monitor.outcome.moved, "opening an open hand commands nothing"
    monitor.on_diagnostic("/driver_node", OK, "preshaping_hand: ...",
                          {"phase": "preshaping_hand", **THIS})
    assert monitor.outcome.moved


def test_the_report_says_per_run_whether_the_tool_was_lifted_held_and_pressed():
    completed = _ended("Press Drill", 1, RunResult.COMPLETED).outcome
    completed.judgement = Judgement.from_values(JUDGED)
    completed.overlay_file = "overlay_frame1_press_drill.png"
    refused = _ended("Hold Drill", 1, RunResult.REFUSED).outcome
    text = format_report([completed, refused], "base_link")
    assert ("simulated cell     tool lifted yes, held no, functional part pressed no (lowest "
            "lift 0.061 m, pressed in 40% of the hold): tool slipped 0.031 m") in text
    assert "overlay            overlay_frame1_press_drill.png" in text
    table = text.split("Runs:\n", 1)[1].splitlines()
    assert table[0].split()[:6] == ["frame", "task", "result", "lifted", "held", "pressed"]
    assert table[1].split()[3:7] == ["completed", "yes", "no", "no"]
    assert table[2].split()[3:7] == ["refused", "-", "-", "-"]
    assert ("simulated cell: of 1 runs that moved, 1 lifted the tool, 0 held it for the hold, "
            "0 pressed the functional part, 0 functional grasps") in text
    assert exit_status([completed, refused]) == 0, "not lifting is a result, not a failure"
    data = report_to_json([completed, refused])
    assert data["runs"][0]["judgement"] == {
        "task": "press_drill", "lifted": True, "held": False, "pressed": False, "fgs": False,
        "reason": JUDGED["judgement_reason"], "min_lift_m": 0.061, "slip_m": 0.031,
        "contact_fraction": 0.4, "held_s": 10.0}
    assert data["runs"][1]["judgement"] is None and data["judged"].startswith("simulated cell")


def test_a_judgement_reads_back_what_the_sim_reports_and_a_malformed_one_is_refused():
    judged = Judgement("press_drill", True, False, False, False, "tool slipped", 0.0612, 0.0311,
                       0.4, 10.0)
    assert Judgement.from_values({k: str(v) for k, v in judged.values().items()}) == \
        Judgement("press_drill", True, False, False, False, "tool slipped", 0.0612, 0.0311,
                  0.4, 10.0)
    with pytest.raises(ValueError, match="lifted"):
        Judgement.from_values({**JUDGED, "lifted": "maybe"})
    with pytest.raises(ValueError, match="min_lift_m"):
        Judgement.from_values({k: v for k, v in JUDGED.items() if k != "min_lift_m"})
    with pytest.raises(ValueError, match="slip_m"):
        Judgement.from_values({**JUDGED, "slip_m": "far"})


def test_the_world_comes_from_the_command_line_or_the_cell_yaml_and_a_bad_one_is_refused(
        tmp_path, capsys):
    import argparse

    from mka_bringup.cell import World, cell_world, main
    from mka_msgs_py.config import resolve_config

    config = tmp_path / "cell.yaml"
    config.write_text("cell:\n  ros__parameters:\n    world: fake_arm\n")
    assert cell_world(config, argparse.Namespace(world=None)) is World.FAKE_ARM
    assert cell_world(config, argparse.Namespace(world="mujoco")) is World.MUJOCO
    assert cell_world(resolve_config("cell.yaml"), argparse.Namespace(world=None)) is \
        World.MUJOCO, "the demo drives the MuJoCo cell"
    config.write_text("cell:\n  ros__parameters:\n    world: gazebo\n")
    assert main(["--config", str(config)]) == 2
    assert "cell.world must be one of ['mujoco', 'fake_arm'], got 'gazebo'" in capsys.readouterr().err
