# keypoint_node parameters (ROS format). Units: seconds, metres, pixels, ratios of the
# image area. The hand-eye extrinsic comes from `calibration` (config/cell_calibration.yaml).
keypoint_node:
  ros__parameters:
    # topics (RealSense realsense-ros 4.x defaults, aligned depth)
    color_topic: /camera/camera/color/image_raw
    depth_topic: /camera/camera/aligned_depth_to_color/image_raw
    camera_info_topic: /camera/camera/color/camera_info
    task_topic: /mka/task
    keypoints_topic: /mka/keypoints
    keypoints_with_far_side_topic: /mka/keypoints/with_far_side   # 6 poses: keypoints, then far-side points
    debug_image_topic: /mka/keypoints/debug
    markers_topic: /mka/markers
    # pairing and triggering
    pair_tolerance_s: 0.02
    info_any_stamp: false
    max_frame_age_s: 2.0
    max_future_stamp_s: 0.05      # frames stamped further ahead of the node clock are dropped
    buffer_duration_s: 0.5        # each stream keeps its last 0.5 s of frames for pairing
    buffer_max_messages: 64       # memory bound per stream
    qos_depth: 5
    task_timeout_s: 1.0           # a task waits this long for a complete fresh pair
    continuous: false
    max_rate_hz: 1.0
    # plausible CameraInfo (anything outside is refused with the reason on /diagnostics)
    camera_info:
      min_focal_per_width: 0.1    # fx, fy in px / image width
      max_focal_per_width: 20.0
      max_focal_aspect: 1.5       # max fx/fy or fy/fx
      max_image_side_px: 8192
      max_abs_distortion: 100.0
    # keypoints outside this box (robot base frame, metres) are refused
    working_volume:
      min_xyz: [-1.0, -1.0, -0.2]
      max_xyz: [1.0, 1.0, 1.2]
    # model: a CMKA checkpoint (fixes backbone and image size); empty = UNTRAINED model
    # built from `backbone`/`image_size` (loud warning, demos only)
    checkpoint: ""
    backbone_weights: ""          # local DINOv2 ViT-S/14 or ViT-B/14 weights (timm or original layout)
    init_seed: 0                  # seed of an untrained model's random init (reproducible demos)
    backbone: vit_small_patch14_dinov2
    image_size: 448               # multiple of 14
    device: cpu                   # cpu or cuda
    num_threads: 0                # torch CPU threads, 0 = torch default
    mask_source: depth            # depth (CPU default) or sam
    crop_to_object: true
    crop_margin: 0.15
    depth_on_object_only: true
    output_frame: base_link       # base_link (via the extrinsic) or camera_color_optical_frame
    calibration: cell_calibration.yaml
    depth_masks:
      num_regions: 3                # S: must equal the checkpoint's candidates.num_regions
      stride: 4
      ransac_iterations: 150        # at most; fewer once ransac_confidence is reached
      ransac_confidence: 0.999      # adaptive stop for the best inlier fraction so far; 1 = all
      plane_threshold_m: 0.008
      min_height_m: 0.012
      max_height_m: 0.4
      min_depth_m: 0.1
      max_depth_m: 3.0
      open_kernel_px: 3
      close_kernel_px: 5
      min_area_ratio: 0.002
      max_area_ratio: 0.4
      selection: center           # center (blob nearest the image centre) or nearest (to the camera)
      seed: 0
    sam:
      model_type: vit_b           # vit_b, vit_l or vit_h
      checkpoint: ""              # local sam_vit_*.pth
      device: cpu
      num_regions: 3                # S: must equal the checkpoint's candidates.num_regions
      max_attempts: 3
      min_area_ratio: 0.002
      max_area_ratio: 0.4
      use_box: true
      prompt_spacing_px: 15
    lifting:
      min_window_px: 1              # depth window half-width, px: grows from 3x3 ...
      window_px: 4                  # ... to 9x9 until min_valid_fraction of it is usable
      min_valid_fraction: 0.25
      min_depth_m: 0.1
      max_depth_m: 5.0
      max_undistortion_error_px: 0.5   # lens model must invert over the image to this, px
      max_distortion_scale: 2.0        # and change no pixel's radius by more than 2x
    # each keypoint's far-side point: the lifted point moved along its camera ray by the
    # chord of a cylinder as wide as the object mask across its local long axis
    # (published on keypoints_with_far_side_topic; grasp_node chooses per role)
    far_side:
      enabled: true
      window_px: 25                 # half-width of the mask window giving the local axis
      min_window_pixels: 5          # fewer object pixels there: no far-side point
      max_walk_px: 200              # the walk across the mask stops after this, each way
