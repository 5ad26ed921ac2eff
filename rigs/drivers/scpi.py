"""Line-oriented instrument I/O over pyvisa (pyvisa-py ``@py`` backend), with retries and a trace.

``ScpiTransport`` speaks to anything pyvisa can open as a message-based resource:
``TCPIP::host::port::SOCKET`` (raw socket), ``ASRL/dev/ttyUSB0::INSTR`` (serial),
``GPIB0::1::INSTR``. Terminations come from the dialect; a dialect may also declare a
*prompt* line that closes every reply (Ideal Aerosmith ``>``) and a fixed reply prefix to
strip (Acutrol over TCP: 8 bytes).

Transient I/O errors (timeout, reset or closed connection) are retried with exponential
backoff after reopening the resource; each retry is logged. When the retries are spent the
call raises :class:`~inertest_dsl.errors.CommunicationError`. Every exchange is appended to
``transport.trace`` (monotonic timestamps, command, reply, duration, attempt, error).
"""

from __future__ import annotations

import logging
import threading
import time
from dataclasses import dataclass
from typing import Any

from inertest_dsl.errors import CommunicationError

log = logging.getLogger(__name__)

_RM: Any = None
_RM_LOCK = threading.Lock()


def resource_manager() -> Any:
    """The process-wide pyvisa ``ResourceManager("@py")`` (created on first use)."""
    global _RM
    with _RM_LOCK:
        if _RM is None:
            import pyvisa

            _RM = pyvisa.ResourceManager("@py")
        return _RM


@dataclass(slots=True)
class TraceEntry:
    """One exchange: ``kind`` is ``write`` or ``query``; times are ``time.monotonic()``."""

    t_start: float
    t_end: float
    kind: str
    command: str
    reply: str | None
    attempt: int = 0
    error: str | None = None

    @property
    def duration(self) -> float:
        return self.t_end - self.t_start


def _transient() -> tuple[type[BaseException], ...]:
    from pyvisa.errors import VisaIOError

    return (VisaIOError, OSError, EOFError, UnicodeDecodeError)


