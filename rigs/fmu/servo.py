"""Servo (gyrostabilizer) mode of a table axis and the angle-crossing reader, on the FMU rig.

Servo mode uses the kinematic shortcut: the axis turns at the rate that nulls the rate the gyro
float integrates, ``omega_float = ω_I + ω* (+ drift noise)`` of the floated-gyro FMU, i.e.
``θ̇ = -(ω_I(θ, θ̇=0) + ω*(f(θ))) / (e_I · t)`` with ``e_I · t`` the sensing axis on the table
axis. The angle is integrated with RK4 per rig step from deterministic evaluations of the gyro
(``doStep(h = 0)``, which advances nothing); the drift noise of the gyro's own step is added as
a constant rate over the step. The positioner FMU follows in rate mode (its angle stays the
servo angle). Crossing events are located on the true angle by cubic Hermite interpolation
between rig steps, so the timestamps do not depend on the step (plus the declared jitter).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np

from inertest_dsl import kinematics as K

if TYPE_CHECKING:
    from .devices import FmuInstrument, FmuPositioner
    from .rig import FmuRig

SERVO_STEP = 150.0  # s, rig step while an axis runs in servo mode (RK4 + Hermite: ~1e-11 rad)
SENSE_AXIS = {"floated_gyro": 1}
_GL_X, _GL_W = np.polynomial.legendre.leggauss(6)  # body axis (0 x, 1 y, 2 z) the source gyro senses: IA = y


@dataclass(frozen=True)
class Crossing:
    """One angle-crossing event: index, nominal mark angle (rad), run time (s), direction."""

    k: int
    angle: float
    t: float
    direction: int


class ServoLoop:
    """One axis of a positioner slaved to a floated gyro's pickoff (kinematic shortcut)."""

    def __init__(self, rig: "FmuRig", pos: "FmuPositioner", axis: int,
                 source: "FmuInstrument") -> None:
        self.rig, self.pos, self.axis, self.source = rig, pos, axis, source
        self.sense = SENSE_AXIS[source.model]
        self._read = source.fmu.getter("omega_float")
        self._key: tuple | None = None
        self._AB: tuple[np.ndarray, np.ndarray] = (np.eye(3), np.eye(3))
        self._gain = 0.0
        self._earth = K.earth_rate_level(rig.rigfile.site.latitude or 0.0)
        e = np.asarray(pos.axes[axis], dtype=float)
        e = e / np.linalg.norm(e)
        self._I, self._tt = np.eye(3), np.outer(e, e)
        self._tx = np.array([[0.0, -e[2], e[1]], [e[2], 0.0, -e[0]], [-e[1], e[0], 0.0]])
        self.theta = float(pos.state[axis, 0])
        self.rate = 0.0
        self.noise = 0.0  # drift-noise mean of the gyro's last step, rad/s
        self.rate = self._rate_at(self.theta)

    def _frames(self) -> tuple[np.ndarray, np.ndarray]:
        """C_b^l = A R(e_k, θ) B with the other axes where they are (cached on their angles)."""
        pos = self.pos
        key = (pos.state[:, 0].tobytes(), self.rig._mount_version)
        if key != self._key:
            k = self.axis
            A = self.rig._tilt(pos)
            for j in range(k):
                A = A @ K.rot(pos.axes[j], float(pos.state[j, 0]))
            B = np.eye(3)
            for j in range(pos.n - 1, k, -1):
                B = K.rot(pos.axes[j], float(pos.state[j, 0])) @ B
            B = B @ self.rig.C_b_p
            self._key, self._AB = key, (A, B)
            # body rate per unit axis rate: (C_b^p)^T R_after^T e_k, constant in θ
            self._gain = float((B.T @ np.asarray(pos.axes[k], dtype=float))[self.sense])
        return self._AB

    def gain(self, theta: float | None = None) -> float:
        """e_I · t: the sensed rate per unit axis rate (independent of the servo angle)."""
        self._frames()
        return self._gain

    def _omega_float(self, theta: float) -> tuple[float, float]:
        """(ω_I + ω*) at ``theta`` with the axis at rest, and e_I·t; the gyro not advanced."""
        A, B = self._frames()
        c, s = math.cos(theta), math.sin(theta)
        C = A @ (c * self._I + (1.0 - c) * self._tt + s * self._tx) @ B
        site = self.rig.rigfile.site
        f = site.gravity * C[2, :]
        w = C.T @ self._earth
        src = self.source
        src.set_inputs(f[0], f[1], f[2], w[0], w[1], w[2])
        src.fmu.do_step(self.rig.t, 0.0)
        return float(self._read()[0]), self._gain

    def _rate_at(self, theta: float) -> float:
        r, g = self._omega_float(theta)
        if abs(g) < 1e-9:
            return 0.0
        return -(r + self.noise) / g

    def after_source_step(self, total: float) -> None:
        """The gyro took its real step at (θ, θ̇): keep its drift-noise mean for this step."""
        r0, g = self._omega_float(self.theta)
        self.noise = total - (r0 + g * self.rate)

    def time_to(self, a0: float, mark: float) -> float:
        """Time from angle a0 to ``mark`` at the servo rate: Gauss-Legendre of 1/rate."""
        half, mid = 0.5 * (mark - a0), 0.5 * (mark + a0)
        return float(sum(w * half / self._rate_at(mid + half * x)
                         for x, w in zip(_GL_X, _GL_W)))

    def step(self, h: float) -> tuple[float, float]:
        """RK4 over ``h``; returns the new (θ, θ̇) and leaves the gyro inputs at the new pose."""
        th = self.theta
        k1 = self._rate_at(th)
        k2 = self._rate_at(th + 0.5 * h * k1)
        k3 = self._rate_at(th + 0.5 * h * k2)
        k4 = self._rate_at(th + h * k3)
        self.theta = th + h * (k1 + 2 * k2 + 2 * k3 + k4) / 6.0
        self.rate = self._rate_at(self.theta)
        return self.theta, self.rate


