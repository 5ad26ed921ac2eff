"""Programmable DC supplies through a SCPI dialect (Keysight E36xx-style): the DUT's supply
voltage and the Helmholtz coils' currents.

Both drivers implement the ``Exciter`` protocol and share :class:`ScpiSupplyBase`: outputs
addressed with the dialect's ``select``, protection set at enable (OVP from the envelope, the
current limit), every demand checked against the envelope **before** anything is sent, a
readback (``MEAS:VOLT?`` / ``MEAS:CURR?``) after every change that must agree with the
setpoint, and output off as the safe state (the DUT supply: its declared nominal level, if any).

* :class:`ScpiDutSupply`: ``excite("voltage", {"voltage": V})`` in constant voltage with the
  envelope's current as the limit.
* :class:`ScpiCoilSupply`: ``excite("field", {"field": B, "axis": (x, y, z)})`` holds the field
  fixed in **body** axes: the pair currents I_k = (C_b^l B^b)_k / K_k with the rig file's coil
  constants K_k (``parameters.par_coil_constant_k``, T/A), re-solved by the rig after every move
  (:meth:`ScpiCoilSupply.follow`). Each pair runs in constant current at a compliance voltage;
  a negative current goes through the output's polarity relay (output off while it switches).
"""

from __future__ import annotations

import math
from typing import Any, Mapping, Sequence

import numpy as np

from inertest_dsl.errors import CapabilityError, ConfigError, DeviceFault
from rigs.drivers.base import LineDriver
from rigs.drivers.clock import make_clock
from rigs.drivers.dialect_io import bind


class ScpiSupplyBase(LineDriver):
    """Outputs of one SCPI supply; subclasses say what a demand means."""

    kinds: tuple[str, ...] = ()

    def __init__(self, resource: Any, dialect: Any = "keysight-e36xx", *,
                 outputs: Sequence[int] = (1,), clock: Any = None, time_scale: float = 1.0,
                 rig: str = "", retries: int = 2, timeout: float | None = None) -> None:
        self.io = bind(resource, dialect, rig=rig, retries=retries, timeout=timeout)
        self.dialect, self.transport, self.rig = self.io.d, self.io.t, self.io.rig
        self.outputs = [int(n) for n in outputs]
        self.clock = make_clock(clock, time_scale)
        opt = self.dialect.options
        self.tol_rel = float(opt.get("readback_tol_rel", 2e-3))
        self.tol_abs = float(opt.get("readback_tol_abs", 0.01))
        self.settle_s = float(opt.get("settle_s", 0.5))
        self.readbacks: list[dict[str, Any]] = []   # every readback, for the run record
        self.active = False
        self._selected: int | None = None
        self._on: dict[int, bool] = {n: False for n in self.outputs}

    # ------------------------------------------------------------------ lifecycle
    def enable(self) -> None:
        """Startup sequence, then every output off with its protection set."""
        for verb in self.dialect.sequences.get("startup", []):
            self.io.send(verb)
        for n in self.outputs:
            self._protect(n)
            self._output(n, False)

    def _protect(self, n: int) -> None:
        raise NotImplementedError

    def _select(self, n: int) -> None:
        if self.io.has("select") and self._selected != n:
            self.io.send("select", n=n)
        self._selected = n

    def _output(self, n: int, on: bool) -> None:
        self._select(n)
        self.io.send("output_on" if on else "output_off")
        self._on[n] = on

    def _readback(self, n: int, what: str, want: float | None) -> float:
        """Measure ``what`` (``voltage``/``current``) of output ``n``; check it against ``want``."""
        self._select(n)
        value = self.io.ask_value(f"read_{what}")
        entry = {"t": self.clock.now(), "output": n, "quantity": what, "setpoint": want,
                 "readback": value}
        self.readbacks.append(entry)
        if want is not None and abs(value - want) > self.tol_rel * abs(want) + self.tol_abs:
            unit = "V" if what == "voltage" else "A"
            raise DeviceFault(f"{self.rig}: output {n} {what} reads {value:.6g} {unit}, set "
                              f"{want:.6g} {unit}", rig=self.rig, command=f"read_{what}",
                              function="readback", status="readback")
        return value

    def check_alarms(self) -> None:
        """Monitor poll: a tripped over-voltage protection is a fault."""
        if not self.io.has("ovp_tripped"):
            return
        for n in self.outputs:
            self._select(n)
            if self.io.ask_text("ovp_tripped") == "1":
                raise DeviceFault(f"{self.rig}: output {n}: over-voltage protection tripped",
                                  rig=self.rig, command="monitor", function="ovp",
                                  status="ovp_tripped")

    # ------------------------------------------------------------------ Exciter protocol
    def excite(self, kind: str, params: Mapping[str, Any], attitude: np.ndarray | None = None) -> None:
        if kind == "off":
            self.off()
            return
        fn = getattr(self, f"_{kind}", None) if kind in self.kinds else None
        if fn is None:
            raise CapabilityError(f"{self.rig} ({self.dialect.name}) cannot '{kind}' (it can: "
                                  f"{', '.join(self.kinds + ('off',))})", rig=self.rig,
                                  command=kind, status="capability")
        fn(params, attitude)
        self.active = True

    def off(self) -> None:
        """Every output off (the readback then shows no current)."""
        for n in self.outputs:
            self._output(n, False)
        self.active = False

    def safe_state(self) -> list[str]:
        """Output off on every output; each is attempted. Returns what failed."""
        failures: list[str] = []
        for n in self.outputs:
            try:
                self._output(n, False)
            except Exception as exc:  # noqa: BLE001 - every output must be attempted
                failures.append(f"output {n} off: {type(exc).__name__}: {exc}")
        self.active = False
        return failures


