"""Hypothesis strategies for malformed messages, invalid by construction.

Each strategy starts from a valid message and applies one defect drawn from a list of
defects that make it unusable for the node it is sent to, so "no output" is the only
correct answer for every example. Strategies whose messages carry stamps draw *makers*:
functions ``now_ns -> message`` (stamps relative to the node clock at send time), so the
examples do not depend on when the test runs.
"""
from __future__ import annotations

import math

import numpy as np
from builtin_interfaces.msg import Duration, Time
from geometry_msgs.msg import Pose, PoseArray, PoseStamped
from hypothesis import strategies as st
from sensor_msgs.msg import JointState
from trajectory_msgs.msg import JointTrajectory, JointTrajectoryPoint

from mka_msgs_py.contract import BASE_FRAME, HAND_ACTUATORS, UR_JOINTS
from mka_msgs_py.tasks import parse_task

BAD_FLOATS = st.sampled_from([math.nan, math.inf, -math.inf, 1e308, -1e308])
NON_FINITE = st.sampled_from([math.nan, math.inf, -math.inf])
ANY_FLOATS = st.floats(allow_nan=True, allow_infinity=True, width=64)
INT32 = st.integers(-2**31, 2**31 - 1)
UINT32 = st.integers(0, 2**32 - 1)


def stamp(ns: int) -> Time:
    return Time(sec=ns // 1_000_000_000, nanosec=ns % 1_000_000_000)


def invalid_stamps() -> st.SearchStrategy[Time]:
    """Negative seconds or a nanosec field of a second or more."""
    return st.one_of(st.builds(Time, sec=st.integers(-2**31, -1), nanosec=UINT32),
                     st.builds(Time, sec=st.integers(0, 2**31 - 1),
                               nanosec=st.integers(1_000_000_000, 2**32 - 1)))


def unusable_stamps(max_age_s: float, future_s: float) -> st.SearchStrategy:
    """Makers ``now_ns -> Time`` of stamps that are invalid, older than ``max_age_s`` or
    more than ``future_s`` ahead of the clock."""
    old = st.integers(int((max_age_s + 1.0) * 1e9), 2**62).map(
        lambda back: lambda now: stamp(max(now - back, 0)))
    ahead = st.integers(int((future_s + 1.0) * 1e9), 10**18).map(
        lambda forward: lambda now: stamp(min(now + forward, (2**31 - 1) * 10**9)))
    return st.one_of(invalid_stamps().map(lambda t: lambda now: t), old, ahead)


def task_strings() -> st.SearchStrategy[str]:
    """Text that is not a task (random unicode, empty, huge, near misses)."""
    def not_a_task(text: str) -> bool:
        try:
            parse_task(text)
        except ValueError:
            return True
        return False
    near = st.sampled_from(["Prss Drill", "press", "drill press drill press", "press_", " ",
                            "press drill\x00", "hold the " * 50, "click flashlight" * 2])
    return st.one_of(st.text(max_size=60), near, st.text(min_size=500, max_size=2000)).filter(
        not_a_task)


# --- images and camera info ---------------------------------------------------------------

def malformed_images(width: int, height: int) -> st.SearchStrategy:
    """Images whose encoding, geometry or buffer cannot be decoded as a ``width`` x
    ``height`` colour or depth frame of the camera."""
    from sensor_msgs.msg import Image

    def build(encoding, w, h, step, size):
        return Image(encoding=encoding, width=w, height=h, step=step,
                     data=bytes(min(size, 4_000_000)))
    return st.one_of(
        st.builds(build, st.text(max_size=12).filter(
            lambda e: e not in ("rgb8", "bgr8", "16UC1", "32FC1", "mono8", "mono16")),
            st.just(width), st.just(height), st.just(width * 3), st.just(width * height * 3)),
        st.builds(build, st.sampled_from(["rgb8", "bgr8", "16UC1", "32FC1"]),
                  st.just(width), st.just(height), UINT32, st.integers(0, 3 * width * height - 1)),
        st.builds(build, st.sampled_from(["rgb8", "16UC1"]), st.integers(0, 3), st.integers(0, 3),
                  st.integers(0, 12), st.integers(0, 40)),
        st.builds(build, st.sampled_from(["rgb8", "16UC1"]), st.integers(width + 1, 5000),
                  st.integers(height + 1, 5000), st.just(0), st.integers(0, 1000)),
    )


def _info_defects(info) -> list:
    def with_k(index, value):
        k = list(info.k)
        k[index] = value
        return {"k": k}
    w = info.width
    return [
        st.builds(lambda i, v: with_k(i, v), st.sampled_from([0, 2, 4, 5, 8]), BAD_FLOATS),
        st.builds(lambda v: with_k(0, v), st.one_of(st.floats(-1e6, 0.1 * w * 0.999),
                                                   st.floats(20.0 * w * 1.001, 1e300))),
        st.builds(lambda v: with_k(2, v), st.one_of(st.floats(-1e9, -1e-3),
                                                   st.floats(w + 1e-3, 1e9))),
        st.builds(lambda v: with_k(8, v), st.floats(-1e6, 1e6).filter(lambda v: v != 1.0)),
        st.builds(lambda n: {"d": [0.01] * n}, st.integers(1, 2000).filter(
            lambda n: n != 5)),
        st.builds(lambda v: {"d": [v, 0.0, 0.0, 0.0, 0.0]},
                  st.one_of(BAD_FLOATS, st.floats(100.0001, 1e300), st.floats(-1e300, -100.0001))),
        st.builds(lambda m: {"distortion_model": m, "d": [0.01] * 5},
                  st.text(max_size=20).filter(lambda m: m not in ("plumb_bob",
                                                                  "rational_polynomial", ""))),
        st.builds(lambda v: {"width": v}, st.one_of(st.just(0), st.integers(8193, 2**32 - 1))),
        st.builds(lambda v: {"height": v}, st.one_of(st.just(0), st.integers(8193, 2**32 - 1))),
    ]


def malformed_camera_infos(valid_info) -> st.SearchStrategy:
    """``valid_info`` with one implausible field (see :class:`CameraInfoLimits`)."""
    import copy

    def apply(change):
        info = copy.deepcopy(valid_info)
        for key, value in change.items():
            setattr(info, key, value)
        return info
    return st.one_of(_info_defects(valid_info)).map(apply)


# --- poses -------------------------------------------------------------------------------

def _pose(xyz, quaternion) -> Pose:
    pose = Pose()
    pose.position.x, pose.position.y, pose.position.z = (float(v) for v in xyz)
    (pose.orientation.x, pose.orientation.y, pose.orientation.z,
     pose.orientation.w) = (float(v) for v in quaternion)
    return pose


def malformed_keypoint_arrays(valid_points: np.ndarray, frame: str, timeout_s: float,
                              far_side: bool = False) -> st.SearchStrategy:
    """Makers of PoseArrays grasp_node must refuse: wrong count, non-finite, unknown frame,
    unusable stamp, coincident or collinear points (``valid_points`` (3, 3) in ``frame``,
    stamped now, would be accepted). With ``far_side``, the 6-pose layout of the far-side
    topic: each keypoint set followed by itself as far-side points, and also valid
    keypoints with a non-finite far-side point or none."""
    identity = (0.0, 0.0, 0.0, 1.0)
    copies = 2 if far_side else 1

    def build(points, frame_id=frame, at=stamp, far=None):
        poses = list(points) * copies if far is None else list(points) + list(far)

        def make(now: int) -> PoseArray:
            msg = PoseArray()
            msg.header.frame_id, msg.header.stamp = frame_id, at(now)
            msg.poses = [_pose(p, identity) for p in poses]
            return msg
        return make

    def with_bad_value(row, col, value):
        points = np.array(valid_points, dtype=float)
        points[row, col] = value
        return build(points)

    def with_bad_far_side(row, col, value):
        far = np.array(valid_points, dtype=float)
        far[row, col] = value
        return build(valid_points, far=far)

    def collinear(t):
        a, b = valid_points[0], valid_points[1]
        return build([a, b, a + t * (b - a)])
    finite = st.floats(-10, 10)
    cases = [
        st.lists(st.tuples(finite, finite, finite), max_size=8).filter(lambda p: len(p) != 3)
        .map(build),                                   # 2 n != 6 poses in the far-side layout
        st.builds(with_bad_value, st.integers(0, 2), st.integers(0, 2), BAD_FLOATS),
        st.text(max_size=20).filter(lambda f: f not in (frame, BASE_FRAME,
                                                       "camera_color_optical_frame"))
        .map(lambda f: build(valid_points, frame_id=f)),
        unusable_stamps(timeout_s, timeout_s).map(lambda at: build(valid_points, at=at)),
        st.integers(0, 2).map(lambda i: build([valid_points[i]] * 3)),
        st.floats(-3, 3).map(collinear),
    ]
    if far_side:
        cases += [st.builds(with_bad_far_side, st.integers(0, 2), st.integers(0, 2), BAD_FLOATS),
                  st.just(build(valid_points, far=[]))]          # no far side at all
    return st.one_of(*cases)


def unit_quaternions() -> st.SearchStrategy[tuple]:
    return st.tuples(*[st.floats(-1, 1)] * 4).filter(
        lambda q: np.linalg.norm(q) > 0.1).map(lambda q: tuple(np.asarray(q) / np.linalg.norm(q)))


def malformed_target_poses(frame: str) -> st.SearchStrategy[PoseStamped]:
    """PoseStamped targets that are unusable whatever their stamp (left 0: the test sets
    it): wrong frame, non-finite position or orientation, zero quaternion."""
    def build(xyz, quaternion, frame_id=frame):
        msg = PoseStamped()
        msg.header.frame_id = frame_id
        msg.pose = _pose(xyz, quaternion)
        return msg
    xyz = st.tuples(st.floats(-0.6, 0.6), st.floats(-0.6, 0.6), st.floats(0.0, 0.6))
    return st.one_of(
        st.builds(build, xyz, unit_quaternions(),
                  st.text(max_size=20).filter(lambda f: f != frame)),
        st.builds(lambda p, i, v: build(tuple(v if k == i else c for k, c in enumerate(p)),
                                        (0.0, 0.0, 0.0, 1.0)), xyz, st.integers(0, 2), BAD_FLOATS),
        st.builds(lambda p, i, v: build(p, tuple(v if k == i else c for k, c in
                                                 enumerate((0.0, 0.0, 0.0, 1.0)))),
                  xyz, st.integers(0, 3), BAD_FLOATS),
        st.builds(lambda p: build(p, (0.0, 0.0, 0.0, 0.0)), xyz),
    )


# --- joint states and trajectories ---------------------------------------------------------

def malformed_hand_commands() -> st.SearchStrategy[JointState]:
    """Hand commands no hand may execute (stamp left 0: the test sets it): unknown/duplicate
    names, names and positions of different lengths, values outside 0..1000 (and not -1),
    non-finite, -0.6."""
    def build(names, positions, velocities=(), efforts=()):
        msg = JointState()
        msg.name, msg.position = list(names), [float(v) for v in positions]
        msg.velocity, msg.effort = [float(v) for v in velocities], [float(v) for v in efforts]
        return msg
    good = [500.0] * 6
    out_of_range = st.one_of(st.floats(1000.5001, 1e300), st.floats(-1e300, -1.5001),
                             st.floats(-0.9999, -0.5), BAD_FLOATS, st.just(-0.6))
    return st.one_of(
        st.builds(lambda i, v: build(HAND_ACTUATORS, [v if k == i else g for k, g in enumerate(good)]),
                  st.integers(0, 5), out_of_range),
        st.builds(lambda i, v: build(HAND_ACTUATORS, good, [v if k == i else g
                                                             for k, g in enumerate(good)]),
                  st.integers(0, 5), out_of_range),
        st.builds(lambda i, v: build(HAND_ACTUATORS, good, (), [v if k == i else g
                                                                 for k, g in enumerate(good)]),
                  st.integers(0, 5), out_of_range),
        st.builds(lambda n: build(HAND_ACTUATORS, [500.0] * n),
                  st.integers(0, 12).filter(lambda n: n != 6)),
        st.builds(lambda name: build([name, *HAND_ACTUATORS[1:]], good),
                  st.text(max_size=12).filter(lambda s: s not in HAND_ACTUATORS)),
        st.just(build([HAND_ACTUATORS[0]] * 2 + list(HAND_ACTUATORS[2:]), good)),
        st.builds(lambda n: build(HAND_ACTUATORS, good, [500.0] * n),
                  st.integers(1, 12).filter(lambda n: n != 6)),
    )


def malformed_trajectories(current: np.ndarray, start_tolerance: float
                           ) -> st.SearchStrategy[JointTrajectory]:
    """JointTrajectories the UR controller rejects: wrong/duplicate/missing joint names,
    ragged points, non-finite values, first point at t = 0 or times not increasing, a
    start far from ``current``, non-zero final velocity."""
    def build(names=UR_JOINTS, times=(1.0, 2.0), positions=None, velocities=None):
        positions = positions if positions is not None else [list(current), list(current + 0.01)]
        msg = JointTrajectory()
        msg.joint_names = list(names)
        for index, t in enumerate(times):
            point = JointTrajectoryPoint()
            point.positions = [float(v) for v in positions[index]]
            if velocities is not None:
                point.velocities = [float(v) for v in velocities[index]]
            seconds = math.floor(t)
            point.time_from_start = Duration(sec=int(seconds), nanosec=int((t - seconds) * 1e9))
            msg.points.append(point)
        return msg
    near = [list(current), list(current + 0.01)]
    return st.one_of(
        st.builds(lambda i, name: build([name if k == i else n for k, n in enumerate(UR_JOINTS)]),
                  st.integers(0, 5), st.text(max_size=20).filter(lambda s: s not in UR_JOINTS)),
        st.integers(0, 5).map(lambda i: build([n for k, n in enumerate(UR_JOINTS) if k != i])),
        st.just(build(list(UR_JOINTS[:5]) + [UR_JOINTS[0]])),
        st.builds(lambda p, j, v: build(positions=[[v if (r, c) == (p, j) else x
                                                    for c, x in enumerate(row)]
                                                   for r, row in enumerate(near)]),
                  st.integers(0, 1), st.integers(0, 5), NON_FINITE),
        st.builds(lambda n: build(positions=[list(current), list(current + 0.01)[:n]]),
                  st.integers(0, 5)),
        st.just(build(times=(0.0, 1.0))),
        st.builds(lambda t: build(times=(1.0, t)), st.floats(-5.0, 1.0)),
        st.builds(lambda j, offset: build(positions=[
            [x + (offset if c == j else 0.0) for c, x in enumerate(current)],
            list(current + 0.01)]), st.integers(0, 5), st.floats(start_tolerance + 0.2, 3.0)),
        st.builds(lambda v: build(velocities=[[0.0] * 6, [v] + [0.0] * 5]),
                  st.floats(0.01, 10.0)),
    )
