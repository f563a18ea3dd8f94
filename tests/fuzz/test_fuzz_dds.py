"""One fuzz run over real DDS: the installed keypoint_node, grasp_node, driver_node (armed,
sim backend, virtual hand), hand_node, fake_arm_node and sim_cell_node (the MuJoCo cell, its
UR interface moved under /fuzz_sim) receive a burst of malformed messages on every
subscription. Afterwards every process still runs and still reports on /diagnostics, and
none produced an output: no keypoints, no grasp poses or gestures, no planned (let alone
executed) trajectory, no FollowJointTrajectory goal accepted by the fake arm or the MuJoCo
cell.

The burst always holds the two hand commands that once killed driver_node and hand_node
(``inf``, and -0.6 that rounded to "hold").
"""
from __future__ import annotations

import contextlib
from collections import Counter
from pathlib import Path

import numpy as np
import pytest
from diagnostic_msgs.msg import DiagnosticArray
from geometry_msgs.msg import PoseArray, PoseStamped
from hypothesis import Phase, given, settings, strategies as st
from sensor_msgs.msg import CameraInfo, Image, JointState
from std_msgs.msg import String
from trajectory_msgs.msg import JointTrajectory
from control_msgs.action import FollowJointTrajectory
from rclpy.action import ActionClient

from mka_msgs_py.camera_info import camera_info_from_intrinsics
from mka_msgs_py.contract import BASE_FRAME, FOLLOW_JOINT_TRAJECTORY_ACTION, HAND_ACTUATORS
from mka_msgs_py.node_tools import camera_qos
from mka_sim.closed_loop import load_closed_loop_config
from mka_ur5_inspire.arm.sim_backend import HOME_POSITIONS
from inprocess_nodes import CHECKPOINT, SCENE
from malformed import (malformed_camera_infos, malformed_hand_commands, malformed_images,
                       malformed_keypoint_arrays, malformed_target_poses, malformed_trajectories,
                       task_strings)
from ros_harness import ros_harness, run_node, wait_for

pytestmark = [pytest.mark.ros, pytest.mark.slow]
SIM = "/fuzz_sim"          # sim_cell_node's UR driver interface, apart from the fake arm's
DEMO_RECORDING = Path(__file__).resolve().parents[1] / "fixtures" / "recordings" / "demo"
OUT = "/fuzz_out"          # every output topic of the nodes under test is moved here
BURST = 15                 # malformed messages per subscription
POINTS = np.array([[0.45, -0.05, 0.09], [0.45, -0.04, 0.16], [0.45, 0.02, 0.01]])

NODES = {
    "keypoint_node": ("mka_perception", [
        "-p", f"checkpoint:={CHECKPOINT}", "-p", "task_timeout_s:=0.2",
        "-p", f"keypoints_topic:={OUT}/keypoints",
        "-p", f"keypoints_with_far_side_topic:={OUT}/keypoints_with_far_side",
        "-p", f"debug_image_topic:={OUT}/debug",
        "-p", f"markers_topic:={OUT}/markers"]),
    "grasp_node": ("mka_grasp", [
        "-p", f"wrist_pose_topic:={OUT}/wrist", "-p", f"pregrasp_pose_topic:={OUT}/pregrasp",
        "-p", f"hand_command_topic:={OUT}/close",
        "-p", f"hand_preshape_topic:={OUT}/preshape", "-p", f"markers_topic:={OUT}/grasp_markers"]),
    "driver_node": ("mka_ur5_inspire", [
        "-p", "backend:=sim", "-p", "motion_enabled:=true", "-p", "hand.enabled:=true",
        "-p", "hand.transport:=sim", "-p", f"planned_trajectory_topic:={OUT}/planned"]),
    "hand_node": ("mka_ur5_inspire", ["-p", "transport:=sim", "-p", "state_rate_hz:=5.0"]),
    "fake_arm_node": ("mka_ur5_inspire", ["-p", "publish_rate_hz:=10.0"]),
    "sim_cell_node": ("mka_sim", [
        "-p", f"recording:={DEMO_RECORDING}", "-p", "hand_tcp_port:=0",
        "-p", "publish_rate_hz:=25.0", "-p", f"action_name:={SIM}/follow_joint_trajectory",
        "-p", f"joint_states_topic:={SIM}/joint_states",
        "-p", f"speed_scaling_topic:={SIM}/speed_scaling",
        "-p", f"program_running_topic:={SIM}/robot_program_running"]),
}
OUTPUT_TYPES = {"keypoints": PoseArray, "keypoints_with_far_side": PoseArray,
                "wrist": PoseStamped, "pregrasp": PoseStamped,
                "close": JointState, "preshape": JointState,
                "planned": JointTrajectory}


def _burst(strategy):
    return st.lists(strategy, min_size=BURST, max_size=BURST)


@settings(settings.get_profile("fuzz"), max_examples=1, phases=[Phase.generate])
@given(colors=_burst(malformed_images(SCENE.intrinsics.width, SCENE.intrinsics.height)),
       infos=_burst(malformed_camera_infos(camera_info_from_intrinsics(SCENE.intrinsics))),
       tasks=_burst(task_strings()),
       keypoints=_burst(malformed_keypoint_arrays(POINTS, BASE_FRAME, 1.0, far_side=True)),
       poses=_burst(malformed_target_poses(BASE_FRAME)),
       gestures=_burst(malformed_hand_commands()),
       trajectories=_burst(malformed_trajectories(np.array(HOME_POSITIONS),
                                                   0.05)),
       sim_trajectories=_burst(malformed_trajectories(
           np.array(load_closed_loop_config().initial_arm), 0.05)))
