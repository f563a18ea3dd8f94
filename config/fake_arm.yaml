# fake_arm_node: stands in for the UR ROS 2 driver (tests, demos without a robot).
fake_arm_node:
  ros__parameters:
    trajectory_topic: /scaled_joint_trajectory_controller/joint_trajectory
    joint_states_topic: /joint_states
    publish_rate_hz: 125.0
    initial_positions: [0.0, -1.5707963267948966, 1.5707963267948966, -1.5707963267948966, -1.5707963267948966, 0.0]
    start_tolerance: 0.05         # rad, first point vs current state
    replay_bag: ""                # rosbag2 folder: replay its joint states instead of simulating
    replay_topic: /joint_states
    replay_loop: false
