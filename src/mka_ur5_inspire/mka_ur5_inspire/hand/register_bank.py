"""The Inspire register bank behind a simulated hand's wire servers (pure Python, thread-safe).

:class:`RegisterBank` answers the byte protocol (:meth:`~RegisterBank.handle_frame`, byte
addresses) and the Modbus view (:meth:`~RegisterBank.read_words`, one 16-bit register per
value) over the register map of :mod:`.registers`: addressing, bounds, read-only blocks and
the stored bytes of registers nothing computes. What stands behind the registers is a
subclass's business — the time-driven finger model of :class:`~.simulator.VirtualHand`,
or the MuJoCo hand of the simulated cell (``mka_sim``) — through three hooks, all called
with the bank's lock held:

- :meth:`~RegisterBank._advance`: bring the fingers up to "now" before any access;
- :meth:`~RegisterBank._live_values`: the values of a register computed from the fingers
  (measured angles, forces, status...), or None for a stored register;
- :meth:`~RegisterBank._apply`: act on written values (a new ANGLE_SET...); returns whether
  the written bytes are stored.

The wire servers (``sim_serial``, ``sim_modbus``) take any bank.
"""
from __future__ import annotations

import threading
from typing import Sequence

from .protocol import ACK_OK, CMD_READ, CMD_WRITE, Frame, encode_reply, pack_values, unpack_values
from .registers import REGISTERS, Register


class RegisterBank:
    """Register storage and addressing of one hand with id ``hand_id``; ``lock`` (default: a
    new one) guards every access, so a subclass may share it with whatever moves its fingers."""

    def __init__(self, hand_id: int, lock: threading.RLock | threading.Lock | None = None) -> None:
        self.hand_id = hand_id
        self._lock = lock if lock is not None else threading.Lock()
        self._stored: dict[str, bytes] = {r.name: bytes(r.nbytes) for r in REGISTERS.values()}
        self._stored["HAND_ID"] = bytes((hand_id,))
        self.requests = 0

    # --- hooks (called with the lock held) --------------------------------------------
    def _advance(self) -> None:
        """Bring the fingers up to now."""

    def _live_values(self, register: Register) -> list[int] | None:
        """The register's values computed from the fingers, or None (stored register)."""
        return None

    def _apply(self, register: Register, values: tuple[int, ...]) -> bool:
        """Act on the register's new ``values``; True stores the written bytes."""
        return True

    # --- protocol entry points -------------------------------------------------------
    def handle_frame(self, frame: Frame) -> bytes | None:
        """Reply bytes to a serial request frame, ``None`` when not addressed to this hand
        or the address is not a register."""
        if frame.hand_id != self.hand_id:
            return None
        self.requests += 1
        if frame.cmd == CMD_READ:
            data = self.read_bytes(frame.address, frame.data[0]) if len(frame.data) == 1 else None
            return None if data is None else encode_reply(frame.hand_id, CMD_READ, frame.address, data)
        ack = ACK_OK if self.write_bytes(frame.address, frame.data) else 0
        return encode_reply(frame.hand_id, CMD_WRITE, frame.address, bytes((ack,)))

    def read_bytes(self, address: int, nbytes: int) -> bytes | None:
        """``nbytes`` at byte ``address`` (inside one register block), ``None`` otherwise."""
        located = locate(address, nbytes, byte_addressing=True)
        if located is None:
            return None
        register, offset = located
        return self._block(register)[offset:offset + nbytes]

    def write_bytes(self, address: int, data: bytes) -> bool:
        """Write at byte ``address``; ``False`` for read-only or unknown addresses."""
        located = locate(address, len(data), byte_addressing=True)
        if located is None or not located[0].writable:
            return False
        return self._write(located[0], located[1], bytes(data))

    def read_words(self, address: int, count: int) -> list[int] | None:
        """Modbus view: ``count`` 16-bit registers at register ``address``."""
        located = locate(address, count, byte_addressing=False)
        if located is None:
            return None
        register, offset = located
        block = self._block(register) + b"\x00"
        return [block[i] | (block[i + 1] << 8) for i in range(offset, offset + 2 * count, 2)]

    def write_words(self, address: int, words: Sequence[int]) -> bool:
        """Modbus view: write 16-bit registers at register ``address``."""
        located = locate(address, len(words), byte_addressing=False)
        if located is None or not located[0].writable:
            return False
        register, offset = located
        data = b"".join(int(w & 0xFFFF).to_bytes(2, "little") for w in words)
        return self._write(register, offset, data[:register.nbytes - offset])

    # --- internals --------------------------------------------------------------------
    def _block(self, register: Register) -> bytes:
        with self._lock:
            self._advance()
            return self._current_bytes(register)

    def _current_bytes(self, register: Register) -> bytes:
        """The register's bytes now: live values where the subclass computes them."""
        live = self._live_values(register)
        if live is not None:
            return pack_values(live, register.width, register.signed)
        return self._stored[register.name]

    def _write(self, register: Register, offset: int, data: bytes) -> bool:
        with self._lock:
            self._advance()
            block = bytearray(self._current_bytes(register))
            block[offset:offset + len(data)] = data
            if self._apply(register, unpack_values(bytes(block), register.width, register.signed)):
                self._stored[register.name] = bytes(block)
            return True


def locate(address: int, size: int, byte_addressing: bool) -> tuple[Register, int] | None:
    """Register containing ``size`` bytes (serial) or words (Modbus) at ``address``, and the
    byte offset into it."""
    for register in REGISTERS.values():
        extent = register.nbytes if byte_addressing else register.nwords
        if register.address <= address and address + size <= register.address + extent and size > 0:
            offset = address - register.address
            return register, offset if byte_addressing else 2 * offset
    return None
