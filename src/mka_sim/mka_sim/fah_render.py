"""Randomised FAH-style images of one tool in the MuJoCo cell: egocentric (the tool alone on
the table) and exocentric (the simulated hand holding it in a task's working grasp).

Randomised per image (each from the caller's generator): the tool's pose, the colours of
its parts and an optional surface pattern, the lights (position, brightness, shadows), a
procedural texture on the table and the background, distractor primitives on the table,
and the viewpoint — the calibrated cell camera (its 640 × 480 frame cropped square around
the tool) or a free camera looking at the tool from a random direction and distance.
Exocentric views are kept when the hand hides part of the tool (``occluded_range``).

Pixels: x = column, y = row, the centre of the top-left pixel at (0, 0). Keypoints are
projected with the rendering camera's own OpenGL frustum, so they land where MuJoCo draws
the points; visibility is a depth test against the rendered depth.
"""
from __future__ import annotations

import colorsys
from dataclasses import dataclass, field

import cv2
import mujoco
import numpy as np
from scipy.spatial.transform import Rotation

from .camera import offscreen_renderer
from .held_pose import HeldPose, held_pose, place_tool_in_hand, set_joint_angles
from .physics import CellPhysics
from .scene import CAMERA_NAME, SceneConfig, build_scene
from .tools import ToolSpec

ROBOT_GROUP = 3           # geom group the arm and hand are moved to (hidden in ego views)
DISTRACTOR_ID_BASE = 1_000_000   # segmentation id of the k-th distractor: base + k
VISIBLE_DEPTH_TOLERANCE_M = 0.01


@dataclass(frozen=True)
class ViewConfig:
    """Viewpoints. cell_view_fraction: share of ego images taken by the calibrated cell
    camera (cropped), the rest by a free camera at distance_range (m) from the tool centre
    (± lookat_jitter_m), any azimuth, elevation in ego/exo_elevation_deg (degrees, negative
    = looking down); crop_margin_range: cell-view crop side / the tool's larger bbox side;
    free_fovy_deg: vertical field of view of the free camera (degrees)."""

    cell_view_fraction: float = 0.3
    distance_range: tuple = (0.35, 0.6)
    lookat_jitter_m: float = 0.02
    ego_elevation_deg: tuple = (-75.0, -20.0)
    exo_elevation_deg: tuple = (-55.0, 10.0)
    crop_margin_range: tuple = (1.3, 1.9)
    free_fovy_deg: float = 45.0


@dataclass(frozen=True)
class ClutterConfig:
    """Background and distractors. max_distractors: primitives on the table per image (0..max);
    distractor_size_range (m): half size; distractor_distance_range (m): from the tool's
    footprint; texture_probability: share of images with a procedural table/background
    texture; tool_pattern_probability: share with a pattern on the tool's parts (strength
    ≤ tool_pattern_strength); random_colour_probability: share of parts given a random
    colour instead of a jittered copy of their own (hue jitter ± hue_jitter, 0..1 scale)."""

    max_distractors: int = 4
    distractor_size_range: tuple = (0.015, 0.045)
    distractor_distance_range: tuple = (0.13, 0.35)
    texture_probability: float = 0.7
    tool_pattern_probability: float = 0.5
    tool_pattern_strength: float = 0.35
    random_colour_probability: float = 0.3
    hue_jitter: float = 0.08


@dataclass(frozen=True)
class RenderConfig:
    """What one image is. image_size: square output side (px); min_tool_fraction: share of
    the image the visible tool must cover; occluded_range: share of the tool's pixels the
    hand must hide in an exo view; max_view_tries: viewpoints tried before the best one is
    kept; ego_placement: tool position ranges on the table (base_link, m);
    exo_joint_jitter: uniform ± jitter (rad) of each arm joint around exo_arm."""

    image_size: int = 320
    min_tool_fraction: float = 0.01
    occluded_range: tuple = (0.1, 0.6)
    max_view_tries: int = 8
    ego_x_range: tuple = (0.4, 0.6)
    ego_y_range: tuple = (-0.15, 0.15)
    exo_arm: tuple = (-0.3724, -1.9424, 1.4158, -1.0442, -1.5708, -0.3724)
    exo_joint_jitter: tuple = (0.5, 0.15, 0.15, 0.6, 0.6, 1.5)
    view: ViewConfig = field(default_factory=ViewConfig)
    clutter: ClutterConfig = field(default_factory=ClutterConfig)


