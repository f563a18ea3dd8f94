"""fake_camera_node: replay a rosbag2 recording (mcap/sqlite3) as a live RealSense stream.

Publishes the recorded colour, aligned depth and camera_info (and any other listed
topic) with their original relative timing, optionally looped, sped up or slowed down,
and restamped to now. Rename outputs with ROS remapping, e.g.
``--ros-args -r /camera/camera/color/image_raw:=/cam/color``.

``frame_index`` >= 0 serves one recorded frame alone (its colour, depth and camera_info),
looped like a still camera; in an ``mka-sim-record`` recording each frame is one
placement of the tools. It is the one parameter applied when set
(``ros2 param set /fake_camera_node frame_index 2``): the node then restarts the replay
on that frame, and a value outside the recording, or a frame that lacks a topic, is
refused with the reason while the node keeps serving what it served. ``/diagnostics``
says what is served (``frame_index``, ``frames`` in the recording) and from which
restamped stamp on (``serving_since_ns``: every message of the current selection is
stamped at or after it, every earlier one before it, when ``restamp`` is on). Timing
lives in :mod:`mka_msgs_py.recording.replay`, frames in
:mod:`mka_msgs_py.recording.frame_index`; this module only translates to rclpy.
"""
from __future__ import annotations

import sys
import time
from dataclasses import dataclass
from typing import Any

from mka_msgs_py.contract import CAMERA_INFO_TOPIC, COLOR_TOPIC, DEPTH_TOPIC
from mka_msgs_py.diagnostics import OK, WARN
from mka_msgs_py.message_types import message_class
from mka_msgs_py.node_tools import DiagnosticsReporter, camera_qos, declare_config, run_node_main
from mka_msgs_py.stamps import stamp_to_ns
from rcl_interfaces.msg import SetParametersResult
from rclpy.node import Node
from rclpy.serialization import deserialize_message

from mka_msgs_py.recording import (DueMessage, FrameIndex, FrameSelectionError, Recording,
                                   RecordingError, ReplayConfig, Replayer, check_frame_topic)

WHOLE_RECORDING = -1
"""``frame_index`` value that replays the whole recording."""


@dataclass(frozen=True)
class FakeCameraParams:
    """Node parameters besides :class:`ReplayConfig`.

    bag_path: rosbag2 folder (or a storage file inside it) to replay.
    topics: recorded topics to publish, under the same names (remap to rename).
    restamp: replace header stamps by now (+ the message's offset in the recording).
    poll_period_s: how often the node checks for due messages, seconds.
    diagnostics_period_s: how often the replay state goes to /diagnostics, seconds.
    frame_index: -1 replays the whole recording; k >= 0 serves recorded frame k alone
        (0-based, in recording order), looped. Applied when set at run time.
    frame_topic: the topic whose messages define the frames (one of ``topics``).
    frame_tolerance_s: how far another topic's header stamp may lie from a frame's
        ``frame_topic`` stamp and still belong to that frame, seconds.
    """

    bag_path: str = ""
    topics: tuple = (COLOR_TOPIC, DEPTH_TOPIC, CAMERA_INFO_TOPIC)
    restamp: bool = True
    poll_period_s: float = 0.005
    diagnostics_period_s: float = 1.0
    frame_index: int = WHOLE_RECORDING
    frame_topic: str = COLOR_TOPIC
    frame_tolerance_s: float = 0.02


LIVE_PARAMETERS = ("frame_index",)
"""Applied when set (every other parameter is read-only)."""


