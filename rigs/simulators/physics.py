"""Pluggable physics behind the loopback simulators, on a time-scaled clock.

A :class:`Physics` is anything with ``advance(dt)``, ``command(name, value)`` and
``read(name)`` in SI units (rad, rad/s, K, V, m/s²). The servers never integrate anything
themselves: a :class:`PhysicsHost` advances the physics lazily to "now" on every access
(optionally in sub-steps of at most ``max_step``, an FMU's communication step), so an FMU instance
(``rigs/fmu/slave.py``'s ``FmuInstance``) plugs in through :class:`FmuPhysics`.

Names used by the device models:

- rotary: commands ``mode`` (off|position|rate), ``target_angle``, ``target_rate``,
  ``accel_limit``, ``stop``; reads ``angle``, ``rate``, ``accel``, ``in_position``.
- chamber: commands ``setpoint`` (K), ``ramp`` (K/s, 0 = step), ``run`` (0/1); reads
  ``air_temperature``, ``out_temperature``, ``setpoint``, ``active_setpoint``, ``running``.
- dmm: reads ``voltage``.   imu: reads ``accel_x..z``, ``gyro_x..z``, ``temperature``.
"""

from __future__ import annotations

import math
import threading
import time
from typing import Any, Callable, Mapping, Protocol, runtime_checkable


@runtime_checkable
class Physics(Protocol):
    def advance(self, dt: float) -> None: ...
    def command(self, name: str, value: Any) -> None: ...
    def read(self, name: str) -> float: ...


class SimClock:
    """Simulated seconds since start: wall time × ``time_scale``."""

    def __init__(self, time_scale: float = 1.0) -> None:
        self.time_scale = float(time_scale)
        self._t0 = time.monotonic()

    def now(self) -> float:
        return (time.monotonic() - self._t0) * self.time_scale

    def sleep(self, dt: float) -> None:
        if dt > 0:
            time.sleep(dt / self.time_scale)


class PhysicsHost:
    """Thread-safe lazy integration of one :class:`Physics` plus injected drifts."""

    def __init__(self, physics: Physics, clock: SimClock, max_step: float | None = None) -> None:
        self.physics, self.clock, self.max_step = physics, clock, max_step
        self._lock = threading.RLock()
        self._last = clock.now()
        self._drift: dict[str, tuple[float, float]] = {}   # name -> (rate per s, t_start)

    def sync(self) -> float:
        with self._lock:
            now = self.clock.now()
            dt = now - self._last
            if self.max_step is None:
                if dt > 0:
                    self.physics.advance(dt)
            else:
                while dt > 1e-12:
                    h = min(dt, self.max_step)
                    self.physics.advance(h)
                    dt -= h
            self._last = now
            return now

    def _touch(self) -> float:
        """Bring the physics to "now" for one access. A physics that syncs itself on every read
        and command (``syncs_on_access``: an FMU bridge onto the lab clock) is not advanced
        first as well: that second catch-up covered the time the first one took, so a lab
        behind the clock by a ratio r answered in (r + r^2) of it and fell behind without
        bound from r = 0.62 instead of r = 1 (acoustic driver tests timed out under load)."""
        if getattr(self.physics, "syncs_on_access", False):
            return self.clock.now()
        return self.sync()

    def read(self, name: str) -> float:
        with self._lock:
            now = self._touch()
            value = float(self.physics.read(name))
            if name in self._drift:
                rate, t0 = self._drift[name]
                value += rate * (now - t0)
            return value

    def command(self, name: str, value: Any) -> None:
        with self._lock:
            self._touch()
            self.physics.command(name, value)

    def drift(self, name: str, rate: float) -> None:
        """Add ``rate`` (SI units per simulated second) to readbacks of ``name`` from now on."""
        with self._lock:
            self._drift[name] = (rate, self.clock.now())

    def clear_drift(self) -> None:
        with self._lock:
            self._drift.clear()


class RotaryAxisPhysics:
    """One axis: position loop (trapezoidal under rate/accel limits) or rate loop."""

    def __init__(self, rate_max: float = math.radians(400), accel_max: float = math.radians(200),
                 in_position_tol: float = math.radians(0.001), step: float = 1e-3) -> None:
        self.rate_max, self.accel, self.step = rate_max, accel_max, step
        self.tol = in_position_tol
        self.mode = "off"
        self.theta = self.omega = self.alpha = 0.0
        self.target = 0.0
        self.target_rate = 0.0

    def command(self, name: str, value: Any) -> None:
        if name == "mode":
            self.mode = str(value)
            if self.mode == "position":
                self.target = self.theta
            elif self.mode == "rate":
                self.target_rate = self.omega
        elif name == "target_angle":
            self.target = float(value)
        elif name == "target_rate":
            self.target_rate = max(-self.rate_max, min(self.rate_max, float(value)))
        elif name == "accel_limit":
            self.accel = abs(float(value))
        elif name == "stop":
            self.target_rate, self.target = 0.0, self.theta
            if self.mode != "position":
                self.mode = "rate"
        else:
            raise KeyError(name)

    def advance(self, dt: float) -> None:
        """Closed form when steady, else explicit sub-steps of ``self.step``."""
        if self.mode == "position" and self.theta == self.target and self.omega == 0.0:
            self.alpha = 0.0
            return
        if self.omega == (self.target_rate if self.mode == "rate" else 0.0) and self.mode != "position":
            self.theta += self.omega * dt
            self.alpha = 0.0
            return
        while dt > 1e-12:
            h = min(dt, self.step)
            self._step(h)
            dt -= h

    def _step(self, dt: float) -> None:
        a_dt = self.accel * dt
        if self.mode == "position":
            e = self.target - self.theta
            if abs(e) <= max(abs(self.omega) * dt, 1e-12) and abs(self.omega) <= 2 * a_dt:
                self.theta, self.omega, self.alpha = self.target, 0.0, 0.0
                return
            v_des = math.copysign(min(self.rate_max, math.sqrt(2 * self.accel * abs(e))), e)
        elif self.mode == "rate":
            v_des = self.target_rate
        else:
            v_des = 0.0                         # off: coast down under the accel limit
        dv = max(-a_dt, min(a_dt, v_des - self.omega))
        self.alpha = dv / dt
        self.omega = v_des if abs(v_des - self.omega) <= a_dt else self.omega + dv
        self.theta += self.omega * dt

    def read(self, name: str) -> float:
        if name == "angle":
            return self.theta
        if name == "rate":
            return self.omega
        if name == "accel":
            return self.alpha
        if name == "in_position":
            return float(self.mode == "position" and abs(self.target - self.theta) <= self.tol
                         and abs(self.omega) < 1e-9)
        raise KeyError(name)


