"""Virtual hand physics and register bank, driven by a fake clock (no threads, no I/O)."""
from __future__ import annotations

import pytest

from mka_ur5_inspire.hand import registers as regs
from mka_ur5_inspire.hand.protocol import (CMD_READ, CMD_WRITE, REPLY_HEADER, Frame, decode_frame,
                                           pack_values, unpack_values)
from mka_ur5_inspire.hand.simulator import FaultInjector, SimConfig, VirtualHand


class Clock:
    def __init__(self) -> None:
        self.now = 0.0

    def __call__(self) -> float:
        return self.now


def make(**kwargs) -> tuple[VirtualHand, Clock]:
    clock = Clock()
    return VirtualHand(SimConfig(**kwargs), clock=clock), clock


def read(hand: VirtualHand, register: regs.Register) -> tuple[int, ...]:
    return unpack_values(hand.read_bytes(register.address, register.nbytes), register.width, register.signed)


def write(hand: VirtualHand, register: regs.Register, values) -> bool:
    return hand.write_bytes(register.address, pack_values(values, register.width, register.signed))


def test_fingers_move_at_configured_speed():
    hand, clock = make(max_rate=1000.0)
    write(hand, regs.SPEED_SET, [500] * 6)
    write(hand, regs.ANGLE_SET, [0] * 6)
    clock.now = 0.5
    assert read(hand, regs.ANGLE_ACT) == (750,) * 6
    assert read(hand, regs.STATUS) == (regs.STATUS_GRASPING,) * 6
    clock.now = 3.0
    assert read(hand, regs.ANGLE_ACT) == (0,) * 6
    assert read(hand, regs.STATUS) == (regs.STATUS_POSITION_REACHED,) * 6


def test_hold_value_leaves_actuator_alone():
    hand, clock = make()
    write(hand, regs.ANGLE_SET, [0, -1, 0, -1, 0, -1])
    clock.now = 2.0
    assert read(hand, regs.ANGLE_ACT) == (0, 1000, 0, 1000, 0, 1000)


def test_force_rises_on_object_and_stops_at_threshold():
    hand, clock = make(object_positions=(-1, -1, -1, 400, -1, -1), contact_stiffness=4.0)
    write(hand, regs.FORCE_SET, [300] * 6)
    write(hand, regs.ANGLE_SET, [0] * 6)
    clock.now = 2.0
    angles, forces, status = read(hand, regs.ANGLE_ACT), read(hand, regs.FORCE_ACT), read(hand, regs.STATUS)
    assert angles[3] == 400 and angles[0] == 0
    assert 300 <= forces[3] < 340 and forces[0] == 0
    assert status[3] == regs.STATUS_FORCE_REACHED
    write(hand, regs.ANGLE_SET, [1000] * 6)
    clock.now = 4.0
    assert read(hand, regs.FORCE_ACT) == (0,) * 6 and read(hand, regs.ANGLE_ACT) == (1000,) * 6


def test_jammed_finger_stalls_and_clear_error_resets():
    hand, clock = make(jam_positions=(-1, 600, -1, -1, -1, -1), stall_after_s=0.2)
    write(hand, regs.ANGLE_SET, [0] * 6)
    clock.now = 2.0
    assert read(hand, regs.ANGLE_ACT)[1] == 600
    assert read(hand, regs.STATUS)[1] == regs.STATUS_STALL
    assert read(hand, regs.ERROR)[1] == regs.ERROR_STALL
    assert read(hand, regs.FORCE_ACT)[1] == 0
    assert hand.write_bytes(regs.CLEAR_ERROR.address, b"\x01")
    assert read(hand, regs.ERROR) == (0,) * 6
    assert read(hand, regs.STATUS)[1] != regs.STATUS_STALL


def test_read_only_and_unknown_registers():
    hand, _ = make()
    assert not write(hand, regs.ANGLE_ACT, [0] * 6)
    assert hand.read_bytes(1200, 2) is None
    assert hand.read_bytes(regs.ANGLE_ACT.address, 14) is None
    assert hand.read_bytes(regs.ANGLE_ACT.address + 2, 2) == pack_values([1000], 2, True)


def test_frames_answered_only_for_own_id():
    hand, _ = make(hand_id=3)
    reply = hand.handle_frame(Frame(3, CMD_READ, regs.TEMP.address, b"\x06"))
    assert decode_frame(reply, REPLY_HEADER).data == bytes([35] * 6)
    assert hand.handle_frame(Frame(1, CMD_READ, regs.TEMP.address, b"\x06")) is None
    nack = hand.handle_frame(Frame(3, CMD_WRITE, regs.STATUS.address, bytes(6)))
    assert decode_frame(nack, REPLY_HEADER).data == b"\x00"


def test_modbus_word_view_packs_bytes_low_first():
    hand, clock = make(jam_positions=(600, -1, -1, -1, -1, -1))
    assert hand.write_words(regs.ANGLE_SET.address, [0] * 6)
    assert hand.read_words(regs.ANGLE_SET.address, 6) == [0] * 6
    clock.now = 2.0
    assert hand.read_words(regs.ERROR.address, 3) == [regs.ERROR_STALL, 0, 0]
    assert hand.read_words(regs.ANGLE_ACT.address + 1, 2) == [0, 0]
    assert hand.write_words(regs.CLEAR_ERROR.address, [1])
    assert hand.read_words(regs.ERROR.address, 3) == [0, 0, 0]
    assert not hand.write_words(regs.STATUS.address, [0])
    assert hand.read_words(regs.ANGLE_SET.address, 7) is None


def test_fault_injector_counts_and_validates():
    faults = FaultInjector()
    faults.inject("delay", count=2, delay_s=0.1)
    assert faults.take().kind == "delay" and faults.take().kind == "delay" and faults.take() is None
    with pytest.raises(ValueError, match="unknown fault"):
        faults.inject("smoke")


def test_sim_config_validated():
    with pytest.raises(ValueError, match="object_positions needs 6"):
        SimConfig(object_positions=(1, 2))