class CrossingReader:
    """Timestamps of the crossings of the true axis angle through ``start + k * step``."""

    def __init__(self, step: float, start: float, jitter: float, rng: np.random.Generator,
                 capacity: int = 100_000) -> None:
        self.step, self.start, self.jitter, self.rng = step, start, jitter, rng
        self.capacity = capacity
        self.events: list[Crossing] = []
        self.overflow = False

    def scan(self, t0: float, h: float, a0: float, r0: float, a1: float, r1: float,
             time_to=None) -> None:
        """Log every mark crossed between (t0, a0, r0) and (t0 + h, a1, r1).

        ``time_to(mark)``, when given (servo axes), is the exact time from a0 to the mark;
        otherwise the crossing is located on the cubic Hermite of the two end states.
        """
        if a1 == a0 or h <= 0.0:
            return
        lo, hi = min(a0, a1), max(a0, a1)
        k_lo = math.floor((lo - self.start) / self.step) + 1
        k_hi = math.floor((hi - self.start) / self.step)
        if a1 < a0:  # moving down: a mark exactly at a0 was logged on the way in
            k_lo = math.ceil((lo - self.start) / self.step)
            k_hi = math.ceil((hi - self.start) / self.step) - 1
        ks = range(k_lo, k_hi + 1) if a1 > a0 else range(k_hi, k_lo - 1, -1)
        for k in ks:
            mark = self.start + k * self.step
            dt = time_to(mark) if time_to is not None else \
                _hermite_root(a0, r0 * h, a1, r1 * h, mark) * h
            t = t0 + dt + (self.rng.normal(0.0, self.jitter) if self.jitter > 0 else 0.0)
            if len(self.events) >= self.capacity:
                self.overflow = True
                return
            self.events.append(Crossing(k, mark, t, 1 if a1 > a0 else -1))

    def take(self) -> list[Crossing]:
        out, self.events = sorted(self.events, key=lambda c: c.t), []
        return out


def _hermite_root(p0: float, m0: float, p1: float, m1: float, target: float) -> float:
    """s in [0, 1] where the cubic Hermite p(s) (end values p, end slopes m) equals target."""
    def p(s: float) -> float:
        s2, s3 = s * s, s * s * s
        return ((2 * s3 - 3 * s2 + 1) * p0 + (s3 - 2 * s2 + s) * m0 + (-2 * s3 + 3 * s2) * p1
                + (s3 - s2) * m1)

    def dp(s: float) -> float:
        s2 = s * s
        return (6 * s2 - 6 * s) * p0 + (3 * s2 - 4 * s + 1) * m0 + (-6 * s2 + 6 * s) * p1 \
            + (3 * s2 - 2 * s) * m1

    lo, hi = 0.0, 1.0
    up = p1 > p0
    s = (target - p0) / (p1 - p0)
    for _ in range(60):
        v = p(s) - target
        if (v < 0) == up:
            lo = s
        else:
            hi = s
        d = dp(s)
        s_new = s - v / d if d != 0 else 0.5 * (lo + hi)
        if not lo <= s_new <= hi:
            s_new = 0.5 * (lo + hi)
        if abs(s_new - s) < 1e-15:
            s = s_new
            break
        s = s_new
    return min(max(s, 0.0), 1.0)