@dataclass(frozen=True)
class RenderedImage:
    """One image: ``rgb`` (S, S, 3) uint8; ``prompt_xy`` a pixel on the tool (the LabelMe
    point); ``keypoints_xy`` (3, 2) the task's contact keypoints (role order functional,
    little, wrist) and ``visible`` per keypoint (ego images with a task only); ``view``
    "cell" or "free"; ``tool_pixels`` visible tool pixels; ``occluded`` share of the tool
    hidden by the hand (exo); ``tool_pose`` (4x4, base_link)."""

    rgb: np.ndarray
    prompt_xy: tuple
    view: str
    tool_pixels: int
    tool_pose: np.ndarray
    keypoints_xy: np.ndarray | None = None
    visible: tuple = ()
    occluded: float = 0.0


@dataclass(frozen=True)
class GlCamera:
    """The frame MuJoCo rendered with: position, forward and up (world) and the vertical
    focal length ``focal_px`` of an image ``width`` × ``height``."""

    position: np.ndarray
    forward: np.ndarray
    up: np.ndarray
    focal_px: float
    width: int
    height: int

    @classmethod
    def of(cls, scene: mujoco.MjvScene, width: int, height: int) -> "GlCamera":
        """The mono camera of ``scene``: MuJoCo keeps two eyes ``ipd`` apart even without
        stereo and renders mono images from their mean."""
        left, right = scene.camera[0], scene.camera[1]
        tan_half = (left.frustum_top - left.frustum_bottom) / 2.0 / left.frustum_near
        return cls((np.array(left.pos) + np.array(right.pos)) / 2.0,
                   (np.array(left.forward) + np.array(right.forward)) / 2.0,
                   (np.array(left.up) + np.array(right.up)) / 2.0,
                   height / 2.0 / tan_half, width, height)

    def project(self, points: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """World points (n, 3) -> pixels (n, 2) and their depth along ``forward`` (n,), m."""
        d = np.asarray(points, dtype=float).reshape(-1, 3) - self.position
        right = np.cross(self.forward, self.up)
        z = d @ self.forward
        u = (self.width - 1) / 2.0 + self.focal_px * (d @ right) / z
        v = (self.height - 1) / 2.0 - self.focal_px * (d @ self.up) / z
        return np.stack([u, v], axis=1), z


def _hsv_jitter(rgb: np.ndarray, rng: np.random.Generator, config: ClutterConfig) -> np.ndarray:
    if rng.random() < config.random_colour_probability:
        h, s, v = rng.random(), rng.uniform(0.2, 1.0), rng.uniform(0.25, 1.0)
    else:
        h, s, v = colorsys.rgb_to_hsv(*np.clip(rgb, 0, 1))
        h = (h + rng.uniform(-config.hue_jitter, config.hue_jitter)) % 1.0
        s = float(np.clip(s * rng.uniform(0.7, 1.3), 0, 1))
        v = float(np.clip(v * rng.uniform(0.7, 1.3), 0.05, 1))
    return np.array(colorsys.hsv_to_rgb(h, s, v))


def procedural_texture(shape: tuple[int, int], rng: np.random.Generator) -> np.ndarray:
    """A random float RGB texture (H, W, 3) in [0, 1]: stripes, checker or smooth noise."""
    height, width = shape
    colours = rng.random((2, 3))
    rows, cols = np.mgrid[0:height, 0:width].astype(float)
    kind = rng.integers(3)
    if kind == 0:
        angle, period = rng.uniform(0, np.pi), rng.uniform(6, 40)
        t = 0.5 + 0.5 * np.sin(2 * np.pi * (cols * np.cos(angle) + rows * np.sin(angle)) / period)
    elif kind == 1:
        cell = rng.uniform(8, 48)
        t = ((rows // cell + cols // cell) % 2).astype(float)
    else:
        coarse = rng.random((int(rng.integers(3, 12)),) * 2)
        t = cv2.resize(coarse, (width, height), interpolation=cv2.INTER_CUBIC)
        t = (t - t.min()) / max(float(t.max() - t.min()), 1e-6)
    return colours[0] * (1 - t[..., None]) + colours[1] * t[..., None]


class FahRenderer:
    """Renders randomised ego and exo images of one tool (its own cell model)."""

    def __init__(self, tool: ToolSpec, scene: SceneConfig = SceneConfig(),
                 config: RenderConfig = RenderConfig()) -> None:
        self.tool, self.config = tool, config
        self.scene = build_scene(SceneConfig(**{**scene.__dict__, "tools": (tool.name,)}))
        self.physics = CellPhysics(self.scene)
        model = self.model = self.scene.model
        arm_root = model.body_rootid[model.body("hand").id]
        tool_root = model.body(tool.name).id
        roots = model.body_rootid[model.geom_bodyid]
        self.robot_geoms = np.flatnonzero(roots == arm_root)
        self.tool_geoms = np.flatnonzero(roots == tool_root)
        self.table_geoms = np.array([model.geom("table").id, model.geom("floor").id])
        model.geom_group[self.robot_geoms] = ROBOT_GROUP
        self._rgba = model.geom_rgba.copy()
        self._light = (model.light_pos.copy(), model.light_dir.copy(), model.light_diffuse.copy())
        camera = self.scene.config.camera
        self._cell = offscreen_renderer(model, camera.height, camera.width)
        size = config.image_size
        if size > model.vis.global_.offwidth or size > model.vis.global_.offheight:
            model.vis.global_.offwidth = model.vis.global_.offheight = max(size, camera.width)
        self._free = offscreen_renderer(model, size, size)
        self._held: dict[str, HeldPose] = {}

    def close(self) -> None:
        self._cell.close()
        self._free.close()

    # -- randomisation -----------------------------------------------------------------
    def _randomise_appearance(self, rng: np.random.Generator) -> None:
        m, c = self.model, self.config.clutter
        m.geom_rgba[:] = self._rgba
        for geom in self.tool_geoms:
            m.geom_rgba[geom, :3] = _hsv_jitter(self._rgba[geom, :3], rng, c)
        m.geom_rgba[self.table_geoms[0], :3] = rng.uniform(0.2, 0.9, 3)
        m.geom_rgba[self.table_geoms[1], :3] = rng.uniform(0.1, 0.8, 3)
        pos, direction, diffuse = self._light
        m.light_pos[:] = pos + np.array([rng.uniform(-0.6, 0.6), rng.uniform(-0.6, 0.6),
                                         rng.uniform(-0.8, 0.5)])
        towards = np.array([0.45, 0.0, 0.0]) - m.light_pos[0]
        m.light_dir[0] = towards / np.linalg.norm(towards)
        m.light_diffuse[:] = diffuse * rng.uniform(0.5, 1.5)
        m.light_castshadow[:] = rng.random() < 0.5
        m.vis.headlight.ambient[:] = rng.uniform(0.15, 0.5)
        m.vis.headlight.diffuse[:] = rng.uniform(0.1, 0.5)
        # Lights live in the world body: their rendered position (data.light_xpos) is
        # computed by mj_forward (mj_camlight), so refresh it or the previous image's light is drawn.
        mujoco.mj_forward(m, self.physics.data)

    def _distractors(self, rng: np.random.Generator, footprint_xy: np.ndarray) -> list[tuple]:
        c = self.config.clutter
        table_z = self.scene.config.table_top_z
        out = []
        for _ in range(int(rng.integers(0, c.max_distractors + 1))):
            kind = rng.choice([mujoco.mjtGeom.mjGEOM_BOX, mujoco.mjtGeom.mjGEOM_SPHERE,
                               mujoco.mjtGeom.mjGEOM_CYLINDER, mujoco.mjtGeom.mjGEOM_CAPSULE])
            size = rng.uniform(*c.distractor_size_range, 3)
            angle, distance = rng.uniform(0, 2 * np.pi), rng.uniform(*c.distractor_distance_range)
            xy = footprint_xy + distance * np.array([np.cos(angle), np.sin(angle)])
            lift = size[0] if kind == mujoco.mjtGeom.mjGEOM_SPHERE else size[2] if kind == mujoco.mjtGeom.mjGEOM_BOX else size[1]
            if kind == mujoco.mjtGeom.mjGEOM_CAPSULE:
                lift = size[0] + size[1]
            rotation = Rotation.from_euler("z", rng.uniform(0, 2 * np.pi)).as_matrix()
            rgba = np.append(rng.random(3), 1.0)
            out.append((int(kind), size, np.array([xy[0], xy[1], table_z + lift]), rotation, rgba))
        return out

    # -- rendering ---------------------------------------------------------------------
    def _render(self, camera, distractors, show_robot: bool, renderer: mujoco.Renderer,
                modes: tuple = ("rgb", "segmentation", "depth")) -> dict:
        """The requested images of the current state: ``rgb`` (H, W, 3) uint8,
        ``segmentation`` geom ids (H, W) (-1 = none, base + k = distractor k), ``depth``
        (H, W) m; and ``camera``, the :class:`GlCamera` used."""
        option = mujoco.MjvOption()
        option.geomgroup[ROBOT_GROUP] = int(show_robot)
        out: dict = {}
        for mode in modes:
            renderer.disable_segmentation_rendering()
            renderer.disable_depth_rendering()
            if mode == "segmentation":
                renderer.enable_segmentation_rendering()
            elif mode == "depth":
                renderer.enable_depth_rendering()
            renderer.update_scene(self.physics.data, camera, option)
            scene = renderer.scene
            for k, (kind, size, pos, rot, rgba) in enumerate(distractors):
                if scene.ngeom >= scene.maxgeom:
                    break
                geom = scene.geoms[scene.ngeom]
                mujoco.mjv_initGeom(geom, kind, size, pos, rot.reshape(-1), rgba.astype(np.float32))
                geom.objtype, geom.objid, geom.segid = mujoco.mjtObj.mjOBJ_UNKNOWN, DISTRACTOR_ID_BASE + k, scene.ngeom
                scene.ngeom += 1
            image = renderer.render().copy()
            if mode == "segmentation":
                image = np.where(image[..., 1] == mujoco.mjtObj.mjOBJ_GEOM, image[..., 0],
                                 np.where(image[..., 0] >= DISTRACTOR_ID_BASE, image[..., 0], -1))
            out[mode] = image
            out["camera"] = GlCamera.of(scene, renderer.width, renderer.height)
        renderer.disable_segmentation_rendering()
        renderer.disable_depth_rendering()
        return out

    def _free_camera(self, rng: np.random.Generator, centre: np.ndarray, elevation: tuple) -> mujoco.MjvCamera:
        v = self.config.view
        camera = mujoco.MjvCamera()
        camera.type = mujoco.mjtCamera.mjCAMERA_FREE
        camera.lookat[:] = centre + rng.uniform(-v.lookat_jitter_m, v.lookat_jitter_m, 3)
        camera.distance = rng.uniform(*v.distance_range)
        camera.azimuth = rng.uniform(0.0, 360.0)
        camera.elevation = rng.uniform(*elevation)
        return camera

    def _tool_centre(self) -> np.ndarray:
        return self.physics.data.geom_xpos[self.tool_geoms].mean(axis=0)

    def _texture(self, rgb: np.ndarray, ids: np.ndarray, rng: np.random.Generator) -> np.ndarray:
        c = self.config.clutter
        out = rgb.astype(np.float32) / 255.0
        shading = out.mean(axis=2, keepdims=True)
        if rng.random() < c.texture_probability:
            background = np.isin(ids, self.table_geoms) | (ids == -1)
            texture = procedural_texture(ids.shape, rng)
            lit = texture * np.clip(shading / max(float(shading[background].mean()), 1e-3) * 0.6, 0, 1.5) \
                if background.any() else texture
            out[background] = np.clip(lit[background], 0, 1)
        if rng.random() < c.tool_pattern_probability:
            tool = np.isin(ids, self.tool_geoms)
            pattern = procedural_texture(ids.shape, rng).mean(axis=2, keepdims=True)
            strength = rng.uniform(0.0, c.tool_pattern_strength)
            out = np.where(tool[..., None], out * (1 - strength * pattern), out)
        return np.clip(np.round(out * 255.0), 0, 255).astype(np.uint8)

    def _crop(self, rgb, ids, mask, rng) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Square crop of a cell frame around the tool, resized to image_size; returns
        (rgb, ids, the 2x3 affine map from frame pixels to crop pixels)."""
        rows, cols = np.nonzero(mask)
        height, width = mask.shape
        side = max(np.ptp(rows) + 1, np.ptp(cols) + 1) * rng.uniform(*self.config.view.crop_margin_range)
        side = float(min(side, height, width))
        centre = np.array([(cols.min() + cols.max()) / 2, (rows.min() + rows.max()) / 2])
        centre += rng.uniform(-0.1, 0.1, 2) * side
        x0 = float(np.clip(centre[0] - side / 2, 0, width - side))
        y0 = float(np.clip(centre[1] - side / 2, 0, height - side))
        size = self.config.image_size
        scale = size / side
        affine = np.array([[scale, 0, -x0 * scale + (scale - 1) / 2], [0, scale, -y0 * scale + (scale - 1) / 2]])
        out_rgb = cv2.warpAffine(rgb, affine, (size, size), flags=cv2.INTER_LINEAR, borderMode=cv2.BORDER_REPLICATE)
        out_ids = cv2.warpAffine(ids.astype(np.float32), affine, (size, size), flags=cv2.INTER_NEAREST,
                                 borderMode=cv2.BORDER_REPLICATE).astype(np.int64)
        return out_rgb, out_ids, affine

    def _prompt(self, mask: np.ndarray) -> tuple[float, float]:
        eroded = cv2.erode(mask.astype(np.uint8), np.ones((5, 5), np.uint8)).astype(bool)
        use = eroded if eroded.any() else mask
        rows, cols = np.nonzero(use)
        nearest = np.argmin((rows - rows.mean()) ** 2 + (cols - cols.mean()) ** 2)
        return float(cols[nearest]), float(rows[nearest])

    def _ego_pose(self, rng: np.random.Generator) -> np.ndarray:
        c = self.config
        pose = np.eye(4)
        pose[:3, :3] = Rotation.from_euler("z", rng.uniform(-np.pi, np.pi)).as_matrix()
        pose[:3, 3] = [rng.uniform(*c.ego_x_range), rng.uniform(*c.ego_y_range), self.scene.config.table_top_z]
        return pose @ self.tool.rest_pose

    def ego(self, rng: np.random.Generator, task: str | None = None) -> RenderedImage:
        """The tool alone on the table; with ``task``, its contact keypoints projected."""
        c = self.config
        self.physics.set_arm(c.exo_arm)
        self.physics.set_tool_pose(self.tool.name, self._ego_pose(rng))
        self._randomise_appearance(rng)
        pose = self.physics.tool_pose(self.tool.name)
        distractors = self._distractors(rng, pose[:2, 3])
        min_pixels = c.min_tool_fraction * c.image_size ** 2
        best = None
        for _ in range(c.max_view_tries):
            cell_view = rng.random() < c.view.cell_view_fraction
            if cell_view:
                r = self._render(CAMERA_NAME, distractors, False, self._cell)
                rgb, ids, depth, gl = r["rgb"], r["segmentation"], r["depth"], r["camera"]
                mask = np.isin(ids, self.tool_geoms)
                if not mask.any():
                    continue
                rgb = self._texture(rgb, ids, rng)
                rgb, ids, affine = self._crop(rgb, ids, mask, rng)
            else:
                camera = self._free_camera(rng, self._tool_centre(), c.view.ego_elevation_deg)
                r = self._render(camera, distractors, False, self._free)
                rgb, ids, depth, gl = r["rgb"], r["segmentation"], r["depth"], r["camera"]
                rgb = self._texture(rgb, ids, rng)
                affine = np.array([[1.0, 0, 0], [0, 1.0, 0]])
            mask = np.isin(ids, self.tool_geoms)
            candidate = (int(mask.sum()), rgb, ids, depth, gl, affine, "cell" if cell_view else "free")
            if best is None or candidate[0] > best[0]:
                best = candidate
            if candidate[0] >= min_pixels:
                break
        if best is None or best[0] == 0:
            raise RuntimeError(f"{self.tool.name}: no viewpoint of {c.max_view_tries} sees the tool")
        pixels, rgb, ids, depth, gl, affine, view = best
        mask = np.isin(ids, self.tool_geoms)
        keypoints, visible = None, ()
        if task is not None:
            world = (pose[:3, :3] @ self.tool.tasks[task].contacts.T).T + pose[:3, 3]
            uv, z = gl.project(world)
            visible = tuple(self._visible(uv, z, depth))
            keypoints = uv @ affine[:, :2].T + affine[:, 2]
        return RenderedImage(rgb, self._prompt(mask), view, pixels, pose, keypoints, visible)

    @staticmethod
    def _visible(uv: np.ndarray, z: np.ndarray, depth: np.ndarray) -> list[bool]:
        height, width = depth.shape
        out = []
        for (u, v), zz in zip(uv, z):
            col, row = int(round(u)), int(round(v))
            inside = zz > 0 and 0 <= col < width and 0 <= row < height
            out.append(bool(inside and abs(float(depth[row, col]) - zz) <= VISIBLE_DEPTH_TOLERANCE_M))
        return out

    def held(self, task: str, closed_units) -> HeldPose:
        """The task's held hand pose (computed once per task)."""
        if task not in self._held:
            self.physics.set_arm(self.config.exo_arm)
            self._held[task] = held_pose(self.physics, self.tool, task, closed_units)
        return self._held[task]

    def exo(self, rng: np.random.Generator, task: str, closed_units) -> RenderedImage:
        """The hand holding the tool in ``task``'s working grasp, the hand partly hiding it."""
        c = self.config
        pose_of_hand = self.held(task, closed_units)
        arm = np.asarray(c.exo_arm) + rng.uniform(-1, 1, 6) * np.asarray(c.exo_joint_jitter)
        self.physics.set_arm(arm)
        set_joint_angles(self.physics, pose_of_hand.joint_angles)
        pose = place_tool_in_hand(self.physics, self.tool.name, pose_of_hand.tool_in_flange)
        self._randomise_appearance(rng)
        distractors = self._distractors(rng, pose[:2, 3])
        low, high = c.occluded_range
        min_pixels = c.min_tool_fraction * c.image_size ** 2
        best, best_gap = None, np.inf
        for _ in range(c.max_view_tries):
            camera = self._free_camera(rng, self._tool_centre(), c.view.exo_elevation_deg)
            ids = self._render(camera, distractors, True, self._free, ("segmentation",))["segmentation"]
            alone = self._render(camera, distractors, False, self._free, ("segmentation",))["segmentation"]
            shown = int(np.isin(ids, self.tool_geoms).sum())
            whole = int(np.isin(alone, self.tool_geoms).sum())
            occluded = 1.0 - shown / whole if whole else 1.0
            gap = max(low - occluded, occluded - high, 0.0) + (shown < min_pixels)
            if gap < best_gap:
                best, best_gap = (camera, ids, shown, occluded), gap
            if gap == 0.0:
                break
        camera, ids, shown, occluded = best
        rgb = self._render(camera, distractors, True, self._free, ("rgb",))["rgb"]
        mask = np.isin(ids, self.tool_geoms)
        prompt = self._prompt(mask) if mask.any() else ((c.image_size - 1) / 2,) * 2
        return RenderedImage(self._texture(rgb, ids, rng), prompt, "free", shown, pose, occluded=occluded)
