"""Assembles one grasp request from the messages grasp_node publishes for one plan.

grasp_node publishes the pre-shape, the closed gesture, the pre-grasp pose and the wrist
pose of one plan on separate topics, all with the same header stamp (that of the
keypoints), so they may arrive in any order. A request is an indivisible unit:

- its parts are matched by their **exact** stamp (integer nanoseconds), never by a
  tolerance, so a part of another plan can never complete it;
- it is complete when the wrist pose, the pre-grasp pose and — when the hand is driven —
  the pre-shape and the closed gesture of that stamp have all arrived;
- one invalid part (the caller :meth:`GraspRequestAssembler.reject`\\ s it), a stamp too
  old or in the future, a second copy of a part, or a part still missing
  ``timeout_s`` after the first part arrived drops the **whole** request, and every later
  part of a dropped or already handed-out stamp is refused too.

A drop caused by the part being added raises :class:`RequestDropped` naming the stamp and
the reason; drops found later (a timeout, the oldest request pushed out when too many are
pending) are returned by :meth:`GraspRequestAssembler.expire`, so the node reports both. Times are seconds on the caller's clock (the node's
ROS clock, the same clock the stamps come from). Pure core: no rclpy.
"""
from __future__ import annotations

import enum
from collections import OrderedDict
from dataclasses import dataclass, field
from typing import Any, Optional

from mka_msgs_py.stamps import NS_PER_S

PARTS = ("pregrasp", "wrist", "close", "preshape")
POSE_PARTS = ("pregrasp", "wrist")


class RequestState(str, enum.Enum):
    """What the driver did with one request: the ``request`` key of its diagnostics, next to
    ``request_stamp_ns`` (the request's stamp, integer nanoseconds)."""

    WAITING = "waiting"      # some parts of the stamp arrived, others not yet
    DROPPED = "dropped"      # a part invalid, missing, late, stale or repeated: all dropped
    REFUSED = "refused"      # complete, but planning, a safety check or a busy driver refused it
    PLANNED = "planned"      # planned and published, not executed (disarmed or dry run)
    EXECUTING = "executing"  # the grasp sequence runs it; its progress is the ``phase`` key


class Refusal(str, enum.Enum):
    """Why the driver refused a complete request: the ``refusal`` key beside
    ``request: refused``, so a supervisor tells a safety limit from a missing arm without
    reading the message."""

    LIMIT = "limit"          # IK, joint, workspace or trajectory limits refuse the pose
    NOT_READY = "not_ready"  # the arm or the hand is not available (stale, not connected)
    BUSY = "busy"            # a grasp is running
    INTERNAL = "internal"    # the driver could not start the run


@dataclass(frozen=True)
class GraspRequest:
    """The parts of one plan; poses are 4x4 flange targets in the base frame.

    ``stamp_ns``: the plan's stamp, integer nanoseconds; gestures are six 0..1000 values
    (``None`` when the hand is not driven).
    """

    stamp_ns: int
    pregrasp: Any
    wrist: Any
    close: Optional[tuple[int, ...]]
    preshape: Optional[tuple[int, ...]]


@dataclass(frozen=True)
class RequestConfig:
    """Acceptance rules of grasp requests.

    ``timeout_s``: every part must arrive within this time after the first part of the
    same stamp, s. ``max_age_s``: a part whose stamp is older than this when it arrives
    is refused (stale), s; the stamp is the camera image's, so this must exceed the
    perception latency plus grasp_node's own ``keypoint_timeout_s``. ``max_future_s``: a part stamped further than this ahead of
    the clock is refused, s. ``max_pending``: requests assembled at once; the oldest is
    dropped beyond this. ``remembered``: handed-out or dropped stamps remembered so that
    their late parts are refused.
    """

    timeout_s: float = 1.0
    max_age_s: float = 5.0
    max_future_s: float = 0.5
    max_pending: int = 8
    remembered: int = 64

    def __post_init__(self) -> None:
        for name in ("timeout_s", "max_age_s", "max_future_s"):
            value = getattr(self, name)
            if not value >= 0.0 or value == float("inf"):
                raise ValueError(f"RequestConfig.{name} must be a finite number >= 0 s, "
                                 f"got {value}")
        if self.max_pending < 1 or self.remembered < 1:
            raise ValueError(f"RequestConfig.max_pending and remembered must be >= 1, got "
                             f"{self.max_pending}, {self.remembered}")


class RequestDropped(ValueError):
    """A whole request was dropped; ``stamp_ns`` names it and ``reason`` says why."""

    def __init__(self, stamp_ns: int, reason: str) -> None:
        super().__init__(f"grasp request stamped {format_stamp(stamp_ns)} dropped: {reason}")
        self.stamp_ns = stamp_ns
        self.reason = reason


def format_stamp(stamp_ns: int) -> str:
    """``sec.nanosec`` of an integer nanosecond stamp."""
    sec, nanosec = divmod(int(stamp_ns), NS_PER_S)
    return f"{sec}.{nanosec:09d}"


@dataclass
class _Pending:
    first_seen_s: float
    parts: dict[str, Any] = field(default_factory=dict)


