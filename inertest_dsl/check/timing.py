"""Duration estimate of every step, and the static state it needs (angles, rates, setpoints).

:class:`Timing` keeps the commanded state of each role and places steps on the time line; the
duration of a step comes from its timing rule (one function per verb or statement below, chosen
by the command table).
"""

from __future__ import annotations

import math

from .. import catalogue
from .. import plan as P
from ..rigfile import RigFile
from .roles import Binding
from .soak_model import SoakModel

DEFAULT_RATE = math.radians(10.0)  # rad/s, when neither the method nor the rig gives one
DEFAULT_ACCEL = math.radians(20.0)  # rad/s^2
DEFAULT_RAMP = 1.0 / 60.0  # K/s (1 K/min)
DEFAULT_T = 298.15
STAGE_RATE = math.radians(30.0)  # rad/s, a centrifuge's fixture stage indexing
STAGE_ACCEL = math.radians(60.0)  # rad/s^2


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

    def __init__(self, rig: RigFile, bindings: dict[str, Binding]) -> None:
        self.rig, self.bindings = rig, bindings
        self.t = 0.0
        self.angles: dict[str, list[float]] = {}
        self.rates: dict[str, list[float]] = {}
        self.setpoint: dict[str, float] = {}
        self.air: dict[str, float] = {}
        self.ramp: dict[str, float] = {}
        self.thermal = SoakModel(rig, bindings)

    def env(self, role: str) -> dict:
        b = self.bindings.get(role)
        return b.device.envelope if b else {}

    def settle(self, role: str) -> float:
        b = self.bindings.get(role)
        return (b.device.settle if b else None) or 0.0

    def is_arm(self, role: str) -> bool:
        """Whether ``role`` is a centrifuge (its one angle is the fixture stage's)."""
        b = self.bindings.get(role)
        return b is not None and catalogue.family(b.device.kind) == "centrifuge"

    def axes(self, role: str) -> int:
        b = self.bindings.get(role)
        return b.device.axes if b else 1

    def state(self, role: str) -> tuple[list[float], list[float]]:
        """Commanded angles and rates of each axis of ``role`` (mutable, rad and rad/s)."""
        n = max(self.axes(role), 1)
        return (self.angles.setdefault(role, [0.0] * n), self.rates.setdefault(role, [0.0] * n))

    _state = state  # the name the pose code used before

    def place(self, step, rule):
        """Give ``step`` its estimated duration (from ``rule``) and start time."""
        d = rule(self, step) if rule is not None else 0.0
        # the step is fresh from Elaborator.emit and not shared yet: fill in its estimates in
        # place rather than copying the frozen model (hot path)
        step.__dict__["duration"] = d
        step.__dict__["t_start"] = self.t
        self.t += d
        return step


# ---------------------------------------------------------------- rules, one per verb

def move(t: Timing, step: P.MoveAxis) -> float:
    env = t.env(step.role)
    angles, rates = t.state(step.role)
    if t.is_arm(step.role):  # the fixture stage on a centrifuge arm: the arm keeps its rate
        d = move_time(step.angle - angles[0], step.rate or STAGE_RATE, STAGE_ACCEL)
        angles[0] = step.angle
        return d + t.settle(step.role)
    ax = min(step.axis, len(angles) - 1)
    rate = step.rate or env.get("rate") or DEFAULT_RATE
    accel = env.get("accel") or DEFAULT_ACCEL
    spin_down = abs(rates[ax]) / accel
    d = move_time(step.angle - angles[ax], rate, accel) + spin_down
    angles[ax], rates[ax] = step.angle, 0.0
    return d + t.settle(step.role)


def rate(t: Timing, step: P.SetRate) -> float:
    env = t.env(step.role)
    _, rates = t.state(step.role)
    ax = min(step.axis, len(rates) - 1)
    accel = env.get("accel") or DEFAULT_ACCEL
    d = abs(step.rate - rates[ax]) / accel
    rates[ax] = step.rate
    return d + t.settle(step.role) + (step.hold or 0.0)


def stop(t: Timing, step: P.StopAxis) -> float:
    env = t.env(step.role)  # a centrifuge's accel is its spin-down limit too
    _, rates = t.state(step.role)
    accel = env.get("accel") or DEFAULT_ACCEL
    d = max((abs(r) for r in rates), default=0.0) / accel
    rates[:] = [0.0] * len(rates)
    return d


def spin(t: Timing, step: P.Spin) -> float:
    """Spin-up at the envelope's angular acceleration (30 s without one), then the hold."""
    _, rates = t.state(step.role)
    accel = t.env(step.role).get("accel")
    ramp = abs(step.rate - rates[0]) / accel if accel else 30.0
    rates[0] = step.rate
    return (step.hold or 0.0) + ramp


def temperature(t: Timing, step: P.SetTemperature) -> float:
    t.setpoint[step.role] = step.setpoint
    t.ramp[step.role] = step.ramp or t.env(step.role).get("ramp") or DEFAULT_RAMP
    t.thermal.command(step.role, t.t, step.setpoint, t.ramp[step.role])
    return 0.0


def soak(t: Timing, step: P.SoakUntilStable) -> float:
    modelled = t.thermal.soak(step.role, t.t, step)
    if modelled is not None:  # the rig file's thermal model (soak_model.py)
        return modelled
    T0 = t.air.get(step.role, DEFAULT_T)
    T1 = t.setpoint.get(step.role, T0)
    ramp = t.ramp.get(step.role, DEFAULT_RAMP)
    t.air[step.role] = T1
    return abs(T1 - T0) / ramp + step.window


def hold(t: Timing, step) -> float:
    """Exciters: the commanded hold time."""
    return step.hold or 0.0


def wait(t: Timing, step: P.Wait) -> float:
    return step.seconds


def wait_until(t: Timing, step: P.WaitUntil) -> float:
    return min(step.timeout, max(t.settle(step.role), 1.0))


def record(t: Timing, step: P.Record) -> float:
    return step.seconds


__all__ = ["DEFAULT_ACCEL", "DEFAULT_RAMP", "DEFAULT_RATE", "DEFAULT_T", "Timing", "move_time"]
