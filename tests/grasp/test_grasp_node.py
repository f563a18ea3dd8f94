"""grasp_node through real rclpy: the installed executable with config/grasp.yaml, planning
from the keypoints with their far-side points (as shipped) and from the keypoints alone.

In the far-side mode every keypoint message of a test goes out with far-side points equal
to its keypoints (no alternative: the node must answer exactly as from the keypoints alone);
the far-side tests at the end give real alternatives."""
from __future__ import annotations

import threading
import time
from collections import defaultdict

import numpy as np
import pytest
from diagnostic_msgs.msg import DiagnosticArray
from geometry_msgs.msg import Pose, PoseArray, PoseStamped
from rclpy.duration import Duration
from sensor_msgs.msg import JointState
from std_msgs.msg import String
from visualization_msgs.msg import MarkerArray

from mka_grasp.gestures import load_gestures
from mka_grasp.planner import GraspPlanner
from mka_msgs_py.calibration import load_calibration
from mka_msgs_py.contract import HAND_ACTUATORS
from mka_msgs_py.diagnostics import (ERROR, OK, WARN, RepeatFilter, status_level,
                                     status_values)
from mka_msgs_py.poses import invert, keypoints_to_pose_array, pose_to_matrix, transform_points
from ros_harness import REPO, ros_harness, run_node, wait_for

pytestmark = pytest.mark.ros

OUTPUTS = {
    "/mka/grasp/wrist_pose": PoseStamped,
    "/mka/grasp/pregrasp_pose": PoseStamped,
    "/mka/grasp/hand_command": JointState,
    "/mka/grasp/hand_preshape": JointState,
    "/mka/grasp/markers": MarkerArray,
}


def _header(msg):
    return msg.markers[0].header if isinstance(msg, MarkerArray) else msg.header


def with_far_side(msg: PoseArray, far_points=None) -> PoseArray:
    """``msg`` followed by far-side points (default: its own poses again)."""
    out = PoseArray()
    out.header = msg.header
    far = list(msg.poses) if far_points is None else [_pose(p) for p in far_points]
    out.poses = list(msg.poses) + far
    return out


class Cell:
    """A test node that feeds grasp_node and records everything it publishes; with
    ``far_side`` it sends on the far-side topic (see the module docstring)."""

    def __init__(self, harness, far_side: bool) -> None:
        self.far_side = far_side
        self.node = harness.node("grasp_node_tester")
        self.lock = threading.Lock()
        self.received = defaultdict(list)
        self.diagnostics = []
        self.changes = RepeatFilter()
        # A plain volatile publisher, as `ros2 topic pub` creates: grasp_node must accept it.
        self.task = self.node.create_publisher(String, "/mka/task", 10)
        topic = "/mka/keypoints/with_far_side" if far_side else "/mka/keypoints"
        self.keypoints = self.node.create_publisher(PoseArray, topic, 10)
        for topic, kind in OUTPUTS.items():
            self.node.create_subscription(kind, topic, self._keeper(topic), 10)
        self.node.create_subscription(DiagnosticArray, "/diagnostics", self._on_diagnostics, 50)

    def _keeper(self, topic):
        def keep(msg):
            with self.lock:
                self.received[topic].append(msg)
        return keep

    def _on_diagnostics(self, msg):
        with self.lock:  # state changes only: the node's 1 Hz repeats are not new answers
            self.diagnostics.extend(s for s in msg.status
                                    if "grasp_node" in s.name and self.changes.is_new(s))

    def stamped(self, topic, stamp):
        with self.lock:
            return [m for m in self.received[topic] if _header(m).stamp == stamp]

    def diagnostic_after(self, count, predicate, timeout=10.0):
        found = []

        def seen():
            with self.lock:
                found[:] = [s for s in self.diagnostics[count:] if predicate(s)]
            return bool(found)

        assert wait_for(seen, timeout), f"no matching diagnostic; got {self.messages(count)}"
        return found[0]

    def messages(self, start=0):
        with self.lock:
            return [s.message for s in self.diagnostics[start:]]

    def now(self, offset_s=0.0):
        return (self.node.get_clock().now() + Duration(seconds=offset_s)).to_msg()

    def set_task(self, text):
        """The node's answer to a task: "task <name>: ..." or "task rejected: ..." (never the
        start-up "waiting for a task", which discovery may deliver late)."""
        count = len(self.diagnostics)
        self.task.publish(String(data=text))
        return self.diagnostic_after(count, lambda s: s.message.startswith("task "))

    def send(self, msg, as_is=False):
        """Publish keypoints (with far-side copies in the far-side mode unless ``as_is``)
        and return grasp_node's answer to them."""
        count = len(self.diagnostics)
        self.keypoints.publish(msg if as_is or not self.far_side else with_far_side(msg))
        return self.diagnostic_after(count, lambda s: "planned" in s.message
                                     or "rejected" in s.message)


