"""Small rclpy helpers shared by every node: QoS, stamp age, parameters, diagnostics.

This is the one module of ``mka_msgs_py`` that imports ``rclpy``; the pure core
never imports it.
"""
from __future__ import annotations

import dataclasses
import faulthandler
import gc
import signal
import threading
import traceback
from dataclasses import dataclass
from typing import Any, Callable, Collection, Mapping, Type, TypeVar

import rclpy
from rcl_interfaces.msg import ParameterDescriptor
from rclpy.callback_groups import MutuallyExclusiveCallbackGroup
from rclpy.executors import Executor
from rclpy.node import Node
from rclpy.qos import QoSProfile, ReliabilityPolicy, HistoryPolicy, DurabilityPolicy
from rclpy.time import Time

from .contract import DIAGNOSTICS_TOPIC
from .diagnostics import ERROR, OK, WARN, make_array, make_status
from .stamps import validate_stamp

C = TypeVar("C")


def camera_qos(depth: int = 5) -> QoSProfile:
    """Reliable, keep-last QoS compatible with realsense-ros' SYSTEM_DEFAULT image topics."""
    return QoSProfile(reliability=ReliabilityPolicy.RELIABLE, history=HistoryPolicy.KEEP_LAST,
                      depth=depth, durability=DurabilityPolicy.VOLATILE)


def task_qos() -> QoSProfile:
    """QoS for ``/mka/task``: reliable and volatile, so it matches any publisher.

    A transient-local subscription would refuse the volatile publishers that
    ``ros2 topic pub`` and most task planners create.
    """
    return QoSProfile(reliability=ReliabilityPolicy.RELIABLE, history=HistoryPolicy.KEEP_LAST,
                      depth=10, durability=DurabilityPolicy.VOLATILE)


def age_s(node: Node, stamp: Any) -> float:
    """Seconds between ``stamp`` and the node's clock now (negative: stamped in the future).

    Raises ``ValueError`` for an invalid stamp (:func:`validate_stamp`).
    """
    validate_stamp(stamp)
    return (node.get_clock().now() - Time.from_msg(stamp)).nanoseconds * 1e-9


def _parameter_value(name: str, default: Any, value: Any) -> Any:
    """``value`` of parameter ``name`` checked against the type of its dataclass ``default``.

    Integer literals are accepted for float parameters (``-p max_frame_age_s:=0``), also
    inside arrays; anything else of the wrong type is a ``ValueError`` naming the parameter.
    """
    def convert(expected: Any, given: Any, what: str) -> Any:
        if isinstance(expected, bool):
            if isinstance(given, bool):
                return given
        elif isinstance(expected, int):
            if isinstance(given, int) and not isinstance(given, bool):
                return given
        elif isinstance(expected, float):
            if isinstance(given, (int, float)) and not isinstance(given, bool):
                return float(given)
        elif isinstance(expected, str):
            if isinstance(given, str):
                return given
        else:
            return given
        raise ValueError(f"parameter '{name}{what}' must be a {type(expected).__name__}, got "
                         f"{type(given).__name__} {given!r}")

    if isinstance(default, (tuple, list)):
        if not isinstance(value, (tuple, list)):
            raise ValueError(f"parameter {name!r} must be an array, got {type(value).__name__} "
                             f"{value!r}")
        if not default:
            return list(value)
        return [convert(default[0], item, f"[{index}]") for index, item in enumerate(value)]
    return convert(default, value, "")


def declare_typed(node: Node, name: str, default: Any, read_only: bool = True) -> Any:
    """Declare one parameter, read-only unless ``read_only`` is false, and return its value
    checked against the type of ``default`` (integer literals are fine for floats; see
    :func:`declare_config`)."""
    descriptor = ParameterDescriptor(read_only=read_only, dynamic_typing=True,
                                     description="read at start-up" if read_only
                                     else "applied when set")
    declared = list(default) if isinstance(default, tuple) else default
    return _parameter_value(name, default, node.declare_parameter(name, declared, descriptor).value)


def declare_config(node: Node, config_type: Type[C], prefix: str = "",
                   overrides: Mapping[str, Any] | None = None,
                   live: Collection[str] = ()) -> C:
    """Declare one ROS parameter per field of a dataclass config and return the filled config.

    Fields of type ``tuple``/``list`` become array parameters. ``overrides`` replace
    the dataclass defaults (e.g. values computed by the node). Nodes read their config
    once, at start-up, so every parameter is declared read-only: a later ``ros2 param
    set`` is refused instead of reporting a success that changes nothing. The fields named
    in ``live`` are the exception: the node applies them when set (and validates them in
    its own set-parameters callback). Start-up values are type-checked against the
    defaults (integer literals are fine for floats).
    """
    unknown = set(live) - {field.name for field in dataclasses.fields(config_type)}
    if unknown:
        raise ValueError(f"live parameters {sorted(unknown)} are not fields of "
                         f"{config_type.__name__}")
    defaults = config_type()
    values = {}
    for field in dataclasses.fields(config_type):
        default = (overrides or {}).get(field.name, getattr(defaults, field.name))
        value = declare_typed(node, f"{prefix}{field.name}", default,
                                  read_only=field.name not in live)
        if isinstance(getattr(defaults, field.name), tuple):
            value = tuple(value)
        values[field.name] = value
    return config_type(**values)


