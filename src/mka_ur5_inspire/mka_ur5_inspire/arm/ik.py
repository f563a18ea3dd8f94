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
from .ur_dh import DH_A, DH_D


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
    ``dh_d`` / ``dh_a``: UR DH lengths (m) for the closed-form branches; the twists are
    the UR pattern (pi/2, 0, 0, pi/2, -pi/2, 0) that the closed form is derived for.
    """

    position_tolerance: float = 1e-6
    rotation_tolerance: float = 1e-5
    max_iterations: int = 30
    damping: float = 1e-6
    singular_sigma: float = 1e-3
    dh_d: tuple[float, ...] = DH_D
    dh_a: tuple[float, ...] = DH_A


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


def _inverse(transform: np.ndarray) -> np.ndarray:
    inverse = np.eye(4)
    inverse[:3, :3] = transform[:3, :3].T
    inverse[:3, 3] = -transform[:3, :3].T @ transform[:3, 3]
    return inverse


def closed_form_branches(target_dh: np.ndarray, config: IkConfig = IkConfig(),
                         wrist_3_hint: float = 0.0) -> np.ndarray:
    """All real closed-form solutions (up to 8) for a flange pose in the DH base frame.

    Returns ``(k, 6)`` joint rows (rad), angles in (-pi, pi]. At a wrist singularity
    (sin q5 = 0) q6 is free and set to ``wrist_3_hint``.

    Scalar arithmetic on the DH chain (no matrix products): q1 from the wrist centre,
    q5 from the flange position along the shoulder axis, q6 from the flange rotation;
    then the planar 3R problem of joints 2..4 gives q3 (elbow up/down), q2 and
    q4 = q234 - q2 - q3, where q234 is read from the direction of frame 4's x axis.
    """
    d1, _, _, d4, d5, d6 = config.dh_d
    a2, a3 = config.dh_a[1], config.dh_a[2]
    (r00, r01, r02, px), (r10, r11, r12, py), (r20, r21, r22, pz) = target_dh[:3].tolist()
    wrist_x, wrist_y = px - d6 * r02, py - d6 * r12
    radius = math.hypot(wrist_x, wrist_y)
    if radius < abs(d4) - 1e-12:
        return np.empty((0, 6))
    psi = math.atan2(wrist_y, wrist_x)
    phi = math.acos(min(1.0, abs(d4) / radius)) if radius > 0 else 0.0
    solutions = []
    for q1 in (psi + phi + math.pi / 2, psi - phi + math.pi / 2):
        s1, c1 = math.sin(q1), math.cos(q1)
        cos5 = (px * s1 - py * c1 - d4) / d6
        if abs(cos5) > 1.0 + 1e-9:
            continue
        base5 = math.acos(max(-1.0, min(1.0, cos5)))
        # target axes projected on the arm plane of q1: x_i = r_0i c1 + r_1i s1
        x0, x1, x2 = r00 * c1 + r10 * s1, r01 * c1 + r11 * s1, r02 * c1 + r12 * s1
        for q5 in (base5, -base5):
            s5, c5 = math.sin(q5), math.cos(q5)
            if abs(s5) < 1e-10:
                q6 = wrist_3_hint
            else:
                q6 = math.atan2((-r01 * s1 + r11 * c1) / s5, (r00 * s1 - r10 * c1) / s5)
            s6, c6 = math.sin(q6), math.cos(q6)
            # frame 4's x axis and frame 1->3 position, in the arm plane (x along the
            # upper arm's zero direction, y along base z)
            x4x = -s5 * x2 - c5 * (s6 * x1 - c6 * x0)
            x4y = c5 * (r20 * c6 - r21 * s6) - r22 * s5
            p13x = d5 * (s6 * x0 + c6 * x1) - d6 * x2 + px * c1 + py * s1
            p13y = pz - d1 - d6 * r22 + d5 * (r21 * c6 + r20 * s6)
            norm_sq = p13x * p13x + p13y * p13y
            cos3 = (norm_sq - a2 * a2 - a3 * a3) / (2.0 * a2 * a3)
            if abs(cos3) > 1.0 + 1e-9:
                continue
            base3 = math.acos(max(-1.0, min(1.0, cos3)))
            q234 = math.atan2(x4y, x4x)
            for q3 in (base3, -base3):
                q2 = math.atan2(p13y, p13x) - math.atan2(a3 * math.sin(q3),
                                                         a2 + a3 * math.cos(q3))
                solutions.append((q1, q2, q3, q234 - q2 - q3, q5, q6))
    if not solutions:
        return np.empty((0, 6))
    rows = np.array(solutions)
    return np.arctan2(np.sin(rows), np.cos(rows))


def _norms(twist: np.ndarray) -> tuple[float, float]:
    """Lengths of the translation (m) and rotation (rad) parts of an error twist."""
    linear, angular = twist[:3], twist[3:]
    return math.sqrt(float(linear @ linear)), math.sqrt(float(angular @ angular))


def unwrap_near(joints: np.ndarray, reference: np.ndarray, lower: np.ndarray,
                upper: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Move every joint of ``(..., dof)`` rows by a multiple of 2 pi to the copy nearest
    ``reference`` inside ``[lower, upper]``.

    Returns ``(unwrapped rows, valid)`` where ``valid[...]`` is False for rows with a joint
    that has no copy inside the limits.
    """
    joints = np.asarray(joints, dtype=float)
    nearest = joints + TWO_PI * np.round((reference - joints) / TWO_PI)
    if np.all((nearest >= lower) & (nearest <= upper)):  # the common case: done
        return nearest, np.ones(nearest.shape[:-1], dtype=bool)
    # ``nearest`` lies within pi of the reference, so every copy inside the limits lies on
    # the side of the limit it crossed, and the first copy past that limit is the nearest
    # of them: below ``lower`` step up to it, above ``upper`` step down to it (a joint
    # inside its limits takes no step: both step counts are <= 0, clipped to 0)
    up = np.maximum(np.ceil((lower - nearest) / TWO_PI), 0.0)
    down = np.maximum(np.ceil((nearest - upper) / TWO_PI), 0.0)
    chosen = nearest + TWO_PI * (up - down)
    return chosen, np.all((chosen >= lower) & (chosen <= upper), axis=-1)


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
        position, rotation = _norms(error)
        return (position <= self.config.position_tolerance
                and rotation <= self.config.rotation_tolerance)

    def solve(self, target: np.ndarray, current: np.ndarray) -> IkSolution:
        """Joints reaching the 4x4 ``tool0`` pose ``target`` (``base_link``) nearest ``current``.

        Raises :class:`IkUnreachable`, :class:`IkJointLimits` or :class:`IkSingular`.
        """
        target = np.asarray(target, dtype=float)
        current = np.asarray(current, dtype=float)
        if target.shape != (4, 4) or not np.isfinite(target).all():
            raise ValueError(f"IK target must be a finite 4x4 transform, got shape {target.shape}")
        if current.shape != (6,) or not np.isfinite(current).all():
            raise ValueError(f"current joints must be 6 finite values, got {current}")
        target_se3 = pin.SE3(target[:3, :3], target[:3, 3])
        branches = closed_form_branches(self._dh_from_base_link @ target, self.config,
                                        wrist_3_hint=float(current[5]))
        if not len(branches):
            raise IkUnreachable("pose is out of reach: no real closed-form branch")
        unwrapped, valid = unwrap_near(branches, current, self.lower, self.upper)
        seeds = unwrapped[valid]
        offsets = seeds - current
        seeds = seeds[np.argsort(np.einsum("ij,ij->i", offsets, offsets))]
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
        position_error, rotation_error = _norms(error)
        return IkSolution(joints=joints, position_error=position_error,
                          rotation_error=rotation_error, iterations=iterations,
                          branches=len(seeds))