class ScpiDutSupply(ScpiSupplyBase):
    """The DUT's supply: one output in constant voltage.

    Parameters
    ----------
    voltage_range : (float, float)
        Allowed setpoints, V (envelope ``voltage``); the OVP level is its top.
    current_limit : float, optional
        The output's current limit, A (envelope ``current``).
    power_on : float, optional
        The DUT's nominal supply, V: switched on at enable (the DUT is powered throughout the
        run) and the safe state's level; without it the safe state is output off.
    """

    kinds = ("voltage",)

    def __init__(self, resource: Any, dialect: Any = "keysight-e36xx", *,
                 voltage_range: tuple[float, float], current_limit: float | None = None,
                 output: int = 1, power_on: float | None = None, **kw: Any) -> None:
        super().__init__(resource, dialect, outputs=(output,), **kw)
        self.voltage_range, self.current_limit = voltage_range, current_limit
        self.power_on = power_on
        self.setpoint: float | None = None

    def enable(self) -> None:
        """Protection set, output off; then the DUT's nominal supply (``power_on``) if given."""
        super().enable()
        if self.power_on is not None:
            self._voltage({"voltage": self.power_on})

    def _protect(self, n: int) -> None:
        self._select(n)
        if self.io.has("set_ovp"):
            self.io.send("set_ovp", value=self.voltage_range[1])
            if self.io.has("ovp_on"):
                self.io.send("ovp_on")
        if self.current_limit is not None:
            self.io.send("set_current", value=self.current_limit)

    def _voltage(self, params: Mapping[str, Any], attitude: Any = None) -> None:
        V = float(params["voltage"])
        lo, hi = self.voltage_range
        if not lo <= V <= hi:
            raise CapabilityError(f"{self.rig}: supply {V:g} V outside [{lo:g}, {hi:g}] V",
                                  rig=self.rig, command="voltage", status="voltage")
        n = self.outputs[0]
        self._select(n)
        self.io.send("set_voltage", value=V)
        if not self._on[n]:
            self._output(n, True)
        self.setpoint = V
        self.clock.wait(self.settle_s)
        self._readback(n, "voltage", V)
        self._readback(n, "current", None)

    def safe_state(self) -> list[str]:
        """Back to the DUT's nominal supply (``power_on``) when the rig file declares one, as
        the FMU rig does (the DUT stays powered at its safe level); else, or if that fails,
        output off."""
        if self.power_on is not None:
            try:
                self._voltage({"voltage": self.power_on})
                self.active = False
                return []
            except Exception as exc:  # noqa: BLE001 - then at least switch the output off
                return [f"safe level: {type(exc).__name__}: {exc}"] + super().safe_state()
        return super().safe_state()

    def voltage(self) -> float:
        """Measured output voltage, V."""
        return self._readback(self.outputs[0], "voltage", None)


