"""Approximate-time pairing of colour, depth and camera_info (message_filters is absent)."""
from __future__ import annotations

from collections import deque
from dataclasses import dataclass
from typing import Any, Deque, Generic, Optional, TypeVar

T = TypeVar("T")


@dataclass(frozen=True)
class Stamped(Generic[T]):
    """A message with its header stamp in seconds."""

    stamp: float
    msg: T


@dataclass(frozen=True)
class FramePair:
    """A colour frame, the depth frame taken with it and the matching camera_info."""

    color: Stamped[Any]
    depth: Stamped[Any]
    info: Stamped[Any]

    @property
    def stamp(self) -> float:
        """Stamp of the colour frame, seconds."""
        return self.color.stamp


class StampPairer:
    """Keeps bounded buffers and returns the latest complete colour/depth/info triple.

    Colour and depth match when their stamps differ by at most ``tolerance_s``.
    CameraInfo is matched the same way; with ``info_any_stamp`` the newest info
    is used regardless of stamp (drivers that publish it once, latched).
    """

    def __init__(self, tolerance_s: float = 0.02, buffer_size: int = 8,
                 info_any_stamp: bool = False) -> None:
        if tolerance_s < 0.0:
            raise ValueError(f"tolerance_s must be >= 0, got {tolerance_s}")
        if buffer_size < 1:
            raise ValueError(f"buffer_size must be >= 1, got {buffer_size}")
        self.tolerance_s = tolerance_s
        self.info_any_stamp = info_any_stamp
        self._color: Deque[Stamped[Any]] = deque(maxlen=buffer_size)
        self._depth: Deque[Stamped[Any]] = deque(maxlen=buffer_size)
        self._info: Deque[Stamped[Any]] = deque(maxlen=buffer_size)

    def add_color(self, stamp: float, msg: Any) -> None:
        self._color.append(Stamped(float(stamp), msg))

    def add_depth(self, stamp: float, msg: Any) -> None:
        self._depth.append(Stamped(float(stamp), msg))

    def add_info(self, stamp: float, msg: Any) -> None:
        self._info.append(Stamped(float(stamp), msg))

    def _nearest(self, buffer: Deque[Stamped[Any]], stamp: float) -> Optional[Stamped[Any]]:
        best = min(buffer, key=lambda item: abs(item.stamp - stamp), default=None)
        if best is None or abs(best.stamp - stamp) > self.tolerance_s:
            return None
        return best

    def latest(self) -> Optional[FramePair]:
        """The complete triple with the newest colour stamp, or ``None`` if there is none."""
        for color in sorted(self._color, key=lambda item: item.stamp, reverse=True):
            depth = self._nearest(self._depth, color.stamp)
            if depth is None:
                continue
            if self.info_any_stamp and self._info:
                info: Optional[Stamped[Any]] = max(self._info, key=lambda item: item.stamp)
            else:
                info = self._nearest(self._info, color.stamp)
            if info is not None:
                return FramePair(color, depth, info)
        return None

    def missing(self) -> list[str]:
        """Names of the streams that have delivered nothing yet."""
        return [name for name, buffer in (("color", self._color), ("depth", self._depth),
                                          ("camera_info", self._info)) if not buffer]
