"""Climatic chamber over Modbus TCP or RTU (Watlow F4 / F4T, CSZ EZT-570i, inline maps).

``ModbusChamber`` implements ``ThermalChamber`` (K, K/s) from a dialect's register map:
int16/uint16 with implied decimals or 32-bit values in either word order. Addresses:

- ``modbus-tcp://host:port/device_id`` (TCP, MBAP framing);
- ``modbus-rtu:///dev/ttyUSB0?baudrate=9600&parity=E&stopbits=1&device_id=1`` (serial RTU);
- a mapping ``{host, port, device_id}`` or ``{serial_port, baudrate, parity, stopbits, device_id}``.

Transport errors are retried (reconnect, exponential backoff) and then raise
``CommunicationError``; Modbus exception responses raise ``DeviceFault`` (code kept in
``status``); active alarms raise ``DeviceFault`` / ``InterlockError`` per the dialect.
pymodbus' own retries are off: a retried write repeats a command, so we decide.
"""

from __future__ import annotations

import logging
import time
from typing import Any
from urllib.parse import parse_qs, urlparse

from inertest_dsl.errors import CapabilityError, CommunicationError, ConfigError, DeviceFault, InterlockError
from rigs.dialects import DialectSpec
from rigs.dialects.registers import address as reg_address
from rigs.dialects.registers import decode, encode
from rigs.drivers.limits import check_demand
from rigs.drivers.clock import make_clock
from rigs.drivers.dialect_io import as_dialect
from rigs.drivers.scpi import TraceEntry

log = logging.getLogger(__name__)


def parse_address(address: str | dict[str, Any]) -> dict[str, Any]:
    """``modbus-tcp://…`` / ``modbus-rtu://…`` / mapping -> connection parameters."""
    if isinstance(address, dict):
        return dict(address)
    u = urlparse(address)
    q = {k: v[-1] for k, v in parse_qs(u.query).items()}
    path = u.path.strip("/")
    if u.scheme == "modbus-tcp":
        return {"host": u.hostname, "port": u.port or 502,
                "device_id": int(path or q.get("device_id", 1))}
    if u.scheme == "modbus-rtu":
        return {"serial_port": u.path or q.get("port"), "baudrate": int(q.get("baudrate", 9600)),
                "parity": q.get("parity", "N"), "stopbits": int(q.get("stopbits", 1)),
                "device_id": int(q.get("device_id", 1))}
    raise ConfigError(f"{address}: driver.address: expected modbus-tcp:// or modbus-rtu://")


