"""cell: the whole MKA cell in one process (``ros2 run mka_bringup cell``).

Composes fake_camera_node (bag replay) → keypoint_node → grasp_node → driver_node → the
robot in one process, each node spun by its own executor thread (:class:`NodeSpinners`),
with every parameter from the YAML files named in ``config/cell.yaml``. The robot is the
``world``: ``mujoco`` (the default) is sim_cell_node, the MuJoCo cell placed as the
recording was, whose UR driver interface and Modbus Inspire hand driver_node drives
exactly as on hardware (``hand.transport: modbus`` on the sim's port); ``fake_arm`` is
fake_arm_node with the byte-level virtual hand inside driver_node (fast, nothing to grasp).

Then it plays the scenario: wait for joint states, arm the driver if asked, and run every
task on every frame of the recording in turn (``every_frame``): have fake_camera_node serve
that one frame (its ``frame_index`` parameter), wait until keypoint_node reports a complete
frame pair stamped at or after the moment the camera started serving it (its
``newest_pair_stamp_ns`` diagnostic value; stamps, not sleeps); before each task reset the
MuJoCo world to that placement with that task (sim_cell_node's ``frame_index`` and
``task``, set atomically); send the task and follow it to its end
(:class:`~mka_bringup.cell_monitor.TaskMonitor`); after a run that moved the robot, wait
for the simulated cell's judgement of the hold (lifted, held, functional part pressed).
It prints a report and writes the report (text + JSON), one overlay PNG per run and a
rosbag2 recording of every topic to the output folder. ``--real`` leaves out the fake
camera and the simulated robot, so the same graph runs against the RealSense and the UR
driver; it never arms the driver unless ``--enable-motion`` is given. Ctrl-C shuts
everything down cleanly.
"""
from __future__ import annotations

import argparse
import enum
import json
import sys
import threading
import time
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Optional

import cv2
import numpy as np
import rclpy
import yaml
from diagnostic_msgs.msg import DiagnosticArray
from geometry_msgs.msg import PoseArray, PoseStamped
from rclpy.executors import ExternalShutdownException, SingleThreadedExecutor
from rclpy.signals import SignalHandlerOptions
from rclpy.node import Node
from rclpy.parameter import Parameter
from rcl_interfaces.srv import SetParametersAtomically
from sensor_msgs.msg import Image, JointState
from std_msgs.msg import String
from std_srvs.srv import SetBool
from trajectory_msgs.msg import JointTrajectory

from mka_msgs_py.config import resolve_config
from mka_msgs_py.contract import (BASE_FRAME, HAND_COMMAND_TOPIC, JOINT_STATES_TOPIC,
                                  KEYPOINTS_DEBUG_TOPIC, KEYPOINTS_TOPIC, PREGRASP_POSE_TOPIC,
                                  TASK_TOPIC, WRIST_POSE_TOPIC)
from mka_msgs_py.diagnostics import RepeatFilter, status_level, status_values
from mka_msgs_py.images import image_to_numpy, to_rgb
from mka_msgs_py.message_types import message_class
from mka_msgs_py.node_tools import (declare_config, freeze_startup_heap, install_signal_halt,
                                    spin_until_shutdown, task_qos)
from mka_msgs_py.poses import pose_array_to_keypoints, pose_to_matrix
from mka_msgs_py.stamps import stamp_to_ns
from mka_sim.judgement import Judgement

from .cell_monitor import RunResult, TaskMonitor, TaskOutcome
from .cell_report import exit_status, format_report, report_to_json
from .launch_plan import LOOPBACK

DEFAULT_CONFIG = "cell.yaml"


class World(str, enum.Enum):
    """What stands behind driver_node without ``--real``."""

    MUJOCO = "mujoco"      # sim_cell_node: the MuJoCo cell, driven over its real interfaces
    FAKE_ARM = "fake_arm"  # fake_arm_node + the virtual hand in driver_node's process


