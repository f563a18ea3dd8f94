"""The ``ros_ur_driver`` backend against fake_arm_node, both in-process, through the
FollowJointTrajectory action: speed scaling, rejection, tolerances, cancel on stop and the
robot program state, each seen as a typed outcome by the backend and the grasp sequence."""
from __future__ import annotations

import gc
import threading
import time

import numpy as np
import pytest
from diagnostic_msgs.msg import DiagnosticArray
from rclpy.parameter import Parameter

from mka_msgs_py.contract import UR_JOINTS
from mka_ur5_inspire.arm.backend import MotionFailed
from mka_ur5_inspire.arm.grasp_sequence import GraspSequence, Phase, SequenceConfig
from mka_ur5_inspire.arm.motion_result import MotionOutcome
from mka_ur5_inspire.arm.planner import GraspPlan, GraspPlanner
from mka_ur5_inspire.arm.robot_model import Ur5Model
from mka_ur5_inspire.arm.ros.ur_driver_backend import RosUrDriverBackend, RosUrDriverConfig
from mka_ur5_inspire.arm.sim_backend import HOME_POSITIONS
from mka_ur5_inspire.fake_arm_node import FakeArmNode
from ros_harness import ros_harness, wait_for

pytestmark = pytest.mark.ros

HOME = np.array(HOME_POSITIONS)
STEP = np.array([0.12, -0.08, 0.1, 0.0, 0.0, 0.15])


@pytest.fixture(scope="module")
def planner():
    return GraspPlanner(Ur5Model())


class Cell:
    """fake_arm_node + a client node holding the backend, with the fake's diagnostics."""

    def __init__(self, harness, config: RosUrDriverConfig = RosUrDriverConfig(), **fake):
        overrides = [Parameter(name, value=value) for name, value in fake.items()]
        self.fake = harness.add(FakeArmNode(context=harness.context,
                                            parameter_overrides=overrides))
        self.node = harness.node("arm_client")
        self.messages: list[str] = []
        self.node.create_subscription(
            DiagnosticArray, "/diagnostics",
            lambda msg: self.messages.extend(s.message for s in msg.status
                                             if "fake_arm_node" in s.name), 50)
        self.backend = RosUrDriverBackend(config, node=self.node)
        self.backend.connect()
        harness.add_cleanup(self.backend.close)

    def wait_ready(self) -> None:
        assert wait_for(lambda: self.backend.ready() is None, 15.0), self.backend.ready()

    def set(self, **values) -> None:
        results = self.fake.set_parameters([Parameter(k, value=v) for k, v in values.items()])
        assert all(r.successful for r in results), results

    def finished(self, timeout: float = 20.0):
        assert wait_for(lambda: not self.backend.state().active, timeout)
        return self.backend.state()

    def said(self, text: str) -> bool:
        return any(text in message for message in self.messages)


def test_a_leg_succeeds_with_goal_tolerances_and_holds_there(planner):
    with ros_harness() as harness:
        cell = Cell(harness)
        cell.wait_ready()
        leg = planner.segment(HOME, HOME + STEP)
        cell.backend.execute(leg)
        state = cell.finished()
        assert state.result.outcome is MotionOutcome.SUCCEEDED
        np.testing.assert_allclose(state.positions, leg.final_positions, atol=1e-6)
        assert wait_for(lambda: cell.said("goal succeeded"), 5.0)


def test_speed_scaling_at_30_percent_slows_the_leg_and_the_sequence_still_succeeds(planner):
    """At 0.3 each leg takes 1/0.3 of its duration; the sequence judges progress in
    trajectory time, so a motion margin far below that stretch is no failure."""
    with ros_harness() as harness:
        cell = Cell(harness, speed_scaling=0.3)
        cell.wait_ready()
        assert wait_for(lambda: cell.backend.state().speed_scaling == pytest.approx(0.3), 5.0)
        a, b = HOME + STEP, HOME + 2 * STEP
        plan = GraspPlan(planner.segment(HOME, a), planner.segment(a, b), planner.segment(b, a))
        # 1 s of trajectory time is 3.3 s of wall time at 0.3: room for a loaded machine's
        # late result, yet far below each leg's stretch (duration / 0.3 - duration).
        margin_s = 1.0
        said: list[str] = []
        sequence = GraspSequence(cell.backend, None, UR_JOINTS,
                                 SequenceConfig(motion_margin_s=margin_s),
                                 on_phase=lambda phase, message, values: said.append(message))
        started = time.monotonic()
        assert sequence.run(plan, None, None) is Phase.DONE, said
        elapsed = time.monotonic() - started
        total = sum(leg.duration for leg in plan.segments)
        assert elapsed > total / 0.3 * 0.9, "the legs ran faster than the scaling allows"
        assert elapsed > total + 3 * margin_s, "a wall-clock deadline would have failed this run"
        np.testing.assert_allclose(cell.backend.state().positions, a, atol=1e-6)


