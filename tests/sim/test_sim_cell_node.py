"""sim_cell_node over ROS: the UR driver's action interface executes in physics, the hand
answers the Inspire driver over Modbus TCP, and bad world inputs are refused while the node
keeps running."""
from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
from diagnostic_msgs.msg import DiagnosticArray
from rclpy.parameter import Parameter

from mka_msgs_py.diagnostics import status_values
from mka_ur5_inspire.arm.backend import MotionFailed
from mka_ur5_inspire.arm.motion_result import MotionOutcome
from mka_ur5_inspire.arm.planner import GraspPlanner
from mka_ur5_inspire.arm.robot_model import Ur5Model
from mka_ur5_inspire.arm.ros.ur_driver_backend import RosUrDriverBackend, RosUrDriverConfig
from mka_ur5_inspire.hand.factory import HandConfig, open_hand
from mka_ur5_inspire.hand.outcomes import HandOutcome
from mka_sim.sim_cell_node import SimCellNode
from mka_sim.closed_loop import load_closed_loop_config
from ros_harness import ros_harness, wait_for

pytestmark = pytest.mark.ros

REPO = Path(__file__).resolve().parents[2]
DEMO = REPO / "tests" / "fixtures" / "recordings" / "demo"
START = np.array(load_closed_loop_config().initial_arm)  # sim_cell_node's start after a reset
STEP = np.array([0.1, -0.05, 0.08, 0.0, 0.0, 0.1])


class SimCell:
    """sim_cell_node + a client node with the ros_ur_driver backend and its diagnostics."""

    def __init__(self, harness, **parameters):
        overrides = {"recording": str(DEMO), "hand_tcp_port": 0, **parameters}
        self.node = harness.add(SimCellNode(
            context=harness.context,
            parameter_overrides=[Parameter(k, value=v) for k, v in overrides.items()]))
        self.client = harness.node("sim_client")
        self.statuses: list[dict[str, str]] = []
        self.messages: list[str] = []
        self.client.create_subscription(DiagnosticArray, "/diagnostics", self._on_status, 50)
        self.backend = RosUrDriverBackend(RosUrDriverConfig(), node=self.client)
        self.backend.connect()
        harness.add_cleanup(self.backend.close)

    def _on_status(self, msg: DiagnosticArray) -> None:
        for status in msg.status:
            if "sim_cell_node" in status.name:
                self.statuses.append(dict(status_values(status)))
                self.messages.append(status.message)

    def said(self, text: str) -> bool:
        return any(text in message for message in self.messages)


@pytest.fixture(scope="module")
def planner():
    return GraspPlanner(Ur5Model())


def test_a_short_trajectory_runs_in_physics_and_one_away_from_the_arm_is_rejected(planner):
    with ros_harness() as harness:
        cell = SimCell(harness)
        assert wait_for(lambda: cell.backend.ready() is None, 15.0), cell.backend.ready()
        start = cell.backend.state().positions
        np.testing.assert_allclose(start, START, atol=0.02)
        leg = planner.segment(start, start + STEP)
        cell.backend.execute(leg)
        assert wait_for(lambda: not cell.backend.state().active, 20.0)
        state = cell.backend.state()
        assert state.result.outcome is MotionOutcome.SUCCEEDED, state.result
        np.testing.assert_allclose(cell.node.world.arm_positions(), leg.final_positions,
                                   atol=0.02)  # the simulated joints, not a kinematic copy
        away = planner.segment(state.positions + 0.2, state.positions + STEP)
        with pytest.raises(MotionFailed, match="rejected"):
            cell.backend.execute(away)
        assert cell.backend.state().result.outcome is MotionOutcome.REJECTED
        assert wait_for(lambda: cell.said("goal rejected: start_state"), 5.0)


def test_the_inspire_driver_closes_the_mujoco_hand_over_modbus():
    with ros_harness() as harness:
        cell = SimCell(harness)
        assert wait_for(lambda: any("hand_port" in s for s in cell.statuses), 10.0)
        port = int(next(s["hand_port"] for s in cell.statuses if "hand_port" in s))
        hand = open_hand(HandConfig(transport="modbus", host="127.0.0.1", tcp_port=port))
        try:
            assert hand.ready() is None
            assert hand.open().outcome is HandOutcome.REACHED
            result = hand.close_to([500] * 6, 500, 4.0)
            assert result.outcome is HandOutcome.REACHED, result
            assert all(abs(a - 500) <= 15 for a in result.angles)
            assert np.all(cell.node.world.physics.hand_angles() > 0.3)
        finally:
            hand.close()


def test_bad_world_inputs_are_refused_with_the_reason_and_the_node_keeps_running():
    with ros_harness() as harness:
        cell = SimCell(harness)
        frames = cell.node.world.placements.count
        for name, value, reason in (("frame_index", frames, f"0..{frames - 1}"),
                                    ("frame_index", -1, f"0..{frames - 1}"),
                                    ("task", "Press Kettle", "not simulated")):
            (result,) = cell.node.set_parameters([Parameter(name, value=value)])
            assert not result.successful and reason in result.reason, result.reason
        assert wait_for(lambda: cell.said("refused"), 5.0)
        assert cell.node.world.frame_index == 0
        result = cell.node.set_parameters_atomically([Parameter("frame_index", value=frames - 1),
                                                      Parameter("task", value="Press Drill")])
        assert result.successful, result.reason
        assert wait_for(lambda: any(s.get("frame_index") == str(frames - 1)
                                    and s.get("task") == "press_drill"
                                    for s in cell.statuses), 5.0), "still running, reset"
