"""Rate / position table over a line protocol (Acutrol, Ideal Aerosmith, or an inline dialect).

``ScpiRotaryTable`` implements ``RotaryAxis``, ``RateAxis`` and ``Settling`` (SI: rad, rad/s,
rad/s²) on one or more axes of one controller (``axis=k`` of the protocols is the dialect's axis
``first_axis + k``). It follows the vendor sequences the dialect declares (startup/shutdown, pauses around
mode changes), refuses out-of-envelope demands before sending (``CapabilityError``), and
settles on the host: poll until |angle − target| ≤ tol continuously for the hold time, or
until the dialect's ``in_position`` query says so. Refusals and error-queue entries raise
``DeviceFault`` / ``InterlockError``; transport failures ``CommunicationError``.
"""

from __future__ import annotations

import logging
import math
from typing import Any

from inertest_dsl.errors import CapabilityError, ConfigError, DeviceFault, InterlockError
from rigs.dialects import DialectSpec
from rigs.dialects.units import to_si
from rigs.drivers.base import LineDriver
from rigs.drivers.clock import make_clock
from rigs.drivers.dialect_io import bind
from rigs.drivers.scpi import ScpiTransport

log = logging.getLogger(__name__)


class ScpiRotaryTable(LineDriver):
    """One table axis driven through a dialect.

    Parameters
    ----------
    resource : str or ScpiTransport
        VISA resource string (``TCPIP::10.0.0.5::9888::SOCKET``, ``GPIB0::1::INSTR``) or an
        open transport.
    dialect : str, dict or DialectSpec
        Shipped dialect name (``"acutrol"``, ``"aerosmith"``), inline table or spec.
    axis : int
        Dialect axis number of the protocols' axis 0 (``{axis}`` template field).
    axes : int
        Number of axes behind this controller; ``axes > 1`` needs an ``{axis}`` field in the
        dialect's motion commands.
    clock, time_scale :
        Clock for every device-side wait; default ``WallClock(time_scale)``.
    rate_max, accel_max : float, optional
        Envelope, rad/s and rad/s²; demands beyond raise ``CapabilityError``.
    angle_limits : (float, float), optional
        Travel, rad.
    settle_tolerance, settle_hold, settle_timeout : float, optional
        In-position predicate (rad, s, s); defaults from the dialect's ``[settle]``.
    rate_tolerance : float, optional
        Rate-stable tolerance, rad/s; default max(1e-4·|ω|, 0.001 °/s).
    """

    def __init__(self, resource: str | ScpiTransport, dialect: str | DialectSpec | dict = "acutrol",
                 *, axis: int = 1, axes: int = 1, clock: Any = None, time_scale: float = 1.0, rig: str = "",
                 rate_max: float | None = None, accel_max: float | None = None,
                 angle_limits: tuple[float, float] | None = None,
                 settle_tolerance: float | None = None, settle_hold: float | None = None,
                 settle_timeout: float | None = None, rate_tolerance: float | None = None,
                 retries: int = 2, timeout: float | None = None) -> None:
        self.io = bind(resource, dialect, rig=rig, retries=retries, timeout=timeout,
                       defaults={"axis": axis})
        self.dialect = self.io.d
        self.transport = self.io.t
        self.rig = self.io.rig
        self.axis, self.axes = int(axis), max(int(axes), 1)
        if self.axes > 1:
            flat = [t for v in ("move_to", "set_rate", "read_angle")
                    if v in self.dialect.commands for t in self.dialect.commands[v].sends]
            if not all("{axis" in t for t in flat):
                raise ConfigError(f"{rig or self.dialect.name}: dialect '{self.dialect.name}' "
                                  f"addresses one axis only (no {{axis}} field), but the device "
                                  f"has {self.axes} axes")
        self.clock = make_clock(clock, time_scale)
        s = self.dialect.settle
        unit = self.dialect.commands["read_angle"].unit if "read_angle" in self.dialect.commands else "deg"
        self.settle_tolerance = settle_tolerance if settle_tolerance is not None else to_si(s.tolerance, unit)
        self.settle_hold = settle_hold if settle_hold is not None else s.hold_s
        self.settle_timeout = settle_timeout if settle_timeout is not None else s.timeout_s
        self.poll = s.poll_s
        self.rate_tolerance = rate_tolerance
        self.rate_window = 1.0          # device s between the angle reads of a derived rate
        self.rate_max, self.accel_max, self.angle_limits = rate_max, accel_max, angle_limits
        self.modes: dict[int, str | None] = {k: None for k in range(self.axes)}
        self.targets: dict[int, float | None] = {k: None for k in range(self.axes)}
        self.target_rates: dict[int, float | None] = {k: None for k in range(self.axes)}

    # axis 0 views, for single-axis callers
    @property
    def mode(self) -> str | None:
        return self.modes[0]

    @mode.setter
    def mode(self, value: str | None) -> None:
        self.modes[0] = value

    @property
    def target(self) -> float | None:
        return self.targets[0]

    @property
    def target_rate(self) -> float | None:
        return self.target_rates[0]

    def _ax(self, axis: int) -> int:
        """The dialect's axis number of protocol axis ``axis``; refuses axes the unit lacks."""
        if not 0 <= axis < self.axes:
            raise CapabilityError(f"{self.rig}: no axis {axis} (the device has {self.axes})",
                                  rig=self.rig, command="axis", status="axis")
        return self.axis + axis

    # ------------------------------------------------------------------ lifecycle
    def __exit__(self, *exc: object) -> None:
        try:
            self.safe_state()
        finally:
            self.close()

    def identify(self) -> dict[str, str]:
        if not self.io.has("identify"):
            return {"vendor": "", "model": self.dialect.name, "serial": "", "firmware": ""}
        return super().identify()

    def _sequence(self, name: str, axis: int = 0) -> None:
        pause = self.dialect.io.command_pause_s
        for i, verb in enumerate(self.dialect.sequences.get(name, [])):
            if i and pause:
                self.clock.wait(pause)
            self.io.send(verb, axis=self._ax(axis))

    def enable(self) -> None:
        """Run the dialect's startup sequence (lockout, interlocks open/reset/close) per axis."""
        for k in range(self.axes):
            self._sequence("startup", k)
        self.check_interlocks()

    def interlocks_closed(self, axis: int | None = None) -> bool | None:
        """``True``/``False`` from the interlock-status query (every axis when ``None``),
        ``None`` if there is none."""
        if not self.io.has("interlock_status"):
            return None
        axes = range(self.axes) if axis is None else [axis]
        return all(self.io.ask_text("interlock_status", axis=self._ax(k)) == "1" for k in axes)

    def check_interlocks(self) -> None:
        if self.interlocks_closed() is False:
            raise InterlockError(f"{self.rig}: interlocks open", rig=self.rig,
                                 command="interlock_status", function="interlock_status",
                                 status="open")

    def set_mode(self, mode: str, axis: int = 0) -> None:
        """Switch to ``off``/``position``/``rate`` (no-op on dialects without modes)."""
        if mode == self.modes[axis]:
            return
        if self.io.has("set_mode") and mode in self.dialect.modes:
            self.io.send("set_mode", mode=mode, axis=self._ax(axis))
            if self.dialect.io.after_mode_change_s:
                self.clock.wait(self.dialect.io.after_mode_change_s)
        self.modes[axis] = mode

    def set_accel(self, accel: float, axis: int = 0) -> None:
        self._limit("accel", abs(accel), self.accel_max)
        if self.io.has("set_accel"):
            self.io.send("set_accel", value=abs(accel), axis=self._ax(axis))

    # ------------------------------------------------------------------ RotaryAxis
    def move_to(self, angle: float, rate: float | None = None, axis: int = 0) -> None:
        """Demand ``angle`` rad (position mode) on ``axis`` and return once in position."""
        n = self._ax(axis)
        lim = self.angle_limits
        if lim is not None and not lim[0] <= angle <= lim[1]:
            raise CapabilityError(f"{self.rig}: angle {angle:.6g} rad outside {lim}",
                                  rig=self.rig, command="move_to", status="angle")
        if rate is not None:
            self._limit("rate", abs(rate), self.rate_max)
        if self.modes[axis] == "rate" and self.io.has("set_mode"):
            self.io.send("set_rate", value=0.0, axis=n)  # AC117: rate 0, wait, then position
            self.clock.wait(self.dialect.io.after_mode_change_s)
        self.set_mode("position", axis)
        self.io.send("move_to", value=angle, axis=n)
        self.targets[axis], self.target_rates[axis] = angle, None
        self.wait_in_position(angle, axis=axis)

    def angle(self, axis: int = 0) -> float:
        """Measured angle of ``axis``, rad."""
        return self.io.ask_value("read_angle", axis=self._ax(axis))

    def settled(self) -> bool:
        """Every axis in position (the dialect's query, else |angle - target| <= tolerance)."""
        return all(self._in_position(k) for k in range(self.axes))

    def in_position(self) -> bool:
        return self.settled()

    def rate_stable(self) -> bool:
        """Every rate-mode axis within the rate tolerance of its demand."""
        for k in range(self.axes):
            want = self.target_rates[k]
            if want is not None and abs(self.rate(k) - want) > self._rate_tol(want):
                return False
        return True

    def _in_position(self, axis: int) -> bool:
        want = self.dialect.settle.in_position_value
        if want is not None and self.io.has("in_position"):
            return self.io.ask_text("in_position", axis=self._ax(axis)) == want
        target = self.targets[axis]
        return target is None or abs(self.angle(axis) - target) <= self.settle_tolerance

    def wait_in_position(self, target: float, tol: float | None = None,
                         hold: float | None = None, timeout: float | None = None,
                         axis: int = 0) -> float:
        """Poll until in position for ``hold`` s; returns the settled angle (rad)."""
        tol = self.settle_tolerance if tol is None else tol
        hold = self.settle_hold if hold is None else hold
        timeout = self.settle_timeout if timeout is None else timeout
        want = self.dialect.settle.in_position_value
        use_status = want is not None and self.io.has("in_position")
        start = self.clock.now()
        since: float | None = None
        err = math.nan
        while True:
            now = self.clock.now()
            if use_status:
                ok = self.io.ask_text("in_position", axis=self._ax(axis)) == want
            else:
                err = self.angle(axis) - target
                ok = abs(err) <= tol
            if ok:
                since = now if since is None else since
                if now - since >= hold:
                    return target + (0.0 if use_status else err)
            else:
                since = None
            if now - start > timeout:
                self._interlock_cause(axis, "move_to")
                raise DeviceFault(f"{self.rig}: not in position within {timeout:g} s "
                                  f"(error {err:.3g} rad)", rig=self.rig, command="move_to",
                                  function="settle", status="settle_timeout")
            self.clock.wait(self.poll)

    # ------------------------------------------------------------------ RateAxis
    def set_rate(self, rate: float, axis: int = 0) -> None:
        """Rate mode at ``rate`` rad/s on ``axis``; returns when the measured rate is stable."""
        self._ax(axis)
        self._limit("rate", abs(rate), self.rate_max)
        self.set_mode("rate", axis)
        self.io.send("set_rate", value=rate, axis=self._ax(axis))
        self.targets[axis], self.target_rates[axis] = None, rate
        self.wait_rate_stable(rate, axis=axis)

    def rate(self, axis: int = 0) -> float:
        """Measured rate of ``axis``, rad/s (from two angle reads without a rate query)."""
        if self.io.has("read_rate"):
            return self.io.ask_value("read_rate", axis=self._ax(axis))
        a0, t0 = self._stamped_angle(axis)
        self.clock.wait(self.rate_window)
        a1, t1 = self._stamped_angle(axis)
        d, dt = a1 - a0, t1 - t0
        want = self.target_rates[axis]
        if want is not None:  # a display that wraps at one turn: the turn count nearest the demand
            d += 2.0 * math.pi * round((want * dt - d) / (2.0 * math.pi))
        return d / dt

    def _stamped_angle(self, axis: int = 0) -> tuple[float, float]:
        t0 = self.clock.now()
        a = self.angle(axis)
        return a, 0.5 * (t0 + self.clock.now())

    def _rate_tol(self, target: float) -> float:
        if self.rate_tolerance is not None:
            return self.rate_tolerance
        if not self.io.has("read_rate"):
            return max(0.02 * abs(target), math.radians(0.01))    # differenced angle: coarse
        return max(1e-4 * abs(target), math.radians(0.001))

    def wait_rate_stable(self, target: float, tol: float | None = None,
                         hold: float | None = None, timeout: float | None = None,
                         axis: int = 0) -> float:
        tol = self._rate_tol(target) if tol is None else tol
        hold = self.settle_hold if hold is None else hold
        timeout = self.settle_timeout if timeout is None else timeout
        start, since = self.clock.now(), None
        while True:
            now, w = self.clock.now(), self.rate(axis)
            if abs(w - target) <= tol:
                since = now if since is None else since
                if now - since >= hold:
                    return w
            else:
                since = None
            if now - start > timeout:
                self._interlock_cause(axis, "set_rate")
                raise DeviceFault(f"{self.rig}: rate not stable within {timeout:g} s "
                                  f"({w:.6g} vs {target:.6g} rad/s)", rig=self.rig,
                                  command="set_rate", function="settle", status="settle_timeout")
            self.clock.wait(self.poll)

    def stop(self, axis: int | None = None) -> None:
        """Decelerate ``axis`` (every axis when ``None``) to rest and hold."""
        for k in (range(self.axes) if axis is None else [axis]):
            n = self._ax(k)
            if self.io.has("stop"):
                self.io.send("stop", axis=n)
            elif self.modes[k] == "rate":
                self.io.send("set_rate", value=0.0, axis=n)
                self.wait_rate_stable(0.0, axis=k)
            elif self.modes[k] == "position":
                self.io.send("move_to", value=self.angle(k), axis=n)
            self.target_rates[k] = 0.0 if self.modes[k] == "rate" else None

    def estop(self) -> None:
        """Send the dialect's e-stop lines without awaiting replies, then drop the link."""
        if self.io.has("estop"):
            for k in range(self.axes):
                self.io.write_raw("estop", axis=self._ax(k))
        for k in range(self.axes):
            self.modes[k] = "off"

    def safe_state(self) -> list[str]:
        """Rate 0, mode off, interlocks open on every axis; every step is tried whatever any
        earlier one raised (pyvisa-py raises bare ``Exception``). Never raises: returns the
        failed steps (empty when the table is safe)."""
        failures: list[str] = []
        phases = (("stop", self.stop), ("mode off", lambda k: self.set_mode("off", k)),
                  ("shutdown", lambda k: self._sequence("shutdown", k)))
        for what, fn in phases:  # every axis at rest before any interlock opens
            for k in range(self.axes):
                try:
                    fn(k)
                except InterlockError as exc:
                    if what != "shutdown" and self._interlock_open(k):
                        continue  # refused because the axis is unpowered: that is safe
                    failures.append(f"axis {k} {what}: {type(exc).__name__}: {exc}")
                except Exception as exc:  # noqa: BLE001 - every step must be attempted
                    log.warning("%s: safe_state %s (axis %d) failed: %s", self.rig, what, k, exc)
                    failures.append(f"axis {k} {what}: {type(exc).__name__}: {exc}")
        return failures

    def _interlock_cause(self, axis: int, command: str) -> None:
        """A motion that never completes because the interlock opened (an e-stop) is an
        InterlockError, not a settle fault."""
        if self.interlocks_closed(axis) is False:
            raise InterlockError(f"{self.rig}: interlocks open (axis {axis} stopped during "
                                 f"{command})", rig=self.rig, command=command,
                                 function="interlock_status", status="open")

    def _interlock_open(self, axis: int) -> bool:
        try:
            return self.interlocks_closed(axis) is not True
        except Exception:  # noqa: BLE001 - unknown: not proven safe
            return False

    def status(self) -> dict[str, Any]:
        return {"mode": self.mode, "target": self.target, "target_rate": self.target_rate,
                "modes": dict(self.modes), "interlocks_closed": self.interlocks_closed()}

    def _limit(self, what: str, value: float, limit: float | None) -> None:
        if limit is not None and value > limit:
            raise CapabilityError(f"{self.rig}: {what} {value:.6g} exceeds {limit:.6g}",
                                  rig=self.rig, command=what, status=what)
