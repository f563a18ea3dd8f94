"""One MuJoCo cell that stands in for the real one: arm servos, hand registers, tools, judge.

The pure core of sim_cell_node (no rclpy). :class:`SimCellWorld` owns:

- the scene of the recording's tools (:mod:`.scene`) and its physics;
- :class:`MujocoArmPlant`, the arm's joint servos as the plant of the UR controller
  (:class:`~mka_ur5_inspire.arm.scaled_controller.ScaledController`);
- :class:`~.hand_bank.MujocoHandBank`, the Inspire registers of the simulated hand;
- the placements of the recording (:mod:`.recorded_placements`): :meth:`SimCellWorld.reset`
  puts the tools where frame ``k`` saw them, the arm at the closed loop's ``initial_arm``
  and the hand open, and lets the tools settle for the closed loop's ``settle_s`` (one
  start for mka-sim-eval's trials and this world);
- :class:`~.hold_judge.HoldJudge`, the judgement of each attempt.

:meth:`SimCellWorld.advance` steps physics in control periods (the hand's set-points move
and the judge samples in each). One re-entrant lock guards everything: the node's control
cycle, the register bank (served on another thread) and resets.
"""
from __future__ import annotations

import threading
from dataclasses import dataclass
from typing import Sequence

import mujoco
import numpy as np
from mka_grasp.gestures import GestureTable

from .closed_loop import ClosedLoopConfig
from .hand_bank import HandBankConfig, MujocoHandBank
from .hold_judge import AttemptState, HoldJudge, JudgeTarget
from .judgement import Judgement
from .physics import CellPhysics
from .recorded_placements import PlacementError, RecordedPlacements
from .scene import SceneConfig, build_scene
from .tools import find_task, load_tools


class MujocoArmPlant:
    """The simulated arm's joint servos behind the UR controller (UR_JOINTS order).

    A MuJoCo position servo pushes ``kp (target - q) - kv q_dot``: aimed at the desired
    position alone it lags a moving set-point by ``kv / kp * v`` (0.1 s of motion with the
    scene's gains, 0.15 rad at 1.5 rad/s). Like the UR controller's velocity feed-forward,
    the target is led by ``kv / kp`` times the desired velocity, which turns the servo into
    ``kp (q_d - q) + kv (v_d - q_dot)``: it tracks the trajectory to within its dynamics."""

    def __init__(self, physics: CellPhysics) -> None:
        self.physics = physics
        gains = physics.scene.config.arm
        self._lead_s = gains.kv / gains.kp

    def command(self, positions: np.ndarray, velocities: np.ndarray) -> None:
        self.physics.command_arm(np.asarray(positions) + self._lead_s * np.asarray(velocities))

    def measured(self) -> tuple[np.ndarray, np.ndarray]:
        return self.physics.arm_positions(), self.physics.arm_velocities()


@dataclass(frozen=True)
class WorldConfig:
    """control_period_s: how often the hand's set-points move and the judge may sample,
    simulated s."""

    control_period_s: float = 0.008


