"""driver_node's motion safety through its real callbacks, in-process and deterministic
(issue 13 items 1-7, 12): indivisible requests, stamp ages, stop wins at every point,
arming checks health, a lost arm disarms, no message ends the node, the worst state
stands. The node is not spun: callbacks and the health check are called directly."""
from __future__ import annotations

import contextlib
import time

import numpy as np
import pytest
from builtin_interfaces.msg import Time
from rclpy.parameter import Parameter
from sensor_msgs.msg import JointState
from std_srvs.srv import SetBool, Trigger

from mka_msgs_py.contract import HAND_ACTUATORS
from mka_msgs_py.diagnostics import ERROR, OK
from mka_msgs_py.poses import make_pose_stamped
from mka_ur5_inspire.arm.grasp_sequence import CHECKPOINTS, Phase, SequenceError
from mka_ur5_inspire.arm.sim_backend import HOME_POSITIONS
from mka_ur5_inspire.driver_node import DriverNode
from arm_helpers import targets_near_home
from ros_harness import ros_harness

pytestmark = pytest.mark.ros

HOME = np.array(HOME_POSITIONS)
PRESHAPE = (1000, 1000, 1000, 1000, 700, 300)
CLOSED = (100, 100, 100, 200, 500, 300)
FAST = [Parameter("limits.speed_scale", value=1.0),
        Parameter("limits.max_acceleration", value=[6.0] * 6),
        Parameter("limits.max_jerk", value=[60.0] * 6)]


class Recorder:
    """Wraps the driver's outputs: diagnostics, planned trajectories, executed legs."""

    def __init__(self, driver: DriverNode) -> None:
        self.reports: list[tuple[int, str]] = []
        self.values: list[dict] = []
        self.planned: list = []
        self.executed = 0
        report, publish, execute = (driver.diagnostics.report, driver._planned.publish,
                                    driver.backend.execute)

        def on_report(level, message, values=None):
            self.reports.append((level, message))
            self.values.append(dict(values or {}))
            report(level, message, values)

        def on_publish(msg):
            self.planned.append(msg)
            publish(msg)

        def on_execute(trajectory):
            self.executed += 1
            execute(trajectory)

        driver.diagnostics.report, driver._planned.publish = on_report, on_publish
        driver.backend.execute = on_execute

    def said(self, text: str, level: int | None = None) -> bool:
        return any(text in message and (level is None or lvl == level)
                   for lvl, message in self.reports)


@contextlib.contextmanager
def driver_node(*parameters: Parameter):
    """A DriverNode on the sim arm, without the hand unless ``parameters`` enable it."""
    with ros_harness() as harness:
        driver = DriverNode(context=harness.context, parameter_overrides=[
            Parameter("backend", value="sim"), Parameter("hand.enabled", value=False), *FAST,
            *parameters])
        try:
            yield driver, Recorder(driver)
        finally:
            driver.destroy_node()


