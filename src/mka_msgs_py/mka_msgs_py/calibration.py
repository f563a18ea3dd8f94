"""The cell's one geometry file: hand-eye extrinsic, hand mount and hand-keypoint triangles.

See ``config/cell_calibration.yaml`` for the format and how to re-measure it.
All lengths are metres; quaternions are ``(x, y, z, w)``.
"""
from __future__ import annotations

from dataclasses import dataclass
from typing import Mapping

import numpy as np

from .config import load_yaml
from .contract import BASE_FRAME, CAMERA_FRAME, FLANGE_FRAME
from .poses import matrix_from_xyz_quat

DEFAULT_CALIBRATION = "cell_calibration.yaml"
FUNCTIONAL_FINGERS = ("index", "thumb")


@dataclass(frozen=True)
class HandTriangle:
    """Hand keypoints of one functional finger, in the flange (``tool0``) frame, metres."""

    functional: np.ndarray
    little: np.ndarray
    wrist: np.ndarray

    def as_array(self) -> np.ndarray:
        """``(3, 3)`` points in contract role order (functional, little, wrist)."""
        return np.stack([self.functional, self.little, self.wrist])


@dataclass(frozen=True)
class CellCalibration:
    """Fixed geometry of the cell, as 4x4 transforms ``T_parent_child``."""

    base_frame: str
    camera_frame: str
    flange_frame: str
    base_from_camera: np.ndarray
    flange_from_hand: np.ndarray
    triangles: Mapping[str, HandTriangle]

    def triangle(self, finger: str) -> HandTriangle:
        try:
            return self.triangles[finger]
        except KeyError:
            raise ValueError(f"no hand triangle for functional finger {finger!r}; "
                             f"calibrated: {sorted(self.triangles)}") from None


def _transform(section: Mapping, where: str) -> np.ndarray:
    try:
        return matrix_from_xyz_quat(section["xyz"], section["quaternion_xyzw"])
    except KeyError as error:
        raise ValueError(f"{where} needs 'xyz' and 'quaternion_xyzw' (missing {error})") from None
    except ValueError as error:
        raise ValueError(f"{where}: {error}") from None


def _point(section: Mapping, key: str, where: str) -> np.ndarray:
    value = np.asarray(section.get(key, ()), dtype=float)
    if value.shape != (3,) or not np.all(np.isfinite(value)):
        raise ValueError(f"{where}.{key} must be 3 finite numbers (metres), got {section.get(key)}")
    return value


def parse_calibration(data: Mapping) -> CellCalibration:
    """Validate a calibration mapping (the YAML's content) and build a :class:`CellCalibration`."""
    for key in ("camera_extrinsic", "hand_mount", "hand_triangles"):
        if key not in data:
            raise ValueError(f"calibration is missing the {key!r} section")
    extrinsic, mount = data["camera_extrinsic"], data["hand_mount"]
    triangles = {}
    for finger, section in data["hand_triangles"].items():
        if finger not in FUNCTIONAL_FINGERS:
            raise ValueError(f"hand_triangles.{finger}: functional finger must be one of "
                             f"{FUNCTIONAL_FINGERS}")
        where = f"hand_triangles.{finger}"
        triangles[finger] = HandTriangle(*(_point(section, k, where)
                                           for k in ("functional", "little", "wrist")))
    return CellCalibration(
        base_frame=str(extrinsic.get("parent_frame", BASE_FRAME)),
        camera_frame=str(extrinsic.get("child_frame", CAMERA_FRAME)),
        flange_frame=str(mount.get("parent_frame", FLANGE_FRAME)),
        base_from_camera=_transform(extrinsic, "camera_extrinsic"),
        flange_from_hand=_transform(mount, "hand_mount"),
        triangles=triangles,
    )


def load_calibration(name_or_path: str = DEFAULT_CALIBRATION) -> CellCalibration:
    """Load and validate the calibration YAML (a path, or a name in the config folder)."""
    return parse_calibration(load_yaml(name_or_path))
