"""One closed-loop grasp trial in the MuJoCo cell, from tool placement to the FGS/TPC score.

place the tool (seeded) -> settle -> render RGB-D (when the keypoint source reads images)
-> keypoints (with ``far_side.enabled`` in grasp.yaml, each the seen or its far-side point,
as grasp_node chooses) -> KGT (:class:`mka_grasp.planner.GraspPlanner`) -> IK + chained
Ruckig legs (:class:`mka_ur5_inspire.arm.planner.GraspPlanner`) -> the grasp sequence
(:class:`mka_ur5_inspire.arm.grasp_sequence.GraspSequence`: open, pre-shape, approach,
descend, close with the task's gesture, lift) on the ``mujoco`` backend -> hold, sampled
-> :func:`~.grasp_metrics.functional_grasp_success` and
:func:`~.grasp_metrics.contact_consistency`.

Simulated time drives everything: the backend is caller-driven and the sequence's clock
is :class:`SimulatedClock`, which advances physics each time it is read, so a trial is
deterministic for its seed and runs as fast as the CPU allows.
"""
from __future__ import annotations

import re
from contextlib import contextmanager
from dataclasses import dataclass, field
from typing import Callable, Collection, Iterator, Mapping, Sequence

import mujoco
import numpy as np
from mka_grasp.errors import CalibrationError, GestureError, KeypointError
from mka_msgs_py.config import config_from_parameters, node_parameters
from mka_msgs_py.contract import BASE_FRAME, UR_JOINTS
from mka_msgs_py.poses import transform_points

from mka_ur5_inspire.arm.grasp_sequence import GraspSequence, Phase, SequenceConfig
from mka_ur5_inspire.arm.ik import IkError
from mka_ur5_inspire.arm.planner import GraspPlanner as ArmPlanner
from mka_ur5_inspire.arm.trajectory_checks import TrajectoryRejected
from .backend import MujocoBackend, MujocoBackendConfig
from .cell_config import (CellFiles, arm_planner, far_side_choice, kgt_planner, points_to_plan,
                          sequence_config)
from .camera import RgbdRenderer
from .grasp_metrics import (FgsConfig, HoldSample, contact_consistency,
                            functional_grasp_success)
from .hand_port import HandPortConfig, MujocoHandPort
from .hold_judge import JudgeTarget, hold_sample
from .keypoint_source import KeypointSource
from .physics import CellPhysics
from .placement import PlacementConfig, sample_tool_poses
from .scene import CameraConfig, SceneConfig, build_scene
from .tools import TaskSpec, ToolSpec, find_task, load_tools, part_geom_name


EVAL_NODE = "mka_sim_eval"  # section of config/sim.yaml
SENSOR_STREAM = 1  # a trial's frame noise draws from [seed, trial, SENSOR_STREAM]


def sensor_rng(seed: int, trial: int) -> np.random.Generator:
    """The depth noise and holes of the frame of trial ``trial`` of placement seed ``seed``:
    a stream of its own, apart from the placement's ``[seed, trial]``, so a placement is
    the same whether or not its frame is rendered."""
    return np.random.default_rng([seed, trial, SENSOR_STREAM])


