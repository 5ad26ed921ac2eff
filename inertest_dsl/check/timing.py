"""Duration estimate of every step, and the static state it needs (angles, rates, setpoints)."""

from __future__ import annotations

import math

from .. import plan as P
from ..rigfile import RigFile

DEFAULT_RATE = math.radians(10.0)  # rad/s, when neither the method nor the rig gives one
DEFAULT_ACCEL = math.radians(20.0)  # rad/s^2
DEFAULT_RAMP = 1.0 / 60.0  # K/s (1 K/min)
DEFAULT_T = 298.15


def move_time(distance: float, rate: float, accel: float) -> float:
    """Trapezoidal (or triangular) profile time for ``distance`` at ``rate``, ``accel``."""
    d = abs(distance)
    if d == 0:
        return 0.0
    if d <= rate * rate / accel:
        return 2.0 * math.sqrt(d / accel)
    return d / rate + rate / accel


class Timing:
    """Places steps on an estimated time line and keeps the commanded state of each role."""

    def __init__(self, rig: RigFile, bindings: dict[str, tuple]) -> None:
        self.rig, self.bindings = rig, bindings
        self.t = 0.0
        self.angles: dict[str, list[float]] = {}
        self.rates: dict[str, list[float]] = {}
        self.setpoint: dict[str, float] = {}
        self.air: dict[str, float] = {}
        self.ramp: dict[str, float] = {}

    def _env(self, role: str) -> dict:
        b = self.bindings.get(role)
        return self.rig.devices[b[1]].envelope if b else {}

    def _settle(self, role: str) -> float:
        b = self.bindings.get(role)
        s = self.rig.devices[b[1]].settle if b else None
        return s or 0.0

    def axes(self, role: str) -> int:
        b = self.bindings.get(role)
        return self.rig.devices[b[1]].axes if b else 1

    def _state(self, role: str) -> tuple[list[float], list[float]]:
        n = max(self.axes(role), 1)
        return (self.angles.setdefault(role, [0.0] * n), self.rates.setdefault(role, [0.0] * n))

    def place(self, step):
        d = self.duration(step)
        # the step is fresh from Elaborator.emit and not shared yet: fill in its estimates in
        # place rather than copying the frozen model (hot path)
        step.__dict__["duration"] = d
        step.__dict__["t_start"] = self.t
        self.t += d
        return step

    def duration(self, step) -> float:
        if isinstance(step, P.MoveAxis):
            env = self._env(step.role)
            angles, rates = self._state(step.role)
            ax = min(step.axis, len(angles) - 1)
            rate = step.rate or env.get("rate") or DEFAULT_RATE
            accel = env.get("accel") or DEFAULT_ACCEL
            spin_down = abs(rates[ax]) / accel
            d = move_time(step.angle - angles[ax], rate, accel) + spin_down
            angles[ax], rates[ax] = step.angle, 0.0
            return d + self._settle(step.role)
        if isinstance(step, P.SetRate):
            env = self._env(step.role)
            _, rates = self._state(step.role)
            ax = min(step.axis, len(rates) - 1)
            accel = env.get("accel") or DEFAULT_ACCEL
            d = abs(step.rate - rates[ax]) / accel
            rates[ax] = step.rate
            return d + self._settle(step.role) + (step.hold or 0.0)
        if isinstance(step, P.StopAxis):
            env = self._env(step.role)
            _, rates = self._state(step.role)
            accel = env.get("accel") or DEFAULT_ACCEL
            d = max((abs(r) for r in rates), default=0.0) / accel
            rates[:] = [0.0] * len(rates)
            return d
        if isinstance(step, P.Spin):
            return (step.hold or 0.0) + 30.0
        if isinstance(step, P.SetTemperature):
            self.setpoint[step.role] = step.setpoint
            self.ramp[step.role] = step.ramp or self._env(step.role).get("ramp") or DEFAULT_RAMP
            return 0.0
        if isinstance(step, P.SoakUntilStable):
            T0 = self.air.get(step.role, DEFAULT_T)
            T1 = self.setpoint.get(step.role, T0)
            ramp = self.ramp.get(step.role, DEFAULT_RAMP)
            self.air[step.role] = T1
            return abs(T1 - T0) / ramp + step.window
        if isinstance(step, P.Wait):
            return step.seconds
        if isinstance(step, P.WaitUntil):
            return min(step.timeout, max(self._settle(step.role), 1.0))
        if isinstance(step, P.Record):
            return step.seconds
        if isinstance(step, P.Excite):
            return step.hold or 0.0
        return 0.0