class StateAges:
    """Samples the backend's joint-state age (s) from a thread until stopped."""

    def __init__(self, backend: RosUrDriverBackend, period_s: float = 0.005) -> None:
        self.ages: list[float] = []
        self._backend, self._period_s = backend, period_s
        self._done = threading.Event()
        self._thread = threading.Thread(target=self._sample, daemon=True)
        self._thread.start()

    def _sample(self) -> None:
        while not self._done.wait(self._period_s):
            self.ages.append(time.monotonic() - self._backend.state().stamp_s)

    def stop(self) -> float:
        """Stop sampling; returns the oldest age seen."""
        self._done.set()
        self._thread.join()
        return max(self.ages)


def out_back_out(planner) -> GraspPlan:
    """Three legs of a few seconds: home -> a -> home -> a."""
    a = HOME + 2 * STEP
    return GraspPlan(planner.segment(HOME, a), planner.segment(a, HOME), planner.segment(HOME, a))


def test_joint_states_stay_fresh_through_a_sequence_with_the_shipped_timeout(planner):
    """Regression: in this one process the fake arm's 125 Hz states used to reach the
    backend with gaps of 0.2-0.9 s (the harness's multi-threaded executor re-queued ready
    callbacks), beyond the shipped 0.5 s timeout. A three-leg sequence now runs with the
    shipped freshness rule and the state never gets that old."""
    with ros_harness() as harness:
        cell = Cell(harness)
        cell.wait_ready()
        plan = out_back_out(planner)
        config = SequenceConfig()
        assert config.state_timeout_s == cell.backend.config.state_timeout_s == 0.5
        ages = StateAges(cell.backend)
        said: list[str] = []
        phase = GraspSequence(cell.backend, None, UR_JOINTS, config,
                              on_phase=lambda _, message, __: said.append(message)).run(
            plan, None, None)
        oldest = ages.stop()
        assert phase is Phase.DONE, said
        assert oldest < config.state_timeout_s, f"joint state {oldest:.3f} s old"
        assert cell.backend.ready() is None


def test_the_harness_hands_each_ready_callback_out_once(planner):
    """Regression for the cause of the stale states: rclpy 7.1.6's MultiThreadedExecutor
    handed the fake arm's control timer out again on every wake-up until its pool started
    it (several hand-outs per run, hundreds queued). On the harness's executor each
    hand-out of the timer is one run of it."""
    with ros_harness() as harness:
        cell = Cell(harness)
        cell.wait_ready()
        (control,) = [timer for timer in cell.fake.timers if timer.callback == cell.fake._tick]
        runs: list[float] = []
        handed: list[object] = []
        tick, wait_for_ready = control.callback, harness.executor.wait_for_ready_callbacks

        def counted_tick() -> None:
            runs.append(time.monotonic())
            tick()

        def counted_wait(*args, **kwargs):
            task, entity, node = wait_for_ready(*args, **kwargs)
            if entity is control:
                handed.append(task)
            return task, entity, node

        control.callback = counted_tick
        harness.executor.wait_for_ready_callbacks = counted_wait
        cell.backend.execute(planner.segment(HOME, HOME + STEP))
        cell.finished()
        harness.executor.wait_for_ready_callbacks = wait_for_ready
        control.callback = tick
        assert len(runs) > 50, "the control timer hardly ran during the leg"
        assert len(handed) <= len(runs) + 1, (
            f"{len(handed)} hand-outs for {len(runs)} runs of the control timer")


def test_a_goal_starting_away_from_the_arm_is_rejected(planner):
    with ros_harness() as harness:
        cell = Cell(harness)
        cell.wait_ready()
        away = planner.segment(HOME + np.array([0.2, 0, 0, 0, 0, 0]), HOME + STEP)
        with pytest.raises(MotionFailed) as failure:
            cell.backend.execute(away)
        assert failure.value.result.outcome is MotionOutcome.REJECTED
        assert cell.backend.state().result.outcome is MotionOutcome.REJECTED
        assert not cell.backend.state().active
        assert wait_for(lambda: cell.said("goal rejected: start_state"), 5.0)
        np.testing.assert_allclose(cell.backend.state().positions, HOME, atol=1e-9)


