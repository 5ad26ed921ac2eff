"""Digital IMU output: Xsens MTi Xbus ``MTData2`` frames over UDP, as an ``Acquirer``.

Frame: preamble ``0xFA``, bus id ``0xFF``, MID ``0x36``, LEN (``0xFF`` →
2-byte extended length), items ``{XDI u16, size u8, data}``, checksum such that the sum of
all bytes after the preamble, checksum included, is 0 mod 256 (unverified). Payloads are
big-endian: 0x1020 packet counter u16, 0x1060 SampleTimeFine u32 (10 kHz), 0x4020
acceleration 3×f32 m/s², 0x8020 rate of turn 3×f32 rad/s, 0x0810 temperature f32 °C,
0xE020 status word u32. Sequence gaps within a capture are counted as drops
(frames that fail the checksum leave a gap too); bad frames are counted and
skipped; a capture with no valid frame is a ``CommunicationError``.

Resources: ``udp://host:port`` (send one subscribe datagram to the unit/simulator, then
receive; design default) or ``udp-listen://[address]:port`` (the unit streams to us; needs
``source``).

Only datagrams from the unit are accepted: from ``host:port`` of a ``udp://`` resource, or from
``source`` (``ip`` or ``ip:port``); datagrams from anywhere else, and frames whose packet counter
does not advance (replays), are ignored and counted (``rejected``, ``replayed``, and an entry of
``trace`` per acquisition). The socket is bound to the interface that routes to the unit
(``bind = "auto"``), to all interfaces only with ``bind = "any"``, or to a given local address.
"""

from __future__ import annotations

import ipaddress
import socket
import struct
import time
from dataclasses import dataclass
from typing import Any, Sequence
from urllib.parse import urlparse

import numpy as np

from inertest_dsl.errors import CapabilityError, CommunicationError, ConfigError, DeviceFault
from inertest_dsl.rig import SampleBlock
from rigs.dialects import DialectSpec
from rigs.drivers.clock import make_clock
from rigs.drivers.dialect_io import as_dialect
from rigs.drivers.scpi import TraceEntry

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


def parse_source(text: object, where: str = "source") -> tuple[str, int | None]:
    """``"ip"`` or ``"ip:port"`` (a host name is resolved) -> ``(ip, port or None)``."""
    if not isinstance(text, str) or not text.strip():
        raise ConfigError(f"{where}: expected \"ip\" or \"ip:port\" of the unit, got {text!r}")
    host, sep, port_text = text.strip().rpartition(":") if ":" in text else (text.strip(), "", "")
    port: int | None = None
    if sep:
        if not port_text.isdigit() or not 1 <= int(port_text) <= 65535:
            raise ConfigError(f"{where}: port {port_text!r} in {text!r} is not 1..65535")
        port = int(port_text)
    try:
        ip = str(ipaddress.IPv4Address(host))
    except ValueError:
        try:
            ip = socket.gethostbyname(host)
        except OSError:
            raise ConfigError(f"{where}: {host!r} is neither an IPv4 address nor a known host "
                              "name") from None
    return ip, port


def parse_bind(text: object, where: str = "bind") -> str:
    """``"auto"`` (the interface routing to the unit), ``"any"`` (0.0.0.0) or a local IPv4."""
    if text in ("auto", "any"):
        return str(text)
    try:
        return str(ipaddress.IPv4Address(str(text)))
    except ValueError:
        raise ConfigError(f"{where}: expected \"auto\", \"any\" or a local IPv4 address, "
                          f"got {text!r}") from None


def local_address_for(ip: str) -> str:
    """The local address the kernel would send from to reach ``ip`` (nothing is sent)."""
    with socket.socket(socket.AF_INET, socket.SOCK_DGRAM) as s:
        s.connect((ip, 9))
        return s.getsockname()[0]


def is_replay(last: int | None, counter: int) -> bool:
    """A frame whose 16-bit packet counter does not move forward (within half the range)."""
    if last is None:
        return False
    step = (counter - last) % 65536
    return step == 0 or step >= 32768


