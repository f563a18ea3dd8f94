"""hand_node through rclpy with the simulated hand: state, commands, diagnostics."""
from __future__ import annotations

import contextlib

import pytest
from diagnostic_msgs.msg import DiagnosticArray
from rclpy.parameter import Parameter
from sensor_msgs.msg import JointState

from mka_msgs_py.contract import HAND_ACTUATORS
from mka_msgs_py.diagnostics import ERROR, status_level
from tests.ros_harness import ros_harness, run_node, wait_for

pytestmark = pytest.mark.ros


class Probe:
    """Collects hand state and hand_node diagnostics."""

    def __init__(self, harness, state_topic: str) -> None:
        self.node = harness.node("hand_probe")
        self.states: list[JointState] = []
        self.diagnostics: list = []
        self.node.create_subscription(JointState, state_topic, self.states.append, 10)
        self.node.create_subscription(DiagnosticArray, "/diagnostics", self._on_diagnostics, 10)
        self.command = self.node.create_publisher(JointState, "/hand_node/command", 10)

    def _on_diagnostics(self, array: DiagnosticArray) -> None:
        self.diagnostics += [s for s in array.status if "hand_node" in s.name]

    def send(self, names, positions, efforts=()) -> None:
        message = JointState(name=list(names), position=[float(p) for p in positions],
                             effort=[float(e) for e in efforts])
        self.command.publish(message)


@contextlib.contextmanager
def hand_node(harness, **parameters):
    """An in-process HandNode on the harness executor, destroyed (hand closed) on exit."""
    from mka_ur5_inspire.hand_node import HandNode

    overrides = [Parameter(name, value=value) for name, value in
                 {"transport": "sim", "sim_max_rate": 5000.0, "state_rate_hz": 50.0, **parameters}.items()]
    node = harness.add(HandNode(context=harness.context, parameter_overrides=overrides))
    try:
        yield node
    finally:
        harness.executor.remove_node(node)
        node.destroy_node()


def test_state_commands_and_force_stop():
    with ros_harness() as harness, hand_node(harness, sim_object_positions=[-1, -1, -1, 400, -1, -1]) as node:
        probe = Probe(harness, "/hand_node/state")
        assert wait_for(lambda: probe.states, timeout=10)
        state = probe.states[-1]
        assert list(state.name) == list(HAND_ACTUATORS) and list(state.position) == [1000.0] * 6
        probe.send(HAND_ACTUATORS, [200] * 6, efforts=[300] * 6)
        assert wait_for(lambda: probe.states[-1].position[0] == 200.0 and probe.states[-1].effort[3] >= 300,
                        timeout=10)
        assert probe.states[-1].position[3] == 400.0
        assert node.hand.read_status().names[3] == "force_reached"


def test_bad_command_and_failing_bus_reported_not_fatal():
    with ros_harness() as harness, hand_node(harness, timeout_s=0.05, retries=1) as node:
        probe = Probe(harness, "/hand_node/state")
        assert wait_for(lambda: probe.states, timeout=10)
        probe.send(["index", "pinky"], [0, 0])
        assert wait_for(lambda: any("unknown hand actuators" in s.message for s in probe.diagnostics))
        node.hand.simulation.faults.disconnected = True
        assert wait_for(lambda: any(status_level(s) == ERROR and "readback failed" in s.message
                                    for s in probe.diagnostics))
        node.hand.simulation.faults.clear()
        count = len(probe.states)
        assert wait_for(lambda: len(probe.states) > count + 3)


def test_missing_serial_port_reported():
    with ros_harness() as harness, hand_node(harness, transport="serial", port="/dev/no-such-inspire",
                                             reconnect_period_s=0.2):
        probe = Probe(harness, "/hand_node/state")
        assert wait_for(lambda: any("cannot open hand" in s.message for s in probe.diagnostics))
        assert not probe.states


def test_installed_hand_node_runs_with_simulated_hand():
    with ros_harness() as harness:
        probe = Probe(harness, "/hand_node/state")
        with run_node("mka_ur5_inspire", "hand_node",
                      ["--ros-args", "-p", "transport:=sim", "-p", "state_rate_hz:=20.0"]) as process:
            assert wait_for(lambda: probe.states, timeout=20), process.stdout
            probe.send(["index"], [500])
            assert wait_for(lambda: probe.states[-1].position[3] == 500.0, timeout=10)
            assert probe.states[-1].position[0] == 1000.0