class ScpiCoilSupply(ScpiSupplyBase):
    """Three coil pairs (east, north, up) on three outputs in constant current.

    Parameters
    ----------
    constants : sequence of 3 floats
        Coil constants of the pairs, T/A.
    current_max : float
        The coils' current rating, A (envelope ``current``).
    field_max : float, optional
        The largest field, T (envelope ``field``).
    compliance : float
        Output voltage setting in constant current, V; the OVP level is 10 % above it.
    """

    kinds = ("field",)

    def __init__(self, resource: Any, dialect: Any = "keysight-e36xx", *,
                 constants: Sequence[float], current_max: float, field_max: float | None = None,
                 compliance: float = 20.0, outputs: Sequence[int] = (1, 2, 3), **kw: Any) -> None:
        if len(outputs) != 3 or len(constants) != 3:
            raise ConfigError(f"{kw.get('rig', '')}: Helmholtz coils need three outputs and "
                              "three coil constants (pairs east, north, up)")
        super().__init__(resource, dialect, outputs=outputs, **kw)
        self.constants = np.asarray(constants, dtype=float)
        self.current_max, self.field_max, self.compliance = current_max, field_max, compliance
        self.B_body: np.ndarray | None = None
        self.currents = np.zeros(3)
        self._polarity = {n: "normal" for n in self.outputs}
        self._attitude_key: bytes | None = None

    def _protect(self, n: int) -> None:
        self._select(n)
        if self.io.has("set_ovp"):
            self.io.send("set_ovp", value=1.1 * self.compliance)
            if self.io.has("ovp_on"):
                self.io.send("ovp_on")
        self.io.send("set_current", value=0.0)
        self.io.send("set_voltage", value=self.compliance)
        if self.io.has("polarity"):
            self.io.send("polarity", mode="normal")

    def solve(self, B_body: np.ndarray, attitude: np.ndarray) -> np.ndarray:
        """Pair currents (A) that make ``B_body`` (T, body axes) at attitude C_b^l."""
        return (np.asarray(attitude) @ B_body) / self.constants

    def _field(self, params: Mapping[str, Any], attitude: np.ndarray | None) -> None:
        B = float(params["field"])
        if self.field_max is not None and abs(B) > self.field_max * (1 + 1e-9):
            raise CapabilityError(f"{self.rig}: field {B * 1e3:g} mT exceeds "
                                  f"{self.field_max * 1e3:g} mT", rig=self.rig, command="field",
                                  status="field")
        axis = np.asarray(params["axis"], dtype=float)
        B_body = B * axis / np.linalg.norm(axis)
        self._apply(B_body, np.eye(3) if attitude is None else attitude)

    def follow(self, attitude: np.ndarray) -> None:
        """Re-solve the currents for a new body attitude (the field stays fixed in body axes)."""
        if self.B_body is not None and np.asarray(attitude).tobytes() != self._attitude_key:
            self._apply(self.B_body, attitude)

    def _apply(self, B_body: np.ndarray, attitude: np.ndarray) -> None:
        I = self.solve(B_body, attitude)
        worst = float(np.max(np.abs(I)))
        if worst > self.current_max * (1 + 1e-9):
            raise CapabilityError(f"{self.rig}: coil current {worst:.4g} A exceeds "
                                  f"{self.current_max:g} A", rig=self.rig, command="field",
                                  status="current")
        for n, i in zip(self.outputs, I):
            self._set_current(n, float(i))
        self.clock.wait(self.settle_s)
        for n, i in zip(self.outputs, I):
            self._readback(n, "current", abs(float(i)) if self._on[n] else 0.0)
        self.B_body, self.currents = B_body, I
        self._attitude_key = np.asarray(attitude).tobytes()

    def _set_current(self, n: int, current: float) -> None:
        pol = "reverse" if current < 0 else "normal"
        if abs(current) < 1e-12:
            if self._on[n]:
                self._output(n, False)
            return
        if pol != self._polarity[n]:
            if not self.io.has("polarity"):
                raise CapabilityError(f"{self.rig}: output {n} cannot reverse its current (the "
                                      "dialect has no polarity command)", rig=self.rig,
                                      command="field", status="polarity")
            if self._on[n]:
                self._output(n, False)          # never switch the relay under current
            self._select(n)
            self.io.send("polarity", mode=pol)
            self._polarity[n] = pol
        self._select(n)
        self.io.send("set_current", value=abs(current))
        if not self._on[n]:
            self._output(n, True)

    def off(self) -> None:
        super().off()
        self.B_body, self.currents, self._attitude_key = None, np.zeros(3), None
        for n in self.outputs:
            self._readback(n, "current", 0.0)

    def safe_state(self) -> list[str]:
        failures = super().safe_state()
        self.B_body, self.currents, self._attitude_key = None, np.zeros(3), None
        return failures


def coil_constants(device: Mapping[str, Any], where: str) -> list[float]:
    """The three coil constants (T/A) of a rig-file coil device (``parameters``)."""
    par = device.get("parameters", {})
    out = []
    for k in (1, 2, 3):
        v = par.get(f"par_coil_constant_{k}")
        if not isinstance(v, (int, float)) or isinstance(v, bool) or not v > 0 or not math.isfinite(v):
            raise ConfigError(f"{where}.parameters.par_coil_constant_{k}: the coil driver needs "
                              f"the calibrated coil constant of pair {k} (T/A, > 0)")
        out.append(float(v))
    return out
