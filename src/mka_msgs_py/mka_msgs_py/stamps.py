"""``builtin_interfaces/Time`` stamps: checks and exact conversions (pure, no rclpy).

Any object with integer ``sec`` and ``nanosec`` fields is accepted (a message header's
stamp, ``rosbags``' decoded stamps, a ``types.SimpleNamespace`` in a test).
"""
from __future__ import annotations

from typing import Any

NS_PER_S = 1_000_000_000


def validate_stamp(stamp: Any) -> None:
    """Raise ``ValueError`` unless ``stamp`` is a valid ROS time.

    Valid means ``sec >= 0`` and ``0 <= nanosec < 1e9`` (``rclpy.time.Time`` refuses
    negative seconds; a nanosec field of a second or more is not a normalised stamp).
    """
    sec, nanosec = int(stamp.sec), int(stamp.nanosec)
    if sec < 0 or not 0 <= nanosec < NS_PER_S:
        raise ValueError(f"invalid header stamp sec={sec} nanosec={nanosec} (need sec >= 0 and "
                         "0 <= nanosec < 1e9)")


def stamp_to_ns(stamp: Any) -> int:
    """Integer nanoseconds of ``stamp`` (exact, unlike :func:`stamp_to_sec`).

    ``ValueError`` when ``nanosec`` is outside 0..999999999: such a stamp is not normalised
    and would name the same instant as another one.
    """
    nanosec = int(stamp.nanosec)
    if not 0 <= nanosec < NS_PER_S:
        raise ValueError(f"stamp nanosec {nanosec} outside 0..{NS_PER_S - 1}")
    return int(stamp.sec) * NS_PER_S + nanosec


def stamp_to_sec(stamp: Any) -> float:
    """``stamp`` in seconds (float: ~0.2 µs resolution at today's epoch times)."""
    return float(stamp.sec) + float(stamp.nanosec) * 1e-9
