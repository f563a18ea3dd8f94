"""Human-readable and JSON reports of what the cell did in each run (pure core).

A run is one task on one camera frame (a placement of the recording). The report lists
every run with its result and reason, then one line per result kind and the exit status
rule (:attr:`RunResult.acceptable`): 0 when every run completed, was only planned (the
driver may not move), missed in the world (the robot ran the grasp, the tool did not
follow) or was refused by a shipped limit with its reason; 1 when any run failed (or there
was none).
In the MuJoCo cell each run that moved also shows the simulated cell's judgement (tool
lifted, held, functional part pressed) and the report counts them; the judgement does not
enter the exit status: a run that moved and did not lift the tool is a result, not a
failure of the software.
"""
from __future__ import annotations

from collections import Counter
from dataclasses import asdict
from typing import Any, Sequence

import numpy as np

from mka_msgs_py.contract import KEYPOINT_ROLES
from mka_msgs_py.poses import xyz_quat_from_matrix
from mka_sim.judgement import Judgement

from .cell_monitor import RunResult, TaskOutcome


def _pose_text(matrix: np.ndarray | None) -> str:
    if matrix is None:
        return "—"
    xyz, quat = xyz_quat_from_matrix(matrix)
    return (f"xyz [{xyz[0]:+.3f} {xyz[1]:+.3f} {xyz[2]:+.3f}] m, "
            f"quat xyzw [{quat[0]:+.3f} {quat[1]:+.3f} {quat[2]:+.3f} {quat[3]:+.3f}]")


def format_outcome(outcome: TaskOutcome, base_frame: str) -> str:
    """A few lines describing one task: keypoints, KGT, plan, hand, timings, errors."""
    lines = [f"Task {outcome.task!r} on {_frame_text(outcome)}: {outcome.result.value.upper()}"
             f" — {outcome.summary}"]
    if outcome.keypoints is not None:
        lines.append(f"  keypoints ({outcome.keypoints_frame}):")
        for role, point in zip(KEYPOINT_ROLES, outcome.keypoints):
            lines.append(f"    {role:<18} [{point[0]:+.3f} {point[1]:+.3f} {point[2]:+.3f}] m")
    if outcome.rms_residual_m is not None:
        lines.append(f"  KGT residual       {outcome.rms_residual_m * 1000:.1f} mm RMS per point")
    if outcome.far_side_roles is not None:
        lines.append(f"  far-side points    {', '.join(outcome.far_side_roles) or 'none'} "
                     "(planned from the far side instead of the keypoint above)")
    lines.append(f"  wrist (tool0, {base_frame})  {_pose_text(outcome.wrist)}")
    lines.append(f"  pre-grasp                  {_pose_text(outcome.pregrasp)}")
    if outcome.plan_duration_s is not None:
        lines.append(f"  plan duration      {outcome.plan_duration_s:.2f} s")
    if outcome.hand_command is not None:
        lines.append(f"  hand closed shape  {outcome.hand_command}")
    if outcome.driver_phases:
        lines.append(f"  driver phases      {' -> '.join(outcome.driver_phases)}")
    if outcome.goal_error_rad is not None:
        lines.append(f"  arm vs plan goal   {outcome.goal_error_rad:.4f} rad (largest joint error)")
    if outcome.perception_timings_s:
        stages = ", ".join(f"{k} {v * 1000:.0f} ms" for k, v in outcome.perception_timings_s.items())
        lines.append(f"  perception         {stages}")
    if outcome.stage_latency_s:
        stages = ", ".join(f"{k} {v:.2f} s" for k, v in outcome.stage_latency_s.items())
        lines.append(f"  since task sent    {stages}")
    if outcome.judgement is not None:
        lines.append(f"  simulated cell     {judgement_text(outcome.judgement)}")
    if outcome.overlay_file:
        lines.append(f"  overlay            {outcome.overlay_file}")
    lines.extend(f"  error: {error}" for error in outcome.errors)
    return "\n".join(lines)


def _yes(flag: bool) -> str:
    return "yes" if flag else "no"


def judgement_text(judgement: Judgement) -> str:
    """One line: lifted / held / functional part pressed, and why it is not a functional grasp."""
    verdict = "a functional grasp" if judgement.fgs else judgement.reason
    return (f"tool lifted {_yes(judgement.lifted)}, held {_yes(judgement.held)}, functional "
            f"part pressed {_yes(judgement.pressed)} (lowest lift {judgement.min_lift_m:.3f} m, "
            f"pressed in {judgement.contact_fraction:.0%} of the hold): {verdict}")


def _frame_text(outcome: TaskOutcome) -> str:
    return "the live camera" if outcome.frame is None else f"frame {outcome.frame}"


