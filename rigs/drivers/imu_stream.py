"""Digital IMU output: Xsens MTi Xbus ``MTData2`` frames over UDP, as an ``Acquirer``.

Frame (protocols.md §5): preamble ``0xFA``, bus id ``0xFF``, MID ``0x36``, LEN (``0xFF`` →
2-byte extended length), items ``{XDI u16, size u8, data}``, checksum such that the sum of
all bytes after the preamble, checksum included, is 0 mod 256 (unverified). Payloads are
big-endian: 0x1020 packet counter u16, 0x1060 SampleTimeFine u32 (10 kHz), 0x4020
acceleration 3×f32 m/s², 0x8020 rate of turn 3×f32 rad/s, 0x0810 temperature f32 °C,
0xE020 status word u32. Sequence gaps within a capture are counted as drops
(frames that fail the checksum leave a gap too); bad frames are counted and
skipped; a capture with no valid frame is a ``CommunicationError``.

Resources: ``udp://host:port`` (send one subscribe datagram to the unit/simulator, then
receive; design default) or ``udp-listen://0.0.0.0:port`` (the unit streams to us).
"""

from __future__ import annotations

import socket
import struct
from dataclasses import dataclass
from typing import Any, Sequence
from urllib.parse import urlparse

import numpy as np

from inertest_dsl.errors import CapabilityError, CommunicationError, DeviceFault
from inertest_dsl.rig import SampleBlock
from rigs.dialects import DialectSpec
from rigs.drivers.clock import make_clock
from rigs.drivers.dialect_io import as_dialect

PREAMBLE, BUS_ID, MID_MTDATA2 = 0xFA, 0xFF, 0x36
XDI_TEMP, XDI_COUNTER, XDI_STF, XDI_ACC, XDI_GYR, XDI_STATUS = 0x0810, 0x1020, 0x1060, 0x4020, 0x8020, 0xE020
CHANNELS = ("acc_x", "acc_y", "acc_z", "gyr_x", "gyr_y", "gyr_z", "temp")
STATUS_FAULT = 0x0000_0001        # self-test failed bit (design default; see the MTi manual)


@dataclass(frozen=True, slots=True)
class ImuSample:
    counter: int
    t_dev: float                  # s, from SampleTimeFine
    accel: tuple[float, float, float]
    gyro: tuple[float, float, float]
    temp: float
    status: int


def encode_mtdata2(counter: int, t_dev: float, accel: Sequence[float], gyro: Sequence[float],
                   temp: float, status: int = 0) -> bytes:
    """One MTData2 frame (used by the simulator and by tests)."""
    items = b"".join((
        struct.pack(">HBH", XDI_COUNTER, 2, counter & 0xFFFF),
        struct.pack(">HBI", XDI_STF, 4, int(round(t_dev * 10_000)) & 0xFFFFFFFF),
        struct.pack(">HB3f", XDI_ACC, 12, *accel),
        struct.pack(">HB3f", XDI_GYR, 12, *gyro),
        struct.pack(">HBf", XDI_TEMP, 4, temp),
        struct.pack(">HBI", XDI_STATUS, 4, status),
    ))
    n = len(items)
    head = bytes([BUS_ID, MID_MTDATA2]) + (bytes([n]) if n < 255 else bytes([0xFF]) + struct.pack(">H", n))
    body = head + items
    return bytes([PREAMBLE]) + body + bytes([(-sum(body)) & 0xFF])


def decode_mtdata2(frame: bytes) -> ImuSample | None:
    """Decode one frame; ``None`` if framing or checksum is wrong."""
    if len(frame) < 5 or frame[0] != PREAMBLE or frame[1] != BUS_ID or frame[2] != MID_MTDATA2:
        return None
    n, start = frame[3], 4
    if n == 0xFF:
        n, start = struct.unpack_from(">H", frame, 4)[0], 6
    if len(frame) != start + n + 1 or sum(frame[1:]) & 0xFF:
        return None
    counter, stf, status, temp = 0, 0, 0, float("nan")
    acc = gyr = (float("nan"),) * 3
    i, end = start, start + n
    while i + 3 <= end:
        xdi, size = struct.unpack_from(">HB", frame, i)
        p = i + 3
        if xdi == XDI_COUNTER:
            counter = struct.unpack_from(">H", frame, p)[0]
        elif xdi == XDI_STF:
            stf = struct.unpack_from(">I", frame, p)[0]
        elif xdi == XDI_ACC:
            acc = struct.unpack_from(">3f", frame, p)
        elif xdi == XDI_GYR:
            gyr = struct.unpack_from(">3f", frame, p)
        elif xdi == XDI_TEMP:
            temp = struct.unpack_from(">f", frame, p)[0]
        elif xdi == XDI_STATUS:
            status = struct.unpack_from(">I", frame, p)[0]
        i = p + size
    return ImuSample(counter, stf / 10_000, tuple(acc), tuple(gyr), temp, status)  # type: ignore[arg-type]


