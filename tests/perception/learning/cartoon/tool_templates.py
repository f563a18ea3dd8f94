"""Tools assembled from parts, in a canonical tool frame, with the contact points of each task.

Canonical frame: x right, y down, the tool spans roughly [-1, 1] on its long axis.
Every part has a *kind* that fixes its appearance family (texture and colour range),
so that "the trigger" looks like a trigger on every instance while its exact colour,
texture scale and the pose of the whole tool vary.
"""
from __future__ import annotations

from dataclasses import dataclass

@dataclass(frozen=True)
class Part:
    """One rigid part: a rectangle or ellipse centred at ``center`` with full ``size`` (canonical units),
    rotated by ``angle_deg`` about its centre. ``kind`` is one of :data:`PART_KINDS`."""

    kind: str
    shape: str
    center: tuple[float, float]
    size: tuple[float, float]
    angle_deg: float = 0.0


@dataclass(frozen=True)
class ToolTemplate:
    """A tool category: its parts (drawn in order) and, per affordance, the three contact points
    (functional finger, little finger, wrist) in canonical coordinates."""

    name: str
    parts: tuple[Part, ...]
    contacts: dict[str, tuple[tuple[float, float], tuple[float, float], tuple[float, float]]]

    @property
    def prompt_part(self) -> Part:
        """The largest part: its centre is the LabelMe point (the SAM prompt of FAH)."""
        return max(self.parts, key=lambda p: p.size[0] * p.size[1])


PART_KINDS = ("handle", "body", "head", "trigger", "button", "blade")

TEMPLATES: dict[str, ToolTemplate] = {
    "drill": ToolTemplate(
        "drill",
        (Part("handle", "rect", (-0.25, 0.32), (0.36, 0.95), 10.0),
         Part("body", "rect", (0.0, -0.35), (1.6, 0.46)),
         Part("head", "rect", (0.95, -0.35), (0.3, 0.26)),
         Part("trigger", "rect", (0.02, 0.0), (0.16, 0.24), 10.0)),
        {"press": ((0.02, 0.0), (-0.32, 0.65), (-0.5, -0.2)),
         "hold": ((-0.2, 0.3), (-0.3, 0.72), (-0.72, -0.3))}),
    "flashlight": ToolTemplate(
        "flashlight",
        (Part("body", "rect", (0.0, 0.0), (1.8, 0.4)),
         Part("head", "rect", (0.98, 0.0), (0.28, 0.56)),
         Part("button", "ellipse", (-0.05, -0.14), (0.24, 0.13))),
        {"click": ((-0.05, -0.14), (-0.7, 0.08), (-0.92, 0.0)),
         "hold": ((0.45, 0.12), (-0.15, 0.15), (-0.4, 0.05))}),
    "spraybottle": ToolTemplate(
        "spraybottle",
        (Part("body", "rect", (0.0, 0.3), (0.75, 1.1)),
         Part("handle", "rect", (0.0, -0.34), (0.3, 0.2)),
         Part("head", "rect", (0.05, -0.55), (0.6, 0.26)),
         Part("trigger", "rect", (0.38, -0.36), (0.13, 0.28), -15.0)),
        {"press": ((0.38, -0.36), (0.05, -0.2), (-0.2, 0.1)),
         "hold": ((0.2, 0.5), (-0.2, 0.65), (-0.25, 0.2))}),
    "hammer": ToolTemplate(
        "hammer",
        (Part("handle", "rect", (0.0, 0.2), (0.22, 1.55)),
         Part("head", "rect", (0.0, -0.68), (0.95, 0.3))),
        {"hold": ((0.0, 0.25), (0.0, 0.72), (0.0, 0.92))}),
    "knife": ToolTemplate(
        "knife",
        (Part("handle", "rect", (-0.6, 0.0), (0.75, 0.26)),
         Part("blade", "ellipse", (0.35, -0.02), (1.25, 0.3))),
        {"hold": ((-0.32, -0.04), (-0.78, 0.02), (-0.95, 0.0))}),
    "kettle": ToolTemplate(
        "kettle",
        (Part("body", "ellipse", (0.0, 0.15), (1.25, 1.05)),
         Part("head", "rect", (0.72, -0.02), (0.4, 0.13), -30.0),
         Part("handle", "rect", (-0.05, -0.55), (0.85, 0.15)),
         Part("button", "ellipse", (-0.05, -0.38), (0.3, 0.12))),
        {"grip": ((-0.05, -0.55), (0.28, -0.55), (-0.4, -0.52))}),
}

DEFAULT_PAIRS: tuple[str, ...] = (
    "press_drill", "click_flashlight", "press_spraybottle", "hold_hammer", "hold_knife", "grip_kettle",
    "hold_drill", "hold_flashlight", "hold_spraybottle",
)
"""FAH-like tasks. The last three give drill, flashlight and spraybottle a second affordance
so that the image-level label of an exo image is decided by where the hand is, not by which
tool it shows — otherwise the CAM (and with it f_op) has no reason to look at the contact."""

def template_for(affordance: str, tool: str) -> ToolTemplate:
    """The template of ``tool``; raises ``KeyError`` naming what exists when the pair is unknown."""
    if tool not in TEMPLATES:
        raise KeyError(f"no synthetic template for tool {tool!r}; known: {sorted(TEMPLATES)}")
    template = TEMPLATES[tool]
    if affordance not in template.contacts:
        raise KeyError(f"tool {tool!r} has no contact points for affordance {affordance!r}; "
                       f"known: {sorted(template.contacts)}")
    return template
