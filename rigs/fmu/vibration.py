"""Shaker and acoustic exciters of the FMU rig, and what they feed the DUT models.

:class:`FmuShaker` (Exciter over the ``shaker`` FMU) and :class:`FmuAcoustic` (Exciter over the
``acoustic_chamber`` FMU) turn ``sine``/``sweep``/``random``/``shock``/``level``/``off`` into FMU
commands. The equipment FMUs resolve the controller, plant and limits to amplitudes; the time
history at the DUT is synthesised inside the instrument FMU (``accel_single_axis``, sub-stepped in
C), so the rig only forwards a compact description after each equipment step: the drive law, the
true table level, the shaker axis in body axes (from the positioner pose: a vertical shaker
vibrates along *up*, a slip table along its declared level-frame ``axis``), the transverse motion,
the fixture resonance and the control-channel errors.

A sine or sweep command returns when the controller reports the level reached (the shaker
``sine_dwell`` semantics); a limit hit on the way is a :class:`RigError`, and the run's safe
state switches the excitation off. Random profiles are device parameters
``psd_<name> = "f1 S1, f2 S2, ..."`` (Hz, g^2/Hz, log-log interpolation).
"""

from __future__ import annotations

import math
from typing import TYPE_CHECKING, Any, Mapping

import numpy as np

from inertest_dsl.errors import RigError
from inertest_dsl.psd_profile import PSD_PREFIX, parse_psd, random_rms
from inertest_dsl.rigfile import Device

from .exciters import FmuExciter, register_exciter
from .slave import FmuInstance

if TYPE_CHECKING:
    from .rig import FmuRig

LEVEL_TIMEOUT = 60.0  # s of virtual time for the controller to reach the level
_MODE = {"sine": 1, "sweep": 2, "random": 3, "shock": 4}
_SHOCK = {"half_sine": 3, "terminal_peak_sawtooth": 4, "sawtooth": 4, "trapezoid": 5}


def shock_span(T: float) -> float:
    """Time a shock pulse of length ``T`` takes with its ring-down (the excitation then ends)."""
    return 3.0 * T + 0.01


def _peak(params: Mapping[str, Any]) -> float:
    a = float(params.get("amplitude") or 0.0)
    q = params.get("qualifier")
    return a * math.sqrt(2) if q == "rms" else a / 2 if q == "pkpk" else a


