"""Vibration (shaker) controller over a dialect: sine dwell, sweep, random profile, shock, abort.

``ScpiShaker`` implements the ``Exciter`` protocol for a closed-loop vibration control system
(the shipped ``generic-vcs`` dialect, or any dialect of kind ``shaker``). Every demand is checked
against the rig file's shaker envelope *before* anything is sent (:class:`ShakerLimits`,
``CapabilityError``); a started sine, sweep or random test returns once the controller reports
the level reached (then the control accelerometer is read back, so the trace holds the level the
DUT saw); a shock returns when the pulse is delivered. A controller that aborts on a limit
reports ``ALARM``: the driver drives off and raises ``DeviceFault``, and :meth:`check_alarms`
lets the rig's safety monitor find an alarm between statements. The safe state is ``abort``
(drive off), then the status is read to confirm it. Random profiles are the controller's
stored test numbers, named in the binding: ``driver = { ..., profiles = { nav = 3 } }``.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Any, Mapping

from inertest_dsl.errors import CapabilityError, ConfigError, RigError
from inertest_dsl.psd_profile import PSD_PREFIX, parse_psd, psd_moments, random_rms
from rigs.dialects import DialectSpec
from rigs.drivers import si_quantity
from rigs.drivers.clock import make_clock
from rigs.drivers.dialect_io import bind
from rigs.drivers.scpi import ScpiTransport
from rigs.drivers.run_controller import RunAbortController

CLIP_SIGMA = 3.0            # drive peak of a random test: 3 x rms (as the checker assumes)
RANDOM_FORCE_RATIO = 0.3    # random force rating of a sine-rated shaker
_DV = {"half_sine": 2 / math.pi, "terminal_peak_sawtooth": 0.5, "sawtooth": 0.5,
       "trapezoid": 0.9}
#: verbs each excitation needs (the check refuses a statement the dialect cannot send: E360)
KIND_VERBS: dict[str, tuple[str, ...]] = {
    "sine": ("set_frequency", "set_level", "start_sine"),
    "sweep": ("set_f_start", "set_f_stop", "set_sweep_rate", "set_level", "start_sweep"),
    "random": ("select_profile", "start_random"),
    "shock": ("shock_shape", "shock_peak", "shock_duration", "start_shock"),
}
ENVELOPE_KEYS = ("frequency", "acceleration", "force", "moving_mass", "displacement", "velocity")


def peak_of(params: Mapping[str, Any]) -> float:
    """The peak acceleration of a sine or sweep amplitude (``pk``, ``pkpk`` or ``rms``)."""
    a = float(params.get("amplitude") or 0.0)
    q = params.get("qualifier")
    return a * math.sqrt(2) if q == "rms" else a / 2 if q == "pkpk" else a


@dataclass(frozen=True)
class ShakerLimits:
    """The shaker envelope (SI) and the random profiles' PSDs, checked before every demand."""

    f_range: tuple[float, float]
    accel_max: float
    force_max: float
    moving_mass: float
    disp_max: float | None = None
    vel_max: float | None = None
    psd: Mapping[str, list[tuple[float, float]]] = field(default_factory=dict)

    @classmethod
    def from_device(cls, device: Mapping[str, Any], where: str) -> "ShakerLimits":
        """From a rig-file device table; frequency, acceleration, force and moving mass are
        required (a driver must be able to refuse a demand the shaker cannot take)."""
        env = device.get("envelope", {})
        missing = [k for k in ENVELOPE_KEYS[:4] if k not in env]
        if missing:
            raise ConfigError(f"{where}.envelope: a driver-bound shaker needs "
                              f"{', '.join(missing)} (its limits are checked before any command)")
        f = env["frequency"]
        if not (isinstance(f, list) and len(f) == 2):
            raise ConfigError(f"{where}.envelope.frequency: expected [low, high]")
        lo, hi = (si_quantity(v, f"{where}.envelope.frequency") for v in f)
        psd = {}
        for k, v in dict(device.get("parameters", {})).items():
            if k.startswith(PSD_PREFIX) and isinstance(v, str):
                psd[k[len(PSD_PREFIX):]] = parse_psd(v, f"{where}.parameters.{k}")
        opt = {k: si_quantity(env[k], f"{where}.envelope.{k}") for k in ("displacement", "velocity")
               if k in env}
        return cls((lo, hi), si_quantity(env["acceleration"], f"{where}.envelope.acceleration"),
                   si_quantity(env["force"], f"{where}.envelope.force"),
                   si_quantity(env["moving_mass"], f"{where}.envelope.moving_mass"),
                   opt.get("displacement"), opt.get("velocity"), psd)

    def violations(self, kind: str, params: Mapping[str, Any]) -> list[str]:
        """What a demand would exceed (empty: it may be sent)."""
        out: list[str] = []
        if kind in ("sine", "sweep"):
            a = peak_of(params)
            fs = [params["frequency"]] if kind == "sine" else [params["f_start"], params["f_stop"]]
            for f in map(float, fs):
                out += self._sine(f, a)
        elif kind == "random":
            out += self._random(params)
        elif kind == "shock":
            peak, T = float(params["peak"]), float(params["duration"])
            if peak > self.accel_max * (1 + 1e-9):
                out.append(f"shock peak {peak:.4g} m/s^2 above {self.accel_max:.4g} m/s^2")
            if self.moving_mass * peak > self.force_max * (1 + 1e-9):
                out.append(f"shock force {self.moving_mass * peak:.4g} N above "
                           f"{self.force_max:.4g} N")
            dv = _DV.get(str(params.get("shape")), 1.0) * peak * T
            if self.vel_max is not None and dv > self.vel_max * (1 + 1e-9):
                out.append(f"velocity change {dv:.4g} m/s above {self.vel_max:.4g} m/s")
        return out

    def _sine(self, f: float, a: float) -> list[str]:
        out = []
        lo, hi = self.f_range
        if not lo * (1 - 1e-9) <= f <= hi * (1 + 1e-9):
            out.append(f"frequency {f:.6g} Hz outside [{lo:.6g}, {hi:.6g}] Hz")
        if a > self.accel_max * (1 + 1e-9):
            out.append(f"acceleration {a:.4g} m/s^2 above {self.accel_max:.4g} m/s^2")
        if self.moving_mass * a > self.force_max * (1 + 1e-9):
            out.append(f"force {self.moving_mass * a:.4g} N above {self.force_max:.4g} N")
        w = 2 * math.pi * f
        if w > 0 and self.disp_max is not None and a / w ** 2 > self.disp_max * (1 + 1e-9):
            out.append(f"displacement {a / w ** 2:.4g} m at {f:.6g} Hz above {self.disp_max:.4g} m")
        if w > 0 and self.vel_max is not None and a / w > self.vel_max * (1 + 1e-9):
            out.append(f"velocity {a / w:.4g} m/s at {f:.6g} Hz above {self.vel_max:.4g} m/s")
        return out

    def _random(self, params: Mapping[str, Any]) -> list[str]:
        name = str(params.get("profile", ""))
        pts = self.psd.get(name)
        amp = params.get("amplitude")
        if pts is None:
            if amp is None:
                return [f"random profile '{name}' has neither a level nor a declared PSD "
                        f"(parameters.{PSD_PREFIX}{name}): its drive cannot be checked"]
            rms, scale = random_rms(float(amp), params.get("qualifier"), [(1.0, 1.0)]), None
        else:
            rms = random_rms(None if amp is None else float(amp), params.get("qualifier"), pts)
            a0, v0, x0 = psd_moments(pts)
            scale = (rms / a0, v0, x0)
        out = []
        k = CLIP_SIGMA
        if k * rms > self.accel_max * (1 + 1e-9):
            out.append(f"drive peak {k * rms:.4g} m/s^2 ({k:g} x rms) above "
                       f"{self.accel_max:.4g} m/s^2")
        if self.moving_mass * rms > RANDOM_FORCE_RATIO * self.force_max * (1 + 1e-9):
            out.append(f"rms force {self.moving_mass * rms:.4g} N above the random rating "
                       f"{RANDOM_FORCE_RATIO * self.force_max:.4g} N")
        if scale is not None:
            s, v0, x0 = scale
            lo, hi = self.f_range
            if pts[0][0] < lo * (1 - 1e-9) or pts[-1][0] > hi * (1 + 1e-9):
                out.append(f"profile band [{pts[0][0]:g}, {pts[-1][0]:g}] Hz outside "
                           f"[{lo:g}, {hi:g}] Hz")
            if self.vel_max is not None and k * s * v0 > self.vel_max * (1 + 1e-9):
                out.append(f"{k:g} x rms velocity {k * s * v0:.4g} m/s above {self.vel_max:.4g} m/s")
            if self.disp_max is not None and k * s * x0 > self.disp_max * (1 + 1e-9):
                out.append(f"{k:g} x rms displacement {k * s * x0:.4g} m above "
                           f"{self.disp_max:.4g} m")
        return out

    def rms_of(self, params: Mapping[str, Any]) -> float | None:
        """The rms a random test runs at (its level, or the declared profile's own)."""
        pts = self.psd.get(str(params.get("profile", "")))
        amp = params.get("amplitude")
        if amp is None and pts is None:
            return None
        return random_rms(None if amp is None else float(amp), params.get("qualifier"),
                          pts or [(1.0, 1.0)])


