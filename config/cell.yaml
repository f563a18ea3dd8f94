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
#
# DEMO ONLY — no trained checkpoint ships (docs/learning.md says why), so keypoint_node
# runs an untrained, seeded model whose keypoints are arbitrary points on the object.
# To let such keypoints run through the whole chain, the KGT residual bound is opened
# from the safe 0.02 m of config/grasp.yaml to 0.5 m; the report prints the residual.
# Never copy these two grasp_node values to a real cell.
fake_camera_node:
  ros__parameters:
    bag_path: tests/fixtures/recordings/demo
grasp_node:
  ros__parameters:
    fit:
      max_residual_m: 0.5
    keypoint_timeout_s: 10.0
driver_node:
  ros__parameters:
    backend: ros_ur_driver
    hand:
      transport: sim
