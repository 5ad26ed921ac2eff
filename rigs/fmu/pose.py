"""The DUT's true pose for one sample of the positioner axes, in plain 3x3 float algebra.

A static pose (a wait, each poll of a move, a standing record) is one sample: numpy's batched
chain (:func:`inertest_dsl.kinematics.pose_batch`) spends ~100 us of array set-up on it, these
products of nine floats a fraction of that. The formulas are pose_batch's (Rodrigues rotations
down the chain, the tilt, the mount; f^b from its third row, ω^b from the Earth rate and the
axis rates); the sums run in another order, so the two agree to a few ulp, not bit for bit.
"""

from __future__ import annotations

import math
from typing import Sequence

import numpy as np

from inertest_dsl import kinematics as K

Mat = tuple[float, float, float, float, float, float, float, float, float]
Vec = tuple[float, float, float]
_I: Mat = (1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0)


def _rot(e: Vec, a: float) -> Mat:
    """Rodrigues: c I + (1 - c) e e^T + s [e]x, as rot_batch."""
    x, y, z = e
    c, s = math.cos(a), math.sin(a)
    d = 1.0 - c
    return (c + d * x * x, d * x * y - s * z, d * x * z + s * y,
            d * y * x + s * z, c + d * y * y, d * y * z - s * x,
            d * z * x - s * y, d * z * y + s * x, c + d * z * z)


def _mul(A: Mat, B: Mat) -> Mat:
    a0, a1, a2, a3, a4, a5, a6, a7, a8 = A
    b0, b1, b2, b3, b4, b5, b6, b7, b8 = B
    return (a0 * b0 + a1 * b3 + a2 * b6, a0 * b1 + a1 * b4 + a2 * b7, a0 * b2 + a1 * b5 + a2 * b8,
            a3 * b0 + a4 * b3 + a5 * b6, a3 * b1 + a4 * b4 + a5 * b7, a3 * b2 + a4 * b5 + a5 * b8,
            a6 * b0 + a7 * b3 + a8 * b6, a6 * b1 + a7 * b4 + a8 * b7, a6 * b2 + a7 * b5 + a8 * b8)


def _tmul(A: Mat, v: Vec) -> Vec:
    """A^T v."""
    return (A[0] * v[0] + A[3] * v[1] + A[6] * v[2], A[1] * v[0] + A[4] * v[1] + A[7] * v[2],
            A[2] * v[0] + A[5] * v[1] + A[8] * v[2])


def _mat(M: np.ndarray | None) -> Mat:
    return _I if M is None else tuple(float(v) for v in np.asarray(M, dtype=float).ravel())  # type: ignore[return-value]


class SinglePose:
    """``pose_batch(axes, angles[None], rates, C_b_p, gravity, latitude, C_t_l)`` for one
    sample, with what does not change between samples (axes, mount, tilt, site) kept."""

    def __init__(self, axes: Sequence[np.ndarray], C_b_p: np.ndarray, gravity: float,
                 latitude: float, C_t_l: np.ndarray | None = None) -> None:
        self.raw: list[Vec] = [tuple(float(v) for v in e) for e in axes]  # type: ignore[misc]
        self.units: list[Vec] = []
        for x, y, z in self.raw:
            n = math.sqrt(x * x + y * y + z * z)
            self.units.append((x / n, y / n, z / n))
        self.C_b_p, self.C_t_l = _mat(C_b_p), _mat(C_t_l)
        self.g = float(gravity)
        self.w_ie: Vec = tuple(float(v) for v in K.earth_rate_level(latitude))  # type: ignore[assignment]

    def __call__(self, angles: Sequence[float],
                 rates: Sequence[float]) -> tuple[np.ndarray, np.ndarray]:
        """(f^b, ω_ib^b), each of shape (1, 3)."""
        Rs = [_rot(e, float(a)) for e, a in zip(self.units, angles)]
        C = self.C_t_l
        for R in Rs:
            C = _mul(C, R)
        C = _mul(C, self.C_b_p)
        g = self.g
        w = _tmul(C, self.w_ie)
        t0 = t1 = t2 = 0.0
        R_after = _I
        for k in range(len(Rs) - 1, -1, -1):        # R_after_k = R_{k+1} ... R_n
            r = float(rates[k])
            if r:
                v = _tmul(R_after, self.raw[k])
                t0, t1, t2 = t0 + r * v[0], t1 + r * v[1], t2 + r * v[2]
            R_after = _mul(Rs[k], R_after)
        t = _tmul(self.C_b_p, (t0, t1, t2))
        return (np.array([[g * C[6], g * C[7], g * C[8]]]),
                np.array([[w[0] + t[0], w[1] + t[1], w[2] + t[2]]]))