@register_exciter("shaker")
class FmuShaker(FmuExciter):
    """Exciter over the ``shaker`` FMU: sine, sweep, random, shock."""

    kinds = ("sine", "sweep", "random", "shock")
    settle_timeout = LEVEL_TIMEOUT

    def __init__(self, rig: "FmuRig", dev_id: str, device: Device, fmu: FmuInstance,
                 start: Mapping[str, Any]) -> None:
        self._read = fmu.getter("true_a", "meas_a", "cur_freq", "cross_1", "cross_2",
                                "ctrl_gain", "sts_level_reached", "sts_alarm", "disp_pk",
                                "vel_pk", "force_pk")
        horizontal = device.spindle == "horizontal"
        axis = np.array(device.axis if device.axis is not None else
                        ((1.0, 0.0, 0.0) if horizontal else (0.0, 0.0, 1.0)), dtype=float)
        self.axis_l = axis / np.linalg.norm(axis)
        ref = np.array([0.0, 0.0, 1.0]) if abs(self.axis_l[2]) < 0.9 else np.array([0.0, 1.0, 0.0])
        p1 = np.cross(self.axis_l, ref)
        p1 /= np.linalg.norm(p1)
        self.perp = (p1, np.cross(self.axis_l, p1))
        self.cmd: dict[str, Any] = {"vib_kind": 0}
        self.values: list[float] = []
        self.log: list[dict[str, Any]] = []
        super().__init__(rig, dev_id, device, fmu, start)

    @classmethod
    def start_values(cls, device: Device, seed: int) -> dict[str, Any]:
        """Envelope limits as the model's limits (the controller holds the drive at them)."""
        env = device.envelope
        out: dict[str, Any] = {"par_rng_seed": seed}
        for key, par in (("force", "par_F_max"), ("displacement", "par_x_max"),
                         ("velocity", "par_v_max")):
            if key in env:
                out[par] = float(env[key])
        return out

    # ---------------------------------------------------------------- commands
    def _command(self, kind: str, set_: dict[str, Any], dut: dict[str, Any],
                 params: Mapping[str, Any]) -> None:
        t0 = self.rig.t
        self.fmu.set(cmd_mode=_MODE[kind], cmd_t0=t0, **set_)
        self.cmd = {"vib_t0": t0, "vib_sweep_k": 0.0, "vib_f_end": 0.0, "vib_psd_n": 0,
                    "vib_pulse_T": 0.0, **dut}
        self.version += 1
        self.log.append({"t": t0, "kind": kind, **{k: v for k, v in params.items()
                                                    if isinstance(v, (int, float, str))}})

    def begin(self, kind: str, params: Mapping[str, Any]) -> None:
        """Command ``kind`` without waiting (what a controller's remote command does): the
        blocking statements below and the virtual lab's shaker simulator share it."""
        if kind == "sine":
            f = float(params["frequency"])
            self._command("sine", {"cmd_freq": f, "cmd_level": _peak(params), "cmd_sweep_k": 0.0,
                                   "cmd_f_end": 0.0}, {"vib_kind": 1, "vib_freq": f}, params)
        elif kind == "sweep":
            f1, f2 = float(params["f_start"]), float(params["f_stop"])
            k = math.log(2.0) * float(params["sweep_rate"]) * (1.0 if f2 >= f1 else -1.0)
            self._command("sweep", {"cmd_freq": f1, "cmd_sweep_k": k, "cmd_f_end": f2,
                                    "cmd_level": _peak(params)},
                          {"vib_kind": 1, "vib_freq": f1, "vib_sweep_k": k, "vib_f_end": f2},
                          params)
        elif kind == "random":
            name = str(params.get("profile", ""))
            text = self.device.parameters.get(PSD_PREFIX + name)
            if not isinstance(text, str):
                raise RigError(f"{self.id}: no random profile '{name}' (declare "
                               f"parameters.{PSD_PREFIX}{name} in the rig file)", rig="fmu",
                               command="random", status="profile")
            pts = parse_psd(text, f"devices.{self.id}.parameters.{PSD_PREFIX}{name}")
            rms = random_rms(params.get("amplitude"), params.get("qualifier"), pts)
            dut: dict[str, Any] = {"vib_kind": 2, "vib_psd_n": len(pts)}
            for i, (f, s) in enumerate(pts, 1):
                dut[f"vib_psd_f_{i}"], dut[f"vib_psd_S_{i}"] = f, s
            self._command("random", {"cmd_level": rms, "cmd_freq": 0.0}, dut, params)
        elif kind == "shock":
            shape = str(params.get("shape", "half_sine"))
            if shape not in _SHOCK:
                raise RigError(f"{self.id}: unknown shock shape '{shape}' (known: "
                               f"{', '.join(sorted(_SHOCK))})", rig="fmu", command="shock",
                               status="shape")
            self._command("shock", {"cmd_level": float(params["peak"]), "cmd_freq": 0.0},
                          {"vib_kind": _SHOCK[shape], "vib_pulse_T": float(params["duration"])},
                          params)
        else:
            raise RigError(f"{self.id}: cannot '{kind}'", rig="fmu", command=kind,
                           status="capability")
        self.active = True
        self.version += 1

    def _sine(self, params: Mapping[str, Any]) -> None:
        self.begin("sine", params)
        self._settle("sine: level")
        self._converge()

    def _sweep(self, params: Mapping[str, Any]) -> None:
        self.begin("sweep", params)
        self._settle("sweep: level")
        self._converge()

    def _random(self, params: Mapping[str, Any]) -> None:
        self.begin("random", params)
        self.rig.advance(0.01, 0.01)

    def _shock(self, params: Mapping[str, Any]) -> None:
        self.begin("shock", params)
        T = float(params["duration"])
        self.rig.advance(shock_span(T), max(T, 1e-3))
        self.off()

    def _converge(self, max_time: float = 5.0) -> None:
        """Hold until the control loop has converged (its level stops changing over a span
        longer than one drive update, every ``par_n_cycles`` cycles of the drive)."""
        t0 = self.rig.t
        n_cycles = max(float(self.fmu.get("par_n_cycles")[0]), 1.0)
        f = float(self.values[2])
        span = max(0.05, 1.5 * n_cycles / f) if f > 0.0 else 0.05
        while self.rig.t - t0 < max_time:
            a = self.values[0]
            self.rig.advance(span, 0.05)
            if abs(self.values[0] - a) <= 1e-13 * max(abs(a), 1e-300):
                return

    def settled(self) -> bool:
        if len(self.values) > 7 and self.values[7]:
            raise RigError(f"{self.id}: a shaker limit was reached (force, stroke, velocity or "
                           f"amplifier) at {self.values[2]:.4g} Hz; level held at "
                           f"{self.values[1]:.4g} m/s^2", rig="fmu", command="excite",
                           status="limit")
        return bool(self.values[6])

    def off(self) -> None:
        self.fmu.set(cmd_mode=0, cmd_level=0.0, cmd_t0=self.rig.t)
        if self.cmd.get("vib_kind"):
            _to_duts(self.rig, {"vib_kind": 0})
        self.cmd = {"vib_kind": 0}
        self.active = False
        self.version += 1

    # ---------------------------------------------------------------- rig side
    def refresh(self) -> None:
        v = list(self._read())
        if not self.values or v[0] != self.values[0] or v[5] != self.values[5]:
            self.version += 1
        self.values = v

    def dut_inputs(self, C_b_l: np.ndarray) -> dict[str, float]:
        v: dict[str, Any] = {k: self.cmd.get(k, 0) for k in ("vib_kind", "vib_t0", "vib_freq",
                                                            "vib_sweep_k", "vib_f_end",
                                                            "vib_psd_n", "vib_pulse_T")}
        if not v["vib_kind"]:
            return {}  # another shaker of the rig may be driving the DUT
        v.update({k: x for k, x in self.cmd.items() if k.startswith("vib_psd_")})
        a_b = self.axis_l @ C_b_l
        cr = (self.values[3] * self.perp[0] + self.values[4] * self.perp[1]) @ C_b_l
        par = self.start
        v.update(vib_amp=float(self.values[0]), vib_dir_b_x=float(a_b[0]),
                 vib_dir_b_y=float(a_b[1]), vib_dir_b_z=float(a_b[2]),
                 vib_cross_b_x=float(cr[0]), vib_cross_b_y=float(cr[1]),
                 vib_cross_b_z=float(cr[2]), vib_fix_fn=float(par.get("par_fix_fn", 0.0)),
                 vib_fix_q=float(par.get("par_fix_q", 0.0)),
                 vib_ctrl_gain=float(self.values[5]),
                 vib_ctrl_phase=float(par.get("par_ctrl_phase_error", 0.0)),
                 vib_ctrl_noise=float(par.get("par_ctrl_noise", 0.0)))
        return v

    def status(self) -> dict[str, float]:
        """Control level, frequency and the plant amplitudes (the controller's read-back)."""
        names = ("true_a", "meas_a", "cur_freq", "cross_1", "cross_2", "ctrl_gain",
                 "level_reached", "alarm", "disp_pk", "vel_pk", "force_pk")
        return dict(zip(names, map(float, self.values)))


