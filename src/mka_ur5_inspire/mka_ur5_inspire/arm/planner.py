"""Grasp motion planning: IK for pre-grasp, grasp and lift, chained Ruckig segments, validation.

The community Ruckig neither enforces position limits nor accepts intermediate
waypoints, so each leg (measured state -> pre-grasp -> grasp -> lift) is its own
jerk-limited, time-optimal rest-to-rest segment (the first may start moving), sampled at
the controller rate and checked against the joint limits (exact per-segment position
extrema from Ruckig plus every sample) and the workspace box (tool0 and hand keypoints at
every sample; the keypoints of every calibrated finger, index and thumb). Any violation
rejects the whole plan.
"""
from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Sequence

import numpy as np
from ruckig import InputParameter, Result, Ruckig, Trajectory

from mka_msgs_py.poses import transform_points

from .ik import Ur5Ik
from .limits import ArmLimits, WorkspaceBox
from .robot_model import Ur5Model
from .trajectory import LegStack, SampledTrajectory, concatenate
from .trajectory_checks import TrajectoryRejected, check_joint_limits, check_workspace


def _has_brake_or_accel_phase(output: Trajectory) -> bool:
    return any(p.brake.duration > 0.0 or p.accel.duration > 0.0 for p in output.profiles[0])


def sample_ruckig(outputs: Sequence[Trajectory], times: Sequence[np.ndarray]
                  ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Positions, velocities and accelerations of Ruckig trajectories, stacked over legs.

    ``times[k]``: ``(n_k,)`` seconds into ``outputs[k]``, sorted. Returns three
    ``(sum n_k, dof)`` arrays, leg after leg (views of one joint-major buffer). The 7-phase
    constant-jerk profiles of every leg and joint are evaluated in one vectorised pass; a
    leg whose profiles have a brake or pre-acceleration phase is sampled through
    ``Trajectory.at_time`` instead.
    """
    braking = [_has_brake_or_accel_phase(output) for output in outputs]
    if not any(braking):
        result = _evaluate_profiles(outputs, times)
    else:
        counts = [len(leg_times) for leg_times in times]
        offsets = np.concatenate(([0], np.cumsum(counts)))
        result = np.empty((3, outputs[0].degrees_of_freedom, offsets[-1]))
        for k, output in enumerate(outputs):
            if braking[k]:
                samples = np.array([output.at_time(float(t)) for t in times[k]])
                result[:, :, offsets[k]:offsets[k + 1]] = samples.transpose(1, 2, 0)
        vectorised = [k for k, brakes in enumerate(braking) if not brakes]
        if vectorised:
            columns = np.concatenate([np.arange(offsets[k], offsets[k + 1]) for k in vectorised])
            result[:, :, columns] = _evaluate_profiles([outputs[k] for k in vectorised],
                                                       [times[k] for k in vectorised])
    return result[0].T, result[1].T, result[2].T


def _evaluate_profiles(outputs: Sequence[Trajectory], times: Sequence[np.ndarray]) -> np.ndarray:
    """``(3, dof, sum n_k)`` positions, velocities, accelerations of 7-phase profiles."""
    # per joint and leg: 7 phase durations, 7 jerks, then a, v, p at the 8 phase starts
    table = np.array([[p.t + p.j + p.a + p.v + p.p for p in output.profiles[0]]
                      for output in outputs]).transpose(1, 0, 2)      # (dof, legs, 38)
    dof = table.shape[0]
    # per (joint, leg, phase): start time, the leg's end, p, v, a and j of the phase
    fields = np.zeros((6,) + table.shape[:2] + (8,))
    starts = fields[0]
    np.cumsum(table[:, :, :7], axis=2, out=starts[:, :, 1:])
    fields[1] = starts[:, :, 7:]
    fields[2], fields[3], fields[4] = table[:, :, 30:38], table[:, :, 22:30], table[:, :, 14:22]
    fields[5, :, :, :7] = table[:, :, 7:14]                        # zero jerk after the end
    # samples per (joint, leg, phase): a leg's times are sorted, so the samples before each
    # phase start are one search of the 8 starts in that leg's times; a sample at or past
    # the end falls in phase 7 (the end state)
    counts = [len(leg_times) for leg_times in times]
    before = np.stack([np.searchsorted(leg_times, starts[:, leg], side="left")
                       for leg, leg_times in enumerate(times)], axis=1)   # (dof, legs, 8)
    in_phase = np.diff(before, axis=2, append=np.broadcast_to(
        np.array(counts)[None, :, None], (dof, len(times), 1))).ravel()
    # every field repeated over its phase's samples, joint after joint: (dof, n) rows each
    shape = (dof, sum(counts))
    t0, ends, p0, v0, a0, j0 = np.repeat(fields.reshape(6, -1), in_phase, axis=1).reshape(
        (6,) + shape)
    dt = np.minimum(np.concatenate(times)[None, :], ends)
    dt -= t0
    # constant jerk over each phase, in place: a = a0 + j dt, v = v0 + dt (a0 + j dt / 2),
    # p = p0 + dt (v0 + dt (a0 + j dt / 3) / 2)
    values = np.empty((3,) + shape)
    position, velocity, acceleration = values
    jerk_dt = np.multiply(j0, dt)
    np.add(a0, jerk_dt, out=acceleration)
    np.multiply(jerk_dt, 0.5, out=velocity)
    velocity += a0
    velocity *= dt
    velocity += v0
    np.multiply(jerk_dt, 1.0 / 3.0, out=position)
    position += a0
    position *= dt
    position *= 0.5
    position += v0
    position *= dt
    position += p0
    return values


def sample_times(duration: float, period: float) -> np.ndarray:
    """Sample times of a leg of ``duration`` s at the control ``period`` s: every period,
    then the end. An end less than half a period after the last full period replaces that
    sample instead of following it, so no interval is shorter than half a period: a
    controller receives times rounded to nanoseconds, and a finite-difference jerk over a
    near-zero interval would turn that rounding into a limit violation."""
    duration = max(duration, period)
    count = max(1, math.ceil(duration / period - 1e-9))
    times = np.minimum(np.arange(1, count + 1) * period, duration)
    if count > 1 and times[-1] - times[-2] < period / 2.0:
        times = np.delete(times, -2)
    return times


@dataclass(frozen=True)
class PlannerConfig:
    """``control_rate_hz``: sample rate of the output (125 Hz UR5 CB3, 500 Hz UR5e).
    ``lift_height``: lift straight up in ``base_link`` +z after the grasp, metres."""

    control_rate_hz: float = 125.0
    lift_height: float = 0.10


@dataclass(frozen=True)
class GraspPlan:
    """The three legs of a grasp, each a controller-ready trajectory starting at rest
    where the previous one ends (the approach starts at the measured state)."""

    approach: SampledTrajectory
    grasp: SampledTrajectory
    lift: SampledTrajectory

    @property
    def segments(self) -> tuple[SampledTrajectory, SampledTrajectory, SampledTrajectory]:
        return self.approach, self.grasp, self.lift

    def combined(self) -> SampledTrajectory:
        """All legs in one trajectory (for display / dry runs)."""
        return concatenate(self.segments)


class GraspPlanner:
    """Plans validated joint trajectories for flange targets in ``base_link``."""

    def __init__(self, model: Ur5Model, limits: ArmLimits = ArmLimits(),
                 workspace: WorkspaceBox = WorkspaceBox(), config: PlannerConfig = PlannerConfig(),
                 ik: Ur5Ik | None = None):
        if config.control_rate_hz <= 0.0:
            raise ValueError(f"control_rate_hz must be > 0, got {config.control_rate_hz}")
        self.model, self.limits, self.workspace, self.config = model, limits, workspace, config
        self.ik = ik or Ur5Ik(model, limits)
        self._otg = Ruckig(6)
        self._input = InputParameter(6)
        self._input.max_velocity = limits.scaled_velocity().tolist()
        self._input.max_acceleration = limits.scaled_acceleration().tolist()
        self._input.max_jerk = limits.scaled_jerk().tolist()
        self._outputs: list[Trajectory] = []

    def check_target(self, target: np.ndarray, what: str) -> None:
        """Reject a flange target whose tool0 or any calibrated hand keypoint (every
        functional finger's triangle) falls outside the box."""
        points = np.vstack((target[:3, 3],
                            transform_points(target, self.model.workspace_points_in_flange)))
        outside = self.workspace.outside(points)
        if np.any(outside):
            names = ("tool0", *self.model.workspace_point_names)
            raise TrajectoryRejected("workspace", f"{what} target puts "
                                                  f"{names[int(np.argmax(outside))]}"
                                                  f" at {np.round(points[np.argmax(outside)], 4).tolist()}"
                                                  f" m outside the box {self.workspace.min_xyz}.."
                                                  f"{self.workspace.max_xyz}")

    def segment(self, start: np.ndarray, goal: np.ndarray,
                start_velocity: np.ndarray | None = None) -> SampledTrajectory:
        """One jerk-limited segment from ``start`` (rad, optional velocity rad/s) to rest at
        ``goal``, sampled at the control rate and validated."""
        return self.legs([(start, goal, start_velocity)])[0]

    def legs(self, legs: Sequence[tuple[np.ndarray, np.ndarray, np.ndarray | None]]
             ) -> list[SampledTrajectory]:
        """Consecutive segments ``(start, goal, start velocity or None)`` (rad, rad/s), each
        ending at rest, sampled at the control rate and validated together: every sample of
        every leg in one pass. Raises :class:`TrajectoryRejected` naming the first violation."""
        while len(self._outputs) < len(legs):
            self._outputs.append(Trajectory(6))
        outputs = self._outputs[:len(legs)]
        period = 1.0 / self.config.control_rate_hz
        starts, times = [], []
        for index, ((start, goal, velocity), output) in enumerate(zip(legs, outputs)):
            starts.append(np.asarray(start, dtype=float))
            self._calculate(starts[-1], np.asarray(goal, dtype=float), velocity, output, index)
            times.append(sample_times(output.duration, period))
        positions, velocities, accelerations = sample_ruckig(outputs, times)
        ends = np.cumsum([len(t) for t in times]) - 1
        velocities[ends] = 0.0  # each leg ends at rest (Ruckig's end state to rounding)
        accelerations[ends] = 0.0
        stack = LegStack(tuple(self.model.joint_names), np.vstack(starts),
                         np.repeat(np.arange(len(legs)), [len(t) for t in times]),
                         np.concatenate(times), positions, velocities, accelerations)
        check_joint_limits(stack, self.limits)
        check_workspace(stack, self.model, self.workspace)
        return stack.legs()

    def _calculate(self, start: np.ndarray, goal: np.ndarray, velocity: np.ndarray | None,
                   output: Trajectory, leg: int) -> None:
        """Ruckig rest-to-rest (or moving-start) segment into ``output``; rejects a failed
        calculation and a sweep outside the joint limits (Ruckig's exact extrema)."""
        inp = self._input
        inp.current_position = start.tolist()
        inp.current_velocity = [0.0] * 6 if velocity is None else \
            np.asarray(velocity, dtype=float).tolist()
        inp.current_acceleration = [0.0] * 6
        inp.target_position, inp.target_velocity = goal.tolist(), [0.0] * 6
        inp.target_acceleration = [0.0] * 6
        result = self._otg.calculate(inp, output)
        if result not in (Result.Working, Result.Finished):
            raise TrajectoryRejected("ruckig", f"no trajectory for leg {leg} ({result})")
        lower, upper = self.limits.lower, self.limits.upper
        for joint, extrema in enumerate(output.position_extrema):
            if extrema.min < lower[joint] - 1e-9 or extrema.max > upper[joint] + 1e-9:
                raise TrajectoryRejected("position", f"joint {joint} sweeps "
                                                     f"[{extrema.min:.4f}, {extrema.max:.4f}] rad"
                                                     f" in leg {leg}, outside its limits")

    def plan_grasp(self, measured: np.ndarray, pregrasp: np.ndarray, grasp: np.ndarray,
                   measured_velocity: np.ndarray | None = None) -> GraspPlan:
        """Plan measured -> pre-grasp -> grasp -> lift for 4x4 flange targets in ``base_link``.

        Raises :class:`~mka_ur5_inspire.arm.ik.IkError` or :class:`TrajectoryRejected`.
        """
        lift = np.array(grasp, dtype=float)
        lift[2, 3] += self.config.lift_height
        for target, what in ((pregrasp, "pre-grasp"), (grasp, "grasp"), (lift, "lift")):
            self.check_target(np.asarray(target, dtype=float), what)
        measured = np.asarray(measured, dtype=float)
        q_pregrasp = self.ik.solve(pregrasp, measured).joints
        q_grasp = self.ik.solve(grasp, q_pregrasp).joints
        q_lift = self.ik.solve(lift, q_grasp).joints
        approach, grasp_leg, lift_leg = self.legs([(measured, q_pregrasp, measured_velocity),
                                                   (q_pregrasp, q_grasp, None),
                                                   (q_grasp, q_lift, None)])
        return GraspPlan(approach=approach, grasp=grasp_leg, lift=lift_leg)