@dataclass
class CellConfig:
    """The ``cell`` node's parameters (``cell: ros__parameters:`` in config/cell.yaml).

    params_files: parameter YAML files of the composed nodes, loaded before cell.yaml.
    real_params_files: the same for ``--real``: no fake-camera, fake-arm or demo files.
    tasks: task sentences sent one after the other.
    every_frame: run every task on every frame of fake_camera_node's recording, one frame
        after the other (in an ``mka-sim-record`` recording each frame is a placement);
        false, or with ``--real``: run the tasks once on whatever the camera streams.
    enable_motion: call ``<driver>/enable_motion`` before the first task (fake arm only
        unless ``--enable-motion`` on the command line).
    startup_timeout_s / task_timeout_s: how long to wait for the graph / for one task.
    frame_timeout_s: how long to wait for a frame to be served and to reach keypoint_node.
    overlay_timeout_s: how long to wait, after a run, for the overlay of its keypoints.
    output_dir: where the report, overlays and output recording go ("" = no files).
    record: write the rosbag2 recording of every topic.
    world: ``mujoco`` or ``fake_arm`` (:class:`World`); ignored with ``--real``.
    sim_node: sim_cell_node's name. judgement_timeout_s: how long to wait, after a run
        that moved, for the simulated cell's judgement (its hold is ``fgs.hold_s`` of
        config/sim.yaml, 10 s, from the robot's last command).
    """

    params_files: tuple = ("perception.yaml", "grasp.yaml", "driver.yaml", "fake_arm.yaml",
                           "fake_camera.yaml", "sim.yaml", "cell_demo.yaml")
    real_params_files: tuple = ("perception.yaml", "grasp.yaml", "driver.yaml")
    tasks: tuple = ("Press Drill", "Hold Drill")
    every_frame: bool = True
    enable_motion: bool = True
    startup_timeout_s: float = 60.0
    task_timeout_s: float = 120.0
    frame_timeout_s: float = 30.0
    overlay_timeout_s: float = 5.0
    output_dir: str = "out/cell"
    record: bool = True
    camera_node: str = "/fake_camera_node"
    driver_node: str = "/driver_node"
    perception_node: str = "/keypoint_node"
    grasp_node: str = "/grasp_node"
    planned_trajectory_topic: str = "/driver_node/planned_trajectory"
    base_frame: str = BASE_FRAME
    world: str = World.MUJOCO.value
    sim_node: str = "/sim_cell_node"
    judgement_timeout_s: float = 30.0


class CellInterrupted(Exception):
    """rclpy was shut down (Ctrl-C, SIGTERM) while the scenario waited."""


class FrameNotServed(RuntimeError):
    """fake_camera_node refused or never confirmed serving a frame; the message says why."""


class WorldNotReset(RuntimeError):
    """sim_cell_node refused or never answered a reset; the message says why."""


def wait_until(node: Node, condition, timeout_s: float, period_s: float = 0.05) -> bool:
    """Poll ``condition`` until true or ``timeout_s``; raises :class:`CellInterrupted` as
    soon as the node's context is shut down, so a signal always ends the scenario."""
    deadline = time.monotonic() + timeout_s
    while time.monotonic() < deadline:
        if not node.context.ok():
            raise CellInterrupted()
        if condition():
            return True
        time.sleep(period_s)
    return bool(condition())


def _node_classes(real: bool, world: World) -> list[type]:
    """The nodes to build, in order: the simulated cell before driver_node, whose hand
    connects to it when it is built."""
    from mka_perception.fake_camera_node import FakeCameraNode
    from mka_perception.keypoint_node import KeypointNode
    from mka_ur5_inspire.driver_node import DriverNode
    from mka_ur5_inspire.fake_arm_node import FakeArmNode

    from mka_grasp.grasp_node import GraspNode

    core = [KeypointNode, GraspNode, DriverNode]
    if real:
        return core
    if world is World.MUJOCO:
        from mka_sim.sim_cell_node import SimCellNode
        return [FakeCameraNode, SimCellNode, *core]
    return [FakeCameraNode, *core, FakeArmNode]