@register_exciter("acoustic_chamber")
class FmuAcoustic(FmuExciter):
    """Exciter over the ``acoustic_chamber`` FMU: ``level`` and ``off``."""

    kinds = ("level",)
    settle_timeout = LEVEL_TIMEOUT

    def __init__(self, rig: "FmuRig", dev_id: str, device: Device, fmu: FmuInstance,
                 start: Mapping[str, Any]) -> None:
        self._read = fmu.getter("true_p_rms", "meas_spl", "f_lo", "f_hi", "slope",
                                "sts_spl_stable")
        self.values: list[float] = []
        self.t0 = 0.0
        self.on = False
        self.spectrum: dict[str, float] = {}
        super().__init__(rig, dev_id, device, fmu, start)

    def begin(self, kind: str, params: Mapping[str, Any]) -> None:
        """Command ``level`` without waiting (what a controller's remote command does): the
        blocking statement and the virtual lab's acoustic simulator share it."""
        self.spectrum = spectrum_inputs(params)
        self.fmu.set(cmd_spl=float(params["level"]), **self.spectrum)
        self.t0, self.on = self.rig.t, True
        self.version += 1

    def _level(self, params: Mapping[str, Any]) -> None:
        self.begin("level", params)
        self._settle("level: spl_stable")

    def off(self) -> None:
        self.fmu.set(cmd_spl=0.0)
        if self.on:
            _to_duts(self.rig, {"ac_kind": 0})
        self.on = self.active = False
        self.version += 1

    def settled(self) -> bool:
        return bool(self.values[5])

    def refresh(self) -> None:
        v = list(self._read())
        if not self.values or v[0] != self.values[0]:
            self.version += 1
        self.values = v

    def dut_inputs(self, C_b_l: np.ndarray) -> dict[str, float]:
        if not self.on:
            return {}
        return {"ac_kind": 1, "ac_p": float(self.values[0]),
                "ac_f_lo": float(self.values[2]), "ac_f_hi": float(self.values[3]),
                "ac_slope": float(self.values[4]), "ac_t0": self.t0, **band_psd(self.spectrum)}

    def status(self) -> dict[str, float]:
        return {"true_p_rms": float(self.values[0]), "meas_spl": float(self.values[1])}

    def microphone(self) -> float:
        """The control microphone's overall level now (dB SPL; 0 with the source off)."""
        return float(self.values[1]) if self.on and self.values else 0.0


