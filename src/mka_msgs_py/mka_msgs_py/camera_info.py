"""``sensor_msgs/CameraInfo`` -> validated pinhole intrinsics."""
from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

import numpy as np

DISTORTION_MODELS = ("plumb_bob", "rational_polynomial", "equidistant", "")


@dataclass(frozen=True)
class Intrinsics:
    """Pinhole intrinsics of the colour camera, in pixels.

    ``k`` is the 3x3 camera matrix, ``distortion`` the coefficients of
    ``distortion_model`` (``plumb_bob`` k1 k2 t1 t2 k3, as ROS and OpenCV order them).
    """

    width: int
    height: int
    k: np.ndarray
    distortion_model: str = "plumb_bob"
    distortion: np.ndarray = field(default_factory=lambda: np.zeros(5))

    @property
    def fx(self) -> float:
        return float(self.k[0, 0])

    @property
    def fy(self) -> float:
        return float(self.k[1, 1])

    @property
    def cx(self) -> float:
        return float(self.k[0, 2])

    @property
    def cy(self) -> float:
        return float(self.k[1, 2])

    @property
    def has_distortion(self) -> bool:
        return bool(np.any(self.distortion != 0.0))

    def check_image_size(self, width: int, height: int) -> None:
        """Raise ``ValueError`` when an image does not match these intrinsics."""
        if (width, height) != (self.width, self.height):
            raise ValueError(f"image is {width}x{height} but CameraInfo is "
                             f"{self.width}x{self.height}")


def intrinsics_from_camera_info(msg: Any) -> Intrinsics:
    """Validate a ``CameraInfo`` and return its :class:`Intrinsics`."""
    k = np.asarray(msg.k, dtype=float).reshape(3, 3)
    width, height = int(msg.width), int(msg.height)
    if width <= 0 or height <= 0:
        raise ValueError(f"CameraInfo.width/height must be positive, got {width}x{height}")
    if not np.all(np.isfinite(k)) or k[0, 0] <= 0.0 or k[1, 1] <= 0.0:
        raise ValueError(f"CameraInfo.k has a zero, negative or non-finite focal length: "
                         f"fx={k[0, 0]}, fy={k[1, 1]}")
    if not (0.0 <= k[0, 2] <= width and 0.0 <= k[1, 2] <= height):
        raise ValueError(f"CameraInfo.k principal point ({k[0, 2]}, {k[1, 2]}) lies outside "
                         f"the {width}x{height} image")
    model = str(msg.distortion_model)
    if model not in DISTORTION_MODELS:
        raise ValueError(f"CameraInfo.distortion_model {model!r} is not one of {DISTORTION_MODELS}")
    d = np.asarray(msg.d, dtype=float)
    if not np.all(np.isfinite(d)):
        raise ValueError("CameraInfo.d holds non-finite coefficients")
    return Intrinsics(width, height, k, model or "plumb_bob", d if d.size else np.zeros(5))


def camera_info_from_intrinsics(intrinsics: Intrinsics, header: Any = None) -> Any:
    """Build a ``CameraInfo`` for ``intrinsics`` (identity rectification)."""
    from sensor_msgs.msg import CameraInfo

    msg = CameraInfo()
    if header is not None:
        msg.header = header
    msg.width, msg.height = intrinsics.width, intrinsics.height
    msg.distortion_model = intrinsics.distortion_model
    msg.d = [float(v) for v in intrinsics.distortion]
    msg.k = [float(v) for v in intrinsics.k.reshape(-1)]
    msg.r = [1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0]
    p = np.zeros((3, 4))
    p[:, :3] = intrinsics.k
    msg.p = [float(v) for v in p.reshape(-1)]
    return msg
