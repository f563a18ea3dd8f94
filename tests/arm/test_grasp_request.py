"""GraspRequestAssembler: one request = the parts of one plan with one exact stamp; any
invalid, missing, late, stale or future part drops the whole request (issue 13 item 1, 5)."""
from __future__ import annotations

import itertools

import pytest

from mka_msgs_py.stamps import NS_PER_S
from mka_ur5_inspire.arm.grasp_request import (GraspRequestAssembler, RequestConfig,
                                               RequestDropped)

PARTS = {"pregrasp": "P", "wrist": "W", "close": (0,) * 6, "preshape": (500,) * 6}
NOW = 1000.0
STAMP = 1000 * NS_PER_S


def assembler(need_gestures: bool = True, **config) -> GraspRequestAssembler:
    return GraspRequestAssembler(RequestConfig(**config), need_gestures=need_gestures)


@pytest.mark.parametrize("order", list(itertools.permutations(PARTS)))
def test_any_arrival_order_gives_one_complete_request(order):
    requests = assembler()
    complete = [r for part in order if (r := requests.add(part, STAMP, PARTS[part], NOW))]
    assert len(complete) == 1
    request = complete[0]
    assert (request.pregrasp, request.wrist, request.close, request.preshape) == \
        ("P", "W", (0,) * 6, (500,) * 6)
    assert request.stamp_ns == STAMP


def test_parts_are_matched_by_the_exact_stamp_never_by_a_tolerance():
    requests = assembler()
    for part in ("pregrasp", "close", "preshape"):
        requests.add(part, STAMP, PARTS[part], NOW)
    assert requests.add("wrist", STAMP + 1, "W", NOW) is None, "1 ns apart is another plan"
    assert requests.missing(STAMP) == ["wrist"]
    assert requests.missing(STAMP + 1) == ["pregrasp", "close", "preshape"]


def test_attack_rejected_pose_is_never_completed_by_another_request():
    """Issue 13 item 1: A carries valid gestures and poses in an unknown frame (rejected),
    B 20 ms later valid poses and an invalid closed gesture: neither completes."""
    requests = assembler()
    a, b = STAMP, STAMP + 20_000_000
    requests.add("preshape", a, PARTS["preshape"], NOW)
    requests.add("close", a, PARTS["close"], NOW)
    with pytest.raises(RequestDropped, match="invalid pregrasp"):
        requests.reject("pregrasp", a, "frame 'unknown'", NOW)
    with pytest.raises(RequestDropped, match="invalid wrist"):
        requests.reject("wrist", a, "frame 'unknown'", NOW)
    requests.add("pregrasp", b, "P", NOW)
    requests.add("preshape", b, PARTS["preshape"], NOW)
    with pytest.raises(RequestDropped, match="invalid close"):
        requests.reject("close", b, "-5 outside 0..1000", NOW)
    with pytest.raises(RequestDropped, match="late part of a request already dropped"):
        requests.add("wrist", b, "W", NOW)


def test_attack_request_without_gesture_is_dropped_after_the_timeout():
    requests = assembler(timeout_s=0.5)
    requests.add("preshape", STAMP - 1, PARTS["preshape"], NOW)
    requests.add("close", STAMP - 1, PARTS["close"], NOW)   # leftovers of another plan
    requests.add("pregrasp", STAMP, "P", NOW)
    requests.add("preshape", STAMP, PARTS["preshape"], NOW)
    assert requests.add("wrist", STAMP, "W", NOW) is None
    assert requests.expire(NOW + 0.4) == []
    dropped = requests.expire(NOW + 0.6)
    assert sorted(d.stamp_ns for d in dropped) == [STAMP - 1, STAMP]
    assert any("close missing" in d.reason for d in dropped)
    with pytest.raises(RequestDropped, match="late part"):
        requests.add("close", STAMP, PARTS["close"], NOW + 0.7)


def test_a_second_copy_of_a_part_drops_the_request():
    requests = assembler()
    requests.add("wrist", STAMP, "W", NOW)
    with pytest.raises(RequestDropped, match="second wrist"):
        requests.add("wrist", STAMP, "W2", NOW)
    assert requests.missing(STAMP) == []


def test_a_request_is_handed_out_once_and_its_late_parts_are_refused():
    requests = assembler(need_gestures=False)
    requests.add("pregrasp", STAMP, "P", NOW)
    assert requests.add("wrist", STAMP, "W", NOW) is not None
    with pytest.raises(RequestDropped, match="already handed out"):
        requests.add("wrist", STAMP, "W", NOW)
    with pytest.raises(RequestDropped, match="after the request was handed out"):
        requests.reject("pregrasp", STAMP, "bad", NOW)


@pytest.mark.parametrize("now, match", [(NOW + 2.5, "old"), (NOW - 0.6, "in the future")])
def test_stale_and_future_stamps_are_refused(now, match):
    requests = assembler(max_age_s=2.0, max_future_s=0.5)
    with pytest.raises(RequestDropped, match=match):
        requests.add("pregrasp", STAMP, "P", now)
    with pytest.raises(RequestDropped, match="late part"):
        requests.add("wrist", STAMP, "W", NOW)


def test_stamps_from_1970_are_stale():
    requests = assembler()
    with pytest.raises(RequestDropped, match="old"):
        requests.add("wrist", 0, "W", NOW)


def test_without_hand_only_poses_are_needed_and_gestures_ignored():
    requests = assembler(need_gestures=False)
    assert requests.add("preshape", STAMP, (7,) * 6, NOW) is None
    requests.add("pregrasp", STAMP, "P", NOW)
    request = requests.add("wrist", STAMP, "W", NOW)
    assert request is not None and request.close is None and request.preshape is None
    with pytest.raises(RequestDropped, match="invalid close"):
        requests.reject("close", STAMP + 5, "NaN", NOW)


def test_too_many_pending_requests_push_out_the_oldest():
    requests = assembler(max_pending=2)
    for offset in range(3):
        requests.add("wrist", STAMP + offset, "W", NOW)
    dropped = requests.expire(NOW)
    assert [d.stamp_ns for d in dropped] == [STAMP]
    assert "more than 2 requests pending" in dropped[0].reason
    assert requests.missing(STAMP + 2) == ["pregrasp", "close", "preshape"]


def test_bad_arguments():
    for field in ("timeout_s", "max_age_s", "max_future_s"):
        with pytest.raises(ValueError, match=field):
            RequestConfig(**{field: -1.0})
        with pytest.raises(ValueError, match=field):
            RequestConfig(**{field: float("nan")})
    with pytest.raises(ValueError, match="max_pending"):
        RequestConfig(max_pending=0)
    with pytest.raises(ValueError, match="unknown grasp request part 'lift'"):
        assembler().add("lift", STAMP, None, NOW)