class CellSupervisor(Node):
    """Sends the tasks, follows each through the cell and keeps what the nodes publish."""

    def __init__(self, **kwargs: Any) -> None:
        super().__init__("cell", **kwargs)
        self.config = declare_config(self, CellConfig)
        self.world = World(self.config.world)  # checked by cell_world() before any node
        self._lock = threading.Lock()
        self.monitor: Optional[TaskMonitor] = None
        self._overlays: dict[int, np.ndarray] = {}
        self.joint_states_seen = False
        self.camera_state: dict[str, str] = {}
        self.newest_pair_stamp_ns: Optional[int] = None
        self.judgement_values: dict[str, str] = {}
        self._diagnostic_updates = RepeatFilter()
        self._task_pub = self.create_publisher(String, TASK_TOPIC, task_qos())
        self._enable = self.create_client(SetBool, f"{self.config.driver_node}/enable_motion")
        self._camera_parameters = self.create_client(
            SetParametersAtomically, f"{self.config.camera_node}/set_parameters_atomically")
        self._sim_parameters = self.create_client(
            SetParametersAtomically, f"{self.config.sim_node}/set_parameters_atomically") \
            if self.world is World.MUJOCO else None
        sub = self.create_subscription
        sub(PoseArray, KEYPOINTS_TOPIC, self._on_keypoints, 10)
        sub(PoseStamped, WRIST_POSE_TOPIC, lambda m: self._on_pose("wrist", m), 10)
        sub(PoseStamped, PREGRASP_POSE_TOPIC, lambda m: self._on_pose("pregrasp", m), 10)
        sub(JointState, HAND_COMMAND_TOPIC, self._on_hand, 10)
        sub(JointTrajectory, self.config.planned_trajectory_topic, self._on_trajectory, 10)
        sub(JointState, JOINT_STATES_TOPIC, self._on_joint_state, 10)
        sub(DiagnosticArray, "/diagnostics", self._on_diagnostics, 100)
        sub(Image, KEYPOINTS_DEBUG_TOPIC, self._on_overlay, 10)

    def _with_monitor(self, action) -> None:
        with self._lock:
            if self.monitor is not None:
                action(self.monitor)

    def _on_keypoints(self, msg: PoseArray) -> None:
        try:
            stamp = stamp_to_ns(msg.header.stamp)
        except ValueError:
            return  # not a normalised stamp: it names no frame of the camera
        self._with_monitor(lambda m: m.on_keypoints(pose_array_to_keypoints(msg),
                                                    msg.header.frame_id, stamp))

    def _on_pose(self, kind: str, msg: PoseStamped) -> None:
        try:  # the driver's own conversion, so the monitor matches its request_stamp_ns
            stamp = stamp_to_ns(msg.header.stamp)
        except ValueError:
            return  # the driver drops such a request too, and says so
        self._with_monitor(lambda m: m.on_pose(kind, pose_to_matrix(msg.pose), stamp))

    def _on_hand(self, msg: JointState) -> None:
        self._with_monitor(lambda m: m.on_hand_command(msg.position))

    def _on_trajectory(self, msg: JointTrajectory) -> None:
        if not msg.points:
            return
        last = msg.points[-1]
        duration = last.time_from_start.sec + last.time_from_start.nanosec * 1e-9
        self._with_monitor(lambda m: m.on_trajectory(duration, last.positions))

    def _on_joint_state(self, msg: JointState) -> None:
        self.joint_states_seen = True
        self._with_monitor(lambda m: m.on_joint_state(msg.position))

    def _on_overlay(self, msg: Image) -> None:
        try:
            stamp = stamp_to_ns(msg.header.stamp)
        except ValueError:
            return
        with self._lock:  # keyed by the colour frame's stamp, shared with its keypoints
            self._overlays[stamp] = to_rgb(image_to_numpy(msg), msg.encoding)

    def _on_diagnostics(self, msg: DiagnosticArray) -> None:
        for status in msg.status:
            values = status_values(status)
            if status.name == self.config.camera_node:
                self.camera_state = dict(values)
            elif status.name == self.config.perception_node and \
                    "newest_pair_stamp_ns" in values:
                self.newest_pair_stamp_ns = int(values["newest_pair_stamp_ns"])
            elif status.name == self.config.sim_node and "judged_at_ns" in values:
                self.judgement_values = dict(values)
            if self._diagnostic_updates.is_new(status):  # not a periodic repeat
                self._with_monitor(lambda m: m.on_diagnostic(
                    status.name, status_level(status), status.message, status_values(status)))

    def arm(self, timeout_s: float, retry_s: float = 0.2) -> bool:
        """Enable motion on the driver; True when the driver confirmed. The driver refuses
        until its arm and hand are ready (fresh joint states), so a refusal is retried
        every ``retry_s`` until ``timeout_s``; the last reason is logged."""
        if not self._enable.wait_for_service(timeout_sec=timeout_s):
            self.get_logger().error(f"{self._enable.srv_name} not available")
            return False
        deadline = time.monotonic() + timeout_s
        while True:
            future = self._enable.call_async(SetBool.Request(data=True))
            if not wait_until(self, future.done, max(0.0, deadline - time.monotonic())):
                return False
            response = future.result()
            if response.success:
                return True
            if time.monotonic() + retry_s > deadline:
                self.get_logger().error(f"driver refused to arm: {response.message}")
                return False
            time.sleep(retry_s)

    def recorded_frames(self, timeout_s: float) -> Optional[int]:
        """How many frames fake_camera_node's recording holds (from its diagnostics)."""
        wait_until(self, lambda: "frames" in self.camera_state, timeout_s)
        frames = self.camera_state.get("frames")
        return None if frames is None else int(frames)

    def _set_parameters(self, client, values: dict[str, Any], timeout_s: float,
                        error: type[Exception], what: str) -> int:
        """Set ``values`` at once on the node behind ``client`` (its
        set_parameters_atomically service); returns the ROS time (ns) just before the
        request. Raises ``error`` saying ``what`` was asked and why it was not done."""
        if not client.wait_for_service(timeout_sec=timeout_s):
            raise error(f"{client.srv_name} not available")
        requested_ns = self.get_clock().now().nanoseconds
        future = client.call_async(SetParametersAtomically.Request(parameters=[
            Parameter(name, value=value).to_parameter_msg() for name, value in values.items()]))
        if not wait_until(self, future.done, timeout_s):
            raise error(f"{what}: no answer")
        result = future.result().result
        if not result.successful:
            raise error(f"{what}: refused: {result.reason}")
        return requested_ns

    def serve_frame(self, index: int, timeout_s: float) -> int:
        """Have fake_camera_node serve recorded frame ``index``; returns the stamp (ns) from
        which on it serves it (``serving_since_ns``). Raises :class:`FrameNotServed`."""
        requested_ns = self._set_parameters(self._camera_parameters, {"frame_index": index},
                                            timeout_s, FrameNotServed,
                                            f"fake_camera_node, frame_index {index}")

        def serving() -> Optional[int]:  # this selection's report: started after the request
            state = self.camera_state
            if state.get("frame_index") == str(index) and \
                    int(state.get("serving_since_ns", -1)) >= requested_ns:
                return int(state["serving_since_ns"])
            return None
        if not wait_until(self, lambda: serving() is not None, timeout_s):
            raise FrameNotServed(f"fake_camera_node never reported serving frame {index}")
        return serving()

    def reset_world(self, frame: int, task: str, timeout_s: float) -> int:
        """Reset the MuJoCo world to placement ``frame``, judging ``task``; returns the ROS
        time (ns) just before the request (the reset's report carries a later stamp).
        Raises :class:`WorldNotReset`."""
        if self._sim_parameters is None:
            raise WorldNotReset(f"cell.world is {self.world.value}: there is no MuJoCo world")
        return self._set_parameters(self._sim_parameters, {"frame_index": frame, "task": task},
                                    timeout_s, WorldNotReset,
                                    f"sim_cell_node, reset to frame {frame}, task {task!r}")

    def judgement_after(self, reset_ns: int, after_ns: int, timeout_s: float
                        ) -> Optional[Judgement]:
        """The simulated cell's judgement of the attempt since the reset requested at
        ``reset_ns``, completed at or after ``after_ns`` (ROS time, ns); None when none
        came within ``timeout_s``. Raises ValueError for a malformed judgement."""
        def current() -> Optional[dict[str, str]]:
            values = self.judgement_values
            if values and int(values.get("judged_reset_ns", -1)) >= reset_ns and \
                    int(values["judged_at_ns"]) >= after_ns:
                return values
            return None
        if not wait_until(self, lambda: current() is not None, timeout_s):
            return None
        return Judgement.from_values(current())

    def perception_has_frames_since(self, stamp_ns: int, timeout_s: float) -> bool:
        """Wait until keypoint_node reports a complete pair stamped at or after ``stamp_ns``."""
        return wait_until(self, lambda: self.newest_pair_stamp_ns is not None
                          and self.newest_pair_stamp_ns >= stamp_ns, timeout_s)

    def _new_monitor(self, task: str, frame: Optional[int], min_stamp_ns: int) -> TaskMonitor:
        names = {"perception": self.config.perception_node, "grasp": self.config.grasp_node,
                 "driver": self.config.driver_node}
        return TaskMonitor(task, names, frame=frame, min_stamp_ns=min_stamp_ns)

    def run_task(self, task: str, timeout_s: float, frame: Optional[int] = None,
                 min_stamp_ns: int = 0) -> TaskOutcome:
        """Send ``task`` and block until the cell finished it (or the timeout)."""
        with self._lock:
            self.monitor = self._new_monitor(task, frame, min_stamp_ns)
        self._task_pub.publish(String(data=task))
        wait_until(self, lambda: self.monitor.outcome.finished, timeout_s)
        with self._lock:
            if not self.monitor.outcome.finished:
                self.monitor.timeout()
            outcome, self.monitor = self.monitor.outcome, None
        return outcome

    def not_sent(self, task: str, frame: Optional[int], reason: str) -> TaskOutcome:
        """The outcome of a run whose task could not be sent, and why."""
        monitor = self._new_monitor(task, frame, 0)
        monitor.not_sent(reason)
        return monitor.outcome

    def overlay_for(self, outcome: TaskOutcome, timeout_s: float) -> Optional[np.ndarray]:
        """The keypoint overlay of the frame ``outcome``'s keypoints came from, if it came."""
        stamp = outcome.keypoints_stamp_ns
        if stamp is None:
            return None
        wait_until(self, lambda: stamp in self._overlays, timeout_s)
        with self._lock:
            overlay = self._overlays.get(stamp)
            self._overlays.clear()
        return overlay


