"""node_tools on live rclpy nodes: typed read-only parameters, the diagnostics reporter's
liveness (republish at >= 1 Hz), standing conditions that a later "ready" cannot hide,
stamp validation, the stack dump on SIGUSR1 and the shutdown deadline after SIGTERM."""
from __future__ import annotations

import os
import subprocess
import sys
from dataclasses import dataclass

import pytest
from builtin_interfaces.msg import Time
from diagnostic_msgs.msg import DiagnosticArray
from rclpy.parameter import Parameter

from mka_msgs_py.diagnostics import ERROR, OK, WARN, RepeatFilter, status_level, status_values
from mka_msgs_py.node_tools import DiagnosticsReporter, age_s, declare_config, declare_typed
from mka_msgs_py.stamps import stamp_to_ns, validate_stamp
from ros_harness import ros_harness, wait_for

pytestmark = pytest.mark.ros


@dataclass
class _Config:
    max_frame_age_s: float = 2.0
    limits: tuple = (1.0, 2.0)
    count: int = 3
    frame: str = "base_link"
    enabled: bool = False


def test_float_parameters_accept_integer_literals():
    """``-p max_frame_age_s:=0`` arrives as an INTEGER parameter; it used to abort the node
    with InvalidParameterTypeException."""
    overrides = [Parameter("max_frame_age_s", value=0), Parameter("limits", value=[0, 5])]
    with ros_harness() as harness:
        config = declare_config(harness.node("typed", parameter_overrides=overrides), _Config)
    assert config.max_frame_age_s == 0.0 and isinstance(config.max_frame_age_s, float)
    assert config.limits == (0.0, 5.0) and all(isinstance(v, float) for v in config.limits)


@pytest.mark.parametrize("name, value, match", [
    ("max_frame_age_s", "soon", "'max_frame_age_s' must be a float, got str 'soon'"),
    ("count", 2.5, "'count' must be a int, got float 2.5"),
    ("enabled", 1, "'enabled' must be a bool"),
    ("frame", 3, "'frame' must be a str"),
    ("limits", 1.0, "'limits' must be an array"),
    ("limits", ["a", "b"], r"'limits\[0\]' must be a float"),
])
def test_wrong_parameter_types_are_clear_errors(name, value, match):
    with ros_harness() as harness:
        node = harness.node("typed", parameter_overrides=[Parameter(name, value=value)])
        with pytest.raises(ValueError, match=match):
            declare_config(node, _Config)


def test_parameters_read_at_start_up_refuse_a_later_set():
    """``ros2 param set /keypoint_node output_frame ...`` reported success and changed
    nothing; a read-only parameter refuses the set."""
    with ros_harness() as harness:
        node = harness.node("readonly")
        declare_config(node, _Config, prefix="grp.")
        result = node.set_parameters([Parameter("grp.frame", value="camera")])[0]
        assert not result.successful and "read-only" in result.reason
        assert node.get_parameter("grp.frame").value == "base_link"
        assert declare_typed(node, "hand.enabled", True) is True
        assert not node.set_parameters([Parameter("hand.enabled", value=False)])[0].successful


def test_live_parameters_stay_writable():
    with ros_harness() as harness:
        node = harness.node("live")
        declare_config(node, _Config, live=("count",))
        assert node.set_parameters([Parameter("count", value=7)])[0].successful
        assert not node.set_parameters([Parameter("frame", value="x")])[0].successful
        with pytest.raises(ValueError, match="not fields of _Config"):
            declare_config(harness.node("live2"), _Config, live=("speed",))


class _Statuses:
    def __init__(self, harness, name: str) -> None:
        self.items = []
        harness.node("diag_listener").create_subscription(
            DiagnosticArray, "/diagnostics",
            lambda msg: self.items.extend(s for s in msg.status if s.name == name), 50)

    def last(self):
        return self.items[-1] if self.items else None


