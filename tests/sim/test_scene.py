"""The simulated cell: kinematics = Pinocchio, hand on the calibrated triangle, tools, camera."""
from __future__ import annotations

import numpy as np
import pytest
from mka_msgs_py.poses import invert, transform_points

from mka_ur5_inspire.arm.robot_model import Ur5Model
from mka_sim.camera import RgbdRenderer, depth_to_millimetres
from mka_sim.evaluate import TASKS
from mka_sim.ground_truth import project
from mka_sim.physics import CellPhysics
from mka_sim.scene import CameraConfig, SceneConfig, build_scene
from mka_sim.surface import nearest_surface_point, tool_geoms
from mka_sim.tools import ToolSpecError, find_task, load_tools, part_geom_name

ALL_TOOLS = ("drill", "flashlight", "spraybottle", "kettle", "bottle", "cup", "hammer", "screwdriver")
SMALL_CAMERA = CameraConfig(width=160, height=120, focal_px=154.0, depth_noise_at_1m=0.0,
                            hole_fraction=0.0)  # exact depth: the geometry tests


@pytest.fixture(scope="module")
def scene():
    return build_scene(SceneConfig(tools=ALL_TOOLS, camera=SMALL_CAMERA))


def test_sim_fk_equals_pinocchio_fk(scene):
    physics, model = CellPhysics(scene), Ur5Model()
    rng = np.random.default_rng(3)
    for _ in range(5):
        q = rng.uniform(-np.pi, np.pi, 6)
        physics.set_arm(q)
        np.testing.assert_allclose(physics.body_pose("tool0"), model.fk_flange(q), atol=1e-9)


def test_open_fingertips_lie_on_the_calibrated_triangle(scene):
    physics, model = CellPhysics(scene), Ur5Model()
    q = np.array([0.3, -1.2, 1.4, -1.6, -1.5, 0.4])
    physics.set_arm(q)
    expected = model.fk_keypoints(q)
    np.testing.assert_allclose(physics.data.site("index_tip").xpos, expected[0], atol=1e-9)
    np.testing.assert_allclose(physics.data.site("pinky_tip").xpos, expected[1], atol=1e-9)


@pytest.mark.parametrize("task", TASKS)
def test_ground_truth_contacts_lie_on_the_tool_surface(scene, task):
    physics = CellPhysics(scene)
    tool, spec = find_task(load_tools(), task)
    points = transform_points(physics.tool_pose(tool.name), spec.contacts)
    functional = nearest_surface_point(physics, points[0],
                                       [part_geom_name(tool.name, spec.functional_part)])
    assert abs(functional.distance_m) <= 0.002, "functional contact on the functional part"
    for point in points[1:]:
        assert abs(nearest_surface_point(physics, point, tool_geoms(physics, tool.name)).distance_m) <= 0.002


def test_surface_distance_of_a_point_off_the_tool(scene):
    physics = CellPhysics(scene)
    pose = physics.tool_pose("drill")
    outside = transform_points(pose, np.array([[0.0, -0.017 - 0.01, 0.1]]))[0]  # 10 mm off the handle
    found = nearest_surface_point(physics, outside, ["drill/handle"])
    assert found.distance_m == pytest.approx(0.01, abs=1e-4) and found.geom == "drill/handle"


def test_unknown_task_names_the_simulated_ones():
    with pytest.raises(ToolSpecError, match="hold_drill"):
        find_task(load_tools(), "Hold Scissors")


def test_hand_closes_with_coupled_joints(scene):
    physics = CellPhysics(scene)
    physics.set_arm([np.pi, -1.5708, 1.5708, -1.5708, -1.5708, 0.0])
    physics.command_hand([0, 0, 0, 0, 0, 0])
    physics.step(1.0)
    proximal = physics.data.joint("index_proximal_joint").qpos[0]
    distal = physics.data.joint("index_distal_joint").qpos[0]
    assert proximal > 1.2 and distal == pytest.approx(proximal, abs=0.05)
    physics.open_hand()
    physics.step(1.0)
    assert physics.data.joint("index_proximal_joint").qpos[0] < 0.1


