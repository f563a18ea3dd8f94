"""FrameIndex: which recorded messages make up frame k, and clear errors for bad k."""
from __future__ import annotations

import numpy as np
import pytest
from mka_msgs_py.contract import CAMERA_FRAME, CAMERA_INFO_TOPIC, COLOR_TOPIC, DEPTH_TOPIC
from mka_msgs_py.images import image_to_numpy
from mka_msgs_py.recording import (FrameIndex, FrameSelectionError, Recording, RecordingWriter,
                                   camera_info_message, image_message)

from .conftest import FRAMES, INTRINSICS, PERIOD_NS, START_NS, frame_arrays

TOPICS = [COLOR_TOPIC, DEPTH_TOPIC, CAMERA_INFO_TOPIC]


def test_frame_k_is_the_kth_colour_frame_with_its_depth_and_camera_info(tiny_bag):
    with Recording(tiny_bag) as recording:
        index = FrameIndex(recording, TOPICS, COLOR_TOPIC)
        assert index.count == FRAMES
        frame = index.frame(2)
        assert frame.index == 2
        assert [m.topic for m in frame.messages] == TOPICS
        colour = image_to_numpy(recording.decode(frame.messages[0]))
    assert np.all(colour[..., 0] == 2), "the red channel is the frame index"
    assert frame.stamp_ns == frame.earliest_ns == START_NS + 2 * PERIOD_NS
    assert {m.log_time_ns for m in frame.messages} == {frame.stamp_ns}


def test_other_topics_join_the_frame_with_the_nearest_stamp_within_tolerance(tmp_path):
    """Depth stamped 5 ms after colour belongs to that colour frame; 50 ms off does not."""
    path = tmp_path / "offset"
    with RecordingWriter(path) as writer:
        for index, depth_offset_ns in enumerate((5_000_000, 50_000_000)):
            stamp = START_NS + index * PERIOD_NS
            rgb, depth = frame_arrays(index)
            writer.write(COLOR_TOPIC, image_message(rgb, "rgb8", CAMERA_FRAME, stamp), stamp)
            writer.write(DEPTH_TOPIC, image_message(depth, "16UC1", CAMERA_FRAME,
                                                    stamp + depth_offset_ns), stamp)
            writer.write(CAMERA_INFO_TOPIC, camera_info_message(INTRINSICS, CAMERA_FRAME, stamp),
                         stamp)
    with Recording(path) as recording:
        index = FrameIndex(recording, TOPICS, COLOR_TOPIC, tolerance_s=0.02)
        depth = recording.decode(index.frame(0).messages[1])
        assert image_to_numpy(depth)[1, 1] == 500
        with pytest.raises(FrameSelectionError, match=f"frame 1 of offset is incomplete: no "
                                                      f"{DEPTH_TOPIC} message within 0.02 s"):
            index.frame(1)


def test_a_frame_is_read_from_the_span_of_its_log_times_only(tmp_path):
    """Members logged apart (camera_info 10 ms before colour, depth 30 ms after) are all
    found, and serving a frame reads no message outside their span."""
    path = tmp_path / "spread"
    with RecordingWriter(path) as writer:
        for index in range(4):
            stamp = START_NS + index * PERIOD_NS
            rgb, depth = frame_arrays(index)
            writer.write(CAMERA_INFO_TOPIC, camera_info_message(INTRINSICS, CAMERA_FRAME, stamp),
                         stamp - 10_000_000)
            writer.write(COLOR_TOPIC, image_message(rgb, "rgb8", CAMERA_FRAME, stamp), stamp)
            writer.write(DEPTH_TOPIC, image_message(depth, "16UC1", CAMERA_FRAME, stamp),
                         stamp + 30_000_000)
    with Recording(path) as recording:
        index = FrameIndex(recording, TOPICS, COLOR_TOPIC)
        read, messages = [], recording.messages

        def counted(*args, **kwargs):
            for message in messages(*args, **kwargs):
                read.append(message.log_time_ns)
                yield message

        recording.messages = counted
        frame = index.frame(2)
        stamp = START_NS + 2 * PERIOD_NS
        assert sorted(m.topic for m in frame.messages) == sorted(TOPICS)
        assert sorted(read) == [stamp - 10_000_000, stamp, stamp + 30_000_000]
        assert frame.earliest_ns == stamp - 10_000_000
        window = [m.log_time_ns for m in messages(TOPICS, stamp, stamp + 30_000_000)]
        assert window == [stamp], "the span is half-open: [start_ns, stop_ns)"


@pytest.mark.parametrize("bad", [FRAMES, -1, 99, "2", 1.0, True])
def test_a_frame_outside_the_recording_is_a_clear_error(tiny_mcap, bad):
    with Recording(tiny_mcap) as recording:
        index = FrameIndex(recording, TOPICS, COLOR_TOPIC)
        with pytest.raises(FrameSelectionError,
                           match=rf"holds {FRAMES} frames on {COLOR_TOPIC} \(0..{FRAMES - 1}\)"):
            index.frame(bad)


def test_the_frame_topic_must_be_replayed(tiny_mcap):
    with Recording(tiny_mcap) as recording:
        with pytest.raises(FrameSelectionError, match="is not one of the replayed topics"):
            FrameIndex(recording, [DEPTH_TOPIC], COLOR_TOPIC)
        with pytest.raises(FrameSelectionError, match="tolerance must be >= 0"):
            FrameIndex(recording, TOPICS, COLOR_TOPIC, tolerance_s=-0.1)