def test_reporter_republishes_the_current_state_while_idle():
    """A node that reported once and then idles is still visible: the state goes out again
    every period (idle nodes published nothing, so a dead node looked idle)."""
    with ros_harness() as harness:
        node = harness.node("idle_node")
        statuses = _Statuses(harness, "/idle_node")
        reporter = DiagnosticsReporter(node, period_s=0.2)
        reporter.report(WARN, "waiting for a task")
        assert wait_for(lambda: len([s for s in statuses.items
                                     if s.message == "waiting for a task"]) >= 4, 10.0)
    repeats = [s for s in statuses.items if s.message == "waiting for a task"]
    assert {status_values(s)["update"] for s in repeats} == {"1"}, "repeats carry the same update"
    changes = RepeatFilter()
    assert [changes.is_new(s) for s in repeats] == [True] + [False] * (len(repeats) - 1)


def test_state_values_ride_on_every_status_without_being_events():
    """keypoint_node's newest frame stamp: carried by each status, under a condition too,
    and never counted as a change (a listener's RepeatFilter sees no new event)."""
    with ros_harness() as harness:
        node = harness.node("state_node")
        statuses = _Statuses(harness, "/state_node")
        reporter = DiagnosticsReporter(node, period_s=0.2)
        reporter.report(OK, "ready")
        reporter.set_state("newest_pair_stamp_ns", 1700000000123456789)
        assert wait_for(lambda: statuses.last() is not None and status_values(
            statuses.last()).get("newest_pair_stamp_ns") == "1700000000123456789")
        assert status_values(statuses.last())["update"] == "1"
        reporter.set_condition("color_stamps", WARN, "dropping colour frames")
        reporter.set_state("newest_pair_stamp_ns", 1700000000223456789)
        assert wait_for(lambda: status_values(statuses.last()).get(
            "newest_pair_stamp_ns") == "1700000000223456789")
        current = statuses.last()
        assert status_level(current) == WARN and status_values(current)["update"] == "2"


def test_standing_condition_is_not_hidden_by_a_later_ready():
    """The driver published OK "ready" right after its start-up ERRORs; a condition holds
    the worst state until it is cleared."""
    with ros_harness() as harness:
        node = harness.node("cond_node")
        statuses = _Statuses(harness, "/cond_node")
        reporter = DiagnosticsReporter(node, period_s=0.2)
        reporter.set_condition("backend", ERROR, "backend sim not connected: refused")
        reporter.report(OK, "ready, disarmed")
        assert (reporter.level, reporter.message) == (ERROR, "backend sim not connected: refused")
        assert wait_for(lambda: statuses.last() is not None
                        and status_values(statuses.last()).get("last_outcome") == "ready, disarmed")
        current = statuses.last()
        assert status_level(current) == ERROR and current.message.startswith("backend sim")
        assert status_values(current)["conditions"] == "backend"
        reporter.set_condition("hand", WARN, "hand slow")
        reporter.clear_condition("backend")
        assert (reporter.level, reporter.message) == (WARN, "hand slow")
        reporter.clear_condition("hand")
        reporter.clear_condition("never_set")
        assert (reporter.level, reporter.message) == (OK, "ready, disarmed")
        assert wait_for(lambda: statuses.last().message == "ready, disarmed"
                        and status_level(statuses.last()) == OK)
        assert reporter.conditions == {}


def test_outcomes_replace_each_other_and_exceptions_log_their_traceback():
    with ros_harness() as harness:
        node = harness.node("outcome_node")
        reporter = DiagnosticsReporter(node)
        reporter.report(ERROR, "task 'x': no object")
        reporter.report(OK, "keypoints published")
        assert (reporter.level, reporter.message) == (OK, "keypoints published")
        logged = []

        class Logger:
            def debug(self, text):
                logged.append(text)

            def error(self, text):
                logged.append(text)
        node.get_logger = lambda: Logger()
        try:
            raise IndexError("index 3 is out of bounds")
        except IndexError as error:
            reporter.report_exception("task 'press drill'", error)
        assert reporter.level == ERROR
        assert reporter.message == ("task 'press drill': unexpected IndexError: index 3 is out "
                                    "of bounds")
        assert any("Traceback" in text and "test_node_tools.py" in text for text in logged)
    with pytest.raises(ValueError, match="period_s"):
        with ros_harness() as harness:
            DiagnosticsReporter(harness.node("bad_period"), period_s=0.0)


