"""mka-sim-record: the bag reads back with rosbags, the GT sidecar agrees, the demo replays."""
from __future__ import annotations

import json
import subprocess
from dataclasses import replace
from pathlib import Path

import cv2
import mujoco
import numpy as np
import pytest
from mka_msgs_py.contract import CAMERA_FRAME, CAMERA_INFO_TOPIC, COLOR_TOPIC, DEPTH_TOPIC
from mka_msgs_py.node_tools import camera_qos
from mka_msgs_py.recording import Recording, read_rgbd_frames
from sensor_msgs.msg import CameraInfo, Image

from mka_sim.camera import offscreen_renderer
from mka_sim.physics import CellPhysics
from mka_sim.record import GROUND_TRUTH_FILE, load_record_config, record
from mka_sim.scene import CAMERA_NAME, build_scene
from tests.ros_harness import executable, ros_harness, run_node, wait_for

DEMO = Path(__file__).resolve().parents[1] / "fixtures" / "recordings" / "demo"


def small_config(frames: int = 2):
    config = load_record_config("sim.yaml")
    camera = replace(config.scene.camera, width=160, height=120, focal_px=154.0)
    return replace(config, frames=frames, scene=replace(config.scene, camera=camera))


def test_recording_reads_back_with_ground_truth(tmp_path):
    document = record(small_config(), tmp_path / "bag")
    with Recording(tmp_path / "bag", [COLOR_TOPIC, DEPTH_TOPIC, CAMERA_INFO_TOPIC,
                                      "/joint_states"]) as bag:
        assert all(bag.message_count(t) == 2 for t in bag.topics)
        depth = bag.decode(next(bag.messages([DEPTH_TOPIC])))
        assert depth.encoding == "16UC1" and depth.header.frame_id == CAMERA_FRAME
    frames = list(read_rgbd_frames(tmp_path / "bag"))
    sidecar = json.loads((tmp_path / "bag" / GROUND_TRUTH_FILE).read_text())
    assert sidecar == json.loads(json.dumps(document))
    assert [f.stamp_s for f in frames] == pytest.approx([f["stamp_ns"] * 1e-9 for f in sidecar["frames"]])
    camera_from_base = np.linalg.inv(sidecar["base_from_camera"])
    drill = sidecar["frames"][0]["tools"]["drill"]
    body_top = camera_from_base @ np.array(drill["pose_base"]) @ [0.015, 0.0, 0.254, 1.0]
    u, v = np.rint((frames[0].intrinsics.k @ body_top[:3])[:2] / body_top[2]).astype(int)
    assert frames[0].depth_m[v, u] == pytest.approx(body_top[2], abs=0.01), "drill body top seen where its pose puts it"
    task = drill["tasks"]["hold_drill"]
    assert len(task["visible"]) == 3 and all(isinstance(v, bool) for v in task["visible"])
    # from the oblique cell camera the handle's grasp side faces away in this placement
    # (index and little contacts hidden) while the wrist contact on its near side is seen
    assert task["visible"] == [False, False, True]
    for (u, v), point, seen in zip(np.rint(task["pixels"]).astype(int), task["camera"], task["visible"]):
        recorded = frames[0].depth_m[v, u]
        assert (abs(recorded - point[2]) < 0.012) == seen, "visible = the depth at its pixel is the point's"
    projected = (frames[0].intrinsics.k @ np.array(task["camera"]).T).T
    np.testing.assert_allclose(task["pixels"], projected[:, :2] / projected[:, 2:], atol=1e-6)
    np.testing.assert_allclose(np.array(task["camera"]),
                               (camera_from_base
                                @ np.c_[task["base"], np.ones(3)].T).T[:, :3], atol=1e-9)


def test_demo_fixture_is_what_the_documented_command_produces(tmp_path):
    regenerated = record(replace(load_record_config("sim.yaml"), frames=3, seed=0), tmp_path / "demo")
    shipped = json.loads((DEMO / GROUND_TRUTH_FILE).read_text())
    for mine, theirs in zip(regenerated["frames"], shipped["frames"]):
        for tool, gt in mine["tools"].items():
            np.testing.assert_allclose(gt["pose_base"], theirs["tools"][tool]["pose_base"], atol=1e-6)
    for new, old in zip(read_rgbd_frames(tmp_path / "demo"), read_rgbd_frames(DEMO)):
        assert np.mean(np.abs(new.rgb.astype(int) - old.rgb)) < 2.0


