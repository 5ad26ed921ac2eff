"""Per-series gyro biases are not shifted by off-axis rates (partial-revolution windows)."""

from __future__ import annotations

import numpy as np

from inertest_dsl.estimates import estimator

B = np.array([2e-3, -1.5e-3, 0.9e-3])
S = np.array([[0.574, 4e-4, -2.5e-4], [-3.1e-4, 0.572, 1.9e-4], [2.2e-4, -4.4e-4, 0.573]])
OMEGA_H = 4.6e-5  # horizontal Earth rate, rad/s, left over when a window is not whole revolutions


def _rows(rng=None):
    rows = []
    for m, axis in enumerate("xyz"):
        for k, r in enumerate(np.radians([10, -10, 50, -50, 100, -100])):
            w = np.zeros(3)
            w[m] = r + 5.6e-5
            # a different left-over horizontal component in every window
            w[(m + 1) % 3] = OMEGA_H * np.cos(0.7 * k + m)
            w[(m + 2) % 3] = OMEGA_H * np.sin(0.7 * k + m)
            u = B + S @ w
            row = {"axis": axis, "rate": float(r), **{f"omega_{a}": float(w[i]) for i, a in enumerate("xyz")}}
            for i, a in enumerate("xyz"):
                row[f"gyro_{a}"] = float(u[i])
                row[f"gyro_{a}_u"] = 1e-6
            rows.append(row)
    return rows


def test_series_biases_equal_the_common_bias_with_off_axis_rates():
    est = estimator("imu.gyro_triad_rates").func(_rows())
    assert "bias_depends_on_mounting" not in est.flags
    for m in "xyz":
        for i, j in enumerate("xyz"):
            assert abs(est[f"bias_series_{m}_{j}"].value - B[i]) < 1e-12
    for i, j in enumerate("xyz"):
        assert abs(est[f"bias_{j}"].value - B[i]) < 1e-12
