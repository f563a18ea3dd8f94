"""Bringing object keypoints into the robot base frame, and rejecting stale ones.

There is no tf2 here: the only frames known are the base frame and the camera
optical frame, related by the hand-eye extrinsic of the cell calibration.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from mka_msgs_py.calibration import CellCalibration

from .errors import KeypointError


@dataclass(frozen=True)
class KeypointFrames:
    """The frames keypoints may arrive in.

    ``base_frame``: robot base frame; every output pose is expressed in it.
    ``camera_frame``: camera colour optical frame.
    ``base_from_camera``: 4x4 pose of ``camera_frame`` in ``base_frame`` (m).
    """

    base_frame: str
    camera_frame: str
    base_from_camera: np.ndarray

    @classmethod
    def from_calibration(cls, calibration: CellCalibration, base_frame: str = "",
                         camera_frame: str = "") -> "KeypointFrames":
        """Frames of the calibration file; non-empty names rename them (e.g. a tf prefix)."""
        return cls(base_frame or calibration.base_frame,
                   camera_frame or calibration.camera_frame,
                   calibration.base_from_camera)

    def to_base(self, points: np.ndarray, frame_id: str) -> np.ndarray:
        """``(n, 3)`` points given in ``frame_id`` -> the same points in the base frame."""
        if frame_id == self.base_frame:
            return np.array(points, dtype=float)
        if frame_id == self.camera_frame:
            rotation, translation = self.base_from_camera[:3, :3], self.base_from_camera[:3, 3]
            return np.asarray(points, dtype=float) @ rotation.T + translation
        raise KeypointError(KeypointError.UNKNOWN_FRAME,
                            f"keypoints in frame {frame_id!r}; known frames are "
                            f"{self.base_frame!r} and {self.camera_frame!r}")


def check_fresh(age_s: float, timeout_s: float) -> None:
    """Raise :class:`KeypointError` (stale) when ``|age_s|`` exceeds ``timeout_s`` (s).

    A stamp too far in the future is as untrustworthy as an old one.
    """
    if not abs(age_s) <= timeout_s:
        raise KeypointError(KeypointError.STALE,
                            f"keypoints are {age_s:.3f} s old (limit {timeout_s:.3f} s)")