class ModbusChamber:
    """A chamber control loop behind a Modbus register map.

    Parameters
    ----------
    address : str or dict
        See the module docstring.
    dialect : str, dict or DialectSpec
        ``"watlow-f4"``, ``"watlow-f4t"``, ``"csz"`` or an inline map.
    loop : int
        Control loop (register address += ``loop_stride·(loop−1)``).
    T_range : (float, float), optional
        Envelope, K; setpoints outside raise ``CapabilityError`` before anything is sent.
    ramp_max : float, optional
        Largest ramp, K/s.
    """

    def __init__(self, address: str | dict[str, Any], dialect: str | DialectSpec | dict = "watlow-f4t",
                 *, loop: int = 1, clock: Any = None, time_scale: float = 1.0, rig: str = "",
                 retries: int = 2, timeout: float | None = None, backoff: float = 0.02,
                 T_range: tuple[float, float] | None = None, ramp_max: float | None = None,
                 verify: bool = True) -> None:
        self.dialect = as_dialect(dialect)
        self.params = parse_address(address)
        self.rig = rig or (address if isinstance(address, str) else self.dialect.name)
        self.loop, self.retries, self.backoff = loop, retries, backoff
        self.timeout = timeout if timeout is not None else self.dialect.io.timeout_s
        self.clock = make_clock(clock, time_scale)
        self.T_range, self.ramp_max, self._verify = T_range, ramp_max, verify
        self.device_id = int(self.params.get("device_id", 1))
        self.trace: list[TraceEntry] = []
        self._client: Any = None

    # ------------------------------------------------------------------ lifecycle
    def _make_client(self) -> Any:
        from pymodbus.client import ModbusSerialClient, ModbusTcpClient

        p = self.params
        if "serial_port" in p:
            return ModbusSerialClient(p["serial_port"], baudrate=p.get("baudrate", 9600),
                                      parity=p.get("parity", "N"), stopbits=p.get("stopbits", 1),
                                      timeout=self.timeout, retries=0)
        return ModbusTcpClient(p["host"], port=int(p.get("port", 502)), timeout=self.timeout,
                               retries=0, reconnect_delay=0)

    def connect(self) -> "ModbusChamber":
        if self._client is None:
            self._client = self._make_client()
        if not self._client.connect():
            self.close()
            raise CommunicationError(f"{self.rig}: cannot connect", rig=self.rig,
                                     command="connect", function="connect", status="refused")
        if self._verify:
            for name, want in self.dialect.options.get("verify", []):
                got = self.read(name)
                if int(got) != int(want):
                    raise ConfigError(f"{self.rig}: register {name} reads {got:g}, dialect "
                                      f"{self.dialect.name!r} assumes {want}")
        return self

    def close(self) -> None:
        client, self._client = self._client, None
        if client is not None:
            client.close()

    def __enter__(self) -> "ModbusChamber":
        return self.connect()

    def __exit__(self, *exc: object) -> None:
        self.close()

    # ------------------------------------------------------------------ registers
    def _call(self, what: str, fn_name: str, *args: Any, retry: bool = True, **kw: Any) -> Any:
        from pymodbus.exceptions import ModbusException

        attempts = 1 + (self.retries if retry else 0)
        delay = self.backoff
        for attempt in range(attempts):
            t0 = time.monotonic()
            try:
                if self._client is None or not self._client.connected:
                    self.connect() if self._client is None else self._client.connect()
                rr = getattr(self._client, fn_name)(*args, device_id=self.device_id, **kw)
            except (ModbusException, OSError, ConnectionError, AttributeError) as exc:
                self.trace.append(TraceEntry(t0, time.monotonic(), fn_name, what, None, attempt, repr(exc)))
                if self._client is not None:
                    self._client.close()
                if attempt + 1 >= attempts:
                    raise CommunicationError(f"{self.rig}: {what} failed after {attempts} attempt(s): {exc}",
                                             rig=self.rig, command=what, function=fn_name,
                                             status=type(exc).__name__) from exc
                log.warning("%s: %s failed (%s); retry %d/%d", self.rig, what, exc, attempt + 1, attempts - 1)
                time.sleep(delay)
                delay = min(2 * delay, 1.0)
                continue
            self.trace.append(TraceEntry(t0, time.monotonic(), fn_name, what, repr(rr), attempt, None))
            if rr.isError():
                code = getattr(rr, "exception_code", "?")
                raise DeviceFault(f"{self.rig}: {what}: Modbus exception {code}", rig=self.rig,
                                  command=what, function=fn_name, status=f"exception {code}")
            return rr
        raise AssertionError("unreachable")

    def read(self, name: str) -> float:
        """Register ``name`` in SI."""
        spec = self.dialect.registers[name]
        a = reg_address(spec, self.loop)
        fn = "read_holding_registers" if spec.read == "holding" else "read_input_registers"
        rr = self._call(f"read {name}@{a}", fn, a, count=spec.width)
        return decode(spec, rr.registers)

    def write(self, name: str, value_si: float) -> None:
        spec = self.dialect.registers[name]
        if spec.write is None:
            raise ConfigError(f"{self.dialect.name}: registers.{name}: not writable")
        self.write_words(name, encode(spec, value_si))

    def write_words(self, name: str, words: list[int]) -> None:
        """Write raw register words to register ``name``."""
        spec = self.dialect.registers[name]
        a = reg_address(spec, self.loop)
        if spec.write == "single" and len(words) == 1:
            self._call(f"write {name}@{a}", "write_register", a, words[0])
        else:
            self._call(f"write {name}@{a}", "write_registers", a, words)

    def action(self, name: str) -> bool:
        """Perform a register action (``run``, ``stop``, ``hold``); ``False`` if undefined."""
        writes = self.dialect.actions.get(name)
        for reg, value in writes or []:
            self.write_words(reg, [value & 0xFFFF])
        return writes is not None

    # ------------------------------------------------------------------ ThermalChamber
    def set_temperature(self, setpoint: float, ramp: float | None = None) -> None:
        """Write the setpoint (K); non-blocking. ``ramp`` (K/s) needs a ramp register."""
        check_demand(self.rig, setpoint, ramp, self.T_range, self.ramp_max)
        if ramp is not None:
            if "ramp_rate" not in self.dialect.registers:
                raise CapabilityError(f"{self.rig}: dialect {self.dialect.name!r} has no ramp register",
                                      rig=self.rig, command="set_temperature", status="ramp")
            self.write("ramp_rate", abs(ramp))
        self.write("setpoint", setpoint)
        self.check_alarms()

    def air_temperature(self) -> float:
        return self.read("pv")

    def out_temperature(self) -> float | None:
        return self.read("out_pv") if "out_pv" in self.dialect.registers else None

    def setpoint(self) -> float:
        return self.read("active_sp" if "active_sp" in self.dialect.registers else "setpoint")

    def run(self) -> None:
        self.action("run")
        self.check_alarms()

    def stop(self) -> None:
        self.action("hold") or self.action("stop")

    def safe_state(self) -> list[str]:
        """Control off; never raises (any exception, pyvisa-py's bare ones included): returns
        the failure, empty when the chamber is off."""
        try:
            self.action("stop")
        except Exception as exc:  # noqa: BLE001 - the rig goes on with the other devices
            log.warning("%s: safe_state failed: %s", self.rig, exc)
            return [f"control off: {type(exc).__name__}: {exc}"]
        return []

    def alarms(self) -> list[tuple[str, str]]:
        """Active alarms as ``(kind, text)``."""
        out = []
        for a in self.dialect.alarms:
            if int(self.read(a.reg)) not in a.ok_values:
                out.append((a.kind, a.text or a.reg))
        return out

    def check_alarms(self) -> None:
        active = self.alarms()
        for kind, text in sorted(active, key=lambda x: x[0] != "interlock"):
            cls = InterlockError if kind == "interlock" else DeviceFault
            raise cls(f"{self.rig}: {text}", rig=self.rig, command="alarms", function="alarms",
                      status=text)
