"""Fault-injection hooks shared by every simulator server.

``server.faults`` is a :class:`Faults`. One-shot faults take a ``count`` (``None`` = until
``clear()``) and an optional ``after``: the fault lets that many chances pass first (requests
for a line server, frames for a stream), so a test can place it in a stream without a timer;
state faults (interlock, drift) stay until reset:

- ``drop(count)``: close the connection instead of answering a request;
- ``delay(seconds, count)``: answer late (beyond the client timeout → it times out);
- ``garbage(count)``: answer with bytes that are not the protocol;
- ``device_error(kind, text)``: the next command is refused and an error queued
  (Modbus: answered with exception 4 DEVICE_FAILURE);
- ``trip_interlock()`` / ``reset_interlock()``: open the device's interlock chain;
- ``drift(name, rate)``: readbacks of ``name`` drift by ``rate`` SI units per simulated s.
"""

from __future__ import annotations

import threading
from typing import Any


class Faults:
    def __init__(self) -> None:
        self._lock = threading.Lock()
        self._counts: dict[str, int | None] = {}
        self._after: dict[str, int] = {}       # kind -> chances still to let pass
        self.delay_s = 0.0
        self.garbage_bytes = b"\x15?#GARBAGE#\x00\xff"
        self.pending_error: tuple[str, str | None] | None = None
        self.interlock_tripped = False
        self.host: Any = None                  # the PhysicsHost, for drift
        self.on_change: list[Any] = []         # callbacks(faults) when a state fault changes

    # -------------------------------------------------------------- arming
    def _arm(self, kind: str, count: int | None, after: int = 0) -> "Faults":
        if after < 0:
            raise ValueError(f"after must be >= 0, got {after}")
        with self._lock:
            self._counts[kind] = count
            self._after[kind] = int(after)
        return self

    def drop(self, count: int | None = 1, *, after: int = 0) -> "Faults":
        return self._arm("drop", count, after)

    def delay(self, seconds: float, count: int | None = None, *, after: int = 0) -> "Faults":
        self.delay_s = float(seconds)
        return self._arm("delay", count, after)

    def garbage(self, count: int | None = 1, payload: bytes | None = None, *,
                after: int = 0) -> "Faults":
        if payload is not None:
            self.garbage_bytes = payload
        return self._arm("garbage", count, after)

    def device_error(self, kind: str = "fault", text: str | None = None) -> "Faults":
        with self._lock:
            self.pending_error = (kind, text)
        return self

    def trip_interlock(self) -> "Faults":
        self.interlock_tripped = True
        self._changed()
        return self

    def reset_interlock(self) -> "Faults":
        self.interlock_tripped = False
        self._changed()
        return self

    def drift(self, name: str, rate: float) -> "Faults":
        if self.host is not None:
            self.host.drift(name, rate)
        return self

    def clear(self) -> "Faults":
        with self._lock:
            self._counts.clear()
            self._after.clear()
            self.pending_error = None
            self.delay_s = 0.0
        self.interlock_tripped = False
        if self.host is not None:
            self.host.clear_drift()
        self._changed()
        return self

    # -------------------------------------------------------------- consuming
    def take(self, kind: str) -> bool:
        """Consume one shot of ``kind``; ``True`` if the fault fires now."""
        with self._lock:
            if kind not in self._counts:
                return False
            if self._after.get(kind, 0) > 0:
                self._after[kind] -= 1
                return False
            n = self._counts[kind]
            if n is None:
                return True
            if n <= 1:
                del self._counts[kind]
            else:
                self._counts[kind] = n - 1
            return True

    def take_error(self) -> tuple[str, str | None] | None:
        with self._lock:
            err, self.pending_error = self.pending_error, None
            return err

    def _changed(self) -> None:
        for cb in list(self.on_change):
            cb(self)
