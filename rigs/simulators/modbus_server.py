"""Loopback Modbus TCP chamber controller built from a dialect's register map (pymodbus 3.16).

Uses the ``pymodbus.simulator`` API (``SimData``/``SimDevice`` with an async ``action``), not
the deprecated datastore: one register block covers the map; on every access the action
refreshes process values from the physics and intercepts writes (setpoint, run/stop
tokens). All servers of a :class:`AsyncLoopThread` share one asyncio loop in a daemon thread.
Fault hooks act in the action (delay, device error → exception 4) and in ``trace_packet``
(drop the connection, send garbage).
"""

from __future__ import annotations

import asyncio
import logging
import threading
from typing import Any

from pymodbus.constants import ExcCodes
from pymodbus.server import ModbusTcpServer
from pymodbus.simulator import DataType, SimData, SimDevice

from rigs.dialects import DialectSpec
from rigs.dialects.registers import address as reg_address
from rigs.dialects.registers import decode, encode
from rigs.simulators.faults import Faults
from rigs.simulators.physics import PhysicsHost

log = logging.getLogger(__name__)

#: register name -> physics readback refreshed on every access
_LIVE = {"pv": "air_temperature", "out_pv": "out_temperature", "active_sp": "active_setpoint"}


class AsyncLoopThread:
    """An asyncio loop running in a daemon thread; ``run(coro)`` waits for the result."""

    def __init__(self) -> None:
        self.loop = asyncio.new_event_loop()
        self._thread = threading.Thread(target=self.loop.run_forever, name="sim-asyncio", daemon=True)
        self._thread.start()

    def run(self, coro: Any, timeout: float = 5.0) -> Any:
        return asyncio.run_coroutine_threadsafe(coro, self.loop).result(timeout)

    def close(self) -> None:
        if self.loop.is_running():
            self.loop.call_soon_threadsafe(self.loop.stop)
            self._thread.join(timeout=2)
        if not self.loop.is_running() and not self.loop.is_closed():
            self.loop.close()


class ModbusSimServer:
    """One simulated Modbus chamber on ``127.0.0.1:port`` (``port=0``: a free port)."""

    def __init__(self, dialect: DialectSpec, host: PhysicsHost, faults: Faults, *,
                 loop: AsyncLoopThread, port: int = 0, device_id: int = 1, name: str = "") -> None:
        self.d, self.host, self.faults, self._loop = dialect, host, faults, loop
        self.device_id, self.name = device_id, name or dialect.name
        self.port, self._requested_port = 0, port
        self.regs = dialect.registers
        self._sp_range = (dialect.options.get("sp_min_degC", -100.0), dialect.options.get("sp_max_degC", 200.0))
        self._block: list[int] | None = None
        top = max(r.address + r.width for r in self.regs.values())
        self._simdata = [SimData(0, count=top + 2, datatype=DataType.REGISTERS)]
        self._server: ModbusTcpServer | None = None
        self._inits: list[tuple[str, float]] = []

    @property
    def resource(self) -> str:
        return f"modbus-tcp://127.0.0.1:{self.port}/{self.device_id}"

    def start(self) -> "ModbusSimServer":
        async def _start() -> int:
            dev = SimDevice(self.device_id, simdata=self._simdata, action=self._action)
            self._server = ModbusTcpServer(dev, address=("127.0.0.1", self._requested_port),
                                           trace_packet=self._trace_packet)
            await self._server.serve_forever(background=True)
            return self._server.transport.sockets[0].getsockname()[1]  # type: ignore[union-attr]
        self.port = self._loop.run(_start())
        self._init_registers()
        return self

    def close(self) -> None:
        if self._server is not None:
            srv, self._server = self._server, None
            try:
                self._loop.run(srv.shutdown())
            except Exception:  # noqa: BLE001
                log.debug("modbus shutdown failed", exc_info=True)

    # -------------------------------------------------------------- registers
    def _put(self, regs: list[int], name: str, value_si: float) -> None:
        spec = self.regs[name]
        a = spec.address
        regs[a:a + spec.width] = encode(spec, value_si)

    def _init_registers(self) -> None:
        self.host.sync()
        self._inits = [(n, float(v)) for n, v in self.d.options.get("verify", [])]
        for a in self.d.alarms:
            self._inits.append((a.reg, float(a.ok_values[0])))
        for name in ("sp_min", "sp_max"):
            if name in self.regs:
                self._inits.append((name, 273.15 + self._sp_range[name == "sp_max"]))
        if "setpoint" in self.regs:
            self._inits.append(("setpoint", self.host.read("setpoint")))

    def _refresh(self, regs: list[int]) -> None:
        for name, value in self._inits:
            self._put(regs, name, value)
        self._inits = []
        for name, quantity in _LIVE.items():
            if name in self.regs:
                self._put(regs, name, self.host.read(quantity))
        for a in self.d.alarms:
            if a.kind == "interlock":
                bad = next(v for v in range(1, 100) if v not in a.ok_values)
                self._put(regs, a.reg, float(bad if self.faults.interlock_tripped else a.ok_values[0]))

    def _write(self, address: int, values: list[int]) -> ExcCodes | None:
        for name, spec in self.regs.items():
            a = reg_address(spec)
            if not (address <= a and a + spec.width <= address + len(values)):
                continue
            words = values[a - address:a - address + spec.width]
            if name == "setpoint":
                value = decode(spec, words)
                lo, hi = self._sp_range
                if not lo <= value - 273.15 <= hi:
                    return ExcCodes.ILLEGAL_VALUE
                self.host.command("setpoint", value)
            for action, writes in self.d.actions.items():
                if (name, int(decode(spec, words))) in writes:
                    if action in ("run", "resume"):
                        self.host.command("run", 1)
                    elif action == "stop":
                        self.host.command("run", 0)
        return None

    async def _action(self, fc: int, start: int, address: int, count: int,
                      regs: list[int], set_values: list[int] | list[bool] | None) -> ExcCodes | None:
        f = self.faults
        if f.take("delay"):
            await asyncio.sleep(f.delay_s)
        if f.take_error() is not None:
            return ExcCodes.DEVICE_FAILURE
        self._refresh(regs)
        if set_values is not None:
            if self.faults.interlock_tripped and address == reg_address(self.regs["setpoint"]) \
                    and any(a.kind == "interlock" for a in self.d.alarms):
                return None
            return self._write(address, [int(v) for v in set_values])
        return None

    def _trace_packet(self, sending: bool, data: bytes) -> bytes:
        if not sending:
            return data
        if self.faults.take("drop"):
            server = self._server
            for conn in list(getattr(server, "active_connections", {}).values()):
                if conn.transport is not None:
                    conn.transport.abort()
            return b""
        if self.faults.take("garbage"):
            return self.faults.garbage_bytes
        return data
