# The cell's geometry: the one file every node reads (hand-eye extrinsic, hand mount,
# hand-keypoint triangles). Lengths in metres, quaternions (x, y, z, w).
#
# camera_extrinsic: pose of the colour optical frame (REP-103 optical: z forward,
#   x right, y down) in the robot base frame. Replace the default with your hand-eye
#   calibration result (e.g. from easy_handeye2 or OpenCV calibrateHandEye). The default
#   is a camera 0.8 m above a point 0.5 m in front of the base, looking straight down.
camera_extrinsic:
  parent_frame: base_link
  child_frame: camera_color_optical_frame
  xyz: [0.5, 0.0, 0.8]
  quaternion_xyzw: [0.7071067811865476, -0.7071067811865476, 0.0, 0.0]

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