IMAGE_QUEUE = 10
MESSAGE_QUEUE = 1000


class TopicRecorder:
    """Writes every topic of the graph, as raw CDR, into a new rosbag2 folder.

    Queues are deep for small messages (joint states come at 125 Hz and a busy process
    must not drop them) and short for images (about 1 MB each).
    """

    def __init__(self, node: Node, path: Path) -> None:
        from mka_msgs_py.recording import RecordingWriter

        self._node = node
        self._writer = RecordingWriter(path).__enter__()
        self._lock = threading.Lock()
        self._open = True
        self._subscribed: set[str] = set()

    def subscribe_all(self) -> None:
        """Subscribe to every topic currently in the graph that is not recorded yet."""
        for topic, types in self._node.get_topic_names_and_types():
            if topic in self._subscribed or not types or topic.startswith("/rosout"):
                continue
            msgtype = types[0]
            try:
                cls = message_class(msgtype)
            except (ImportError, AttributeError, ValueError):
                continue
            depth = IMAGE_QUEUE if msgtype == "sensor_msgs/msg/Image" else MESSAGE_QUEUE
            self._node.create_subscription(cls, topic, self._keeper(topic, msgtype), depth,
                                           raw=True)
            self._subscribed.add(topic)

    def _keeper(self, topic: str, msgtype: str):
        def keep(data: bytes) -> None:
            with self._lock:
                if self._open:
                    self._writer.write_cdr(topic, msgtype, data, time.time_ns())
        return keep

    def close(self) -> None:
        with self._lock:
            if self._open:
                self._open = False
                self._writer.__exit__(None, None, None)


