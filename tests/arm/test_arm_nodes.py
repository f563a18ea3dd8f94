"""driver_node + fake_arm_node as installed executables, driven through rclpy:
disarmed -> nothing moves; armed -> reaches the goal (FollowJointTrajectory action);
stop mid-motion halts; stale joint states -> refusal on /diagnostics; the fake arm
rejects a goal that breaks the controller's rules."""
from __future__ import annotations

import time

import numpy as np
import pytest
from diagnostic_msgs.msg import DiagnosticArray
from geometry_msgs.msg import PoseStamped
from sensor_msgs.msg import JointState
from std_srvs.srv import SetBool, Trigger
from control_msgs.action import FollowJointTrajectory
from rclpy.action import ActionClient
from trajectory_msgs.msg import JointTrajectory, JointTrajectoryPoint

from mka_msgs_py.contract import FOLLOW_JOINT_TRAJECTORY_ACTION, UR_JOINTS
from mka_msgs_py.poses import make_pose_stamped
from mka_ur5_inspire.arm.robot_model import Ur5Model
from mka_ur5_inspire.arm.sim_backend import HOME_POSITIONS
from ros_harness import ros_harness, run_node, wait_for

pytestmark = pytest.mark.ros

HOME = np.array(HOME_POSITIONS)
FAST = ["--ros-args", "-p", "hand.enabled:=false", "-p", "limits.speed_scale:=1.0",
        "-p", "limits.max_acceleration:=[4.0, 4.0, 4.0, 4.0, 4.0, 4.0]",
        "-p", "limits.max_jerk:=[40.0, 40.0, 40.0, 40.0, 40.0, 40.0]"]
# For the tests of motion, not of staleness: on a loaded machine joint states can reach the
# driver later than the shipped 0.5 s, and it then disarms, as it must (the staleness test
# below keeps 0.5 s).
LATE_STATES_OK = ["-p", "sequence.state_timeout_s:=5.0",
                  "-p", "ros_ur_driver.state_timeout_s:=5.0"]


class Probe:
    """Test-side node: joint states, planned trajectories, diagnostics, services, targets."""

    def __init__(self, harness):
        self.node = harness.node("arm_probe")
        self.joints: list[np.ndarray] = []
        self.planned: list[JointTrajectory] = []
        self.diagnostics: list[tuple[str, int, str]] = []
        self.node.create_subscription(JointState, "/joint_states", self._on_joints, 50)
        self.node.create_subscription(JointTrajectory, "/driver_node/planned_trajectory",
                                      self.planned.append, 10)
        self.node.create_subscription(DiagnosticArray, "/diagnostics", self._on_diagnostics, 50)
        self.pregrasp = self.node.create_publisher(PoseStamped, "/mka/grasp/pregrasp_pose", 10)
        self.wrist = self.node.create_publisher(PoseStamped, "/mka/grasp/wrist_pose", 10)
        self.controller = ActionClient(self.node, FollowJointTrajectory,
                                       FOLLOW_JOINT_TRAJECTORY_ACTION)
        self.enable = self.node.create_client(SetBool, "/driver_node/enable_motion")
        self.stop = self.node.create_client(Trigger, "/driver_node/stop")

    def _on_joints(self, msg: JointState) -> None:
        order = [list(msg.name).index(name) for name in UR_JOINTS]
        self.joints.append(np.asarray(msg.position)[order])

    def _on_diagnostics(self, msg: DiagnosticArray) -> None:
        for status in msg.status:
            self.diagnostics.append((status.name, status.level, status.message))

    def said(self, node: str, text: str, since: int = 0) -> bool:
        """Whether ``node`` reported ``text``, among the diagnostics from index ``since`` on."""
        return any(node in name and text in message
                   for name, _, message in self.diagnostics[since:])

    def recent(self, node: str, count: int = 5) -> list[str]:
        """The last ``count`` distinct messages of ``node`` (for assertion messages)."""
        messages = [message for name, _, message in self.diagnostics if node in name]
        return list(dict.fromkeys(reversed(messages)))[:count]

    def run_targets(self, grasp: np.ndarray, timeout: float = 30.0) -> bool:
        """Send ``grasp`` until the driver reports it started executing it (a request the
        driver refuses, e.g. for joint states that arrived late on a loaded machine, is sent
        again; one sent while it executes is refused as busy and moves nothing)."""
        mark = len(self.diagnostics)
        return self.send_targets_until(
            grasp, lambda: self.said("driver_node", "approaching_pregrasp", since=mark), timeout)

    def send_targets(self, grasp: np.ndarray, retreat: float = 0.06) -> None:
        pregrasp = grasp.copy()
        pregrasp[2, 3] += retreat
        stamp = self.node.get_clock().now().to_msg()
        self.pregrasp.publish(make_pose_stamped(pregrasp, "base_link", stamp))
        time.sleep(0.05)
        self.wrist.publish(make_pose_stamped(grasp, "base_link", stamp))

    def arm(self) -> None:
        """Enable motion once the driver is ready (arming refuses until the driver has
        received a fresh joint state of its own)."""
        assert wait_for(lambda: self.call(self.enable, SetBool.Request(data=True)).success, 15.0)

    def send_targets_until(self, grasp: np.ndarray, done, timeout: float = 30.0) -> bool:
        """Send the targets again every 2 s until ``done()``: a driver that started after
        this probe may not have its first joint states yet and refuses the first request."""
        deadline = time.monotonic() + timeout
        while time.monotonic() < deadline:
            self.send_targets(grasp)
            if wait_for(done, 2.0):
                return True
        return False

    def call(self, client, request):
        assert client.wait_for_service(timeout_sec=10.0)
        future = client.call_async(request)
        assert wait_for(future.done, 10.0)
        return future.result()


