"""Centrifuge controller behind a rate-table dialect: the table model plus at-speed / at-rest.

The arm is one rate axis. ``at_speed`` and ``at_rest`` come from the physics when it reports
them (the centrifuge FMU's ``sts_at_speed`` / ``sts_stopped``), else from the rate readback
against the last demand (the dialect's ``options.rate_band_rel``). A demand above the
controller's own ceiling (``sim.max_rpm`` of the rig file, if any) is refused like a real unit's
range error: the driver must have refused it first.
"""

from __future__ import annotations

import math
from typing import Any

from rigs.simulators.devices import SimError, TableDevice


class CentrifugeDevice(TableDevice):
    """A :class:`TableDevice` with the centrifuge status words."""

    def __init__(self, *a: Any, max_rate: float | None = None, **kw: Any) -> None:
        super().__init__(*a, **kw)
        self.demand = [0.0] * len(self.hosts)
        self.max_rate = max_rate
        self.band = float(self.d.options.get("rate_band_rel", 1e-4))

    def do_set_rate(self, a: dict) -> None:
        k = self._k(a)
        w = self.si("set_rate", a)
        if self.max_rate is not None and abs(w) > self.max_rate * (1 + 1e-9):
            raise SimError("range", "rate above the controller's ceiling")
        super().do_set_rate(a)
        self.demand[k] = w

    def do_stop(self, a: dict) -> None:
        super().do_stop(a)
        self.demand[self._k(a)] = 0.0

    def _status(self, k: int, name: str) -> bool | None:
        try:
            return bool(self.hosts[k].read(name))
        except KeyError:
            return None

    def do_at_speed(self, a: dict) -> dict:
        k = self._k(a)
        st = self._status(k, "at_speed")
        if st is None:
            w, want = self.hosts[k].read("rate"), self.demand[k]
            st = self.modes[k] == "rate" and \
                abs(w - want) <= self.band * abs(want) + 2 * math.pi / 60 * 1e-3
        return {"value": int(st)}

    def do_at_rest(self, a: dict) -> dict:
        k = self._k(a)
        st = self._status(k, "at_rest")
        if st is None:
            st = abs(self.hosts[k].read("rate")) < 1e-9
        return {"value": int(st)}
