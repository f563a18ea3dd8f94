"""Pixel <-> 3D geometry of the perception pipeline: depth lifting (:mod:`.lifting`), each
keypoint's far-side point (:mod:`.far_side`) and the working volume keypoints must lie in
(:mod:`.working_volume`).

Modules:

- :mod:`.far_side` — Far-side points: where a keypoint would lie if its contact is on the
  tool's hidden side.
- :mod:`.lifting` — Lifting 2D keypoints to 3D with aligned depth and the colour intrinsics.
- :mod:`.working_volume` — The working volume: the box in the robot base frame where keypoints may lie.
"""
