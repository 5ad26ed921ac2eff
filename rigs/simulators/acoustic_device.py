"""Loopback sound-level controller: the ``acoustic`` dialect in front of the acoustic FMU.

:class:`AcousticDevice` keeps what an acoustic test controller keeps (the set point and band
being composed, the spectrum (band levels or a shape), ``IDLE``/``RUN``/``ALARM``, the error
queue) and starts the source on its
physics, an :class:`AcousticBridge` onto the FMU rig's ``acoustic_chamber`` exciter: with
``inertest lab serve --fmu`` the rig of the whole lab (so the DUT model behind the DMM hears the
noise), else a rig of this one source. The level is reached when the model's control microphone
is within its stable band of the command; an open door interlock aborts the source (``ALARM``).
"""

from __future__ import annotations

from typing import Any, Mapping

from rigs.dialects import DialectSpec
from rigs.simulators.devices import LineDevice, SimError
from rigs.simulators.faults import Faults
from rigs.simulators.fmu_bridge import FmuBridge, LoneModelServer, _Bridged, lone_model_bridge
from rigs.simulators.physics import PhysicsHost

EQUIPMENT_STEP = 0.05  # s: acoustic model step of a one-source rig
SETTERS = {"set_spl": "level", "set_band_low": "f_lo", "set_band_high": "f_hi"}
SPECTRUM_SETTERS = ("set_band_count", "set_band_freq", "set_band_spl", "set_shape")
SHAPES = {"pink": -1.0, "white": 0.0}  # the language's named shapes (check/acoustic_spectrum.py)
MAX_BANDS = 24


class AcousticBridge(_Bridged):
    """Physics names onto the FMU rig's :class:`~rigs.fmu.vibration.FmuAcoustic`.

    Commands: ``excite`` with ``("level", {"level": dB})``, ``off``. Reads: ``spl`` (the control
    microphone, dB), ``level_reached``, ``band_lo``/``band_hi`` (the model's band, Hz), ``slope``
(its PSD exponent). ``own``:
    the bridge's rig is this source's alone and the lab's clock steps it.
    """

    def __init__(self, bridge: FmuBridge, dev_id: str, own: bool = False) -> None:
        super().__init__(bridge, dev_id)
        self.own = own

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

    def command(self, name: str, value: Any) -> None:
        with self.bridge.lock:
            if not self.own:
                self.bridge.sync()
            if name == "excite":
                self._exc().begin(*value)
            elif name == "off":
                self._exc().off()
            else:
                raise KeyError(name)

    def read(self, name: str) -> float:
        with self.bridge.lock:
            if not self.own:
                self.bridge.sync()
            exc = self._exc()
            v = exc.values
            if name in ("band_lo", "band_hi", "slope"):
                return float(v[{"band_lo": 2, "band_hi": 3, "slope": 4}[name]])
            if not exc.on:
                return 0.0
            return float({"spl": v[1], "level_reached": v[5]}[name])

    def close(self) -> None:
        if self.own:
            self.bridge.close()


def one_acoustic_physics(dev_id: str, device: Mapping[str, Any], seed: int = 1) -> AcousticBridge:
    """The acoustic FMU alone behind a controller (``inertest lab serve`` without ``--fmu``)."""
    return AcousticBridge(lone_model_bridge(dev_id, device, "acoustic_chamber", seed), dev_id, own=True)


class AcousticDevice(LineDevice):
    """Sound-level controller state machine behind the dialect's verbs (device units in)."""

    def __init__(self, dialect: DialectSpec, host: PhysicsHost, faults: Faults) -> None:
        super().__init__(dialect, host, faults)
        self.demand: dict[str, float] = {}
        self.bands: dict[int, list[float | None]] | None = None
        self.shape: str | None = None
        self.state = "IDLE"
        faults.on_change.append(self._on_fault)

    def _on_fault(self, faults: Faults) -> None:
        if faults.interlock_tripped and self.state == "RUN":  # the door opens: source off
            self.host.command("off", None)
            self.state = "ALARM"
            self.push_error("interlock")

    def handle(self, verb: str, args: dict[str, str], is_query: bool) -> dict[str, Any] | None:
        if verb in SPECTRUM_SETTERS:
            with self.lock:
                if (err := self.faults.take_error()) is not None:
                    raise SimError(*err)
                self._spectrum(verb, args)
                return None
        key = SETTERS.get(verb)
        if key is None:
            return super().handle(verb, args, is_query)
        with self.lock:
            if (err := self.faults.take_error()) is not None:
                raise SimError(*err)
            value = self.si(verb, args)
            if not value > 0:
                raise SimError("range")
            self.demand[key] = value
            return None

    def _spectrum(self, verb: str, args: dict[str, str]) -> None:
        """Compose the spectrum: a band count (0: the shape), each band's centre and level."""
        if verb == "set_shape":
            shape = args["text"].strip().lower()
            if shape not in SHAPES:
                raise SimError("range", f"unknown spectrum shape {shape!r}")
            self.bands, self.shape = None, shape
            return
        if verb == "set_band_count":
            n = int(round(self.si(verb, args)))
            if not 0 <= n <= MAX_BANDS:
                raise SimError("range", f"{n} bands (at most {MAX_BANDS})")
            self.bands, self.shape = ({k: [None, None] for k in range(1, n + 1)} if n else None), None
            return
        k = int(args["n"])
        if not self.bands or k not in self.bands:
            raise SimError("mode", f"band {k} outside the count set (BAND:COUN first)")
        value = self.si(verb, args)
        if verb == "set_band_freq" and not value > 0:
            raise SimError("range")
        self.bands[k][0 if verb == "set_band_freq" else 1] = value

    def _spectrum_params(self) -> dict[str, Any]:
        if self.bands:
            if any(v is None for fl in self.bands.values() for v in fl):
                raise SimError("mode", "a band without its centre or level")
            ks = sorted(self.bands)
            return {"band_fc": [self.bands[k][0] for k in ks],
                    "band_spl": [self.bands[k][1] for k in ks]}
        if self.shape:
            return {"spectrum": self.shape, "spectrum_slope": SHAPES[self.shape]}
        return {}

    def do_start(self, a: dict) -> None:
        if self.faults.interlock_tripped:
            raise SimError("interlock")
        if self.state == "RUN":
            raise SimError("mode", "the source is on (abort first)")
        if "level" not in self.demand:
            raise SimError("mode", "set the level first")
        lo, hi = self.demand.get("f_lo"), self.demand.get("f_hi")
        if lo is not None and hi is not None and not lo < hi:
            raise SimError("range", f"band [{lo:g}, {hi:g}] Hz is empty")
        band = {k: self.demand[k] for k in ("f_lo", "f_hi") if k in self.demand}
        self.host.command("excite", ("level", {"level": self.demand["level"], **band,
                                               **self._spectrum_params()}))
        self.state = "RUN"

    def do_abort(self, a: dict) -> None:
        self.host.command("off", None)
        self.state = "IDLE"

    def do_status(self, a: dict) -> dict:
        return {"value": self.state}

    def do_level_reached(self, a: dict) -> dict:
        on = self.state == "RUN"
        return {"value": int(on and bool(self.host.read("level_reached")))}

    def do_read_spl(self, a: dict) -> dict:
        level = self.host.read("spl") if self.state == "RUN" else 0.0
        return {"value": self.dev("read_spl", level)}


class AcousticServer(LoneModelServer):
    """The controller's line server; closing it also frees the one-source FMU rig."""


__all__ = ["AcousticBridge", "AcousticDevice", "AcousticServer", "one_acoustic_physics"]
