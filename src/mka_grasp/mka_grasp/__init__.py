"""Keypoint-based grasp transformation (KGT): the anchored contact adjustment, wrist and pre-grasp poses, task gestures and grasp_node.

Modules:

- :mod:`.anchored` — The paper's keypoint adjustment: anchor the calibrated contact
  triangle at K0.
- :mod:`.calibration_check` — Plausibility of the calibrated hand-keypoint triangles and
  contact offsets (``config/cell_calibration.yaml``).
- :mod:`.errors` — Typed errors of the grasp core: each names what is wrong with its input.
- :mod:`.far_side_choice` — Choosing, per keypoint, the seen surface point or its far-side
  point.
- :mod:`.fit` — Keypoint adjustment settings, and the least-squares (Kabsch) option.
- :mod:`.gestures` — Coarse task gestures: FAH task_tool pair -> grasp type -> functional
  finger and hand shapes.
- :mod:`.grasp_messages` — ROS message forms of a grasp plan: hand shapes as JointState,
  triangles as markers.
- :mod:`.grasp_node` — grasp_node: object keypoints + task -> flange targets and hand
  gestures (KGT).
- :mod:`.keypoint_frames` — Bringing object keypoints into the robot base frame, and
  rejecting stale ones.
- :mod:`.planner` — The KGT grasp planner: object keypoints + task -> flange targets and
  hand shapes.
- :mod:`.plausibility` — Plausibility limits of object contact keypoints: the refusal rules
  of the anchored KGT.
- :mod:`.triangle` — Keypoint triangles: shape checks, the paper's triangle frame and
  relative transform.
- :mod:`.wrist_target` — Flange targets from the object frame: grasp and pre-grasp poses in
  the base frame.
"""
