"""``mka-sim-calibrate``: measure the contact calibration of the simulated hand.

For every simulated task, the tool is placed at the reference pose, the arm takes the
task's ``calibration_grasp`` (tool0 in the tool frame, ``assets/tools.yaml``) through the
same approach, grasp sequence and closed gesture a trial uses, lifts the tool and holds
it; then the contacts are read off the physics:

- functional: force-weighted mean of the functional finger's contacts on the functional
  part's geom, moved onto that geom's surface;
- little: the same for the little finger on the grasp part (or, when it touches another
  part of the tool, that part; when it touches none, the surface point nearest its tip,
  reported with force 0);
- wrist: the point of the grasp part's surface nearest to the hand's wrist keypoint.

``contact_offsets.<grasp type>.<role>`` = contact minus the hand keypoint of that role
(``hand_triangles.<finger>``), in tool0 (m), averaged over the tasks of the grasp type;
the file is written in the schema KGT reads as a contact-calibration overlay. The same
contacts in the tool frame are printed per task: they are the tasks' ground-truth
contact keypoints (``contacts`` in tools.yaml).

    mka-sim-calibrate --output config/sim_contact_calibration.yaml
"""
from __future__ import annotations

import argparse
import sys
from dataclasses import dataclass, replace
from pathlib import Path
from typing import Sequence

import numpy as np
import yaml
from scipy.spatial.transform import Rotation
from mka_msgs_py.poses import invert, transform_points

from mka_grasp.triangle import triangle_frame
from mka_grasp.wrist_target import wrist_targets
from mka_ur5_inspire.arm.ik import IkError
from mka_ur5_inspire.arm.trajectory_checks import TrajectoryRejected
from .cell_config import approach_config
from .closed_loop import ClosedLoop, load_closed_loop_config
from .hand import TIP_SITES, finger_geoms
from .keypoint_source import OracleKeypoints
from .surface import finger_contact, nearest_surface_point, tool_geoms
from .tools import CONTACT_KEYS, find_task, part_geom_name


class CalibrationFailed(RuntimeError):
    """The calibration grasp of a task did not hold the part or a finger did not touch it."""


@dataclass(frozen=True)
class ContactMeasurement:
    """One task's measured contacts, role order (functional, little, wrist).

    ``grasp_type``: gesture name; ``offsets``: ``(3, 3)`` contact minus hand keypoint in
    tool0 (m); ``contacts_tool``: ``(3, 3)`` contacts in the tool frame (m); ``geoms``:
    the geom each contact lies on; ``forces_n``: normal force of the functional and the
    little finger's contacts (N).
    """

    task: str
    grasp_type: str
    offsets: np.ndarray
    contacts_tool: np.ndarray
    geoms: tuple[str, str, str]
    forces_n: tuple[float, float]


def reference_pose(tool_rest: np.ndarray, x: float, y: float, yaw: float) -> np.ndarray:
    """The calibration placement: the tool's rest pose turned by ``yaw`` (rad) at (x, y) m."""
    pose = np.eye(4)
    pose[:3, :3] = Rotation.from_euler("z", yaw).as_matrix()
    pose[:3, 3] = [x, y, 0.0]
    return pose @ tool_rest


def measure(loop: ClosedLoop, task: str, x: float = 0.5, y: float = 0.0,
            yaw: float = 0.0) -> ContactMeasurement:
    """Grasp ``task``'s part at its calibration grasp and measure the contacts at the
    moment the hand has closed on it (before the lift)."""
    tool, spec = find_task(loop.tools, task)
    gesture = loop.kgt.gestures.for_task(spec.name)
    hand = loop.kgt.hand_points(gesture.finger)
    pose = reference_pose(tool.rest_pose, x, y, yaw)
    pose[2, 3] += loop.config.scene.table_top_z
    backend = loop.place(tool.name, pose)
    physics = backend.physics
    hand_frame = triangle_frame(hand)
    wrist = physics.tool_pose(tool.name) @ spec.calibration_grasp
    targets = wrist_targets(wrist @ hand_frame, hand_frame, approach_config(loop.config.files))
    taken: list[ContactMeasurement | CalibrationFailed] = []
    try:
        phase, message = loop.execute(
            backend, targets.pregrasp, targets.wrist, gesture.preshape, gesture.closed,
            on_closed=lambda: taken.append(_read_contacts(physics, tool.name, spec, gesture, hand)))
    except (IkError, TrajectoryRejected) as error:
        raise CalibrationFailed(f"{spec.name}: calibration grasp not reachable: {error}") from error
    if not taken:
        raise CalibrationFailed(f"{spec.name}: calibration grasp ended {phase.value}: {message}")
    if isinstance(taken[0], CalibrationFailed):
        raise taken[0]
    return taken[0]