class NodeSpinners:
    """Spins every node of the cell in its own executor and thread, in this one process.

    One shared executor rebuilds the wait set of every node on each wake-up; with joint
    states at 125 Hz that Python work starves the GIL and slows perception several
    times over. Per-node executors wait in C, wake only for their own node, and a long
    inference in keypoint_node never delays the arm's joint states.
    """

    def __init__(self) -> None:
        self._executors: list[SingleThreadedExecutor] = []
        self._threads: list[threading.Thread] = []

    def start(self, nodes: list[Node]) -> None:
        for node in nodes:
            executor = SingleThreadedExecutor()
            executor.add_node(node)
            thread = threading.Thread(target=spin_until_shutdown, args=(executor,),
                                      name=f"spin-{node.get_name()}", daemon=True)
            thread.start()
            self._executors.append(executor)
            self._threads.append(thread)

    def shutdown(self) -> None:
        for executor in self._executors:
            executor.shutdown(timeout_sec=2.0)
        for thread in self._threads:
            thread.join(timeout=2.0)


def cell_parameters(config_path: Path) -> dict[str, Any]:
    """The ``cell: ros__parameters:`` mapping of the cell YAML (empty when it has none)."""
    data = yaml.safe_load(config_path.read_text()) or {}
    return dict(data.get("cell", {}).get("ros__parameters", {}))


