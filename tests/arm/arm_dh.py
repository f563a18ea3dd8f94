"""Reference UR5 (CB3) DH forward kinematics from DESIGN.md section 6, for the tests."""
from __future__ import annotations

import numpy as np

D = (0.089159, 0.0, 0.0, 0.10915, 0.09465, 0.0823)
A = (0.0, -0.425, -0.39225, 0.0, 0.0, 0.0)
ALPHA = (np.pi / 2, 0.0, 0.0, np.pi / 2, -np.pi / 2, 0.0)


def dh_forward(q) -> np.ndarray:
    """4x4 flange pose in the UR controller base frame (DH frame 0)."""
    transform = np.eye(4)
    for theta, d, a, alpha in zip(q, D, A, ALPHA):
        ct, st, ca, sa = np.cos(theta), np.sin(theta), np.cos(alpha), np.sin(alpha)
        transform = transform @ np.array([[ct, -st * ca, st * sa, a * ct],
                                          [st, ct * ca, -ct * sa, a * st],
                                          [0.0, sa, ca, d],
                                          [0.0, 0.0, 0.0, 1.0]])
    return transform