class ImuStreamAcquirer:
    """Record a digital IMU stream; channels ``acc_x..z`` (m/s²), ``gyr_x..z`` (rad/s), ``temp`` (°C)."""

    def __init__(self, resource: str, dialect: str | DialectSpec | dict = "xsens-mti", *,
                 clock: Any = None, time_scale: float = 1.0, rig: str = "",
                 timeout: float | None = None) -> None:
        self.dialect = as_dialect(dialect)
        self.resource, self.rig = resource, rig or resource
        self.clock = make_clock(clock, time_scale)
        self.timeout = timeout if timeout is not None else self.dialect.io.timeout_s
        self.rate = float(self.dialect.options.get("sample_rate_hz", 100.0))
        self.dropped = self.bad_frames = 0
        self._sock: socket.socket | None = None
        self._last_counter: int | None = None

    def open(self) -> "ImuStreamAcquirer":
        if self._sock is not None:
            return self
        u = urlparse(self.resource)
        s = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
        s.setsockopt(socket.SOL_SOCKET, socket.SO_RCVBUF, 1 << 22)
        if u.scheme == "udp-listen":
            s.bind((u.hostname or "0.0.0.0", u.port or 0))
        elif u.scheme == "udp":
            s.bind(("127.0.0.1" if u.hostname in ("127.0.0.1", "localhost") else "0.0.0.0", 0))
            s.sendto(b"SUBSCRIBE", (u.hostname, u.port))
        else:
            s.close()
            raise CapabilityError(f"{self.resource}: expected udp:// or udp-listen://", rig=self.rig)
        self._sock = s
        return self

    connect = open

    def close(self) -> None:
        sock, self._sock = self._sock, None
        if sock is not None:
            u = urlparse(self.resource)
            if u.scheme == "udp":
                try:
                    sock.sendto(b"UNSUBSCRIBE", (u.hostname, u.port))
                except OSError:
                    pass
            sock.close()

    def __enter__(self) -> "ImuStreamAcquirer":
        return self.open()

    def __exit__(self, *exc: object) -> None:
        self.close()

    def channels(self) -> Sequence[str]:
        return list(CHANNELS)

    def _drain(self) -> None:
        assert self._sock is not None
        self._sock.setblocking(False)
        try:
            while True:
                self._sock.recv(4096)
        except (BlockingIOError, OSError):
            pass
        finally:
            self._sock.setblocking(True)

    def acquire(self, duration: float, interval: float | None = None,
                channels: Sequence[str] | None = None) -> SampleBlock:
        """Collect ``duration`` device seconds of frames; ``interval`` decimates."""
        chans = list(channels or CHANNELS)
        if set(chans) - set(CHANNELS):
            raise CapabilityError(f"{self.rig}: unknown channel(s) {sorted(set(chans) - set(CHANNELS))}",
                                  rig=self.rig, command="acquire", status="channels")
        self.open()
        assert self._sock is not None
        self._drain()
        self._last_counter = None           # frames we discarded are not device drops
        self._sock.settimeout(self.timeout)
        samples: list[tuple[float, ImuSample]] = []
        t_start, bad = self.clock.now(), 0
        while self.clock.now() - t_start < duration:
            try:
                frame = self._sock.recv(4096)
            except (TimeoutError, socket.timeout):
                break
            s = decode_mtdata2(frame)
            if s is None:
                bad += 1
                continue
            if self._last_counter is not None:
                self.dropped += (s.counter - self._last_counter - 1) % 65536
            self._last_counter = s.counter
            samples.append((self.clock.now(), s))
        self.bad_frames += bad
        if not samples:
            raise CommunicationError(f"{self.rig}: no valid IMU frame in {duration:g} s "
                                     f"({bad} bad)", rig=self.rig, command="acquire",
                                     function="recv", status="garbage" if bad else "timeout")
        if any(s.status & STATUS_FAULT for _, s in samples):
            raise DeviceFault(f"{self.rig}: IMU status word reports a fault", rig=self.rig,
                              command="acquire", function="status", status="status_fault")
        t_host0, first = samples[0]
        t = np.array([t_host0 + (s.t_dev - first.t_dev) for _, s in samples])
        cols = {"acc_x": [s.accel[0] for _, s in samples], "acc_y": [s.accel[1] for _, s in samples],
                "acc_z": [s.accel[2] for _, s in samples], "gyr_x": [s.gyro[0] for _, s in samples],
                "gyr_y": [s.gyro[1] for _, s in samples], "gyr_z": [s.gyro[2] for _, s in samples],
                "temp": [s.temp for _, s in samples]}
        step = max(1, int(round((interval or 0) * self.rate))) if interval else 1
        return SampleBlock(t=t[::step], channels={c: np.asarray(cols[c])[::step] for c in chans})
