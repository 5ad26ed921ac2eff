"""Loopback TCP server for line protocols (SCPI, Acutrol, Aerosmith, Espec, Thermotron).

The server is generated from the dialect: every command template becomes a regex
(:func:`rigs.dialects.template_regex`), an incoming line is matched to its verb and handed
to a device model; replies are framed the way the dialect says the unit frames them (reply
prefix, terminator, prompt). Binds 127.0.0.1 only; port 0 picks a free port
(``server.port`` reports it). Fault hooks: ``server.faults`` (see ``faults.py``).
"""

from __future__ import annotations

import logging
import re
import socket
import socketserver
import threading
import time
from rigs.dialects import DialectSpec, template_regex
from rigs.simulators.devices import LineDevice, SimError
from rigs.simulators.faults import Faults

log = logging.getLogger(__name__)

_SPLIT = re.compile(rb"[\r\n]+")
_QUICKACK = getattr(socket, "TCP_QUICKACK", None)  # Linux


def _literal(pattern: str | None) -> str:
    """The plain text a simple ack regex (``^OK$``, ``^OK:``) stands for."""
    if not pattern:
        return ""
    return re.sub(r"\\(.)", r"\1", pattern.strip("^$"))


class _Handler(socketserver.BaseRequestHandler):
    server: "_TcpServer"

    def handle(self) -> None:
        sim: LineServer = self.server.sim
        sock: socket.socket = self.request
        sock.setsockopt(socket.IPPROTO_TCP, socket.TCP_NODELAY, 1)
        sim._conns.add(sock)
        buf = b""
        try:
            while not sim._closing:
                try:
                    chunk = sock.recv(65536)
                except OSError:
                    return
                if not chunk:
                    return
                if _QUICKACK is not None:  # ack at once: a client's Nagle-held next line
                    try:                   # (write, then query) must not wait for our
                        sock.setsockopt(socket.IPPROTO_TCP, _QUICKACK, 1)  # delayed ack
                    except OSError:
                        pass
                buf += chunk
                *lines, buf = _SPLIT.split(buf)
                for raw in lines:
                    try:
                        if raw.strip() and not sim._serve_line(sock, raw.decode(sim.encoding, "replace")):
                            return
                    except OSError:          # client vanished (pyvisa closes abruptly)
                        return
        finally:
            sim._conns.discard(sock)
            try:
                sock.close()
            except OSError:
                pass


class _TcpServer(socketserver.ThreadingTCPServer):
    daemon_threads = True
    allow_reuse_address = True
    sim: "LineServer"


class LineServer:
    """One simulated line-protocol instrument on ``127.0.0.1:port``."""

    def __init__(self, dialect: DialectSpec, device: LineDevice, *, port: int = 0,
                 faults: Faults | None = None, name: str = "") -> None:
        self.d, self.device = dialect, device
        self.faults = faults or device.faults
        self.name = name or dialect.name
        self.encoding = dialect.io.encoding
        self._conns: set[socket.socket] = set()
        self._closing = False
        self._routes: list[tuple[re.Pattern[str], str, bool]] = []
        for verb, cmd in dialect.commands.items():
            for tpl in cmd.sends:
                self._routes.append((template_regex(tpl), verb, cmd.reply is not None))
        if dialect.errors.query is not None:
            self._routes.insert(0, (template_regex(dialect.errors.query.sends[0]), "__errors__", True))
        self._srv = _TcpServer(("127.0.0.1", port), _Handler)
        self._srv.sim = self
        self.port: int = self._srv.server_address[1]
        self._thread = threading.Thread(target=self._srv.serve_forever, kwargs={"poll_interval": 0.05},
                                        name=f"sim-{self.name}", daemon=True)

    @property
    def resource(self) -> str:
        return f"TCPIP::127.0.0.1::{self.port}::SOCKET"

    def start(self) -> "LineServer":
        self._thread.start()
        return self

    def close(self) -> None:
        self._closing = True
        self._srv.shutdown()
        self._srv.server_close()
        for s in list(self._conns):
            try:
                s.shutdown(socket.SHUT_RDWR)
                s.close()
            except OSError:
                pass
        self._thread.join(timeout=2)

    # -------------------------------------------------------------- protocol
    def _frame(self, text: str) -> bytes:
        io = self.d.io
        if io.prompt is not None:
            body = f"{text}\r\n{io.prompt}\r\n" if text else f"\r\n{io.prompt}\r\n"
        else:
            body = text + io.read_termination
        prefix = b"\x00" * io.reply_prefix_bytes
        return prefix + body.encode(self.encoding)

    def _send(self, sock: socket.socket, text: str) -> None:
        sock.sendall(self._frame(text))

    def _serve_line(self, sock: socket.socket, line: str) -> bool:
        """Answer one request line; ``False`` closes the connection."""
        f = self.faults
        if f.take("drop"):
            return False
        if f.take("delay"):
            time.sleep(f.delay_s)
        line = line.strip()
        route = next(((rx, verb, q) for rx, verb, q in self._routes if rx.match(line)), None)
        try:
            if route is None:
                raise SimError("command", None)
            rx, verb, is_query = route
            args = {k: v for k, v in rx.match(line).groupdict().items() if v is not None}  # type: ignore[union-attr]
            fields = self.device.handle(verb, args, is_query) or {}
        except SimError as err:
            code, text = self.device.push_error(err.kind, err.text)
            if self.d.errors.sim_nak is not None:
                self._reply(sock, self.d.errors.sim_nak.format(code=code, text=text))
            return True
        except Exception:  # noqa: BLE001 - a simulator bug must not kill the connection
            log.exception("%s: error serving %r", self.name, line)
            self.device.push_error("fault", "simulator exception")
            return True
        cmd = self.d.errors.query if verb == "__errors__" else self.d.commands[verb]
        if cmd.reply is not None:
            self._reply(sock, (cmd.sim_reply or "{value}").format(**{**args, **fields}))
        elif not cmd.no_reply and (cmd.expect is not None or self.d.io.ack is not None):
            text = cmd.sim_reply.format(**{**args, **fields}) if cmd.sim_reply else \
                _literal(cmd.expect if cmd.expect is not None else self.d.io.ack)
            self._reply(sock, text)
        return True

    def _reply(self, sock: socket.socket, text: str) -> None:
        if self.faults.take("garbage"):
            sock.sendall(self.faults.garbage_bytes + self.d.io.read_termination.encode())
            return
        self._send(sock, text)

    def __repr__(self) -> str:
        return f"LineServer({self.name!r}, {self.resource})"