class SimCellWorld:
    """The simulated cell for the tools of ``placements`` (module docstring).

    ``judging``: the closed loop's configuration (``fgs``, ``sample_period_s``,
    ``min_contact_force_n``, ``scene``, and the start of every reset: ``initial_arm``,
    ``settle_s``); ``gestures``: the grasp_node gesture table (the task's functional finger).
    """

    def __init__(self, placements: RecordedPlacements, config: WorldConfig,
                 judging: ClosedLoopConfig, gestures: GestureTable,
                 hand: HandBankConfig = HandBankConfig()) -> None:
        if len(judging.initial_arm) != 6:
            raise ValueError(f"initial_arm needs 6 joint values (rad), got "
                             f"{list(judging.initial_arm)}")
        if not config.control_period_s > 0.0 or judging.settle_s < 0.0:
            raise ValueError("control_period_s must be > 0 and settle_s >= 0")
        self.placements, self.config, self.gestures = placements, config, gestures
        self.initial_positions = tuple(judging.initial_arm)
        """Arm joints after every reset (rad, UR_JOINTS order)."""
        self._settle_s = judging.settle_s
        self.lock = threading.RLock()
        self.tools = load_tools(judging.scene.tools_file or None)
        unknown = [tool for tool in placements.tools if tool not in self.tools]
        if unknown:
            raise PlacementError(f"{placements.path.name} places tools {unknown} that the "
                                 f"simulation does not know; known: {sorted(self.tools)}")
        scene_config = SceneConfig(**{**judging.scene.__dict__, "tools": placements.tools})
        self.scene = build_scene(scene_config)
        self.physics = CellPhysics(self.scene)
        self.arm = MujocoArmPlant(self.physics)
        self.hand = MujocoHandBank(self.physics, hand, self.lock, on_command=self._on_hand_command)
        self.judge = HoldJudge(judging.fgs, judging.sample_period_s, judging.min_contact_force_n)
        self.frame_index: int | None = None
        self.task = ""
        self.resets = 0
        self._goal_running = False

    @property
    def time(self) -> float:
        """Simulated time (s) since the world was built."""
        return self.physics.time

    def judge_target(self, task: str) -> JudgeTarget | None:
        """What to judge for ``task`` ("" = nothing); ValueError (with the known tasks) for
        a task the recording's tools or the gesture table do not have."""
        if not task:
            return None
        tools = {name: self.tools[name] for name in self.placements.tools}
        tool, spec = find_task(tools, task)
        return JudgeTarget.of(tool, spec, self.gestures.for_task(spec.name).finger)

    def reset(self, frame_index: int, task: str = "") -> None:
        """Tools at placement ``frame_index``, arm at its initial joints, hand open, tools
        settled; the next attempt is judged for ``task``. Checks both first and raises
        (:class:`PlacementError`, ValueError) without changing anything."""
        poses = self.placements.frame(frame_index)
        target = self.judge_target(task)
        with self.lock:
            physics = self.physics
            now = physics.data.time
            mujoco.mj_resetData(physics.model, physics.data)
            physics.data.time = now  # simulated time stays monotonic across resets
            physics.set_arm(self.initial_positions)
            self.hand.reset()
            for tool, pose in poses.items():
                physics.set_tool_pose(tool, pose)
            self._step(self._settle_s, observe=False)
            rest = float(physics.data.body(target.tool).xipos[2]) if target else 0.0
            self.judge.reset(target, rest)
            self._goal_running = False
            self.frame_index, self.task = frame_index, target.task if target else ""
            self.resets += 1

    def tool_pose(self, tool: str) -> np.ndarray:
        """4x4 pose of ``tool`` in base_link now."""
        with self.lock:
            return self.physics.tool_pose(tool)

    def advance(self, seconds: float) -> Judgement | None:
        """Step physics ``seconds`` forward; returns a judgement completed meanwhile."""
        with self.lock:
            return self._step(seconds, observe=True)

    def _step(self, seconds: float, observe: bool) -> Judgement | None:
        judged, remaining = None, seconds
        period = self.config.control_period_s
        while remaining > 1e-9:
            dt = min(period, remaining)
            self.hand.control_step(dt)
            self.physics.step(dt)
            remaining -= dt
            if observe:
                judged = self.judge.observe(self.physics) or judged
        return judged

    def goal_started(self) -> None:
        """An arm goal started: the robot moves."""
        with self.lock:
            self._goal_running = True
            self.judge.motion_started()

    def goal_ended(self) -> None:
        """An arm goal ended (any outcome): the robot is still from now."""
        with self.lock:
            self._goal_running = False
            self.judge.motion_ended(self.physics.time)

    def _on_hand_command(self) -> None:
        """A finger target changed: the hold window starts again from now (the robot's last
        command), or stays closed while an arm goal runs."""
        if self._goal_running:
            self.judge.motion_started()
        else:
            self.judge.motion_ended(self.physics.time)

    @property
    def attempt(self) -> AttemptState:
        return self.judge.state

    def arm_positions(self) -> Sequence[float]:
        with self.lock:
            return self.physics.arm_positions()
