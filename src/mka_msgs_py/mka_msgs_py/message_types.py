"""ROS message type names (``sensor_msgs/msg/Image``) to their rclpy message classes."""
from __future__ import annotations

import importlib
from typing import Any


def message_class(msgtype: str) -> Any:
    """The message class for a type name such as ``sensor_msgs/msg/Image``.

    Raises ``ValueError`` for a malformed name and ``ImportError``/``AttributeError`` when
    the interface package or type is not installed.
    """
    parts = msgtype.split("/")
    if len(parts) != 3 or not all(parts):
        raise ValueError(f"message type {msgtype!r} is not '<package>/<kind>/<Name>'")
    package, kind, name = parts
    return getattr(importlib.import_module(f"{package}.{kind}"), name)
