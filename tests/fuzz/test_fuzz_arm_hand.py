"""driver_node, fake_arm_node, sim_cell_node and hand_node fuzzed through their real
callbacks: malformed PoseStamped targets, hand gestures/commands (JointState) and
FollowJointTrajectory goals never raise out of a callback, and never move anything: the
driver sends no trajectory (armed or disarmed) and plans nothing, the fake arm and the MuJoCo
cell reject the goal and start nothing, the hand is sent nothing.

``inf`` and -0.6 in a hand command are always among the examples: the first once raised
OverflowError in driver_node and hand_node, the second was rounded to -1 ("hold").
"""
from __future__ import annotations

import contextlib
from pathlib import Path

import numpy as np
import pytest
from hypothesis import example, given, settings, strategies as st
from rclpy.parameter import Parameter

from mka_msgs_py.contract import BASE_FRAME, HAND_ACTUATORS
from inprocess_nodes import Recorded
from malformed import (malformed_hand_commands, malformed_target_poses, malformed_trajectories,
                       stamp)
from ros_harness import ros_harness

pytestmark = pytest.mark.ros
FUZZ = settings.get_profile("fuzz")
DEMO_RECORDING = Path(__file__).resolve().parents[1] / "fixtures" / "recordings" / "demo"


class Calls:
    """Replaces methods of an object by recorders."""

    def __init__(self, target, *names: str) -> None:
        self.calls: list[tuple[str, tuple]] = []
        for name in names:
            setattr(target, name, self._recorder(name))

    def _recorder(self, name):
        return lambda *args, **kwargs: self.calls.append((name, args))


@contextlib.contextmanager
def _node(factory, **parameters):
    with ros_harness() as harness:
        node = factory(context=harness.context,
                       parameter_overrides=[Parameter(k, value=v) for k, v in parameters.items()])
        try:
            yield node
        finally:
            node.destroy_node()


@pytest.fixture(scope="module", params=[False, True], ids=["disarmed", "armed"])
def driver(request):
    from mka_ur5_inspire.driver_node import DriverNode

    with _node(DriverNode, backend="sim", motion_enabled=request.param,
               **{"hand.enabled": True, "hand.transport": "sim"}) as node:
        node.recorded = Recorded(node)
        node.moves = Calls(node.backend, "execute")
        assert node.armed is request.param and node.hand is not None
        yield node


def _stamped(node, msg):
    msg.header.stamp = stamp(node.get_clock().now().nanoseconds)
    return msg


def _assert_driver_idle(node) -> None:
    assert node.recorded.count() == 0, node.diagnostics.message     # no planned trajectory
    assert node.moves.calls == [] and node._worker is None           # nothing executed


def _inf_command():
    from sensor_msgs.msg import JointState

    return JointState(name=list(HAND_ACTUATORS), position=[float("inf")] + [500.0] * 5)


def _minus_point_six_command():
    from sensor_msgs.msg import JointState

    return JointState(name=list(HAND_ACTUATORS), position=[-0.6] + [500.0] * 5)


@settings(FUZZ, max_examples=80)
@given(data=st.data(), part=st.sampled_from(["pregrasp", "wrist"]))
def test_driver_malformed_target_poses(driver, data, part):
    driver._on_part(part, _stamped(driver, data.draw(malformed_target_poses(BASE_FRAME))))
    _assert_driver_idle(driver)


@settings(FUZZ, max_examples=80)
@example(msg=_inf_command(), part="close")
@example(msg=_minus_point_six_command(), part="preshape")
@given(msg=malformed_hand_commands(), part=st.sampled_from(["close", "preshape"]))
def test_driver_malformed_gestures(driver, msg, part):
    driver._on_part(part, _stamped(driver, msg))
    _assert_driver_idle(driver)


@pytest.fixture(scope="module")
def hand():
    from mka_ur5_inspire.hand_node import HandNode

    with _node(HandNode, transport="sim", sim_max_rate=5000.0) as node:
        assert node._connect()
        node.sent = Calls(node.hand, "set_angles", "set_speed", "set_force")
        yield node


@settings(FUZZ, max_examples=80)
@example(msg=_inf_command())
@example(msg=_minus_point_six_command())
@given(msg=malformed_hand_commands())
def test_hand_node_malformed_commands(hand, msg):
    hand.sent.calls.clear()
    hand._on_command(msg)
    assert hand.sent.calls == [], f"sent to the hand: {hand.sent.calls}"
    assert hand.diagnostics.level > 0


def _fake_arm_node():
    from mka_ur5_inspire.fake_arm_node import FakeArmNode

    return _node(FakeArmNode)


def _sim_cell_node():
    from mka_sim.sim_cell_node import SimCellNode

    return _node(SimCellNode, recording=str(DEMO_RECORDING), hand_tcp_port=0)


@pytest.fixture(scope="module", params=[_fake_arm_node, _sim_cell_node],
                ids=["fake_arm_node", "sim_cell_node"])
def arm_stand_in(request):
    """A node serving the UR driver's trajectory interface (the kinematic fake arm or the
    MuJoCo cell), its controller's ``start`` recorded."""
    with request.param() as node:
        node.moves = Calls(node.controller, "start")
        yield node


@settings(FUZZ, max_examples=100)
@given(data=st.data())
def test_arm_stand_ins_reject_malformed_trajectory_goals(arm_stand_in, data):
    from control_msgs.action import FollowJointTrajectory
    from rclpy.action import GoalResponse

    node = arm_stand_in
    current = np.asarray(node.controller.measured(), dtype=float)
    trajectory = data.draw(malformed_trajectories(current, node.server.config.start_tolerance))
    node.moves.calls.clear()
    response = node.server._on_goal(FollowJointTrajectory.Goal(trajectory=trajectory))
    assert response == GoalResponse.REJECT, node.diagnostics.message
    assert node.moves.calls == []
    assert node.diagnostics.level > 0 and "unexpected" not in node.diagnostics.message
