"""MuJoCo simulated cell: UR5 + Inspire-like hand + table + primitive tools + RGB-D camera.

Modules:

- :mod:`.assets` — Where the simulation's data files live: the installed share, else the
  source tree.
- :mod:`.backend` — ``mujoco`` arm backend: trajectories and hand commands executed in the
  simulated cell.
- :mod:`.calibrate` — ``mka-sim-calibrate``: measure the contact calibration of the
  simulated hand.
- :mod:`.camera` — Offscreen RGB-D rendering of the cell camera (``MUJOCO_GL=egl`` on
  headless machines).
- :mod:`.cell_config` — The configuration a simulated trial runs with: the shipped files of
  a real cell.
- :mod:`.closed_loop` — One closed-loop grasp trial in the MuJoCo cell, from tool placement
  to the FGS/TPC score.
- :mod:`.evaluate` — ``mka-sim-eval``: closed-loop grasp evaluation (FGS, TPC) per task in
  the MuJoCo cell.
- :mod:`.fah_render` — Randomised FAH-style images of one tool in the MuJoCo cell: egocentric
  (the tool alone on the table) and exocentric (the simulated hand holding it in a task's
  working grasp).
- :mod:`.figure` — The evaluation figure: per-task FGS and TPC bars with the failure
  reasons, as a PNG.
- :mod:`.grasp_metrics` — Functional grasp success (FGS) and 2D-to-physical contact
  consistency (TPC).
- :mod:`.ground_truth` — Ground-truth contact keypoints of the tools in a rendered frame:
  base and camera frames, pixels, and whether the camera sees each point (depth test).
- :mod:`.hand` — An Inspire RH56-like hand authored as MuJoCo bodies on the flange, and its
  unit mapping.
- :mod:`.hand_port` — The simulated hand behind the grasp sequence's hand port (``open`` /
  ``close_to``).
- :mod:`.hand_bank` — The Inspire register bank with the MuJoCo cell's hand behind it.
- :mod:`.held_pose` — The hand holding a tool in a task's working grasp, posed kinematically
  (no physics).
- :mod:`.hold_judge` — The judgement of one grasp attempt in the running MuJoCo cell, by
  the closed loop's metrics.
- :mod:`.judgement` — The simulated cell's verdict on one grasp attempt, and its /diagnostics
  form both ways.
- :mod:`.keypoint_source` — Where the closed loop gets its 3 keypoints: ground truth
  (oracle) or a CMKA checkpoint.
- :mod:`.physics` — Physics state of the cell: arm joints, hand commands, tool poses,
  contacts, stepping.
- :mod:`.placement` — Random tool placements on the table (seeded, so recordings are
  reproducible).
- :mod:`.recorded_placements` — The tool placements of a recording made by
  ``mka-sim-record``, frame by frame.
- :mod:`.record` — ``mka-sim-record``: render randomised tool scenes into a rosbag2
  recording + GT sidecar.
- :mod:`.scene` — Assemble the simulated cell as a MuJoCo model.
- :mod:`.sim_cell_node` — sim_cell_node: the MuJoCo cell behind the real cell's interfaces
  (the only module importing ``rclpy``).
- :mod:`.sim_fah` — ``mka-sim-fah``: render an FAH-layout dataset of the simulated cell's
  tools and tasks.
- :mod:`.sim_world` — One MuJoCo cell that stands in for the real one: arm servos, hand
  registers, tools, judge.
- :mod:`.spec_tools` — Small conversions used while authoring MuJoCo specs (rotations,
  frames).
- :mod:`.surface` — Points on the tools' surfaces: distances, nearest surface points and
  finger contacts.
- :mod:`.tools` — Primitive tools: specs (parts, contact-keypoint ground truth, calibration
  grasps), MuJoCo bodies.
- :mod:`.urdf_arm` — Add a URDF serial arm (the example-robot-data UR5) to a MuJoCo spec,
  link by link.
- :mod:`.visibility` — ``mka-sim-visibility``: how often the cell camera sees each task's
  contact keypoints.

None of them but :mod:`.sim_cell_node` imports ``rclpy``.
"""