@dataclass(frozen=True)
class _Entry:
    level: int
    message: str
    values: Mapping[str, Any]


class DiagnosticsReporter:
    """Publishes one ``DiagnosticStatus`` named after the node on ``/diagnostics``.

    The node's state has two parts:

    * the **outcome** of the latest event (a task answered, a message rejected), set by
      :meth:`report` and replaced by the next one;
    * standing **conditions** (a backend not connected, a hand that failed to open), set
      by :meth:`set_condition` and held until :meth:`clear_condition`.

    Beside them, :meth:`set_state` keeps running-state values (the newest frame's stamp)
    that every status carries; they are not events.

    The published status is the worst of them (conditions win ties), so an error that
    still holds is never overwritten by a later "ready". It is published at once on
    every change and again every ``period_s`` seconds, so a node that falls silent is
    visibly dead rather than idle. Its value ``update`` counts the changes: a status
    whose ``update`` a listener has already seen from that node is a repeat, not an event.
    """

    def __init__(self, node: Node, topic: str = DIAGNOSTICS_TOPIC, hardware_id: str = "",
                 period_s: float = 1.0) -> None:
        from diagnostic_msgs.msg import DiagnosticArray

        if not period_s > 0.0:
            raise ValueError(f"diagnostics period_s must be > 0, got {period_s}")
        self._node = node
        self._name = node.get_fully_qualified_name()
        self._hardware_id = hardware_id
        self._lock = threading.Lock()
        self._outcome = _Entry(OK, "starting", {})
        self._conditions: dict[str, _Entry] = {}
        self._state: dict[str, Any] = {}
        self._update = 0
        self._publisher = node.create_publisher(DiagnosticArray, topic, 10)
        # its own group: with a multi-threaded executor the repeat runs during long callbacks
        self._timer = node.create_timer(period_s, self.publish,
                                        callback_group=MutuallyExclusiveCallbackGroup())

    @property
    def level(self) -> int:
        """Level of the published status (the worst of conditions and outcome)."""
        return self._current().level

    @property
    def message(self) -> str:
        """Message of the published status."""
        return self._current().message

    @property
    def conditions(self) -> dict[str, tuple[int, str]]:
        """Standing conditions: name -> (level, message)."""
        with self._lock:
            return {name: (c.level, c.message) for name, c in self._conditions.items()}

    def report(self, level: int, message: str, values: Mapping[str, Any] | None = None) -> None:
        """Set the outcome of the latest event and publish now; warnings and errors are logged."""
        with self._lock:
            self._outcome = _Entry(level, message, dict(values or {}))
            self._update += 1
        self._log(level, message)
        self.publish()

    def report_exception(self, message: str, error: BaseException,
                         values: Mapping[str, Any] | None = None) -> None:
        """Report an unexpected exception a node caught broadly: ERROR with its type and
        text, and its traceback in the log at debug level."""
        self.log_traceback(error)
        self.report(ERROR, f"{message}: unexpected {type(error).__name__}: {error}", values)

    def log_traceback(self, error: BaseException) -> None:
        """Log the traceback of an exception a node caught broadly, at debug level."""
        self._node.get_logger().debug("".join(traceback.format_exception(error)))

    def set_condition(self, name: str, level: int, message: str,
                      values: Mapping[str, Any] | None = None) -> None:
        """Raise (or update) the standing condition ``name``; it holds until cleared."""
        entry = _Entry(level, message, dict(values or {}))
        with self._lock:
            previous = self._conditions.get(name)
            changed = previous is None or (previous.level, previous.message) != (level, message)
            self._conditions[name] = entry
            self._update += changed
        if changed:
            self._log(level, message)
            self.publish()

    def clear_condition(self, name: str) -> None:
        """Drop the condition ``name`` (no-op when it is not standing)."""
        with self._lock:
            removed = self._conditions.pop(name, None)
            self._update += removed is not None
        if removed is not None:
            self._node.get_logger().info(f"cleared: {removed.message}")
            self.publish()

    def set_state(self, key: str, value: Any) -> None:
        """Set a running-state value that every status carries from now on under ``key``.
        Not an event: ``update`` stays, nothing is published at once; the next status (at
        most ``period_s`` later) carries it."""
        with self._lock:
            self._state[key] = value

    def publish(self) -> None:
        """Publish the current status now (also called every ``period_s``)."""
        entry = self._current()
        status = make_status(self._name, entry.level, entry.message, entry.values,
                             self._hardware_id)
        self._publisher.publish(make_array([status], self._node.get_clock().now().to_msg()))

    def _current(self) -> _Entry:
        with self._lock:
            outcome, conditions, update = self._outcome, dict(self._conditions), self._update
            state = dict(self._state)
        worst = max(conditions.values(), key=lambda c: c.level, default=None)
        if worst is None or worst.level < outcome.level:
            values = {**state, **outcome.values}
            if conditions:
                values["conditions"] = ", ".join(sorted(conditions))
            return _Entry(outcome.level, outcome.message, {**values, "update": update})
        values = {**state, **outcome.values, **worst.values,
                  "conditions": ", ".join(sorted(conditions)),
                  "last_outcome": outcome.message, "update": update}
        return _Entry(worst.level, worst.message, values)

    def _log(self, level: int, message: str) -> None:
        if level == OK:
            self._node.get_logger().debug(message)
        elif level == WARN:
            self._node.get_logger().warning(message)
        else:
            self._node.get_logger().error(message)


