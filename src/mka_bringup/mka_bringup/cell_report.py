"""Human-readable and JSON reports of what the cell did in each run (pure core).

A run is one task on one camera frame (a placement of the recording). The report lists
every run with its result and reason, then one line per result kind and the exit status
rule: 0 when every run completed, was only planned (the driver may not move) or was
refused by a shipped limit with its reason; 1 when any run failed (or there was none).
"""
from __future__ import annotations

from collections import Counter
from typing import Any, Sequence

import numpy as np

from mka_msgs_py.contract import KEYPOINT_ROLES
from mka_msgs_py.poses import xyz_quat_from_matrix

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
    if outcome.overlay_file:
        lines.append(f"  overlay            {outcome.overlay_file}")
    lines.extend(f"  error: {error}" for error in outcome.errors)
    return "\n".join(lines)


def _frame_text(outcome: TaskOutcome) -> str:
    return "the live camera" if outcome.frame is None else f"frame {outcome.frame}"


def exit_status(outcomes: Sequence[TaskOutcome]) -> int:
    """0 when there were runs and every one is acceptable (:attr:`RunResult.acceptable`),
    else 1."""
    return 0 if outcomes and all(outcome.result.acceptable for outcome in outcomes) else 1


def summary_line(outcomes: Sequence[TaskOutcome]) -> str:
    """E.g. ``2/6 runs completed the grasp chain, 0 planned only, 4 refused by a shipped
    limit, 0 failed``."""
    counts = Counter(outcome.result for outcome in outcomes)
    return (f"{counts[RunResult.COMPLETED]}/{len(outcomes)} runs completed the grasp chain, "
            f"{counts[RunResult.PLANNED]} planned only, {counts[RunResult.REFUSED]} refused by "
            f"a shipped limit, {counts[RunResult.FAILED]} failed")


def _table(outcomes: Sequence[TaskOutcome]) -> list[str]:
    """One line per run: frame, task, result, the first error (the reason)."""
    width = max(len(outcome.task) for outcome in outcomes)
    lines = [f"  {'frame':<6} {'task':<{width}}  {'result':<10} reason"]
    for outcome in outcomes:
        frame = "live" if outcome.frame is None else str(outcome.frame)
        reason = outcome.errors[0] if outcome.errors else outcome.summary
        lines.append(f"  {frame:<6} {outcome.task:<{width}}  {outcome.result.value:<10} {reason}")
    return lines


def format_report(outcomes: Sequence[TaskOutcome], base_frame: str) -> str:
    """The report the composed cell prints at the end: every run, a table, the summary."""
    if not outcomes:
        return "no runs\nexit status 1 (nothing ran)"
    body = "\n\n".join(format_outcome(outcome, base_frame) for outcome in outcomes)
    status = exit_status(outcomes)
    rule = ("every run completed or was refused by a shipped limit" if status == 0
            else "a run failed")
    return "\n".join([body, "", "Runs:", *_table(outcomes), "", summary_line(outcomes),
                      f"exit status {status} ({rule})"])


def outcome_to_json(outcome: TaskOutcome) -> dict[str, Any]:
    """JSON-ready dict of one outcome (arrays as nested lists)."""
    def plain(value: Any) -> Any:
        if isinstance(value, RunResult):
            return value.value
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
            "summary": summary_line(outcomes), "exit_status": exit_status(outcomes)}
