"""An Inspire RH56-like hand authored as MuJoCo bodies on the flange, and its unit mapping.

Geometry (hand base frame = ``tool0 @ hand_mount``; fingers along +z, palm facing -y):
a 85 × 40 × 110 mm palm on a 20 mm adapter; four two-phalanx fingers (index at +x,
little at -x, 70 mm between their tips) and a two-phalanx thumb on a rotation joint.
The open-pose fingertip sites sit exactly on the calibrated hand triangle
(``config/cell_calibration.yaml``: index tip, little tip; thumb tip for ``click``), so
the simulated hand and KGT agree. Each finger's distal joint follows its proximal one
through an equality constraint (the real hand's linkage); one position actuator per
Inspire actuator, in the real register order.

Units: the real hand takes 0..1000 per actuator (1000 open, 0 closed);
:func:`units_to_angles` maps them to proximal joint angles (rad), :func:`angles_to_units`
back.
"""
from __future__ import annotations

from dataclasses import dataclass
from typing import Mapping, Sequence

import mujoco
import numpy as np
from mka_msgs_py.calibration import CellCalibration
from mka_msgs_py.contract import HAND_ACTUATORS, HAND_OPEN

from .spec_tools import quat_wxyz

FINGERS = ("little", "ring", "middle", "index")
# Collision bit of the hand's geoms: they touch the tools and the table (bit 1) but never
# each other (the real hand's linkages keep its fingers and thumb apart; a simulated
# self-contact would stop a finger that the real hand moves freely).
HAND_CONTYPE = 2
TIP_SITES = {"little": "pinky_tip", "ring": "ring_tip", "middle": "middle_tip",
             "index": "index_tip", "thumb": "thumb_tip"}


@dataclass(frozen=True)
class HandGeometry:
    """Dimensions (metres), joint ranges (rad) and servo gains of the simulated hand.

    finger_x: knuckle x of little, ring, middle, index (index/little tips follow the
    calibration); knuckle_y/knuckle_z: knuckle position; proximal_fraction: share of the
    knuckle-to-tip length in the proximal phalanx; finger_radius: phalanx capsule radius;
    finger_close: proximal angle at 0 units; coupling: distal/proximal angle ratio;
    thumb_base: thumb rotation joint position; thumb_close/thumb_rotation_range: bend and
    rotation at 0 units; kp (N·m/rad) and force_limit (N·m) of the finger servos;
    phalanx_mass/palm_mass: kg.
    """

    palm_half: tuple = (0.0425, 0.02, 0.055)
    palm_center_z: float = 0.075
    adapter_radius: float = 0.035
    adapter_length: float = 0.02
    finger_x: tuple = (-0.035, -0.0117, 0.0117, 0.035)
    knuckle_y: float = -0.01
    knuckle_z: float = 0.13
    proximal_fraction: float = 0.55
    finger_radius: float = 0.008
    finger_close: float = 1.5
    coupling: float = 1.0
    thumb_base: tuple = (0.03, -0.025, 0.05)
    thumb_close: float = 0.8
    thumb_rotation_range: float = 1.2
    kp: float = 4.0
    kv: float = 0.05
    force_limit: float = 1.5
    phalanx_mass: float = 0.02
    palm_mass: float = 0.35
    friction: float = 1.2


def units_to_angles(units: Mapping[str, float] | Sequence[float],
                    geometry: HandGeometry = HandGeometry()) -> np.ndarray:
    """Inspire units (``HAND_ACTUATORS`` order or a name mapping) -> actuator targets (rad)."""
    if isinstance(units, Mapping):
        unknown = set(units) - set(HAND_ACTUATORS)
        if unknown:
            raise ValueError(f"unknown hand actuators {sorted(unknown)}; expected {HAND_ACTUATORS}")
        values = np.array([units.get(name, HAND_OPEN) for name in HAND_ACTUATORS], dtype=float)
    else:
        values = np.asarray(units, dtype=float)
    if values.shape != (len(HAND_ACTUATORS),) or np.any((values < 0) | (values > HAND_OPEN)):
        raise ValueError(f"hand command needs {len(HAND_ACTUATORS)} values in 0..{HAND_OPEN}, "
                         f"got {values.tolist()}")
    return (1.0 - values / HAND_OPEN) * full_close_angles(geometry)