@pytest.fixture(scope="module", params=["with_far_side", "keypoints_alone"])
def cell(request):
    args = ["--ros-args", "--params-file", str(REPO / "config" / "grasp.yaml")]
    if request.param == "keypoints_alone":
        args += ["-p", "far_side.enabled:=false"]
    with ros_harness() as harness, run_node("mka_grasp", "grasp_node", args) as process:
        tester = Cell(harness, far_side=request.param == "with_far_side")
        assert wait_for(lambda: tester.keypoints.get_subscription_count() > 0
                        and tester.task.get_subscription_count() > 0
                        and all(tester.node.count_publishers(t) > 0 for t in OUTPUTS), 20.0), \
            "grasp_node did not come up"
        yield tester
        assert process.poll() is None, "grasp_node exited"


@pytest.fixture(scope="module")
def planner():
    return GraspPlanner.from_files("cell_calibration.yaml", "gestures.yaml")


def _flange(x=0.45, y=-0.05, z=0.25):
    pose = np.eye(4)
    pose[:3, :3] = [[1.0, 0.0, 0.0], [0.0, -1.0, 0.0], [0.0, 0.0, -1.0]]
    pose[:3, 3] = [x, y, z]
    return pose


def _keypoints_in_camera(planner, task, flange):
    in_base = transform_points(flange, planner.contact_points(task))
    return transform_points(invert(load_calibration().base_from_camera), in_base)


def _wait_outputs(cell, stamp, topics=OUTPUTS):
    assert wait_for(lambda: all(cell.stamped(t, stamp) for t in topics), 10.0), \
        {t: len(cell.stamped(t, stamp)) for t in topics}
    return {t: cell.stamped(t, stamp)[-1] for t in topics}


def test_camera_keypoints_and_task_give_consistent_outputs(cell, planner):
    status = cell.set_task("Press Drill")
    assert status_level(status) == OK and "press_drill" in status.message
    flange = _flange()
    stamp = cell.now()
    points = _keypoints_in_camera(planner, "press_drill", flange)
    status = cell.send(keypoints_to_pose_array(points, "camera_color_optical_frame", stamp))
    assert status_level(status) == OK, status.message
    values = status_values(status)
    assert float(values["rms_residual_m"]) < 1e-6 and values["finger"] == "index"
    assert values["adjustment"] == "anchored"
    out = _wait_outputs(cell, stamp)
    wrist, pregrasp = (out[f"/mka/grasp/{n}_pose"] for n in ("wrist", "pregrasp"))
    for pose in (wrist, pregrasp):
        assert pose.header.frame_id == "base_link" and pose.header.stamp == stamp
    np.testing.assert_allclose(pose_to_matrix(wrist.pose), flange, atol=1e-6)
    plan = planner.plan(points, "camera_color_optical_frame", "press_drill")
    np.testing.assert_allclose(pose_to_matrix(pregrasp.pose), plan.pregrasp, atol=1e-9)
    gesture = load_gestures().for_task("press_drill")
    for topic, shape in (("hand_command", gesture.closed), ("hand_preshape", gesture.preshape)):
        joint_state = out[f"/mka/grasp/{topic}"]
        assert list(joint_state.name) == list(HAND_ACTUATORS)
        assert list(joint_state.position) == [float(v) for v in shape]
    markers = out["/mka/grasp/markers"].markers
    assert [m.id for m in markers] == [0, 1]
    assert all(m.header.frame_id == "base_link" and len(m.points) == 4 for m in markers)


