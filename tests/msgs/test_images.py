"""image_to_numpy / numpy_to_image: encodings, row padding, byte order, bad fields."""
from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings, strategies as st
from hypothesis.extra import numpy as hnp
from sensor_msgs.msg import Image

from mka_msgs_py.images import (ENCODINGS, depth_to_metres, image_to_numpy, numpy_to_image,
                                to_rgb)


def _shape(encoding: str, h: int, w: int) -> tuple[int, ...]:
    return (h, w, 3) if ENCODINGS[encoding][1] == 3 else (h, w)


@settings(max_examples=60, deadline=None)
@given(encoding=st.sampled_from(sorted(ENCODINGS)), h=st.integers(1, 9), w=st.integers(1, 9),
       data=st.data())
def test_round_trip_every_encoding(encoding, h, w, data):
    dtype = ENCODINGS[encoding][0]
    elements = (st.floats(-1e6, 1e6, width=32, allow_nan=False) if dtype.kind == "f" else None)
    array = data.draw(hnp.arrays(dtype, _shape(encoding, h, w), elements=elements))
    back = image_to_numpy(numpy_to_image(array, encoding))
    np.testing.assert_array_equal(back, array)


@settings(max_examples=40, deadline=None)
@given(encoding=st.sampled_from(sorted(ENCODINGS)), h=st.integers(1, 6), w=st.integers(1, 6),
       pad=st.integers(0, 7), big=st.booleans(), data=st.data())
def test_padding_and_byte_order_are_honoured(encoding, h, w, pad, big, data):
    dtype, _ = ENCODINGS[encoding]
    elements = (st.floats(-1e3, 1e3, width=32, allow_nan=False) if dtype.kind == "f" else None)
    array = data.draw(hnp.arrays(dtype, _shape(encoding, h, w), elements=elements))
    wire = array.astype(dtype.newbyteorder(">" if big else "<"))
    row = wire.reshape(h, -1).view(np.uint8)
    padded = np.concatenate([row, np.full((h, pad), 0xAB, np.uint8)], axis=1)
    msg = Image(height=h, width=w, encoding=encoding, is_bigendian=int(big),
                step=row.shape[1] + pad, data=padded.tobytes())
    np.testing.assert_array_equal(image_to_numpy(msg), array)


def test_unknown_encoding_names_the_field():
    msg = Image(height=1, width=1, encoding="yuv422", step=2, data=b"\0\0")
    with pytest.raises(ValueError, match="Image.encoding 'yuv422'"):
        image_to_numpy(msg)


def test_wrong_data_size_names_the_field():
    msg = Image(height=2, width=2, encoding="mono8", step=2, data=b"\0\0\0")
    with pytest.raises(ValueError, match="Image.data has 3 bytes"):
        image_to_numpy(msg)


def test_step_too_small_names_the_field():
    msg = Image(height=1, width=4, encoding="rgb8", step=6, data=bytes(6))
    with pytest.raises(ValueError, match="Image.step 6"):
        image_to_numpy(msg)


def test_array_not_fitting_encoding_is_rejected():
    with pytest.raises(ValueError, match="does not fit encoding"):
        numpy_to_image(np.zeros((2, 2), np.uint8), "rgb8")
    with pytest.raises(ValueError, match="dtype"):
        numpy_to_image(np.zeros((2, 2), np.float64), "32FC1")


def test_bgr_is_swapped_to_rgb():
    bgr = np.array([[[1, 2, 3]]], np.uint8)
    np.testing.assert_array_equal(to_rgb(bgr, "bgr8"), [[[3, 2, 1]]])
    np.testing.assert_array_equal(to_rgb(bgr, "rgb8"), bgr)


def test_depth_units_and_invalid_values():
    mm = np.array([[0, 1000, 1500]], np.uint16)
    np.testing.assert_allclose(depth_to_metres(mm, "16UC1"), [[np.nan, 1.0, 1.5]])
    metres = np.array([[np.nan, 0.0, -1.0, np.inf, 0.75]], np.float32)
    out = depth_to_metres(metres, "32FC1")
    assert np.isnan(out[0, :4]).all() and out[0, 4] == pytest.approx(0.75)
    with pytest.raises(ValueError, match="depth encoding"):
        depth_to_metres(mm, "rgb8")
