"""IK speed and success on random reachable UR5 targets; prints one JSON object.

Targets come from FK of uniform random in-limit joints. ``near_seed``: the current joints
are the true ones plus N(0, 0.05 rad) (the driver's case); ``random_seed``: unrelated
current joints. Goal (issue 4): median <= 0.5 ms and p99 <= 5 ms.
"""
from __future__ import annotations

import argparse
import json
import platform
import time

import numpy as np

from mka_ur5_inspire.arm.ik import IkError, Ur5Ik
from mka_ur5_inspire.arm.robot_model import Ur5Model


def run(ik: Ur5Ik, model: Ur5Model, count: int, seed_noise: float | None, rng) -> dict:
    times, solved, residuals = [], 0, []
    for _ in range(count):
        truth = rng.uniform(ik.lower, ik.upper)
        current = truth + rng.normal(0.0, seed_noise, 6) if seed_noise is not None \
            else rng.uniform(ik.lower, ik.upper)
        target = model.fk_flange(truth)
        started = time.perf_counter()
        try:
            solution = ik.solve(target, current)
            solved += 1
            residuals.append(solution.position_error)
        except IkError:
            pass
        times.append(time.perf_counter() - started)
    ms = np.asarray(times) * 1e3
    return {"count": count, "solved_fraction": solved / count,
            "median_ms": round(float(np.median(ms)), 4), "p99_ms": round(float(np.percentile(ms, 99)), 4),
            "max_ms": round(float(ms.max()), 4),
            "max_position_residual_m": float(max(residuals)) if residuals else None}


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("--count", type=int, default=2000)
    parser.add_argument("--seed", type=int, default=0)
    args = parser.parse_args()
    rng = np.random.default_rng(args.seed)
    model = Ur5Model()
    ik = Ur5Ik(model)
    near = run(ik, model, args.count, 0.05, rng)
    far = run(ik, model, args.count, None, rng)
    print(json.dumps({
        "benchmark": "ik", "machine": platform.processor() or platform.machine(),
        "near_seed": near, "random_seed": far,
        "goal": {"median_ms": 0.5, "p99_ms": 5.0},
        "meets_goal": near["median_ms"] <= 0.5 and near["p99_ms"] <= 5.0,
    }))


if __name__ == "__main__":
    main()