def test_base_frame_keypoints_for_a_thumb_task(cell, planner):
    cell.set_task("click flashlight")
    flange = _flange(0.5, 0.1, 0.3)
    stamp = cell.now()
    points = transform_points(flange, planner.contact_points("click flashlight"))
    status = cell.send(keypoints_to_pose_array(points, "base_link", stamp))
    assert status_level(status) == OK and status_values(status)["finger"] == "thumb"
    wrist = _wait_outputs(cell, stamp, ["/mka/grasp/wrist_pose"])["/mka/grasp/wrist_pose"]
    np.testing.assert_allclose(pose_to_matrix(wrist.pose), flange, atol=1e-6)


def _pose(point):
    pose = Pose()
    pose.position.x, pose.position.y, pose.position.z = (float(c) for c in point)
    pose.orientation.w = 1.0
    return pose


def _pose_array(points, frame_id, stamp):
    msg = PoseArray()
    msg.header.frame_id, msg.header.stamp = frame_id, stamp
    msg.poses = [_pose(point) for point in points]
    return msg


def test_contact_keypoints_that_kabsch_would_refuse_are_planned_anchored(cell, planner):
    cell.set_task("Press Drill")
    # Press Drill contacts on a drill on the table (base_link, m): trigger, handle
    # bottom, the body below the palm; RMS distance from the calibrated contact
    # triangle well above Kabsch's 0.02 m gate.
    keypoints = np.array([[0.50, 0.02, 0.12], [0.52, -0.04, 0.05], [0.44, 0.00, 0.10]])
    stamp = cell.now()
    status = cell.send(keypoints_to_pose_array(keypoints, "base_link", stamp))
    assert status_level(status) == OK, status.message
    values = status_values(status)
    assert values["adjustment"] == "anchored" and float(values["rms_residual_m"]) > 0.02
    assert "anchored" in status.message and "from the calibrated contact triangle" in status.message
    wrist = _wait_outputs(cell, stamp, ["/mka/grasp/wrist_pose"])["/mka/grasp/wrist_pose"]
    pose = pose_to_matrix(wrist.pose)
    np.testing.assert_allclose(pose, planner.plan(keypoints, "base_link", "press_drill").wrist,
                               atol=1e-6)
    fingertip_contact = transform_points(pose, planner.contact_points("press_drill"))[0]
    np.testing.assert_allclose(fingertip_contact, keypoints[0], atol=1e-6)


def _bad_inputs(planner):
    good = transform_points(_flange(), planner.contact_points("press drill"))
    nan = good.copy()
    nan[1, 2] = np.nan
    collinear = np.array([[0.4, 0.0, 0.2], [0.5, 0.0, 0.2], [0.6, 0.0, 0.2]])
    below = good - [0.0, 0.0, 0.5]
    far = good.copy()
    far[1] += [0.0, 0.0, 0.3]
    flat = np.array([[0.5, 0.0, 0.15], [0.5, 0.0, 0.07], [0.495, 0.0, 0.11]])
    return [
        ("stale", WARN, lambda now: _pose_array(good, "base_link", now(-10.0))),
        ("future", WARN, lambda now: _pose_array(good, "base_link", now(+10.0))),
        ("unknown_frame", ERROR, lambda now: _pose_array(good, "world", now())),
        ("invalid_keypoints", ERROR, lambda now: _pose_array(nan, "base_link", now())),
        ("invalid_keypoints", ERROR, lambda now: _pose_array(good[:2], "base_link", now())),
        ("collinear", ERROR, lambda now: _pose_array(collinear, "base_link", now())),
        ("below_table", ERROR, lambda now: _pose_array(below, "base_link", now())),
        ("contact_span_out_of_range", ERROR, lambda now: _pose_array(far, "base_link", now())),
        ("triangle_angle_out_of_range", ERROR, lambda now: _pose_array(flat, "base_link", now())),
    ]