def exit_status(outcomes: Sequence[TaskOutcome]) -> int:
    """0 when there were runs and every one is acceptable (:attr:`RunResult.acceptable`),
    else 1."""
    return 0 if outcomes and all(outcome.result.acceptable for outcome in outcomes) else 1


def summary_line(outcomes: Sequence[TaskOutcome]) -> str:
    """E.g. ``2/6 runs completed the grasp chain, 0 planned only, 4 refused by a shipped
    limit, 0 failed`` (``, 1 missed in the world`` when a grasp missed)."""
    counts = Counter(outcome.result for outcome in outcomes)
    missed = counts[RunResult.MISSED]
    return (f"{counts[RunResult.COMPLETED]}/{len(outcomes)} runs completed the grasp chain, "
            f"{counts[RunResult.PLANNED]} planned only, {counts[RunResult.REFUSED]} refused by "
            f"a shipped limit, {f'{missed} missed in the world, ' if missed else ''}"
            f"{counts[RunResult.FAILED]} failed")


def _table(outcomes: Sequence[TaskOutcome]) -> list[str]:
    """One line per run: frame, task, result, what the simulated cell judged (when it
    judged any run), the first error (the reason)."""
    width = max(len(outcome.task) for outcome in outcomes)
    judged = any(outcome.judgement is not None for outcome in outcomes)
    sim_head = f"{'lifted':<7}{'held':<5}{'pressed':<8}" if judged else ""
    lines = [f"  {'frame':<6} {'task':<{width}}  {'result':<10} {sim_head}reason"]
    for outcome in outcomes:
        frame = "live" if outcome.frame is None else str(outcome.frame)
        reason = outcome.errors[0] if outcome.errors else outcome.summary
        sim = ""
        if judged:
            j = outcome.judgement
            sim = (f"{_yes(j.lifted):<7}{_yes(j.held):<5}{_yes(j.pressed):<8}" if j is not None
                   else f"{'-':<7}{'-':<5}{'-':<8}")
        lines.append(f"  {frame:<6} {outcome.task:<{width}}  {outcome.result.value:<10} {sim}{reason}")
    return lines


def judgement_line(outcomes: Sequence[TaskOutcome]) -> str:
    """What the simulated cell judged over all runs ("" when it judged none)."""
    judged = [o.judgement for o in outcomes if o.judgement is not None]
    if not judged:
        return ""
    def count(key: str) -> int:
        return sum(getattr(judgement, key) for judgement in judged)

    return (f"simulated cell: of {len(judged)} runs that moved, {count('lifted')} lifted the "
            f"tool, {count('held')} held it for the hold, {count('pressed')} pressed the "
            f"functional part, {count('fgs')} functional grasps")


def format_report(outcomes: Sequence[TaskOutcome], base_frame: str) -> str:
    """The report the composed cell prints at the end: every run, a table, the summary."""
    if not outcomes:
        return "no runs\nexit status 1 (nothing ran)"
    body = "\n\n".join(format_outcome(outcome, base_frame) for outcome in outcomes)
    status = exit_status(outcomes)
    missed = any(outcome.result is RunResult.MISSED for outcome in outcomes)
    rule = (f"every run completed{', missed in the world' if missed else ''} or was refused "
            f"by a shipped limit" if status == 0 else "a run failed")
    judged = judgement_line(outcomes)
    return "\n".join([body, "", "Runs:", *_table(outcomes), "", summary_line(outcomes),
                      *([judged] if judged else []), f"exit status {status} ({rule})"])


def outcome_to_json(outcome: TaskOutcome) -> dict[str, Any]:
    """JSON-ready dict of one outcome (arrays and tuples as lists)."""
    def plain(value: Any) -> Any:
        if isinstance(value, RunResult):
            return value.value
        if isinstance(value, Judgement):
            return asdict(value)
        if isinstance(value, tuple):
            return list(value)
        return value.tolist() if isinstance(value, np.ndarray) else value

    data = {key: plain(value) for key, value in vars(outcome).items()}
    data["success"] = outcome.success
    data["goal_error_rad"] = outcome.goal_error_rad
    return data


def report_to_json(outcomes: Sequence[TaskOutcome]) -> dict[str, Any]:
    """The JSON report: every run, the counts per result, the summary line, the exit status."""
    counts = Counter(outcome.result.value for outcome in outcomes)
    return {"runs": [outcome_to_json(outcome) for outcome in outcomes],
            "counts": {result.value: counts[result.value] for result in RunResult
                       if result is not RunResult.RUNNING},
            "summary": summary_line(outcomes), "judged": judgement_line(outcomes),
            "exit_status": exit_status(outcomes)}
