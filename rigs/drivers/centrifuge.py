"""Centrifuge arm through a rate-table dialect (Acutrol-style controllers drive many).

A centrifuge speaks like a one-axis rate table: rate mode, a ramp (spin-up / spin-down limit),
stop, at-speed / at-rest status, rate and arm-angle readback. :class:`ScpiCentrifuge` adds what
a centrifuge needs on top of :class:`~rigs.drivers.table.ScpiRotaryTable`:

* limits checked **before any command** is sent: the rate ceiling (rpm), the centripetal
  acceleration ω²R at the rig file's radius against the machine rating, and, when the binding
  names the payload, against the arm's capacity (g·kg) divided by the payload mass;
* ``set_rate`` returns once the controller reports at speed (or the measured rate is stable);
* ``stop`` and the safe state decelerate to rest and wait for it before the mode goes off and
  the interlock chain opens (opening it at speed would leave the arm coasting).
"""

from __future__ import annotations

import math
from typing import Any

from inertest_dsl.errors import CapabilityError, ConfigError, DeviceFault
from rigs.drivers.table import ScpiRotaryTable

from inertest_dsl.check.envelope import CAPACITY, G0


def parse_capacity(text: Any, where: str) -> float:
    """``"500 g*kg"`` -> kg·(m/s²) (the arm's rating: payload mass times centripetal g)."""
    if isinstance(text, (int, float)) and not isinstance(text, bool):
        return float(text) * G0
    m = CAPACITY.match(str(text))
    if m is None or float(m.group(1)) <= 0:
        raise ConfigError(f"{where}: expected a capacity such as \"500 g*kg\", got {text!r}")
    return float(m.group(1)) * G0


