"""The FMU rig's single-sample pose (plain 3x3 algebra) is pose_batch's to ~1e-15.

Random chains of one to three axes (the default chains and arbitrary unnormalised axes),
random angles and axis rates, random mounts, with and without a base tilt.
"""

from __future__ import annotations

import numpy as np

from inertest_dsl import kinematics as K
from rigs.fmu.pose import SinglePose


def test_single_pose_is_pose_batch():
    rng = np.random.default_rng(5)
    worst = 0.0
    for trial in range(400):
        n = int(rng.integers(1, 4))
        axes = K.default_chain(n, (0.0, 1.0, 0.0)) if trial % 3 else \
            [rng.standard_normal(3) for _ in range(n)]
        angles, rates = rng.uniform(-7.0, 7.0, n), rng.standard_normal(n) * (trial % 2)
        C_b_p = np.linalg.qr(rng.standard_normal((3, 3)))[0]
        tilt = None if trial % 4 else K.rot((1, 0, 0), 1e-4) @ K.rot((0, 1, 0), -2e-4)
        f, w = SinglePose(axes, C_b_p, 9.81, 0.88, tilt)(angles.tolist(), rates.tolist())
        F, W = K.pose_batch(axes, angles[None, :], rates, C_b_p, 9.81, 0.88, tilt)
        assert f.shape == F.shape == (1, 3) and w.shape == W.shape == (1, 3)
        scale = max(float(np.abs(W).max()), 7.29e-5)
        worst = max(worst, float(np.abs(f - F).max()) / 9.81, float(np.abs(w - W).max()) / scale)
    assert worst < 1e-12