class FakeCameraNode(Node):
    """Publishes a recording's messages when :class:`Replayer` says they are due."""

    def __init__(self, **kwargs: Any) -> None:
        super().__init__("fake_camera_node", **kwargs)
        self.params = declare_config(self, FakeCameraParams, live=LIVE_PARAMETERS)
        self.replay_config = declare_config(self, ReplayConfig)
        self.diagnostics = DiagnosticsReporter(self)
        self.topics = list(self.params.topics)
        if not self.params.bag_path:
            raise RecordingError("parameter bag_path is empty: name the rosbag2 folder to replay")
        self.recording = Recording(self.params.bag_path, required_topics=self.topics)
        check_frame_topic(self.topics, self.params.frame_topic)
        self._frames: FrameIndex | None = None   # built when a frame is first served
        self._classes = {topic: message_class(self.recording.topics[topic])
                         for topic in self.topics}
        self._outputs = {topic: self.create_publisher(cls, topic, camera_qos())
                            for topic, cls in self._classes.items()}
        self._errors = 0
        self._timer = self.create_timer(self.params.poll_period_s, self._tick)
        self._serve(self.params.frame_index)  # a bad start-up value ends the node, clearly
        self.add_on_set_parameters_callback(self._on_set_parameters)
        self.create_timer(self.params.diagnostics_period_s, self._report)

    @property
    def frames(self) -> FrameIndex:
        """The recording's frame index, built on first use: it decodes every replayed
        message's header, which a whole-recording replay of a long bag need not wait for."""
        if self._frames is None:
            self._frames = FrameIndex(self.recording, self.topics, self.params.frame_topic,
                                      self.params.frame_tolerance_s)
        return self._frames

    @property
    def frame_count(self) -> int:
        """Frames in the recording: its messages on the frame topic (from the metadata)."""
        return self.recording.message_count(self.params.frame_topic)

    def _replayer_for(self, frame_index: int) -> tuple[Replayer, str]:
        """A replayer of the whole recording or of one frame, and what it serves in words."""
        config = self.replay_config
        if frame_index == WHOLE_RECORDING:
            return Replayer(lambda: self.recording.messages(self.topics),
                            self.recording.start_time_ns, self.recording.duration_ns,
                            config), f"replaying {self.recording.path.name}"
        if isinstance(frame_index, int) and frame_index < WHOLE_RECORDING:
            raise FrameSelectionError(f"frame_index must be {WHOLE_RECORDING} (the whole "
                                      f"recording) or a frame 0..{self.frame_count - 1}, got "
                                      f"{frame_index}")
        frame = self.frames.frame(frame_index)
        return Replayer(lambda: frame.messages, frame.earliest_ns,
                        frame.messages[-1].log_time_ns - frame.earliest_ns, config), \
            f"serving frame {frame_index} of {self.recording.path.name}"

    def _serve(self, frame_index: int) -> None:
        """Start replaying ``frame_index`` from now (raises for a bad value, changing nothing)."""
        replayer, what = self._replayer_for(frame_index)
        self.replayer, self.frame_index, self._what = replayer, frame_index, what
        self._start_wall = time.monotonic()
        self._start_ros_ns = self.get_clock().now().nanoseconds
        if self._timer.is_canceled():
            self._timer.reset()
        self.get_logger().info(f"{what}: topics {self.topics} at rate "
                               f"{self.replay_config.rate} (loop={self.replay_config.loop})")
        self._report()

    def _on_set_parameters(self, parameters) -> SetParametersResult:
        for parameter in parameters:
            if parameter.name == "frame_index":
                try:
                    self._serve(parameter.value)
                except FrameSelectionError as error:
                    self.diagnostics.report(WARN, f"frame_index {parameter.value!r} refused: "
                                            f"{error}", self._state())
                    return SetParametersResult(successful=False, reason=str(error))
        return SetParametersResult(successful=True)

    def _tick(self) -> None:
        for due in self.replayer.due(time.monotonic() - self._start_wall):
            self._publish(due)
        if self.replayer.finished:
            self._timer.cancel()
            self._report()

    def _publish(self, due: DueMessage) -> None:
        recorded = due.message
        publisher = self._outputs[recorded.topic]
        if not self.params.restamp:
            publisher.publish(recorded.rawdata)
            return
        try:
            msg = deserialize_message(recorded.rawdata, self._classes[recorded.topic])
        except Exception as error:  # a corrupt record must not stop the replay
            self.diagnostics.log_traceback(error)
            self._errors += 1
            self.diagnostics.report(WARN, f"skipped an undecodable {recorded.msgtype} on "
                                    f"{recorded.topic}: {error}")
            return
        if hasattr(msg, "header"):
            new_ns = due.restamp_ns(self._start_ros_ns, stamp_to_ns(msg.header.stamp))
            msg.header.stamp.sec, msg.header.stamp.nanosec = divmod(new_ns, 1_000_000_000)
        publisher.publish(msg)

    def _state(self) -> dict[str, Any]:
        return {"frame_index": self.frame_index, "frames": self.frame_count,
                "serving_since_ns": self._start_ros_ns, "published": self.replayer.published,
                "loop": self.replayer.loop_index, "skipped": self._errors,
                "rate": self.replay_config.rate}

    def _report(self) -> None:
        state = "finished" if self.replayer.finished else "running"
        self.diagnostics.report(WARN if self._errors else OK, f"{self._what} ({state})",
                                self._state())

    def destroy_node(self) -> None:
        self.recording.close()
        super().destroy_node()


def main(args: list[str] | None = None) -> int:
    return run_node_main(FakeCameraNode, "fake_camera_node", args)


if __name__ == "__main__":
    sys.exit(main())
