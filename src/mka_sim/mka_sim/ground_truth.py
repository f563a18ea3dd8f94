"""Ground-truth contact keypoints of the tools in a rendered frame: base and camera frames,
pixels, and whether the camera sees each point (depth test)."""
from __future__ import annotations

from typing import Mapping

import numpy as np
from mka_msgs_py.camera_info import Intrinsics
from mka_msgs_py.calibration import CellCalibration
from mka_msgs_py.contract import KEYPOINT_ROLES
from mka_msgs_py.poses import invert, transform_points

from .tools import ToolSpec, part_geom_name

# A point is seen when the rendered depth at its pixel is this close to its own depth (m).
VISIBLE_DEPTH_TOLERANCE_M = 0.01


def project(points_camera: np.ndarray, intrinsics: Intrinsics) -> np.ndarray:
    """Pinhole projection of ``(n, 3)`` optical-frame points to ``(n, 2)`` pixels (u, v)."""
    z = points_camera[:, 2:3]
    return np.hstack([intrinsics.fx * points_camera[:, :1] / z + intrinsics.cx,
                      intrinsics.fy * points_camera[:, 1:2] / z + intrinsics.cy])


def visible(points_camera: np.ndarray, pixels: np.ndarray, depth_m: np.ndarray,
            tolerance_m: float = VISIBLE_DEPTH_TOLERANCE_M) -> list[bool]:
    """Per point: in front of the camera, inside the image, and the rendered depth (m,
    noise-free, 0 = none) at its pixel within ``tolerance_m`` of its own depth (nothing
    in front of it)."""
    height, width = depth_m.shape
    out = []
    for point, (u, v) in zip(points_camera, pixels):
        col, row = int(np.floor(u)), int(np.floor(v))
        inside = point[2] > 0.0 and 0 <= col < width and 0 <= row < height
        out.append(bool(inside and abs(float(depth_m[row, col]) - point[2]) <= tolerance_m))
    return out


def camera_pixels(points_base: np.ndarray, calibration: CellCalibration,
                  intrinsics: Intrinsics) -> tuple[np.ndarray, np.ndarray]:
    """``(n, 3)`` base_link points in the calibration's camera: optical-frame points (m) and
    their pixels ``(n, 2)``."""
    camera = transform_points(invert(calibration.base_from_camera), points_base)
    return camera, project(camera, intrinsics)


def camera_view(points_base: np.ndarray, calibration: CellCalibration, intrinsics: Intrinsics,
                depth_m: np.ndarray) -> tuple[np.ndarray, np.ndarray, list[bool]]:
    """``(n, 3)`` base_link points as the cell camera sees them: optical-frame points (m),
    pixels ``(n, 2)`` and :func:`visible` against the noise-free depth ``depth_m`` (m)."""
    camera, pixels = camera_pixels(points_base, calibration, intrinsics)
    return camera, pixels, visible(camera, pixels, depth_m)


def frame_ground_truth(tools: Mapping[str, ToolSpec], tool_poses: Mapping[str, np.ndarray],
                       calibration: CellCalibration, intrinsics: Intrinsics,
                       depth_m: np.ndarray) -> dict:
    """JSON-ready GT of every task of every tool at ``tool_poses`` (4x4 in base_link);
    ``depth_m``: the frame's noise-free planar depth (m) for the visibility test."""
    out = {}
    for name, tool in tools.items():
        pose = tool_poses[name]
        tasks = {}
        for task_name, task in tool.tasks.items():
            base = transform_points(pose, task.contacts)
            camera, pixels, seen = camera_view(base, calibration, intrinsics, depth_m)
            tasks[task_name] = {
                "roles": list(KEYPOINT_ROLES),
                "functional_part": part_geom_name(name, task.functional_part),
                "grasp_part": part_geom_name(name, task.grasp_part),
                "base": base.tolist(), "camera": camera.tolist(), "pixels": pixels.tolist(),
                "visible": seen}
        out[name] = {"pose_base": pose.tolist(), "tasks": tasks}
    return out