class ImuStreamAcquirer:
    """Record a digital IMU stream; channels ``acc_x..z`` (m/s²), ``gyr_x..z`` (rad/s), ``temp`` (°C)."""

    def __init__(self, resource: str, dialect: str | DialectSpec | dict = "xsens-mti", *,
                 clock: Any = None, time_scale: float = 1.0, rig: str = "",
                 timeout: float | None = None, source: str | None = None,
                 bind: str = "auto") -> None:
        self.dialect = as_dialect(dialect)
        self.resource, self.rig = resource, rig or resource
        self.clock = make_clock(clock, time_scale)
        self.timeout = timeout if timeout is not None else self.dialect.io.timeout_s
        self.rate = float(self.dialect.options.get("sample_rate_hz", 100.0))
        self.dropped = self.bad_frames = self.rejected = self.replayed = 0
        self.trace: list[TraceEntry] = []
        self._sock: socket.socket | None = None
        self._last_counter: int | None = None
        u = urlparse(resource)
        if u.scheme not in ("udp", "udp-listen"):
            raise CapabilityError(f"{resource}: expected udp:// or udp-listen://", rig=self.rig)
        self.bind = parse_bind(bind, f"{self.rig}: driver.bind")
        if u.scheme == "udp":
            if not u.hostname or not u.port:
                raise ConfigError(f"{self.rig}: {resource!r}: expected udp://host:port")
            self.unit = parse_source(u.hostname, f"{self.rig}: resource")[0], u.port
            self.source = parse_source(source, f"{self.rig}: driver.source") if source \
                else self.unit
        else:
            if source is None:
                raise ConfigError(f"{self.rig}: a udp-listen resource needs driver.source = "
                                  "\"ip[:port]\" of the unit (datagrams from anywhere else "
                                  "are ignored)")
            self.unit = None
            self.source = parse_source(source, f"{self.rig}: driver.source")
            if u.hostname and u.hostname != "0.0.0.0" and self.bind == "auto":
                self.bind = parse_bind(u.hostname, f"{self.rig}: resource")
        self.listen_port = (u.port or 0) if u.scheme == "udp-listen" else 0

    def _bind_address(self) -> str:
        if self.bind == "any":
            return "0.0.0.0"
        if self.bind != "auto":
            return self.bind
        try:
            return local_address_for(self.source[0])
        except OSError as e:
            raise CommunicationError(f"{self.rig}: no route to the unit {self.source[0]}: {e}",
                                     rig=self.rig, command="open", function="route",
                                     status="unreachable") from None

    def open(self) -> "ImuStreamAcquirer":
        if self._sock is not None:
            return self
        s = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
        try:
            s.setsockopt(socket.SOL_SOCKET, socket.SO_RCVBUF, 1 << 22)
            s.bind((self._bind_address(), self.listen_port))
            if self.unit is not None:
                s.sendto(b"SUBSCRIBE", self.unit)
        except BaseException:
            s.close()
            raise
        self._sock = s
        return self

    connect = open

    def close(self) -> None:
        sock, self._sock = self._sock, None
        if sock is not None:
            if self.unit is not None:
                try:
                    sock.sendto(b"UNSUBSCRIBE", self.unit)
                except OSError:
                    pass
            sock.close()

    def __enter__(self) -> "ImuStreamAcquirer":
        return self.open()

    def __exit__(self, *exc: object) -> None:
        self.close()

    def _from_unit(self, addr: tuple[str, int]) -> bool:
        ip, port = self.source
        return addr[0] == ip and (port is None or addr[1] == port)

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
        t_start, bad, rejected, replayed = self.clock.now(), 0, 0, 0
        w0 = time.monotonic()
        strangers: set[tuple[str, int]] = set()
        while self.clock.now() - t_start < duration:
            try:
                frame, addr = self._sock.recvfrom(4096)
            except (TimeoutError, socket.timeout):
                break
            if not self._from_unit(addr):
                rejected += 1
                strangers.add(addr)
                continue
            s = decode_mtdata2(frame)
            if s is None:
                bad += 1
                continue
            if is_replay(self._last_counter, s.counter):
                replayed += 1
                continue
            if self._last_counter is not None:
                self.dropped += (s.counter - self._last_counter - 1) % 65536
            self._last_counter = s.counter
            samples.append((self.clock.now(), s))
        self.bad_frames += bad
        self.rejected += rejected
        self.replayed += replayed
        ignored = [f"{n} {what}" for n, what in
                   ((rejected, "datagram(s) from other sources " + ", ".join(
                       f"{a}:{p}" for a, p in sorted(strangers)[:3])),
                    (replayed, "replayed frame(s)"), (bad, "bad frame(s)")) if n]
        self.trace.append(TraceEntry(w0, time.monotonic(), "stream", f"acquire {duration:g} s",
                                     f"{len(samples)} frames", 0,
                                     "ignored " + "; ".join(ignored) if ignored else None))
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