class ScpiCentrifuge(ScpiRotaryTable):
    """The arm of a centrifuge (one axis) through a rate-table dialect.

    Parameters
    ----------
    radius : float
        Nominal radius to the DUT's reference point, m (the rig file's ``envelope.radius``).
    accel_limit : float, optional
        Machine and fixture rating at the mount, m/s² (``envelope.acceleration``).
    payload, capacity : float, optional
        Payload mass (kg) and the arm's capacity (kg·m/s²); together they cap ω²R at
        ``capacity / payload``.
    rate_max, accel_max :
        Rate ceiling (rad/s) and ramp limit (rad/s²); the ramp is sent once before the first
        spin.
    Other parameters as for :class:`~rigs.drivers.table.ScpiRotaryTable`.
    """

    def __init__(self, resource: Any, dialect: Any = "acutrol-centrifuge", *, radius: float,
                 accel_limit: float | None = None, payload: float | None = None,
                 capacity: float | None = None, **kw: Any) -> None:
        super().__init__(resource, dialect, axes=1, **kw)
        self.radius = float(radius)
        self.accel_limit, self.payload, self.capacity = accel_limit, payload, capacity
        self._ramp_sent = False
        self.rest_tolerance = math.radians(0.01)   # rad/s: at rest without a status query

    # ------------------------------------------------------------------ limits
    def g_limit(self) -> float | None:
        """The centripetal acceleration allowed at the mount, m/s² (None: no rating known)."""
        lims = [x for x in (self.accel_limit,) if x is not None]
        if self.payload and self.capacity:
            lims.append(self.capacity / self.payload)
        return min(lims) if lims else None

    def check_demand(self, rate: float) -> None:
        """Refuse a rate beyond the rpm ceiling or the g rating with the payload (nothing sent)."""
        self._limit("rate", abs(rate), self.rate_max)
        a, lim = rate * rate * self.radius, self.g_limit()
        if lim is not None and a > lim * (1 + 1e-9):
            who = (f" (capacity {self.capacity / G0:g} g*kg with {self.payload:g} kg payload)"
                   if self.payload and self.capacity and lim < (self.accel_limit or math.inf)
                   else "")
            raise CapabilityError(f"{self.rig}: {math.degrees(abs(rate)) / 6:.6g} rpm gives "
                                  f"{a / G0:.4g} g at {self.radius:g} m, above the limit "
                                  f"{lim / G0:.4g} g{who}", rig=self.rig, command="set_rate",
                                  status="acceleration")

    def check_envelope(self) -> None:
        """Monitor poll: the measured rate inside the rpm ceiling and the g rating (+5 %)."""
        w = abs(self.rate(0))
        if self.rate_max is not None and w > 1.05 * self.rate_max:
            raise CapabilityError(f"{self.rig}: rate {w * 60 / (2 * math.pi):.6g} rpm exceeds "
                                  f"the limit {self.rate_max * 60 / (2 * math.pi):.6g} rpm",
                                  rig=self.rig, command="monitor", status="rate")
        lim = self.g_limit()
        if lim is not None and w * w * self.radius > 1.05 * lim:
            raise CapabilityError(f"{self.rig}: {w * w * self.radius / G0:.4g} g at the mount "
                                  f"exceeds the limit {lim / G0:.4g} g", rig=self.rig,
                                  command="monitor", status="acceleration")

    # ------------------------------------------------------------------ RateAxis
    def set_rate(self, rate: float, axis: int = 0) -> None:
        """Spin at ``rate`` rad/s; returns when at speed. Limits first, then any command."""
        self._ax(axis)
        self.check_demand(rate)
        if self.accel_max is not None:
            self._limit("accel", self.accel_max, self.accel_max)
        if abs(rate) < 1e-12:
            self.stop(axis)
            return
        self.set_mode("rate", axis)
        if self.accel_max is not None and not self._ramp_sent and self.io.has("set_accel"):
            self.io.send("set_accel", value=self.accel_max, axis=self._ax(axis))
            self._ramp_sent = True
        self.io.send("set_rate", value=rate, axis=self._ax(axis))
        self.targets[axis], self.target_rates[axis] = None, rate
        if self.io.has("at_speed"):
            self._wait_status("at_speed", f"at speed {rate * 60 / (2 * math.pi):.6g} rpm")
        self.wait_rate_stable(rate, axis=axis)

    def move_to(self, angle: float, rate: float | None = None, axis: int = 0) -> None:
        raise CapabilityError(f"{self.rig}: a centrifuge arm is not positioned (spin or stop)",
                              rig=self.rig, command="move_to", status="capability")

    def at_rest(self) -> bool:
        if self.io.has("at_rest"):
            return self.io.ask_text("at_rest", axis=self._ax(0)) == "1"
        return abs(self.rate(0)) <= self.rest_tolerance

    def stop(self, axis: int | None = None) -> None:
        """Decelerate to rest at the ramp limit and wait until the arm is at rest."""
        n = self._ax(0 if axis is None else axis)
        if self.io.has("stop"):
            self.io.send("stop", axis=n)
        else:
            self.set_mode("rate", 0)
            self.io.send("set_rate", value=0.0, axis=n)
        self.target_rates[0] = 0.0
        self._wait_until(self.at_rest, "at rest")

    def settled(self) -> bool:
        want = self.target_rates[0]
        return self.at_rest() if not want else self.rate_stable()

    def in_position(self) -> bool:
        return self.settled()

    # ------------------------------------------------------------------ waits
    def _wait_status(self, verb: str, what: str) -> None:
        self._wait_until(lambda: self.io.ask_text(verb, axis=self._ax(0)) == "1", what)

    def _wait_until(self, done, what: str) -> None:
        start, since = self.clock.now(), None
        while True:
            now = self.clock.now()
            if done():
                since = now if since is None else since
                if now - since >= self.settle_hold:
                    return
            else:
                since = None
            if now - start > self.settle_timeout:
                self._interlock_cause(0, what)
                raise DeviceFault(f"{self.rig}: not {what} within {self.settle_timeout:g} s",
                                  rig=self.rig, command=what, function="settle",
                                  status="settle_timeout")
            self.clock.wait(self.poll)

    def status(self) -> dict[str, Any]:
        return {**super().status(), "radius": self.radius, "g_limit": self.g_limit()}
