"""Loopback vibration controller: the ``shaker`` dialect in front of the shaker FMU.

:class:`ShakerDevice` keeps what a vibration control system keeps (the demand being composed,
the running test, ``IDLE``/``RUN``/``DONE``/``ALARM``, the error queue) and starts tests on its
physics, a :class:`ShakerBridge` onto the FMU rig's shaker exciter: with ``inertest lab serve
--fmu`` the rig of the whole lab (so the DUT model behind the DMM feels the vibration), else a
rig of this one shaker. The controller aborts the drive itself when the model reports a limit
(force, stroke, velocity, amplifier), queues the reason and answers ``ALARM`` until the next
test; a shock is ``DONE`` once its pulse and ring-down are over.
"""

from __future__ import annotations

from typing import Any, Mapping

from rigs.dialects import DialectSpec
from rigs.fmu.vibration import shock_span
from rigs.simulators.devices import LineDevice, SimError
from rigs.simulators.faults import Faults
from rigs.simulators.fmu_bridge import FmuBridge, LoneModelServer, _Bridged, lone_model_bridge
from rigs.simulators.physics import PhysicsHost

EQUIPMENT_STEP = 0.05  # s: shaker model step of a one-shaker rig
#: value verbs of a demand being composed -> the SI parameter of the test they set
SETTERS = {"set_frequency": "frequency", "set_level": "amplitude", "set_f_start": "f_start",
           "set_f_stop": "f_stop", "set_sweep_rate": "sweep_rate", "set_rms": "rms",
           "shock_peak": "peak", "shock_duration": "duration"}


class ShakerBridge(_Bridged):
    """Physics names onto the FMU rig's :class:`~rigs.fmu.vibration.FmuShaker` (``begin``).

    Commands: ``excite`` with ``(kind, SI params)``, ``off``. Reads: ``level`` (the control
    accelerometer, m/s^2), ``frequency``, ``level_reached``, ``alarm``, ``done`` (a shock's
    pulse is over). ``own`` = the bridge's rig is this shaker's alone: the lab's clock steps it.
    """

    def __init__(self, bridge: FmuBridge, dev_id: str, own: bool = False) -> None:
        super().__init__(bridge, dev_id)
        self.own = own
        self.shock_end: float | None = None

    def _exc(self):
        return self.bridge.rig.exciters[self.id]

    @property
    def syncs_on_access(self) -> bool:  # type: ignore[override]
        return not self.own     # an own rig is stepped by the host's advance

    def advance(self, dt: float) -> None:
        if not self.own:
            self.bridge.sync()
            return
        with self.bridge.lock:
            if dt > 0:
                self.bridge.rig.advance(dt, EQUIPMENT_STEP)

    def _sync(self) -> None:
        if not self.own:
            self.bridge.sync()
        if self.shock_end is not None and self.bridge.rig.t >= self.shock_end:
            self.shock_end = None
            self._exc().off()

    def command(self, name: str, value: Any) -> None:
        b = self.bridge
        with b.lock:
            self._sync()
            if name == "excite":
                kind, params = value
                self._exc().begin(kind, params)
                self.shock_end = b.rig.t + shock_span(float(params["duration"])) \
                    if kind == "shock" else None
            elif name == "off":
                self.shock_end = None
                self._exc().off()
            else:
                raise KeyError(name)

    def read(self, name: str) -> float:
        with self.bridge.lock:
            self._sync()
            exc = self._exc()
            v = exc.values
            if name == "done":
                return float(self.shock_end is None)
            return {"level": v[1], "frequency": v[2], "level_reached": v[6],
                    "alarm": v[7]}[name] if exc.cmd.get("vib_kind") or name == "frequency" \
                else 0.0

    def close(self) -> None:
        if self.own:
            self.bridge.close()


def one_shaker_physics(dev_id: str, device: Mapping[str, Any], seed: int = 1) -> ShakerBridge:
    """The shaker FMU alone behind a controller (``inertest lab serve`` without ``--fmu``)."""
    return ShakerBridge(lone_model_bridge(dev_id, device, "shaker", seed), dev_id, own=True)