def finger_geoms(finger: str) -> tuple[str, str]:
    """The phalanx geoms of ``finger`` (``index``, ``thumb``, ...)."""
    if finger not in TIP_SITES:
        raise ValueError(f"unknown finger {finger!r}; fingers: {sorted(TIP_SITES)}")
    return f"{finger}_proximal_geom", f"{finger}_distal_geom"


ACTUATOR_FINGERS = {"little": "little", "ring": "ring", "middle": "middle", "index": "index",
                    "thumb_bend": "thumb", "thumb_rotation": "thumb"}
"""The finger each Inspire actuator moves (both thumb actuators move the thumb)."""


def full_close_angles(geometry: HandGeometry = HandGeometry()) -> np.ndarray:
    """Actuator joint angles at 0 units (fully closed), rad, ``HAND_ACTUATORS`` order."""
    return np.array([geometry.finger_close] * 4 + [geometry.thumb_close,
                                                   geometry.thumb_rotation_range])


def angles_to_units(angles: Sequence[float], geometry: HandGeometry = HandGeometry()) -> np.ndarray:
    """Actuator joint angles (rad, ``HAND_ACTUATORS`` order) -> Inspire units (0..1000,
    1000 open), the inverse of :func:`units_to_angles`, clipped to 0..1000."""
    closed = np.asarray(angles, dtype=float) / full_close_angles(geometry)
    return np.clip(HAND_OPEN * (1.0 - closed), 0.0, HAND_OPEN)


def _add_phalanges(spec: mujoco.MjSpec, root: mujoco.MjsBody, name: str, tip: np.ndarray,
                   axis: np.ndarray, close: float, g: HandGeometry, rgba: list) -> None:
    """Two capsule phalanges from ``root``'s origin to ``tip`` (in ``root``), hinged on ``axis``."""
    length = float(np.linalg.norm(tip))
    direction = tip / length
    proximal_length = length * g.proximal_fraction
    distal_length = length - proximal_length
    friction = [g.friction, 0.02, 0.001]
    proximal = root.add_body(name=f"{name}_proximal")
    proximal.add_joint(name=f"{name}_proximal_joint", type=mujoco.mjtJoint.mjJNT_HINGE, axis=axis,
                       range=[0.0, close], limited=mujoco.mjtLimited.mjLIMITED_TRUE,
                       damping=0.02, armature=0.001)
    proximal.add_geom(name=f"{name}_proximal_geom", type=mujoco.mjtGeom.mjGEOM_CAPSULE,
                      fromto=[0, 0, 0, *(direction * proximal_length)], size=[g.finger_radius, 0, 0],
                      mass=g.phalanx_mass, rgba=rgba, friction=friction, condim=4)
    distal = proximal.add_body(name=f"{name}_distal", pos=direction * proximal_length)
    distal.add_joint(name=f"{name}_distal_joint", type=mujoco.mjtJoint.mjJNT_HINGE, axis=axis,
                     range=[0.0, close * g.coupling], limited=mujoco.mjtLimited.mjLIMITED_TRUE,
                     damping=0.02, armature=0.001)
    distal.add_geom(name=f"{name}_distal_geom", type=mujoco.mjtGeom.mjGEOM_CAPSULE,
                    fromto=[0, 0, 0, *(direction * distal_length)], size=[g.finger_radius, 0, 0],
                    mass=g.phalanx_mass, rgba=rgba, friction=friction, condim=4)
    distal.add_site(name=TIP_SITES[name], pos=direction * distal_length, size=[0.004, 0, 0])
    coupling = spec.add_equality(type=mujoco.mjtEq.mjEQ_JOINT, name1=f"{name}_distal_joint",
                                 name2=f"{name}_proximal_joint")
    coupling.data[:5] = [0.0, g.coupling, 0.0, 0.0, 0.0]
    coupling.solref = [0.005, 1.0]


def _add_servo(spec: mujoco.MjSpec, actuator: str, joint: str, upper: float,
               g: HandGeometry) -> None:
    servo = spec.add_actuator(name=f"hand_{actuator}", target=joint,
                              trntype=mujoco.mjtTrn.mjTRN_JOINT)
    servo.set_to_position(kp=g.kp, kv=g.kv)
    servo.ctrlrange = [0.0, upper]
    servo.ctrllimited = mujoco.mjtLimited.mjLIMITED_TRUE
    servo.forcerange = [-g.force_limit, g.force_limit]
    servo.forcelimited = mujoco.mjtLimited.mjLIMITED_TRUE


