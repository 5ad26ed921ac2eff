"""Rotation kinematics for synthetic test readings, written independently of the core.

The estimator tests generate their readings with these few lines (conventions §5.3–§5.4), not
with ``inertest_dsl.kinematics``, so a geometry error in the core cannot hide in the tests.
"""

from __future__ import annotations

import numpy as np

E, N, U = np.eye(3)  # level frame ENU unit vectors
EX, EY, EZ = np.eye(3)  # body unit vectors


def rodrigues(n, th):
    """Active rotation by ``th`` about ``n``."""
    n = np.asarray(n, float) / np.linalg.norm(n)
    K = np.array([[0, -n[2], n[1]], [n[2], 0, -n[0]], [-n[1], n[0], 0]])
    return np.eye(3) * np.cos(th) + (1 - np.cos(th)) * np.outer(n, n) + np.sin(th) * K


def triad(b1, b2, l1, l2):
    """C with C b1 = l1 and C b2 = l2 (orthogonal pairs)."""
    return np.column_stack([l1, l2, np.cross(l1, l2)]) @ np.column_stack([b1, b2, np.cross(b1, b2)]).T
