"""Message transport benchmark: 640x480 rgb8 + 16UC1 depth at 30 Hz through Fast DDS.

Publishes ``--frames`` colour/depth pairs at ``--rate`` Hz from one node and counts what a
subscriber in another process receives with the camera QoS. Prints one JSON object.
Target (issue 9): >= 99 % delivered at 30 Hz.
"""
from __future__ import annotations

import argparse
import json
import multiprocessing as mp
import os
import time

import numpy as np


def _subscriber(frames: int, ready, result, timeout_s: float) -> None:
    import rclpy
    from sensor_msgs.msg import Image

    from mka_msgs_py.node_tools import camera_qos, stamp_to_sec

    rclpy.init()
    node = rclpy.create_node("bench_transport_sub")
    latencies: dict[str, list[float]] = {"color": [], "depth": []}

    def callback(kind: str):
        def on_image(msg: Image) -> None:
            now = node.get_clock().now().nanoseconds * 1e-9
            latencies[kind].append(now - stamp_to_sec(msg.header.stamp))
        return on_image

    node.create_subscription(Image, "/bench/color", callback("color"), camera_qos(10))
    node.create_subscription(Image, "/bench/depth", callback("depth"), camera_qos(10))
    ready.set()
    deadline = time.monotonic() + timeout_s
    while time.monotonic() < deadline and min(len(v) for v in latencies.values()) < frames:
        rclpy.spin_once(node, timeout_sec=0.05)
    result.put({k: v for k, v in latencies.items()})
    node.destroy_node()
    rclpy.shutdown()


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("--frames", type=int, default=300)
    parser.add_argument("--rate", type=float, default=30.0)
    args = parser.parse_args()
    os.environ.setdefault("ROS_AUTOMATIC_DISCOVERY_RANGE", "LOCALHOST")

    import rclpy
    from sensor_msgs.msg import Image

    from mka_msgs_py.images import numpy_to_image
    from mka_msgs_py.node_tools import camera_qos

    ctx = mp.get_context("spawn")
    ready, result = ctx.Event(), ctx.Queue()
    duration = args.frames / args.rate
    process = ctx.Process(target=_subscriber, args=(args.frames, ready, result, duration + 20.0))
    process.start()
    ready.wait(30.0)

    rclpy.init()
    node = rclpy.create_node("bench_transport_pub")
    color_pub = node.create_publisher(Image, "/bench/color", camera_qos(10))
    depth_pub = node.create_publisher(Image, "/bench/depth", camera_qos(10))
    deadline = time.monotonic() + 20.0
    while time.monotonic() < deadline and (color_pub.get_subscription_count() == 0
                                           or depth_pub.get_subscription_count() == 0):
        time.sleep(0.05)
    rng = np.random.default_rng(0)
    color = numpy_to_image(rng.integers(0, 255, (480, 640, 3), dtype=np.uint8), "rgb8")
    depth = numpy_to_image(rng.integers(300, 2000, (480, 640), dtype=np.uint16), "16UC1")
    start = time.monotonic()
    for i in range(args.frames):
        stamp = node.get_clock().now().to_msg()
        color.header.stamp = depth.header.stamp = stamp
        color_pub.publish(color)
        depth_pub.publish(depth)
        time.sleep(max(0.0, start + (i + 1) / args.rate - time.monotonic()))
    received = result.get(timeout=duration + 60.0)
    process.join(timeout=10.0)
    node.destroy_node()
    rclpy.shutdown()
    delivered = min(len(received["color"]), len(received["depth"])) / args.frames
    latency = np.array(received["color"] + received["depth"]) * 1e3
    print(json.dumps({
        "benchmark": "transport_rgbd_640x480",
        "rate_hz": args.rate, "frames_sent": args.frames,
        "color_received": len(received["color"]), "depth_received": len(received["depth"]),
        "delivered_fraction": delivered,
        "latency_ms_median": float(np.median(latency)) if latency.size else None,
        "latency_ms_p99": float(np.percentile(latency, 99)) if latency.size else None,
        "target_delivered_fraction": 0.99, "meets_target": delivered >= 0.99,
    }))


if __name__ == "__main__":
    main()