class ShakerDevice(LineDevice):
    """Vibration controller state machine behind the dialect's verbs (device units in)."""

    def __init__(self, dialect: DialectSpec, host: PhysicsHost, faults: Faults,
                 profiles: Mapping[str, int] | None = None) -> None:
        super().__init__(dialect, host, faults)
        self.by_slot = {int(slot): name for name, slot in dict(profiles or {}).items()}
        self.demand: dict[str, Any] = {}
        self.state = "IDLE"
        self.kind: str | None = None
        faults.on_change.append(self._on_fault)

    def _on_fault(self, faults: Faults) -> None:
        if faults.interlock_tripped and self.state == "RUN":  # the amplifier trips: drive off
            self.host.command("off", None)
            self.state = "ALARM"
            self.push_error("interlock")

    def handle(self, verb: str, args: dict[str, str], is_query: bool) -> dict[str, Any] | None:
        key = SETTERS.get(verb)
        if key is None or verb == "__errors__":
            return super().handle(verb, args, is_query)
        with self.lock:
            if (err := self.faults.take_error()) is not None:
                raise SimError(*err)
            value = self.si(verb, args)
            if not value > 0:
                raise SimError("range")
            self.demand[key] = value
            return None

    def do_select_profile(self, a: dict) -> None:
        slot = int(float(a["n"]))
        if slot not in self.by_slot:
            raise SimError("range", f"no stored random test {slot}")
        self.demand["profile"] = self.by_slot[slot]

    def do_shock_shape(self, a: dict) -> None:
        shape = self.mode_name(a["mode"])
        if shape not in self.d.modes:
            raise SimError("range", f"no pulse shape {a['mode']}")
        self.demand["shape"] = shape

    def _start(self, kind: str, need: tuple[str, ...], params: dict[str, Any]) -> None:
        if self.faults.interlock_tripped:
            raise SimError("interlock")
        if self.state == "RUN":
            raise SimError("mode", "a test is running (abort first)")
        if any(k not in self.demand for k in need):
            raise SimError("mode", f"{kind}: set {', '.join(k for k in need if k not in self.demand)}")
        self.host.command("excite", (kind, params))
        self.kind, self.state = kind, "RUN"

    def do_start_sine(self, a: dict) -> None:
        d = self.demand
        self._start("sine", ("frequency", "amplitude"),
                    {"frequency": d.get("frequency"), "amplitude": d.get("amplitude"),
                     "qualifier": "pk"})

    def do_start_sweep(self, a: dict) -> None:
        d = self.demand
        self._start("sweep", ("f_start", "f_stop", "sweep_rate", "amplitude"),
                    {k: d.get(k) for k in ("f_start", "f_stop", "sweep_rate", "amplitude")}
                    | {"qualifier": "pk"})

    def do_start_random(self, a: dict) -> None:
        d = self.demand
        self._start("random", ("profile",), {"profile": d.get("profile"),
                                             "amplitude": d.get("rms"),
                                             "qualifier": "rms" if "rms" in d else None})

    def do_start_shock(self, a: dict) -> None:
        d = self.demand
        self._start("shock", ("shape", "peak", "duration"),
                    {k: d.get(k) for k in ("shape", "peak", "duration")})

    def do_abort(self, a: dict) -> None:
        self.host.command("off", None)
        self.state, self.kind = "IDLE", None

    def _poll(self) -> None:
        if self.state != "RUN":
            return
        if self.host.read("alarm"):
            self.host.command("off", None)
            self.state = "ALARM"
            self.push_error("fault")
        elif self.kind == "shock" and self.host.read("done"):
            self.state = "DONE"

    def do_status(self, a: dict) -> dict:
        self._poll()
        return {"value": self.state}

    def do_level_reached(self, a: dict) -> dict:
        self._poll()
        on = self.state == "RUN" and self.kind != "shock"
        return {"value": int(on and bool(self.host.read("level_reached")))}

    def do_read_control(self, a: dict) -> dict:
        self._poll()
        level = self.host.read("level") if self.state == "RUN" else 0.0
        return {"value": self.dev("read_control", level)}

    def do_read_frequency(self, a: dict) -> dict:
        return {"value": self.dev("read_frequency", self.host.read("frequency"))}


class ShakerServer(LoneModelServer):
    """The controller's line server; closing it also frees the one-shaker FMU rig."""


__all__ = ["ShakerBridge", "ShakerDevice", "ShakerServer", "one_shaker_physics"]
