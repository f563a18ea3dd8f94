"""Hand test fixtures: every test must leave no extra thread behind."""
from __future__ import annotations

import threading
import time

import pytest


@pytest.fixture(autouse=True)
def no_thread_leak():
    """Fail a test that leaves hand threads running (bus workers, simulator servers: "inspire-*")."""
    before = set(threading.enumerate())
    yield
    deadline = time.monotonic() + 3.0
    while time.monotonic() < deadline:
        extra = [t for t in threading.enumerate()
                 if t not in before and t.is_alive() and t.name.startswith("inspire")]
        if not extra:
            return
        time.sleep(0.02)
    pytest.fail(f"threads leaked: {[t.name for t in extra]}")
