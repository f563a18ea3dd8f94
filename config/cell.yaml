# The composed cell (ros2 run mka_grasp cell): which parameter files the nodes use, the
# scenario, and the overrides for the demo on the bundled recording. Loaded after the
# files in params_files, so its node sections win.
cell:
  ros__parameters:
    params_files: [perception.yaml, grasp.yaml, driver.yaml, fake_arm.yaml, fake_camera.yaml]
    tasks: ["Press Drill", "Hold Drill"]
    enable_motion: true           # the demo arms the driver: its arm is fake_arm_node
    startup_timeout_s: 60.0
    task_timeout_s: 120.0
    output_dir: out/cell          # report, overlays, recording of every topic
    record: true
    driver_node: /driver_node
    perception_node: /keypoint_node
    grasp_node: /grasp_node
    planned_trajectory_topic: /driver_node/planned_trajectory
    base_frame: base_link

# Demo overrides: the fake arm stands in for the UR driver and the hand is the
# byte-level virtual Inspire hand, so nothing here talks to hardware.
fake_camera_node:
  ros__parameters:
    bag_path: tests/fixtures/recordings/demo
driver_node:
  ros__parameters:
    backend: ros_ur_driver
    hand:
      transport: sim