class GraspRequestAssembler:
    """Collects parts per exact stamp and hands out each complete request once."""

    def __init__(self, config: RequestConfig, need_gestures: bool) -> None:
        self.config = config
        self.need_gestures = need_gestures
        self._pending: OrderedDict[int, _Pending] = OrderedDict()
        self._finished: OrderedDict[int, str] = OrderedDict()
        self._evicted: list[RequestDropped] = []

    @property
    def needed(self) -> tuple[str, ...]:
        """The parts a complete request has."""
        return PARTS if self.need_gestures else POSE_PARTS

    def add(self, part: str, stamp: int, value: Any, now_s: float) -> Optional[GraspRequest]:
        """Store a valid ``part`` of the request stamped ``stamp`` (ns), arriving at
        ``now_s`` (s). Returns the request once it is complete, else ``None``; raises
        :class:`RequestDropped` when this part ends the request. A part the request does
        not need (a gesture when the hand is not driven) is ignored."""
        self._check_part(part)
        if part not in self.needed:
            return None
        self._admit(stamp, now_s)
        pending = self._pending.get(stamp)
        if pending is None:
            pending = self._open(stamp, now_s)
        if part in pending.parts:
            self._drop(stamp, f"a second {part} arrived for the same stamp")
        pending.parts[part] = value
        if any(p not in pending.parts for p in self.needed):
            return None
        del self._pending[stamp]
        self._finish(stamp, "handed out")
        parts = pending.parts
        return GraspRequest(stamp, parts["pregrasp"], parts["wrist"], parts.get("close"),
                            parts.get("preshape"))

    def reject(self, part: str, stamp: int, reason: str, now_s: float) -> None:
        """An invalid ``part`` stamped ``stamp`` arrived: drop its whole request. Always
        raises :class:`RequestDropped`, also for a part the request does not need: the
        plan it comes from is invalid."""
        self._check_part(part)
        if self._finished.get(stamp) == "handed out":
            raise RequestDropped(stamp, f"invalid {part} after the request was handed out: "
                                        f"{reason}")
        self._drop(stamp, f"invalid {part}: {reason}")

    def expire(self, now_s: float) -> list[RequestDropped]:
        """Drop every request still incomplete ``timeout_s`` after its first part; returns
        those and the requests pushed out since the last call."""
        expired = [stamp for stamp, pending in self._pending.items()
                   if now_s - pending.first_seen_s > self.config.timeout_s]
        dropped, self._evicted = self._evicted, []
        return dropped + [self._timed_out(stamp) for stamp in expired]

    def missing(self, stamp: int) -> list[str]:
        """Parts the pending request ``stamp`` still waits for (empty when not pending)."""
        pending = self._pending.get(stamp)
        return [] if pending is None else [p for p in self.needed if p not in pending.parts]

    # --- internals ----------------------------------------------------------------------
    @staticmethod
    def _check_part(part: str) -> None:
        if part not in PARTS:
            raise ValueError(f"unknown grasp request part {part!r}; expected one of {PARTS}")

    def _admit(self, stamp: int, now_s: float) -> None:
        """Refuse parts of finished stamps and stamps outside the age window."""
        if stamp in self._finished:
            raise RequestDropped(stamp, f"late part of a request already {self._finished[stamp]}")
        age_s = now_s - stamp / NS_PER_S
        if age_s > self.config.max_age_s:
            self._pending.pop(stamp, None)
            self._drop(stamp, f"stamp is {age_s:.3f} s old (max_age_s {self.config.max_age_s})")
        if -age_s > self.config.max_future_s:
            self._pending.pop(stamp, None)
            self._drop(stamp, f"stamp is {-age_s:.3f} s in the future "
                              f"(max_future_s {self.config.max_future_s})")

    def _open(self, stamp: int, now_s: float) -> _Pending:
        """A new pending request; the oldest is pushed out when ``max_pending`` are open."""
        if len(self._pending) >= self.config.max_pending:
            oldest = next(iter(self._pending))
            missing = self.missing(oldest)
            del self._pending[oldest]
            self._finish(oldest, "dropped")
            self._evicted.append(RequestDropped(
                oldest, f"more than {self.config.max_pending} requests pending; it was still "
                        f"missing {', '.join(missing)}"))
        pending = self._pending[stamp] = _Pending(now_s)
        return pending

    def _timed_out(self, stamp: int) -> RequestDropped:
        missing = self.missing(stamp)
        del self._pending[stamp]
        self._finish(stamp, "dropped")
        return RequestDropped(stamp, f"{', '.join(missing)} missing {self.config.timeout_s} s "
                                     "after its first part")

    def _drop(self, stamp: int, reason: str) -> None:
        self._pending.pop(stamp, None)
        self._finish(stamp, "dropped")
        raise RequestDropped(stamp, reason)

    def _finish(self, stamp: int, how: str) -> None:
        self._finished[stamp] = how
        self._finished.move_to_end(stamp)
        while len(self._finished) > self.config.remembered:
            self._finished.popitem(last=False)
