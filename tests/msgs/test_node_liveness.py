"""Every node of the cell shows it is alive on /diagnostics at >= 1 Hz while idle (a node
that published only on events looked the same dead or idle)."""
from __future__ import annotations

import time
from collections import Counter

import pytest
from diagnostic_msgs.msg import DiagnosticArray
from rclpy.parameter import Parameter

from ros_harness import REPO, ros_harness

pytestmark = pytest.mark.ros
CHECKPOINT = REPO / "tests" / "fixtures" / "checkpoints" / "cmka_synthetic_reference.pt"
BAG = REPO / "tests" / "fixtures" / "recordings" / "demo"


def _nodes():
    from mka_grasp.grasp_node import GraspNode
    from mka_perception.fake_camera_node import FakeCameraNode
    from mka_perception.keypoint_node import KeypointNode
    from mka_ur5_inspire.driver_node import DriverNode
    from mka_ur5_inspire.fake_arm_node import FakeArmNode
    from mka_ur5_inspire.hand_node import HandNode
    from mka_sim.sim_cell_node import SimCellNode

    return [
        (KeypointNode, {"checkpoint": str(CHECKPOINT)}),
        (GraspNode, {}),
        (DriverNode, {"backend": "sim", "hand.enabled": True, "hand.transport": "sim"}),
        (FakeArmNode, {"publish_rate_hz": 5.0}),
        (HandNode, {"transport": "sim", "state_rate_hz": 2.0}),
        (SimCellNode, {"recording": str(BAG), "hand_tcp_port": 0, "publish_rate_hz": 25.0,
                       "action_name": "/liveness_sim/follow_joint_trajectory",
                       "joint_states_topic": "/liveness_sim/joint_states"}),
        # a finished, unlooped replay: the node has nothing left to do
        (FakeCameraNode, {"bag_path": str(BAG), "loop": False, "rate": 100.0,
                          "diagnostics_period_s": 100.0}),
    ]


def test_every_node_reports_at_least_once_a_second_while_idle():
    with ros_harness() as harness:
        seen: Counter = Counter()
        harness.node("liveness_listener").create_subscription(
            DiagnosticArray, "/diagnostics",
            lambda msg: seen.update(s.name for s in msg.status), 100)
        nodes = [harness.add(cls(context=harness.context,
                                 parameter_overrides=[Parameter(k, value=v) for k, v in p.items()]))
                 for cls, p in _nodes()]
        names = [node.get_fully_qualified_name() for node in nodes]
        time.sleep(2.0)                            # start-up reports and discovery
        before = Counter(seen)
        time.sleep(3.5)
        counts = {name: seen[name] - before[name] for name in names}
    assert all(count >= 3 for count in counts.values()), counts


def test_start_up_errors_are_not_hidden_by_ready():
    """driver_node published OK "ready" right after its start-up ERRORs; the hand that did
    not open (and the fake arm's missing recording) stand until they clear."""
    from mka_ur5_inspire.driver_node import DriverNode
    from mka_ur5_inspire.fake_arm_node import FakeArmNode
    from mka_msgs_py.diagnostics import ERROR

    with ros_harness() as harness:
        driver = DriverNode(context=harness.context, parameter_overrides=[
            Parameter("backend", value="sim"), Parameter("hand.enabled", value=True),
            Parameter("hand.transport", value="serial"),
            Parameter("hand.port", value="/dev/mka-no-such-hand")])
        assert driver.diagnostics.level == ERROR, driver.diagnostics.message
        assert "not ready: hand enabled but not connected" in driver.diagnostics.message
        fake = FakeArmNode(context=harness.context, parameter_overrides=[
            Parameter("replay_bag", value="/nonexistent/bag")])
        assert fake.diagnostics.level == ERROR
        assert fake.diagnostics.message.startswith("replay disabled")
        driver.destroy_node()
        fake.destroy_node()