@dataclass(frozen=True)
class ClosedLoopConfig:
    """The sim-only settings of a trial (metres, radians, seconds); KGT, arm planning and
    the grasp sequence come from the shipped files named in ``files``.

    initial_arm: arm joints at the start of each trial (rad, UR_JOINTS order; hand
    pointing down, flange at (0.3, 0, 0.6) m, clear of every tool);
    observe_arm: arm joints while the trial's camera frame is taken (rad; folded behind the
    base, out of the camera's view, as ``mka-sim-record`` holds it), as a real cell parks
    the arm before it looks: the arm at ``initial_arm`` stands in the oblique camera's view
    behind the tool and its depth can join the tool's object mask;
    start_back_from_pregrasp_m: when > 0, the trial starts with the flange this far behind
    the pre-grasp pose, on the line from the grasp through the pre-grasp (IK seeded with
    ``initial_arm``), so the approach leg continues the final approach and comes from clear
    of the tool (the transfer from a home pose is not evaluated);
    settle_s: simulated time the placed tool settles before the frame is rendered;
    sample_period_s: time between hold samples; min_contact_force_n: normal force (N) on
    the functional part's geom above which the functional finger counts as acting on it;
    tpc_radius_m: radius of each role's contact region around its GT contact point (TPC);
    scene.camera: the rendered frame's sensor (the ``camera`` group of the section: size,
    focal length, depth range, depth noise and holes, drawn from :func:`sensor_rng`).
    Each reading of the sequence's clock advances physics by one control period of the
    driver's ``planner.control_rate_hz`` (config/driver.yaml).
    """

    scene: SceneConfig = field(default_factory=SceneConfig)
    placement: PlacementConfig = field(default_factory=PlacementConfig)
    files: CellFiles = field(default_factory=CellFiles)
    initial_arm: tuple = (-0.3724, -1.9424, 1.4158, -1.0442, -1.5708, -0.3724)
    observe_arm: tuple = (3.14159, -1.5708, 1.5708, -1.5708, -1.5708, 0.0)
    start_back_from_pregrasp_m: float = 0.03
    settle_s: float = 0.5
    sample_period_s: float = 0.1
    min_contact_force_n: float = 1.0
    tpc_radius_m: float = 0.02
    hand_port: HandPortConfig = field(default_factory=HandPortConfig)
    fgs: FgsConfig = field(default_factory=FgsConfig)


def load_closed_loop_config(name_or_path: str = "sim.yaml") -> ClosedLoopConfig:
    """:class:`ClosedLoopConfig` from the ``mka_sim_eval`` section of a sim YAML file."""
    p = node_parameters(name_or_path, EVAL_NODE)
    return config_from_parameters(
        ClosedLoopConfig, p, scene=SceneConfig(camera=config_from_parameters(CameraConfig, p, "camera")),
        placement=config_from_parameters(PlacementConfig, p, "placement"),
        files=config_from_parameters(CellFiles, p, "files"),
        hand_port=config_from_parameters(HandPortConfig, p, "hand_port"),
        fgs=config_from_parameters(FgsConfig, p, "fgs"))


@dataclass(frozen=True)
class TrialResult:
    """Outcome of one trial. ``fgs``: functional grasp success; ``tpc``: 0, 1/3, 2/3 or 1;
    ``reason``: why it failed ("" on success); ``phase``: terminal phase of the grasp
    sequence ("" when it never started); ``tool_pose``: 4x4 rest pose in base_link."""

    task: str
    trial: int
    seed: int
    fgs: bool
    tpc: float
    reason: str
    phase: str
    held_s: float
    min_lift_m: float
    contact_fraction: float
    kgt_rms_m: float
    tool_pose: list

    def to_dict(self) -> dict:
        return dict(self.__dict__)


class SimulatedClock:
    """Clock of the grasp sequence in simulated time: each reading advances the backend
    by ``tick_s`` and returns the physics time (s)."""

    def __init__(self, backend: MujocoBackend, tick_s: float) -> None:
        self.backend, self.tick_s = backend, tick_s

    def __call__(self) -> float:
        self.backend.advance(self.tick_s)
        return self.backend.physics.time