def now_stamp(driver, offset_ns: int = 0) -> Time:
    nanoseconds = driver.get_clock().now().nanoseconds + offset_ns
    return Time(sec=nanoseconds // 1_000_000_000, nanosec=nanoseconds % 1_000_000_000)


def gesture(values, stamp: Time) -> JointState:
    msg = JointState(name=list(HAND_ACTUATORS), position=[float(v) for v in values])
    msg.header.stamp = stamp
    return msg


def send(driver, stamp: Time, frame: str = "base_link", preshape=PRESHAPE, close=CLOSED,
         poses: bool = True) -> None:
    """The four parts of one plan through the driver's subscription callbacks."""
    grasp, pregrasp = targets_near_home(driver.planner.model, HOME)
    if preshape is not None:
        driver._on_part("preshape", gesture(preshape, stamp))
    if close is not None:
        driver._on_part("close", gesture(close, stamp))
    if poses:
        driver._on_part("pregrasp", make_pose_stamped(pregrasp, frame, stamp))
        driver._on_part("wrist", make_pose_stamped(grasp, frame, stamp))


def enable(driver, on: bool = True) -> SetBool.Response:
    return driver._on_enable(SetBool.Request(data=on), SetBool.Response())


def finish(driver) -> Phase:
    if driver._worker is not None:
        driver._worker.join(timeout=30.0)
        assert not driver._worker.is_alive()
    return driver.sequence.phase


HAND = [Parameter("hand.enabled", value=True), Parameter("hand.transport", value="sim"),
        Parameter("hand.sim_max_rate", value=5000.0)]


@pytest.mark.parametrize("armed", [True, False])
def test_attack_invalid_parts_of_two_requests_never_make_one(armed):
    """Issue 13 item 1: A (valid gestures, poses in an unknown frame) then, 20 ms later,
    B (valid poses, closed gesture with -5) — and B without any gesture: nothing is
    planned, nothing moves, every drop is reported."""
    with driver_node(*HAND) as (driver, recorder):
        if armed:
            assert enable(driver).success
        a = now_stamp(driver)
        send(driver, a, frame="unknown_frame")
        b = now_stamp(driver, 20_000_000)
        send(driver, b, close=(-5, 100, 100, 200, 500, 300))
        c = now_stamp(driver, 40_000_000)
        send(driver, c, preshape=None, close=None)
        driver.requests.config = driver.requests.config.__class__(timeout_s=0.0)
        driver._on_health_timer()
        assert recorder.planned == [] and recorder.executed == 0
        assert recorder.said("invalid pregrasp: pre-grasp pose in frame 'unknown_frame'", ERROR)
        assert recorder.said("invalid close: bad hand close gesture", ERROR)
        assert recorder.said("close, preshape missing", ERROR)
        np.testing.assert_allclose(driver.backend.state().positions, HOME)
        # the same driver still takes one valid plan
        driver.requests.config = driver.requests.config.__class__()
        enable(driver, False)
        send(driver, now_stamp(driver, 60_000_000))
        assert len(recorder.planned) == 1 and recorder.executed == 0


@pytest.mark.parametrize("offset_s, text", [(-1e9, "s old"), (-6.0, "s old"),
                                            (3600.0, "in the future")])
def test_stale_and_future_requests_are_refused(offset_s, text):
    """Issue 13 item 5: stamps from 1970, a few seconds old or an hour ahead."""
    with driver_node() as (driver, recorder):
        assert enable(driver).success
        offset = int(offset_s * 1e9)
        stamp = Time(sec=0, nanosec=0) if offset_s == -1e9 else now_stamp(driver, offset)
        send(driver, stamp)
        assert recorder.planned == [] and recorder.executed == 0
        assert recorder.said(text, ERROR)


@pytest.mark.parametrize("values", [(float("inf"),) * 6, (float("nan"),) * 6, (-0.6,) * 6,
                                    (1e300,) * 6])
def test_malformed_gestures_never_end_the_node(values):
    """Issue 13 items 7 and 11: inf (round(inf) crashed the driver), NaN, -0.6 (silently
    a hold), huge values: refused, the request dropped, the node keeps working."""
    with driver_node(*HAND) as (driver, recorder):
        stamp = now_stamp(driver)
        driver._on_part("close", JointState(name=list(HAND_ACTUATORS), position=list(values),
                                            header=gesture(CLOSED, stamp).header))
        send(driver, stamp, close=None)
        assert recorder.said("bad hand close gesture", ERROR) and recorder.planned == []
        send(driver, now_stamp(driver, 1))
        assert len(recorder.planned) == 1


def test_garbage_messages_are_reported_not_raised():
    with driver_node() as (driver, recorder):
        bad_stamp = make_pose_stamped(np.eye(4), "base_link")
        bad_stamp.header.stamp.nanosec = 3_000_000_000
        driver._on_part("wrist", bad_stamp)
        driver._on_part("wrist", object())
        assert recorder.said("nanosec", ERROR) and recorder.said("wrist message refused", ERROR)


@pytest.mark.parametrize("checkpoint", CHECKPOINTS)
@pytest.mark.parametrize("how", ["stop", "disarm", "halt"])
def test_a_stop_before_the_worker_runs_wins(checkpoint, how):
    """Issue 13 item 2: ~/stop, a disarm or the signal halt between reserving the run and
    its thread, or between the thread's start and the run: no leg is executed."""
    with driver_node() as (driver, recorder):
        assert enable(driver).success
        stops = {"stop": lambda: driver._on_stop(Trigger.Request(), Trigger.Response()),
                 "disarm": lambda: enable(driver, False), "halt": driver.halt}
        driver.sequence.checkpoint = lambda name: stops[how]() if name == checkpoint else None
        send(driver, now_stamp(driver))
        assert finish(driver) is Phase.STOPPED
        assert recorder.executed == 0 and not driver.armed
        np.testing.assert_allclose(driver.backend.state().positions, HOME)
        driver.sequence.checkpoint = lambda name: None
        send(driver, now_stamp(driver, 1))
        assert recorder.said("planned (disarmed, not executing)"), "motion needs a fresh enable"
        assert recorder.executed == 0


def test_a_second_request_while_one_is_starting_is_refused():
    with driver_node() as (driver, recorder):
        assert enable(driver).success
        second = now_stamp(driver, 1)
        driver.sequence.checkpoint = (lambda name: send(driver, second)
                                      if name == "reserved" else None)
        send(driver, now_stamp(driver))
        assert finish(driver) is Phase.DONE
        assert recorder.said("grasp running: new request refused")
        assert {"request": "refused", "refusal": "busy"}.items() <= next(
            v for v in recorder.values if v.get("request") == "refused").items()
        assert recorder.executed == 3, "only the first request moved"


def test_a_pose_outside_the_limits_is_refused_as_a_limit():
    """The cell's report counts a refusal by a safety limit apart from a lost arm: the
    ``refusal`` key says which."""
    with driver_node() as (driver, recorder):
        assert enable(driver).success
        far = np.eye(4)
        far[:3, 3] = (3.0, 0.0, 0.5)
        stamp = now_stamp(driver)
        driver._on_part("pregrasp", make_pose_stamped(far, "base_link", stamp))
        driver._on_part("wrist", make_pose_stamped(far, "base_link", stamp))
        (refusal,) = [v for v in recorder.values if v.get("request") == "refused"]
        assert refusal["refusal"] == "limit" and recorder.planned == []
        assert recorder.executed == 0 and driver.armed, "a refused pose does not disarm"


def test_a_stale_arm_state_is_refused_as_not_ready_and_disarms():
    with driver_node() as (driver, recorder):
        assert enable(driver).success

        def stale():
            raise SequenceError("joint states are stale")
        driver.sequence.fresh_state = stale
        send(driver, now_stamp(driver))
        (refusal,) = [v for v in recorder.values if v.get("request") == "refused"]
        assert refusal["refusal"] == "not_ready" and not driver.armed


def test_a_stop_between_legs_wins_and_the_stop_flag_stays():
    with driver_node() as (driver, recorder):
        assert enable(driver).success
        on_phase = driver.sequence._on_phase

        def stop_at_descend(phase, message, values):
            on_phase(phase, message, values)
            if phase is Phase.DESCENDING:
                driver._on_stop(Trigger.Request(), Trigger.Response())
        driver.sequence._on_phase = stop_at_descend
        send(driver, now_stamp(driver))
        assert finish(driver) is Phase.STOPPED
        assert recorder.executed == 1 and driver.sequence.stopped and not driver.armed


def test_arming_checks_the_arm_and_says_why():
    """Issue 13 item 4: enable fails with the reason when the arm has no joint state."""
    with ros_harness() as harness:
        driver = DriverNode(context=harness.context, parameter_overrides=[
            Parameter("backend", value="ros_ur_driver"), Parameter("hand.enabled", value=False)])
        try:
            response = enable(driver)
            assert not response.success and "no joint state received" in response.message
            assert not driver.armed
        finally:
            driver.destroy_node()


def test_arming_checks_the_hand_and_the_worst_state_stands_at_start_up():
    """Issue 13 items 4 and 12: a hand that cannot be opened refuses arming, and the
    start-up state is that ERROR, not an OK "ready" after it."""
    with driver_node(Parameter("hand.enabled", value=True),
                     Parameter("hand.transport", value="serial"),
                     Parameter("hand.port", value="/dev/no-such-inspire")) as (driver, recorder):
        assert driver.diagnostics.level == ERROR
        assert "hand enabled but not connected" in driver.diagnostics.message
        response = enable(driver)
        assert not response.success and "hand enabled but not connected" in response.message


def test_losing_the_arm_while_armed_disarms_and_needs_a_fresh_enable():
    with driver_node() as (driver, recorder):
        assert enable(driver).success
        ready = driver.backend.ready
        driver.backend.ready = lambda: "connection to the arm lost"
        driver._on_health_timer()
        assert not driver.armed and recorder.said("disarmed: arm not ready: connection to the arm lost")
        assert driver.diagnostics.level == ERROR
        driver.backend.ready = ready
        driver._on_health_timer()
        assert driver.diagnostics.level == OK and driver.diagnostics.message == "ready, disarmed"
        send(driver, now_stamp(driver))
        assert recorder.said("planned (disarmed, not executing)") and recorder.executed == 0
        assert enable(driver).success
        send(driver, now_stamp(driver, 1))
        assert finish(driver) is Phase.DONE and recorder.executed == 3


def test_losing_the_hand_while_armed_disarms():
    with driver_node(*HAND) as (driver, recorder):
        assert enable(driver).success
        driver.hand.simulation.faults.disconnected = True
        driver._on_health_timer()
        assert not driver.armed and recorder.said("hand not ready: hand does not answer")
        driver.hand.simulation.faults.clear()


def test_a_failed_grasp_disarms():
    with driver_node() as (driver, recorder):
        assert enable(driver).success
        driver.backend.execute = lambda trajectory: (_ for _ in ()).throw(KeyError("bug"))
        send(driver, now_stamp(driver))
        assert finish(driver) is Phase.FAILED
        assert not driver.armed and recorder.said("internal error: KeyError", ERROR)


def test_motion_enabled_at_start_arms_only_through_the_health_check():
    with ros_harness() as harness:
        driver = DriverNode(context=harness.context, parameter_overrides=[
            Parameter("backend", value="ros_ur_driver"), Parameter("hand.enabled", value=False),
            Parameter("motion_enabled", value=True)])
        try:
            assert not driver.armed and driver.diagnostics.level == ERROR
        finally:
            driver.destroy_node()


def test_a_stop_while_the_hand_closes_halts_the_hand_where_it_is():
    """Issue 13 item 3: ~/stop during closing ends the hand's polling at once and holds
    the fingers; the lift never starts."""
    from ros_harness import wait_for

    slow_hand = [*HAND, Parameter("hand.sim_max_rate", value=600.0)]
    with driver_node(*slow_hand) as (driver, recorder):
        assert enable(driver).success
        send(driver, now_stamp(driver))
        virtual = driver.hand.simulation.hand
        assert wait_for(lambda: driver.sequence.phase is Phase.CLOSING
                        and virtual.angles()[0] < 900, 30.0)
        driver._on_stop(Trigger.Request(), Trigger.Response())
        assert finish(driver) is Phase.STOPPED
        held = virtual.angles()
        time.sleep(0.3)  # a window in which a finger still moving would show (not ordering)
        assert np.allclose(virtual.angles(), held, atol=2.0)
        assert held[0] > CLOSED[0] + 50, "the little finger went on closing"
        assert recorder.executed == 2 and Phase.LIFTING is not driver.sequence.phase
        assert driver.hand.stopped and not driver.armed
