# Overrides for the demo on the bundled recording (scripts/demo.sh). Loaded by the cell
# without --real only: the MuJoCo cell (sim_cell_node, cell.world: mujoco) stands in for the
# UR driver and the Inspire hand (driver_node's hand then talks Modbus to it), or with
# --world fake_arm fake_arm_node and the byte-level virtual hand below; nothing here talks
# to hardware.
#
# DEMO ONLY — keypoint_node uses models/cmka_sim_cell.pt: CMKA trained on FAH-layout
# images rendered from this MuJoCo cell, with a small random-init backbone (no DINOv2
# weights can be downloaded here; docs/learning.md). Its keypoints land on the tool, but
# not on the task's contacts. KGT runs with the shipped limits of config/grasp.yaml
# (anchored adjustment, plausibility limits); the report prints how far the keypoints are
# from the calibrated contact triangle (the residual). Freshness limits (grasp_node
# keypoint_timeout_s, driver_node request.max_age_s) are the shipped ones too.
fake_camera_node:
  ros__parameters:
    bag_path: tests/fixtures/recordings/demo
sim_cell_node:                    # the composed cell sets it to fake_camera_node's bag_path
  ros__parameters:
    recording: tests/fixtures/recordings/demo
keypoint_node:
  ros__parameters:
    checkpoint: models/cmka_sim_cell.pt
driver_node:
  ros__parameters:
    backend: ros_ur_driver
    hand:
      transport: sim
