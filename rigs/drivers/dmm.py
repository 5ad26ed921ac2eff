"""Keysight 34465A/34470A (and other SCPI DMMs through a dialect) as an ``Acquirer``.

Timed capture as QCoDeS does it: ``TRIG:SOUR BUS``, ``TRIG:COUN 1``,
``SAMP:SOUR TIM``, ``SAMP:TIM dt``, ``SAMP:COUN N``, ``INIT``, ``*TRG``, ``FETC?``. The
host stamps t0 at ``*TRG`` on the run clock; sample k is at t0 + k·dt. Errors are read from
``SYST:ERR?`` after configuration (``DeviceFault``); ``FETC?`` waits for the capture, so
its timeout is stretched by the capture length (wall time).
"""

from __future__ import annotations

from typing import Any, Sequence

import numpy as np

from inertest_dsl.errors import CapabilityError, CommunicationError
from inertest_dsl.rig import SampleBlock
from rigs.dialects import DialectSpec
from rigs.drivers.base import LineDriver
from rigs.drivers.clock import make_clock, wall_seconds
from rigs.drivers.dialect_io import bind
from rigs.drivers.scpi import ScpiTransport


class Keysight344xxAcquirer(LineDriver):
    """One DC-voltage channel.

    Parameters
    ----------
    resource : str or ScpiTransport
        ``TCPIP::10.0.0.7::5025::SOCKET`` (or any VISA resource).
    channel : str
        Name of the recorded channel (e.g. the DUT output it is wired to).
    range_v : float
        DC range, V.  ``nplc``: integration time in power-line cycles (None: leave).
    interval : float
        Default sample interval, s.
    """

    def __init__(self, resource: str | ScpiTransport, dialect: str | DialectSpec | dict = "keysight-344xx",
                 *, channel: str = "v", range_v: float = 10.0, nplc: float | None = None,
                 interval: float = 0.02, clock: Any = None, time_scale: float = 1.0, rig: str = "",
                 retries: int = 2, timeout: float | None = None, max_samples: int = 1_000_000) -> None:
        self.io = bind(resource, dialect, rig=rig, retries=retries, timeout=timeout)
        self.dialect, self.transport, self.rig = self.io.d, self.io.t, self.io.rig
        self.clock = make_clock(clock, time_scale)
        self.channel, self.range_v, self.nplc = channel, range_v, nplc
        self.interval, self.max_samples = interval, max_samples
        self._configured = False

    def reset(self) -> None:
        self.io.send("reset", check=False)
        self.io.send("clear", check=False)
        self._configured = False

    def configure_dc_voltage(self, range_v: float | None = None, nplc: float | None = None) -> None:
        self.range_v = range_v if range_v is not None else self.range_v
        self.nplc = nplc if nplc is not None else self.nplc
        self.io.send("configure_dc", value=self.range_v, check=False)
        if self.nplc is not None and self.io.has("nplc"):
            self.io.send("nplc", value=self.nplc, check=False)
        self.io.check_errors(command="configure_dc")
        self._configured = True

    def configure_timed_acquisition(self, count: int, dt: float) -> None:
        if not 1 <= count <= self.max_samples:
            raise CapabilityError(f"{self.rig}: {count} samples outside 1..{self.max_samples}",
                                  rig=self.rig, command="acquire", status="count")
        send = self.io.send
        send("trigger_source", mode="bus", check=False)
        send("trigger_count", n=1, check=False)
        send("sample_source", mode="timer", check=False)
        send("sample_timer", value=dt, check=False)
        send("sample_count", n=count, check=False)
        self.io.check_errors(command="configure_timed_acquisition")

    # ------------------------------------------------------------------ Acquirer
    def channels(self) -> Sequence[str]:
        return [self.channel]

    def acquire(self, duration: float, interval: float | None = None,
                channels: Sequence[str] | None = None) -> SampleBlock:
        """Record ``duration`` s at ``interval`` s; times on the run clock."""
        if channels is not None and set(channels) - {self.channel}:
            raise CapabilityError(f"{self.rig}: unknown channel(s) {sorted(set(channels) - {self.channel})}",
                                  rig=self.rig, command="acquire", status="channels")
        dt = interval or self.interval
        n = max(1, int(round(duration / dt)))
        if not self._configured:
            self.configure_dc_voltage()
        self.configure_timed_acquisition(n, dt)
        self.io.send("init", check=False)
        t_a = self.clock.now()
        self.io.send("trigger", check=False)
        t0 = 0.5 * (t_a + self.clock.now())
        wait = wall_seconds(self.clock, n * dt) + self.transport.timeout
        text = self.io.ask_text("fetch", timeout=wait)
        try:
            values = np.array([float(v) for v in text.split(",")], dtype=float)
        except ValueError as exc:
            raise CommunicationError(f"{self.rig}: bad FETC? data", rig=self.rig,
                                     command="fetch", function="parse", status="garbage") from exc
        if values.size != n:
            raise CommunicationError(f"{self.rig}: FETC? returned {values.size} of {n} samples",
                                     rig=self.rig, command="fetch", function="parse", status="short")
        self.io.check_errors(command="acquire")
        return SampleBlock(t=t0 + dt * np.arange(n), channels={self.channel: values})
