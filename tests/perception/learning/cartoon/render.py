"""Rasterising one synthetic scene: background, lighting, a posed tool with textured parts, optionally a hand.

Everything random is drawn from the ``numpy.random.Generator`` passed in, so a scene is
a pure function of (template, config, split, generator state).
"""
from __future__ import annotations

from dataclasses import dataclass

import cv2
import numpy as np

from .tool_templates import Part, ToolTemplate

# Hue centre (degrees) of each part kind's colour family; the drawn hue varies around it.
PART_HUES: dict[str, float] = {
    "handle": 220.0, "body": 40.0, "head": 280.0, "trigger": 0.0, "button": 130.0, "blade": 190.0,
}
PART_TEXTURES: dict[str, str] = {
    "handle": "stripes", "body": "gradient", "head": "noise", "trigger": "dots", "button": "dots",
    "blade": "gradient",
}
SPLITS = ("train", "test")


@dataclass(frozen=True)
class SceneConfig:
    """Appearance ranges of a scene.

    size: image side in pixels (square images).
    scale_range: tool half-length as a fraction of the image side.
    rotation_deg: the tool is rotated uniformly in ±rotation_deg.
    shift_frac: tool centre offset from the image centre, as a fraction of the side.
    hue_spread_deg: a part's hue lies within ± this of its family's centre.
    hue_bin_deg: hue offsets and rotations are split into bins of this width; the train
        split draws from even bins, the test split from odd ones (unseen colours and poses).
    gain_range: global lighting gain; light_slope: max brightness change across the image.
    noise_std: per-pixel sensor noise (0..255 units).
    """

    size: int = 224
    scale_range: tuple[float, float] = (0.28, 0.38)
    rotation_deg: float = 40.0
    shift_frac: float = 0.08
    hue_spread_deg: float = 24.0
    hue_bin_deg: float = 6.0
    gain_range: tuple[float, float] = (0.75, 1.15)
    light_slope: float = 0.35
    noise_std: float = 3.0


@dataclass
class Scene:
    """A rendered scene: RGB uint8 image, tool mask, contact points and prompt point in pixels (x, y)."""

    rgb: np.ndarray
    tool_mask: np.ndarray
    contacts_xy: np.ndarray
    prompt_xy: np.ndarray


def _binned_uniform(rng: np.random.Generator, half_range: float, bin_width: float, split: str) -> float:
    """A value in [-half_range, half_range] from the split's bins (even bins: train, odd: test)."""
    if split not in SPLITS:
        raise ValueError(f"split must be one of {SPLITS}, got {split!r}")
    n_bins = max(2, int(round(2 * half_range / bin_width)))
    bins = np.arange(0 if split == "train" else 1, n_bins, 2)
    index = rng.choice(bins)
    width = 2 * half_range / n_bins
    return float(-half_range + (index + rng.uniform()) * width)


def _hsv_to_rgb(hue_deg: float, sat: float, val: float) -> np.ndarray:
    hsv = np.array([[[hue_deg % 360.0 / 2.0, sat * 255.0, val * 255.0]]], dtype=np.float32)
    return cv2.cvtColor(hsv.astype(np.uint8), cv2.COLOR_HSV2RGB)[0, 0].astype(np.float32)


def _part_polygon(part: Part) -> np.ndarray:
    """Vertices (canonical units) of a part outline."""
    w, h = part.size[0] / 2, part.size[1] / 2
    if part.shape == "rect":
        local = np.array([[-w, -h], [w, -h], [w, h], [-w, h]])
    else:
        t = np.linspace(0, 2 * np.pi, 32, endpoint=False)
        local = np.stack([w * np.cos(t), h * np.sin(t)], axis=1)
    a = np.deg2rad(part.angle_deg)
    rot = np.array([[np.cos(a), -np.sin(a)], [np.sin(a), np.cos(a)]])
    return local @ rot.T + np.asarray(part.center)


