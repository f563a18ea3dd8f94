"""Default topic names, frame ids, keypoint roles and joint/actuator names.

Every name here is only a default: nodes expose each as a ROS parameter.
"""
from __future__ import annotations

from typing import Final

# Topics (docs/design.md section 3).
COLOR_TOPIC: Final = "/camera/camera/color/image_raw"
DEPTH_TOPIC: Final = "/camera/camera/aligned_depth_to_color/image_raw"
CAMERA_INFO_TOPIC: Final = "/camera/camera/color/camera_info"
TASK_TOPIC: Final = "/mka/task"
KEYPOINTS_TOPIC: Final = "/mka/keypoints"
# The keypoints (3 poses) followed by their far-side points (3 poses), one message.
KEYPOINTS_WITH_FAR_SIDE_TOPIC: Final = "/mka/keypoints/with_far_side"
KEYPOINTS_DEBUG_TOPIC: Final = "/mka/keypoints/debug"
MARKERS_TOPIC: Final = "/mka/markers"
WRIST_POSE_TOPIC: Final = "/mka/grasp/wrist_pose"
PREGRASP_POSE_TOPIC: Final = "/mka/grasp/pregrasp_pose"
HAND_COMMAND_TOPIC: Final = "/mka/grasp/hand_command"
HAND_PRESHAPE_TOPIC: Final = "/mka/grasp/hand_preshape"
GRASP_MARKERS_TOPIC: Final = "/mka/grasp/markers"
JOINT_STATES_TOPIC: Final = "/joint_states"
# The UR ROS 2 driver: trajectory action of the scaled controller, speed scaling, program state.
FOLLOW_JOINT_TRAJECTORY_ACTION: Final = "/scaled_joint_trajectory_controller/follow_joint_trajectory"
SPEED_SCALING_TOPIC: Final = "/speed_scaling_state_broadcaster/speed_scaling"
PROGRAM_RUNNING_TOPIC: Final = "/io_and_status_controller/robot_program_running"
DIAGNOSTICS_TOPIC: Final = "/diagnostics"

# Frames.
CAMERA_FRAME: Final = "camera_color_optical_frame"
BASE_FRAME: Final = "base_link"
FLANGE_FRAME: Final = "tool0"

# Keypoint roles, in the order of the poses in a keypoint PoseArray.
ROLE_FUNCTIONAL: Final = "functional_finger"
ROLE_LITTLE: Final = "little_finger"
ROLE_WRIST: Final = "wrist"
KEYPOINT_ROLES: Final = (ROLE_FUNCTIONAL, ROLE_LITTLE, ROLE_WRIST)

# Inspire RH56 actuators, in register order; positions 0..1000 (1000 open, -1 hold).
HAND_ACTUATORS: Final = ("little", "ring", "middle", "index", "thumb_bend", "thumb_rotation")
HAND_OPEN: Final = 1000
HAND_CLOSED: Final = 0
HAND_HOLD: Final = -1

UR_JOINTS: Final = (
    "shoulder_pan_joint",
    "shoulder_lift_joint",
    "elbow_joint",
    "wrist_1_joint",
    "wrist_2_joint",
    "wrist_3_joint",
)

# FAH classes in index order (docs/design.md section 7).
AFFORDANCES: Final = ("hold", "press", "click", "clamp", "grip", "open")
TOOLS: Final = (
    "screwdriver", "plug", "kettle", "hammer", "spraybottle", "stapler",
    "flashlight", "bottle", "cup", "mouse", "knife", "pliers",
    "spatula", "scissors", "doorhandle", "lightswitch", "drill", "valve",
)
