"""rclpy side of the arm: message conversion and the UR ROS 2 driver backend."""