class ClosedLoop:
    """Runs trials of the tasks of one tool set; builds each tool's scene once."""

    def __init__(self, source: KeypointSource, config: ClosedLoopConfig = ClosedLoopConfig()) -> None:
        self.source, self.config = source, config
        self.tools = load_tools(config.scene.tools_file or None)
        self.kgt = kgt_planner(config.files)
        self.far_side = far_side_choice(config.files)
        self.arm: ArmPlanner = arm_planner(config.files)
        self.sequence: SequenceConfig = sequence_config(config.files)
        self._scenes: dict[str, tuple[CellPhysics, RgbdRenderer | None]] = {}

    def _cell(self, tool: str) -> tuple[CellPhysics, RgbdRenderer | None]:
        if tool not in self._scenes:
            scene = build_scene(SceneConfig(**{**self.config.scene.__dict__, "tools": (tool,)}))
            physics = CellPhysics(scene)
            renderer = RgbdRenderer(scene) if self.source.needs_images else None
            self._scenes[tool] = (physics, renderer)
        return self._scenes[tool]

    def close(self) -> None:
        for _, renderer in self._scenes.values():
            if renderer is not None:
                renderer.close()
        self._scenes.clear()

    def place(self, tool: str, pose: np.ndarray) -> MujocoBackend:
        """Reset ``tool``'s cell, put the tool at ``pose`` (4x4, base_link), let it settle;
        returns the connected caller-driven backend of that cell."""
        c = self.config
        physics, _ = self._cell(tool)
        mujoco.mj_resetData(physics.model, physics.data)
        backend = MujocoBackend(MujocoBackendConfig(initial_positions=c.initial_arm,
                                                    tools=(tool,), realtime=False), physics)
        backend.connect()
        physics.set_tool_pose(tool, pose)
        backend.advance(c.settle_s)
        return backend

    @contextmanager
    def arm_parked(self, physics: CellPhysics) -> Iterator[None]:
        """The arm at ``observe_arm`` (out of the camera's view) inside the block, back at
        ``initial_arm`` after it; physics does not advance, so the tool does not move."""
        physics.set_arm(self.config.observe_arm)
        try:
            yield
        finally:
            physics.set_arm(self.config.initial_arm)

    def execute(self, backend: MujocoBackend, pregrasp: np.ndarray, wrist: np.ndarray,
                preshape, closed, on_closed: Callable[[], None] | None = None
                ) -> tuple[Phase, str]:
        """Plan and run the grasp sequence to the flange targets (4x4, base_link) with the
        given gesture; returns the terminal phase and its last message. ``on_closed`` is
        called once the hand has closed on the part, before the lift.

        Raises :class:`IkError` or :class:`TrajectoryRejected` when the arm cannot plan it.
        """
        c = self.config
        if c.start_back_from_pregrasp_m > 0.0:
            start = pregrasp.copy()
            back = pregrasp[:3, 3] - wrist[:3, 3]
            start[:3, 3] += c.start_back_from_pregrasp_m * back / np.linalg.norm(back)
            backend.physics.set_arm(self.arm.ik.solve(start, np.asarray(c.initial_arm)).joints)
        plan = self.arm.plan_grasp(backend.state().positions, pregrasp, wrist)
        messages: list[str] = [""]

        def on_phase(phase: Phase, message: str, values) -> None:
            messages.append(f"{message} {dict(values) if values else ''}")
            if phase is Phase.LIFTING and on_closed is not None:
                on_closed()

        tick_s = 1.0 / self.arm.config.control_rate_hz
        sequence = GraspSequence(backend, MujocoHandPort(backend, c.hand_port), UR_JOINTS,
                                 self.sequence, on_phase=on_phase,
                                 clock=SimulatedClock(backend, tick_s))
        phase = sequence.run(plan, preshape, closed)
        return phase, messages[-1].strip()

    def placement(self, task: str, trial: int, seed: int) -> tuple[ToolSpec, TaskSpec, np.ndarray]:
        """The tool and task spec of ``task`` and the tool's pose (4x4, base_link, before
        settling) in trial ``trial`` of placement seed ``seed``."""
        c = self.config
        tool, spec = find_task(self.tools, task)
        rng = np.random.default_rng([seed, trial])
        yaw_ranges = {tool.name: spec.yaw_range} if spec.yaw_range else None
        pose = sample_tool_poses({tool.name: tool.rest_pose}, c.scene.table_top_z, c.placement,
                                 rng, yaw_ranges)[tool.name]
        return tool, spec, pose

    def run_trial(self, task: str, trial: int, seed: int) -> TrialResult:
        """Trial ``trial`` of ``task``; the placement comes from ``(seed, trial)``."""
        c = self.config
        tool, spec, pose = self.placement(task, trial, seed)
        backend = self.place(tool.name, pose)
        physics = backend.physics
        _, renderer = self._cell(tool.name)
        rest = physics.tool_pose(tool.name)
        rest_com_z = float(physics.data.body(tool.name).xipos[2])
        truth = transform_points(rest, spec.contacts)

        def failed(reason: str, phase: str = "", tpc: float = 0.0, rms: float = float("nan")):
            return TrialResult(spec.name, trial, seed, False, tpc, reason, phase, 0.0, 0.0, 0.0,
                               rms, rest.tolist())

        rgb = depth = None
        intrinsics = renderer.intrinsics if renderer else None
        if self.source.needs_images:
            with self.arm_parked(physics):
                rgb, depth = renderer.render(physics.data, sensor_rng(seed, trial))
        try:
            found = self.source.keypoints(spec.name, rgb, depth, intrinsics, truth)
        except (ValueError, RuntimeError) as error:
            return failed(f"perception: {error}")
        points = found.points
        tpc = contact_consistency(points, truth, c.tpc_radius_m)
        try:
            points = points_to_plan(self.kgt, self.far_side, points, found.far_side, spec.name)
            tpc = contact_consistency(points, truth, c.tpc_radius_m)
            kgt = self.kgt.plan(points, BASE_FRAME, spec.name)
        except (KeypointError, GestureError, CalibrationError) as error:
            return failed(f"kgt: {error}", tpc=tpc)
        try:
            phase, message = self.execute(backend, kgt.pregrasp, kgt.wrist,
                                          kgt.gesture.preshape, kgt.gesture.closed)
        except (IkError, TrajectoryRejected) as error:
            return failed(f"arm planning: {error}", tpc=tpc, rms=kgt.rms_residual)
        if phase is not Phase.DONE:
            return failed(f"grasp sequence {phase.value}: {message}", phase.value, tpc,
                          kgt.rms_residual)
        samples = self.hold(backend, tool.name, rest_com_z, kgt.gesture.finger,
                            part_geom_name(tool.name, spec.functional_part))
        fgs = functional_grasp_success(samples, c.fgs)
        return TrialResult(spec.name, trial, seed, fgs.success, tpc, fgs.reason, phase.value,
                           fgs.held_s, fgs.min_lift_m, fgs.contact_fraction, kgt.rms_residual,
                           rest.tolist())

    def hold(self, backend: MujocoBackend, tool: str, rest_com_z: float, finger: str,
             functional_geom: str) -> list[HoldSample]:
        """Hold samples over ``fgs.hold_s``: lift of the tool's centre of mass above
        ``rest_com_z`` (m) and whether the normal force between the functional finger's
        phalanges and the geom named exactly ``functional_geom`` exceeds
        ``min_contact_force_n``."""
        c = self.config
        target = JudgeTarget("", tool, functional_geom, finger)
        samples = []
        steps = int(round(c.fgs.hold_s / c.sample_period_s))
        for index in range(steps + 1):
            if index:
                backend.advance(c.sample_period_s)
            samples.append(hold_sample(backend.physics, target, rest_com_z,
                                       c.min_contact_force_n))
        return samples


