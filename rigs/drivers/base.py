"""What every message-based driver shares: the transport's lifecycle and the identity query."""

from __future__ import annotations

from typing import Any


class LineDriver:
    """Mixin for drivers with ``self.transport`` (a ScpiTransport) and ``self.io``."""

    transport: Any
    io: Any

    def connect(self):
        self.transport.open()
        return self

    def close(self) -> None:
        self.transport.close()

    def __enter__(self):
        return self.connect()

    def __exit__(self, *exc: object) -> None:
        self.close()

    def identify(self) -> dict[str, str]:
        """``*IDN?``-style identity: vendor, model, serial, firmware."""
        parts = [p.strip() for p in self.io.ask_text("identify").split(",")] + [""] * 4
        return dict(zip(("vendor", "model", "serial", "firmware"), parts[:4]))