def params_files(config_path: Path, real: bool) -> list[Path]:
    """The parameter files to load, in order: the cell YAML's ``params_files`` (or
    ``real_params_files`` with ``--real``), then the cell YAML itself."""
    key = "real_params_files" if real else "params_files"
    names = cell_parameters(config_path).get(key, getattr(CellConfig, key))
    return [resolve_config(name) for name in names] + [config_path]


def parse_args(argv: Optional[list[str]]) -> tuple[argparse.Namespace, list[str]]:
    parser = argparse.ArgumentParser(prog="cell", description=__doc__.split("\n\n")[0])
    parser.add_argument("--config", default=DEFAULT_CONFIG, help="cell YAML (name or path)")
    parser.add_argument("--bag", help="recording to replay (overrides fake_camera_node.bag_path)")
    parser.add_argument("--checkpoint", help="CMKA checkpoint (overrides keypoint_node.checkpoint)")
    parser.add_argument("--task", action="append", help="task sentence; repeat for several")
    parser.add_argument("--real", action="store_true",
                        help="real camera and UR driver: no fake_camera_node / fake_arm_node")
    parser.add_argument("--enable-motion", action="store_true",
                        help="with --real: arm the driver (the real robot WILL move)")
    parser.add_argument("--output", help="output folder (overrides cell.output_dir)")
    parser.add_argument("--world", choices=[w.value for w in World],
                        help="robot behind the driver without --real (overrides cell.world)")
    return parser.parse_known_args(argv)


def cell_world(config_path: Path, args: argparse.Namespace) -> World:
    """The world to build: ``--world``, else the cell YAML's ``world``, else the default."""
    name = args.world or cell_parameters(config_path).get("world", CellConfig.world)
    try:
        return World(name)
    except ValueError:
        raise ValueError(f"cell.world must be one of {[w.value for w in World]}, "
                         f"got {name!r}") from None


def _linked_overrides(cls: type, nodes: list[Node]) -> list[Parameter]:
    """Parameters that tie a node to those built before it: sim_cell_node simulates the
    recording fake_camera_node replays, with its hand on a free port, and driver_node's
    hand talks Modbus to that port."""
    from mka_perception.fake_camera_node import FakeCameraNode
    from mka_sim.sim_cell_node import SimCellNode
    from mka_ur5_inspire.driver_node import DriverNode

    camera = next((n for n in nodes if isinstance(n, FakeCameraNode)), None)
    sim = next((n for n in nodes if isinstance(n, SimCellNode)), None)
    if cls is SimCellNode and camera is not None:
        return [Parameter("recording", value=camera.params.bag_path),
                Parameter("hand_tcp_port", value=0)]
    if cls is DriverNode and sim is not None:
        return [Parameter("hand.transport", value="modbus"),
                Parameter("hand.host", value=LOOPBACK),
                Parameter("hand.tcp_port", value=sim.hand_server.port)]
    return []


def _overrides(args: argparse.Namespace) -> dict[type, list[Parameter]]:
    from mka_perception.fake_camera_node import FakeCameraNode
    from mka_perception.keypoint_node import KeypointNode

    overrides: dict[type, list[Parameter]] = {CellSupervisor: []}
    if args.bag:
        overrides[FakeCameraNode] = [Parameter("bag_path", value=str(Path(args.bag).resolve()))]
    if args.checkpoint:
        overrides[KeypointNode] = [Parameter("checkpoint", value=str(Path(args.checkpoint)))]
    if args.task:
        overrides[CellSupervisor].append(Parameter("tasks", value=list(args.task)))
    if args.output:
        overrides[CellSupervisor].append(Parameter("output_dir", value=args.output))
    if args.real:
        overrides[CellSupervisor].append(Parameter("enable_motion", value=args.enable_motion))
    return overrides


