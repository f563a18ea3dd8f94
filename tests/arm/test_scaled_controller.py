"""The pure pieces behind the UR action interface: trajectory time under speed scaling, the
fake controller's tolerance handling and the action result -> outcome mapping."""
from __future__ import annotations

import math

import numpy as np
import pytest
from action_msgs.msg import GoalStatus

from mka_msgs_py.contract import UR_JOINTS
from mka_ur5_inspire.arm.motion_result import MotionOutcome
from mka_ur5_inspire.arm.planner import GraspPlanner
from mka_ur5_inspire.arm.robot_model import Ur5Model
from mka_ur5_inspire.arm.ros.follow_joint_trajectory import (OUTCOME_CODES, make_goal,
                                                             result_from_action)
from mka_ur5_inspire.arm.scaled_controller import ScaledController, resolve_tolerances
from mka_ur5_inspire.arm.scaled_time import ScaledTime
from mka_ur5_inspire.arm.sim_backend import HOME_POSITIONS
from mka_ur5_inspire.arm.trajectory_checks import TrajectoryRejected

HOME = np.array(HOME_POSITIONS)


@pytest.fixture(scope="module")
def leg():
    return GraspPlanner(Ur5Model()).segment(HOME, HOME + np.array([0.2, 0, 0, 0, 0, 0]))


def test_scaled_time_advances_at_the_scaling():
    clock = ScaledTime()
    clock.start(10.0)
    assert clock.advance(11.0, 0.3) == pytest.approx(0.3)
    assert clock.advance(12.0, 0.0) == pytest.approx(0.3)
    assert clock.advance(13.0, 1.0) == pytest.approx(1.3)
    for bad in (1.5, -0.1, math.nan):
        with pytest.raises(ValueError):
            clock.advance(14.0, bad)


def test_tolerances_zero_means_default_negative_means_unchecked():
    tolerances = resolve_tolerances(UR_JOINTS, {"elbow_joint": 0.3, "wrist_1_joint": -1.0,
                                                "shoulder_pan_joint": 0.0}, 0.1)
    assert tolerances.tolist() == [0.1, 0.1, 0.3, math.inf, 0.1, 0.1]
    with pytest.raises(ValueError, match="unknown joints"):
        resolve_tolerances(UR_JOINTS, {"gripper": 0.1}, 0.1)


def test_the_controller_follows_the_scaling_and_succeeds_at_the_end(leg):
    controller = ScaledController(UR_JOINTS, HOME)
    controller.start(controller.validate(leg), controller.tolerances({}, {}, 0.0), 0.0)
    half = controller.step(leg.duration, 0.5)
    assert half.result is None and half.time_from_start_s == pytest.approx(leg.duration / 2)
    done = controller.step(2.0 * leg.duration, 0.5)
    assert done.result.outcome is MotionOutcome.SUCCEEDED and not controller.active
    np.testing.assert_allclose(controller.measured(), leg.final_positions)


def test_the_controller_rejects_a_start_away_from_the_arm(leg):
    controller = ScaledController(UR_JOINTS, HOME + 0.1)
    with pytest.raises(TrajectoryRejected, match="start_state"):
        controller.validate(leg)


def test_a_goal_time_of_zero_waits_for_the_goal_tolerance(leg):
    controller = ScaledController(UR_JOINTS, HOME)
    controller.start(controller.validate(leg), controller.tolerances({}, {}, 0.0), 0.0)
    controller.plant.disturbance = np.array([0.0, 0.15, 0.0, 0.0, 0.0, 0.0])  # path 0.2, goal 0.1
    assert controller.step(leg.duration + 100.0, 1.0).result is None, "0 = no time limit"
    controller.plant.disturbance = np.zeros(6)
    assert controller.step(leg.duration + 101.0, 1.0).result.succeeded


def test_result_codes_map_to_outcomes():
    assert result_from_action(GoalStatus.STATUS_SUCCEEDED, 0, "").succeeded
    assert result_from_action(GoalStatus.STATUS_ABORTED, -4, "elbow off").outcome is \
        MotionOutcome.PATH_TOLERANCE_VIOLATED
    assert result_from_action(GoalStatus.STATUS_CANCELED, 0, "").outcome is MotionOutcome.CANCELED
    assert result_from_action(GoalStatus.STATUS_ABORTED, 0, "program").outcome is \
        MotionOutcome.ABORTED
    assert result_from_action(GoalStatus.STATUS_ABORTED, -42, "?").outcome is MotionOutcome.ABORTED
    assert result_from_action(GoalStatus.STATUS_UNKNOWN, 0, "").outcome is MotionOutcome.LOST
    assert {outcome: result_from_action(GoalStatus.STATUS_ABORTED, code, "").outcome
            for outcome, code in OUTCOME_CODES.items() if code != 0} == \
        {outcome: outcome for outcome, code in OUTCOME_CODES.items() if code != 0}


def test_a_goal_carries_a_tolerance_for_every_joint(leg):
    goal = make_goal(leg, 0.1, 0.02, 1.5)
    assert [t.name for t in goal.path_tolerance] == list(UR_JOINTS)
    assert {t.position for t in goal.goal_tolerance} == {0.02}
    assert (goal.goal_time_tolerance.sec, goal.goal_time_tolerance.nanosec) == (1, 500_000_000)
    assert goal.trajectory.points[0].time_from_start.nanosec > 0
