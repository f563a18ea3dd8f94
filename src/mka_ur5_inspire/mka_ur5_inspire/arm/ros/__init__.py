"""rclpy side of the arm: message conversion, FollowJointTrajectory messages and the UR ROS 2
driver backend.

Modules:

- :mod:`.controller_server` — The UR driver's interface (FollowJointTrajectory server,
  joint states, speed scaling, program state) over a scaled controller and any plant.
- :mod:`.follow_joint_trajectory` — ``control_msgs/action/FollowJointTrajectory`` messages
  <-> arm core types.
- :mod:`.messages` — Conversions between the arm core types and trajectory_msgs /
  sensor_msgs messages.
- :mod:`.ur_driver_backend` — ``ros_ur_driver`` backend: the UR ROS 2 driver's
  scaled_joint_trajectory_controller.
"""
