"""Wall clock for driver rigs, optionally accelerated to match a time-scaled simulator.

Drivers measure every device-side duration (settle hold, mode-change pause, sample
interval) in *device seconds* through a :class:`~inertest_dsl.rig.Clock`. Against real
equipment that is wall time (``time_scale = 1``); against a loopback simulator running
``×100`` the same clock runs 100 times faster, so a 0.5 s settle hold takes 5 ms.
"""

from __future__ import annotations

import time


class WallClock:
    """``now()`` = device seconds since construction; ``wait(dt)`` sleeps ``dt / time_scale``."""

    def __init__(self, time_scale: float = 1.0) -> None:
        if time_scale <= 0:
            raise ValueError("time_scale must be > 0")
        self.time_scale = float(time_scale)
        self._t0 = time.monotonic()
        self.share: object | None = None  # a parallel block's scheduler, while it runs

    def now(self) -> float:
        return (time.monotonic() - self._t0) * self.time_scale

    def wait(self, dt: float) -> None:
        share = self.share
        if share is not None and share.in_branch():  # type: ignore[attr-defined]
            share.sleep(max(dt, 0.0) / self.time_scale)  # type: ignore[attr-defined]
            return  # the other branches went on meanwhile
        if dt > 0:
            time.sleep(dt / self.time_scale)

    def to_wall(self, dt: float) -> float:
        """Device seconds -> wall seconds (for I/O timeouts that span device activity)."""
        return dt / self.time_scale


def make_clock(clock: object | None, time_scale: float) -> WallClock:
    """The clock a driver uses: the caller's, else a :class:`WallClock` at ``time_scale``."""
    return clock if clock is not None else WallClock(time_scale)  # type: ignore[return-value]


def wall_seconds(clock: object, dt: float) -> float:
    """Wall-time equivalent of ``dt`` device seconds on ``clock`` (1:1 if it has no scale)."""
    return dt / float(getattr(clock, "time_scale", 1.0))
