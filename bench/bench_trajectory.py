"""Full grasp plan speed: IK x3 + Ruckig segments (measured -> pre-grasp -> grasp -> lift)
+ dense joint-limit and workspace validation; prints one JSON object.

Grasps are random flange poses pointing down in front of the robot (x 0.35..0.6 m,
y -0.25..0.25 m, z 0.25..0.45 m, random yaw), pre-grasp 0.08 m above, from the home pose.
Goal (issue 4): median <= 5 ms at 125 Hz.
"""
from __future__ import annotations

import argparse
import json
import time

import numpy as np
from scipy.spatial.transform import Rotation

from mka_ur5_inspire.arm.ik import IkError
from mka_ur5_inspire.arm.planner import GraspPlanner, PlannerConfig
from mka_ur5_inspire.arm.robot_model import Ur5Model
from mka_ur5_inspire.arm.sim_backend import HOME_POSITIONS
from mka_ur5_inspire.arm.trajectory_checks import TrajectoryRejected


def random_grasp(rng) -> tuple[np.ndarray, np.ndarray]:
    grasp = np.eye(4)
    grasp[:3, :3] = (Rotation.from_euler("z", rng.uniform(-np.pi, np.pi))
                     * Rotation.from_euler("x", np.pi)).as_matrix()
    grasp[:3, 3] = rng.uniform((0.35, -0.25, 0.25), (0.6, 0.25, 0.45))
    pregrasp = grasp.copy()
    pregrasp[2, 3] += 0.08
    return pregrasp, grasp


def run(planner: GraspPlanner, count: int, rng) -> dict:
    home = np.array(HOME_POSITIONS)
    times, planned, samples = [], 0, []
    for _ in range(count):
        pregrasp, grasp = random_grasp(rng)
        started = time.perf_counter()
        try:
            plan = planner.plan_grasp(home, pregrasp, grasp)
            planned += 1
            samples.append(sum(len(s.times) for s in plan.segments))
        except (IkError, TrajectoryRejected):
            pass
        times.append(time.perf_counter() - started)
    ms = np.asarray(times) * 1e3
    return {"count": count, "planned_fraction": planned / count,
            "median_ms": round(float(np.median(ms)), 3), "p99_ms": round(float(np.percentile(ms, 99)), 3),
            "median_samples": int(np.median(samples)) if samples else 0}


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("--count", type=int, default=300)
    parser.add_argument("--seed", type=int, default=0)
    args = parser.parse_args()
    model = Ur5Model()
    results = {}
    for rate in (125.0, 500.0):
        planner = GraspPlanner(model, config=PlannerConfig(control_rate_hz=rate))
        results[f"{int(rate)}hz"] = run(planner, args.count, np.random.default_rng(args.seed))
    print(json.dumps({"benchmark": "grasp_plan", **results, "goal": {"median_ms_125hz": 5.0},
                      "meets_goal": results["125hz"]["median_ms"] <= 5.0}))


if __name__ == "__main__":
    main()
