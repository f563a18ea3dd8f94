"""Grasp sequence on the sim backend with a scripted hand: order, stop at every point,
stale state, hand faults, no exception lost in a thread."""
from __future__ import annotations

import threading
import time
from types import SimpleNamespace

import numpy as np
import pytest

from mka_msgs_py.contract import UR_JOINTS
from mka_ur5_inspire.arm.grasp_sequence import (CHECKPOINTS, FailureCause, GraspSequence,
                                                Phase, SequenceConfig, SequenceError)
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

    def stop(self):
        self.calls.append(("stop",))

    def resume(self):
        self.calls.append(("resume",))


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


class RecordingBackend(SimBackend):
    """The sim arm, counting the trajectories it was asked to execute."""

    def __init__(self):
        super().__init__()
        self.executed = 0

    def execute(self, trajectory):
        self.executed += 1
        super().execute(trajectory)


def _stopped_without_motion(sequence, backend, hand, phases):
    assert sequence.phase is Phase.STOPPED and phases[-1] is Phase.STOPPED
    assert backend.executed == 0
    np.testing.assert_allclose(backend.state().positions, HOME)
    assert ("stop",) in hand.calls and ("open",) not in hand.calls


@pytest.mark.parametrize("checkpoint", CHECKPOINTS)
def test_a_stop_at_a_start_checkpoint_wins(plan, checkpoint):
    """Issue 13 item 2: a stop between reserving and the thread, or between the thread's
    start and the run, is never erased: the run ends STOPPED before any motion."""
    hand = ScriptedHand()
    sequence, backend, phases = make(hand, RecordingBackend())
    sequence.checkpoint = lambda name: sequence.stop() if name == checkpoint else None
    sequence.reserve()
    worker = threading.Thread(target=sequence.run_reserved, args=(plan, PRESHAPE, CLOSED))
    worker.start()
    worker.join(timeout=10.0)
    _stopped_without_motion(sequence, backend, hand, phases)
    assert sequence.stopped, "the worker must never clear the stop flag"


def test_a_stop_before_the_start_refuses_the_run(plan):
    hand = ScriptedHand()
    sequence, backend, phases = make(hand, RecordingBackend())
    sequence.stop()
    with pytest.raises(SequenceError, match="fresh enable"):
        sequence.run(plan, PRESHAPE, CLOSED)
    assert backend.executed == 0 and not sequence.busy and phases == []
    sequence.rearm()
    assert ("resume",) in hand.calls
    assert sequence.run(plan, PRESHAPE, CLOSED) is Phase.DONE


@pytest.mark.parametrize("at", [Phase.OPENING, Phase.PRESHAPING, Phase.APPROACHING,
                                Phase.DESCENDING, Phase.CLOSING, Phase.LIFTING])
def test_a_stop_at_every_phase_change_wins(plan, at):
    """Between legs and before every hand step: nothing after the stop moves."""
    backend = RecordingBackend()
    backend.connect()
    hand = ScriptedHand()
    phases = []

    def on_phase(phase, message, values):
        phases.append(phase)
        if phase is at:
            sequence.stop()

    sequence = GraspSequence(backend, hand, UR_JOINTS, SequenceConfig(), on_phase=on_phase)
    assert sequence.run(plan, PRESHAPE, CLOSED) is Phase.STOPPED
    legs_done = {Phase.OPENING: 0, Phase.PRESHAPING: 0, Phase.APPROACHING: 0,
                 Phase.DESCENDING: 1, Phase.CLOSING: 2, Phase.LIFTING: 2}[at]
    hand_steps_done = {Phase.OPENING: 0, Phase.PRESHAPING: 1, Phase.APPROACHING: 2,
                       Phase.DESCENDING: 2, Phase.CLOSING: 2, Phase.LIFTING: 3}[at]
    assert backend.executed == legs_done
    assert phases[-2:] == [at, Phase.STOPPED]
    assert len([c for c in hand.calls if c[0] != "stop"]) == hand_steps_done
    assert sequence.stopped


class StopWhileClosing(ScriptedHand):
    """Stops the sequence from inside the hand motion (a stop while the hand moves)."""

    sequence: GraspSequence

    def close_to(self, target, force_limit, timeout_s):
        if tuple(target) == CLOSED:
            self.sequence.stop()
            return SimpleNamespace(outcome="stopped")
        return super().close_to(target, force_limit, timeout_s)


def test_a_stop_while_the_hand_moves_halts_hand_and_arm(plan):
    hand = StopWhileClosing()
    sequence, backend, phases = make(hand, RecordingBackend())
    hand.sequence = sequence
    assert sequence.run(plan, PRESHAPE, CLOSED) is Phase.STOPPED
    assert ("stop",) in hand.calls and Phase.LIFTING not in phases
    assert backend.executed == 2


def test_a_second_reservation_is_refused(plan):
    sequence, backend, phases = make(None)
    sequence.reserve()
    with pytest.raises(SequenceError, match="already running"):
        sequence.reserve()
    with pytest.raises(SequenceError, match="still ending"):
        sequence.rearm()
    sequence.release()
    sequence.reserve()


class BrokenBackend(SimBackend):
    def execute(self, trajectory):
        raise KeyError("a bug in a backend")


def test_an_unexpected_exception_ends_the_run_as_failed_and_is_reported(plan):
    seen = []
    backend = BrokenBackend()
    backend.connect()
    messages = []
    sequence = GraspSequence(backend, None, UR_JOINTS, SequenceConfig(),
                             on_phase=lambda phase, message, values: messages.append(
                                 (phase, message)),
                             on_exception=seen.append)
    assert sequence.run(plan, None, None) is Phase.FAILED
    assert messages[-1][0] is Phase.FAILED and "internal error: KeyError" in messages[-1][1]
    assert isinstance(seen[0], KeyError) and not sequence.busy


class UnstoppableHand(ScriptedHand):
    def stop(self):
        raise RuntimeError("io_error: port gone")


def test_stop_never_raises_and_still_halts_the_arm(plan):
    sequence, backend, phases = make(UnstoppableHand())
    errors = sequence.stop()
    assert errors == ["hand stop failed: RuntimeError: io_error: port gone"]
    assert sequence.stopped


def _failure_cause(plan, hand, backend=None) -> str:
    """The ``cause`` value of the FAILED report of one run."""
    backend = backend or SimBackend()
    backend.connect()
    reports = []
    sequence = GraspSequence(backend, hand, UR_JOINTS, SequenceConfig(),
                             on_phase=lambda phase, message, values: reports.append(
                                 (phase, dict(values))))
    assert sequence.run(plan, PRESHAPE if hand else None, CLOSED if hand else None) is Phase.FAILED
    phase, values = reports[-1]
    return values["cause"]


def test_a_failed_run_says_whether_the_world_or_something_else_stopped_it(plan):
    """A stalled hand (blocked by the tool) is physical; a hand bus fault or stale joint
    states are not: the cell reports the first as a missed grasp, the others as failures."""
    assert _failure_cause(plan, ScriptedHand(close_outcome="stalled")) == FailureCause.PHYSICAL.value
    assert _failure_cause(plan, FailingHand()) == FailureCause.OTHER.value
    frozen_clock = SimBackend(SimBackendConfig(), clock=lambda: 0.0)
    assert _failure_cause(plan, None, frozen_clock) == FailureCause.OTHER.value
