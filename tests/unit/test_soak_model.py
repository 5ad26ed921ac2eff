"""The soak model's inner loops (inlined for speed) against the plain formulation they replace:
bitwise-equal soak durations and chain states over seeded random chamber scenarios."""

from __future__ import annotations

import math
import random
from collections import deque

from inertest_dsl.check.soak_model import MAX_POLLS, MAX_SLOPE, MAX_SUBSTEPS, ChamberState, \
    ThermalChain, _slope


def _lag(x, ua, ub, h, tau):
    if tau <= 0.0:
        return ub
    s = (ub - ua) / h
    return ub - s * tau + (x - ua + s * tau) * math.exp(-h / tau)


class Reference:
    """The model as first written: one call per lag, the window checked in full each poll."""

    def __init__(self, chain):
        fast = ChamberState(chain)
        self.chain, self.t, self.setpoint, self.target, self.rate = chain, 0.0, chain.start, \
            chain.start, 0.0
        self.nodes = [chain.start] * (1 + len(chain.taus))
        self.h_max = fast.h_max

    def command(self, t, target, rate):
        self.advance(t)
        if math.isfinite(target):
            self.target, self.rate = target, rate if 0.0 < rate < math.inf else 0.0

    def _setpoint_after(self, h):
        gap = self.target - self.setpoint
        run = self.rate * h if self.rate > 0 else math.inf
        return self.target if run >= abs(gap) else self.setpoint + math.copysign(run, gap)

    def _step(self, h):
        gap = abs(self.target - self.setpoint)
        if self.rate > 0 and 0 < gap < self.rate * h:
            first = gap / self.rate
            self._step(first)
            self._step(h - first)
            return
        s0, s1 = self.setpoint, self._setpoint_after(h)
        ua, ub = s0, s1
        for i, tau in enumerate((self.chain.tau_air, *self.chain.taus)):
            x0 = self.nodes[i]
            x1 = _lag(x0, ua, ub, h, tau)
            self.nodes[i] = x1
            ua, ub = x0, x1
        self.setpoint = s1
        self.t += h

    def advance(self, t):
        h = max(self.h_max, (t - self.t) / MAX_SUBSTEPS)
        while self.t < t - 1e-9:
            self._step(min(h, t - self.t))

    def soak(self, t, target, tolerance, window, timeout):
        self.advance(t)
        dt_run = max(min(window / 20.0, 30.0), 1.0)
        dt = max(dt_run, timeout / MAX_POLLS)
        need = 3 if dt == dt_run else min(3, 1 + int(window / dt))
        tol_air = max(tolerance, 1.0)
        hist = deque()
        elapsed = 0.0
        while True:
            T = self.nodes[-1]
            hist.append((elapsed, T))
            while hist and hist[0][0] < elapsed - window:
                hist.popleft()
            if (elapsed >= window and len(hist) >= need
                    and abs(self.nodes[0] - target) <= tol_air
                    and all(abs(x - target) <= tolerance for _, x in hist)
                    and abs(_slope(hist)) <= MAX_SLOPE):
                return elapsed
            if elapsed > timeout:
                return elapsed
            self.advance(self.t + dt)
            elapsed += dt


def test_inlined_soak_model_is_bitwise_the_reference():
    rng = random.Random(2026)
    soaks = 0
    for k in range(16):
        # one or two lags is what rig files declare; none or three take the general step
        taus = tuple(rng.choice([0.0, 5.0, 60.0, 400.0, 1800.0]) for _ in range(k % 4))
        chain = ThermalChain(rng.uniform(280, 310), rng.choice([0.0, 20.0, 90.0]), taus)
        fast, ref = ChamberState(chain), Reference(chain)
        t = 0.0
        for _ in range(6):
            t += rng.uniform(0, 900)
            target, rate = rng.uniform(230, 360), rng.choice([0.0, 1 / 60, 5 / 60, math.inf])
            fast.command(t, target, rate)
            ref.command(t, target, rate)
            tol, window = rng.choice([0.1, 0.5, 2.0]), rng.choice([60.0, 300.0, 900.0])
            timeout = rng.choice([600.0, 3600.0, 4 * 3600.0])
            d_fast = fast.soak(t, target, tol, window, timeout)
            d_ref = ref.soak(t, target, tol, window, timeout)
            assert d_fast == d_ref
            assert fast.nodes == ref.nodes and fast.t == ref.t and fast.setpoint == ref.setpoint
            soaks += 1
            t += d_fast
    assert soaks == 96
