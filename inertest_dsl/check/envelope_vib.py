"""Shaker envelope of sine, sweep, random and shock steps (E209, E246, W247).

With m the moving mass (``moving_mass``: armature + fixture + DUT) and k = 3 the drive clipping:

* sine at f, and a sweep at both ends: x = a/(2 pi f)^2 <= displacement, v = a/(2 pi f) <= velocity,
  F = m a <= force;
* random: a_rms from the profile (or its ``at`` level), sigma_v^2 = int S/(2 pi f)^2 df,
  sigma_x^2 = int S/(2 pi f)^4 df; k a_rms <= acceleration, k sigma_v <= velocity,
  k sigma_x <= displacement, m a_rms <= 0.3 force (the random force rating of a sine-rated
  shaker), the profile band within the frequency range;
* shock: m a_peak <= force and the velocity change of the pulse <= velocity.
"""

from __future__ import annotations

import math

from ..errors import ConfigError
from ..psd_profile import PSD_PREFIX, parse_psd, psd_moments, random_rms

CLIP_SIGMA = 3.0
RANDOM_FORCE_RATIO = 0.3
_DV = {"half_sine": 2 / math.pi, "terminal_peak_sawtooth": 0.5, "sawtooth": 0.5,
       "trapezoid": 0.9}


def _peak(p: dict) -> float | None:
    a = p.get("amplitude")
    if not isinstance(a, float):
        return None
    q = p.get("qualifier")
    return a * math.sqrt(2) if q == "rms" else a / 2 if q == "pkpk" else a


def _sine_at(c, f: float, a: float, operand: str) -> None:
    env = c.env
    w = 2 * math.pi * f
    if w <= 0:
        return
    if "displacement" in env and a / w ** 2 > env["displacement"] * (1 + 1e-9):
        c.limit("E209", f"the displacement amplitude at {f:.6g} Hz", a / w ** 2, "length",
                "displacement", operand)
    if "velocity" in env and a / w > env["velocity"] * (1 + 1e-9):
        c.limit("E209", f"the velocity amplitude at {f:.6g} Hz", a / w, "velocity", "velocity",
                operand)
    m = env.get("moving_mass")
    if m and "force" in env and m * a > env["force"] * (1 + 1e-9):
        c.limit("E209", "the force (moving mass x acceleration)", m * a, "force", "force",
                "amplitude")


def shaker(c, step) -> None:
    """The rule for one ``Excite`` step of a shaker (called by the envelope's ``excite``)."""
    p, env = step.params, c.env
    if step.kind in ("sine", "sweep"):
        a = _peak(p)
        if a is None:
            return
        fs = [p.get("frequency")] if step.kind == "sine" else [p.get("f_start"), p.get("f_stop")]
        for key, f in zip(("frequency",) if step.kind == "sine" else ("f_start", "f_stop"), fs):
            if isinstance(f, float):
                _sine_at(c, f, a, key)
    elif step.kind == "random":
        _random(c, p)
    elif step.kind == "shock":
        peak, T = p.get("peak"), p.get("duration")
        m = env.get("moving_mass")
        if isinstance(peak, float) and m and "force" in env and m * peak > env["force"]:
            c.limit("E209", "the shock force (moving mass x peak)", m * peak, "force", "force",
                    "peak")
        k = _DV.get(str(p.get("shape")))
        if isinstance(peak, float) and isinstance(T, float) and k and "velocity" in env \
                and k * peak * T > env["velocity"] * (1 + 1e-9):
            c.limit("E209", "the velocity change of the pulse", k * peak * T, "velocity",
                    "velocity", "duration")


def _random(c, p: dict) -> None:
    env = c.env
    name = str(p.get("profile", ""))
    params = c.rig.devices[c.device_id].parameters
    text = params.get(PSD_PREFIX + name)
    where = c.rig.where("devices", c.device_id, "parameters")
    if not isinstance(text, str) and c.rig.devices[c.device_id].driver is not None:
        return  # a driver-bound controller: E361/E363 say it (check/shaker_driver.py)
    if not isinstance(text, str):
        known = sorted(k[len(PSD_PREFIX):] for k, v in params.items()
                       if k.startswith(PSD_PREFIX) and isinstance(v, str))
        if not known:  # the profiles live in the vibration controller: nothing to check here
            c.sink.warning("W247", f"role '{c.role}' (device '{c.device_id}') declares no random "
                                   f"profiles: the envelope of profile '{name}' is not checked "
                                   f"(declare parameters.{PSD_PREFIX}{name} = \"f1 S1, f2 S2, "
                                   f"...\" in {where})", c.span("profile"))
            return
        c.sink.error("E246", f"role '{c.role}' (device '{c.device_id}') has no random profile "
                             f"'{name}': declare parameters.{PSD_PREFIX}{name} = \"f1 S1, f2 S2, "
                             f"...\" (Hz, g^2/Hz) in {where}"
                             + (f" (known: {', '.join(known)})" if known else ""),
                     c.span("profile"))
        return
    try:
        pts = parse_psd(text, f"parameters.{PSD_PREFIX}{name}")
    except ConfigError as e:
        c.sink.error("E246", f"{e} ({where})", c.span("profile"))
        return
    a0, v0, x0 = psd_moments(pts)
    amp = p.get("amplitude")
    rms = random_rms(amp if isinstance(amp, float) else None, p.get("qualifier"), pts)
    s = rms / a0
    k = CLIP_SIGMA
    if "frequency" in env:
        lo, hi = env["frequency"]
        if pts[0][0] < lo - 1e-9 or pts[-1][0] > hi + 1e-9:
            c.range("E209", "the profile band edge", pts[0][0] if pts[0][0] < lo else pts[-1][0],
                    "frequency", "frequency", "profile")
    if "acceleration" in env and k * rms > env["acceleration"] * (1 + 1e-9):
        c.limit("E209", f"the drive peak ({k:g} x rms acceleration)", k * rms, "acceleration",
                "acceleration", "amplitude" if amp is not None else "profile")
    if "velocity" in env and k * s * v0 > env["velocity"] * (1 + 1e-9):
        c.limit("E209", f"{k:g} x rms velocity", k * s * v0, "velocity", "velocity", "profile")
    if "displacement" in env and k * s * x0 > env["displacement"] * (1 + 1e-9):
        c.limit("E209", f"{k:g} x rms displacement", k * s * x0, "length", "displacement",
                "profile")
    m = env.get("moving_mass")
    if m and "force" in env and m * rms > RANDOM_FORCE_RATIO * env["force"] * (1 + 1e-9):
        c.sink.error("E209", f"the rms force {m * rms:.4g} N (moving mass x rms acceleration) "
                             f"exceeds the random rating {RANDOM_FORCE_RATIO:g} x force = "
                             f"{RANDOM_FORCE_RATIO * env['force']:.4g} N of role '{c.role}' "
                             f"(device '{c.device_id}' in {c.where('force')})",
                     c.span("amplitude" if amp is not None else "profile"))


__all__ = ["shaker"]
