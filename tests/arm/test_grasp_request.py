"""GraspRequestAssembler: parts in any order, matched by stamp, handed out once."""
from __future__ import annotations

import itertools

import pytest

from mka_ur5_inspire.arm.grasp_request import GraspRequestAssembler

PARTS = {"pregrasp": "P", "wrist": "W", "close": (0,) * 6, "preshape": (500,) * 6}


@pytest.mark.parametrize("order", list(itertools.permutations(PARTS)))
def test_any_arrival_order_gives_one_complete_request(order):
    assembler = GraspRequestAssembler(tolerance_s=0.01, need_gestures=True)
    requests = []
    for part in order:
        assembler.add(part, 5.0, PARTS[part])
        request = assembler.take()
        if request is not None:
            requests.append(request)
    assert len(requests) == 1
    request = requests[0]
    assert (request.pregrasp, request.wrist, request.close) == ("P", "W", (0,) * 6)
    assert request.stamp == 5.0
    assert assembler.take() is None, "a request is handed out only once"


def test_leftover_gesture_of_an_earlier_task_is_not_used():
    assembler = GraspRequestAssembler(tolerance_s=0.01, need_gestures=True)
    assembler.add("close", 1.0, (1,) * 6)
    assembler.add("pregrasp", 2.0, "P")
    assembler.add("preshape", 2.0, (5,) * 6)
    assembler.add("wrist", 2.0, "W")
    assert assembler.take() is None
    assert assembler.missing() == ["close"]
    assembler.add("close", 2.0, (2,) * 6)
    assert assembler.take().close == (2,) * 6


def test_without_hand_only_poses_are_needed():
    assembler = GraspRequestAssembler(tolerance_s=0.01, need_gestures=False)
    assembler.add("preshape", 9.0, (7,) * 6)
    assembler.add("pregrasp", 3.0, "P")
    assert assembler.missing() == ["wrist"]
    assembler.add("wrist", 3.005, "W")
    request = assembler.take()
    assert request is not None and request.close is None and request.preshape is None


def test_bad_arguments():
    with pytest.raises(ValueError, match="tolerance_s"):
        GraspRequestAssembler(-1.0, True)
    with pytest.raises(ValueError, match="unknown grasp request part 'lift'"):
        GraspRequestAssembler(0.1, True).add("lift", 0.0, None)
