"""The MKA cell's topic/frame/role contract and the message helpers every node uses.

Everything here except :mod:`mka_msgs_py.node_tools` is a pure core: it imports
message classes but never ``rclpy``.
"""
