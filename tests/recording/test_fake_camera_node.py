"""fake_camera_node through real rclpy/DDS: encodings, frames, restamping, remapping, errors."""
from __future__ import annotations

import subprocess
import time

import pytest
from mka_msgs_py.contract import CAMERA_FRAME, CAMERA_INFO_TOPIC, COLOR_TOPIC, DEPTH_TOPIC
from mka_msgs_py.images import image_to_numpy
from mka_msgs_py.node_tools import camera_qos, stamp_to_sec
from sensor_msgs.msg import CameraInfo, Image

from tests.ros_harness import executable, ros_harness, run_node, wait_for

from .conftest import HEIGHT, WIDTH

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


@pytest.mark.parametrize("args, message", [
    (["-p", "bag_path:=/no/such/bag"], "no rosbag2 recording"),
    (["-p", "topics:=[/camera/camera/color/image_raw, /absent]"], "/absent"),
])
def test_bad_recording_or_topics_exit_with_a_clear_error(tiny_mcap, args, message):
    if "topics:=" in args[1]:
        args = ["-p", f"bag_path:={tiny_mcap}", *args]
    result = subprocess.run([str(executable("mka_perception", "fake_camera_node")),
                             "--ros-args", *args], capture_output=True, text=True, timeout=60)
    assert result.returncode == 1
    assert message in result.stdout + result.stderr
