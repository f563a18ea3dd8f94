"""mka-sim-fah: FAH-layout renders of the simulated cell, read by the FAH loader."""
from __future__ import annotations

import json
from dataclasses import replace

import mujoco
import numpy as np
import pytest

from mka_grasp.gestures import load_gestures
from mka_perception.evaluation.heatmaps import heatmap_to_uint8, keypoints_to_heatmap
from mka_perception.learning.fah_dataset import TestSet, TrainSet, discover_classes, read_gray
from mka_sim.fah_render import FahRenderer, GlCamera
from mka_sim.held_pose import held_pose
from mka_sim.scene import CAMERA_NAME
from mka_sim.sim_fah import SimFahConfig, generate, main, plan_jobs
from mka_sim.tools import load_tools

TINY = SimFahConfig(seen_tools=("drill",), unseen_tools=("flashlight",),
                    tasks=("press_drill", "click_flashlight"), train_ego=1, train_exo=1,
                    val_ego=1, test_ego=1, unseen_ego=1, seed=3)
TINY = replace(TINY, render=replace(TINY.render, image_size=160))


@pytest.fixture(scope="module")
def tiny(tmp_path_factory):
    out = tmp_path_factory.mktemp("simfah")
    return out, generate(out, TINY)


@pytest.fixture(scope="module")
def drill_renderer():
    renderer = FahRenderer(load_tools()["drill"])
    yield renderer
    renderer.close()


def test_every_split_loads_through_the_fah_loader(tiny):
    out, manifest = tiny
    assert manifest["counts"] == {"train": 2, "val": 1, "test_seen": 1, "test_unseen": 1}
    assert manifest["tools"] == {"seen": ["drill"], "unseen": ["flashlight"]}
    classes = discover_classes(out / "train")
    train = TrainSet(out / "train", classes, exo_per_ego=1)
    item = train.item(0, 0)
    assert item.ego_rgb.shape == (160, 160, 3) and len(item.exo_rgbs) == 1
    assert (item.record.affordance, item.record.tool) == ("press", "drill")
    for split in ("val", "test_seen", "test_unseen"):
        test = TestSet(out / split, discover_classes(out / split))
        assert len(test) == 1 and test.item(0).gt.max() == 255
    assert not (out / "train" / "Seen" / "testset").exists()  # no GT next to the training data
    keypoints = json.loads((out / "train" / "keypoints.json").read_text())["images"]
    assert list(keypoints) == ["Seen/trainset/egocentric/press/drill/drill_ego_0000.jpg"]


def test_gt_heatmap_is_the_evaluation_drawing_of_the_recorded_keypoints(tiny):
    out, manifest = tiny
    record = manifest["images"]["test_unseen"]["egocentric/click_flashlight"][0]
    assert len(record["keypoints_xy"]) == 3 and len(record["visible"]) == 3
    gt_path = out / "test_unseen/Seen/testset/GT/click/flashlight/flashlight_ego_0000_heatmap.png"
    expected = heatmap_to_uint8(keypoints_to_heatmap(np.array(record["keypoints_xy"]), (160, 160),
                                                     TINY.heatmap))
    assert np.abs(read_gray(gt_path).astype(int) - expected).max() <= 1  # 0.01 px rounding


def test_same_seed_same_dataset_other_seed_other_images(tiny, tmp_path):
    out, manifest = tiny
    small = replace(TINY, tasks=("press_drill",), train_exo=0, val_ego=0, test_ego=0, unseen_ego=0)
    again = generate(tmp_path / "again", small)
    name = "train/Seen/trainset/egocentric/press/drill/drill_ego_0000.jpg"
    assert (tmp_path / "again" / name).read_bytes() == (out / name).read_bytes()
    assert again["images"]["train"] == {"egocentric/press_drill": manifest["images"]["train"]["egocentric/press_drill"]}
    generate(tmp_path / "other", replace(small, seed=4))
    assert (tmp_path / "other" / name).read_bytes() != (out / name).read_bytes()
    saved = json.loads((out / "manifest.json").read_text())
    assert saved["seed"] == 3 and saved["config"]["seed"] == 3


def test_exo_images_show_the_hand_hiding_part_of_the_tool(tiny):
    _, manifest = tiny
    record = manifest["images"]["train"]["exocentric/press_drill"][0]
    assert 0.0 < record["occluded"] < 1.0 and record["tool_pixels"] > 0


def test_cell_view_uses_the_calibrated_camera(drill_renderer):
    renderer = drill_renderer
    renderer._cell.update_scene(renderer.physics.data, CAMERA_NAME)
    gl = GlCamera.of(renderer._cell.scene, 640, 480)
    pose = renderer.scene.calibration.base_from_camera
    np.testing.assert_allclose(gl.position, pose[:3, 3], atol=1e-6)
    np.testing.assert_allclose(gl.forward, pose[:3, 2], atol=1e-6)   # optical z
    np.testing.assert_allclose(gl.up, -pose[:3, 1], atol=1e-6)       # optical y points down
    assert gl.focal_px == pytest.approx(renderer.scene.config.camera.focal_px, rel=1e-6)


def test_free_view_projects_its_look_at_point_to_the_image_centre(drill_renderer):
    renderer = drill_renderer
    camera = mujoco.MjvCamera()
    camera.type = mujoco.mjtCamera.mjCAMERA_FREE
    camera.lookat[:] = [0.5, 0.1, 0.1]
    camera.distance, camera.azimuth, camera.elevation = 0.5, 37.0, -40.0
    out = renderer._render(camera, [], False, renderer._free, ("segmentation",))
    uv, depth = out["camera"].project(np.array([camera.lookat]))
    centre = (renderer.config.image_size - 1) / 2.0
    np.testing.assert_allclose(uv[0], [centre, centre], atol=1e-6)
    assert depth[0] == pytest.approx(0.5, abs=1e-6)


