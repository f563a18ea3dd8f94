"""Serves a :class:`VirtualHand` over a pseudo-terminal with the Inspire byte protocol.

Pure Python (``pty.openpty``, no socat): open ``server.port`` with pyserial like a USB
RS485 adapter. Wire faults from the :class:`FaultInjector` are applied to the replies.
"""
from __future__ import annotations

import os
import select
import threading
import time
import tty

from .protocol import REQUEST_HEADER, FrameScanner, ProtocolError
from .simulator import FaultInjector, VirtualHand

GARBAGE = bytes((0x90, 0x00, 0xEB, 0x90, 0x55, 0xAA, 0x13, 0x90))


class PtyHandServer:
    """A thread answering requests on a pty; ``close()`` stops it and frees the pty."""

    def __init__(self, hand: VirtualHand, faults: FaultInjector | None = None,
                 poll_s: float = 0.05) -> None:
        self.hand = hand
        self.faults = faults or FaultInjector()
        self._poll_s = poll_s
        self._master, self._slave = os.openpty()
        tty.setraw(self._slave)
        self.port = os.ttyname(self._slave)
        self._wake_r, self._wake_w = os.pipe()
        self._scanner = FrameScanner(REQUEST_HEADER)
        self._stop = threading.Event()
        self.rejected: list[str] = []
        self._thread = threading.Thread(target=self._serve, name="inspire-sim-pty", daemon=True)
        self._thread.start()

    def close(self) -> None:
        """Stop serving and close the pty (idempotent)."""
        if self._stop.is_set():
            return
        self._stop.set()
        os.write(self._wake_w, b"x")
        self._thread.join(timeout=2.0)
        for fd in (self._master, self._slave, self._wake_r, self._wake_w):
            os.close(fd)

    def _serve(self) -> None:
        while not self._stop.is_set():
            ready, _, _ = select.select([self._master, self._wake_r], [], [], self._poll_s)
            if self._master not in ready:
                continue
            try:
                chunk = os.read(self._master, 4096)
            except OSError:
                continue
            if self.faults.disconnected:
                continue
            self._scanner.feed(chunk)
            self._answer_all()

    def _answer_all(self) -> None:
        while True:
            try:
                frame = self._scanner.next_frame()
            except ProtocolError as error:
                self.rejected.append(error.reason)
                continue
            if frame is None:
                return
            reply = self.hand.handle_frame(frame)
            if reply is not None:
                self._send(reply)

    def _send(self, reply: bytes) -> None:
        fault = self.faults.take()
        if fault is not None:
            if fault.kind == "no_reply":
                return
            if fault.kind == "delay":
                time.sleep(fault.delay_s)
            elif fault.kind == "corrupt_checksum":
                reply = reply[:-1] + bytes((reply[-1] ^ 0xFF,))
            elif fault.kind == "drop_bytes":
                middle = len(reply) // 2
                reply = reply[:middle] + reply[middle + fault.size:]
            elif fault.kind == "garbage":
                reply = (GARBAGE * (fault.size // len(GARBAGE) + 1))[:fault.size] + reply
        os.write(self._master, reply)
