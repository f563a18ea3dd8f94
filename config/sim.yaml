# Simulated cell (MuJoCo): recorder defaults. Lengths metres, angles radians, times seconds.
# The camera pose and the hand geometry come from cell_calibration.yaml (one source of truth).
mka_sim_record:
  ros__parameters:
    frames: 5                 # RGB-D frames to render
    rate_hz: 5.0              # frame rate of the recorded stream
    seed: 0                   # RNG seed: placement, depth noise and holes
    settle_s: 0.3             # simulated time the tools settle before each frame
    storage: mcap             # mcap | sqlite3
    arm_positions: [3.14159, -1.5708, 1.5708, -1.5708, -1.5708, 0.0]  # folded behind the base: only its foot in view, at the image edge
    scene.tools: [drill]      # drill, flashlight, spraybottle, kettle
    scene.table_top_z: 0.0    # table top = robot mounting plane
    camera.width: 640
    camera.height: 480
    camera.focal_px: 615.0    # fx = fy, pixels (RealSense D435 colour at 640x480)
    camera.min_depth_m: 0.15
    camera.max_depth_m: 3.0
    camera.depth_noise_at_1m: 0.001   # std at 1 m, grows with z^2
    camera.hole_fraction: 0.002       # share of depth pixels dropped to 0
    placement.x_range: [0.42, 0.58]
    placement.y_range: [-0.12, 0.12]
    placement.yaw_range: [-3.14159, 3.14159]
    placement.min_separation_m: 0.22

# Closed-loop evaluation (mka-sim-eval) and calibration (mka-sim-calibrate). KGT, arm
# planning and the grasp sequence are NOT set here: they come from the shipped files
# named under files (what a real cell runs); this section holds only what a simulation
# needs besides them. Every report prints the files it used.
mka_sim_eval:
  ros__parameters:
    files:
      grasp: grasp.yaml             # grasp_node: calibration, gestures, fit, approach
      driver: driver.yaml           # driver_node: model, limits, workspace, planner, ik, sequence
      contact_calibration: sim_contact_calibration.yaml  # sim-only overlay, measured by mka-sim-calibrate
    initial_arm: [-0.3724, -1.9424, 1.4158, -1.0442, -1.5708, -0.3724]  # rad; flange (0.3, 0, 0.6) m, hand down
    observe_arm: [3.14159, -1.5708, 1.5708, -1.5708, -1.5708, 0.0]      # rad; while the frame is taken: out of the camera's view
    start_back_from_pregrasp_m: 0.03    # trial starts this far behind the pre-grasp, on the approach line
    settle_s: 0.5                       # simulated time the placed tool settles
    sample_period_s: 0.1                # hold sampling period
    min_contact_force_n: 1.0            # functional finger on the functional geom: normal force above this (N)
    tpc_radius_m: 0.02                  # TPC: radius of each role's contact region around its GT contact
    camera:                   # the trial's frame: the recorder's sensor above (noise drawn per trial)
      width: 640
      height: 480
      focal_px: 615.0
      min_depth_m: 0.15
      max_depth_m: 3.0
      depth_noise_at_1m: 0.001
      hole_fraction: 0.002
    placement:
      x_range: [0.42, 0.58]     # tool position in base_link (m)
      y_range: [-0.12, 0.12]
      yaw_range: [-3.14159, 3.14159]  # default; tools.yaml narrows it per tool (rest.yaw_range)
      min_separation_m: 0.22
      max_tries: 200
    hand_port:
      check_period_s: 0.02      # the sim hand's settle check period (s)
      settle_velocity: 0.05     # rad/s: a finger slower than this has settled (a thumb back-driven by its own rotation creeps at ~0.04)
      force_reached_fraction: 0.95  # ... or one pushing with this share of its force limit ("force reached")
      creep_velocity: 0.2       # ... while slower than this (rad/s): blocked, not accelerating
      reached_tolerance: 0.05   # rad
    fgs:
      hold_s: 10.0                    # the paper's 10 s hold
      min_lift_m: 0.05                # tool's centre of mass at least this above rest during the hold
      max_slip_m: 0.02                # largest drop in the hand during the hold
      contact_fraction: 0.9           # share of hold samples with the functional finger on the functional part

# The MuJoCo cell behind the real cell's interfaces (ros2 run mka_sim sim_cell_node): the UR
# driver's action interface over the simulated arm, the Inspire hand over Modbus TCP on
# 127.0.0.1, the tools where a recording placed them, and the judgement of each attempt
# by the fgs settings of mka_sim_eval above (docs/sim.md).
sim_cell_node:
  ros__parameters:
    recording: ""                 # mka-sim-record rosbag2 folder (its ground_truth.json); the demo's is set in cell_demo.yaml
    frame_index: 0                # run-time input: the placement (recorded frame) to reset the world to
    task: ""                      # run-time input: the task whose attempt is judged ("" = none)
    eval_config: sim.yaml         # its mka_sim_eval section: fgs, sample_period_s, min_contact_force_n, scene
    grasp_file: grasp.yaml        # grasp_node's file: its gesture table names the functional finger
    hand_tcp_port: 50600          # Modbus TCP port of the hand on 127.0.0.1 (0 = a free port)
    max_catch_up_s: 0.05          # most simulated time one control cycle steps (s)
    control_period_s: 0.008       # hand set-point and judge sampling step (simulated s)
    # the UR driver's interface, as fake_arm_node serves it (config/fake_arm.yaml)
    action_name: /scaled_joint_trajectory_controller/follow_joint_trajectory
    joint_states_topic: /joint_states
    speed_scaling_topic: /speed_scaling_state_broadcaster/speed_scaling
    program_running_topic: /io_and_status_controller/robot_program_running
    publish_rate_hz: 125.0        # control cycle and /joint_states
    status_rate_hz: 25.0          # speed scaling and action feedback
    start_tolerance: 0.05         # rad, first point vs measured joints; farther: goal rejected
    path_tolerance: 0.2           # rad, where a goal gives 0
    goal_tolerance: 0.1           # rad, where a goal gives 0
    goal_time_tolerance_s: 0.0    # s, where a goal gives 0 (0 = no limit)
    speed_scaling: 1.0            # run-time input: the pendant's speed slider, 0..1
    robot_program_running: true   # run-time input: false = External Control stopped
    hand:                         # the simulated Inspire's registers (docs/sim.md)
      hand_id: 1
      max_rate: 2000.0            # set-point speed at SPEED_SET 1000, units/s
      units_per_newton: 100.0     # FORCE_ACT units per newton of contact force
      reached_tolerance: 15       # units: |ANGLE_ACT - ANGLE_SET| within this = position reached
      blocked_torque_fraction: 0.95  # a closing finger at this share of its servo torque ...
      blocked_velocity: 0.2       # ... and slower than this (rad/s) is blocked: force reached
      temperature_c: 35
