"""The virtual lab's simulated operator: remounts reach the FMU models over loopback.

On a real rig a remount is done by a person after the prompt; in the virtual lab the model must
change its mounting rotation instead. ``inertest lab serve --fmu`` runs this tiny line server
(``mount <role> c11 c12 ... c33``, reply ``ok``) and writes its address into the bound rig file
as ``resources.virtual_operator``; the driver rig then forwards every mount to it.
"""

from __future__ import annotations

import socket
import socketserver
import threading
from typing import Callable

import numpy as np


class _Handler(socketserver.StreamRequestHandler):
    def handle(self) -> None:
        for raw in self.rfile:
            parts = raw.decode("ascii", "replace").split()
            if len(parts) == 11 and parts[0] == "mount":
                try:
                    C = np.array([float(x) for x in parts[2:]]).reshape(3, 3)
                    self.server.on_mount(parts[1], C)  # type: ignore[attr-defined]
                    self.wfile.write(b"ok\n")
                except ValueError:
                    self.wfile.write(b"error bad matrix\n")
            else:
                self.wfile.write(b"error expected: mount <role> c11 ... c33\n")


class _Server(socketserver.ThreadingTCPServer):
    daemon_threads = True
    allow_reuse_address = True


class OperatorServer:
    """Loopback endpoint calling ``on_mount(role, C_b_p)``."""

    def __init__(self, on_mount: Callable[[str, np.ndarray], None], port: int = 0) -> None:
        self._srv = _Server(("127.0.0.1", port), _Handler)
        self._srv.on_mount = on_mount  # type: ignore[attr-defined]
        self.port = self._srv.server_address[1]
        self._thread = threading.Thread(target=self._srv.serve_forever, name="sim-operator",
                                        daemon=True)

    @property
    def resource(self) -> str:
        return f"tcp://127.0.0.1:{self.port}"

    def start(self) -> "OperatorServer":
        self._thread.start()
        return self

    def close(self) -> None:
        self._srv.shutdown()
        self._srv.server_close()
        self._thread.join(timeout=2)


def remote_mount(resource: str) -> Callable[[str, np.ndarray], None]:
    """An ``on_mount`` for the driver rig that forwards to an :class:`OperatorServer`."""
    host, port = resource.removeprefix("tcp://").rsplit(":", 1)

    def mount(role: str, C_b_p: np.ndarray) -> None:
        line = "mount " + role + " " + " ".join(f"{x:.17g}" for x in np.ravel(C_b_p)) + "\n"
        with socket.create_connection((host, int(port)), timeout=5) as s:
            s.sendall(line.encode("ascii"))
            reply = s.makefile().readline().strip()
        if reply != "ok":
            from inertest_dsl.errors import CommunicationError

            raise CommunicationError(f"virtual operator at {resource}: {reply or 'no reply'}",
                                     rig="driver", command="mount")

    return mount
