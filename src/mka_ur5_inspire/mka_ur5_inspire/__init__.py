"""UR5 arm and Inspire RH56 hand: kinematics, IK, jerk-limited trajectories, safety limits, arm and hand backends, driver_node, fake_arm_node and hand_node."""
