"""The judgement of one grasp attempt in the running MuJoCo cell, by the closed loop's metrics.

An observer's rule, with nothing but what the cell does: from the robot's last command (an
arm goal ended, or a finger target changed while no goal runs), watch the tool for
``fgs.hold_s`` and judge
the hold samples with :func:`~.grasp_metrics.functional_grasp_success` — exactly the
samples :meth:`~.closed_loop.ClosedLoop.hold` takes (:func:`hold_sample`). A new command
drops the window (a goal starting closes it until the goal ends), so the judgement that
completes always covers the robot's final pose: after a grasp sequence, the lifted hold. The verdict:

- **lifted**: the tool's centre of mass stayed at least ``fgs.min_lift_m`` above where it
  rested, over the whole hold;
- **held**: lifted, for the full ``fgs.hold_s``, slipping at most ``fgs.max_slip_m``;
- **pressed**: the task's functional finger pushed on the functional part (normal force
  above ``min_contact_force_n``) in at least ``fgs.contact_fraction`` of the samples;
- **fgs**: all of it (the closed loop's functional grasp success), with its reason.

Pure core: no rclpy. Times are simulated seconds, lengths metres.
"""
from __future__ import annotations

import enum
from dataclasses import dataclass

from .grasp_metrics import FgsConfig, HoldSample, functional_grasp_success
from .judgement import Judgement
from .hand import finger_geoms
from .physics import CellPhysics
from .tools import TaskSpec, ToolSpec, part_geom_name


@dataclass(frozen=True)
class JudgeTarget:
    """What the judgement looks at: ``task`` (normalised), the ``tool`` body, the geom of
    its functional part and the functional finger (``index``, ``thumb``)."""

    task: str
    tool: str
    functional_geom: str
    finger: str

    @classmethod
    def of(cls, tool: ToolSpec, task: TaskSpec, finger: str) -> "JudgeTarget":
        return cls(task.name, tool.name, part_geom_name(tool.name, task.functional_part), finger)


def hold_sample(physics: CellPhysics, target: JudgeTarget, rest_com_z: float,
                min_contact_force_n: float) -> HoldSample:
    """One look at the tool now: its centre of mass above ``rest_com_z`` (m) and whether
    the functional finger's phalanges press on the functional geom with a normal force
    above ``min_contact_force_n`` (N)."""
    force = sum(physics.contact_force(geom, target.functional_geom)
                for geom in finger_geoms(target.finger))
    return HoldSample(physics.time, float(physics.data.body(target.tool).xipos[2]) - rest_com_z,
                      force > min_contact_force_n)


class AttemptState(str, enum.Enum):
    """Where the attempt since the last world reset stands."""

    IDLE = "idle"          # nothing moved since the reset
    MOVING = "moving"      # an arm goal runs, or the hand was commanded since the last goal
    HOLDING = "holding"    # the robot is still: sampling the hold
    JUDGED = "judged"      # a full hold was judged (until the robot moves again)


class HoldJudge:
    """Follows the robot's motions and judges each hold (module docstring)."""

    def __init__(self, fgs: FgsConfig, sample_period_s: float, min_contact_force_n: float) -> None:
        if not sample_period_s > 0.0 or not fgs.hold_s > 0.0:
            raise ValueError(f"sample_period_s and fgs.hold_s must be > 0, got "
                             f"{sample_period_s}, {fgs.hold_s}")
        self.fgs, self.sample_period_s = fgs, sample_period_s
        self.min_contact_force_n = min_contact_force_n
        self.target: JudgeTarget | None = None
        self.rest_com_z = 0.0
        self.state = AttemptState.IDLE
        self._samples: list[HoldSample] = []
        self._window_start = 0.0

    def reset(self, target: JudgeTarget | None, rest_com_z: float) -> None:
        """A new attempt: judge ``target`` (None = nothing to judge), tool resting with its
        centre of mass at ``rest_com_z`` (m)."""
        self.target, self.rest_com_z = target, rest_com_z
        self.state, self._samples = AttemptState.IDLE, []

    def motion_started(self) -> None:
        """An arm goal runs: no window until it ends."""
        self.state, self._samples = AttemptState.MOVING, []

    def motion_ended(self, now: float) -> None:
        """The robot's last command was at simulated time ``now`` (s): sample from here."""
        self.state, self._samples, self._window_start = AttemptState.HOLDING, [], now

    def observe(self, physics: CellPhysics) -> Judgement | None:
        """Take a hold sample when one is due; returns the judgement when the hold is complete."""
        if self.state is not AttemptState.HOLDING or self.target is None:
            return None
        now = physics.time
        first = self._samples[0].time_s if self._samples else self._window_start
        if now + 1e-9 < first + len(self._samples) * self.sample_period_s:
            return None
        self._samples.append(hold_sample(physics, self.target, self.rest_com_z,
                                         self.min_contact_force_n))
        if self._samples[-1].time_s - self._samples[0].time_s + 1e-9 < self.fgs.hold_s:
            return None
        self.state = AttemptState.JUDGED
        return self._judge()

    def _judge(self) -> Judgement:
        fgs = functional_grasp_success(self._samples, self.fgs)
        return Judgement(self.target.task, fgs.lifted, fgs.held, fgs.pressed, fgs.success,
                         fgs.reason, fgs.min_lift_m, fgs.slip_m, fgs.contact_fraction, fgs.held_s)
