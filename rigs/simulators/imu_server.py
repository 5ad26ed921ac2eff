"""Loopback IMU stream: Xsens MTData2 frames over UDP from ``127.0.0.1:port``.

A client subscribes by sending any datagram (``SUBSCRIBE``) to the server's port; the server
then streams one frame per sample to every subscriber at the dialect's sample rate on the
simulated clock (frames that fall due between two loop turns are sent back to back, stamped
with their nominal sample times). ``UNSUBSCRIBE`` stops it. Fault hooks: ``drop(n)`` skips
n frames (a sequence gap), ``garbage(n)`` corrupts n checksums, ``delay(s, n)`` pauses the
stream, ``device_error()`` sets the status-word fault bit on the next frames. With ``after=k``
a drop passes over k due frames first, a garbage over k sent frames (dropped ones are not
sent): faults placed in the stream by frame count, not by a timer.
"""

from __future__ import annotations

import socket
import threading
import time

from rigs.dialects import DialectSpec
from rigs.drivers.imu_stream import STATUS_FAULT, encode_mtdata2
from rigs.simulators.faults import Faults
from rigs.simulators.physics import PhysicsHost


class ImuStreamServer:
    def __init__(self, dialect: DialectSpec, host: PhysicsHost, faults: Faults, *,
                 port: int = 0, name: str = "") -> None:
        self.d, self.host, self.faults, self.name = dialect, host, faults, name or dialect.name
        self.rate = float(dialect.options.get("sample_rate_hz", 100.0))
        self._sock = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
        self._sock.bind(("127.0.0.1", port))
        self._sock.setblocking(False)
        self.port: int = self._sock.getsockname()[1]
        self._subs: set[tuple[str, int]] = set()
        self._stop = threading.Event()
        self._thread = threading.Thread(target=self._run, name=f"sim-{self.name}", daemon=True)
        self._counter = 0
        self._fault_frames = 0
        self.max_lag = 0.25  # simulated s the stream may fall behind before it skips frames
        self.skipped = 0

    @property
    def resource(self) -> str:
        return f"udp://127.0.0.1:{self.port}"

    def start(self) -> "ImuStreamServer":
        self._thread.start()
        return self

    def close(self) -> None:
        self._stop.set()
        self._thread.join(timeout=2)
        self._sock.close()

    def _poll_subscribers(self) -> None:
        while True:
            try:
                data, addr = self._sock.recvfrom(256)
            except (BlockingIOError, OSError):
                return
            (self._subs.discard if data.startswith(b"UNSUB") else self._subs.add)(addr)

    def _frame(self, t: float) -> bytes:
        h = self.host
        if self.faults.take_error() is not None:
            self._fault_frames = int(self.rate)          # one second of faulted frames
        status = STATUS_FAULT if self._fault_frames > 0 else 0
        self._fault_frames = max(0, self._fault_frames - 1)
        exact = getattr(h.physics, "read_at", None)  # sample the physics at the frame's time
        read = (lambda n: exact(n, t)) if exact else h.read
        frame = encode_mtdata2(self._counter, t, [read(f"accel_{a}") for a in "xyz"],
                               [read(f"gyro_{a}") for a in "xyz"], read("temperature"), status)
        self._counter = (self._counter + 1) & 0xFFFF
        if self.faults.take("garbage"):
            frame = frame[:-1] + bytes([(frame[-1] + 1) & 0xFF])
        return frame

    def _run(self) -> None:
        clock, period = self.host.clock, 1.0 / self.rate
        next_t = clock.now()
        while not self._stop.is_set():
            self._poll_subscribers()
            if self.faults.take("delay"):
                time.sleep(self.faults.delay_s)
                next_t = clock.now()
            now = clock.now()
            if not self._subs:  # nobody listens: no frames (each one samples the physics)
                next_t = max(next_t, now)
                time.sleep(min(0.001, period / clock.time_scale))
                continue
            if now - next_t > self.max_lag:  # cannot keep up: skip frames, as a gap
                skipped = int((now - next_t) / period)
                self._counter = (self._counter + skipped) & 0xFFFF
                self.skipped += skipped
                next_t += skipped * period
            while next_t <= now:
                if self.faults.take("drop"):
                    self._counter = (self._counter + 1) & 0xFFFF
                else:
                    frame = self._frame(next_t)
                    for addr in list(self._subs):
                        try:
                            self._sock.sendto(frame, addr)
                        except OSError:
                            self._subs.discard(addr)
                next_t += period
            time.sleep(min(0.001, period / clock.time_scale))