def pooled(results: Sequence[TrialResult], tasks: Collection[str] | None = None) -> dict | None:
    """FGS and TPC (%) over the trials of ``tasks`` (normalised names; None = all), each
    with its percentile-bootstrap 95 % interval over trials (10,000 resamples, seed 0);
    None when no trial is of those tasks."""
    from mka_perception.evaluation.intervals import bootstrap_mean

    chosen = [r for r in results if tasks is None or r.task in tasks]
    if not chosen:
        return None
    fgs = bootstrap_mean([100.0 * r.fgs for r in chosen])
    tpc = bootstrap_mean([100.0 * r.tpc for r in chosen])
    return {"trials": len(chosen), "fgs_percent": fgs.mean, "fgs_interval": [fgs.low, fgs.high],
            "tpc_percent": tpc.mean, "tpc_interval": [tpc.low, tpc.high]}


def summarise(results: list[TrialResult]) -> Mapping[str, dict]:
    """Per task: trials, FGS (%) with its bootstrap 95 % interval over trials (see
    :func:`pooled`), mean TPC (%), failure reasons (numbers as ``#``) with counts."""
    out: dict[str, dict] = {}
    for result in results:
        entry = out.setdefault(result.task, {"trials": 0, "successes": 0, "tpc_sum": 0.0,
                                             "failures": {}})
        entry["trials"] += 1
        entry["successes"] += int(result.fgs)
        entry["tpc_sum"] += result.tpc
        if not result.fgs:
            key = re.sub(r"-?\d+(\.\d+)?", "#", result.reason)[:100]
            entry["failures"][key] = entry["failures"].get(key, 0) + 1
    return {task: {"trials": e["trials"], "fgs_percent": 100.0 * e["successes"] / e["trials"],
                   "fgs_interval": pooled(results, {task})["fgs_interval"],
                   "tpc_percent": 100.0 * e["tpc_sum"] / e["trials"], "failures": e["failures"]}
            for task, e in out.items()}