@pytest.mark.parametrize("sec, nanosec", [(-1, 0), (-2_000_000_000, 5), (5, 1_000_000_000)])
def test_invalid_stamps_are_value_errors(sec, nanosec):
    """``Time.from_msg`` of a negative stamp raised inside keypoint_node and killed it."""
    stamp = Time(sec=sec, nanosec=nanosec)
    with pytest.raises(ValueError, match="invalid header stamp"):
        validate_stamp(stamp)
    with ros_harness() as harness:
        with pytest.raises(ValueError, match="invalid header stamp"):
            age_s(harness.node("clock"), stamp)


def test_future_stamps_have_negative_age():
    with ros_harness() as harness:
        node = harness.node("clock")
        now = node.get_clock().now().nanoseconds
        stamp = Time(sec=now // 1_000_000_000 + 3600, nanosec=now % 1_000_000_000)
        assert age_s(node, stamp) == pytest.approx(-3600.0, abs=5.0)


def test_stamp_to_ns_is_exact_where_seconds_as_a_float_are_not():
    stamp = Time(sec=1_797_455_223, nanosec=780_760_973)
    assert stamp_to_ns(stamp) == 1_797_455_223_780_760_973
    assert stamp_to_ns(Time(sec=0, nanosec=1)) == 1
    with pytest.raises(ValueError, match="nanosec"):  # would name the instant 2.0 s
        stamp_to_ns(Time(sec=1, nanosec=1_000_000_000))


def _run_script(script: str) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, "-c", script], capture_output=True, text=True,
                          timeout=60, env=dict(os.environ))


def test_sigusr1_prints_every_threads_stack_and_the_process_goes_on():
    script = ("import os, signal\n"
              "from mka_msgs_py.node_tools import install_signal_halt\n"
              "install_signal_halt(lambda: None)\n"
              "os.kill(os.getpid(), signal.SIGUSR1)\n"
              "print('still running')\n")
    done = _run_script(script)
    assert done.returncode == 0 and "still running" in done.stdout
    assert "Current thread" in done.stderr and "File" in done.stderr


def test_a_teardown_that_blocks_after_sigterm_ends_at_the_deadline_with_every_stack():
    done = _run_script("import os, signal, time\n"
                       "from mka_msgs_py.node_tools import install_signal_halt\n"
                       "install_signal_halt(lambda: print('halted', flush=True), 1.0)\n"
                       "os.kill(os.getpid(), signal.SIGTERM)\n"
                       "print('teardown blocks', flush=True)\n"
                       "time.sleep(50)\n")
    assert done.returncode == 1
    assert done.stdout.split() == ["halted", "teardown", "blocks"]
    assert "Timeout" in done.stderr and 'File "<string>", line 6' in done.stderr  # the sleep


def test_a_teardown_that_ends_after_sigterm_is_not_held_by_the_deadline():
    done = _run_script("import os, signal\n"
                       "from mka_msgs_py.node_tools import install_signal_halt\n"
                       "install_signal_halt(lambda: None, 600.0)\n"
                       "os.kill(os.getpid(), signal.SIGTERM)\n"
                       "os.kill(os.getpid(), signal.SIGINT)\n"
                       "print('done')\n")
    assert done.returncode == 0 and done.stdout == "done\n" and "Timeout" not in done.stderr


def test_the_shutdown_deadline_must_be_positive():
    from mka_msgs_py.node_tools import install_signal_halt
    with pytest.raises(ValueError, match="shutdown_deadline_s"):
        install_signal_halt(lambda: None, 0.0)


def test_freeze_startup_heap_keeps_the_startup_heap_out_of_later_collections():
    """What a process built before spinning is frozen (a full collection no longer scans it,
    so it cannot pause every node's thread for long); garbage made later is still freed."""
    import gc
    import weakref

    from mka_msgs_py.node_tools import freeze_startup_heap

    class Cycle:
        pass

    try:
        freeze_startup_heap()
        assert gc.get_freeze_count() > 0
        later = Cycle()
        later.self = later
        gone = weakref.ref(later)
        del later
        gc.collect()
        assert gone() is None
    finally:
        gc.unfreeze()