def test_closing_on_a_tool_produces_contact_forces():
    scene = build_scene(SceneConfig(tools=("flashlight",), camera=SMALL_CAMERA))
    physics = CellPhysics(scene)
    physics.set_arm([0.0, -1.5708, 1.5708, -1.5708, -1.5708, 0.0])
    hand = physics.body_pose("hand")
    tool = hand.copy()  # flashlight axis (tool z) across the fingers (hand x), in front of the palm
    tool[:3, :3] = hand[:3, :3] @ np.array([[0.0, 0.0, 1.0], [0.0, 1.0, 0.0], [-1.0, 0.0, 0.0]])
    tool[:3, 3] = transform_points(hand, np.array([[0.02, -0.045, 0.17]]))[0] - tool[:3, :3] @ [
        0.0, 0.0, 0.085]
    physics.model.opt.gravity[:] = 0.0
    physics.set_tool_pose("flashlight", tool)
    physics.command_hand([0, 0, 0, 0, 1000, 1000])
    physics.step(1.0)
    force = sum(physics.contact_force(f"{finger}_{phalanx}_geom", "flashlight/body")
                for finger in ("index", "middle", "ring", "little") for phalanx in ("proximal", "distal"))
    assert force > 0.1
    with pytest.raises(KeyError):  # geoms are matched by exact name, never by prefix
        physics.contact_force("index_distal_geom", "flashlight/bod")


def test_depth_matches_the_camera_geometry():
    scene = build_scene(SceneConfig(tools=("drill",), camera=SMALL_CAMERA))
    physics = CellPhysics(scene)
    physics.set_arm([np.pi, -1.5708, 1.5708, -1.5708, -1.5708, 0.0])
    pose = np.eye(4)
    pose[:3, 3] = [0.5, 0.0, 0.0]
    physics.set_tool_pose("drill", pose @ scene.tools["drill"].rest_pose)
    physics.step(0.3)
    renderer = RgbdRenderer(scene)
    rgb, depth = renderer.render(physics.data)
    renderer.close()
    assert rgb.shape == (120, 160, 3) and depth.dtype == np.uint16
    # the point of the drill body's surface (cylinder along the tool's x, radius 32 mm, axis
    # at z 0.222 m; the drill stands z up) that faces the camera, wherever the camera is
    tool_from_camera = invert(physics.tool_pose("drill")) @ scene.calibration.base_from_camera
    towards = tool_from_camera[:3, 3] - [0.015, 0.0, 0.222]
    towards[0] = 0.0
    facing = np.array([[0.015, 0.0, 0.222]]) + 0.032 * towards / np.linalg.norm(towards)
    camera = transform_points(invert(scene.calibration.base_from_camera),
                              transform_points(physics.tool_pose("drill"), facing))
    u, v = np.rint(project(camera, renderer.intrinsics)[0]).astype(int)
    assert depth[v, u] == pytest.approx(camera[0, 2] * 1000.0, abs=4.0)


def test_depth_range_noise_and_holes():
    camera = CameraConfig(min_depth_m=0.2, max_depth_m=1.0, depth_noise_at_1m=0.01,
                          hole_fraction=0.5)
    depth = np.full((50, 50), 0.5)
    depth[0, 0], depth[0, 1] = 0.1, 2.0
    exact = depth_to_millimetres(depth, CameraConfig(min_depth_m=0.2, max_depth_m=1.0,
                                                      depth_noise_at_1m=0.0, hole_fraction=0.0))
    assert exact[0, 0] == 0 and exact[0, 1] == 0 and exact[5, 5] == 500
    noisy = depth_to_millimetres(depth, camera, np.random.default_rng(0))
    assert 0.4 < np.mean(noisy == 0) < 0.6
    valid = noisy[noisy > 0].astype(float)
    assert 0.5 < valid.std() < 5.0 and abs(valid.mean() - 500) < 1.0
    with pytest.raises(ValueError, match="random generator"):
        depth_to_millimetres(depth, camera)
