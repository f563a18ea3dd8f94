"""Serves a hand's register bank (a :class:`~.simulator.VirtualHand`, or any
:class:`~.register_bank.RegisterBank`) as a Modbus TCP server (pymodbus) on 127.0.0.1 only.

Holding registers start at the serial byte addresses (see ``modbus_transport``).
Faults: ``delay`` and ``exception`` per request from the :class:`FaultInjector`, and
:meth:`disconnect`/:meth:`reconnect`, which stop and restart the listening server.
"""
from __future__ import annotations

import asyncio
import socket
import threading

from pymodbus.constants import ExcCodes
from pymodbus.server import ModbusTcpServer
from pymodbus.simulator import DataType, SimData, SimDevice

from .registers import REGISTERS
from .register_bank import RegisterBank
from .simulator import FaultInjector

LOOPBACK = "127.0.0.1"
READ_CODES = (3, 4)


def free_loopback_port() -> int:
    """A TCP port free on 127.0.0.1 right now."""
    with socket.socket(socket.AF_INET, socket.SOCK_STREAM) as probe:
        probe.bind((LOOPBACK, 0))
        return probe.getsockname()[1]


class ModbusHandServer:
    """A pymodbus TCP server thread for one hand's register bank, bound to
    127.0.0.1:``port`` (0 = a free port, then in :attr:`port`)."""

    def __init__(self, hand: RegisterBank, faults: FaultInjector | None = None, port: int = 0,
                 start_timeout_s: float = 5.0) -> None:
        self.hand = hand
        self.faults = faults or FaultInjector()
        self.port = port or free_loopback_port()
        self._start_timeout_s = start_timeout_s
        self._device = SimDevice(
            id=hand.hand_id,
            simdata=[SimData(r.address, count=r.nwords, values=0, datatype=DataType.REGISTERS,
                             readonly=not r.writable) for r in REGISTERS.values()],
            action=self._action)
        self._loop: asyncio.AbstractEventLoop | None = None
        self._server: ModbusTcpServer | None = None
        self._thread: threading.Thread | None = None
        self.reconnect()

    def reconnect(self) -> None:
        """(Re)start listening; no-op while running."""
        if self._thread is not None:
            return
        started = threading.Event()
        self._thread = threading.Thread(target=self._run, args=(started,), name="inspire-sim-modbus",
                                        daemon=True)
        self._thread.start()
        if not started.wait(self._start_timeout_s) or self._server is None:
            self.disconnect()
            raise RuntimeError(f"Modbus hand simulator did not start on {LOOPBACK}:{self.port}")
        self.faults.disconnected = False

    def disconnect(self) -> None:
        """Stop the server (clients see the connection drop); no-op while stopped."""
        if self._thread is None:
            return
        if self._loop is not None and self._server is not None and self._loop.is_running():
            future = asyncio.run_coroutine_threadsafe(self._server.shutdown(), self._loop)
            future.result(timeout=self._start_timeout_s)
        self._thread.join(timeout=self._start_timeout_s)
        self._thread = self._server = self._loop = None
        self.faults.disconnected = True

    def close(self) -> None:
        """Stop the server for good."""
        self.disconnect()

    def _run(self, started: threading.Event) -> None:
        loop = asyncio.new_event_loop()
        self._loop = loop
        try:
            loop.run_until_complete(self._serve(started))
        finally:
            loop.run_until_complete(loop.shutdown_asyncgens())
            loop.close()
            started.set()

    async def _serve(self, started: threading.Event) -> None:
        server = ModbusTcpServer(self._device, address=(LOOPBACK, self.port))
        await server.serve_forever(background=True)
        self._server = server
        started.set()
        await server.serving

    async def _action(self, function_code: int, start_address: int, address: int, count: int,
                      current_registers: list[int], set_values: list[int] | None) -> ExcCodes | None:
        fault = self.faults.take()
        if fault is not None and fault.kind == "delay":
            await asyncio.sleep(fault.delay_s)
        if fault is not None and fault.kind == "exception":
            return ExcCodes.DEVICE_FAILURE
        offset = address - start_address
        if set_values is None and function_code in READ_CODES:
            words = self.hand.read_words(address, count)
            if words is None:
                return ExcCodes.ILLEGAL_ADDRESS
            current_registers[offset:offset + count] = words
            return None
        if set_values is not None and not self.hand.write_words(address, list(set_values)):
            return ExcCodes.ILLEGAL_ADDRESS
        return None
