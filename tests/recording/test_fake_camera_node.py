"""fake_camera_node through real rclpy/DDS: encodings, frames, restamping, remapping, errors,
one recorded frame served alone and switched at run time."""
from __future__ import annotations

import subprocess
import time

import pytest
from diagnostic_msgs.msg import DiagnosticArray
from mka_msgs_py.contract import CAMERA_FRAME, CAMERA_INFO_TOPIC, COLOR_TOPIC, DEPTH_TOPIC
from mka_msgs_py.diagnostics import WARN, status_level, status_values
from mka_msgs_py.images import image_to_numpy
from mka_msgs_py.node_tools import camera_qos
from mka_msgs_py.stamps import stamp_to_ns, stamp_to_sec
from rcl_interfaces.srv import SetParameters
from rclpy.parameter import Parameter
from sensor_msgs.msg import CameraInfo, Image

from tests.ros_harness import executable, ros_harness, run_node, wait_for

from .conftest import FRAMES, HEIGHT, WIDTH

pytestmark = pytest.mark.ros
REMAPPED_COLOR = "/sim/color"


def test_replays_with_encodings_frames_restamp_and_remap(tiny_mcap):
    received: dict[str, list] = {"color": [], "depth": [], "info": []}
    with ros_harness() as ros:
        node = ros.node("fake_camera_listener")
        node.create_subscription(Image, REMAPPED_COLOR, received["color"].append, camera_qos())
        node.create_subscription(Image, DEPTH_TOPIC, received["depth"].append, camera_qos())
        node.create_subscription(CameraInfo, CAMERA_INFO_TOPIC, received["info"].append,
                                 camera_qos())
        args = ["--ros-args", "-p", f"bag_path:={tiny_mcap}", "-p", "loop:=true",
                "-p", "rate:=2.0", "-r", f"{COLOR_TOPIC}:={REMAPPED_COLOR}"]
        with run_node("mka_perception", "fake_camera_node", args):
            assert wait_for(lambda: all(len(v) >= 6 for v in received.values()), timeout=30.0), \
                {k: len(v) for k, v in received.items()}
        now = time.time()
    color, depth, info = received["color"][-1], received["depth"][-1], received["info"][-1]
    assert color.encoding == "rgb8" and depth.encoding == "16UC1"
    assert {color.header.frame_id, depth.header.frame_id, info.header.frame_id} == {CAMERA_FRAME}
    assert image_to_numpy(color).shape == (HEIGHT, WIDTH, 3)
    assert (info.width, info.height) == (WIDTH, HEIGHT)
    assert abs(stamp_to_sec(color.header.stamp) - now) < 10.0, "stamps are not restamped to now"
    color_stamps = [stamp_to_sec(m.header.stamp) for m in received["color"]]
    depth_stamps = {stamp_to_sec(m.header.stamp) for m in received["depth"]}
    assert all(b > a for a, b in zip(color_stamps, color_stamps[1:])), "loops must keep time going"
    assert set(color_stamps[1:-1]) <= depth_stamps, "colour and depth of a frame share a stamp"


