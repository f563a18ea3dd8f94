"""The grasp sequence: hand open -> pre-shape -> approach -> descend -> close -> lift (hold).

Pure core (no rclpy): drives an :class:`~mka_ur5_inspire.arm.backend.ArmBackend` and an
optional hand through a :class:`~mka_ur5_inspire.arm.planner.GraspPlan`. Before every arm
segment it refuses to move unless the measured joint state is fresh and the segment
starts within tolerance of it (the controller rules of
:mod:`~mka_ur5_inspire.arm.trajectory_checks`); after every segment it checks the goal was
reached. :meth:`GraspSequence.stop` (any thread) halts the arm at once. Every phase change
is reported through ``on_phase``.
"""
from __future__ import annotations

import enum
import threading
import time
from dataclasses import dataclass
from typing import Callable, Mapping, Protocol, Sequence

import numpy as np

from ..hand.outcomes import HandOutcome
from .backend import ArmBackend, BackendError
from .motion_result import MotionOutcome
from .planner import GraspPlan
from .trajectory import SampledTrajectory
from .trajectory_checks import ControllerTolerances, TrajectoryRejected, check_controller_rules


class Phase(str, enum.Enum):
    """Where the sequence is; the terminal phases are DONE, STOPPED and FAILED."""

    IDLE = "idle"
    OPENING = "opening_hand"
    PRESHAPING = "preshaping_hand"
    APPROACHING = "approaching_pregrasp"
    DESCENDING = "descending_to_grasp"
    CLOSING = "closing_hand"
    LIFTING = "lifting"
    DONE = "done_holding"
    STOPPED = "stopped"
    FAILED = "failed"


class HandPort(Protocol):
    """What the sequence needs from a hand (``mka_ur5_inspire.hand.InspireHand``)."""

    def open(self): ...

    def close_to(self, target: Sequence[int], force_limit: int, timeout_s: float): ...

    def stop(self) -> None: ...

    def resume(self) -> None: ...


class FailureCause(str, enum.Enum):
    """Why a sequence failed, as its FAILED report's ``cause`` key says it."""

    PHYSICAL = "physical"  # the robot ran the commands and the world did not follow: a leg
                           # left its path or ended short of its goal, fingers stalled or were
                           # still moving at the deadline (blocked by the tool or the table)
    OTHER = "other"        # anything else: refused inputs, stale state, a lost connection...


PHYSICAL_MOTION_OUTCOMES = frozenset({MotionOutcome.PATH_TOLERANCE_VIOLATED,
                                      MotionOutcome.GOAL_TOLERANCE_VIOLATED})
PHYSICAL_HAND_OUTCOMES = frozenset({HandOutcome.STALLED, HandOutcome.TIMEOUT,
                                    HandOutcome.FORCE_LIMITED})


class SequenceError(RuntimeError):
    """The sequence refused or aborted a step; the message names the reason, ``cause``
    (:class:`FailureCause`) its kind."""

    def __init__(self, message: str, cause: FailureCause = FailureCause.OTHER) -> None:
        super().__init__(message)
        self.cause = cause


@dataclass(frozen=True)
class SequenceConfig:
    """Execution safety and hand settings.

    ``state_timeout_s``: the measured joint state must be younger than this (s).
    ``start_tolerance``: per-joint |measured - segment start| allowed (rad).
    ``goal_tolerance``: per-joint |measured - segment end| required after a segment (rad).
    ``motion_margin_s``: extra time beyond a segment's duration before it counts as stuck
    (trajectory time: it stretches with the controller's speed scaling).
    ``poll_period_s``: how often the arm state is polled while moving.
    ``force_limit``: hand force threshold while closing (0..1000 hand units).
    ``preshape_timeout_s`` / ``close_timeout_s``: hand motion time limits (s).
    ``close_outcomes``: :class:`~mka_ur5_inspire.hand.outcomes.HandOutcome` values that
    count as a grasp (``reached``, ``force_limited``).
    """

    state_timeout_s: float = 0.5
    start_tolerance: float = 0.05
    goal_tolerance: float = 0.02
    motion_margin_s: float = 2.0
    poll_period_s: float = 0.01
    force_limit: int = 500
    preshape_timeout_s: float = 3.0
    close_timeout_s: float = 4.0
    close_outcomes: tuple[str, ...] = (HandOutcome.REACHED.value, HandOutcome.FORCE_LIMITED.value)

    def __post_init__(self) -> None:
        known = [outcome.value for outcome in HandOutcome]
        unknown = [name for name in self.close_outcomes if name not in known]
        if unknown:
            raise ValueError(f"sequence.close_outcomes {unknown} are not hand outcomes {known}")

    @property
    def grasp_outcomes(self) -> tuple[HandOutcome, ...]:
        """``close_outcomes`` as Enums."""
        return tuple(HandOutcome(name) for name in self.close_outcomes)


