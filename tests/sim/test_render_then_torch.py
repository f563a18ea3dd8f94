"""A process that renders with headless EGL and only then imports triton (what torch does
lazily, e.g. torchvision -> torch._dynamo) must not crash: Mesa's LLVM and triton's clash
unless triton is loaded first (mka_sim.camera.offscreen_renderer)."""
from __future__ import annotations

import importlib.util
import subprocess
import sys

import pytest

SCRIPT = """
from mka_sim.camera import RgbdRenderer
from mka_sim.physics import CellPhysics
from mka_sim.scene import SceneConfig, build_scene
import numpy as np
scene = build_scene(SceneConfig(tools=("drill",)))
physics = CellPhysics(scene)
RgbdRenderer(scene).render(physics.data, np.random.default_rng(0))
import triton
print("alive")
"""


@pytest.mark.skipif(importlib.util.find_spec("triton") is None, reason="triton not installed")
def test_importing_triton_after_rendering_does_not_crash_the_process():
    done = subprocess.run([sys.executable, "-c", SCRIPT], capture_output=True, text=True,
                          timeout=300)
    assert done.returncode == 0, f"rc {done.returncode}: {done.stderr[-2000:]}"
    assert done.stdout.strip() == "alive"
