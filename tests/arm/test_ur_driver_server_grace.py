"""ros_ur_driver backend: an action server briefly missing from the ROS graph is tolerated
for ``server_grace_s`` after it was last seen, never before it was seen at all."""
from __future__ import annotations

import time

import numpy as np
import pytest

from mka_ur5_inspire.arm.backend import BackendError
from mka_ur5_inspire.arm.ros.ur_driver_backend import RosUrDriverBackend, RosUrDriverConfig


class ListedServer:
    """Stands in for the ActionClient's graph query: ``listed`` says what the graph shows."""

    def __init__(self, listed: bool) -> None:
        self.listed = listed

    def server_is_ready(self) -> bool:
        return self.listed


class EmptyGraph:
    """Stands in for the node's graph counts: nothing listed."""

    def count_services(self, name: str) -> int:
        return 0

    def count_publishers(self, name: str) -> int:
        return 0


def backend_with(server: ListedServer, grace_s: float) -> RosUrDriverBackend:
    backend = RosUrDriverBackend(RosUrDriverConfig(program_running_topic="", server_grace_s=grace_s),
                                 node=EmptyGraph())
    backend._client = server
    backend._joints = (np.zeros(6), np.zeros(6), time.monotonic() + 3600.0)  # always fresh
    return backend


def test_a_server_never_seen_is_not_available():
    backend = backend_with(ListedServer(False), grace_s=60.0)
    assert "is not available" in backend.ready()


def test_a_seen_server_missing_for_a_moment_stays_available():
    server = ListedServer(True)
    backend = backend_with(server, grace_s=60.0)
    assert backend.ready() is None
    server.listed = False
    assert backend.ready() is None


def test_a_server_missing_beyond_the_grace_is_not_available():
    server = ListedServer(True)
    backend = backend_with(server, grace_s=0.01)
    assert backend.ready() is None
    server.listed = False
    time.sleep(0.05)
    assert "is not available" in backend.ready()
    server.listed = True
    assert backend.ready() is None


def test_the_grace_must_be_positive():
    with pytest.raises(BackendError, match="server_grace_s"):
        RosUrDriverBackend(RosUrDriverConfig(server_grace_s=0.0), node=object())