@pytest.fixture(scope="module")
def model():
    return Ur5Model()


def grasp_target(model, shift):
    target = model.fk_flange(HOME)
    target[:3, 3] += shift
    return target


def test_disarmed_armed_and_stop(model):
    with ros_harness() as harness, run_node("mka_ur5_inspire", "fake_arm_node"), \
            run_node("mka_ur5_inspire", "driver_node", FAST + LATE_STATES_OK):
        probe = Probe(harness)
        assert wait_for(lambda: len(probe.joints) > 10, 20.0), "no /joint_states from fake arm"
        assert wait_for(lambda: probe.wrist.get_subscription_count() > 0, 20.0)

        # disarmed: a plan is published, nothing moves
        grasp = grasp_target(model, (0.05, -0.08, -0.06))
        assert probe.send_targets_until(grasp, lambda: bool(probe.planned)), probe.diagnostics
        assert wait_for(lambda: probe.said("driver_node", "disarmed, not executing"), 5.0)
        time.sleep(0.5)
        np.testing.assert_allclose(probe.joints[-1], HOME, atol=1e-9)

        # armed: the arm reaches the lift pose above the grasp
        probe.arm()
        assert probe.run_targets(grasp), probe.recent("driver_node")
        lifted = grasp.copy()
        lifted[2, 3] += 0.10

        def at_lift() -> bool:
            return np.linalg.norm(model.fk_flange(probe.joints[-1])[:3, 3] - lifted[:3, 3]) < 1e-3
        assert wait_for(at_lift, 30.0), ("arm never reached the lift pose",
                                         probe.recent("driver_node"))
        assert wait_for(lambda: probe.said("driver_node", "done_holding"), 5.0)

        # stop mid-motion halts the arm
        far = grasp_target(model, (0.15, 0.2, -0.05))
        assert probe.run_targets(far), probe.recent("driver_node")
        time.sleep(0.4)
        assert probe.call(probe.stop, Trigger.Request()).success
        time.sleep(0.3)
        halted = probe.joints[-1].copy()
        time.sleep(0.5)
        np.testing.assert_allclose(probe.joints[-1], halted, atol=1e-6)
        assert np.linalg.norm(model.fk_flange(halted)[:3, 3] - far[:3, 3]) > 0.02
        assert wait_for(lambda: probe.said("driver_node", "stopped"), 5.0)

        # the fake arm rejects a goal whose first point is at t = 0
        goal = FollowJointTrajectory.Goal()
        goal.trajectory = JointTrajectory(
            joint_names=list(UR_JOINTS),
            points=[JointTrajectoryPoint(positions=halted.tolist(), velocities=[0.0] * 6)])
        assert probe.controller.wait_for_server(timeout_sec=10.0)
        response = probe.controller.send_goal_async(goal)
        assert wait_for(response.done, 10.0)
        assert not response.result().accepted
        assert wait_for(lambda: probe.said("fake_arm_node", "first_point_time"), 5.0)


def test_stale_joint_states_are_refused(model):
    with ros_harness() as harness, run_node("mka_ur5_inspire", "driver_node", FAST):
        probe = Probe(harness)
        joints = harness.node("stale_joints").create_publisher(JointState, "/joint_states", 10)
        assert wait_for(lambda: probe.wrist.get_subscription_count() > 0, 20.0)
        assert wait_for(lambda: joints.get_subscription_count() > 0, 10.0)
        joints.publish(JointState(name=list(UR_JOINTS), position=HOME.tolist()))
        # disarmed (arming needs the controller, absent here): planning alone refuses
        time.sleep(1.0)  # older than sequence.state_timeout_s (0.5 s)
        probe.send_targets(grasp_target(model, (0.05, -0.08, -0.06)))
        assert wait_for(lambda: probe.said("driver_node", "stale"), 10.0)
        assert not probe.planned


def test_sigterm_mid_motion_halts_the_arm_before_exit(model):
    """driver_node handles SIGTERM itself: it commands a hold while DDS still works, so
    the controller (here fake_arm_node) stops instead of finishing the trajectory."""
    import signal

    slow = ["--ros-args", "-p", "hand.enabled:=false", "-p", "limits.speed_scale:=0.3",
            *LATE_STATES_OK]
    with ros_harness() as harness, run_node("mka_ur5_inspire", "fake_arm_node"), \
            run_node("mka_ur5_inspire", "driver_node", slow) as driver:
        probe = Probe(harness)
        assert wait_for(lambda: len(probe.joints) > 10, 20.0), "no /joint_states from fake arm"
        assert wait_for(lambda: probe.wrist.get_subscription_count() > 0, 20.0)
        probe.arm()
        far = grasp_target(model, (0.15, 0.2, -0.05))
        assert probe.run_targets(far), probe.recent("driver_node")
        time.sleep(0.5)
        driver.send_signal(signal.SIGTERM)
        assert driver.wait(timeout=10.0) == 0
        time.sleep(0.3)
        halted = probe.joints[-1].copy()
        time.sleep(1.0)
        np.testing.assert_allclose(probe.joints[-1], halted, atol=1e-6)
        pregrasp = far[:3, 3] + (0.0, 0.0, 0.06)
        assert np.linalg.norm(model.fk_flange(halted)[:3, 3] - pregrasp) > 0.05, \
            "the arm went on to the pre-grasp pose after SIGTERM"
