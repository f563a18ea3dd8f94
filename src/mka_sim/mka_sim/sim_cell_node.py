"""sim_cell_node: the MuJoCo cell behind the real cell's interfaces (``ros2 run mka_sim sim_cell_node``).

Like URSim for the UR driver: driver_node runs unchanged against it, as on hardware.

- **Arm**: the UR ROS 2 driver's interface (:mod:`mka_ur5_inspire.arm.ros.controller_server`,
  the one fake_arm_node serves): FollowJointTrajectory on ``action_name`` with the
  scaled_joint_trajectory_controller's behaviour, ``/joint_states`` measured in physics,
  speed scaling, robot program state; the plant is the simulated arm's joint servos.
- **Hand**: the Inspire register bank of the simulated hand
  (:class:`~mka_sim.hand_bank.MujocoHandBank`) over Modbus TCP on 127.0.0.1:``hand_tcp_port``
  (0 = a free port, reported as ``hand_port``): driver_node uses ``hand.transport: modbus``,
  ``hand.host: 127.0.0.1``, ``hand.tcp_port``.
- **World**: the tools where frame ``frame_index`` of ``recording`` (an ``mka-sim-record``
  recording, the one fake_camera_node replays) placed them. ``frame_index`` and ``task``
  are applied when set: setting either resets the world (tools at that placement, arm at
  the closed loop's ``initial_arm``, hand open) and names the task whose attempt is judged; a bad
  value is refused with the reason and the world stays as it was.
- **Judgement** (:mod:`mka_sim.hold_judge`, the closed loop's metrics and the ``fgs``
  settings of the ``mka_sim_eval`` section of ``eval_config``): reported on /diagnostics
  when a hold completes — ``lifted``, ``held``, ``pressed``, ``fgs``, ``judgement_reason``,
  ``min_lift_m``, ``slip_m``, ``contact_fraction``, ``judged_at_ns`` and ``judged_reset_ns``
  (the ROS time of the reset it belongs to). Every status also carries ``frame_index``,
  ``task``, ``reset_stamp_ns``, ``attempt`` (idle, moving, holding, judged), ``sim_time_s``,
  ``realtime_factor`` and ``hand_port``, at least once a second.

Physics runs at wall-clock speed in the control timer (``publish_rate_hz``), catching up at
most ``max_catch_up_s`` per cycle; the trajectory controller keeps simulated time, so a
slow machine slows the motions down instead of failing them.
"""
from __future__ import annotations

import sys
import time
from dataclasses import dataclass
from typing import Any

from rcl_interfaces.msg import SetParametersResult
from rclpy.node import Node

from mka_grasp.errors import GestureError
from mka_grasp.gestures import load_gestures
from mka_msgs_py.config import node_parameters
from mka_msgs_py.contract import UR_JOINTS
from mka_msgs_py.diagnostics import OK, WARN
from mka_msgs_py.node_tools import DiagnosticsReporter, declare_config, run_node_main
from mka_ur5_inspire.arm.ros.controller_server import (LIVE_INPUTS, ControllerServer,
                                                       ControllerServerConfig)
from mka_ur5_inspire.arm.scaled_controller import ScaledController
from mka_ur5_inspire.hand.sim_modbus import ModbusHandServer

from .closed_loop import load_closed_loop_config
from .hand_bank import HandBankConfig
from .judgement import Judgement
from .recorded_placements import PlacementError, load_placements
from .sim_world import SimCellWorld, WorldConfig
from .tools import ToolSpecError


@dataclass(frozen=True)
class SimCellConfig:
    """recording: rosbag2 folder written by ``mka-sim-record`` (its ground_truth.json
    holds the placements); frame_index / task: the placement and the judged task, applied
    when set ("" = judge nothing); eval_config: parameter YAML whose ``mka_sim_eval``
    section gives the judgement (``fgs``, ``sample_period_s``, ``min_contact_force_n``)
    and the scene, as mka-sim-eval uses them; grasp_file: grasp_node's parameter file (its
    gesture table names each task's functional finger); hand_tcp_port: Modbus TCP port of
    the hand on 127.0.0.1 (0 = a free one); max_catch_up_s: most simulated time one control
    cycle steps (s)."""

    recording: str = ""
    frame_index: int = 0
    task: str = ""
    eval_config: str = "sim.yaml"
    grasp_file: str = "grasp.yaml"
    hand_tcp_port: int = 50600
    max_catch_up_s: float = 0.05


LIVE_WORLD = ("frame_index", "task")


