"""The configuration a simulated trial runs with: the shipped files of a real cell.

KGT reads the ``grasp_node`` section of ``grasp.yaml`` (calibration and gesture files,
``far_side``, ``fit``, ``plausibility``, ``approach``, ``hand_triangle``) and the arm reads
the ``driver_node`` section of ``driver.yaml`` (``model``, ``limits``, ``workspace``,
``planner``, ``ik``, ``sequence``), exactly as grasp_node and driver_node would. The only
sim-only inputs are the named files of :class:`CellFiles` (``sim.yaml``'s ``mka_sim_eval``
section and the contact calibration the sim measured, ``sim_contact_calibration.yaml``), and
every report prints them (:meth:`CellFiles.resolved`).
"""
from __future__ import annotations

from dataclasses import dataclass, replace

import numpy as np
from mka_grasp.calibration_check import TriangleLimits
from mka_grasp.far_side_choice import FarSideChoiceConfig
from mka_grasp.fit import FitConfig
from mka_grasp.planner import GraspPlanner as KgtPlanner
from mka_grasp.plausibility import PlausibilityLimits
from mka_grasp.wrist_target import ApproachConfig
from mka_msgs_py.config import config_from_parameters, node_parameters, resolve_config

from mka_ur5_inspire.arm.grasp_sequence import SequenceConfig
from mka_ur5_inspire.arm.ik import IkConfig, Ur5Ik
from mka_ur5_inspire.arm.limits import ArmLimits, WorkspaceBox
from mka_ur5_inspire.arm.planner import GraspPlanner as ArmPlanner, PlannerConfig
from mka_ur5_inspire.arm.robot_model import RobotModelConfig, Ur5Model

GRASP_NODE, DRIVER_NODE = "grasp_node", "driver_node"


@dataclass(frozen=True)
class CellFiles:
    """Config files (names in the config folder or paths) a simulated trial reads.

    grasp / driver: the shipped grasp_node and driver_node parameter files;
    contact_calibration: contact-offset overlay measured by ``mka-sim-calibrate``
    ("" = the offsets of the grasp file's calibration).
    """

    grasp: str = "grasp.yaml"
    driver: str = "driver.yaml"
    contact_calibration: str = "sim_contact_calibration.yaml"

    def resolved(self) -> dict[str, str]:
        """Role -> absolute path of every file used (for reports)."""
        grasp = node_parameters(self.grasp, GRASP_NODE)
        files = {"grasp": self.grasp, "driver": self.driver,
                 "calibration": grasp["calibration_file"], "gestures": grasp["gestures_file"]}
        if self.contact_calibration:
            files["contact_calibration"] = self.contact_calibration
        return {role: str(resolve_config(name)) for role, name in files.items()}


def kgt_planner(files: CellFiles) -> KgtPlanner:
    """grasp_node's planner, built from ``files.grasp``; ``files.contact_calibration``
    (when set) replaces the grasp file's own ``contact_calibration_file`` overlay."""
    p = node_parameters(files.grasp, GRASP_NODE)
    return KgtPlanner.from_files(
        p["calibration_file"], p["gestures_file"],
        fit=config_from_parameters(FitConfig, p, "fit"),
        approach=config_from_parameters(ApproachConfig, p, "approach"),
        base_frame=p.get("base_frame", ""), camera_frame=p.get("camera_frame", ""),
        limits=config_from_parameters(TriangleLimits, p, "hand_triangle"),
        contact_calibration_file=files.contact_calibration or p.get("contact_calibration_file", ""),
        plausibility=config_from_parameters(PlausibilityLimits, p, "plausibility"))


def far_side_choice(files: CellFiles) -> FarSideChoiceConfig:
    """grasp_node's ``far_side`` group from ``files.grasp``: whether KGT chooses between
    each keypoint and its far-side point."""
    return config_from_parameters(FarSideChoiceConfig, node_parameters(files.grasp, GRASP_NODE),
                                  "far_side")


def points_to_plan(kgt: KgtPlanner, choice: FarSideChoiceConfig, keypoints: np.ndarray,
                   far_side: np.ndarray | None, task: str) -> np.ndarray:
    """The ``(3, 3)`` points grasp_node plans from: with ``choice.enabled`` and far-side
    points given, its choice between each keypoint and its far-side point
    (:meth:`~mka_grasp.planner.GraspPlanner.choose_far_side`); otherwise the keypoints."""
    if choice.enabled and far_side is not None:
        return kgt.choose_far_side(keypoints, far_side, task).points
    return keypoints


def arm_planner(files: CellFiles) -> ArmPlanner:
    """driver_node's arm planner (model, limits, workspace, planner, IK) from ``files.driver``."""
    p = node_parameters(files.driver, DRIVER_NODE)
    model = Ur5Model(config_from_parameters(RobotModelConfig, p, "model"))
    limits = config_from_parameters(ArmLimits, p, "limits")
    return ArmPlanner(model, limits, config_from_parameters(WorkspaceBox, p, "workspace"),
                      config_from_parameters(PlannerConfig, p, "planner"),
                      Ur5Ik(model, limits, config_from_parameters(IkConfig, p, "ik")))


def sequence_config(files: CellFiles) -> SequenceConfig:
    """driver_node's grasp-sequence settings; ``poll_period_s`` 0 because the sim's clock
    advances physics whenever it is read (no wall-clock sleeping between polls)."""
    p = node_parameters(files.driver, DRIVER_NODE)
    return replace(config_from_parameters(SequenceConfig, p, "sequence"), poll_period_s=0.0)


def approach_config(files: CellFiles) -> ApproachConfig:
    """grasp_node's approach settings (``approach.*`` of ``files.grasp``)."""
    return config_from_parameters(ApproachConfig, node_parameters(files.grasp, GRASP_NODE),
                                  "approach")
