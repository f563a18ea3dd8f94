"""UR5 inverse kinematics: closed-form branches refined by damped least squares (Pinocchio).

Targets are ``tool0`` poses in ``base_link`` (4x4, metres). The closed form (up to 8
branches, Hawkins' derivation of the UR DH chain) works in the DH base frame
``base``; every branch is unwrapped joint by joint to the 2 pi copy nearest the current
joints that lies inside the limits; the branches are then tried nearest first (Euclidean
joint distance), each refined on the Pinocchio model with a damped least-squares step
clamped to the limits, and the first one within tolerance wins. Failures raise a typed :class:`IkError`.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
import pinocchio as pin

from .limits import TWO_PI, ArmLimits
from .robot_model import Ur5Model

DH_D = (0.089159, 0.0, 0.0, 0.10915, 0.09465, 0.0823)
DH_A = (0.0, -0.425, -0.39225, 0.0, 0.0, 0.0)
DH_ALPHA = (math.pi / 2, 0.0, 0.0, math.pi / 2, -math.pi / 2, 0.0)


class IkError(RuntimeError):
    """No valid joint solution; ``reason`` is one of ``unreachable``, ``joint_limits``, ``singular``."""

    reason = "unreachable"


class IkUnreachable(IkError):
    """The pose is outside the arm's reach (no real branch, or refinement did not converge)."""

    reason = "unreachable"


class IkJointLimits(IkError):
    """Solutions exist, but none inside the configured joint limits."""

    reason = "joint_limits"


class IkSingular(IkError):
    """Only singular configurations reach the pose (refinement stalled at a singularity)."""

    reason = "singular"


@dataclass(frozen=True)
class IkConfig:
    """Refinement and acceptance settings.

    ``position_tolerance`` (m) and ``rotation_tolerance`` (rad): accepted residual.
    ``max_iterations``: damped least-squares steps per branch. ``damping``: lambda of the
    step ``J^T (J J^T + lambda^2 I)^-1 e`` (rad-scale). ``singular_sigma``: smallest
    Jacobian singular value below which a stalled branch counts as singular.
    ``dh_d`` / ``dh_a`` / ``dh_alpha``: UR DH table (m, m, rad) for the closed-form seeds.
    """

    position_tolerance: float = 1e-6
    rotation_tolerance: float = 1e-5
    max_iterations: int = 30
    damping: float = 1e-6
    singular_sigma: float = 1e-3
    dh_d: tuple[float, ...] = DH_D
    dh_a: tuple[float, ...] = DH_A
    dh_alpha: tuple[float, ...] = DH_ALPHA


@dataclass(frozen=True)
class IkSolution:
    """A solved pose: ``joints`` (rad, ``UR_JOINTS`` order), residual position error (m),
    rotation error (rad), refinement ``iterations`` and how many closed-form branches were
    inside the limits."""

    joints: np.ndarray
    position_error: float
    rotation_error: float
    iterations: int
    branches: int


def _dh(theta: float, d: float, a: float, alpha: float) -> np.ndarray:
    ct, st, ca, sa = math.cos(theta), math.sin(theta), math.cos(alpha), math.sin(alpha)
    return np.array([[ct, -st * ca, st * sa, a * ct],
                     [st, ct * ca, -ct * sa, a * st],
                     [0.0, sa, ca, d],
                     [0.0, 0.0, 0.0, 1.0]])


def _inverse(transform: np.ndarray) -> np.ndarray:
    inverse = np.eye(4)
    inverse[:3, :3] = transform[:3, :3].T
    inverse[:3, 3] = -transform[:3, :3].T @ transform[:3, 3]
    return inverse


def closed_form_branches(target_dh: np.ndarray, config: IkConfig = IkConfig(),
                         wrist_3_hint: float = 0.0) -> list[np.ndarray]:
    """All real closed-form solutions (up to 8) for a flange pose in the DH base frame.

    Angles are in (-pi, pi]. At a wrist singularity (sin q5 = 0) q6 is free and set to
    ``wrist_3_hint``.
    """
    d1, _, _, d4, d5, d6 = config.dh_d
    a2, a3 = config.dh_a[1], config.dh_a[2]
    alpha = config.dh_alpha
    rotation, position = target_dh[:3, :3], target_dh[:3, 3]
    wrist = position - d6 * rotation[:, 2]
    radius = math.hypot(wrist[0], wrist[1])
    if radius < abs(d4) - 1e-12:
        return []
    psi = math.atan2(wrist[1], wrist[0])
    phi = math.acos(min(1.0, abs(d4) / radius)) if radius > 0 else 0.0
    inverse = _inverse(target_dh)
    solutions = []
    for q1 in (psi + phi + math.pi / 2, psi - phi + math.pi / 2):
        s1, c1 = math.sin(q1), math.cos(q1)
        cos5 = (position[0] * s1 - position[1] * c1 - d4) / d6
        if abs(cos5) > 1.0 + 1e-9:
            continue
        base5 = math.acos(max(-1.0, min(1.0, cos5)))
        for q5 in (base5, -base5):
            s5 = math.sin(q5)
            if abs(s5) < 1e-10:
                q6 = wrist_3_hint
            else:
                q6 = math.atan2((-inverse[1, 0] * s1 + inverse[1, 1] * c1) / s5,
                                (inverse[0, 0] * s1 - inverse[0, 1] * c1) / s5)
            t01 = _dh(q1, d1, 0.0, alpha[0])
            t45 = _dh(q5, d5, 0.0, alpha[4])
            t56 = _dh(q6, d6, 0.0, alpha[5])
            t14 = _inverse(t01) @ target_dh @ _inverse(t45 @ t56)
            p13 = t14[:3, 3] - d4 * t14[:3, 1]
            norm = float(np.linalg.norm(p13))
            cos3 = (norm ** 2 - a2 ** 2 - a3 ** 2) / (2.0 * a2 * a3)
            if abs(cos3) > 1.0 + 1e-9:
                continue
            base3 = math.acos(max(-1.0, min(1.0, cos3)))
            for q3 in (base3, -base3):
                q2 = -math.atan2(p13[1], -p13[0]) + math.asin(
                    max(-1.0, min(1.0, a3 * math.sin(q3) / norm)))
                t12 = _dh(q2, 0.0, a2, alpha[1])
                t23 = _dh(q3, 0.0, a3, alpha[2])
                t34 = _inverse(t12 @ t23) @ t14
                q4 = math.atan2(t34[1, 0], t34[0, 0])
                solutions.append(np.array([q1, q2, q3, q4, q5, q6]))
    return [np.arctan2(np.sin(q), np.cos(q)) for q in solutions]


