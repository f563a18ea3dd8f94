"""Typed errors of the perception core; each message names the problem."""
from __future__ import annotations


class PerceptionError(RuntimeError):
    """Base class: a request could not produce keypoints (the node reports it, keeps running)."""


class UnknownTaskError(PerceptionError, ValueError):
    """The task string does not parse, or its affordance is not a class of the model."""


class NoObjectError(PerceptionError):
    """No object region was found in the frame (mask source failed)."""


class NotEnoughCandidatesError(PerceptionError):
    """Fewer valid candidate keypoints than roles, so roles cannot be assigned distinctly."""


class InvalidDepthError(PerceptionError):
    """A keypoint has no usable depth; the reason per keypoint is in the message."""
