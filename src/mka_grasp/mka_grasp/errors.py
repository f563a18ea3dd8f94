"""Typed errors of the grasp core: each names what is wrong with its input."""
from __future__ import annotations


class KeypointError(ValueError):
    """Object keypoints that cannot produce a grasp.

    ``reason`` is one of the class constants, so callers (and diagnostics) can
    tell the cases apart without parsing the message.
    """

    WRONG_SHAPE = "wrong_shape"
    NON_FINITE = "non_finite"
    OUT_OF_RANGE = "out_of_range"
    COINCIDENT = "coincident"
    COLLINEAR = "collinear"
    RESIDUAL = "residual_too_large"
    CONTACT_SPAN = "contact_span_out_of_range"
    TRIANGLE_ANGLE = "triangle_angle_out_of_range"
    BELOW_TABLE = "below_table"
    UNKNOWN_FRAME = "unknown_frame"
    STALE = "stale"

    def __init__(self, reason: str, message: str) -> None:
        super().__init__(f"{reason}: {message}")
        self.reason = reason


class CalibrationError(ValueError):
    """A hand-keypoint triangle or contact calibration that is missing, degenerate or
    implausible."""


class GestureError(ValueError):
    """A gesture table that is malformed, or a task with no gesture."""
