"""UR5 arm core: robot model, IK, trajectories, safety checks and backends (no rclpy)."""
