"""Climatic chamber over an ASCII/SCPI line protocol (Espec, Thermotron, Watlow F4T SCPI).

``AsciiChamber`` implements ``ThermalChamber`` (K, K/s) through a dialect: setpoint, ramp
(when the dialect has ``set_ramp``, else ``CapabilityError``), process value, optional DUT
sensor, run/stop via verbs or mode words, alarms. Refusals (Espec ``NA:…``) and status
words (Thermotron ``SCOD?``, F4T ``:ERROR?``) become ``DeviceFault`` / ``InterlockError``.
"""

from __future__ import annotations

import logging
from typing import Any

from inertest_dsl.errors import CapabilityError, DeviceFault
from rigs.dialects import DialectSpec
from rigs.drivers.limits import check_demand
from rigs.drivers.base import LineDriver
from rigs.drivers.clock import make_clock
from rigs.drivers.dialect_io import bind
from rigs.drivers.scpi import ScpiTransport

log = logging.getLogger(__name__)


class AsciiChamber(LineDriver):
    """Parameters: ``resource`` (VISA string or transport), ``dialect`` (``"espec"``,
    ``"thermotron"``, ``"watlow-f4t-scpi"``, inline), ``loop`` (``{loop}`` field), envelope
    ``T_range`` (K) and ``ramp_max`` (K/s), ``clock``/``time_scale``, ``retries``, ``timeout``."""

    def __init__(self, resource: str | ScpiTransport, dialect: str | DialectSpec | dict = "espec",
                 *, loop: int = 1, clock: Any = None, time_scale: float = 1.0, rig: str = "",
                 retries: int = 2, timeout: float | None = None,
                 T_range: tuple[float, float] | None = None, ramp_max: float | None = None) -> None:
        self.io = bind(resource, dialect, rig=rig, retries=retries, timeout=timeout,
                       defaults={"loop": loop})
        self.dialect, self.transport, self.rig = self.io.d, self.io.t, self.io.rig
        self.clock = make_clock(clock, time_scale)
        self.T_range, self.ramp_max = T_range, ramp_max

    # ------------------------------------------------------------------ ThermalChamber
    def set_temperature(self, setpoint: float, ramp: float | None = None) -> None:
        """Move the setpoint to ``setpoint`` K at ``ramp`` K/s (non-blocking)."""
        check_demand(self.rig, setpoint, ramp, self.T_range, self.ramp_max)
        if ramp is not None:
            if not self.io.has("set_ramp"):
                raise CapabilityError(f"{self.rig}: dialect {self.dialect.name!r} cannot ramp",
                                      rig=self.rig, command="set_temperature", status="ramp")
            self.io.send("set_ramp", value=abs(ramp))
        elif self.io.has("ramp_off"):
            self.io.send("ramp_off")
        self.io.send("set_temperature", value=setpoint)

    def air_temperature(self) -> float:
        return self.io.ask_value("read_temperature")

    def out_temperature(self) -> float | None:
        if not self.io.has("read_out_temperature"):
            return None
        return self.io.ask_value("read_out_temperature")

    def setpoint(self) -> float:
        if self.io.has("read_setpoint"):
            return self.io.ask_value("read_setpoint")
        m = self.io.ask("read_temperature")
        from rigs.dialects.units import to_si

        return to_si(float(m.group("setpoint")), self.dialect.commands["read_temperature"].unit)

    def _verb_or_mode(self, verb: str, modes: tuple[str, ...]) -> bool:
        if self.io.has(verb):
            self.io.send(verb)
            return True
        for mode in modes:
            if mode in self.dialect.modes and self.io.has("set_mode"):
                self.io.send("set_mode", mode=mode)
                return True
        return False

    def run(self) -> None:
        self._verb_or_mode("run", ("run", "constant"))

    def stop(self) -> None:
        self._verb_or_mode("stop", ("standby", "off"))

    def hold(self) -> None:
        self._verb_or_mode("hold", ())

    def safe_state(self) -> list[str]:
        """Control off; never raises (any exception, pyvisa-py's bare ones included): returns
        the failure, empty when the chamber is off."""
        try:
            self.stop()
        except Exception as exc:  # noqa: BLE001 - the rig goes on with the other devices
            log.warning("%s: safe_state failed: %s", self.rig, exc)
            return [f"control off: {type(exc).__name__}: {exc}"]
        return []

    def alarms(self) -> list[str]:
        if not self.io.has("alarms"):
            return []
        m = self.io.ask("alarms")
        n = int(m.group("value"))
        return [f"{n} alarm(s): {m.groupdict().get('codes') or ''}".strip()] if n else []

    def check_alarms(self) -> None:
        if active := self.alarms():
            raise DeviceFault(f"{self.rig}: {active[0]}", rig=self.rig, command="alarms",
                              function="alarms", status=active[0])