def parse_profiles(table: Any, where: str) -> dict[str, int]:
    """``profiles = { nav = 3 }``: random profile names -> the controller's stored test numbers."""
    if table is None:
        return {}
    if not isinstance(table, Mapping):
        raise ConfigError(f"{where}.profiles: expected a table of name = test number")
    out = {}
    for name, slot in table.items():
        if isinstance(slot, bool) or not isinstance(slot, int) or slot < 0:
            raise ConfigError(f"{where}.profiles.{name}: expected a test number >= 0, got {slot!r}")
        out[str(name)] = slot
    return out


class ScpiShaker(RunAbortController):
    """One vibration controller driven through a dialect of kind ``shaker``.

    Parameters
    ----------
    resource : str or ScpiTransport
        VISA resource (``TCPIP::10.0.0.7::5025::SOCKET``) or an open transport.
    dialect : str, dict or DialectSpec
        ``"generic-vcs"``, an inline table or a spec.
    limits : ShakerLimits
        Envelope checked before any command.
    profiles : mapping of str to int
        Random profile names -> stored test numbers.
    clock, time_scale :
        Clock of every device-side wait.
    level_timeout : float, optional
        Device seconds for the level to be reached (dialect option ``level_timeout_s``).
    """

    OUTPUT, ALARM_CAUSE = "drive", "a shaker limit"

    def __init__(self, resource: str | ScpiTransport, dialect: str | DialectSpec | dict = "generic-vcs",
                 *, limits: ShakerLimits, profiles: Mapping[str, int] | None = None,
                 clock: Any = None, time_scale: float = 1.0, rig: str = "", retries: int = 2,
                 timeout: float | None = None, level_timeout: float | None = None) -> None:
        self.io = bind(resource, dialect, rig=rig, retries=retries, timeout=timeout)
        self.dialect, self.transport, self.rig = self.io.d, self.io.t, self.io.rig
        self.limits, self.profiles = limits, dict(profiles or {})
        self.clock = make_clock(clock, time_scale)
        opt = self.dialect.options
        self.level_timeout = float(level_timeout if level_timeout is not None
                                   else opt.get("level_timeout_s", 60.0))
        self.poll = float(opt.get("poll_s", 0.1))
        self.active: str | None = None
        self.control_level: float | None = None  # last control-accelerometer readback, SI

    # ------------------------------------------------------------------ lifecycle
    # ------------------------------------------------------------------ Exciter protocol
    def excite(self, kind: str, params: Mapping[str, Any]) -> None:
        """Start ``kind`` (sine, sweep, random, shock; ``off``) with SI ``params``."""
        if kind == "off":
            self.off()
            return
        missing = [v for v in KIND_VERBS.get(kind, ("?",)) if not self.io.has(v)]
        if kind not in KIND_VERBS or missing:
            raise CapabilityError(f"{self.rig}: dialect '{self.dialect.name}' cannot '{kind}'"
                                  + (f" (no {', '.join(missing)})" if kind in KIND_VERBS else ""),
                                  rig=self.rig, command=kind, status="capability")
        slot = self._slot(params) if kind == "random" else None
        bad = self.limits.violations(kind, params)
        if bad:  # nothing has been sent
            raise CapabilityError(f"{self.rig}: {kind} refused before sending: {'; '.join(bad)}",
                                  rig=self.rig, command=kind, status="envelope")
        if self.active is not None:  # a controller runs one test at a time: end the last
            self.off()
        getattr(self, f"_{kind}")(params, slot)
        self.active = kind if kind != "shock" else None

    def _slot(self, params: Mapping[str, Any]) -> int:
        name = str(params.get("profile", ""))
        if name not in self.profiles:
            raise CapabilityError(f"{self.rig}: random profile '{name}' is not a stored test of "
                                  f"the controller (driver.profiles: "
                                  f"{', '.join(self.profiles) or 'none'})", rig=self.rig,
                                  command="random", status="profile")
        return self.profiles[name]

    def _sine(self, p: Mapping[str, Any], _slot: Any) -> None:
        self.io.send("set_frequency", float(p["frequency"]))
        self.io.send("set_level", peak_of(p))
        self.io.send("start_sine")
        self._wait_level("sine")

    def _sweep(self, p: Mapping[str, Any], _slot: Any) -> None:
        self.io.send("set_f_start", float(p["f_start"]))
        self.io.send("set_f_stop", float(p["f_stop"]))
        self.io.send("set_sweep_rate", float(p["sweep_rate"]))
        self.io.send("set_level", peak_of(p))
        self.io.send("start_sweep")
        self._wait_level("sweep")

    def _random(self, p: Mapping[str, Any], slot: int) -> None:
        self.io.send("select_profile", n=slot)
        rms = self.limits.rms_of(p)
        if rms is not None and self.io.has("set_rms"):
            self.io.send("set_rms", rms)
        self.io.send("start_random")
        self._wait_level("random")

    def _shock(self, p: Mapping[str, Any], _slot: Any) -> None:
        shape = str(p.get("shape", "half_sine"))
        if shape == "sawtooth":
            shape = "terminal_peak_sawtooth"
        if shape not in self.dialect.modes:
            raise CapabilityError(f"{self.rig}: dialect '{self.dialect.name}' has no shock "
                                  f"shape '{shape}' (modes: {', '.join(self.dialect.modes)})",
                                  rig=self.rig, command="shock", status="shape")
        self.io.send("shock_shape", mode=shape)
        self.io.send("shock_peak", float(p["peak"]))
        self.io.send("shock_duration", float(p["duration"]))
        self.io.send("start_shock")
        end = self.clock.now() + self.level_timeout
        while True:
            st = self.status()
            if st == "ALARM":
                self._alarm("shock")
            if st in ("DONE", "IDLE"):
                break
            if self.clock.now() > end:
                self._abort_raise("shock", "the pulse was not delivered")
            self.clock.wait(self.poll)
        self._read_back()

    def _wait_level(self, what: str) -> None:
        """Poll until the control loop holds the level (or an alarm, or the timeout)."""
        end = self.clock.now() + self.level_timeout
        while True:
            if self.status() == "ALARM":
                self._alarm(what)
            if self.io.ask_text("level_reached") == "1":
                break
            if self.clock.now() > end:
                self._abort_raise(what, f"level not reached within {self.level_timeout:g} s")
            self.clock.wait(self.poll)
        self._read_back()

    def _read_back(self) -> None:
        if self.io.has("read_control"):
            self.control_level = self.io.ask_value("read_control")

    def _alarm(self, what: str) -> None:
        try:
            self.io.check_errors(command=what)  # the controller's reason, if it queued one
        except RigError as e:
            self._abort_raise(what, str(e).split(": ", 1)[-1])
        self._abort_raise(what, "the controller aborted the drive (ALARM)")

    # ------------------------------------------------------------------ status
    def read_control(self) -> float:
        """The control accelerometer's level now, SI (peak for sine and sweep, rms random)."""
        self.control_level = self.io.ask_value("read_control")
        return self.control_level


def make_shaker(device: Mapping[str, Any], binding: Mapping[str, Any], spec: DialectSpec,
                resource: str, where: str, **common: Any) -> ScpiShaker:
    """The driver of a rig-file shaker table (``make_driver`` calls it for kind ``shaker``)."""
    limits = ShakerLimits.from_device(device, where)
    profiles = parse_profiles(binding.get("profiles"), f"{where}.driver")
    return ScpiShaker(resource, spec, limits=limits, profiles=profiles, **common)


__all__ = ["KIND_VERBS", "ScpiShaker", "ShakerLimits", "make_shaker", "parse_profiles", "peak_of"]
