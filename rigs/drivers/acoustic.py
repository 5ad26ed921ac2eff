"""Acoustic (sound-level) controller over a dialect: overall SPL in a band, start, abort.

``ScpiAcoustic`` implements the ``Exciter`` protocol for the controller of a reverberant chamber
or horn stand (the shipped ``generic-acoustic`` dialect, or any dialect of kind ``acoustic``).
``level L`` (L in dB re 20 uPa, the SI of a sound level here) is checked against the rig file's
envelope ``level`` (the maximum SPL) and the band against its ``frequency`` range *before*
anything is sent (:class:`AcousticLimits`, ``CapabilityError``); then the band, the set point
and ``start`` go out and the call returns once the controller reports the level reached (the
control microphone is read back then, so the trace holds the level the DUT saw). A controller
that aborts on a limit reports ``ALARM``: the driver switches the source off and raises
``DeviceFault``. The safe state is ``abort`` (source off), then the status is read to confirm.
The band is the device's ``parameters.par_f_lo`` / ``par_f_hi`` (the same keys the FMU model
reads), else the envelope's frequency range. A ``level ... spectrum`` statement's spectrum goes
out before the set point: band levels (``set_band_count``, then ``set_band_freq`` and
``set_band_spl`` per band, their centres checked against the frequency range first) or a shape
(``set_shape``); without one, a zero band count restores the controller's default shape.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any, Mapping

from inertest_dsl.errors import CapabilityError, ConfigError, RigError
from rigs.dialects import DialectSpec
from rigs.drivers.clock import make_clock
from rigs.drivers.dialect_io import bind
from rigs.drivers import si_quantity
from rigs.drivers.scpi import ScpiTransport
from rigs.drivers.run_controller import RunAbortController

LEVEL_VERBS = ("set_spl", "start", "abort", "level_reached", "status")
BAND_VERBS = ("set_band_low", "set_band_high")
SPECTRUM_VERBS = ("set_band_count", "set_band_freq", "set_band_spl")  # band levels
SHAPE_VERB = "set_shape"  # a named spectrum shape (pink, white)
NOMINAL_SLACK = 1.02


@dataclass(frozen=True)
class AcousticLimits:
    """Maximum overall SPL (dB re 20 uPa) and the frequency range, checked before any demand."""

    spl_max: float
    f_range: tuple[float, float]
    band: tuple[float, float]

    @classmethod
    def from_device(cls, device: Mapping[str, Any], where: str) -> "AcousticLimits":
        """From a rig-file device table; ``level`` and ``frequency`` are required (a driver must
        be able to refuse a level the source or the DUT cannot take)."""
        env = device.get("envelope", {})
        missing = [k for k in ("level", "frequency") if k not in env]
        if missing:
            raise ConfigError(f"{where}.envelope: a driver-bound acoustic source needs "
                              f"{', '.join(missing)} (its limits are checked before any command)")
        f = env["frequency"]
        if not (isinstance(f, list) and len(f) == 2):
            raise ConfigError(f"{where}.envelope.frequency: expected [low, high]")
        lo, hi = (si_quantity(v, f"{where}.envelope.frequency") for v in f)
        par = device.get("parameters", {})
        band = tuple(si_quantity(par[k], f"{where}.parameters.{k}") if k in par else d
                     for k, d in (("par_f_lo", lo), ("par_f_hi", hi)))
        if not 0 < band[0] < band[1]:
            raise ConfigError(f"{where}.parameters: band [{band[0]:g}, {band[1]:g}] Hz is empty")
        return cls(si_quantity(env["level"], f"{where}.envelope.level"), (lo, hi), band)  # type: ignore[arg-type]

    def violations(self, level: float, band_fc: list[float] | None = None) -> list[str]:
        """What a demand would exceed (empty: it may be sent); ``band_fc``: the centres of a
        band spectrum."""
        out = []
        for fc in band_fc or []:  # exact base-2 centres: within 2 % of their nominal ones
            if not self.f_range[0] / NOMINAL_SLACK <= fc <= self.f_range[1] * NOMINAL_SLACK:
                out.append(f"band at {fc:.4g} Hz outside [{self.f_range[0]:g}, "
                           f"{self.f_range[1]:g}] Hz")
        if level > self.spl_max + 1e-9:
            out.append(f"level {level:.4g} dB above the maximum {self.spl_max:.4g} dB")
        if not level > 0:
            out.append(f"level {level:.4g} dB is not a source level (use off)")
        lo, hi = self.f_range
        if self.band[0] < lo * (1 - 1e-9) or self.band[1] > hi * (1 + 1e-9):
            out.append(f"band [{self.band[0]:g}, {self.band[1]:g}] Hz outside "
                       f"[{lo:g}, {hi:g}] Hz")
        return out


class ScpiAcoustic(RunAbortController):
    """One sound-level controller driven through a dialect of kind ``acoustic``.

    Parameters
    ----------
    resource : str or ScpiTransport
        VISA resource (``TCPIP::10.0.0.8::5025::SOCKET``) or an open transport.
    dialect : str, dict or DialectSpec
        ``"generic-acoustic"``, an inline table or a spec.
    limits : AcousticLimits
        Maximum SPL and band, checked before any command.
    clock, time_scale :
        Clock of every device-side wait.
    level_timeout : float, optional
        Device seconds for the level to be reached (dialect option ``level_timeout_s``).
    """

    OUTPUT, ALARM_CAUSE = "source", "an acoustic limit"

    def __init__(self, resource: str | ScpiTransport,
                 dialect: str | DialectSpec | dict = "generic-acoustic", *,
                 limits: AcousticLimits, clock: Any = None, time_scale: float = 1.0,
                 rig: str = "", retries: int = 2, timeout: float | None = None,
                 level_timeout: float | None = None) -> None:
        self.io = bind(resource, dialect, rig=rig, retries=retries, timeout=timeout)
        self.dialect, self.transport, self.rig = self.io.d, self.io.t, self.io.rig
        self.limits = limits
        self.clock = make_clock(clock, time_scale)
        opt = self.dialect.options
        self.level_timeout = float(level_timeout if level_timeout is not None
                                   else opt.get("level_timeout_s", 120.0))
        self.poll = float(opt.get("poll_s", 0.2))
        self.active: str | None = None
        self.spl: float | None = None  # last control-microphone readback, dB re 20 uPa

    # ------------------------------------------------------------------ lifecycle
    # ------------------------------------------------------------------ Exciter protocol
    def excite(self, kind: str, params: Mapping[str, Any]) -> None:
        """``level`` with ``params["level"]`` in dB re 20 uPa, or ``off``."""
        if kind == "off":
            self.off()
            return
        missing = [v for v in LEVEL_VERBS if not self.io.has(v)]
        if kind != "level" or missing:
            raise CapabilityError(f"{self.rig}: dialect '{self.dialect.name}' cannot '{kind}'"
                                  + (f" (no {', '.join(missing)})" if kind == "level" else ""),
                                  rig=self.rig, command=kind, status="capability")
        level = float(params["level"])
        fc = list(params.get("band_fc") or [])
        need = SPECTRUM_VERBS if fc else (SHAPE_VERB,) if params.get("spectrum") else ()
        lacking = [v for v in need if not self.io.has(v)]
        if lacking:  # nothing has been sent
            raise CapabilityError(f"{self.rig}: dialect '{self.dialect.name}' cannot take the "
                                  f"spectrum (no {', '.join(lacking)})", rig=self.rig,
                                  command=kind, status="capability")
        bad = self.limits.violations(level, fc)
        if bad:  # nothing has been sent
            raise CapabilityError(f"{self.rig}: level refused before sending: {'; '.join(bad)}",
                                  rig=self.rig, command=kind, status="envelope")
        if self.active:  # a new set point on a running source: off first (no overshoot)
            self.off()
        if all(self.io.has(v) for v in BAND_VERBS):
            self.io.send("set_band_low", self.limits.band[0])
            self.io.send("set_band_high", self.limits.band[1])
        self._send_spectrum(params)
        self.io.send("set_spl", level)
        self.io.send("start")
        self.active = "level"
        self._wait_level()

    def _wait_level(self) -> None:
        """Poll until the control loop holds the level (or an alarm, or the timeout)."""
        end = self.clock.now() + self.level_timeout
        while True:
            if self.status() == "ALARM":
                self._alarm()
            if self.level_reached():
                break
            if self.clock.now() > end:
                self._abort_raise("level", f"level not reached within {self.level_timeout:g} s")
            self.clock.wait(self.poll)
        if self.io.has("read_spl"):
            self.read_spl()

    def _alarm(self) -> None:
        try:
            self.io.check_errors(command="level")  # the controller's reason, if it queued one
        except RigError as e:
            self._abort_raise("level", str(e).split(": ", 1)[-1])
        self._abort_raise("level", "the controller aborted the source (ALARM)")

    def _send_spectrum(self, params: Mapping[str, Any]) -> None:
        """Band levels (count, then centre and level per band), or a shape, or (a dialect
        that has it) a zero count: the controller's default shape across the band."""
        fc, spl = list(params.get("band_fc") or []), list(params.get("band_spl") or [])
        if fc:
            self.io.send("set_band_count", float(len(fc)))
            for k, (f, L) in enumerate(zip(fc, spl), start=1):
                self.io.send("set_band_freq", float(f), n=k)
                self.io.send("set_band_spl", float(L), n=k)
        elif params.get("spectrum"):
            self.io.send(SHAPE_VERB, text=str(params["spectrum"]).upper())
        elif self.io.has("set_band_count"):
            self.io.send("set_band_count", 0.0)

    # ------------------------------------------------------------------ status
    def read_spl(self) -> float:
        """The control microphone's overall level now, dB re 20 uPa."""
        self.spl = self.io.ask_value("read_spl")
        return self.spl


def make_acoustic(device: Mapping[str, Any], binding: Mapping[str, Any], spec: DialectSpec,
                  resource: str, where: str, **common: Any) -> ScpiAcoustic:
    """The driver of a rig-file acoustic table (``make_driver`` calls it for kind ``acoustic``)."""
    return ScpiAcoustic(resource, spec, limits=AcousticLimits.from_device(device, where), **common)


__all__ = ["AcousticLimits", "ScpiAcoustic", "make_acoustic"]
