"""Which recorded messages make up each camera frame, so one frame can be served alone.

A recording made by ``mka-sim-record`` places the tools anew for every frame, so "frame
k" is also "placement k". Frame ``k`` is the ``k``-th message on the frame topic (the
colour image, in recording order) together with, on every other indexed topic, the
message whose header stamp is nearest to that colour stamp, at most ``tolerance_s``
away. A frame that lacks a topic is incomplete: asking for it is an error that names the
topic. Pure core of ``fake_camera_node``'s ``frame_index`` parameter: no ``rclpy``.
"""
from __future__ import annotations

from dataclasses import dataclass
from typing import Any, Sequence

from ..stamps import stamp_to_ns
from .errors import RecordingError
from .reader import RecordedMessage, Recording


class FrameSelectionError(RecordingError, ValueError):
    """A frame index outside the recording, or a frame that lacks one of the topics."""


@dataclass(frozen=True)
class RecordedFrame:
    """One frame: its ``index``, its ``messages`` in log-time order, the recorded header
    stamp of its colour message (``stamp_ns``) and the earliest log time or header stamp
    of any of its messages (``earliest_ns``; a replay that restamps from there never
    stamps a message of the frame before it starts). Times in ns."""

    index: int
    messages: list[RecordedMessage]
    stamp_ns: int
    earliest_ns: int


@dataclass(frozen=True)
class _Entry:
    """Where one message sits: its topic, log time (ns) and header stamp (ns)."""

    topic: str
    log_time_ns: int
    stamp_ns: int


def _stamp_ns(message: Any, log_time_ns: int) -> int:
    """Header stamp in integer nanoseconds; the log time for a message without a header."""
    header = getattr(message, "header", None)
    if header is None:
        return log_time_ns
    try:
        return stamp_to_ns(header.stamp)
    except ValueError as error:
        raise RecordingError(f"a recorded message has an invalid header stamp: {error}") from error


def check_frame_topic(topics: Sequence[str], frame_topic: str) -> None:
    """:class:`FrameSelectionError` unless ``frame_topic`` is one of the replayed ``topics``."""
    if frame_topic not in topics:
        raise FrameSelectionError(f"frame topic {frame_topic} is not one of the replayed "
                                  f"topics {list(topics)}")


class FrameIndex:
    """The frames of ``recording`` on ``topics``, each the messages of one colour frame.

    ``frame_topic`` (one of ``topics``) defines the frames; ``tolerance_s`` is how far
    another topic's header stamp may lie from the frame's colour stamp, seconds. Building
    the index decodes each message once (only its header is kept); serving a frame reads
    only the span of log times its messages cover.
    """

    def __init__(self, recording: Recording, topics: Sequence[str], frame_topic: str,
                 tolerance_s: float = 0.02) -> None:
        check_frame_topic(topics, frame_topic)
        if not tolerance_s >= 0.0:
            raise FrameSelectionError(f"frame tolerance must be >= 0 s, got {tolerance_s}")
        self._recording = recording
        self._topics = list(topics)
        self._frame_topic = frame_topic
        self._tolerance_ns = round(tolerance_s * 1e9)
        entries = [_Entry(m.topic, m.log_time_ns, _stamp_ns(recording.decode(m), m.log_time_ns))
                   for m in recording.messages(self._topics)]
        self._frames = [entry for entry in entries if entry.topic == frame_topic]
        self._others = [entry for entry in entries if entry.topic != frame_topic]

    @property
    def count(self) -> int:
        """Number of frames (messages on the frame topic)."""
        return len(self._frames)

    def frame(self, index: int) -> RecordedFrame:
        """Frame ``index`` with its messages; :class:`FrameSelectionError` unless it exists
        and is complete."""
        members = self._members(index)
        wanted = {(entry.topic, entry.log_time_ns) for entry in members}
        span = [entry.log_time_ns for entry in members]
        messages = [m for m in self._recording.messages(self._topics, min(span), max(span) + 1)
                    if (m.topic, m.log_time_ns) in wanted]
        return RecordedFrame(index, messages, members[0].stamp_ns,
                             min(min(e.log_time_ns, e.stamp_ns) for e in members))

    def _members(self, index: int) -> list[_Entry]:
        if isinstance(index, bool) or not isinstance(index, int) or not 0 <= index < self.count:
            held = f"0..{self.count - 1}" if self.count else "none"
            raise FrameSelectionError(
                f"frame {index!r} is not in {self._recording.path.name}: it holds {self.count} "
                f"frames on {self._frame_topic} ({held})")
        frame = self._frames[index]
        members = [frame]
        for topic in self._topics:
            if topic == self._frame_topic:
                continue
            candidates = [e for e in self._others if e.topic == topic
                          and abs(e.stamp_ns - frame.stamp_ns) <= self._tolerance_ns]
            if not candidates:
                raise FrameSelectionError(
                    f"frame {index} of {self._recording.path.name} is incomplete: no {topic} "
                    f"message within {self._tolerance_ns * 1e-9:g} s of its colour stamp")
            members.append(min(candidates, key=lambda e: abs(e.stamp_ns - frame.stamp_ns)))
        return members
