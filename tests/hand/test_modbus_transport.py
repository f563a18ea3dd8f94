"""Modbus TCP transport against the virtual hand on a loopback pymodbus server."""
from __future__ import annotations

import time

import pytest

from mka_ur5_inspire.hand import registers as regs
from mka_ur5_inspire.hand.bus import TransportError
from mka_ur5_inspire.hand.modbus_transport import (ModbusSettings, ModbusTransport, bytes_to_words,
                                                   words_to_bytes)
from mka_ur5_inspire.hand.protocol import pack_values, unpack_values
from mka_ur5_inspire.hand.sim_modbus import LOOPBACK, ModbusHandServer, free_loopback_port
from mka_ur5_inspire.hand.simulator import SimConfig, VirtualHand

TIMEOUT_S = 0.3
RETRIES = 1
BOUND_S = (RETRIES + 1) * 3 * TIMEOUT_S + 1.0


@pytest.fixture
def bus():
    hand = VirtualHand(SimConfig(max_rate=5000.0, jam_positions=(-1, 500, -1, -1, -1, -1)))
    server = ModbusHandServer(hand)
    transport = ModbusTransport(ModbusSettings(host=LOOPBACK, port=server.port, timeout_s=TIMEOUT_S,
                                               retries=RETRIES))
    yield hand, server, transport
    transport.close()
    server.close()


def test_word_packing():
    assert bytes_to_words(bytes([1, 2, 3])) == [0x0201, 0x0003]
    assert words_to_bytes([0x0201, 0x0003], 3) == bytes([1, 2, 3])
    assert words_to_bytes(bytes_to_words(pack_values([-1, 1000], 2, True)), 4) == pack_values([-1, 1000], 2, True)


def listening_addresses(port: int) -> set[str]:
    """Local addresses (hex, as in /proc/net/tcp*) of sockets listening on ``port``."""
    found = set()
    for table in ("/proc/net/tcp", "/proc/net/tcp6"):
        with open(table) as rows:
            for row in list(rows)[1:]:
                local, state = row.split()[1], row.split()[3]
                address, hex_port = local.split(":")
                if state == "0A" and int(hex_port, 16) == port:
                    found.add(address)
    return found


def test_server_listens_on_loopback_only(bus):
    _, server, _ = bus
    assert listening_addresses(server.port) == {"0100007F"}


def test_read_write_same_register_map(bus):
    _, _, transport = bus
    assert unpack_values(transport.read(regs.ANGLE_ACT), 2, True) == (1000,) * 6
    transport.write(regs.ANGLE_SET, pack_values([0, 0, -1, 300, 300, 300], 2, True))
    time.sleep(0.6)
    assert unpack_values(transport.read(regs.ANGLE_ACT), 2, True) == (0, 500, 1000, 300, 300, 300)
    status = unpack_values(transport.read(regs.STATUS), 1, False)
    assert status[1] == regs.STATUS_STALL and status[0] == regs.STATUS_POSITION_REACHED
    assert unpack_values(transport.read(regs.ERROR), 1, False)[1] == regs.ERROR_STALL
    transport.write(regs.CLEAR_ERROR, b"\x01")
    assert unpack_values(transport.read(regs.ERROR), 1, False) == (0,) * 6


def test_short_delay_is_absorbed(bus):
    _, server, transport = bus
    server.faults.inject("delay", delay_s=TIMEOUT_S / 4)
    assert unpack_values(transport.read(regs.TEMP), 1, False) == (35,) * 6
    assert transport.failed_attempts == 0 and server.faults.applied == ["delay"]


def test_long_delay_recovers_or_fails_within_bound(bus):
    _, server, transport = bus
    server.faults.inject("delay", delay_s=2 * TIMEOUT_S)
    start = time.monotonic()
    try:
        transport.read(regs.TEMP)
    except TransportError as error:
        assert error.reason in ("io_error", "timeout")
    assert time.monotonic() - start < BOUND_S
    assert unpack_values(transport.read(regs.TEMP), 1, False) == (35,) * 6


def test_exception_response_and_read_only_write(bus):
    _, server, transport = bus
    server.faults.inject("exception")
    with pytest.raises(TransportError) as caught:
        transport.read(regs.ANGLE_ACT)
    assert caught.value.reason == "exception_response" and "ANGLE_ACT" in str(caught.value)
    with pytest.raises(TransportError, match="exception_response"):
        transport.write(regs.FORCE_ACT, pack_values([0] * 6, 2, True))


def test_disconnect_fails_clearly_then_reconnects(bus):
    _, server, transport = bus
    assert transport.read(regs.TEMP)
    server.disconnect()
    start = time.monotonic()
    with pytest.raises(TransportError) as caught:
        transport.read(regs.TEMP)
    assert time.monotonic() - start < BOUND_S
    assert caught.value.reason in ("connect", "io_error")
    server.reconnect()
    assert unpack_values(transport.read(regs.TEMP), 1, False) == (35,) * 6


def test_unreachable_server_is_a_clear_error():
    transport = ModbusTransport(ModbusSettings(host=LOOPBACK, port=free_loopback_port(), timeout_s=0.1,
                                               retries=1))
    try:
        with pytest.raises(TransportError) as caught:
            transport.read(regs.STATUS)
        assert caught.value.reason == "connect" and "127.0.0.1" in str(caught.value)
    finally:
        transport.close()
