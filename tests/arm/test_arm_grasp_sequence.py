"""Grasp sequence on the sim backend with a scripted hand: order, stop, stale state, hand faults."""
from __future__ import annotations

import threading
import time
from types import SimpleNamespace

import numpy as np
import pytest

from mka_msgs_py.contract import UR_JOINTS
from mka_ur5_inspire.arm.grasp_sequence import GraspSequence, Phase, SequenceConfig
from mka_ur5_inspire.arm.limits import ArmLimits
from mka_ur5_inspire.arm.planner import GraspPlanner
from mka_ur5_inspire.arm.robot_model import Ur5Model
from mka_ur5_inspire.arm.sim_backend import HOME_POSITIONS, SimBackend, SimBackendConfig

HOME = np.array(HOME_POSITIONS)
PRESHAPE = (1000, 1000, 1000, 1000, 600, 400)
CLOSED = (0, 0, 0, 300, 500, 400)


class ScriptedHand:
    """Records calls; ``close_outcome`` is what closing to the grasp gesture reports."""

    def __init__(self, close_outcome: str = "force_limited"):
        self.calls: list[tuple] = []
        self.close_outcome = close_outcome

    def open(self):
        self.calls.append(("open",))
        return SimpleNamespace(outcome="reached")

    def close_to(self, target, force_limit, timeout_s):
        self.calls.append(("close_to", tuple(target)))
        return SimpleNamespace(outcome="reached" if tuple(target) == PRESHAPE
                               else self.close_outcome)


@pytest.fixture(scope="module")
def plan():
    model = Ur5Model()
    planner = GraspPlanner(model, ArmLimits(speed_scale=1.0, max_acceleration=(6.0,) * 6,
                                            max_jerk=(60.0,) * 6))
    grasp = model.fk_flange(HOME)
    grasp[:3, 3] += (0.03, -0.03, -0.03)
    pregrasp = grasp.copy()
    pregrasp[2, 3] += 0.03
    return planner.plan_grasp(HOME, pregrasp, grasp)


def make(hand, backend=None):
    backend = backend or SimBackend()
    backend.connect()
    phases = []
    sequence = GraspSequence(backend, hand, UR_JOINTS, SequenceConfig(),
                             on_phase=lambda phase, message, values: phases.append(phase))
    return sequence, backend, phases


def test_full_sequence_orders_hand_and_arm(plan):
    hand = ScriptedHand()
    sequence, backend, phases = make(hand)
    assert sequence.run(plan, PRESHAPE, CLOSED) is Phase.DONE
    assert phases == [Phase.OPENING, Phase.PRESHAPING, Phase.APPROACHING, Phase.DESCENDING,
                      Phase.CLOSING, Phase.LIFTING, Phase.DONE]
    assert hand.calls == [("open",), ("close_to", PRESHAPE), ("close_to", CLOSED)]
    np.testing.assert_allclose(backend.state().positions, plan.lift.final_positions, atol=1e-9)


def test_without_hand_only_the_arm_moves(plan):
    sequence, backend, phases = make(None)
    assert sequence.run(plan, PRESHAPE, CLOSED) is Phase.DONE
    assert Phase.CLOSING not in phases


def test_stop_mid_motion_halts_the_arm(plan):
    sequence, backend, phases = make(ScriptedHand())
    worker = threading.Thread(target=sequence.run, args=(plan, PRESHAPE, CLOSED))
    worker.start()
    deadline = time.monotonic() + 5.0
    while sequence.phase is not Phase.APPROACHING and time.monotonic() < deadline:
        time.sleep(0.005)
    time.sleep(plan.approach.duration / 3)
    sequence.stop()
    worker.join(timeout=5.0)
    assert sequence.phase is Phase.STOPPED
    halted = backend.state().positions
    time.sleep(0.1)
    np.testing.assert_allclose(backend.state().positions, halted)
    assert not np.allclose(halted, plan.approach.final_positions, atol=1e-3)
    assert Phase.DESCENDING not in phases


def test_stale_joint_states_refuse_motion(plan):
    frozen_clock = SimBackend(SimBackendConfig(), clock=lambda: 0.0)
    sequence, backend, phases = make(None, frozen_clock)
    assert sequence.run(plan, None, None) is Phase.FAILED
    np.testing.assert_allclose(backend.state().positions, HOME)


def test_start_far_from_measured_state_is_refused(plan):
    elsewhere = SimBackend(SimBackendConfig(initial_positions=tuple(HOME + 0.2)))
    sequence, backend, phases = make(None, elsewhere)
    assert sequence.run(plan, None, None) is Phase.FAILED
    np.testing.assert_allclose(backend.state().positions, HOME + 0.2)


def test_hand_stall_at_grasp_aborts_before_lifting(plan):
    sequence, backend, phases = make(ScriptedHand(close_outcome="stalled"))
    assert sequence.run(plan, PRESHAPE, CLOSED) is Phase.FAILED
    assert Phase.LIFTING not in phases
    np.testing.assert_allclose(backend.state().positions, plan.grasp.final_positions, atol=1e-9)


class FailingHand(ScriptedHand):
    """A hand whose bus dies while closing (what a TransportError looks like)."""

    def close_to(self, target, force_limit, timeout_s):
        if tuple(target) == CLOSED:
            raise RuntimeError("io_error: /dev/ttyUSB0: Write timeout")
        return super().close_to(target, force_limit, timeout_s)


def test_hand_bus_failure_fails_the_sequence_and_never_lifts(plan):
    messages = []
    backend = SimBackend()
    backend.connect()
    sequence = GraspSequence(backend, FailingHand(), UR_JOINTS, SequenceConfig(),
                             on_phase=lambda phase, message, values: messages.append(
                                 (phase, message)))
    assert sequence.run(plan, PRESHAPE, CLOSED) is Phase.FAILED
    phase, message = messages[-1]
    assert phase is Phase.FAILED and "hand closing_hand failed: RuntimeError: io_error" in message
    assert Phase.LIFTING not in [p for p, _ in messages]
    assert not sequence.busy
    np.testing.assert_allclose(backend.state().positions, plan.grasp.final_positions, atol=1e-9)
