"""Rate / position table over a line protocol (Acutrol, Ideal Aerosmith, or an inline dialect).

``ScpiRotaryTable`` implements ``RotaryAxis`` and ``RateAxis`` (SI: rad, rad/s, rad/s²) on one
axis. It follows the vendor sequences the dialect declares (startup/shutdown, pauses around
mode changes), refuses out-of-envelope demands before sending (``CapabilityError``), and
settles on the host: poll until |angle − target| ≤ tol continuously for the hold time, or
until the dialect's ``in_position`` query says so. Refusals and error-queue entries raise
``DeviceFault`` / ``InterlockError``; transport failures ``CommunicationError``.
"""

from __future__ import annotations

import logging
import math
from typing import Any

from inertest_dsl.errors import CapabilityError, DeviceFault, InterlockError, RigError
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
        Axis number used in ``{axis}`` template fields.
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
                 *, axis: int = 1, clock: Any = None, time_scale: float = 1.0, rig: str = "",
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
        self.axis = axis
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
        self.mode: str | None = None
        self.target: float | None = None
        self.target_rate: float | None = None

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

    def _sequence(self, name: str) -> None:
        pause = self.dialect.io.command_pause_s
        for i, verb in enumerate(self.dialect.sequences.get(name, [])):
            if i and pause:
                self.clock.wait(pause)
            self.io.send(verb)

    def enable(self) -> None:
        """Run the dialect's startup sequence (lockout, interlocks open/reset/close)."""
        self._sequence("startup")
        self.check_interlocks()

    def interlocks_closed(self) -> bool | None:
        """``True``/``False`` from the interlock-status query, ``None`` if there is none."""
        if not self.io.has("interlock_status"):
            return None
        return self.io.ask_text("interlock_status") == "1"

    def check_interlocks(self) -> None:
        if self.interlocks_closed() is False:
            raise InterlockError(f"{self.rig}: interlocks open", rig=self.rig,
                                 command="interlock_status", function="interlock_status",
                                 status="open")

    def set_mode(self, mode: str) -> None:
        """Switch to ``off``/``position``/``rate`` (no-op on dialects without modes)."""
        if mode == self.mode:
            return
        if self.io.has("set_mode") and mode in self.dialect.modes:
            self.io.send("set_mode", mode=mode)
            if self.dialect.io.after_mode_change_s:
                self.clock.wait(self.dialect.io.after_mode_change_s)
        self.mode = mode

    def set_accel(self, accel: float) -> None:
        self._limit("accel", abs(accel), self.accel_max)
        if self.io.has("set_accel"):
            self.io.send("set_accel", value=abs(accel))

    # ------------------------------------------------------------------ RotaryAxis
    def move_to(self, angle: float, rate: float | None = None) -> None:
        """Demand ``angle`` rad (position mode) and return once in position."""
        lim = self.angle_limits
        if lim is not None and not lim[0] <= angle <= lim[1]:
            raise CapabilityError(f"{self.rig}: angle {angle:.6g} rad outside {lim}",
                                  rig=self.rig, command="move_to", status="angle")
        if rate is not None:
            self._limit("rate", abs(rate), self.rate_max)
        if self.mode == "rate" and self.io.has("set_mode"):
            self.io.send("set_rate", value=0.0)         # AC117: rate 0, wait, then position
            self.clock.wait(self.dialect.io.after_mode_change_s)
        self.set_mode("position")
        self.io.send("move_to", value=angle)
        self.target, self.target_rate = angle, None
        self.wait_in_position(angle)

    def angle(self) -> float:
        """Measured angle, rad."""
        return self.io.ask_value("read_angle")

    def wait_in_position(self, target: float, tol: float | None = None,
                         hold: float | None = None, timeout: float | None = None) -> float:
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
                ok = self.io.ask_text("in_position") == want
            else:
                err = self.angle() - target
                ok = abs(err) <= tol
            if ok:
                since = now if since is None else since
                if now - since >= hold:
                    return target + (0.0 if use_status else err)
            else:
                since = None
            if now - start > timeout:
                raise DeviceFault(f"{self.rig}: not in position within {timeout:g} s "
                                  f"(error {err:.3g} rad)", rig=self.rig, command="move_to",
                                  function="settle", status="settle_timeout")
            self.clock.wait(self.poll)

    # ------------------------------------------------------------------ RateAxis
    def set_rate(self, rate: float) -> None:
        """Rate mode at ``rate`` rad/s; returns when the measured rate is stable."""
        self._limit("rate", abs(rate), self.rate_max)
        self.set_mode("rate")
        self.io.send("set_rate", value=rate)
        self.target, self.target_rate = None, rate
        self.wait_rate_stable(rate)

    def rate(self) -> float:
        """Measured rate, rad/s (from two angle reads if the dialect has no rate query)."""
        if self.io.has("read_rate"):
            return self.io.ask_value("read_rate")
        a0, t0 = self._stamped_angle()
        self.clock.wait(self.rate_window)
        a1, t1 = self._stamped_angle()
        return (a1 - a0) / (t1 - t0)

    def _stamped_angle(self) -> tuple[float, float]:
        t0 = self.clock.now()
        a = self.angle()
        return a, 0.5 * (t0 + self.clock.now())

    def wait_rate_stable(self, target: float, tol: float | None = None,
                         hold: float | None = None, timeout: float | None = None) -> float:
        tol = self.rate_tolerance if tol is None else tol
        if tol is None and not self.io.has("read_rate"):
            tol = max(0.02 * abs(target), math.radians(0.01))    # differenced angle: coarse
        if tol is None:
            tol = max(1e-4 * abs(target), math.radians(0.001))
        hold = self.settle_hold if hold is None else hold
        timeout = self.settle_timeout if timeout is None else timeout
        start, since = self.clock.now(), None
        while True:
            now, w = self.clock.now(), self.rate()
            if abs(w - target) <= tol:
                since = now if since is None else since
                if now - since >= hold:
                    return w
            else:
                since = None
            if now - start > timeout:
                raise DeviceFault(f"{self.rig}: rate not stable within {timeout:g} s "
                                  f"({w:.6g} vs {target:.6g} rad/s)", rig=self.rig,
                                  command="set_rate", function="settle", status="settle_timeout")
            self.clock.wait(self.poll)

    def stop(self) -> None:
        """Decelerate to rest and hold."""
        if self.io.has("stop"):
            self.io.send("stop")
        elif self.mode == "rate":
            self.io.send("set_rate", value=0.0)
            self.wait_rate_stable(0.0)
        elif self.mode == "position":
            self.io.send("move_to", value=self.angle())
        self.target_rate = 0.0 if self.mode == "rate" else None

    def estop(self) -> None:
        """Send the dialect's e-stop lines without awaiting replies, then drop the link."""
        if self.io.has("estop"):
            self.io.write_raw("estop")
        self.mode = "off"

    def safe_state(self) -> None:
        """Rate 0, mode off, interlocks open; every step tried, failures logged, never raises."""
        steps = [self.stop, lambda: self.set_mode("off"), lambda: self._sequence("shutdown")]
        for step in steps:
            try:
                step()
            except RigError as exc:
                log.warning("%s: safe_state step failed: %s", self.rig, exc)

    def status(self) -> dict[str, Any]:
        return {"mode": self.mode, "target": self.target, "target_rate": self.target_rate,
                "interlocks_closed": self.interlocks_closed()}

    def _limit(self, what: str, value: float, limit: float | None) -> None:
        if limit is not None and value > limit:
            raise CapabilityError(f"{self.rig}: {what} {value:.6g} exceeds {limit:.6g}",
                                  rig=self.rig, command=what, status=what)