N_BANDS = 24  # the acoustic_chamber model's band inputs


def spectrum_inputs(params: Mapping[str, Any]) -> dict[str, float]:
    """The acoustic_chamber inputs of a ``level`` statement's spectrum (plan parameters
    ``spectrum_slope`` of a named shape, or ``band_fc`` / ``band_spl``; none: the rig band) and
    of a controller's band edges ``f_lo`` / ``f_hi`` (the virtual lab's simulator)."""
    fc, spl = params.get("band_fc") or [], params.get("band_spl") or []
    out: dict[str, float] = {"cmd_shape": 0.0, "cmd_nbands": float(len(fc)),
                             "cmd_f_lo": float(params.get("f_lo") or 0.0),
                             "cmd_f_hi": float(params.get("f_hi") or 0.0)}
    if params.get("spectrum_slope") is not None and not fc:
        out.update(cmd_shape=1.0, cmd_slope=float(params["spectrum_slope"]))
    if fc:
        out["cmd_band_ratio"] = fc[1] / fc[0] if len(fc) > 1 else 2.0
        for k in range(N_BANDS):
            out[f"cmd_band_fc_{k + 1}"] = float(fc[k]) if k < len(fc) else 0.0
            out[f"cmd_band_spl_{k + 1}"] = float(spl[k]) if k < len(fc) else 0.0
    return out


def band_psd(spectrum: Mapping[str, float]) -> dict[str, float]:
    """The DUT models' band-spectrum inputs from the acoustic_chamber's commanded bands
    (:func:`spectrum_inputs`): the band count, centre ratio, centres and relative pressure PSDs
    [1/Hz: a band's share of p^2 per hertz], constant across each band (edges at fc /
    sqrt(ratio), fc sqrt(ratio)), shared as the band levels share the power; the overall is
    the model's ``ac_p``. No bands: ``ac_nbands`` 0, the power law."""
    n = int(spectrum.get("cmd_nbands", 0.0) or 0)
    if n <= 0:
        return {"ac_nbands": 0.0}
    r = float(spectrum.get("cmd_band_ratio", 2.0))
    fc = [float(spectrum[f"cmd_band_fc_{k + 1}"]) for k in range(n)]
    L = [float(spectrum[f"cmd_band_spl_{k + 1}"]) for k in range(n)]
    w = [10.0 ** ((x - max(L)) / 10.0) for x in L]  # relative to the loudest: no overflow
    bw = math.sqrt(r) - 1.0 / math.sqrt(r)
    out = {"ac_nbands": float(n), "ac_band_ratio": r}
    for k in range(n):
        out[f"ac_band_fc_{k + 1}"] = fc[k]
        out[f"ac_band_S_{k + 1}"] = w[k] / sum(w) / (fc[k] * bw)
    return out


def _to_duts(rig: "FmuRig", values: dict[str, Any]) -> None:
    """Switch an input of every DUT model off at once (the other exciters send nothing)."""
    for inst in rig.instruments.values():
        inst.set_extra(values)


__all__ = ["FmuAcoustic", "FmuShaker", "band_psd", "shock_span", "spectrum_inputs"]
