"""Offscreen RGB-D rendering of the cell camera (``MUJOCO_GL=egl`` on headless machines).

Colour is ``rgb8``; depth is aligned to colour by construction (same camera), planar
z in millimetres as ``uint16`` (16UC1), 0 where invalid (outside the range, or a hole).
"""
from __future__ import annotations

import importlib.util
import os

import mujoco
import numpy as np
from mka_msgs_py.camera_info import Intrinsics

from .scene import CameraConfig, SimScene

os.environ.setdefault("MUJOCO_GL", "egl")


def load_triton_before_egl() -> bool:
    """Import ``triton`` now if it is installed; True if it was.

    Headless EGL is Mesa's llvmpipe, which loads its LLVM into the process. The torch
    wheel's ``triton`` bundles another LLVM, and loading it *after* an EGL context exists
    segfaults the process (torch imports triton lazily, e.g. through torchvision ->
    ``torch._dynamo``). Loaded first, both coexist. Called by :func:`offscreen_renderer`,
    so a process that renders and later loads a CMKA model (a test session, a notebook)
    does not crash. Costs ~0.3 s once per process.
    """
    if importlib.util.find_spec("triton") is None:
        return False
    import triton  # noqa: F401  (imported for its side effect: its LLVM loaded first)
    return True


def offscreen_renderer(model: mujoco.MjModel, height: int, width: int) -> mujoco.Renderer:
    """A MuJoCo offscreen renderer (``height`` x ``width`` px); every renderer of the
    package is made here, after :func:`load_triton_before_egl`."""
    load_triton_before_egl()
    return mujoco.Renderer(model, height, width)


def camera_intrinsics(camera: CameraConfig) -> Intrinsics:
    """Pinhole intrinsics of the simulated camera (no distortion)."""
    k = np.array([[camera.focal_px, 0.0, (camera.width - 1) / 2.0],
                  [0.0, camera.focal_px, (camera.height - 1) / 2.0],
                  [0.0, 0.0, 1.0]])
    return Intrinsics(camera.width, camera.height, k)


def depth_to_millimetres(depth_m: np.ndarray, camera: CameraConfig,
                         rng: np.random.Generator | None = None) -> np.ndarray:
    """Planar depth (m) -> 16UC1 mm with range cut-off, optional z²-scaled noise and holes."""
    depth = np.asarray(depth_m, dtype=np.float64).copy()
    if camera.depth_noise_at_1m > 0.0 or camera.hole_fraction > 0.0:
        if rng is None:
            raise ValueError("depth noise or holes need a random generator")
        depth += rng.normal(0.0, 1.0, depth.shape) * camera.depth_noise_at_1m * depth ** 2
        depth[rng.random(depth.shape) < camera.hole_fraction] = 0.0
    invalid = ~np.isfinite(depth) | (depth < camera.min_depth_m) | (depth > camera.max_depth_m)
    millimetres = np.rint(depth * 1000.0)
    millimetres[invalid] = 0
    return np.clip(millimetres, 0, np.iinfo(np.uint16).max).astype(np.uint16)


class RgbdRenderer:
    """Renders colour and aligned depth from the scene's calibrated camera."""

    def __init__(self, scene: SimScene) -> None:
        self.scene = scene
        self.camera = scene.config.camera
        self.intrinsics = camera_intrinsics(self.camera)
        self._renderer = offscreen_renderer(scene.model, self.camera.height, self.camera.width)

    def render(self, data: mujoco.MjData, rng: np.random.Generator | None = None
               ) -> tuple[np.ndarray, np.ndarray]:
        """``(rgb (H, W, 3) uint8, depth (H, W) uint16 mm)`` of the current ``data`` state."""
        self._renderer.disable_depth_rendering()
        self._renderer.update_scene(data, self.scene.camera_name)
        rgb = self._renderer.render().copy()
        self._renderer.enable_depth_rendering()
        self._renderer.update_scene(data, self.scene.camera_name)
        depth_m = self._renderer.render().copy()
        self._renderer.disable_depth_rendering()
        return rgb, depth_to_millimetres(depth_m, self.camera, rng)

    def true_depth(self, data: mujoco.MjData) -> np.ndarray:
        """Noise-free planar depth (H, W) in metres of the current ``data`` state."""
        self._renderer.enable_depth_rendering()
        self._renderer.update_scene(data, self.scene.camera_name)
        depth_m = self._renderer.render().copy()
        self._renderer.disable_depth_rendering()
        return depth_m

    def close(self) -> None:
        self._renderer.close()
