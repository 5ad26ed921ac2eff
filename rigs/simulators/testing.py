"""Helpers for tests against the simulators: is a lab really gone?"""

from __future__ import annotations

import re
import socket


def resource_port(resource: str) -> tuple[str, int]:
    """``(transport, port)`` of a simulator resource string (tcp or udp)."""
    m = re.search(r"::(\d+)::SOCKET$", resource)
    if m:
        return "tcp", int(m.group(1))
    m = re.match(r"(modbus-tcp|udp)://[^:/]+:(\d+)", resource)
    if m:
        return ("udp" if m.group(1) == "udp" else "tcp"), int(m.group(2))
    raise ValueError(f"not a simulator resource: {resource}")


def port_is_closed(resource: str) -> bool:
    """``True`` if nothing listens on the resource's 127.0.0.1 port any more."""
    kind, port = resource_port(resource)
    if kind == "udp":
        s = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
        try:
            s.bind(("127.0.0.1", port))
            return True
        except OSError:
            return False
        finally:
            s.close()
    try:
        with socket.create_connection(("127.0.0.1", port), timeout=0.5):
            return False
    except OSError:
        return True
