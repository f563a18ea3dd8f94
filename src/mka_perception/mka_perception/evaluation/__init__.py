"""Scoring keypoint predictions against FAH heatmaps: metrics, heatmap rendering, baselines, reports."""