def test_visible_keypoints_land_on_the_tool(drill_renderer):
    renderer = drill_renderer
    hits = 0
    for index in range(4):
        image = renderer.ego(np.random.default_rng([7, index]), "press_drill")
        assert image.keypoints_xy.shape == (3, 2)
        assert 0 <= image.prompt_xy[0] < 320 and 0 <= image.prompt_xy[1] < 320
        hits += sum(image.visible)
    assert hits > 0  # the depth test finds some contact keypoints in view


def test_an_image_does_not_depend_on_what_was_rendered_before(drill_renderer):
    renderer = drill_renderer
    first = renderer.ego(np.random.default_rng([11, 0]), "press_drill")
    renderer.exo(np.random.default_rng([11, 1]), "hold_drill", load_gestures().for_task("hold_drill").closed)
    again = renderer.ego(np.random.default_rng([11, 0]), "press_drill")
    assert np.array_equal(first.rgb, again.rgb)   # lights refreshed: no previous image's light


def test_held_pose_closes_fingers_onto_the_tool_without_passing_through(drill_renderer):
    renderer = drill_renderer
    closed = load_gestures().for_task("hold_drill").closed
    renderer.physics.set_arm(renderer.config.exo_arm)
    pose = held_pose(renderer.physics, renderer.tool, "hold_drill", closed)
    data, model = renderer.physics.data, renderer.model
    assert any(v > 0.1 for k, v in pose.joint_angles.items() if k.endswith("proximal_joint"))
    tool_geoms = set(renderer.tool_geoms.tolist())
    hand_geoms = {model.geom(f"{f}_{l}_geom").id for f in ("little", "ring", "middle", "index", "thumb")
                  for l in ("proximal", "distal")}
    for i in range(data.ncon):
        c = data.contact[i]
        pair = {c.geom1, c.geom2}
        assert not (pair & tool_geoms and pair & hand_geoms and c.dist < 0.0)


@pytest.mark.parametrize("change, message", [
    ({"seen_tools": ("hammerhead",)}, "unknown tools"),
    ({"seen_tools": ("drill",), "unseen_tools": ("drill",)}, "both seen and unseen"),
    ({"seen_tools": ()}, "no seen tools"),
    ({"tasks": ("fly_drill",)}, "unknown tasks"),
    ({"train_ego": -1}, "train_ego must be >= 0"),
])
def test_bad_configurations_are_refused(change, message):
    with pytest.raises(ValueError, match=message):
        plan_jobs(replace(TINY, **change), load_tools())


def test_cli_reports_a_bad_tool_with_exit_code_2(tmp_path, capsys):
    assert main([str(tmp_path / "x"), "--seen-tools", "hammerhead", "--quiet"]) == 2
    assert "unknown tools" in capsys.readouterr().err


def test_part_masks_label_the_train_ego_images_only_and_change_no_image(tiny, tmp_path):
    out, _ = tiny
    small = replace(TINY, tasks=("press_drill",), train_exo=1, val_ego=1, test_ego=0,
                    unseen_ego=0, part_masks=True)
    manifest = generate(tmp_path / "parts", small)
    index = json.loads((tmp_path / "parts" / "train" / "parts.json").read_text())
    drill_parts = [p.name for p in load_tools()["drill"].parts]
    assert index["parts"] == {"0": "background"} | {str(i): f"drill/{name}"
                                                    for i, name in enumerate(drill_parts, start=1)}
    image = "Seen/trainset/egocentric/press/drill/drill_ego_0000.jpg"
    assert index["images"] == {image: "part_masks/press/drill/drill_ego_0000.png"}   # no exo, no val
    assert not (tmp_path / "parts" / "val" / "part_masks").exists()
    # the masks do not touch the images' random streams: the same JPEG as without masks
    assert (tmp_path / "parts" / "train" / image).read_bytes() == (out / "train" / image).read_bytes()
    mask = read_gray(tmp_path / "parts" / "train" / index["images"][image])
    assert mask.shape == (160, 160) and set(np.unique(mask)) <= set(range(len(drill_parts) + 1))
    record = manifest["images"]["train"]["egocentric/press_drill"][0]
    assert int((mask > 0).sum()) == record["tool_pixels"]      # every tool pixel, nothing else
    again = generate(tmp_path / "again", small)
    assert again["images"] == manifest["images"]
    assert (tmp_path / "again" / "train" / index["images"][image]).read_bytes() == \
        (tmp_path / "parts" / "train" / index["images"][image]).read_bytes()


def test_part_mask_maps_geoms_to_part_ids_and_refuses_a_missing_part(drill_renderer):
    model = drill_renderer.model
    trigger, table = model.geom("drill/trigger").id, model.geom("table").id
    ids = np.array([[trigger, table], [-1, 1_000_003]])
    names = {f"drill/{p.name}": i for i, p in enumerate(load_tools()["drill"].parts, start=1)}
    mask = drill_renderer.part_mask(ids, names)
    assert mask.dtype == np.uint8 and mask.tolist() == [[names["drill/trigger"], 0], [0, 0]]
    with pytest.raises(KeyError, match="drill/trigger"):
        drill_renderer.part_mask(ids, {k: v for k, v in names.items() if k != "drill/trigger"})