def _read_contacts(physics, tool: str, spec, gesture, hand: np.ndarray
                   ) -> ContactMeasurement | CalibrationFailed:
    flange = physics.body_pose("tool0")
    tool_pose = physics.tool_pose(tool)
    geoms = tool_geoms(physics, tool)
    functional_geom = part_geom_name(tool, spec.functional_part)
    functional = finger_contact(physics, finger_geoms(gesture.finger), [functional_geom])
    if functional is None:
        return CalibrationFailed(f"{spec.name}: the {gesture.finger} finger does not touch "
                                 f"{functional_geom}")
    grasp_geom = part_geom_name(tool, spec.grasp_part)
    little = (finger_contact(physics, finger_geoms("little"), [grasp_geom])
              or finger_contact(physics, finger_geoms("little"), geoms))
    if little is None:  # the little finger hangs free: the surface point nearest its tip
        little = (physics.data.site(TIP_SITES["little"]).xpos.copy(), 0.0)
    on_functional = nearest_surface_point(physics, functional[0], [functional_geom])
    on_little = nearest_surface_point(physics, little[0], geoms)
    on_wrist = nearest_surface_point(physics, transform_points(flange, hand[2:3])[0], [grasp_geom])
    contacts = np.stack([on_functional.point, on_little.point, on_wrist.point])
    offsets = transform_points(invert(flange), contacts) - hand
    return ContactMeasurement(spec.name, gesture.name, offsets,
                              transform_points(invert(tool_pose), contacts),
                              (on_functional.geom, on_little.geom, on_wrist.geom),
                              (functional[1], little[1]))


def offsets_document(measurements: Sequence[ContactMeasurement]) -> dict:
    """``contact_offsets`` per grasp type: the mean offsets of its tasks (m, rounded to 0.1 mm)."""
    by_type: dict[str, list[np.ndarray]] = {}
    for m in measurements:
        by_type.setdefault(m.grasp_type, []).append(m.offsets)
    return {"contact_offsets": {
        grasp_type: {role: [round(float(v), 4) for v in np.mean(offsets, axis=0)[index]]
                     for index, role in enumerate(CONTACT_KEYS)}
        for grasp_type, offsets in sorted(by_type.items())}}


HEADER = """\
# Contact calibration of the SIMULATED hand ("keypoint relative position calibration"),
# measured by mka-sim-calibrate: per grasp type, where the object's contact keypoints lie
# relative to the hand keypoints (hand_triangles of cell_calibration.yaml) when the task's
# closed gesture holds the part. Metres, in tool0: contact point minus hand keypoint.
# An overlay of cell_calibration.yaml for the simulated cell only (mka-sim-eval names it in
# every report); a real hand is calibrated on the real part. Regenerate with
#   mka-sim-calibrate --output config/sim_contact_calibration.yaml
# Tasks measured: {tasks}
"""


def parse_args(argv: Sequence[str] | None) -> argparse.Namespace:
    parser = argparse.ArgumentParser(prog="mka-sim-calibrate", description=__doc__.splitlines()[0])
    parser.add_argument("--tasks", nargs="+", default=None,
                        help="tasks to measure (default: every simulated task)")
    parser.add_argument("--config", default="sim.yaml", help="sim YAML (mka_sim_eval section)")
    parser.add_argument("--output", default="", help="contact-calibration YAML to write")
    parser.add_argument("--x", type=float, default=0.5, help="tool position x, base_link (m)")
    parser.add_argument("--y", type=float, default=0.0, help="tool position y, base_link (m)")
    parser.add_argument("--yaw", type=float, default=0.0, help="tool yaw (rad)")
    return parser.parse_args(argv)


def main(argv: Sequence[str] | None = None) -> int:
    args = parse_args(argv)
    config = load_closed_loop_config(args.config)
    # The offsets are measured, so they cannot come from the file being measured.
    loop = ClosedLoop(OracleKeypoints(), replace(config, files=replace(config.files,
                                                                       contact_calibration="")))
    tasks = args.tasks or sorted(t for tool in loop.tools.values() for t in tool.tasks)
    measurements = []
    try:
        for task in tasks:
            measurements.append(measure(loop, task, args.x, args.y, args.yaw))
    except (CalibrationFailed, ValueError) as error:
        print(f"mka-sim-calibrate: {error}", file=sys.stderr)
        return 1
    finally:
        loop.close()
    for m in measurements:
        contacts = {role: [round(float(v), 4) for v in m.contacts_tool[i]]
                    for i, role in enumerate(CONTACT_KEYS)}
        print(f"{m.task} ({m.grasp_type}): contacts (tool frame) {contacts} on {list(m.geoms)}; "
              f"finger forces {np.round(m.forces_n, 1).tolist()} N")
    document = offsets_document(measurements)
    text = HEADER.format(tasks=", ".join(m.task for m in measurements)) + yaml.safe_dump(
        document, default_flow_style=None, sort_keys=False)
    if args.output:
        Path(args.output).write_text(text)
    else:
        print(text)
    return 0


if __name__ == "__main__":
    sys.exit(main())
