"""``sensor_msgs/Image`` <-> numpy without cv_bridge.

Supported encodings: ``rgb8``, ``bgr8``, ``mono8``, ``16UC1`` (also ``mono16``)
and ``32FC1``. Row padding (``step``) and ``is_bigendian`` are honoured.
"""
from __future__ import annotations

import sys
from typing import Any

import numpy as np

# encoding -> (numpy dtype, channels)
ENCODINGS: dict[str, tuple[np.dtype, int]] = {
    "rgb8": (np.dtype(np.uint8), 3),
    "bgr8": (np.dtype(np.uint8), 3),
    "mono8": (np.dtype(np.uint8), 1),
    "16UC1": (np.dtype(np.uint16), 1),
    "mono16": (np.dtype(np.uint16), 1),
    "32FC1": (np.dtype(np.float32), 1),
}


def _layout(encoding: str) -> tuple[np.dtype, int]:
    try:
        return ENCODINGS[encoding]
    except KeyError:
        raise ValueError(f"Image.encoding {encoding!r} is not supported; "
                         f"expected one of {sorted(ENCODINGS)}") from None


def image_to_numpy(msg: Any) -> np.ndarray:
    """Return an ``(height, width)`` or ``(height, width, 3)`` array copied from ``msg``.

    Colour images keep their channel order (``bgr8`` stays BGR); use
    :func:`to_rgb` to normalise. Raises ``ValueError`` naming the field at fault.
    """
    dtype, channels = _layout(msg.encoding)
    height, width, step = int(msg.height), int(msg.width), int(msg.step)
    if height <= 0 or width <= 0:
        raise ValueError(f"Image.height/width must be positive, got {height}x{width}")
    row_bytes = width * channels * dtype.itemsize
    if step < row_bytes:
        raise ValueError(f"Image.step {step} is smaller than width*channels*itemsize = {row_bytes}")
    data = bytes(msg.data) if not isinstance(msg.data, (bytes, bytearray, memoryview)) else msg.data
    if len(data) != step * height:
        raise ValueError(f"Image.data has {len(data)} bytes, expected step*height = {step * height}")
    order = ">" if msg.is_bigendian else "<"
    rows = np.frombuffer(data, dtype=np.uint8).reshape(height, step)[:, :row_bytes]
    array = np.ascontiguousarray(rows).view(dtype.newbyteorder(order))
    array = array.astype(dtype.newbyteorder("="), copy=False)
    shape = (height, width, channels) if channels > 1 else (height, width)
    return array.reshape(shape).copy()


def numpy_to_image(array: np.ndarray, encoding: str, header: Any = None) -> Any:
    """Build a ``sensor_msgs/Image`` (native byte order, no padding) from ``array``."""
    from sensor_msgs.msg import Image

    dtype, channels = _layout(encoding)
    array = np.asarray(array)
    expected_ndim = 3 if channels > 1 else 2
    if array.ndim != expected_ndim or (channels > 1 and array.shape[2] != channels):
        raise ValueError(f"array of shape {array.shape} does not fit encoding {encoding!r} "
                         f"({channels} channel{'s' if channels > 1 else ''})")
    if array.dtype != dtype:
        raise ValueError(f"array dtype {array.dtype} does not fit encoding {encoding!r} ({dtype})")
    msg = Image()
    if header is not None:
        msg.header = header
    msg.height, msg.width = int(array.shape[0]), int(array.shape[1])
    msg.encoding = encoding
    msg.is_bigendian = int(sys.byteorder == "big")
    msg.step = msg.width * channels * dtype.itemsize
    msg.data = np.ascontiguousarray(array).tobytes()
    return msg


def to_rgb(array: np.ndarray, encoding: str) -> np.ndarray:
    """Return an RGB ``uint8`` array for an ``rgb8``/``bgr8``/``mono8`` image array."""
    if encoding == "rgb8":
        return array
    if encoding == "bgr8":
        return np.ascontiguousarray(array[..., ::-1])
    if encoding == "mono8":
        return np.repeat(array[..., None], 3, axis=2)
    raise ValueError(f"colour image encoding {encoding!r} is not rgb8, bgr8 or mono8")


def depth_to_metres(array: np.ndarray, encoding: str) -> np.ndarray:
    """Return depth in metres as float32 with NaN for invalid pixels.

    ``16UC1``/``mono16`` are millimetres with 0 invalid; ``32FC1`` is metres with
    NaN, inf, 0 and negatives invalid.
    """
    if encoding in ("16UC1", "mono16"):
        metres = array.astype(np.float32) / 1000.0
    elif encoding == "32FC1":
        metres = array.astype(np.float32, copy=True)
    else:
        raise ValueError(f"depth encoding {encoding!r} is not 16UC1 (mm) or 32FC1 (m)")
    metres[~np.isfinite(metres) | (metres <= 0.0)] = np.nan
    return metres
