"""What every hand transport offers, and the single worker thread that does all bus I/O."""
from __future__ import annotations

import threading
from concurrent.futures import ThreadPoolExecutor, TimeoutError as FutureTimeout
from typing import Callable, Protocol, TypeVar

from .registers import Register

T = TypeVar("T")


class TransportError(Exception):
    """The bus failed: no (valid) reply after the retries, a refused write, a lost port.

    ``reason`` is a short tag (``timeout``, ``bad_checksum``, ``nack``, ``io_error``,
    ``closed``, ...), the message says which hand, register and how many attempts.
    """

    def __init__(self, reason: str, detail: str) -> None:
        super().__init__(f"{reason}: {detail}")
        self.reason = reason
        self.detail = detail


class Transport(Protocol):
    """Register-level access to one hand; every call returns or raises within its timeout."""

    def read(self, register: Register) -> bytes:
        """The register's bytes (``register.nbytes``, little-endian values)."""

    def write(self, register: Register, data: bytes) -> None:
        """Write ``data`` (``register.nbytes`` bytes) and verify the acknowledgement."""

    def close(self) -> None:
        """Release the bus and stop the worker thread; further calls raise ``TransportError``."""


class BusWorker:
    """Runs bus jobs one at a time on one thread; callers wait at most ``call_timeout_s``."""

    def __init__(self, name: str, call_timeout_s: float) -> None:
        self.call_timeout_s = call_timeout_s
        self._executor = ThreadPoolExecutor(max_workers=1, thread_name_prefix=name)
        self._lock = threading.Lock()
        self._closed = False

    def call(self, job: Callable[[], T], what: str) -> T:
        """Run ``job`` on the bus thread and return its result (re-raising its exception)."""
        with self._lock:
            if self._closed:
                raise TransportError("closed", f"{what}: transport is closed")
            future = self._executor.submit(job)
        try:
            return future.result(timeout=self.call_timeout_s)
        except FutureTimeout:
            future.cancel()
            raise TransportError("worker_timeout",
                                 f"{what}: bus thread gave no result within {self.call_timeout_s:.3f} s") from None

    def close(self, final_job: Callable[[], None]) -> None:
        """Run ``final_job`` (closing the port) on the bus thread, then stop the thread."""
        with self._lock:
            if self._closed:
                return
            self._closed = True
            self._executor.submit(final_job)
        self._executor.shutdown(wait=True, cancel_futures=False)
