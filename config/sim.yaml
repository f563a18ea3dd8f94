# Simulated cell (MuJoCo): recorder defaults. Lengths metres, angles radians, times seconds.
# The camera pose and the hand geometry come from cell_calibration.yaml (one source of truth).
mka_sim_record:
  ros__parameters:
    frames: 5                 # RGB-D frames to render
    rate_hz: 5.0              # frame rate of the recorded stream
    seed: 0                   # RNG seed: placement, depth noise and holes
    settle_s: 0.3             # simulated time the tools settle before each frame
    storage: mcap             # mcap | sqlite3
    arm_positions: [3.14159, -1.5708, 1.5708, -1.5708, -1.5708, 0.0]  # out of the camera's view
    scene.tools: [drill]      # drill, flashlight, spraybottle, kettle
    scene.table_top_z: 0.0    # table top = robot mounting plane
    camera.width: 640
    camera.height: 480
    camera.focal_px: 615.0    # fx = fy, pixels (RealSense D435 colour at 640x480)
    camera.min_depth_m: 0.15
    camera.max_depth_m: 3.0
    camera.depth_noise_at_1m: 0.001   # std at 1 m, grows with z^2
    camera.hole_fraction: 0.002       # share of depth pixels dropped to 0
    placement.x_range: [0.42, 0.58]
    placement.y_range: [-0.12, 0.12]
    placement.yaw_range: [-3.14159, 3.14159]
    placement.min_separation_m: 0.22