def _texture(kind: str, u: np.ndarray, v: np.ndarray, rng: np.random.Generator) -> np.ndarray:
    """A texture field in [0, 1] over canonical coordinates (u, v)."""
    if kind == "stripes":
        freq = rng.uniform(14, 22)
        return 0.5 + 0.5 * np.sin(freq * v + rng.uniform(0, 2 * np.pi))
    if kind == "dots":
        freq = rng.uniform(30, 40)
        return (np.sin(freq * u) * np.sin(freq * v) > 0.2).astype(np.float32)
    if kind == "noise":
        field = rng.uniform(size=(u.shape[0] // 4 + 1, u.shape[1] // 4 + 1)).astype(np.float32)
        return cv2.resize(field, (u.shape[1], u.shape[0]), interpolation=cv2.INTER_LINEAR)
    direction = rng.uniform(0, 2 * np.pi)
    ramp = np.cos(direction) * u + np.sin(direction) * v
    return np.clip(0.5 + 0.5 * ramp, 0, 1)


def _background(size: int, rng: np.random.Generator) -> np.ndarray:
    c0 = _hsv_to_rgb(rng.uniform(0, 360), rng.uniform(0.0, 0.35), rng.uniform(0.35, 0.9))
    c1 = _hsv_to_rgb(rng.uniform(0, 360), rng.uniform(0.0, 0.35), rng.uniform(0.35, 0.9))
    ramp = np.linspace(0, 1, size, dtype=np.float32)[:, None, None]
    image = c0 * (1 - ramp) + c1 * ramp
    blotches = cv2.resize(rng.normal(0, 12, (8, 8)).astype(np.float32), (size, size))
    return np.broadcast_to(image, (size, size, 3)) + blotches[..., None]


class ScenePainter:
    """Draws tools (and hands) of :class:`ToolTemplate` s with :class:`SceneConfig` appearance ranges."""

    def __init__(self, config: SceneConfig = SceneConfig()) -> None:
        self.config = config
        grid = np.arange(config.size, dtype=np.float32)
        self._xs, self._ys = np.meshgrid(grid, grid)

    def _pose(self, rng: np.random.Generator, split: str) -> tuple[np.ndarray, np.ndarray]:
        """Similarity transform canonical → pixels as (2×2 matrix A, offset t): p = A c + t."""
        c = self.config
        angle = np.deg2rad(_binned_uniform(rng, c.rotation_deg, c.hue_bin_deg, split))
        scale = rng.uniform(*c.scale_range) * c.size
        a = scale * np.array([[np.cos(angle), -np.sin(angle)], [np.sin(angle), np.cos(angle)]])
        t = c.size / 2 + rng.uniform(-c.shift_frac, c.shift_frac, 2) * c.size
        return a, t

    def paint(self, template: ToolTemplate, affordance: str, split: str, rng: np.random.Generator,
              with_hand: bool) -> Scene:
        """Render one scene of ``template``; ``with_hand`` adds a hand contacting the task's contact points."""
        c = self.config
        a, t = self._pose(rng, split)
        inv = np.linalg.inv(a)
        px = np.stack([self._xs - t[0], self._ys - t[1]], axis=-1)
        canon = px @ inv.T
        u, v = canon[..., 0], canon[..., 1]
        image = _background(c.size, rng)
        tool_mask = np.zeros((c.size, c.size), dtype=bool)
        for part in template.parts:
            mask = np.zeros((c.size, c.size), dtype=np.uint8)
            polygon = _part_polygon(part) @ a.T + t
            cv2.fillPoly(mask, [np.round(polygon).astype(np.int32)], 1)
            hue = PART_HUES[part.kind] + _binned_uniform(rng, c.hue_spread_deg, c.hue_bin_deg, split)
            colour = _hsv_to_rgb(hue, rng.uniform(0.55, 0.95), rng.uniform(0.45, 0.95))
            texture = _texture(PART_TEXTURES[part.kind], u, v, rng)
            shaded = colour * (0.65 + 0.35 * texture[..., None])
            image = np.where(mask[..., None] > 0, shaded, image)
            tool_mask |= mask > 0
        contacts = np.asarray(template.contacts[affordance], dtype=np.float64) @ a.T + t
        if with_hand:
            image = self._hand(image, contacts, np.linalg.norm(a[:, 0]), rng)
        gain = rng.uniform(*c.gain_range)
        slope = rng.uniform(-c.light_slope, c.light_slope, 2)
        light = gain * (1 + slope[0] * (self._xs / c.size - 0.5) + slope[1] * (self._ys / c.size - 0.5))
        image = image * light[..., None] + rng.normal(0, c.noise_std, image.shape)
        prompt = np.asarray(template.prompt_part.center, dtype=np.float64) @ a.T + t
        return Scene(np.clip(image, 0, 255).astype(np.uint8), tool_mask, contacts, prompt)

    def _hand(self, image: np.ndarray, contacts: np.ndarray, scale: float,
              rng: np.random.Generator) -> np.ndarray:
        """A skin-coloured palm near the wrist point with fingers ending on the finger contact points."""
        skin = _hsv_to_rgb(rng.uniform(10, 30), rng.uniform(0.3, 0.6), rng.uniform(0.55, 0.95))
        functional, little, wrist = contacts
        away = wrist - contacts.mean(axis=0)
        away = away / (np.linalg.norm(away) + 1e-9)
        palm = wrist + away * 0.15 * scale
        mask = np.zeros(image.shape[:2], dtype=np.uint8)
        width = max(2, int(round(0.11 * scale)))
        fingers = [functional, little] + [functional + f * (little - functional) for f in (0.35, 0.7)]
        for tip in fingers:
            cv2.line(mask, tuple(np.round(palm).astype(int)), tuple(np.round(tip).astype(int)), 1, width)
            cv2.circle(mask, tuple(np.round(tip).astype(int)), width // 2, 1, -1)
        cv2.circle(mask, tuple(np.round(palm).astype(int)), int(0.22 * scale), 1, -1)
        shade = skin * rng.uniform(0.85, 1.0)
        return np.where(mask[..., None] > 0, shade, image)
