"""Synthetic FAH-format data: procedurally assembled tools, ego/exo images, LabelMe points, GT heatmaps."""
