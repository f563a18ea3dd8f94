"""Message type names -> rclpy classes."""
from __future__ import annotations

import pytest


def test_message_class_by_type_name():
    from sensor_msgs.msg import Image

    from mka_msgs_py.message_types import message_class

    assert message_class("sensor_msgs/msg/Image") is Image
    with pytest.raises(ValueError, match="not '<package>/<kind>/<Name>'"):
        message_class("sensor_msgs/Image")
    with pytest.raises(ImportError):
        message_class("no_such_msgs/msg/Thing")
