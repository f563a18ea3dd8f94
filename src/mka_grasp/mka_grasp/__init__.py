"""Keypoint-based grasp transformation (KGT): hand-triangle fit, wrist and pre-grasp poses, task gestures and grasp_node."""
