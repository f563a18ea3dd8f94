"""Small rclpy helpers shared by every node: QoS, stamps, parameters, diagnostics.

This is the one module of ``mka_msgs_py`` that imports ``rclpy``; the pure core
never imports it.
"""
from __future__ import annotations

import dataclasses
import signal
from typing import Any, Callable, Mapping, Type, TypeVar

import rclpy
from rclpy.executors import Executor

from rclpy.node import Node
from rclpy.qos import QoSProfile, ReliabilityPolicy, HistoryPolicy, DurabilityPolicy
from rclpy.time import Time

from .contract import DIAGNOSTICS_TOPIC
from .diagnostics import ERROR, OK, make_array, make_status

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


def stamp_to_sec(stamp: Any) -> float:
    """``builtin_interfaces/Time`` -> seconds."""
    return float(stamp.sec) + float(stamp.nanosec) * 1e-9


def age_s(node: Node, stamp: Any) -> float:
    """Seconds between ``stamp`` and the node's clock now."""
    return (node.get_clock().now() - Time.from_msg(stamp)).nanoseconds * 1e-9


def declare_config(node: Node, config_type: Type[C], prefix: str = "",
                   overrides: Mapping[str, Any] | None = None) -> C:
    """Declare one ROS parameter per field of a dataclass config and return the filled config.

    Fields of type ``tuple``/``list`` become array parameters. ``overrides`` replace
    the dataclass defaults (e.g. values computed by the node).
    """
    defaults = config_type()
    values = {}
    for field in dataclasses.fields(config_type):
        default = (overrides or {}).get(field.name, getattr(defaults, field.name))
        if isinstance(default, tuple):
            default = list(default)
        name = f"{prefix}{field.name}"
        value = node.declare_parameter(name, default).value
        if isinstance(getattr(defaults, field.name), tuple):
            value = tuple(value)
        values[field.name] = value
    return config_type(**values)


class DiagnosticsReporter:
    """Publishes one ``DiagnosticStatus`` named after the node on ``/diagnostics``."""

    def __init__(self, node: Node, topic: str = DIAGNOSTICS_TOPIC, hardware_id: str = "") -> None:
        from diagnostic_msgs.msg import DiagnosticArray

        self._node = node
        self._name = node.get_fully_qualified_name()
        self._hardware_id = hardware_id
        self._publisher = node.create_publisher(DiagnosticArray, topic, 10)
        self.level = OK
        self.message = "starting"

    def report(self, level: int, message: str, values: Mapping[str, Any] | None = None) -> None:
        """Publish the node's state now; warnings and errors also go to the log."""
        self.level, self.message = level, message
        status = make_status(self._name, level, message, values, self._hardware_id)
        self._publisher.publish(make_array([status], self._node.get_clock().now().to_msg()))
        if level == OK:
            self._node.get_logger().debug(message)
        elif level == 1:
            self._node.get_logger().warning(message)
        else:
            self._node.get_logger().error(message)


def install_signal_halt(halt: Callable[[], None]) -> None:
    """On SIGINT/SIGTERM run ``halt()`` while rclpy still works, then shut rclpy down.

    rclpy's own handlers shut the context down inside the signal, so a node could no
    longer publish the stop that halts a moving arm. Call ``rclpy.init(...,
    signal_handler_options=SignalHandlerOptions.NO)`` first and spin with
    :func:`spin_until_shutdown`, which returns to Python often enough for the handler.
    """
    def handler(signum: int, frame: Any) -> None:
        try:
            halt()
        finally:
            rclpy.try_shutdown()

    for sig in (signal.SIGINT, signal.SIGTERM):
        signal.signal(sig, handler)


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
        DiagnosticsReporter(reporter).report(ERROR, f"cannot start: {error}")
        reporter.destroy_node()
        rclpy.try_shutdown()
        return 1
    install_signal_halt(getattr(node, "halt", lambda: None))
    executor = (executor_type or SingleThreadedExecutor)()
    executor.add_node(node)
    try:
        spin_until_shutdown(executor)
    finally:
        node.destroy_node()
        rclpy.try_shutdown()
    return 0
