"""CMKA functional keypoint affordances: DINOv2 features, candidate proposal, learned selection, depth lifting, keypoint_node and fake_camera_node."""