@pytest.mark.parametrize("case", range(9))
def test_bad_keypoints_give_a_diagnostic_and_no_output(cell, planner, case):
    reason, level, build = _bad_inputs(planner)[case]
    cell.set_task("press drill")
    msg = build(cell.now)
    status = cell.send(msg)
    assert status_level(status) == level, status.message
    expected = "stale" if reason == "future" else reason
    assert status_values(status)["reason"] == expected and "rejected" in status.message
    time.sleep(0.3)
    assert not any(cell.stamped(t, msg.header.stamp) for t in OUTPUTS)


def test_unknown_task_clears_the_task_and_the_node_keeps_working(cell, planner):
    status = cell.set_task("press hammer")
    assert status_level(status) == ERROR and "hold_hammer" in status.message
    stamp = cell.now()
    points = transform_points(_flange(), planner.contact_points("hold drill"))
    status = cell.send(keypoints_to_pose_array(points, "base_link", stamp))
    assert status_values(status)["reason"] == "no_task" and status_level(status) == WARN
    time.sleep(0.3)
    assert not cell.stamped("/mka/grasp/wrist_pose", stamp)
    cell.set_task("hold drill")
    stamp = cell.now()
    status = cell.send(keypoints_to_pose_array(points, "base_link", stamp))
    assert status_level(status) == OK
    _wait_outputs(cell, stamp)


def test_bad_config_stops_the_node_with_a_clear_message():
    args = ["--ros-args", "--params-file", str(REPO / "config" / "grasp.yaml"),
            "-p", "calibration_file:=/nonexistent/cell_calibration.yaml"]
    with run_node("mka_grasp", "grasp_node", args) as process:
        output, _ = process.communicate(timeout=20)
    assert process.returncode == 1
    assert "cannot start" in output and "/nonexistent/cell_calibration.yaml" in output


def test_a_missing_contact_overlay_stops_the_node_naming_it():
    args = ["--ros-args", "--params-file", str(REPO / "config" / "grasp.yaml"),
            "-p", "contact_calibration_file:=/nonexistent/contacts.yaml"]
    with run_node("mka_grasp", "grasp_node", args) as process:
        output, _ = process.communicate(timeout=20)
    assert process.returncode == 1
    assert "cannot start" in output and "/nonexistent/contacts.yaml" in output


@pytest.mark.parametrize("cell", ["with_far_side"], indirect=True)
def test_a_hidden_contact_is_taken_from_its_far_side(cell, planner):
    cell.set_task("Press Drill")
    flange = _flange()
    contacts = transform_points(flange, planner.contact_points("press_drill"))
    camera = load_calibration().base_from_camera[:3, 3]
    rays = (contacts - camera) / np.linalg.norm(contacts - camera, axis=1, keepdims=True)
    near = contacts - [[0.0], [0.035], [0.0]] * rays      # the little-finger contact is hidden
    stamp = cell.now()
    status = cell.send(with_far_side(keypoints_to_pose_array(near, "base_link", stamp),
                                     near + 0.035 * rays), as_is=True)
    assert status_level(status) == OK, status.message
    assert status_values(status)["far_side_roles"] == "little_finger"
    assert float(status_values(status)["rms_residual_m"]) < 1e-6
    wrist = _wait_outputs(cell, stamp, ["/mka/grasp/wrist_pose"])["/mka/grasp/wrist_pose"]
    np.testing.assert_allclose(pose_to_matrix(wrist.pose), flange, atol=1e-6)


@pytest.mark.parametrize("cell", ["with_far_side"], indirect=True)
def test_the_far_side_topic_refuses_keypoints_without_their_far_side(cell, planner):
    cell.set_task("Press Drill")
    good = transform_points(_flange(), planner.contact_points("press_drill"))
    nan_far = good.copy()
    nan_far[2, 0] = np.nan
    for build in (lambda stamp: keypoints_to_pose_array(good, "base_link", stamp),
                  lambda stamp: with_far_side(keypoints_to_pose_array(good, "base_link", stamp),
                                              nan_far)):
        msg = build(cell.now())
        status = cell.send(msg, as_is=True)
        assert status_level(status) == ERROR and status_values(status)["reason"] == \
            "invalid_keypoints", status.message
        time.sleep(0.3)
        assert not any(cell.stamped(t, msg.header.stamp) for t in OUTPUTS)
