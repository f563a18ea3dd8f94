"""The KGT grasp planner: object keypoints + task -> flange targets and hand shapes.

One pure call, :meth:`GraspPlanner.plan`, does what grasp_node (and the simulator)
need: map the keypoints into the base frame, refuse implausible ones, pick the task's
gesture, place that grasp type's calibrated contact triangle on the keypoints
(anchored at the functional contact K0 by default, :mod:`mka_grasp.anchored`), map the
functional finger's hand triangle with the same transform (the paper's adjusted points
F_o, L_o, W_o), build the object frame O on them, and turn it into the flange grasp
and pre-grasp poses (the lift is the driver's). Keypoints that come with far-side
points go through :meth:`GraspPlanner.choose_far_side` first.
"""
from __future__ import annotations

from dataclasses import dataclass
from typing import Optional

import numpy as np

from mka_msgs_py.calibration import CellCalibration
from mka_msgs_py.poses import transform_points
from mka_msgs_py.tasks import Task

from .anchored import anchor_triangle
from .calibration_check import (TriangleLimits, check_calibration, check_contact_triangles,
                                load_checked_calibration)
from .errors import CalibrationError
from .far_side_choice import SideChoice, choose_sides
from .fit import Adjustment, FitConfig, fit_triangle
from .gestures import DEFAULT_GESTURES, Gesture, GestureTable, load_gestures
from .keypoint_frames import KeypointFrames
from .plausibility import PlausibilityLimits, check_plausible
from .triangle import as_triangle, check_shape, triangle_frame
from .wrist_target import ApproachConfig, wrist_targets

_ADJUSTMENTS = {Adjustment.ANCHORED: anchor_triangle, Adjustment.KABSCH: fit_triangle}


@dataclass(frozen=True)
class GraspPlan:
    """Everything planned for one keypoint set; poses are 4x4 in ``frame_id`` (base), m.

    ``wrist``/``pregrasp``: flange (tool0) targets.
    ``object_points``: the keypoints as received, in the base frame (role order).
    ``adjusted_points``: the functional finger's hand triangle placed by the adjustment
    (the paper's F_o, L_o, W_o; role order).
    ``object_frame``: ``T_base_O``, the paper's frame on the adjusted points.
    ``residuals`` / ``rms_residual``: distance (m) of each keypoint from its placed
    calibrated contact, and their RMS: how far the contacts are from the calibrated
    contact triangle (reported; the anchored adjustment's first residual is 0).
    ``contact_points``: the grasp type's calibrated contacts placed (role order).
    ``adjustment``: the adjustment used.
    """

    task: str
    gesture: Gesture
    frame_id: str
    wrist: np.ndarray
    pregrasp: np.ndarray
    object_points: np.ndarray
    adjusted_points: np.ndarray
    object_frame: np.ndarray
    residuals: np.ndarray
    rms_residual: float
    contact_points: np.ndarray
    adjustment: Adjustment


class GraspPlanner:
    """KGT over a validated cell calibration (triangles + contact offsets) and gesture table."""

    def __init__(self, calibration: CellCalibration, gestures: GestureTable,
                 fit: FitConfig = FitConfig(), approach: ApproachConfig = ApproachConfig(),
                 frames: Optional[KeypointFrames] = None,
                 limits: TriangleLimits = TriangleLimits(),
                 plausibility: PlausibilityLimits = PlausibilityLimits()) -> None:
        self._hand_points = check_calibration(calibration, limits)
        missing = sorted({g.finger for g in gestures.gestures} - set(self._hand_points))
        if missing:
            raise CalibrationError(f"gestures use functional fingers {missing} that have no "
                                   f"hand triangle in the calibration")
        self._contacts = check_contact_triangles(calibration, gestures, limits)
        self._hand_frames = {finger: triangle_frame(points)
                             for finger, points in self._hand_points.items()}
        self.gestures = gestures
        self.frames = frames or KeypointFrames.from_calibration(calibration)
        self._fit = fit
        self._adjust = _ADJUSTMENTS[fit.mode]
        self._approach = approach
        self._plausibility = plausibility

    @classmethod
    def from_files(cls, calibration_file: str, gestures_file: str = DEFAULT_GESTURES,
                   fit: FitConfig = FitConfig(), approach: ApproachConfig = ApproachConfig(),
                   base_frame: str = "", camera_frame: str = "",
                   limits: TriangleLimits = TriangleLimits(),
                   contact_calibration_file: str = "",
                   plausibility: PlausibilityLimits = PlausibilityLimits()) -> "GraspPlanner":
        """Planner from the calibration and gesture YAML files (paths or config names).

        Non-empty ``base_frame``/``camera_frame`` rename the calibration's frames; a
        non-empty ``contact_calibration_file`` overlays its ``contact_offsets``.
        """
        calibration, _ = load_checked_calibration(calibration_file, limits,
                                                  contact_calibration_file)
        frames = KeypointFrames.from_calibration(calibration, base_frame, camera_frame)
        return cls(calibration, load_gestures(gestures_file), fit, approach, frames, limits,
                   plausibility)

    @property
    def adjustment(self) -> Adjustment:
        """The keypoint adjustment this planner uses."""
        return self._fit.mode

    def hand_points(self, finger: str) -> np.ndarray:
        """Calibrated ``(3, 3)`` hand triangle of ``finger`` in the flange frame (m)."""
        return self._hand_points[finger].copy()

    def contact_points(self, task: str | Task) -> np.ndarray:
        """Calibrated ``(3, 3)`` contact triangle of ``task``'s grasp type in tool0 (m)."""
        return self._contacts[self.gestures.for_task(task).name].copy()

    def choose_far_side(self, keypoints: np.ndarray, far_side: np.ndarray,
                        task: str | Task) -> SideChoice:
        """Per role, the keypoint or its far-side point (both ``(3, 3)``, one frame, m): the
        combination that best fits ``task``'s calibrated contact triangle
        (:func:`~mka_grasp.far_side_choice.choose_sides`); plan its ``points``."""
        return choose_sides(keypoints, far_side, self.contact_points(task))

    def plan(self, keypoints: np.ndarray, frame_id: str, task: str | Task) -> GraspPlan:
        """Plan a grasp for role-ordered ``(3, 3)`` keypoints (m) given in ``frame_id``.

        Raises :class:`~mka_grasp.errors.GestureError` for a task without a gesture and
        :class:`~mka_grasp.errors.KeypointError` for unusable keypoints (wrong shape,
        non-finite, unknown frame, coincident, collinear, below the table, contact span
        or triangle angle out of range, and for ``kabsch`` a residual too large).
        """
        task = self.gestures.parse(task)
        gesture = self.gestures.for_task(task)
        object_points = check_shape(self.frames.to_base(as_triangle(keypoints), frame_id),
                                    self._fit.shape_limits)
        check_plausible(object_points, self._plausibility)
        fit = self._adjust(self._contacts[gesture.name], object_points, self._fit)
        adjusted = transform_points(fit.transform, self._hand_points[gesture.finger])
        object_frame = triangle_frame(adjusted)
        targets = wrist_targets(object_frame, self._hand_frames[gesture.finger],
                                self._approach)
        return GraspPlan(task.name, gesture, self.frames.base_frame, targets.wrist,
                         targets.pregrasp, object_points, adjusted, object_frame,
                         fit.residuals, fit.rms_residual, fit.adjusted, self._fit.mode)
