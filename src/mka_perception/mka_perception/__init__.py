"""CMKA functional keypoint affordances: DINOv2 features, candidate proposal, learned selection, depth lifting, keypoint_node and fake_camera_node.

Modules:

- :mod:`.errors` — Typed errors of the perception core; each message names the problem.
- :mod:`.evaluate` — ``mka-eval``: KLD/SIM/NSS of CMKA, ReKep* and centroid keypoints on an
  FAH test split.
- :mod:`.evaluation` — Scoring keypoint predictions against FAH heatmaps: metrics, heatmap
  rendering, baselines, reports.
- :mod:`.fake_camera_node` — fake_camera_node: replay a rosbag2 recording (mcap/sqlite3) as
  a live RealSense stream.
- :mod:`.geometry` — Pixel <-> 3D geometry of the perception pipeline: depth lifting and the
  working volume.
- :mod:`.keypoint_node` — keypoint_node: RGB-D frames + a task string -> three role-ordered
  3D keypoints.
- :mod:`.learning` — Weakly supervised CMKA training: FAH data, the exocentric branch,
  losses and the trainer.
- :mod:`.masks` — Object region masks for LMSC: ``depth`` (support-plane removal, CPU
  default) and ``sam`` (segment_anything prompted automatically from the depth object).
- :mod:`.model` — The CMKA keypoint model (paper Sec. III-A), in small modules:
- :mod:`.overlay` — Debug overlay of a :class:`~mka_perception.pipeline.Prediction` on the
  colour image.
- :mod:`.pipeline` — Inference pipeline, usable from Python without ROS:
  ``KeypointPredictor.predict(rgb, depth, intrinsics, task) -> Prediction``.
- :mod:`.pretrain_backbone` — ``mka-pretrain-backbone``: a part-aware backbone from rendered
  part masks (stand-in for DINOv2).
- :mod:`.train` — ``mka-train``: weakly supervised CMKA training on an FAH-layout dataset.
"""
