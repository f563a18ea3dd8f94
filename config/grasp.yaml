# grasp_node parameters (docs/grasp.md). Lengths in metres, times in seconds.
# Use: grasp_node --ros-args --params-file config/grasp.yaml
# Floating-point parameters must be written with a decimal point (0.0, not 0).
grasp_node:
  ros__parameters:
    # Cell geometry (hand-eye extrinsic, hand-keypoint triangles, contact offsets) and
    # gesture table: paths, or names in the installed/source config folder.
    calibration_file: cell_calibration.yaml
    gestures_file: gestures.yaml
    # Optional overlay holding only contact_offsets (e.g. values measured in simulation);
    # its grasp types replace those of calibration_file. "" = none.
    contact_calibration_file: ""
    keypoints_topic: /mka/keypoints          # geometry_msgs/PoseArray, 3 poses F, L, W
    task_topic: /mka/task                    # std_msgs/String, e.g. "Press Drill"
    wrist_pose_topic: /mka/grasp/wrist_pose        # PoseStamped, tool0 target in base frame
    pregrasp_pose_topic: /mka/grasp/pregrasp_pose  # PoseStamped, retreated along approach
    hand_command_topic: /mka/grasp/hand_command    # JointState, closed gesture (0..1000)
    hand_preshape_topic: /mka/grasp/hand_preshape  # JointState, pre-shape gesture
    markers_topic: /mka/grasp/markers              # MarkerArray, object + hand triangles
    diagnostics_topic: /diagnostics
    # Frame ids of the calibration's base and camera frames; "" = as in the calibration.
    base_frame: ""
    camera_frame: ""
    keypoint_timeout_s: 3.0      # reject keypoints whose stamp (= image stamp) is older; CPU perception takes ~1 s
    marker_line_width_m: 0.005
    far_side:
      # Plan from the keypoints with their far-side points (PoseArray, 6 poses: F, L, W, then
      # the point behind each along its camera ray): per role the seen or the far-side point,
      # whichever combination fits the grasp type's contact triangle (docs/grasp.md).
      # false = plan from keypoints_topic alone.
      enabled: true
      keypoints_topic: /mka/keypoints/with_far_side
    fit:
      adjustment: anchored       # anchored (paper: functional contact exactly on K0) | kabsch
      max_residual_m: 0.02       # kabsch only: largest RMS residual per point; anchored reports it
      min_side_m: 0.005          # object keypoints closer than this are coincident
      min_height_m: 0.002        # smallest triangle altitude; below it they are collinear
    plausibility:                # refusal limits of the contact keypoints (base frame)
      min_contact_span_m: 0.02   # K0-K1 (functional to little finger contact) distance range
      max_contact_span_m: 0.25
      min_angle_deg: 10.0        # each interior angle of K0K1K2 within this range
      max_angle_deg: 160.0
      min_z_m: 0.0               # no keypoint below the table top (base z of the table top)
    approach:
      # Direction of the final approach in the hand frame H (x = wrist->functional tip,
      # z = palm normal): along the fingers and 22 deg into the palm. The part enters the
      # aperture between the open thumb and the fingers and ends at the palm near the
      # knuckles without touching a finger; straight out of the palm (0, 0, 1) would push
      # the open thumb, which stands in front of the palm, into the part. Same for sim and real.
      approach_axis: [0.907, 0.203, 0.37]
      # Pre-grasp = grasp moved back against approach_axis by this much. The arm interpolates
      # this last leg in joint space, so it sags off the straight line (measured in the sim
      # cell: up to 20 mm at 0.10 m, about quadratic in the length); 0.08 m keeps the open
      # hand clear of the part at the pre-grasp and the sag small enough for the 40 mm
      # flashlight barrel to pass between the open thumb and the fingers.
      pregrasp_distance_m: 0.08
    hand_triangle:                     # plausibility of the calibrated hand and contact triangles
      min_side_m: 0.02
      max_side_m: 0.30
      min_height_m: 0.01
      max_contact_offset_m: 0.15       # longest contact offset (contact minus hand keypoint)
