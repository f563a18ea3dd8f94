# fake_camera_node: replays a rosbag2 recording (mcap or sqlite3) as a live RealSense.
# Use: fake_camera_node --ros-args --params-file config/fake_camera.yaml -p bag_path:=<folder>
fake_camera_node:
  ros__parameters:
    bag_path: ""                  # rosbag2 folder (or a storage file in it); required
    topics:                       # recorded topics to publish (remap with -r to rename)
      - /camera/camera/color/image_raw
      - /camera/camera/aligned_depth_to_color/image_raw
      - /camera/camera/color/camera_info
    restamp: true                 # stamps become now + the message's offset in the recording
    rate: 1.0                     # playback speed factor
    loop: true                    # start again after the last message
    loop_pause_s: 0.1             # recording-time pause between loops, s
    poll_period_s: 0.005
    diagnostics_period_s: 1.0
    frame_index: -1               # -1: the whole recording; k >= 0: recorded frame k alone,
                                  # looped (a placement of mka-sim-record); settable at run time
    frame_topic: /camera/camera/color/image_raw   # whose messages define the frames
    frame_tolerance_s: 0.02       # other topics' stamps within this of a frame's belong to it
