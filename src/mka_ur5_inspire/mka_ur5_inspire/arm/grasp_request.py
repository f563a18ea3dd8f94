"""Assembles one grasp request from the messages grasp_node publishes for it.

grasp_node publishes the pre-shape, the closed gesture, the pre-grasp pose and the wrist
pose of one plan with the same stamp (that of the keypoints), on separate topics, so they
may arrive in any order. A request is complete when a wrist pose, a pre-grasp pose and —
when the hand is driven — the pre-shape and the closed gesture, with stamps within
``tolerance_s`` of each other, are all there. A complete request is
handed out once, so a gesture left over from an earlier task is never paired with a new
pose. Pure core: no rclpy.
"""
from __future__ import annotations

from dataclasses import dataclass
from typing import Any, Optional

PARTS = ("pregrasp", "wrist", "close", "preshape")


@dataclass(frozen=True)
class GraspRequest:
    """The parts of one plan; poses are 4x4 flange targets in the base frame."""

    stamp: float
    pregrasp: Any
    wrist: Any
    close: Optional[tuple[int, ...]]
    preshape: Optional[tuple[int, ...]]


class GraspRequestAssembler:
    """Keeps the newest of each part and returns a request once all parts match."""

    def __init__(self, tolerance_s: float, need_gestures: bool) -> None:
        if tolerance_s < 0.0:
            raise ValueError(f"tolerance_s must be >= 0, got {tolerance_s}")
        self.tolerance_s = tolerance_s
        self.need_gestures = need_gestures
        self._parts: dict[str, tuple[float, Any]] = {}
        self._taken_stamp: Optional[float] = None

    def add(self, part: str, stamp: float, value: Any) -> None:
        """Store ``value`` as the newest ``part`` (one of :data:`PARTS`), stamped ``stamp`` (s)."""
        if part not in PARTS:
            raise ValueError(f"unknown grasp request part {part!r}; expected one of {PARTS}")
        self._parts[part] = (float(stamp), value)

    def _matching(self, part: str, stamp: float) -> Optional[Any]:
        entry = self._parts.get(part)
        if entry is None or abs(entry[0] - stamp) > self.tolerance_s:
            return None
        return entry[1]

    def missing(self) -> list[str]:
        """Parts still missing (or stamped too far) for the newest wrist pose."""
        wrist = self._parts.get("wrist")
        if wrist is None:
            return ["wrist"]
        needed = ["pregrasp", "preshape", "close"] if self.need_gestures else ["pregrasp"]
        return [part for part in needed if self._matching(part, wrist[0]) is None]

    def take(self) -> Optional[GraspRequest]:
        """The complete request of the newest wrist pose, once; otherwise ``None``."""
        wrist = self._parts.get("wrist")
        if wrist is None or wrist[0] == self._taken_stamp or self.missing():
            return None
        stamp = wrist[0]
        self._taken_stamp = stamp
        return GraspRequest(stamp, self._matching("pregrasp", stamp), wrist[1],
                            self._matching("close", stamp), self._matching("preshape", stamp))
