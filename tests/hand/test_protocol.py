"""Codec: golden frames from the documented framing, round trips, rejected frames."""
from __future__ import annotations

import pytest

from mka_ur5_inspire.hand import registers as regs
from mka_ur5_inspire.hand.protocol import (CMD_READ, CMD_WRITE, REPLY_HEADER, REQUEST_HEADER, Frame,
                                           FrameScanner, ProtocolError, check_actuator_values,
                                           decode_frame, encode_read_request, encode_reply,
                                           encode_write_request, pack_values, unpack_values)


def h(text: str) -> bytes:
    return bytes.fromhex(text)


# Checksums worked by hand: low byte of the sum of the bytes after the header.
READ_ANGLE_ACT = h("EB 90 01 04 11 0A 06 0C 32")          # 1+4+0x11+0x0A+6+12 = 0x32
WRITE_ANGLES_OPEN = h("EB 90 01 0F 12 CE 05" + " E8 03" * 6 + " 77")  # 245 + 6*235 = 0x677
WRITE_ACK = h("90 EB 01 04 12 CE 05 01 EB")              # 1+4+0x12+0xCE+5+1 = 0xEB
CLEAR_ERROR_ID2 = h("EB 90 02 04 12 EC 03 01 08")        # 2+4+0x12+0xEC+3+1 = 0x108


def test_golden_requests():
    assert encode_read_request(1, regs.ANGLE_ACT.address, regs.ANGLE_ACT.nbytes) == READ_ANGLE_ACT
    assert encode_write_request(1, regs.ANGLE_SET.address, pack_values([1000] * 6, 2, True)) == WRITE_ANGLES_OPEN
    assert encode_write_request(2, regs.CLEAR_ERROR.address, b"\x01") == CLEAR_ERROR_ID2


def test_golden_reply_decodes():
    frame = decode_frame(WRITE_ACK, REPLY_HEADER)
    assert frame == Frame(1, CMD_WRITE, regs.ANGLE_SET.address, b"\x01")
    assert encode_reply(1, CMD_WRITE, 1486, b"\x01") == WRITE_ACK


@pytest.mark.parametrize("values", [[0, 1000, 500, -1, 1, 999], [1000] * 6, [-1] * 6])
def test_round_trip_values(values):
    request = encode_write_request(7, regs.FORCE_SET.address, pack_values(values, 2, True))
    frame = decode_frame(request, REQUEST_HEADER)
    assert (frame.hand_id, frame.cmd, frame.address) == (7, CMD_WRITE, 1498)
    assert list(unpack_values(frame.data, 2, True)) == values


def test_round_trip_read_reply():
    data = pack_values([10, 20, 30, 40, 50, 60], 2, True)
    reply = encode_reply(1, CMD_READ, regs.FORCE_ACT.address, data)
    assert decode_frame(reply, REPLY_HEADER).data == data


@pytest.mark.parametrize("raw, reason", [
    (WRITE_ACK[:6], "short"),
    (b"\x91\xeb" + WRITE_ACK[2:], "bad_header"),
    (WRITE_ACK[:3] + b"\x05" + WRITE_ACK[4:], "bad_length"),
    (WRITE_ACK + b"\x00", "bad_length"),
    (WRITE_ACK[:-1] + b"\x00", "bad_checksum"),
    (encode_reply(1, 0x13, 1486, b"\x01"), "bad_cmd"),
])
def test_malformed_frames_rejected_with_reason(raw, reason):
    with pytest.raises(ProtocolError) as caught:
        decode_frame(raw, REPLY_HEADER)
    assert caught.value.reason == reason


def test_request_header_is_not_a_reply():
    with pytest.raises(ProtocolError, match="bad_header"):
        decode_frame(READ_ANGLE_ACT, REPLY_HEADER)


def test_scanner_resyncs_after_garbage_and_split_input():
    scanner = FrameScanner(REPLY_HEADER)
    frames = []
    for byte in b"\x00\x90\x13\xeb\x90" + WRITE_ACK + WRITE_ACK:
        scanner.feed(bytes((byte,)))
        while (frame := scanner.next_frame()) is not None:
            frames.append(frame)
    assert frames == [decode_frame(WRITE_ACK, REPLY_HEADER)] * 2
    assert scanner.discarded == 5


def test_scanner_reports_bad_checksum_then_finds_next_frame():
    scanner = FrameScanner(REPLY_HEADER)
    scanner.feed(b"\xff\xff" + WRITE_ACK[:-1] + b"\x00" + WRITE_ACK)
    with pytest.raises(ProtocolError, match="bad_checksum"):
        scanner.next_frame()
    assert scanner.next_frame() == decode_frame(WRITE_ACK, REPLY_HEADER)
    assert scanner.next_frame() is None
    assert scanner.discarded > 0


def test_scanner_rejects_impossible_length():
    scanner = FrameScanner(REPLY_HEADER)
    scanner.feed(h("90 EB 01 02 12 00"))
    with pytest.raises(ProtocolError, match="bad_length"):
        scanner.next_frame()


@pytest.mark.parametrize("kwargs, reason", [
    (dict(hand_id=256, address=1486, nbytes=12), "bad_id"),
    (dict(hand_id=1, address=70000, nbytes=12), "bad_address"),
    (dict(hand_id=1, address=1486, nbytes=0), "bad_count"),
])
def test_encoder_rejects_out_of_range_fields(kwargs, reason):
    with pytest.raises(ProtocolError) as caught:
        encode_read_request(**kwargs)
    assert caught.value.reason == reason


def test_value_packing_rejects_overflow():
    with pytest.raises(ProtocolError, match="bad_value"):
        pack_values([70000], 2, True)


@pytest.mark.parametrize("values, match", [
    ([0] * 5, "expected 6"),
    ([0, 0, 0, 0, 0, 1001], r"\[5\] = 1001 outside"),
    ([0, 0, -2, 0, 0, 0], r"\[2\] = -2"),
    ([0, 0, 0.5, 0, 0, 0], "not an integer"),
])
def test_actuator_values_checked(values, match):
    with pytest.raises(ValueError, match=match):
        check_actuator_values(values)


def test_hold_only_where_allowed():
    assert check_actuator_values([-1] * 6) == (-1,) * 6
    with pytest.raises(ValueError, match="outside 0..1000$"):
        check_actuator_values([-1] * 6, allow_hold=False)


def test_status_and_error_names():
    assert regs.status_name(3) == "force_reached"
    assert regs.status_name(6) == "stall"
    assert regs.status_name(4) == "unknown_4"
    assert regs.error_names(0x05) == ("stall", "overcurrent")
    assert regs.error_names(0x40) == ("unknown_0x40",)
    assert regs.ERROR.nwords == 3 and regs.ANGLE_SET.nwords == 6
