"""Read rosbag2 recordings (mcap or sqlite3) with rosbags, as raw CDR or decoded messages."""
from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path
from typing import Any, Iterator, Sequence

from rosbags.rosbag2 import Reader, ReaderError

from .errors import MissingTopicsError, RecordingError, RecordingNotFoundError
from .messages import TYPESTORE


@dataclass(frozen=True)
class RecordedMessage:
    """One message as stored: topic, ROS type (``pkg/msg/Name``), log time (ns) and CDR bytes."""

    topic: str
    msgtype: str
    log_time_ns: int
    rawdata: bytes


def bag_folder(path: str | Path) -> Path:
    """The rosbag2 folder for ``path`` (the folder itself, or a storage file inside it)."""
    path = Path(path).expanduser()
    folder = path.parent if path.is_file() else path
    if not (folder / "metadata.yaml").is_file():
        raise RecordingNotFoundError(f"no rosbag2 recording at {path} (expected a folder "
                                     f"holding metadata.yaml)")
    return folder


class Recording:
    """An open recording; use as a context manager.

    ``required_topics`` are checked on opening and raise :class:`MissingTopicsError`.
    """

    def __init__(self, path: str | Path, required_topics: Sequence[str] = ()) -> None:
        self.path = bag_folder(path)
        self._reader = Reader(self.path)
        try:
            self._reader.open()
        except ReaderError as error:
            raise RecordingError(f"cannot read recording {self.path}: {error}") from error
        self.topics: dict[str, str] = {c.topic: c.msgtype for c in self._reader.connections}
        missing = [topic for topic in required_topics if topic not in self.topics]
        if missing:
            self._reader.close()
            raise MissingTopicsError(str(self.path), missing, sorted(self.topics))

    def __enter__(self) -> "Recording":
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()

    def close(self) -> None:
        self._reader.close()

    @property
    def start_time_ns(self) -> int:
        return int(self._reader.start_time)

    @property
    def duration_ns(self) -> int:
        return int(self._reader.duration)

    def message_count(self, topic: str) -> int:
        return sum(c.msgcount for c in self._reader.connections if c.topic == topic)

    def messages(self, topics: Sequence[str] | None = None, start_ns: int | None = None,
                 stop_ns: int | None = None) -> Iterator[RecordedMessage]:
        """Messages on ``topics`` (all when ``None``) in log-time order, those logged in
        ``[start_ns, stop_ns)`` when given (ns; the storage reads only that span)."""
        if topics is not None:
            missing = [topic for topic in topics if topic not in self.topics]
            if missing:
                raise MissingTopicsError(str(self.path), missing, sorted(self.topics))
        connections = [c for c in self._reader.connections
                       if topics is None or c.topic in topics]
        for connection, timestamp, rawdata in self._reader.messages(connections=connections,
                                                                    start=start_ns, stop=stop_ns):
            yield RecordedMessage(connection.topic, connection.msgtype, int(timestamp),
                                  bytes(rawdata))

    @staticmethod
    def decode(message: RecordedMessage) -> Any:
        """Deserialise a message into a rosbags typestore object."""
        return TYPESTORE.deserialize_cdr(message.rawdata, message.msgtype)