def _overlay_name(outcome: TaskOutcome) -> str:
    frame = "live" if outcome.frame is None else f"frame{outcome.frame}"
    return f"overlay_{frame}_{outcome.task.lower().replace(' ', '_')}.png"


def _write_outputs(folder: Path, outcomes: list[TaskOutcome], overlays: dict[int, np.ndarray],
                   report: str) -> None:
    folder.mkdir(parents=True, exist_ok=True)
    (folder / "report.txt").write_text(report + "\n")
    (folder / "report.json").write_text(json.dumps(report_to_json(outcomes), indent=2))
    for index, overlay in overlays.items():
        cv2.imwrite(str(folder / outcomes[index].overlay_file),
                    cv2.cvtColor(overlay, cv2.COLOR_RGB2BGR))


def _frames_to_run(supervisor: CellSupervisor, every_frame: bool) -> list[Optional[int]]:
    """The recorded frames to run the tasks on in turn; ``[None]`` for the live stream."""
    if not every_frame:
        return [None]
    count = supervisor.recorded_frames(supervisor.config.startup_timeout_s)
    if count is None:
        raise FrameNotServed(f"{supervisor.config.camera_node} never reported its recording "
                             f"(every_frame needs fake_camera_node)")
    return list(range(count))


def judge(supervisor: CellSupervisor, outcome: TaskOutcome, reset_ns: int) -> None:
    """Wait for the simulated cell's judgement of ``outcome``'s hold and keep it; a run
    with no (or a malformed) judgement fails: the simulated cell did not do its job."""
    timeout_s = supervisor.config.judgement_timeout_s
    supervisor.get_logger().info("waiting for the simulated cell's judgement of the hold")
    ended_ns = supervisor.get_clock().now().nanoseconds
    try:
        judgement = supervisor.judgement_after(reset_ns, ended_ns, timeout_s)
        problem = "" if judgement else f"no judgement of the hold within {timeout_s} s"
    except ValueError as error:
        judgement, problem = None, str(error)
    outcome.judgement = judgement
    if problem:
        outcome.errors.append(f"simulated cell: {problem}")
        outcome.result, outcome.summary = RunResult.FAILED, "no judgement of the hold"


def run_scenario(supervisor: CellSupervisor, recorder: Optional[TopicRecorder],
                 every_frame: bool) -> tuple[list[TaskOutcome], dict[int, np.ndarray]]:
    """Wait for the arm, arm it, run every task on every frame (``every_frame``) or once on
    the live stream; returns (outcomes, overlays by run index)."""
    config = supervisor.config
    log = supervisor.get_logger()
    log.info("waiting for joint states")
    if not wait_until(supervisor, lambda: supervisor.joint_states_seen,
                      config.startup_timeout_s):
        log.warning("no /joint_states yet: the driver will refuse to move")
    if recorder is not None:
        recorder.subscribe_all()
    if config.enable_motion and not supervisor.arm(10.0):
        log.error("could not arm the driver: grasps will be planned only")
    frames = _frames_to_run(supervisor, every_frame)
    outcomes: list[TaskOutcome] = []
    overlays: dict[int, np.ndarray] = {}
    for position, frame in enumerate(frames, start=1):
        since_ns, problem = 0, ""
        try:
            if frame is not None:
                log.info(f"frame {frame} ({position}/{len(frames)}): serving it")
                since_ns = supervisor.serve_frame(frame, config.frame_timeout_s)
            log.info(f"waiting for keypoint_node to hold a complete frame stamped at or "
                     f"after {since_ns} ns")
            if not supervisor.perception_has_frames_since(since_ns, config.frame_timeout_s):
                problem = (f"keypoint_node held no complete colour/depth/camera_info frame "
                           f"stamped at or after {since_ns} ns within {config.frame_timeout_s} s"
                           f" (its newest: {supervisor.newest_pair_stamp_ns}): check that "
                           f"every camera topic is published")
        except FrameNotServed as error:
            problem = str(error)
        for task in config.tasks:
            run = len(outcomes)
            reset_ns, reason = 0, problem
            if not reason and supervisor.world is World.MUJOCO and frame is not None:
                try:
                    reset_ns = supervisor.reset_world(frame, task, config.frame_timeout_s)
                except WorldNotReset as error:
                    reason = str(error)
                else:  # a fresh world: a fresh enable (a failed attempt disarmed the driver)
                    if config.enable_motion and not supervisor.arm(10.0):
                        log.error("could not arm the driver: the grasp will be planned only")
            if reason:
                outcomes.append(supervisor.not_sent(task, frame, reason))
                continue
            log.info(f"run {run + 1}: {task!r} on "
                     f"{'the live camera' if frame is None else f'frame {frame}'}")
            if recorder is not None:
                recorder.subscribe_all()
            outcome = supervisor.run_task(task, config.task_timeout_s, frame, since_ns)
            if supervisor.world is World.MUJOCO and outcome.moved:
                judge(supervisor, outcome, reset_ns)
            overlay = supervisor.overlay_for(outcome, config.overlay_timeout_s)
            if overlay is not None:
                outcome.overlay_file = _overlay_name(outcome)
                overlays[run] = overlay
            outcomes.append(outcome)
    return outcomes, overlays


