"""Servo (gyrostabilizer) mode and angle-crossing timestamps of a table axis, through a dialect.

A dialect that declares the controller's **external-input mode** (``modes.external`` and the
``external_source`` verb) lets an axis be driven by an analog input: the gyro pickoff through
the servo amplifier. A dialect that declares the **crossing latch** (``crossing_arm``,
``crossing_read``, ``read_time``) gives the controller's timestamps of the crossings of equally
spaced marks; they are mapped onto the run clock with the offset measured from ``read_time``
(the query with the shortest round trip of a few, taken once per connection).

:class:`ScpiServoTable` adds the ``ServoAxis`` and ``CrossingReader`` protocols to
:class:`~rigs.drivers.table.ScpiRotaryTable`; :func:`rigs.drivers.make_driver` picks it for a
dialect that declares the external-input mode. Any motion command, ``stop`` or the safe state
leaves servo mode (``stop`` brings the axis to rest in rate mode).
"""

from __future__ import annotations

import math
from typing import Any

from inertest_dsl.errors import CapabilityError, CommunicationError, DeviceFault
from rigs.drivers.table import ScpiRotaryTable

SERVO_VERBS = ("external_source",)
CROSSING_VERBS = ("crossing_arm", "crossing_read", "read_time")
OFFSET_PROBES = 5


def speaks_servo(dialect: Any) -> bool:
    """The dialect declares the external-input mode."""
    return "external" in dialect.modes and all(v in dialect.commands for v in SERVO_VERBS)


def speaks_crossings(dialect: Any) -> bool:
    """The dialect declares the crossing latch and the controller-time query."""
    return all(v in dialect.commands for v in CROSSING_VERBS)


class ScpiServoTable(ScpiRotaryTable):
    """A table whose axes can run in servo mode and whose angle reader latches crossings."""

    def __init__(self, *a: Any, **kw: Any) -> None:
        super().__init__(*a, **kw)
        self.servo_inputs: dict[int, int] = {}    # axis -> analog input driving it
        self._offset: float | None = None         # run clock - controller clock, s

    # ------------------------------------------------------------------ ServoAxis
    def servo_from(self, source: int, axis: int = 0, lock_window: float = 60.0) -> None:
        """Drive ``axis`` from analog input ``source``; returns after ``lock_window`` s, locked.

        The rig maps the method's servo source (a gyro pickoff) onto the input it is wired to.
        """
        n = self._ax(axis)
        if not speaks_servo(self.dialect):
            raise CapabilityError(f"{self.rig}: dialect '{self.dialect.name}' has no external-"
                                  "input (servo) mode", rig=self.rig, command="servo",
                                  status="capability")
        if self.modes[axis] == "rate":
            self.io.send("set_rate", value=0.0, axis=n)
            self.wait_rate_stable(0.0, axis=axis)
        self.io.send("external_source", n=int(source), axis=n)
        self.set_mode("external", axis)
        self.targets[axis], self.target_rates[axis] = None, None
        self.servo_inputs[axis] = int(source)
        self.clock.wait(lock_window)
        if self.io.has("servo_locked") and self.io.ask_text("servo_locked", axis=n) != "1":
            self._interlock_cause(axis, "servo")
            raise DeviceFault(f"{self.rig}: axis {axis} not locked to input {source} after "
                              f"{lock_window:g} s", rig=self.rig, command="servo",
                              function="lock", status="not_locked")

    def servo_locked(self, axis: int = 0) -> bool:
        return self.modes[axis] == "external" and (
            not self.io.has("servo_locked")
            or self.io.ask_text("servo_locked", axis=self._ax(axis)) == "1")

    def _leave_servo(self, axis: int) -> None:
        """Out of external mode into rate mode at the present rate, then to rest."""
        if self.modes[axis] != "external":
            return
        self.set_mode("rate", axis)
        self.servo_inputs.pop(axis, None)
        self.io.send("set_rate", value=0.0, axis=self._ax(axis))
        self.target_rates[axis] = 0.0
        self.wait_rate_stable(0.0, axis=axis)

    def move_to(self, angle: float, rate: float | None = None, axis: int = 0) -> None:
        self._leave_servo(axis)
        super().move_to(angle, rate, axis)

    def set_rate(self, rate: float, axis: int = 0) -> None:
        self._leave_servo(axis)
        super().set_rate(rate, axis)

    def stop(self, axis: int | None = None) -> None:
        for k in (range(self.axes) if axis is None else [axis]):
            self._leave_servo(k)
        super().stop(axis)

    # ------------------------------------------------------------------ CrossingReader
    def crossing_events(self, step: float, start: float = 0.0, axis: int = 0,
                        enable: bool = True) -> None:
        """Arm (or disarm) the crossing latch of ``axis`` at the marks ``k * step``."""
        n = self._ax(axis)
        if not speaks_crossings(self.dialect):
            raise CapabilityError(f"{self.rig}: dialect '{self.dialect.name}' has no crossing "
                                  "latch", rig=self.rig, command="crossings", status="capability")
        if abs(start) > 1e-12:
            raise CapabilityError(f"{self.rig}: the crossing latch marks k * step from zero "
                                  "only", rig=self.rig, command="crossings", status="start")
        if not enable:
            if self.io.has("crossing_disarm"):
                self.io.send("crossing_disarm", axis=n)
            return
        if self._offset is None:
            self._offset = self.clock_offset()
        self.io.send("crossing_arm", value=step, axis=n)

    def read_crossings(self, axis: int = 0) -> list[tuple[int, float, float, int]]:
        """Every latched crossing since the last read, on the run clock, oldest first."""
        n = self._ax(axis)
        offset = self._offset if self._offset is not None else self.clock_offset()
        out: list[tuple[int, float, float, int]] = []
        while True:
            text = self.io.ask_text("crossing_read", axis=n)
            if text.upper() == "NONE":
                return out
            for item in filter(None, text.split(";")):
                try:
                    k, ang, t, d = item.split(",")
                    out.append((int(k), math.radians(float(ang)), float(t) + offset, int(d)))
                except ValueError:
                    raise CommunicationError(f"{self.rig}: unparsable crossing event {item!r}",
                                             rig=self.rig, command="crossing_read",
                                             function="parse", status="garbage") from None

    def clock_offset(self) -> float:
        """Run clock minus controller clock (s), from the ``read_time`` query with the
        shortest round trip of a few."""
        best: tuple[float, float] | None = None
        for _ in range(OFFSET_PROBES):
            t0 = self.clock.now()
            tc = self.io.ask_value("read_time")
            t1 = self.clock.now()
            if best is None or t1 - t0 < best[0]:
                best = (t1 - t0, 0.5 * (t0 + t1) - tc)
        assert best is not None
        return best[1]
