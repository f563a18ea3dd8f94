"""rosbag2 recordings (mcap/sqlite3 via rosbags): write, read, pair RGB-D frames, replay timing.

The one rosbag2 implementation of the cell: fake_camera_node, the fake arm's joint-state
replay and the simulator's recorder all use it. Pure core: no ``rclpy``.

Modules:

- :mod:`.errors` — Typed errors of the recording I/O: each names the file or topics at
  fault.
- :mod:`.frame_index` — Which recorded messages make up each camera frame, so one frame
  can be served alone.
- :mod:`.frames` — RGB-D frames (numpy) read from a recording: colour, aligned depth and
  intrinsics per stamp.
- :mod:`.messages` — Build rosbags (``ROS2_JAZZY`` typestore) message objects from numpy
  data.
- :mod:`.reader` — Read rosbag2 recordings (mcap or sqlite3) with rosbags, as raw CDR or
  decoded messages.
- :mod:`.replay` — Replay timing: when each recorded message is due, and its stamp when
  restamped to now.
- :mod:`.writer` — Write rosbag2 recordings (mcap or sqlite3, metadata ``version=9``) with
  rosbags.
"""
from .errors import MissingTopicsError, RecordingError, RecordingNotFoundError
from .frame_index import FrameIndex, FrameSelectionError, RecordedFrame, check_frame_topic
from .frames import RgbdFrame, read_rgbd_frames
from .messages import TYPESTORE, camera_info_message, image_message, joint_state_message
from .reader import RecordedMessage, Recording, bag_folder
from .replay import DueMessage, ReplayConfig, Replayer
from .writer import RecordingWriter

__all__ = [
    "MissingTopicsError", "RecordingError", "RecordingNotFoundError", "FrameIndex",
    "FrameSelectionError", "RecordedFrame", "RgbdFrame", "check_frame_topic",
    "read_rgbd_frames", "TYPESTORE", "camera_info_message", "image_message",
    "joint_state_message", "RecordedMessage", "Recording", "bag_folder", "DueMessage",
    "ReplayConfig", "Replayer", "RecordingWriter",
]