def main(argv: Optional[list[str]] = None) -> int:
    args, ros_args = parse_args(sys.argv[1:] if argv is None else argv)
    try:
        config_path = resolve_config(args.config)
        files = params_files(config_path, args.real)
        world = cell_world(config_path, args)
    except (FileNotFoundError, ValueError, yaml.YAMLError) as error:
        print(f"cell: {error}", file=sys.stderr)
        return 2
    init_args = ["--ros-args", *(a for f in files for a in ("--params-file", str(f)))]
    rclpy.init(args=[sys.argv[0], *init_args, *ros_args],
               signal_handler_options=SignalHandlerOptions.NO)
    overrides = _overrides(args)
    overrides[CellSupervisor].append(Parameter("world", value=world.value))
    nodes: list[Node] = []
    # From here on a signal halts whatever nodes exist and shuts rclpy down; a signal
    # while the nodes are still being built ends the run as interrupted, like one later.
    install_signal_halt(lambda: [node.halt() for node in nodes if hasattr(node, "halt")])
    spinners = NodeSpinners()
    recorder = None
    try:
        for cls in (*_node_classes(args.real, world), CellSupervisor):
            nodes.append(cls(parameter_overrides=overrides.get(cls, []) +
                             _linked_overrides(cls, nodes)))
        supervisor = nodes[-1]
        output = Path(supervisor.config.output_dir) if supervisor.config.output_dir else None
        if output is not None and supervisor.config.record:
            output = output / time.strftime("%Y%m%d-%H%M%S")
            output.mkdir(parents=True, exist_ok=True)
            recorder = TopicRecorder(supervisor, output / "recording")
        freeze_startup_heap()  # every node shares this process's GIL: no full scans of it
        spinners.start(nodes)
        outcomes, overlays = run_scenario(supervisor, recorder,
                                          supervisor.config.every_frame and not args.real)
        report = format_report(outcomes, supervisor.config.base_frame)
        print(report, flush=True)
        if output is not None:
            _write_outputs(output, outcomes, overlays, report)
            print(f"outputs in {output}", flush=True)
        return exit_status(outcomes)
    except (KeyboardInterrupt, ExternalShutdownException, CellInterrupted):
        print("cell: interrupted, shutting down", file=sys.stderr)
        return 130
    except (ValueError, FileNotFoundError, RuntimeError) as error:
        if not rclpy.ok():  # a signal shut rclpy down while a node was being built
            print("cell: interrupted, shutting down", file=sys.stderr)
            return 130
        print(f"cell: cannot run: {error}", file=sys.stderr)
        return 2
    finally:
        spinners.shutdown()
        if recorder is not None:
            recorder.close()
        for node in reversed(nodes):  # driver_node's hand before the simulated cell serving it
            node.destroy_node()
        rclpy.try_shutdown()


if __name__ == "__main__":
    sys.exit(main())