def start_leg(cell: Cell, planner, underway_s: float):
    """Execute home -> home + 2 STEP and return the leg once ``underway_s`` of it has run."""
    leg = planner.segment(HOME, HOME + 2 * STEP)
    cell.backend.execute(leg)
    assert wait_for(lambda: (cell.backend.state().time_from_start_s or 0.0) > underway_s, 5.0)
    return leg


def assert_holds_short_of(cell: Cell, leg) -> None:
    """After the goal ended, the arm stays where it stopped, well short of the leg's end."""
    time.sleep(0.2)
    held = cell.backend.state().positions
    time.sleep(0.3)
    np.testing.assert_allclose(cell.backend.state().positions, held, atol=1e-9)
    assert np.abs(held - leg.final_positions).max() > 0.05


def test_leaving_the_path_tolerance_aborts_and_the_arm_holds(planner):
    with ros_harness() as harness:
        cell = Cell(harness)
        cell.wait_ready()
        leg = start_leg(cell, planner, underway_s=0.2)
        cell.set(disturbance=[0.0, 0.0, 0.15, 0.0, 0.0, 0.0])  # path tolerance 0.1 rad
        state = cell.finished()
        assert state.result.outcome is MotionOutcome.PATH_TOLERANCE_VIOLATED
        assert "elbow_joint" in state.result.message
        assert_holds_short_of(cell, leg)


def test_a_failed_goal_after_a_successful_one_leaves_the_client_running(planner):
    """Regression: the backend logged both results from one call site with two severities,
    which rclpy refuses by raising in the result callback; that killed the client node's
    executor, so no later goal ever finished (the MuJoCo demo's next run timed out)."""
    with ros_harness() as harness:
        cell = Cell(harness)
        cell.wait_ready()
        cell.backend.execute(planner.segment(HOME, HOME + STEP))
        assert cell.finished().result.succeeded
        cell.backend.execute(planner.segment(HOME + STEP, HOME))
        assert wait_for(lambda: (cell.backend.state().time_from_start_s or 0.0) > 0.2, 5.0)
        cell.set(disturbance=[0.0, 0.0, 0.15, 0.0, 0.0, 0.0])  # path tolerance 0.1 rad
        assert cell.finished().result.outcome is MotionOutcome.PATH_TOLERANCE_VIOLATED
        cell.set(disturbance=[0.0] * 6)
        time.sleep(0.3)  # joint states without the disturbance
        here = cell.backend.state().positions
        cell.backend.execute(planner.segment(here, HOME))
        assert cell.finished().result.succeeded, "the client still handles results"


def test_missing_the_goal_tolerance_after_the_goal_time_fails(planner):
    with ros_harness() as harness:
        cell = Cell(harness, RosUrDriverConfig(goal_time_tolerance_s=0.2))
        cell.wait_ready()
        cell.set(disturbance=[0.0, 0.05, 0.0, 0.0, 0.0, 0.0])  # inside path 0.1, beyond goal 0.02
        cell.backend.execute(planner.segment(HOME + [0, 0.05, 0, 0, 0, 0], HOME + STEP))
        state = cell.finished()
        assert state.result.outcome is MotionOutcome.GOAL_TOLERANCE_VIOLATED
        assert "shoulder_lift_joint" in state.result.message


def test_stop_cancels_the_goal_and_the_arm_holds(planner):
    with ros_harness() as harness:
        cell = Cell(harness)
        cell.wait_ready()
        leg = start_leg(cell, planner, underway_s=0.3)
        cell.backend.stop()
        state = cell.finished(5.0)
        assert state.result.outcome is MotionOutcome.CANCELED
        assert_holds_short_of(cell, leg)
        assert wait_for(lambda: cell.said("goal canceled"), 5.0)


def test_program_stop_mid_motion_fails_the_sequence_and_makes_the_arm_not_ready(planner):
    with ros_harness() as harness:
        cell = Cell(harness)
        cell.wait_ready()
        plan = out_back_out(planner)
        phases: list[tuple[Phase, str]] = []
        sequence = GraspSequence(cell.backend, None, UR_JOINTS, SequenceConfig(),
                                 on_phase=lambda phase, message, _: phases.append((phase, message)))
        worker = threading.Thread(target=sequence.run, args=(plan, None, None))
        worker.start()
        assert wait_for(lambda: (cell.backend.state().time_from_start_s or 0.0) > 0.3, 5.0)
        cell.set(robot_program_running=False)
        worker.join(timeout=20.0)
        assert sequence.phase is Phase.FAILED
        failure = phases[-1][1]
        assert MotionOutcome.PROGRAM_STOPPED.value in failure or \
            MotionOutcome.ABORTED.value in failure, failure
        assert wait_for(lambda: "robot program is not running" in (cell.backend.ready() or ""),
                        5.0)
        with pytest.raises(MotionFailed):  # and it refuses new goals until the program runs
            cell.backend.execute(planner.segment(cell.backend.state().positions, HOME))
        cell.set(robot_program_running=True)
        cell.wait_ready()


