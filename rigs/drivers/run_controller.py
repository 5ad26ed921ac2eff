"""What the vibration and the acoustic controllers share: one test at a time, stopped by
``abort``, polled by ``status`` (``IDLE``, ``RUN``, ``DONE`` or ``ALARM``)."""

from __future__ import annotations

from inertest_dsl.errors import DeviceFault
from rigs.drivers.base import LineDriver


class RunAbortController(LineDriver):
    """Abort, status, alarm polling and safe state of a run/abort test controller.

    Subclasses set ``dialect``, ``io``, ``rig`` and ``active`` (the running test, or None) and name, for
    messages, what ``abort`` turns off (``OUTPUT``) and what a controller alarm means
    (``ALARM_CAUSE``).
    """

    OUTPUT = "drive"
    ALARM_CAUSE = "a limit"
    active: str | None = None

    def enable(self) -> None:
        """The dialect's startup sequence (clear, output off)."""
        for verb in self.dialect.sequences.get("startup", []):
            self.io.send(verb)

    def __exit__(self, *exc: object) -> None:
        try:
            self.safe_state()
        finally:
            self.close()

    def _abort_raise(self, what: str, why: str) -> None:
        try:
            self.off()
        finally:
            raise DeviceFault(f"{self.rig}: {what}: {why}; {self.OUTPUT} off", rig=self.rig,
                              command=what, function="status", status="alarm")

    def off(self) -> None:
        """Output off (``abort``)."""
        self.active = None
        self.io.send("abort", check=False)

    def status(self) -> str:
        """``IDLE``, ``RUN``, ``DONE`` or ``ALARM``."""
        return self.io.ask_text("status").upper()

    def level_reached(self) -> bool:
        return self.io.ask_text("level_reached") == "1"

    def check_alarms(self) -> None:
        """For the rig's safety monitor: a controller alarm (limit abort) is a ``DeviceFault``."""
        if self.status() == "ALARM":
            self.active = None
            raise DeviceFault(f"{self.rig}: the controller reports ALARM ({self.ALARM_CAUSE} "
                              f"aborted the {self.OUTPUT})", rig=self.rig, command="monitor",
                              function="status", status="alarm")

    def safe_state(self) -> list[str]:
        """Output off, then confirm the controller is not running; never raises."""
        failures: list[str] = []
        try:
            self.off()
        except Exception as e:  # noqa: BLE001 - report, the rig goes on with other devices
            failures.append(f"abort: {type(e).__name__}: {e}")
        try:
            if self.status() == "RUN":
                failures.append("abort: the controller still reports RUN")
        except Exception as e:  # noqa: BLE001
            failures.append(f"status: {type(e).__name__}: {e}")
        return failures


__all__ = ["RunAbortController"]