def test_malformed_bursts_over_dds(colors, infos, tasks, keypoints, poses, gestures,
                                   trajectories, sim_trajectories):
    # the two commands that crashed nodes in the field, always in the burst
    gestures = [JointState(name=list(HAND_ACTUATORS), position=[float("inf")] + [500.0] * 5),
                JointState(name=list(HAND_ACTUATORS), position=[-0.6] + [500.0] * 5),
                *gestures[2:]]
    with ros_harness() as ros, contextlib.ExitStack() as processes:
        probe = ros.node("fuzz_probe")
        outputs: Counter = Counter()
        diagnostics: Counter = Counter()

        def on_diagnostics(msg):
            for status in msg.status:
                diagnostics[status.name] += 1
        probe.create_subscription(DiagnosticArray, "/diagnostics", on_diagnostics, 200)
        for name, kind in OUTPUT_TYPES.items():
            probe.create_subscription(kind, f"{OUT}/{name}",
                                      lambda msg, name=name: outputs.update([name]), 50)
        pub = probe.create_publisher
        camera = {"color": pub(Image, "/camera/camera/color/image_raw", camera_qos()),
                  "depth": pub(Image, "/camera/camera/aligned_depth_to_color/image_raw",
                               camera_qos()),
                  "info": pub(CameraInfo, "/camera/camera/color/camera_info", camera_qos())}
        task = pub(String, "/mka/task", 10)
        keypoint_pub = pub(PoseArray, "/mka/keypoints/with_far_side", 10)  # grasp_node's, shipped
        pose_pubs = [pub(PoseStamped, "/mka/grasp/pregrasp_pose", 10),
                     pub(PoseStamped, "/mka/grasp/wrist_pose", 10)]
        gesture_pubs = [pub(JointState, "/mka/grasp/hand_command", 10),
                        pub(JointState, "/mka/grasp/hand_preshape", 10),
                        pub(JointState, "/hand_node/command", 10)]
        arm = ActionClient(probe, FollowJointTrajectory, FOLLOW_JOINT_TRAJECTORY_ACTION)
        sim_arm = ActionClient(probe, FollowJointTrajectory, f"{SIM}/follow_joint_trajectory")
        goals, sim_goals = [], []
        running = {name: processes.enter_context(run_node(package, name, ["--ros-args", *args]))
                   for name, (package, args) in NODES.items()}
        every = [camera["color"], task, keypoint_pub, *pose_pubs, *gesture_pubs]
        assert wait_for(lambda: all(p.get_subscription_count() > 0 for p in every)
                        and arm.server_is_ready() and sim_arm.server_is_ready(), 90.0), \
            "nodes did not come up"

        def now():
            return probe.get_clock().now()
        for index in range(BURST):
            stamp = now().to_msg()
            for msg in (colors[index], infos[index]):
                msg.header.stamp = stamp
            camera["color"].publish(colors[index])
            camera["depth"].publish(colors[(index + 1) % BURST])
            camera["info"].publish(infos[index])
            task.publish(String(data="Press Drill" if index % 2 else tasks[index]))
            keypoint_pub.publish(keypoints[index](now().nanoseconds))
            for publisher in pose_pubs:
                poses[index].header.stamp = now().to_msg()
                publisher.publish(poses[index])
            for publisher in gesture_pubs:
                gestures[index].header.stamp = now().to_msg()
                publisher.publish(gestures[index])
        for client, sent, burst in ((arm, goals, trajectories),
                                    (sim_arm, sim_goals, sim_trajectories)):
            for trajectory in burst:  # one at a time: the goal service queue is finite
                goal = FollowJointTrajectory.Goal(trajectory=trajectory)
                sent.append(client.send_goal_async(goal))
                wait_for(sent[-1].done, 5.0)
        after_burst = Counter(diagnostics)
        wait_for(lambda: all(diagnostics[f"/{name}"] >= after_burst[f"/{name}"] + 3
                             for name in NODES), 10.0)
        unanswered = {name: sum(not goal.done() for goal in sent)
                      for name, sent in (("fake arm", goals), ("MuJoCo cell", sim_goals))}
        accepted = {name: sum(goal.done() and goal.result().accepted for goal in sent)
                    for name, sent in (("fake arm", goals), ("MuJoCo cell", sim_goals))}
        exited = {name: p.poll() for name, p in running.items() if p.poll() is not None}
        silent = [name for name in NODES if diagnostics[f"/{name}"] < after_burst[f"/{name}"] + 3]
    assert not exited, f"processes exited: {exited}"
    assert not silent, f"no longer reporting: {silent}"
    assert not outputs, f"outputs from invalid input: {dict(outputs)}"
    assert not any(accepted.values()), f"malformed goals accepted: {accepted}"
    assert not any(unanswered.values()), f"goals without a response: {unanswered}"