SHUTDOWN_DEADLINE_S = 30.0
"""Seconds a process may take to end after SIGINT/SIGTERM (see :func:`install_signal_halt`).
A clean teardown takes 2-5 s; ``ros2 launch`` escalates to SIGKILL after its own timeouts."""


def install_signal_halt(halt: Callable[[], None],
                        shutdown_deadline_s: float = SHUTDOWN_DEADLINE_S) -> None:
    """On SIGINT/SIGTERM run ``halt()`` while rclpy still works, then shut rclpy down.

    rclpy's own handlers shut the context down inside the signal, so a node could no
    longer publish the stop that halts a moving arm. Call ``rclpy.init(...,
    signal_handler_options=SignalHandlerOptions.NO)`` first and spin with
    :func:`spin_until_shutdown`, which returns to Python often enough for the handler.
    SIGUSR1 prints every thread's stack to stderr (``kill -USR1 <pid>``), for a process
    that does not end.

    A signal also arms a deadline: a process still running ``shutdown_deadline_s`` seconds
    after it (its teardown blocked somewhere) prints every thread's stack to stderr and
    exits with status 1 (``faulthandler.dump_traceback_later``, a C watchdog thread that
    needs no Python lock), so SIGTERM always ends it. ``halt()`` has run by then.
    """
    if shutdown_deadline_s <= 0.0:
        raise ValueError(f"shutdown_deadline_s must be > 0, got {shutdown_deadline_s}")
    faulthandler.register(signal.SIGUSR1, all_threads=True)
    deadline_armed = threading.Event()

    def handler(signum: int, frame: Any) -> None:
        if not deadline_armed.is_set():         # a second Ctrl-C does not postpone it
            deadline_armed.set()
            faulthandler.dump_traceback_later(shutdown_deadline_s, exit=True)
        try:
            halt()
        finally:
            rclpy.try_shutdown()

    for sig in (signal.SIGINT, signal.SIGTERM):
        signal.signal(sig, handler)


def freeze_startup_heap() -> None:
    """Exclude every object alive now from later garbage collections (``gc.freeze``).

    Call it once a process has built its nodes. The startup heap (models, scenes, message
    types) is long-lived, and every full collection would scan it again with the GIL held,
    so that no thread of the process runs meanwhile. In the composed cell such collections
    grew to 0.4 s, and one of them left driver_node with joint states past its 0.5 s limit.
    Objects created later are collected as usual."""
    gc.collect()
    gc.freeze()


def spin_until_shutdown(executor: Executor, period_s: float = 0.1) -> None:
    """Spin ``executor`` until its context is shut down, waking every ``period_s``."""
    context = executor.context
    while context.ok():
        try:
            executor.spin_once(timeout_sec=period_s)
        except Exception:
            if context.ok():
                raise  # a real failure; otherwise the wait set lost a race with shutdown


def run_node_main(factory: Callable[[], Node], name: str, args: list[str] | None = None,
                  executor_type: Callable[[], Executor] | None = None) -> int:
    """The whole ``main()`` of a node executable; returns the process exit code.

    Initialises rclpy, builds the node with ``factory`` — a failure there (bad parameter,
    missing file) is logged, reported on ``/diagnostics`` and exits 1 — then spins until
    SIGINT/SIGTERM. A node with a ``halt()`` method (the arm driver) has it called on the
    signal while rclpy still works (:func:`install_signal_halt`). ``executor_type``
    defaults to a single-threaded executor.
    """
    from rclpy.executors import SingleThreadedExecutor
    from rclpy.signals import SignalHandlerOptions

    rclpy.init(args=args, signal_handler_options=SignalHandlerOptions.NO)
    install_signal_halt(lambda: None)
    try:
        node = factory()
    except Exception as error:  # configuration errors: clear message, non-zero exit
        if not rclpy.ok():
            return 130  # interrupted while starting
        reporter = rclpy.create_node(name)
        reporter.get_logger().debug("".join(traceback.format_exception(error)))
        DiagnosticsReporter(reporter).report(ERROR, f"cannot start: {error}")
        reporter.destroy_node()
        rclpy.try_shutdown()
        return 1
    install_signal_halt(getattr(node, "halt", lambda: None))
    freeze_startup_heap()
    executor = (executor_type or SingleThreadedExecutor)()
    executor.add_node(node)
    try:
        spin_until_shutdown(executor)
    finally:
        node.destroy_node()
        rclpy.try_shutdown()
    return 0
