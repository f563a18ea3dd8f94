"""Modbus TCP transport for the DFTP/E2 hand variants (pymodbus client).

The register map is the serial one: a block starts at the same address, 16-bit values
take one holding register per actuator and byte-wide blocks (ERROR, STATUS, TEMP,
single-byte commands) pack two bytes per register, low byte first.
"""
from __future__ import annotations

from dataclasses import dataclass
from typing import Callable

from pymodbus.client import ModbusTcpClient
from pymodbus.exceptions import ModbusException
from pymodbus.pdu import ModbusPDU

from .bus import BusWorker, TransportError
from .registers import Register


@dataclass(frozen=True)
class ModbusSettings:
    """Server address and timing. ``timeout_s`` bounds one request; each call is tried
    ``1 + retries`` times."""

    host: str = "192.168.11.210"
    port: int = 6000
    hand_id: int = 1
    timeout_s: float = 0.1
    retries: int = 3


def bytes_to_words(data: bytes) -> list[int]:
    """Register bytes -> 16-bit words (little-endian pairs; an odd tail is zero-padded)."""
    padded = bytes(data) + (b"\x00" if len(data) % 2 else b"")
    return [padded[i] | (padded[i + 1] << 8) for i in range(0, len(padded), 2)]


def words_to_bytes(words: list[int], nbytes: int) -> bytes:
    """16-bit words -> the first ``nbytes`` register bytes."""
    return b"".join(int(w & 0xFFFF).to_bytes(2, "little") for w in words)[:nbytes]


class ModbusTransport:
    """Holding-register reads and writes, all on one worker thread, retried on failure."""

    def __init__(self, settings: ModbusSettings) -> None:
        if settings.timeout_s <= 0 or settings.retries < 0:
            raise ValueError(f"timeout_s must be > 0 and retries >= 0, got {settings}")
        self.settings = settings
        self._client = ModbusTcpClient(settings.host, port=settings.port, timeout=settings.timeout_s,
                                       retries=0, reconnect_delay=0.0)
        attempts = settings.retries + 1
        self._worker = BusWorker("inspire-modbus", attempts * 3 * settings.timeout_s + 1.0)
        self.transactions = 0
        self.failed_attempts = 0

    def read(self, register: Register) -> bytes:
        def job() -> bytes:
            response = self._retry(register, lambda: self._client.read_holding_registers(
                register.address, count=register.nwords, device_id=self.settings.hand_id))
            return words_to_bytes(list(response.registers), register.nbytes)
        return self._worker.call(job, f"read {register.name}")

    def write(self, register: Register, data: bytes) -> None:
        if len(data) != register.nbytes:
            raise ValueError(f"{register.name} takes {register.nbytes} bytes, got {len(data)}")
        words = bytes_to_words(data)
        self._worker.call(lambda: self._retry(register, lambda: self._client.write_registers(
            register.address, words, device_id=self.settings.hand_id)), f"write {register.name}")

    def close(self) -> None:
        self._worker.close(self._client.close)

    def _retry(self, register: Register, request: Callable[[], ModbusPDU]) -> ModbusPDU:
        """Run ``request`` up to ``1 + retries`` times, reconnecting after failures."""
        settings = self.settings
        reason, detail = "timeout", "no reply"
        for _ in range(settings.retries + 1):
            try:
                if not self._client.connected and not self._client.connect():
                    reason, detail = "connect", f"cannot reach {settings.host}:{settings.port}"
                    self.failed_attempts += 1
                    continue
                response = request()
            except ModbusException as error:
                reason, detail = "io_error", str(error)
                self._client.close()
                self.failed_attempts += 1
                continue
            if response.isError():
                raise TransportError("exception_response", f"hand {settings.hand_id} rejected "
                                     f"{register.name} ({register.address}): {response}")
            self.transactions += 1
            return response
        raise TransportError(reason, f"no reply from {settings.host}:{settings.port} unit "
                             f"{settings.hand_id} for {register.name} after {settings.retries + 1} "
                             f"attempts; last: {detail}")
