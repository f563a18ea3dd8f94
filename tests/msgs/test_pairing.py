"""Approximate-time pairer: tolerance, bounded buffers, latest complete triple."""
from __future__ import annotations

import pytest
from hypothesis import given, settings, strategies as st

from mka_msgs_py.pairing import StampPairer


def test_latest_complete_triple_wins():
    pairer = StampPairer(tolerance_s=0.01)
    for t in (1.0, 2.0, 3.0):
        pairer.add_color(t, f"c{t}")
        pairer.add_info(t, f"i{t}")
    pairer.add_depth(1.004, "d1")
    pairer.add_depth(2.006, "d2")
    pair = pairer.latest()
    assert (pair.color.msg, pair.depth.msg, pair.info.msg) == ("c2.0", "d2", "i2.0")
    assert pair.stamp == 2.0


def test_mismatch_beyond_tolerance_gives_nothing():
    pairer = StampPairer(tolerance_s=0.01)
    pairer.add_color(1.0, "c")
    pairer.add_info(1.0, "i")
    pairer.add_depth(1.05, "d")
    assert pairer.latest() is None


def test_missing_streams_are_named():
    pairer = StampPairer()
    assert pairer.missing() == ["color", "depth", "camera_info"]
    pairer.add_depth(0.0, "d")
    assert pairer.missing() == ["color", "camera_info"]


def test_info_any_stamp_uses_newest_info():
    pairer = StampPairer(tolerance_s=0.01, info_any_stamp=True)
    pairer.add_info(0.0, "latched")
    pairer.add_color(5.0, "c")
    pairer.add_depth(5.0, "d")
    assert pairer.latest().info.msg == "latched"


def test_invalid_parameters():
    with pytest.raises(ValueError, match="tolerance_s"):
        StampPairer(tolerance_s=-1.0)
    with pytest.raises(ValueError, match="buffer_size"):
        StampPairer(buffer_size=0)


@settings(max_examples=100, deadline=None)
@given(colors=st.lists(st.floats(0, 100), max_size=30), depths=st.lists(st.floats(0, 100), max_size=30),
       tolerance=st.floats(0, 0.5), size=st.integers(1, 8))
def test_pair_is_within_tolerance_and_newest_possible(colors, depths, tolerance, size):
    pairer = StampPairer(tolerance_s=tolerance, buffer_size=size)
    for t in colors:
        pairer.add_color(t, t)
        pairer.add_info(t, t)
    for t in depths:
        pairer.add_depth(t, t)
    kept_c, kept_d = colors[-size:], depths[-size:]
    matchable = [c for c in kept_c if any(abs(c - d) <= tolerance for d in kept_d)]
    pair = pairer.latest()
    if not matchable:
        assert pair is None
        return
    assert pair is not None
    assert abs(pair.color.stamp - pair.depth.stamp) <= tolerance
    assert pair.color.stamp == max(matchable)
    assert len(pairer._color) <= size and len(pairer._depth) <= size
