# The composed cell (ros2 run mka_bringup cell): which parameter files the nodes use and
# the scenario. The files in params_files (real_params_files with --real) are loaded
# first, then this file.
cell:
  ros__parameters:
    params_files: [perception.yaml, grasp.yaml, driver.yaml, fake_arm.yaml, fake_camera.yaml,
                   sim.yaml, cell_demo.yaml]
    real_params_files: [perception.yaml, grasp.yaml, driver.yaml]
    tasks: ["Press Drill", "Hold Drill"]
    every_frame: true             # run every task on every frame of fake_camera_node's
                                  # recording in turn (a placement each); --real: once, live
    enable_motion: true           # the demo arms the driver: its robot is simulated
                                  # (with --real only --enable-motion arms it)
    startup_timeout_s: 60.0
    task_timeout_s: 120.0
    frame_timeout_s: 30.0         # for a frame to be served and to reach keypoint_node
    overlay_timeout_s: 5.0        # for a run's keypoint overlay after the run ended
    output_dir: out/cell          # report, overlays, recording of every topic
    record: true
    camera_node: /fake_camera_node
    driver_node: /driver_node
    perception_node: /keypoint_node
    grasp_node: /grasp_node
    planned_trajectory_topic: /driver_node/planned_trajectory
    base_frame: base_link
    world: mujoco                 # without --real: mujoco (sim_cell_node, the MuJoCo cell placed as the
                                  # recording was, its hand over Modbus) | fake_arm (fake_arm_node +
                                  # the virtual hand: fast, nothing is grasped)
    sim_node: /sim_cell_node
    judgement_timeout_s: 30.0     # after a run that moved: for the sim's judgement of its 10 s hold
