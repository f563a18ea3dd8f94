# The cell's geometry: the one file every node reads (hand-eye extrinsic, hand mount,
# hand-keypoint triangles, contact offsets per grasp type). Lengths in metres, quaternions (x, y, z, w).
#
# camera_extrinsic: pose of the colour optical frame (REP-103 optical: z forward,
#   x right, y down) in the robot base frame. A real cell replaces it with its hand-eye
#   calibration result (e.g. from easy_handeye2 or OpenCV calibrateHandEye). The default
#   is the simulated cell's mount: an oblique camera at (0.85, -0.70, 0.45) m in front of
#   and beside the table, aimed at (0.50, 0.00, 0.05) m (27 deg below horizontal, image x
#   parallel to the table). It was chosen with `mka-sim-visibility --trials 20 --seed 7777`
#   (placement seed 7777, used for this choice only) among five oblique mounts as the one
#   that sees the functional contact of Press Drill / Click Flashlight / Press Spraybottle
#   most often on average (75 / 80 / 85 %; all three contacts 25 / 30 / 25 %); the
#   earlier top-down mount (0.8 m above (0.5, 0, 0)) saw it in 0 / 35 / 0 % (docs/sim.md).
camera_extrinsic:
  parent_frame: base_link
  child_frame: camera_color_optical_frame
  xyz: [0.85, -0.7, 0.45]
  quaternion_xyzw: [-0.8301488979759298, -0.195971571368857, 0.119923090834347, 0.5080023648461759]

# hand_mount: pose of the Inspire hand's base frame in the UR flange frame (tool0),
# i.e. the adapter plate. Identity means the hand base sits on the flange face.
hand_mount:
  parent_frame: tool0
  xyz: [0.0, 0.0, 0.0]
  quaternion_xyzw: [0.0, 0.0, 0.0, 1.0]

# hand_triangles: the hand keypoints of each functional finger in tool0 (metres):
#   functional = tip of the functional finger (index, or thumb for 'click' tasks),
#   little     = tip of the little finger,
#   wrist      = centre of the palm base.
# Defaults reproduce the authors' measured Inspire triangle for the index finger:
# |F-W| = |L-W| = 0.160 m, |F-L| = 0.070 m, with the fingers along +z of tool0 and
# the palm facing -y. To re-measure on your hand: command the task's closed gesture,
# touch each of the three points with a calibrated probe held by the arm (or read them
# off the hand's URDF at that gesture), and write the points here in tool0.
hand_triangles:
  index:
    functional: [0.035, -0.040, 0.21613]
    little: [-0.035, -0.040, 0.21613]
    wrist: [0.0, -0.040, 0.060]
  thumb:
    functional: [0.040, -0.090, 0.150]
    little: [-0.035, -0.040, 0.21613]
    wrist: [0.0, -0.040, 0.060]

# contact_offsets: the "keypoint relative position calibration" of every grasp type
# (names from config/gestures.yaml). Per grasp type and role, in tool0 and metres:
#   object contact point minus the hand keypoint of the same role, with the grasp type's
#   closed gesture holding the part:
#   functional = contact of the functional finger's pad on the functional part (trigger,
#                button) minus hand_triangles.<finger>.functional,
#   little     = little finger's contact on the grasp part minus hand_triangles.<finger>.little,
#   wrist      = the wrist's projection onto the tool minus hand_triangles.<finger>.wrist.
# KGT places the contact triangle (hand triangle + offsets) so that the functional
# contact lands exactly on the functional keypoint K0 (docs/grasp.md).
# How to measure on a real hand: put the part in the hand, command the grasp type's
# closed gesture, and record in tool0 (a calibrated probe held by the arm, or the
# hand's URDF at the measured joint angles plus the part's pose) where the functional
# fingertip's pad and the little finger touch the part, and the point of the part's
# surface straight below the palm base (along the palm normal, -y); subtract the hand
# triangle's points. A simulator can write its own values into an overlay file holding
# only this section (grasp_node parameter contact_calibration_file).
# The values below are NOMINAL, not measured: fingertip pads (8 mm pad radius) of a
# two-phalanx model of the RH56 fingers (knuckle at z 0.13 m, tips on the hand
# triangle, both joints flexing 1.5 rad at 0 units, thumb bend 0.8 rad) at the gesture
# halfway between pre-shape and closed, where the fingers first meet the part; wrist:
# +0.02 m in y (the part touches the palm surface) for power grasps, -0.03 m (the part
# sits at the fingertips) for pinches and presses. Re-measure them for your hand.
contact_offsets:
  trigger_press:
    functional: [0.0, -0.048, -0.049]
    little: [0.0, -0.048, -0.098]
    wrist: [0.0, 0.02, 0.0]
  slender_power_wrap:
    functional: [0.0, -0.052, -0.067]
    little: [0.0, -0.052, -0.067]
    wrist: [0.0, 0.02, 0.0]
  wrap_thumb_button:
    functional: [-0.052, 0.005, -0.008]
    little: [0.0, -0.049, -0.094]
    wrist: [0.0, 0.02, 0.0]
  flat_palm_press:
    functional: [0.0, -0.038, -0.028]
    little: [0.0, -0.038, -0.028]
    wrist: [0.0, 0.02, 0.0]
  lateral_pinch:
    functional: [0.0, -0.052, -0.077]
    little: [0.0, -0.035, -0.12]
    wrist: [0.0, -0.03, 0.0]
  blade_clamp:
    functional: [0.0, -0.05, -0.054]
    little: [0.0, -0.048, -0.098]
    wrist: [0.0, -0.03, 0.0]
  large_cylinder_wrap:
    functional: [0.0, -0.045, -0.04]
    little: [0.0, -0.045, -0.04]
    wrist: [0.0, 0.02, 0.0]
  handle_wrap:
    functional: [0.0, -0.05, -0.054]
    little: [0.0, -0.05, -0.054]
    wrist: [0.0, 0.02, 0.0]
  hook:
    functional: [0.0, -0.048, -0.049]
    little: [0.0, -0.048, -0.049]
    wrist: [0.0, 0.02, 0.0]
  thumb_press:
    functional: [-0.048, 0.004, -0.006]
    little: [0.0, -0.047, -0.045]
    wrist: [0.0, -0.03, 0.0]
  handle_grip_index_guide:
    functional: [0.0, -0.048, -0.049]
    little: [0.0, -0.052, -0.063]
    wrist: [0.0, 0.02, 0.0]
  circular_twist:
    functional: [0.0, -0.045, -0.04]
    little: [0.0, -0.045, -0.04]
    wrist: [0.0, 0.02, 0.0]
  scissors_loops:
    functional: [0.0, -0.051, -0.058]
    little: [0.0, -0.042, -0.11]
    wrist: [0.0, -0.03, 0.0]
  pliers_squeeze:
    functional: [0.0, -0.052, -0.072]
    little: [0.0, -0.052, -0.072]
    wrist: [0.0, 0.02, 0.0]
