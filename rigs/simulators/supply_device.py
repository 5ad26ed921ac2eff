"""Programmable DC supply behind a SCPI dialect (Keysight E36xx-style): outputs, protection, load.

Each output keeps what a real one keeps: voltage and current settings, OVP level and state,
output on/off, polarity relay, a tripped flag. The operating point into the load is solved per
output (constant voltage until the current limit, then constant current): a resistive load of
``load_ohm`` (the DUT, default 100 Ω) or ``coil_ohm`` (a coil pair, default 0.5 Ω) from the rig
file's ``sim`` table. The signed output (V, I) goes to the physics as ``output_<n>`` commands;
``MEAS:VOLT?`` / ``MEAS:CURR?`` read ``voltage_<n>`` / ``current_<n>`` back from it, so an FMU
behind the lab (the power_supply or helmholtz model) is what is measured.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

from rigs.dialects import DialectSpec
from rigs.simulators.devices import LineDevice, SimError
from rigs.simulators.faults import Faults
from rigs.simulators.physics import PhysicsHost


@dataclass
class _Output:
    volts: float = 0.0
    amps: float = 0.0
    ovp: float = 1e9
    ovp_on: bool = False
    on: bool = False
    reverse: bool = False
    tripped: bool = False


class SupplyPhysics:
    """Default physics: the ideal output of each channel is what is measured."""

    def __init__(self) -> None:
        self.out: dict[int, tuple[float, float]] = {}

    def advance(self, dt: float) -> None: ...

    def command(self, name: str, value: Any) -> None:
        if not name.startswith("output_"):
            raise KeyError(name)
        self.out[int(name[7:])] = (float(value[0]), float(value[1]))

    def read(self, name: str) -> float:
        what, _, n = name.rpartition("_")
        v, i = self.out.get(int(n), (0.0, 0.0))
        return {"voltage": v, "current": i}[what]


class SupplyDevice(LineDevice):
    """The supply's outputs: settings, protection and the operating point into the load."""

    def __init__(self, dialect: DialectSpec, host: PhysicsHost, faults: Faults,
                 load_ohm: float = 100.0) -> None:
        super().__init__(dialect, host, faults)
        n = int(dialect.options.get("outputs", 1))
        self.i_max = float(dialect.options.get("i_max", 25.0))
        self.outputs = {k: _Output(amps=self.i_max) for k in range(1, n + 1)}  # power-on limit
        self.sel = 1
        self.load_ohm = float(load_ohm)

    @property
    def o(self) -> _Output:
        return self.outputs[self.sel]

    def _apply(self, n: int | None = None) -> None:
        n = self.sel if n is None else n
        o = self.outputs[n]
        if not o.on or o.tripped:
            v = i = 0.0
        else:
            i = o.volts / self.load_ohm
            v = o.volts
            if i > o.amps:                      # constant current at the limit
                i, v = o.amps, o.amps * self.load_ohm
            if o.ovp_on and v > o.ovp + 1e-9:   # protection trips: output off
                o.tripped, o.on, v, i = True, False, 0.0, 0.0
            if o.reverse:
                v, i = -v, -i
        self.host.command(f"output_{n}", (v, i))

    def do_reset(self, a: dict) -> None:
        for n in self.outputs:
            self.outputs[n] = _Output(amps=self.i_max)
            self._apply(n)

    def do_clear(self, a: dict) -> None:
        self.errors.clear()

    def do_select(self, a: dict) -> None:
        n = int(float(a["n"]))
        if n not in self.outputs:
            raise SimError("range", f"no output {n}")
        self.sel = n

    def do_set_voltage(self, a: dict) -> None:
        v = self.si("set_voltage", a)
        if not 0.0 <= v <= float(self.d.options.get("v_max", 30.0)):
            raise SimError("range")
        self.o.volts = v
        self._apply()

    def do_set_current(self, a: dict) -> None:
        i = self.si("set_current", a)
        if not 0.0 <= i <= self.i_max:
            raise SimError("range")
        self.o.amps = i
        self._apply()

    def do_set_ovp(self, a: dict) -> None:
        self.o.ovp = self.si("set_ovp", a)
        self._apply()

    def do_ovp_on(self, a: dict) -> None:
        self.o.ovp_on = True
        self._apply()

    def do_output_on(self, a: dict) -> None:
        if self.o.tripped:
            raise SimError("mode", "protection tripped: clear it first")
        self.o.on = True
        self._apply()

    def do_output_off(self, a: dict) -> None:
        self.o.on = False
        self._apply()

    def do_polarity(self, a: dict) -> None:
        if self.o.on:                           # the relay never switches under current
            raise SimError("mode", "output on: switch it off before reversing")
        self.o.reverse = self.mode_name(a["mode"]) == "reverse"
        self._apply()

    def do_clear_protection(self, a: dict) -> None:
        self.o.tripped = False
        self._apply()

    def do_ovp_tripped(self, a: dict) -> dict:
        return {"value": int(self.o.tripped)}

    def do_read_voltage(self, a: dict) -> dict:
        return {"value": self.dev("read_voltage", abs(self.host.read(f"voltage_{self.sel}")))}

    def do_read_current(self, a: dict) -> dict:
        return {"value": self.dev("read_current", abs(self.host.read(f"current_{self.sel}")))}