def test_not_ready_without_a_server_or_with_the_program_stopped():
    with ros_harness() as harness:
        node = harness.node("lonely_client")
        backend = RosUrDriverBackend(node=node)
        backend.connect()
        harness.add_cleanup(backend.close)
        assert "no joint state" in backend.ready()
    with ros_harness() as harness:
        cell = Cell(harness, robot_program_running=False)
        assert wait_for(lambda: "robot program is not running" in (cell.backend.ready() or ""),
                        15.0), cell.backend.ready()
    with ros_harness() as harness:
        cell = Cell(harness, RosUrDriverConfig(action_name="/no_such_controller/follow"))
        assert wait_for(lambda: "is not available" in (cell.backend.ready() or ""), 15.0), \
            cell.backend.ready()
        assert "servers listed: 0 send_goal, 0 cancel_goal, 0 get_result; " \
               "publishers: 0 feedback, 0 status" in cell.backend.ready()


def test_driver_refuses_to_arm_without_the_robot_program_and_disarms_when_it_stops():
    """driver_node on the ros_ur_driver backend: arming needs the UR program running, and
    a program that stops while armed disarms the driver (a fresh enable is needed)."""
    from std_srvs.srv import SetBool

    from mka_ur5_inspire.driver_node import DriverNode

    with ros_harness() as harness:
        fake = harness.add(FakeArmNode(context=harness.context, parameter_overrides=[
            Parameter("robot_program_running", value=False)]))
        driver = harness.add(DriverNode(context=harness.context, parameter_overrides=[
            Parameter("hand.enabled", value=False)]))
        request = SetBool.Request(data=True)
        assert wait_for(lambda: "robot program is not running" in (
            driver.backend.ready() or ""), 15.0), driver.backend.ready()
        response = driver._on_enable(request, SetBool.Response())
        assert not response.success and "robot program is not running" in response.message
        assert not driver.armed
        fake.set_parameters([Parameter("robot_program_running", value=True)])
        assert wait_for(lambda: driver._on_enable(request, SetBool.Response()).success, 15.0)
        assert driver.armed
        fake.set_parameters([Parameter("robot_program_running", value=False)])
        assert wait_for(lambda: not driver.armed, 15.0), "a stopped program must disarm"
        fake.set_parameters([Parameter("robot_program_running", value=True)])
        assert wait_for(lambda: driver.backend.ready() is None, 15.0)
        assert not driver.armed, "motion needs a fresh enable after the loss"


def test_destroyed_nodes_leave_no_action_endpoints_in_the_graph():
    """Regression: rclpy's ``Node.destroy_node`` leaves action servers and clients alive.
    The fake arm's server (and the driver's client) kept their node and DDS participant in
    the graph until garbage collection, so the next test's client saw a second, dead server
    on the same name, and the dead one's teardown at a random later moment could leave the
    graph's endpoint counts unequal (Fast DDS then calls the live server unavailable)."""
    from mka_ur5_inspire.driver_node import DriverNode

    action = "/teardown_check_controller/follow_joint_trajectory"  # no other test's name
    base = f"{action}/_action/"
    gc.disable()  # what the nodes leave behind must not depend on when a collection runs
    try:
        with ros_harness() as harness:
            cell = Cell(harness, RosUrDriverConfig(action_name=action), action_name=action)
            cell.wait_ready()
            harness.add(DriverNode(context=harness.context, parameter_overrides=[
                Parameter("hand.enabled", value=False),
                Parameter("ros_ur_driver.action_name", value=action)]))
            assert wait_for(lambda: "driver_node" in cell.node.get_node_names(), 10.0)
        with ros_harness() as harness:
            probe = harness.node("graph_probe")
            assert wait_for(lambda: "graph_probe" in probe.get_node_names(), 10.0)
            ours = {"fake_arm_node", "driver_node", "arm_client"}
            leftovers = lambda: (probe.count_services(base + "send_goal"),  # noqa: E731
                                 probe.count_clients(base + "send_goal"),
                                 sorted(ours & set(probe.get_node_names())))
            assert not wait_for(lambda: leftovers() != (0, 0, []), 3.0), leftovers()
    finally:
        gc.enable()


@pytest.mark.parametrize("threads", [0, -1, 1.5])
def test_the_harness_refuses_a_thread_count_below_one(threads):
    from ros_harness import RosHarness

    with pytest.raises(ValueError, match="threads"):
        RosHarness(threads)
