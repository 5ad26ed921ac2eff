"""Servo-table controller behind a dialect with the external-input mode and the crossing latch.

The axis physics must say how it runs in external mode: the FMU lab's
:class:`~rigs.simulators.fmu_equipment.ServoTableBridge` slaves the positioner axis to the
floated gyro wired to the selected input and latches crossings in simulated (controller) time.
Physics without these (the default rotary physics) refuse external mode and the latch, as a
controller without the option would.
"""

from __future__ import annotations

from typing import Any

from rigs.simulators.devices import SimError, TableDevice

MAX_EVENTS = 64   # crossing events per read reply


class ServoTableDevice(TableDevice):
    """A :class:`TableDevice` with the external-input mode and the crossing latch."""

    def __init__(self, *a: Any, **kw: Any) -> None:
        super().__init__(*a, **kw)
        self.pending: list[list[tuple[int, float, float, int]]] = [[] for _ in self.hosts]

    def _servo(self, k: int) -> Any:
        ph = self.hosts[k].physics
        if not hasattr(ph, "take_crossings"):
            raise SimError("mode", "no external input / crossing latch on this axis")
        return ph

    def do_external_source(self, a: dict) -> None:
        k = self._k(a)
        self._servo(k)
        self.hosts[k].command("external_source", int(float(a["n"])))

    def do_set_mode(self, a: dict) -> None:
        k = self._k(a)
        if self.mode_name(a["mode"]) == "external":
            self._servo(k)
        super().do_set_mode(a)

    def do_servo_locked(self, a: dict) -> dict:
        k = self._k(a)
        return {"value": int(self.modes[k] == "external" and self.hosts[k].read("servo_locked"))}

    def do_crossing_arm(self, a: dict) -> None:
        k = self._k(a)
        step = self.si("crossing_arm", a)
        if not step > 0:
            raise SimError("range")
        self._servo(k)
        self.pending[k] = []
        self.hosts[k].command("crossing_arm", step)

    def do_crossing_disarm(self, a: dict) -> None:
        k = self._k(a)
        self._servo(k)
        self.hosts[k].command("crossing_disarm", 0)

    def do_crossing_read(self, a: dict) -> dict:
        k = self._k(a)
        ph = self._servo(k)
        self.pending[k] += ph.take_crossings()
        batch, self.pending[k] = self.pending[k][:MAX_EVENTS], self.pending[k][MAX_EVENTS:]
        if not batch:
            return {"value": "NONE"}
        return {"value": ";".join(f"{c[0]},{self.dev('crossing_arm', c[1]):.9f},{c[2]:.9f},{c[3]}"
                                  for c in batch)}

    def do_read_time(self, a: dict) -> dict:
        return {"value": self.host.clock.now()}
