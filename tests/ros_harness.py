"""Helpers for tests that run real rclpy nodes: an isolated context, a spinning
executor, waiting on conditions, and installed node executables as subprocesses.

The harness spins its nodes with one ``SingleThreadedExecutor``, not rclpy's
``MultiThreadedExecutor``: in rclpy 7.1.6 (our pinned Jazzy wheel) the latter hands a
ready callback to its thread pool again on every wake-up until the pool has started it,
so the fake arm's 125 Hz timer and the driver's joint-state subscription queued behind
hundreds of such duplicates (measured: pool queue up to ~600, 4x more hand-outs than
runs) and joint states arrived with gaps beyond the driver's 0.5 s state timeout, at
three times the CPU. A test whose node must run a callback beside a long one (a node
whose own ``main`` spins multi-threaded) asks for ``ros_harness(threads=2)``."""
from __future__ import annotations

import contextlib
import os
import subprocess
import threading
import time
from pathlib import Path
from typing import Callable, Iterator, Sequence

import rclpy
from rclpy.executors import MultiThreadedExecutor, SingleThreadedExecutor
from rclpy.node import Node

REPO = Path(__file__).resolve().parents[1]
INSTALL = REPO / "install"


class RosHarness:
    """Owns an rclpy context and a background executor, single-threaded unless ``threads``
    > 1 (module docstring); create nodes with :meth:`node`."""

    def __init__(self, threads: int = 1) -> None:
        if not (isinstance(threads, int) and threads >= 1):
            raise ValueError(f"threads must be an integer >= 1, got {threads!r}")
        self.context = rclpy.Context()
        rclpy.init(context=self.context)
        self.executor = (SingleThreadedExecutor(context=self.context) if threads == 1 else
                         MultiThreadedExecutor(num_threads=threads, context=self.context))
        self._nodes: list[Node] = []
        self._cleanups: list[Callable[[], None]] = []
        self._thread = threading.Thread(target=self._spin, daemon=True)
        self._thread.start()

    def _spin(self) -> None:
        with contextlib.suppress(Exception):
            self.executor.spin()

    def node(self, name: str, **kwargs) -> Node:
        return self.add(rclpy.create_node(name, context=self.context, **kwargs))

    def add(self, node: Node) -> Node:
        """Spin ``node`` (created with ``context=harness.context``); destroyed on close."""
        self._nodes.append(node)
        self.executor.add_node(node)
        return node

    def add_cleanup(self, cleanup: Callable[[], None]) -> None:
        """Call ``cleanup`` on close, after the executor stopped and before the nodes are
        destroyed (e.g. a backend's ``close``, which destroys the action client it put on a
        plain node: rclpy's ``destroy_node`` does not)."""
        self._cleanups.append(cleanup)

    def close(self) -> None:
        self.executor.shutdown(timeout_sec=2.0)
        for cleanup in self._cleanups:
            cleanup()
        for node in self._nodes:
            node.destroy_node()
        rclpy.shutdown(context=self.context)
        self._thread.join(timeout=2.0)


@contextlib.contextmanager
def ros_harness(threads: int = 1) -> Iterator[RosHarness]:
    harness = RosHarness(threads)
    try:
        yield harness
    finally:
        harness.close()


def wait_for(predicate: Callable[[], bool], timeout: float = 10.0, period: float = 0.02) -> bool:
    """Poll ``predicate`` until true or ``timeout`` seconds pass; returns its last value."""
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline:
        if predicate():
            return True
        time.sleep(period)
    return bool(predicate())


def executable(package: str, name: str) -> Path:
    """Path of an installed console script, where ``ros2 run package name`` finds it."""
    path = INSTALL / package / "lib" / package / name
    if not path.is_file():
        raise FileNotFoundError(f"{path} missing: run scripts/setup.sh")
    return path


@contextlib.contextmanager
def run_node(package: str, name: str, args: Sequence[str] = ()) -> Iterator[subprocess.Popen]:
    """Start an installed node as a subprocess (``ros2 run`` equivalent); stop it on exit."""
    process = subprocess.Popen([str(executable(package, name)), *args], env=dict(os.environ),
                               stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
    try:
        yield process
    finally:
        process.terminate()
        try:
            process.wait(timeout=10)
        except subprocess.TimeoutExpired:
            process.kill()
            process.wait()