class SimCellNode(Node):
    """Thin adapter: the UR driver interface, the hand's Modbus server and the judgement's
    diagnostics over a :class:`SimCellWorld`."""

    def __init__(self, **kwargs: Any) -> None:
        super().__init__("sim_cell_node", **kwargs)
        self.interface = declare_config(self, ControllerServerConfig, live=LIVE_INPUTS)
        self.config = config = declare_config(self, SimCellConfig, live=LIVE_WORLD)
        world_config = declare_config(self, WorldConfig)
        hand_config = declare_config(self, HandBankConfig, prefix="hand.")
        self.diagnostics = DiagnosticsReporter(self, hardware_id="mujoco_cell")
        if not config.recording:
            raise PlacementError("parameter recording is empty: name the mka-sim-record "
                                 "recording whose placements to simulate")
        grasp = node_parameters(config.grasp_file, "grasp_node")
        self.world = SimCellWorld(load_placements(config.recording), world_config,
                                  load_closed_loop_config(config.eval_config),
                                  load_gestures(grasp["gestures_file"]), hand_config)
        self._lock = self.world.lock
        self._reset_stamp_ns = 0
        self._reset(config.frame_index, config.task)  # a bad start-up value ends the node
        self.controller = ScaledController(UR_JOINTS, self.world.initial_positions,
                                           self.interface.defaults, self.world.arm)
        self.server = ControllerServer(self, self.interface, self.controller, self.diagnostics,
                                       self._lock, on_goal_event=self._on_goal_event,
                                       clock=lambda: self.world.time)
        self.hand_server = ModbusHandServer(self.world.hand, port=config.hand_tcp_port)
        self.diagnostics.set_state("hand_port", self.hand_server.port)
        self.add_on_set_parameters_callback(self._on_set_parameters)
        self._wall = self._wall_start = time.monotonic()
        self._stepped_s = 0.0
        self.create_timer(1.0 / self.interface.publish_rate_hz, self._tick)
        self.diagnostics.report(OK, f"ready: {self.world.placements.path.name}, "
                                f"{self.world.placements.count} placements of "
                                f"{list(self.world.placements.tools)}, hand on "
                                f"127.0.0.1:{self.hand_server.port}")

    # --- world ----------------------------------------------------------------------------

    def _reset(self, frame_index: int, task: str) -> None:
        self.world.reset(frame_index, task)
        self._reset_stamp_ns = self.get_clock().now().nanoseconds
        state = self.diagnostics.set_state
        state("frame_index", self.world.frame_index)
        state("task", self.world.task)
        state("reset_stamp_ns", self._reset_stamp_ns)
        state("resets", self.world.resets)
        state("attempt", self.world.attempt.value)

    def _on_set_parameters(self, parameters) -> SetParametersResult:
        values = {p.name: p.value for p in parameters}
        with self._lock:
            try:
                self.server.apply_inputs({k: v for k, v in values.items() if k in LIVE_INPUTS})
                if any(name in values for name in LIVE_WORLD):
                    frame = values.get("frame_index", self.world.frame_index)
                    task = values.get("task", self.world.task)
                    if not isinstance(task, str):
                        raise ValueError(f"task must be a string, got {task!r}")
                    self._reset(frame, task)  # checks first: a refusal changes nothing
                    self.server.reset(self.world.initial_positions)
                    self.diagnostics.report(OK, f"world reset to placement {frame}"
                                            f"{f', judging {self.world.task}' if task else ''}")
            except (PlacementError, ToolSpecError, GestureError, ValueError, TypeError) as error:
                self.diagnostics.report(WARN, f"refused {sorted(values)}: {error}")
                return SetParametersResult(successful=False, reason=str(error))
        return SetParametersResult(successful=True)

    def _on_goal_event(self, event: str, values) -> None:
        if event == "started":
            self.world.goal_started()
        else:
            self.world.goal_ended()

    # --- control cycle ----------------------------------------------------------------

    def _tick(self) -> None:
        now = time.monotonic()
        with self._lock:
            step_s = min(now - self._wall, self.config.max_catch_up_s)
            self._wall = now
            judgement = self.world.advance(step_s)
            self._stepped_s += step_s
            self.server.cycle(self.world.time)
            state = self.diagnostics.set_state
            state("attempt", self.world.attempt.value)
            state("sim_time_s", round(self.world.time, 3))
            wall = now - self._wall_start
            if wall > 0.0:
                state("realtime_factor", round(self._stepped_s / wall, 3))
        if judgement is not None:
            self._report_judgement(judgement)

    def _report_judgement(self, judgement: Judgement) -> None:
        values = {**judgement.values(), "judged_at_ns": self.get_clock().now().nanoseconds,
                  "judged_reset_ns": self._reset_stamp_ns}
        verdict = "functional grasp" if judgement.fgs else judgement.reason
        self.diagnostics.report(OK, f"judged {judgement.task}: lifted={judgement.lifted} "
                                f"held={judgement.held} pressed={judgement.pressed} ({verdict})",
                                values)

    def destroy_node(self) -> None:
        """Stop the hand's server and destroy the action server with the node."""
        self.hand_server.close()
        self.server.destroy()
        super().destroy_node()


def main(args: list[str] | None = None) -> int:
    return run_node_main(SimCellNode, "sim_cell_node", args)


if __name__ == "__main__":
    sys.exit(main())