class ChamberPhysics:
    """Air: first-order lag (τ) to a ramped setpoint; DUT: first-order lag to the air."""

    def __init__(self, tau: float = 300.0, tau_out: float = 600.0, ambient: float = 296.15,
                 ramp_max: float | None = 5.0 / 60.0) -> None:
        self.tau, self.tau_out, self.ambient, self.ramp_max = tau, tau_out, ambient, ramp_max
        self.air = self.out = self.sp = self.active = ambient
        self.ramp = 0.0
        self.running = True

    def command(self, name: str, value: Any) -> None:
        if name == "setpoint":
            self.sp = float(value)
            if not self.ramp:
                self.active = self.sp
        elif name == "ramp":
            self.ramp = abs(float(value or 0.0))
        elif name == "run":
            self.running = bool(value)
        else:
            raise KeyError(name)

    def advance(self, dt: float) -> None:
        if self.ramp:
            step = self.ramp * dt
            self.active += max(-step, min(step, self.sp - self.active))
        else:
            self.active = self.sp
        goal = self.active if self.running else self.ambient
        d_air = (goal - self.air) * (1 - math.exp(-dt / self.tau))
        if self.ramp_max:
            d_air = max(-self.ramp_max * dt, min(self.ramp_max * dt, d_air))
        self.air += d_air
        self.out += (self.air - self.out) * (1 - math.exp(-dt / self.tau_out))

    def read(self, name: str) -> float:
        values = {"air_temperature": self.air, "out_temperature": self.out, "setpoint": self.sp,
                  "active_setpoint": self.active, "running": float(self.running)}
        return values[name]


class FunctionPhysics:
    """Readbacks from callbacks of simulated time: ``{name: f(t)}`` (DMM, IMU)."""

    def __init__(self, signals: Mapping[str, Callable[[float], float]]) -> None:
        self.signals, self.t = dict(signals), 0.0
        self.commands: dict[str, Any] = {}

    def advance(self, dt: float) -> None:
        self.t += dt

    def command(self, name: str, value: Any) -> None:
        self.commands[name] = value

    def read(self, name: str) -> float:
        return float(self.signals[name](self.t))

    def read_at(self, name: str, t: float) -> float:
        """Exact value at simulated time ``t`` (lets a DMM stamp samples on its own grid)."""
        return float(self.signals[name](t))


def dmm_physics(signal: Callable[[float], float] | None = None) -> FunctionPhysics:
    return FunctionPhysics({"voltage": signal or (lambda t: 0.1 + 0.01 * math.sin(2 * math.pi * t))})


def imu_physics(accel: tuple[float, float, float] = (0.0, 0.0, 9.80665),
                gyro: tuple[float, float, float] = (0.0, 0.0, 7.292115e-5),
                temperature: float = 25.0) -> FunctionPhysics:
    sig: dict[str, Callable[[float], float]] = {}
    for i, ax in enumerate("xyz"):
        sig[f"accel_{ax}"] = lambda t, v=accel[i]: v
        sig[f"gyro_{ax}"] = lambda t, v=gyro[i]: v
    sig["temperature"] = lambda t: temperature
    return FunctionPhysics(sig)


class FmuPhysics:
    """Adapter for an FMU instance with ``set(name, v)``, ``get(name)``, ``do_step(dt)``.

    ``inputs`` maps our command names to FMU variables (``{"target_angle": "cmd_angle"}``),
    ``outputs`` our read names (``{"angle": "meas_angle"}``). Mode words go through
    ``modes`` (``{"position": 1}``) when the FMU takes an integer.
    """

    def __init__(self, instance: Any, inputs: Mapping[str, str], outputs: Mapping[str, str],
                 modes: Mapping[str, int] | None = None) -> None:
        self.fmu, self.inputs, self.outputs = instance, dict(inputs), dict(outputs)
        self.modes = dict(modes or {})

    def advance(self, dt: float) -> None:
        self.fmu.do_step(dt)

    def command(self, name: str, value: Any) -> None:
        if isinstance(value, str):
            value = self.modes[value]
        self.fmu.set(self.inputs[name], value)

    def read(self, name: str) -> float:
        return float(self.fmu.get(self.outputs[name]))