def test_serves_one_frame_refuses_a_bad_one_and_switches_at_run_time(tiny_mcap):
    """frame_index:=2 serves frame 2 alone (red channel = frame index); setting a frame the
    recording lacks is refused with the reason while frame 2 keeps coming; setting 1 serves
    frame 1, and every colour frame stamped from serving_since_ns on is frame 1."""
    colours: list[tuple[int, int]] = []  # (stamp ns, red value = recorded frame index)
    statuses: list = []
    with ros_harness() as ros:
        node = ros.node("frame_listener")
        node.create_subscription(
            Image, COLOR_TOPIC, lambda m: colours.append((stamp_to_ns(m.header.stamp), int(image_to_numpy(m)[1, 1, 0]))),
            camera_qos())
        node.create_subscription(DiagnosticArray, "/diagnostics", lambda a: statuses.extend(
            s for s in a.status if s.name == "/fake_camera_node"), 50)
        client = node.create_client(SetParameters, "/fake_camera_node/set_parameters")

        def set_frame(value):
            future = client.call_async(SetParameters.Request(
                parameters=[Parameter("frame_index", value=value).to_parameter_msg()]))
            assert wait_for(future.done, timeout=30.0)
            return future.result().results[0]

        def serving(index) -> list[dict]:
            return [status_values(s) for s in statuses
                    if status_values(s).get("frame_index") == str(index)]

        args = ["--ros-args", "-p", f"bag_path:={tiny_mcap}", "-p", "frame_index:=2"]
        with run_node("mka_perception", "fake_camera_node", args) as process:
            assert wait_for(lambda: len(colours) >= 3 and serving(2), timeout=30.0), colours
            assert {red for _, red in colours} == {2}
            assert serving(2)[-1]["frames"] == str(FRAMES)
            assert client.wait_for_service(timeout_sec=30.0)
            refused = set_frame(FRAMES)
            assert not refused.successful
            assert f"holds {FRAMES} frames" in refused.reason, refused.reason
            assert wait_for(lambda: any(status_level(s) == WARN and "refused" in s.message
                                        for s in statuses), timeout=10.0)
            seen = len(colours)
            assert wait_for(lambda: len(colours) >= seen + 3, timeout=30.0), "node stopped"
            assert {red for _, red in colours} == {2}, "a refused value changes nothing"
            assert set_frame(1).successful
            assert wait_for(lambda: serving(1), timeout=30.0)
            since = int(serving(1)[-1]["serving_since_ns"])
            assert wait_for(lambda: sum(stamp >= since for stamp, _ in colours) >= 3,
                            timeout=30.0)
            assert process.poll() is None
    assert {red for stamp, red in colours if stamp >= since} == {1}
    assert {red for stamp, red in colours if stamp < since} == {2}


@pytest.mark.parametrize("args, message", [
    (["-p", "bag_path:=/no/such/bag"], "no rosbag2 recording"),
    (["-p", "topics:=[/camera/camera/color/image_raw, /absent]"], "/absent"),
    (["-p", "frame_index:=9"], f"holds {FRAMES} frames"),
    (["-p", "frame_index:=-2"], "frame_index must be -1 (the whole recording) or a frame"),
])
def test_bad_recording_topics_or_frame_exit_with_a_clear_error(tiny_mcap, args, message):
    if "bag_path:=" not in args[1]:
        args = ["-p", f"bag_path:={tiny_mcap}", *args]
    result = subprocess.run([str(executable("mka_perception", "fake_camera_node")),
                             "--ros-args", *args], capture_output=True, text=True, timeout=60)
    assert result.returncode == 1
    assert message in result.stdout + result.stderr


def test_a_whole_recording_replay_does_not_wait_for_the_frame_index(tiny_mcap):
    """The frame index decodes every message's header; replaying the whole recording
    (frame_index -1) does not build it, yet reports the frame count (from the metadata);
    serving a frame builds it once. (The node is built, not spun: the test calls it.)"""
    from mka_perception.fake_camera_node import FakeCameraNode
    with ros_harness() as ros:
        node = FakeCameraNode(context=ros.context, parameter_overrides=[
            Parameter("bag_path", value=str(tiny_mcap))])
        ros.add_cleanup(node.destroy_node)
        assert node._frames is None and node._state()["frames"] == FRAMES
        node._serve(1)
        index = node._frames
        assert index is not None and index.count == FRAMES
        node._serve(2)
        assert node._frames is index


def test_a_frame_topic_that_is_not_replayed_is_refused_at_start_up(tiny_mcap):
    from mka_msgs_py.recording import FrameSelectionError
    from mka_perception.fake_camera_node import FakeCameraNode
    with ros_harness() as ros:
        with pytest.raises(FrameSelectionError, match="frame topic /nope is not one of"):
            FakeCameraNode(context=ros.context, parameter_overrides=[
                Parameter("bag_path", value=str(tiny_mcap)), Parameter("frame_topic", value="/nope")])