PhaseCallback = Callable[[Phase, str, Mapping[str, object]], None]
Checkpoint = Callable[[str], None]
CHECKPOINTS = ("reserved", "worker_started")
"""Named points where :attr:`GraspSequence.checkpoint` is called: after a run is reserved
(before its thread starts) and first thing in the run; every phase change also calls
``on_phase``. Tests inject a stop there."""


class GraspSequence:
    """Runs one grasp at a time.

    Start is two steps so that nothing can slip between them: :meth:`reserve` (the
    caller's thread; refuses while a run is reserved or running, and while stopped) then
    :meth:`run_reserved` (usually a worker thread; never raises). :meth:`run` does both in
    the calling thread. :meth:`stop` may come from any thread, even a signal handler, at
    any moment: it sets a stop flag that only :meth:`rearm` clears — never the run —
    halts the arm and the hand, and every step checks the flag before it moves.
    """

    def __init__(self, backend: ArmBackend, hand: HandPort | None,
                 joint_names: Sequence[str], config: SequenceConfig = SequenceConfig(),
                 on_phase: PhaseCallback | None = None,
                 clock: Callable[[], float] = time.monotonic,
                 on_exception: Callable[[BaseException], None] | None = None):
        self.backend, self.hand, self.config = backend, hand, config
        self.joint_names = tuple(joint_names)
        self._on_phase = on_phase or (lambda phase, message, values: None)
        self._on_exception = on_exception or (lambda error: None)
        self._clock = clock
        self._stop = threading.Event()
        self._lock = threading.Lock()
        self._busy = False
        self.checkpoint: Checkpoint = lambda name: None
        """Called at each of :data:`CHECKPOINTS` (tests replace it)."""
        self.phase = Phase.IDLE

    @property
    def busy(self) -> bool:
        """A run is reserved or running."""
        return self._busy

    @property
    def stopped(self) -> bool:
        """The stop flag is set: no run starts and a running one ends STOPPED."""
        return self._stop.is_set()

    def stop(self) -> list[str]:
        """Set the stop flag, then halt the arm and the hand now. Never raises: returns
        the errors of halting (empty when both halted)."""
        self._stop.set()
        errors = []
        for what, device in (("arm", self.backend), ("hand", self.hand)):
            if device is None:
                continue
            try:
                device.stop()
            except Exception as error:  # keep halting the other one; the caller reports
                self._on_exception(error)
                errors.append(f"{what} stop failed: {type(error).__name__}: {error}")
        return errors

    def rearm(self) -> None:
        """Clear the stop flag (a fresh enable); refused while a stopped run still ends."""
        with self._lock:
            if self._busy:
                raise SequenceError("a grasp is still ending: try again once it has stopped")
            if self.hand is not None:
                self.hand.resume()
            self._stop.clear()

    def reserve(self) -> None:
        """Claim the sequence for one run; raises :class:`SequenceError` when a run is
        reserved or running, or when stopped (a fresh enable is needed)."""
        with self._lock:
            if self._busy:
                raise SequenceError("a grasp sequence is already running")
            if self._stop.is_set():
                raise SequenceError("stopped: motion needs a fresh enable")
            self._busy = True
        self.checkpoint("reserved")

    def release(self) -> None:
        """Give back a reservation whose run will not happen (e.g. its thread never started)."""
        with self._lock:
            self._busy = False

    def _enter(self, phase: Phase, message: str, **values: object) -> None:
        self.phase = phase
        self._on_phase(phase, message, values)

    def run(self, plan: GraspPlan, preshape: Sequence[int] | None,
            close_gesture: Sequence[int] | None) -> Phase:
        """:meth:`reserve` then :meth:`run_reserved` in the calling thread."""
        self.reserve()
        return self.run_reserved(plan, preshape, close_gesture)

    def run_reserved(self, plan: GraspPlan, preshape: Sequence[int] | None,
                     close_gesture: Sequence[int] | None) -> Phase:
        """Execute ``plan`` with the hand gestures (6 values, 0..1000; None skips that hand
        step) after :meth:`reserve`. Returns the terminal phase; never raises: every fault,
        expected or not, ends the run as FAILED (or STOPPED) through ``on_phase``."""
        try:
            self.checkpoint("worker_started")
            self._sequence(plan, preshape, close_gesture)
            self._enter(Phase.DONE, "grasp done, holding")
        except _Stopped:
            self._halt_arm()
            self._enter(Phase.STOPPED, "stopped on request")
        except (SequenceError, TrajectoryRejected, BackendError) as error:
            self._halt_arm()
            cause = getattr(error, "cause", FailureCause.OTHER)
            self._enter(Phase.FAILED, str(error), failed_in=self.phase.value, cause=cause.value)
        except Exception as error:  # a bug must end the run visibly, never kill a thread silently
            self._on_exception(error)
            self._halt_arm()
            self._enter(Phase.FAILED, f"internal error: {type(error).__name__}: {error}",
                        failed_in=self.phase.value, cause=FailureCause.OTHER.value)
        finally:
            self.release()
        return self.phase

    def _halt_arm(self) -> None:
        try:
            self.backend.stop()
        except Exception as error:  # reported with the terminal phase by the caller's log
            self._on_exception(error)

    def _sequence(self, plan: GraspPlan, preshape, close_gesture) -> None:
        if self.hand is not None:
            self._enter(Phase.OPENING, "opening the hand")
            self._hand_step(lambda: self.hand.open(), (HandOutcome.REACHED,))
            if preshape is not None:
                self._enter(Phase.PRESHAPING, "pre-shaping the hand", gesture=list(preshape))
                self._hand_step(lambda: self.hand.close_to(preshape, self.config.force_limit,
                                                           self.config.preshape_timeout_s),
                                (HandOutcome.REACHED,))
        self._enter(Phase.APPROACHING, "moving to the pre-grasp pose",
                    duration_s=round(plan.approach.duration, 3))
        self._move(plan.approach)
        self._enter(Phase.DESCENDING, "moving to the grasp pose",
                    duration_s=round(plan.grasp.duration, 3))
        self._move(plan.grasp)
        if self.hand is not None and close_gesture is not None:
            self._enter(Phase.CLOSING, "closing the hand", gesture=list(close_gesture))
            self._hand_step(lambda: self.hand.close_to(close_gesture, self.config.force_limit,
                                                       self.config.close_timeout_s),
                            self.config.grasp_outcomes)
        self._enter(Phase.LIFTING, "lifting, hand holding", duration_s=round(plan.lift.duration, 3))
        self._move(plan.lift)

    def _check_stop(self) -> None:
        if self._stop.is_set():
            raise _Stopped()

    def _hand_step(self, action: Callable[[], object], accepted: Sequence[HandOutcome]) -> None:
        self._check_stop()
        try:
            result = action()
        except Exception as error:  # a bus fault, a refused value: abort, never leave the arm
            self._check_stop()  # a stop that interrupted the hand is a stop, not a fault
            raise SequenceError(f"hand {self.phase.value} failed: {type(error).__name__}: "
                                f"{error}") from error
        self._check_stop()
        outcome = getattr(result, "outcome", None)
        if outcome not in accepted:
            shown = outcome.value if isinstance(outcome, HandOutcome) else repr(outcome)
            cause = FailureCause.PHYSICAL if outcome in PHYSICAL_HAND_OUTCOMES \
                else FailureCause.OTHER
            raise SequenceError(f"hand {self.phase.value} ended {shown}, expected one of "
                                f"{[a.value for a in accepted]}", cause)

    def fresh_state(self):
        """The backend's state; raises :class:`SequenceError` when older than the timeout."""
        state = self.backend.state()
        age = self._clock() - state.stamp_s
        if age > self.config.state_timeout_s:
            raise SequenceError(f"joint states are stale ({age:.3f} s old, timeout "
                                f"{self.config.state_timeout_s} s): refusing to move")
        return state

    def _move(self, segment: SampledTrajectory) -> None:
        self._check_stop()
        state = self.fresh_state()
        tolerances = ControllerTolerances(start_tolerance=self.config.start_tolerance)
        check_controller_rules(segment, self.joint_names, state.positions, tolerances)
        self._check_stop()
        started = self._clock()
        self.backend.execute(segment)
        limit = segment.duration + self.config.motion_margin_s
        while True:
            self._check_stop()
            state = self.fresh_state()
            # Progress in trajectory time where the backend follows a speed scaling (a leg
            # at 30 % takes 1/0.3 as long and is no failure), else in wall time.
            progress = (self._clock() - started if state.time_from_start_s is None
                        else state.time_from_start_s)
            if state.result is not None:
                if not state.result.succeeded:
                    cause = FailureCause.PHYSICAL \
                        if state.result.outcome in PHYSICAL_MOTION_OUTCOMES else FailureCause.OTHER
                    raise SequenceError(f"{self.phase.value} ended {state.result}", cause)
                break
            if not state.active and progress >= segment.duration:
                break
            if progress > limit:
                raise SequenceError(f"{self.phase.value} did not finish within "
                                    f"{limit:.2f} s of trajectory time")
            self._stop.wait(self.config.poll_period_s)
        error = np.abs(state.positions - segment.final_positions)
        if error.max() > self.config.goal_tolerance:
            raise SequenceError(f"{self.phase.value} ended {error.max():.4f} rad from its goal "
                                f"(tolerance {self.config.goal_tolerance} rad)",
                                FailureCause.PHYSICAL)


class _Stopped(Exception):
    """Internal: the stop flag was seen."""
