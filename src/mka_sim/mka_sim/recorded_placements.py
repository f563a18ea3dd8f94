"""The tool placements of a recording made by ``mka-sim-record``, frame by frame.

``mka-sim-record`` writes ``ground_truth.json`` into the rosbag2 folder: per recorded frame
(in recording order, the order in which fake_camera_node numbers its ``frame_index``), the
settled 4x4 pose of every tool in ``base_link`` (``frames[k].tools.<tool>.pose_base``).
This module reads them back, so the MuJoCo cell can put the tools exactly where the camera
saw them; a recording without that file, or with a frame lacking a tool's pose, is refused
with the reason.
"""
from __future__ import annotations

import json
from dataclasses import dataclass
from pathlib import Path
from typing import Mapping

import numpy as np
from mka_msgs_py.recording import bag_folder
from mka_msgs_py.recording.errors import RecordingError

from .record import GROUND_TRUTH_FILE


class PlacementError(ValueError):
    """A recording without placements, or a frame index it does not hold."""


@dataclass(frozen=True)
class RecordedPlacements:
    """``tools``: the tools of every frame; ``poses[k][tool]``: 4x4 pose of ``tool`` in
    ``base_link`` (m) in frame ``k``; ``path``: the recording folder."""

    path: Path
    tools: tuple[str, ...]
    poses: tuple[Mapping[str, np.ndarray], ...]

    @property
    def count(self) -> int:
        return len(self.poses)

    def frame(self, index: int) -> Mapping[str, np.ndarray]:
        """The tool poses of frame ``index``; :class:`PlacementError` outside 0..count-1."""
        if isinstance(index, bool) or not isinstance(index, int) or not 0 <= index < self.count:
            raise PlacementError(f"frame_index must be an integer 0..{self.count - 1} (the "
                                 f"frames of {self.path.name}), got {index!r}")
        return self.poses[index]


def _pose(value, where: str) -> np.ndarray:
    pose = np.asarray(value, dtype=float)
    if pose.shape != (4, 4) or not np.all(np.isfinite(pose)) or \
            not np.allclose(pose[3], [0.0, 0.0, 0.0, 1.0]):
        raise PlacementError(f"{where} is not a 4x4 homogeneous pose")
    return pose


def load_placements(recording: str | Path) -> RecordedPlacements:
    """The placements of the recording at ``recording`` (its folder, or a storage file in it)."""
    try:
        folder = bag_folder(recording)
    except RecordingError as error:
        raise PlacementError(str(error)) from None
    path = folder / GROUND_TRUTH_FILE
    if not path.is_file():
        raise PlacementError(f"{folder} has no {GROUND_TRUTH_FILE}: the MuJoCo cell needs a "
                             f"recording made by mka-sim-record (it writes the tool placements)")
    try:
        frames = json.loads(path.read_text())["frames"]
    except (json.JSONDecodeError, KeyError, TypeError) as error:
        raise PlacementError(f"{path} holds no 'frames' list: {error}") from None
    if not isinstance(frames, list) or not frames:
        raise PlacementError(f"{path} lists no frames")
    poses, tools = [], None
    for index, frame in enumerate(frames):
        try:
            entries = frame["tools"]
            names = tuple(sorted(entries))
            frame_poses = {name: _pose(entries[name]["pose_base"],
                                       f"{path.name} frame {index} tool {name} pose_base")
                           for name in names}
        except (KeyError, TypeError) as error:
            raise PlacementError(f"{path} frame {index} has no tools.<tool>.pose_base: "
                                 f"missing {error}") from None
        if not names or (tools is not None and names != tools):
            raise PlacementError(f"{path} frame {index} places tools {list(names)}, frame 0 "
                                 f"places {list(tools or ())}: every frame must place the same tools")
        tools = names
        poses.append(frame_poses)
    return RecordedPlacements(folder, tools, tuple(poses))
