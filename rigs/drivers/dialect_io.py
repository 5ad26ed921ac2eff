"""Verb-level I/O shared by the line-protocol drivers: templates out, parsed SI values back.

:class:`DialectClient` turns ``send("move_to", value=angle_rad, axis=1)`` into the dialect's
bytes (SI converted to the command's device unit), checks the acknowledgement, recognises
refusals (NAK replies, error queues) and raises the named errors:

- a reply that is neither the acknowledgement, a refusal, nor parseable → retried (idempotent
  verbs), then ``CommunicationError``;
- a refusal or an error-queue entry → ``InterlockError`` if it matches the dialect's
  ``errors.interlock`` pattern, else ``DeviceFault``.
"""

from __future__ import annotations

import logging
import re
from typing import Any

from inertest_dsl.errors import CommunicationError, DeviceFault, InterlockError
from rigs.dialects import DialectSpec
from rigs.dialects.units import from_si, to_si
from rigs.drivers.scpi import ScpiTransport

log = logging.getLogger(__name__)


class DialectClient:
    """A dialect bound to a transport. ``rig`` names the device in raised errors."""

    def __init__(self, transport: ScpiTransport, dialect: DialectSpec, *, rig: str = "",
                 defaults: dict[str, Any] | None = None) -> None:
        self.t, self.d = transport, dialect
        self.rig = rig or dialect.name
        self.defaults = dict(defaults or {})
        flags = re.IGNORECASE
        self._reply = {v: re.compile(c.reply, flags) for v, c in dialect.commands.items() if c.reply}
        ack = dialect.io.ack
        self._expect = {v: re.compile(c.expect if c.expect is not None else ack, flags)
                        for v, c in dialect.commands.items()
                        if (c.expect is not None or ack is not None) and not c.no_reply}
        e = dialect.errors
        self._nak = re.compile(e.nak, flags) if e.nak else None
        self._interlock = re.compile(e.interlock, flags) if e.interlock else None
        self._no_error = re.compile(e.no_error, flags)
        self._equery = re.compile(e.query.reply, flags) if e.query and e.query.reply else None
        self._always = dialect.io.check_errors == "always"
        self._lines: dict[tuple, list[str]] = {}

    def has(self, verb: str) -> bool:
        return verb in self.d.commands

    # ------------------------------------------------------------------ formatting
    def format(self, verb: str, value: float | None = None, **fields: Any) -> list[str]:
        if value is None:                         # value-free lines (queries) are cached
            key = (verb, *sorted(fields.items()))
            lines = self._lines.get(key)
            if lines is None:
                lines = self._lines[key] = self._format(verb, None, fields)
            return lines
        return self._format(verb, value, fields)

    def _format(self, verb: str, value: float | None, fields: dict[str, Any]) -> list[str]:
        cmd = self.d.command(verb)
        kw = {**self.defaults, **fields}
        if "mode" in kw and kw["mode"] in self.d.modes:
            kw["mode"] = self.d.modes[kw["mode"]]
        if value is not None:
            kw["value"] = from_si(value, cmd.unit)
        return [t.format(**kw) for t in cmd.sends]

    # ------------------------------------------------------------------ commands
    def send(self, verb: str, value: float | None = None, *, check: bool = True,
             **fields: Any) -> None:
        """Send a command verb (all its lines); check the acknowledgement and errors."""
        cmd = self.d.command(verb)
        expect = self._expect.get(verb)
        for line in self.format(verb, value, **fields):
            if expect is None:
                self.t.write(line, retry=cmd.idempotent)
                continue
            attempts = 1 + (self.t.retries if cmd.idempotent else 0)
            for attempt in range(attempts):
                reply = self.t.query(line, retry=cmd.idempotent, timeout=cmd.timeout_s)
                if expect.search(reply):
                    break
                if self._nak is not None and (m := self._nak.search(reply)):
                    self._refused(line, reply, m)
                self._garbage(line, reply, attempt, attempts)
        if check and self._always:
            self.check_errors(command=verb)

    def write_raw(self, verb: str, value: float | None = None, **fields: Any) -> None:
        """Send a verb's lines without reading anything back (e-stop); then drop the link."""
        try:
            for line in self.format(verb, value, **fields):
                self.t.write(line, retry=False)
        finally:
            self.t.reset()

    # ------------------------------------------------------------------ queries
    def ask(self, verb: str, *, timeout: float | None = None, **fields: Any) -> re.Match[str]:
        """Send a query verb and return the reply's regex match (``value`` group etc.)."""
        cmd = self.d.command(verb)
        rx = self._reply[verb]
        line = self.format(verb, **fields)[0]
        attempts = 1 + self.t.retries
        for attempt in range(attempts):
            reply = self.t.query(line, timeout=timeout if timeout is not None else cmd.timeout_s)
            m = rx.search(reply)
            if m is not None:
                return m
            if self._nak is not None and (n := self._nak.search(reply)):
                self._refused(line, reply, n)
            self._garbage(line, reply, attempt, attempts)
        raise AssertionError("unreachable")

    def ask_value(self, verb: str, **fields: Any) -> float:
        """A query verb's ``value`` in SI."""
        m = self.ask(verb, **fields)
        return to_si(float(m.group("value")), self.d.commands[verb].unit)

    def ask_text(self, verb: str, **fields: Any) -> str:
        return self.ask(verb, **fields).group("value").strip()

    # ------------------------------------------------------------------ errors
    def check_errors(self, command: str = "") -> None:
        """Drain the error queue; raise the first entry (interlock entries take precedence)."""
        q = self.d.errors.query
        if q is None or self._equery is None:
            return
        found: list[tuple[str, str]] = []
        for _ in range(self.d.errors.max_drain):
            reply = self.t.query(q.sends[0], timeout=q.timeout_s)
            m = self._equery.search(reply)
            if m is None:
                raise CommunicationError(f"{self.rig}: unparsable error-queue reply {reply!r}",
                                         rig=self.rig, command=command, function=q.sends[0],
                                         status="garbage")
            code, text = self._code_text(m)
            if self._no_error.search(code or text):
                break
            found.append((code, text))
            if not q.sends[0].upper().startswith(("SYST", ":SYST")):
                break          # a status word, not a queue: one read is the whole story
        if found:
            inter = [f for f in found if self._is_interlock(*f)]
            code, text = (inter or found)[0]
            self._raise(command, code, text, f"{code} {text}".strip())

    def _code_text(self, m: re.Match[str]) -> tuple[str, str]:
        g = m.groupdict()
        code = (g.get("code") or "").strip()
        text = (g.get("text") or "").strip() or self.d.errors.codes.get(code, "")
        return code, text

    def _is_interlock(self, code: str, text: str) -> bool:
        return bool(self._interlock and self._interlock.search(f"{code} {text}".strip()))

    def _raise(self, command: str, code: str, text: str, raw: str) -> None:
        cls = InterlockError if self._is_interlock(code, text) else DeviceFault
        raise cls(f"{self.rig}: {command}: device reports {raw!r}", rig=self.rig,
                  command=command, function="error", status=raw)

    def _refused(self, line: str, reply: str, m: re.Match[str]) -> None:
        if self.d.errors.query is not None:
            self.check_errors(command=line)
        code, text = self._code_text(m)
        self._raise(line, code, text or reply, reply)

    def _garbage(self, line: str, reply: str, attempt: int, attempts: int) -> None:
        self.t.reset()          # the stream may be out of step: reconnect before a resend
        if attempt + 1 >= attempts:
            raise CommunicationError(f"{self.rig}: {line!r}: unexpected reply {reply!r}",
                                     rig=self.rig, command=line, function="parse",
                                     status="garbage")
        log.warning("%s: %r: unexpected reply %r; retry %d/%d", self.rig, line, reply,
                    attempt + 1, attempts - 1)


def as_dialect(dialect: str | DialectSpec | dict) -> DialectSpec:
    """A :class:`DialectSpec` from a shipped name, an inline table or a spec."""
    from rigs.dialects import load_dialect, validate_dialect

    if isinstance(dialect, DialectSpec):
        return dialect
    if isinstance(dialect, dict):
        return validate_dialect(dialect)
    return load_dialect(dialect)


def bind(resource: str | ScpiTransport, dialect: str | DialectSpec | dict, *, rig: str = "",
         retries: int = 2, timeout: float | None = None,
         defaults: dict[str, Any] | None = None) -> DialectClient:
    """A :class:`DialectClient` on ``resource`` (a VISA string or an open transport)."""
    spec = as_dialect(dialect)
    if isinstance(resource, ScpiTransport):
        transport = resource
    else:
        kw: dict[str, Any] = {"retries": retries, "rig": rig}
        if timeout is not None:
            kw["timeout"] = timeout
        transport = ScpiTransport.from_dialect(resource, spec, **kw)
    return DialectClient(transport, spec, rig=rig or transport.rig, defaults=defaults)
