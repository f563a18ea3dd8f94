"""Pixel <-> 3D geometry of the perception pipeline: depth lifting and a synthetic
RGB-D tabletop scene with exact ground truth."""