def unwrap_near(joints: np.ndarray, reference: np.ndarray, lower: np.ndarray,
                upper: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Move every joint of ``(..., dof)`` rows by a multiple of 2 pi to the copy nearest
    ``reference`` inside ``[lower, upper]``.

    Returns ``(unwrapped rows, valid)`` where ``valid[...]`` is False for rows with a joint
    that has no copy inside the limits.
    """
    joints = np.asarray(joints, dtype=float)
    nearest = joints + TWO_PI * np.round((reference - joints) / TWO_PI)
    candidates = nearest[..., None] + TWO_PI * np.arange(-2.0, 3.0)
    inside = (candidates >= lower[:, None]) & (candidates <= upper[:, None])
    distance = np.where(inside, np.abs(candidates - reference[:, None]), np.inf)
    chosen = np.take_along_axis(candidates, np.argmin(distance, axis=-1)[..., None], -1)[..., 0]
    return chosen, np.all(np.any(inside, axis=-1), axis=-1)


class Ur5Ik:
    """IK solver bound to one :class:`Ur5Model` and one set of joint limits."""

    def __init__(self, model: Ur5Model, limits: ArmLimits = ArmLimits(),
                 config: IkConfig = IkConfig()):
        self.model = model
        self.config = config
        self.lower = np.maximum(limits.lower, model.lower)
        self.upper = np.minimum(limits.upper, model.upper)
        self._dh_from_base_link = _inverse(model.base_link_from_dh_base)

    def _residual(self, joints: np.ndarray, target: pin.SE3) -> np.ndarray:
        current = self.model.flange_placement(joints)
        return pin.log6(current.actInv(target)).vector

    def _refine(self, joints: np.ndarray, target: pin.SE3) -> tuple[np.ndarray, np.ndarray, int]:
        """Damped least squares from ``joints``; returns (joints, final error twist, steps)."""
        config = self.config
        error = self._residual(joints, target)
        iterations = 0
        while iterations < config.max_iterations and not self._accepted(error):
            jacobian = self.model.flange_jacobian(joints)
            step = jacobian.T @ np.linalg.solve(
                jacobian @ jacobian.T + config.damping ** 2 * np.eye(6), error)
            joints = np.clip(joints + step, self.lower, self.upper)
            error = self._residual(joints, target)
            iterations += 1
        return joints, error, iterations

    def _accepted(self, error: np.ndarray) -> bool:
        return (float(np.linalg.norm(error[:3])) <= self.config.position_tolerance
                and float(np.linalg.norm(error[3:])) <= self.config.rotation_tolerance)

    def solve(self, target: np.ndarray, current: np.ndarray) -> IkSolution:
        """Joints reaching the 4x4 ``tool0`` pose ``target`` (``base_link``) nearest ``current``.

        Raises :class:`IkUnreachable`, :class:`IkJointLimits` or :class:`IkSingular`.
        """
        target = np.asarray(target, dtype=float)
        current = np.asarray(current, dtype=float)
        if target.shape != (4, 4) or not np.all(np.isfinite(target)):
            raise ValueError(f"IK target must be a finite 4x4 transform, got shape {target.shape}")
        if current.shape != (6,) or not np.all(np.isfinite(current)):
            raise ValueError(f"current joints must be 6 finite values, got {current}")
        target_se3 = pin.SE3(target[:3, :3], target[:3, 3])
        branches = closed_form_branches(self._dh_from_base_link @ target, self.config,
                                        wrist_3_hint=float(current[5]))
        if not branches:
            raise IkUnreachable("pose is out of reach: no real closed-form branch")
        unwrapped, valid = unwrap_near(np.array(branches), current, self.lower, self.upper)
        seeds = unwrapped[valid]
        seeds = seeds[np.argsort(np.linalg.norm(seeds - current, axis=1))]
        if not len(seeds):
            raise IkJointLimits("every IK branch lies outside the joint limits")
        stalled_singular = False
        for seed in seeds:
            joints, error, iterations = self._refine(seed, target_se3)
            if self._accepted(error):
                break
            sigma = np.linalg.svd(self.model.flange_jacobian(joints), compute_uv=False)[-1]
            stalled_singular |= bool(sigma < self.config.singular_sigma)
        else:
            if stalled_singular:
                raise IkSingular("IK refinement stalled at a singular configuration")
            raise IkUnreachable("IK refinement did not reach the tolerance on any branch")
        return IkSolution(joints=joints, position_error=float(np.linalg.norm(error[:3])),
                          rotation_error=float(np.linalg.norm(error[3:])),
                          iterations=iterations, branches=len(seeds))
