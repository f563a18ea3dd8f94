"""CameraInfo -> Intrinsics validation."""
from __future__ import annotations

import numpy as np
import pytest
from sensor_msgs.msg import CameraInfo

from mka_msgs_py.camera_info import (Intrinsics, camera_info_from_intrinsics,
                                     intrinsics_from_camera_info)

K = np.array([[615.0, 0.0, 320.0], [0.0, 615.0, 240.0], [0.0, 0.0, 1.0]])


def _info(**overrides) -> CameraInfo:
    msg = camera_info_from_intrinsics(Intrinsics(640, 480, K, "plumb_bob", np.array([0.1, 0, 0, 0, 0])))
    for key, value in overrides.items():
        setattr(msg, key, value)
    return msg


def test_round_trip():
    intr = intrinsics_from_camera_info(_info())
    assert (intr.width, intr.height, intr.fx, intr.cy) == (640, 480, 615.0, 240.0)
    assert intr.has_distortion and intr.distortion_model == "plumb_bob"


def test_zero_focal_length_rejected():
    k = K.copy()
    k[0, 0] = 0.0
    with pytest.raises(ValueError, match="focal length"):
        intrinsics_from_camera_info(_info(k=k.reshape(-1).tolist()))


def test_zero_size_rejected():
    with pytest.raises(ValueError, match="width/height"):
        intrinsics_from_camera_info(_info(width=0))


def test_unknown_distortion_model_rejected():
    with pytest.raises(ValueError, match="distortion_model"):
        intrinsics_from_camera_info(_info(distortion_model="fisheye9"))


def test_image_size_mismatch():
    intr = intrinsics_from_camera_info(_info())
    intr.check_image_size(640, 480)
    with pytest.raises(ValueError, match="image is 320x240 but CameraInfo is 640x480"):
        intr.check_image_size(320, 240)


def test_empty_distortion_means_none():
    msg = CameraInfo(width=640, height=480, k=K.reshape(-1).tolist(), distortion_model="plumb_bob")
    assert not intrinsics_from_camera_info(msg).has_distortion
