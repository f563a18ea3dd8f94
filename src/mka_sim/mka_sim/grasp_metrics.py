"""Functional grasp success (FGS) and 2D-to-physical contact consistency (TPC).

FGS (docs/design.md section 7, after the paper): a grasp succeeds when the hand holds the
tool lifted and stable for the whole hold time and the functional finger acts on the
functional part. Here that is read off :class:`HoldSample` s taken during the hold:
every sample has the tool at least ``min_lift_m`` above where it rested, the tool
slips at most ``max_slip_m`` over the hold, the hold lasted ``hold_s``, and the
functional finger touches the functional part's geom in at least ``contact_fraction``
of the samples.

TPC: the fraction of the 3 keypoints used for the grasp (role order) that lie inside
their role's functional contact region, a ball of radius ``region_radius_m`` around
the ground-truth contact point of that role (functional fingertip, little fingertip,
palm base).
"""
from __future__ import annotations

from dataclasses import dataclass
from typing import Sequence

import numpy as np


@dataclass(frozen=True)
class HoldSample:
    """One look at the held tool: ``time_s`` simulated time (s), ``lift_m`` height of the
    tool's centre of mass above its resting height (m), ``functional_contact`` the functional finger
    touches the functional part."""

    time_s: float
    lift_m: float
    functional_contact: bool


@dataclass(frozen=True)
class FgsConfig:
    """hold_s: required hold (s, the paper's 10 s); min_lift_m: minimum lift during the
    hold (m); max_slip_m: largest drop of the tool over the hold (m); contact_fraction:
    share of samples with functional-finger contact."""

    hold_s: float = 10.0
    min_lift_m: float = 0.05
    max_slip_m: float = 0.02
    contact_fraction: float = 0.9


@dataclass(frozen=True)
class FgsResult:
    """``success`` and, when it failed, ``reason`` (the first criterion that failed);
    ``held_s``, ``min_lift_m``, ``contact_fraction`` and ``slip_m`` (highest lift minus
    the last, m) are the figures the criteria compare. The criteria one by one: ``lifted``
    (every sample at least ``min_lift_m`` up), ``held`` (lifted for the whole ``hold_s``,
    slipping at most ``max_slip_m``), ``pressed`` (functional contact in at least
    ``contact_fraction`` of the samples); ``success`` is ``held and pressed``."""

    success: bool
    reason: str
    held_s: float
    min_lift_m: float
    contact_fraction: float
    slip_m: float = 0.0
    lifted: bool = False
    held: bool = False
    pressed: bool = False


def functional_grasp_success(samples: Sequence[HoldSample], config: FgsConfig = FgsConfig()
                             ) -> FgsResult:
    """Score the hold samples of one trial (ordered by time)."""
    if not samples:
        return FgsResult(False, "no hold samples (the grasp sequence did not finish)", 0.0, 0.0, 0.0)
    lifts = np.array([s.lift_m for s in samples])
    held_s = samples[-1].time_s - samples[0].time_s
    contact = float(np.mean([s.functional_contact for s in samples]))
    lowest = float(lifts.min())
    slip = float(lifts.max() - lifts[-1])

    long_enough = held_s >= config.hold_s - 1e-9
    lifted = lowest >= config.min_lift_m
    steady = slip <= config.max_slip_m
    held = lifted and long_enough and steady
    pressed = contact >= config.contact_fraction

    def result(reason: str) -> FgsResult:
        return FgsResult(not reason, reason, held_s, lowest, contact, slip, lifted, held, pressed)

    if not long_enough:
        return result(f"held {held_s:.2f} s < {config.hold_s} s")
    if not lifted:
        return result(f"tool dropped to {lowest:.3f} m lift (< {config.min_lift_m} m)")
    if not steady:
        return result(f"tool slipped {slip:.3f} m in the hand (> {config.max_slip_m} m)")
    if not pressed:
        return result(f"functional finger on the functional part in {contact:.0%} of the hold "
                      f"(< {config.contact_fraction:.0%})")
    return result("")


def contact_consistency(points: np.ndarray, ground_truth: np.ndarray,
                        region_radius_m: float = 0.02) -> float:
    """TPC of ``(3, 3)`` keypoints against the ``(3, 3)`` GT contact points (same frame, m).

    Non-finite keypoints count as misses.
    """
    points, ground_truth = np.asarray(points, dtype=float), np.asarray(ground_truth, dtype=float)
    if points.shape != (3, 3) or ground_truth.shape != (3, 3):
        raise ValueError(f"TPC needs (3, 3) keypoints and GT, got {points.shape} / {ground_truth.shape}")
    distance = np.linalg.norm(points - ground_truth, axis=1)
    hits = np.isfinite(distance) & (distance <= region_radius_m)
    return float(hits.sum()) / 3.0