class ScpiTransport:
    """A pyvisa message-based resource with terminations, retries and a transaction trace.

    Parameters
    ----------
    resource : str
        VISA resource string.
    write_termination, read_termination : str
        Appended to / expected at the end of every line.
    timeout : float
        I/O timeout, s (wall time).
    prompt : str, optional
        A reply is complete when a line equal to ``prompt`` arrives; the lines before it are
        joined with ``\\n``.
    reply_prefix_bytes : int
        Characters stripped from the start of each reply.
    retries : int
        Extra attempts after a transient I/O error (0 = fail at once).
    backoff, backoff_max : float
        First retry delay and its cap, s; the delay doubles per attempt.
    rig : str
        Name carried by raised errors.
    """

    def __init__(self, resource: str, *, write_termination: str = "\n",
                 read_termination: str = "\n", timeout: float = 2.0, prompt: str | None = None,
                 reply_prefix_bytes: int = 0, encoding: str = "ascii", retries: int = 2,
                 backoff: float = 0.02, backoff_max: float = 1.0, rig: str = "",
                 resource_manager_: Any = None, trace_limit: int = 200_000) -> None:
        self.resource = resource
        self.write_termination, self.read_termination = write_termination, read_termination
        self.timeout, self.prompt, self.encoding = timeout, prompt, encoding
        self.reply_prefix_bytes = reply_prefix_bytes
        self.retries, self.backoff, self.backoff_max = retries, backoff, backoff_max
        self.rig = rig or resource
        self.trace: list[TraceEntry] = []
        self.trace_limit = trace_limit
        self.trace_dropped = 0  # entries trimmed off the front of ``trace`` (kept bounded)
        self._rm = resource_manager_
        self._res: Any = None
        self._lock = threading.RLock()
        self._errors = _transient()

    @classmethod
    def from_dialect(cls, resource: str, dialect: Any, **kw: Any) -> "ScpiTransport":
        io = dialect.io
        kw.setdefault("timeout", io.timeout_s)
        return cls(resource, write_termination=io.write_termination,
                   read_termination=io.read_termination, prompt=io.prompt,
                   reply_prefix_bytes=io.reply_prefix_bytes, encoding=io.encoding, **kw)

    # ------------------------------------------------------------------ lifecycle
    @property
    def raw(self) -> Any:
        """The open pyvisa resource (opens it on first access)."""
        if self._res is None:
            self.open()
        return self._res

    def open(self) -> "ScpiTransport":
        with self._lock:
            if self._res is None:
                rm = self._rm or resource_manager()
                self._res = rm.open_resource(
                    self.resource, read_termination=self.read_termination,
                    write_termination=self.write_termination,
                    timeout=int(self.timeout * 1000), encoding=self.encoding)
        return self

    def close(self) -> None:
        with self._lock:
            res, self._res = self._res, None
            if res is not None:
                try:
                    res.close()
                except Exception:  # noqa: BLE001 - closing a dead socket must not raise
                    log.debug("close of %s failed", self.resource, exc_info=True)

    def reset(self) -> None:
        """Drop the connection (discarding unread replies); the next call reopens it."""
        self.close()

    def __enter__(self) -> "ScpiTransport":
        return self.open()

    def __exit__(self, *exc: object) -> None:
        self.close()

    # ------------------------------------------------------------------ I/O
    def write(self, command: str, *, retry: bool = True) -> None:
        """Send one line."""
        self._run("write", command, None, retry)

    def query(self, command: str, *, timeout: float | None = None, retry: bool = True) -> str:
        """Send one line and return the reply (terminations and prefix stripped)."""
        return self._run("query", command, timeout, retry)  # type: ignore[return-value]

    def _read(self) -> str:
        res = self._res
        if self.prompt is None:
            reply = res.read()
        else:
            lines = []
            while True:
                line = res.read().strip()
                if line == self.prompt:
                    break
                if line:
                    lines.append(line)
            reply = "\n".join(lines)
        if self.reply_prefix_bytes:
            reply = reply[self.reply_prefix_bytes:]
        return reply.strip()

    def _once(self, kind: str, command: str, timeout: float | None) -> str | None:
        res = self.raw
        if timeout is not None:
            res.timeout = int(timeout * 1000)
        try:
            res.write(command)
            return self._read() if kind == "query" else None
        finally:
            if timeout is not None and self._res is not None:
                self._res.timeout = int(self.timeout * 1000)

    def _run(self, kind: str, command: str, timeout: float | None, retry: bool) -> str | None:
        attempts = 1 + (self.retries if retry else 0)
        delay = self.backoff
        with self._lock:
            for attempt in range(attempts):
                t0 = time.monotonic()
                try:
                    reply = self._once(kind, command, timeout)
                except (KeyboardInterrupt, SystemExit) as exc:
                    # a signal (SIGTERM -> RunInterrupted) between the write and the reply: the
                    # reply may still arrive and would answer the safe-state commands that follow
                    self._record(t0, kind, command, None, attempt, repr(exc))
                    self.reset()
                    raise
                except Exception as exc:
                    # pyvisa-py reports a failed (re)connect as a bare Exception("could not
                    # connect: ...") : an I/O failure like the others, not a programming error
                    if not isinstance(exc, self._errors) and type(exc) is not Exception:
                        raise
                    self._record(t0, kind, command, None, attempt, repr(exc))
                    self.reset()
                    if attempt + 1 >= attempts:
                        raise CommunicationError(
                            f"{self.rig}: {kind} {command!r} failed after {attempts} attempt(s): "
                            f"{exc}", rig=self.rig, command=command, function=kind,
                            status=type(exc).__name__) from exc
                    log.warning("%s: %s %r failed (%s); retry %d/%d in %.3f s", self.rig, kind,
                                command, exc, attempt + 1, attempts - 1, delay)
                    time.sleep(delay)
                    delay = min(2 * delay, self.backoff_max)
                    continue
                self._record(t0, kind, command, reply, attempt, None)
                return reply
        raise AssertionError("unreachable")

    def _record(self, t0: float, kind: str, command: str, reply: str | None, attempt: int,
                error: str | None) -> None:
        self.trace.append(TraceEntry(t0, time.monotonic(), kind, command, reply, attempt, error))
        if len(self.trace) > self.trace_limit:
            excess = len(self.trace) - self.trace_limit
            del self.trace[:excess]
            self.trace_dropped += excess
