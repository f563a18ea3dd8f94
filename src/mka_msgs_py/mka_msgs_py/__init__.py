"""The MKA cell's topic/frame/role contract and the message helpers every node uses.

Everything here except :mod:`mka_msgs_py.node_tools` is a pure core: it imports
message classes but never ``rclpy``.

Modules:

- :mod:`.calibration` — The cell's one geometry file: hand-eye extrinsic, hand mount and
  hand-keypoint triangles.
- :mod:`.camera_info` — ``sensor_msgs/CameraInfo`` -> validated pinhole intrinsics.
- :mod:`.config` — Locating the cell's YAML files: explicit path, ament share, or the source
  tree.
- :mod:`.contract` — Default topic names, frame ids, keypoint roles and joint/actuator
  names.
- :mod:`.diagnostics` — ``diagnostic_msgs`` builders: one ``DiagnosticStatus`` per node.
- :mod:`.images` — ``sensor_msgs/Image`` <-> numpy without cv_bridge.
- :mod:`.message_types` — ROS message type names (``sensor_msgs/msg/Image``) to their rclpy
  message classes.
- :mod:`.node_tools` — Small rclpy helpers shared by every node: QoS, stamp age, parameters,
  diagnostics.
- :mod:`.pairing` — Approximate-time pairing of colour, depth and camera_info
  (message_filters is absent).
- :mod:`.poses` — Rigid transforms (4x4, metres) and the keypoint / pose message forms.
- :mod:`.recording` — rosbag2 recordings (mcap/sqlite3 via rosbags): write, read, pair RGB-D
  frames, replay timing.
- :mod:`.stamps` — ``builtin_interfaces/Time`` stamps: checks and exact conversions (pure, no
  rclpy).
- :mod:`.tasks` — Task sentences such as ``"Press Drill"`` parsed to an (affordance, tool)
  pair.
"""