def hand_geoms(spec: mujoco.MjSpec) -> list:
    """The geoms of the hand: adapter, palm, phalanges and the thumb base."""
    return [g for g in spec.geoms
            if g.name.startswith("hand_") or g.name.endswith(("_proximal_geom", "_distal_geom"))
            or g.name == "thumb_base_geom"]


def add_hand(spec: mujoco.MjSpec, flange: mujoco.MjsBody, calibration: CellCalibration,
             g: HandGeometry = HandGeometry()) -> list[str]:
    """Attach the hand to ``flange`` at the calibrated mount; returns actuator names."""
    mount = calibration.flange_from_hand
    hand = flange.add_body(name="hand", pos=mount[:3, 3], quat=quat_wxyz(mount[:3, :3]))
    hand.gravcomp = 1.0
    skin, dark = [0.85, 0.85, 0.88, 1.0], [0.2, 0.2, 0.22, 1.0]
    hand.add_geom(name="hand_adapter", type=mujoco.mjtGeom.mjGEOM_CYLINDER,
                  pos=[0, 0, g.adapter_length / 2], size=[g.adapter_radius, g.adapter_length / 2, 0],
                  rgba=dark, mass=0.1)
    hand.add_geom(name="hand_palm", type=mujoco.mjtGeom.mjGEOM_BOX, pos=[0, 0, g.palm_center_z],
                  size=list(g.palm_half), rgba=skin, mass=g.palm_mass, friction=[g.friction, 0.02, 0.001],
                  condim=4)
    hand_from_flange = np.linalg.inv(mount)
    index_tip = hand_from_flange[:3, :3] @ calibration.triangle("index").functional + hand_from_flange[:3, 3]
    little_tip = hand_from_flange[:3, :3] @ calibration.triangle("index").little + hand_from_flange[:3, 3]
    for finger, x in zip(FINGERS, g.finger_x):
        knuckle = np.array([x, g.knuckle_y, g.knuckle_z])
        reference = {"index": index_tip, "little": little_tip}.get(finger)
        tip_height = np.array([0.0, (index_tip[1] + little_tip[1]) / 2, (index_tip[2] + little_tip[2]) / 2])
        target = reference if reference is not None else np.array([x, tip_height[1], tip_height[2]])
        root = hand.add_body(name=f"{finger}_base", pos=knuckle)
        root.gravcomp = 1.0
        _add_phalanges(spec, root, finger, target - knuckle, np.array([1.0, 0.0, 0.0]),
                       g.finger_close, g, skin)
    thumb_tip = hand_from_flange[:3, :3] @ calibration.triangle("thumb").functional + hand_from_flange[:3, 3]
    base = np.asarray(g.thumb_base, dtype=float)
    thumb = hand.add_body(name="thumb_base", pos=base)
    thumb.add_joint(name="thumb_rotation_joint", type=mujoco.mjtJoint.mjJNT_HINGE, axis=[0, 0, -1],
                    range=[0.0, g.thumb_rotation_range], limited=mujoco.mjtLimited.mjLIMITED_TRUE,
                    damping=0.02, armature=0.001)
    thumb.add_geom(name="thumb_base_geom", type=mujoco.mjtGeom.mjGEOM_SPHERE, size=[0.012, 0, 0],
                   rgba=dark, mass=g.phalanx_mass)
    reach = thumb_tip - base
    bend_axis = np.cross(reach, [-1.0, 0.0, 0.0])
    _add_phalanges(spec, thumb, "thumb", reach, bend_axis / np.linalg.norm(bend_axis),
                   g.thumb_close, g, skin)
    for body in (b for b in spec.bodies if b.name.endswith(("_proximal", "_distal", "_base"))):
        body.gravcomp = 1.0
    for geom in hand_geoms(spec):
        geom.contype, geom.conaffinity = HAND_CONTYPE, 1
    joints = {name: f"{name}_proximal_joint" for name in FINGERS}
    joints.update(thumb_bend="thumb_proximal_joint", thumb_rotation="thumb_rotation_joint")
    upper = units_to_angles([0] * len(HAND_ACTUATORS), g)
    for actuator, top in zip(HAND_ACTUATORS, upper):
        _add_servo(spec, actuator, joints[actuator], float(top), g)
    return [f"hand_{a}" for a in HAND_ACTUATORS]