def test_demo_fixture_is_small_and_complete():
    assert sum(p.stat().st_size for p in DEMO.iterdir()) <= 5 * 1024 * 1024
    frames = list(read_rgbd_frames(DEMO))
    assert len(frames) == 3 and frames[0].rgb.shape == (480, 640, 3)
    # the oblique camera sees the table in the lower half of the image and, above the
    # table's far edge, nothing within the depth range (invalid depth there)
    lower_half = frames[0].depth_m[frames[0].depth_m.shape[0] // 2:]
    assert np.isfinite(lower_half).mean() > 0.99
    assert np.isfinite(frames[0].depth_m).mean() > 0.6


def test_the_recording_arm_pose_leaves_only_the_base_in_view_clear_of_the_tools():
    """With the recorder's arm pose (folded behind its base) the oblique camera sees the
    robot's base, shoulder and the foot of the upper arm at the image's left edge and no
    link beyond; on the demo placements no robot pixel touches a tool pixel, so a depth
    object mask cannot join them."""
    config = load_record_config("sim.yaml")
    physics = CellPhysics(build_scene(config.scene))
    physics.set_arm(config.arm_positions)
    physics.open_hand()
    renderer = offscreen_renderer(physics.model, config.scene.camera.height, config.scene.camera.width)
    renderer.enable_segmentation_rendering()
    model = physics.model
    names = [mujoco.mj_id2name(model, mujoco.mjtObj.mjOBJ_GEOM, g) or "" for g in range(model.ngeom)]
    bodies = [mujoco.mj_id2name(model, mujoco.mjtObj.mjOBJ_BODY, model.geom_bodyid[g]) for g in range(model.ngeom)]
    robot = [g for g in range(model.ngeom) if bodies[g] not in ("world", "drill", "surface_probe")]
    tool = [g for g in range(model.ngeom) if names[g].startswith("drill/")]
    try:
        for frame in json.loads((DEMO / GROUND_TRUTH_FILE).read_text())["frames"]:
            physics.set_tool_pose("drill", np.array(frame["tools"]["drill"]["pose_base"]))
            mujoco.mj_forward(model, physics.data)
            renderer.update_scene(physics.data, CAMERA_NAME)
            segmentation = renderer.render()[..., 0]
            seen = {bodies[g] for g in np.unique(segmentation) if g in robot}
            assert seen <= {"base_link", "shoulder_link", "upper_arm_link"}, seen
            near_tool = cv2.dilate(np.isin(segmentation, tool).astype(np.uint8), np.ones((5, 5), np.uint8))
            assert not (near_tool.astype(bool) & np.isin(segmentation, robot)).any()
    finally:
        renderer.close()


def test_cli_rejects_an_unknown_tool(tmp_path):
    result = subprocess.run([str(executable("mka_sim", "mka-sim-record")), "--output",
                             str(tmp_path / "x"), "--tools", "scissors"],
                            capture_output=True, text=True, timeout=120)
    assert result.returncode == 1 and "unknown tools ['scissors']" in result.stderr


@pytest.mark.ros
def test_demo_replays_through_fake_camera_node():
    received: dict[str, list] = {"color": [], "depth": [], "info": []}
    with ros_harness() as ros:
        node = ros.node("demo_listener")
        node.create_subscription(Image, COLOR_TOPIC, received["color"].append, camera_qos())
        node.create_subscription(Image, DEPTH_TOPIC, received["depth"].append, camera_qos())
        node.create_subscription(CameraInfo, CAMERA_INFO_TOPIC, received["info"].append, camera_qos())
        with run_node("mka_perception", "fake_camera_node",
                      ["--ros-args", "-p", f"bag_path:={DEMO}", "-p", "loop:=true"]):
            assert wait_for(lambda: all(len(v) >= 2 for v in received.values()), timeout=30.0)
    assert (received["color"][0].encoding, received["depth"][0].encoding) == ("rgb8", "16UC1")
    assert (received["info"][0].width, received["info"][0].height) == (640, 480)
    assert received["color"][0].header.frame_id == CAMERA_FRAME
