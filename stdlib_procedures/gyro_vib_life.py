"""``vib.gyro_random_life``: random-vibration life with before/after passport calibrations.

Random life (textbook §3.7, goals 3-4), operating (``operating = true``: output recorded
during the exposure) or not (``operating = false``: the gyro unpowered during it, transport
damage). The pre- and post-calibrations are inner procedure calls
(their results reach the estimator as ``inner``); each passport parameter's change
``post - pre`` carries u = sqrt(u_pre^2 + u_post^2) and is flagged ``changed`` when it exceeds
U = 2u. Records of the exposure (before / during / after, per axis) give the vibration-induced
shift of the mean output and the noise during the vibration.
"""

from __future__ import annotations

import dataclasses
import math
from typing import Any, Mapping, Sequence

import numpy as np

from inertest_dsl.errors import ProcedureError
from inertest_dsl.estimates import Column, Estimate, Param, ParameterEstimate, \
    register_estimator

from . import _floated as F
from ._result import param

LIFE = "vib.gyro_random_life"
G_N = 9.80665

LIFE_OUT = {**{f"delta_{n}": F.UNITS[n] for n in F.NAMES},
            "vib_shift": "rad/s", "vib_noise_ratio": "1", "g_rms": "m/s^2"}


def _pair(inner: Sequence, proc: str):
    if len(inner) < 2:
        raise ProcedureError(f"{proc} needs the pre- and post-calibration results (two inner "
                             f"calls); got {len(inner)}")
    return inner[0][1], inner[-1][1]


@register_estimator(
    LIFE, outputs=LIFE_OUT,
    columns={"state": Column("'before', 'during' or 'after' the exposure", None, True),
             "axis": Column("exposure axis of the case (I, O, S)"),
             "level": Column("rms level of the random vibration", "acceleration"),
             "i_tm": Column("mean torquer current", "current", True),
             "i_tm_u": Column("its standard uncertainty", "current"),
             "n": Column("samples in the record", "dimensionless")},
    params={"torquer_scale": Param("torquer conversion S_TM = -k_TM/H [rad/s/A]",
                                   "torquer_scale"),
            "operating": "gyro on and recorded during the exposure (default true); false: "
                         "unpowered, no exposure records",
            "level": Param("rms level of the exposure [m/s^2] (g_rms without records)",
                           "acceleration"),
            "inner": "the pre- and post-calibration results (set by the executor)"})
def random_life(rows, *, torquer_scale: float | None = None, operating: bool = True,
                level: float | None = None, inner: Sequence = ()) -> Estimate:
    """Passport-parameter changes post minus pre with their significance; operating: the
    vibration-induced shift and noise ratio of the exposure records; the rms level."""
    proc = LIFE
    rows = list(rows)
    if not operating and rows:
        raise ProcedureError(f"{proc}: operating = false records no output during the "
                             f"exposure, got {len(rows)} exposure records")
    est = _changes(inner, proc)
    params = dict(est.parameters)
    if rows and torquer_scale:
        params.update(_exposure(rows, torquer_scale))
    if "g_rms" not in params and level is not None:
        if not (math.isfinite(level) and level > 0):
            raise ProcedureError(f"{proc}: the exposure level must be positive, got {level}")
        params["g_rms"] = param("g_rms", float(level), 0.0, "m/s^2", flags=("statistic",))
    return dataclasses.replace(est, parameters=params)


def _changes(inner: Sequence, proc: str) -> Estimate:
    """post - pre of every common passport parameter, u = hypot(u_pre, u_post), ``changed``
    when |post - pre| > 2u."""
    pre, post = _pair(inner, proc)
    params: dict[str, ParameterEstimate] = {}
    changed, warn = [], []
    if pre.procedure != post.procedure:
        warn.append(f"pre- and post-calibration differ ({pre.procedure} / {post.procedure}): "
                    "the changes compare different procedures")
    for n in F.NAMES:
        a, b = pre.parameters.get(n), post.parameters.get(n)
        if a is None or b is None:
            continue
        d = b.value - a.value
        u = math.hypot(a.u, b.u)
        flags = ("changed",) if u > 0 and abs(d) > 2 * u else ()
        if flags:
            changed.append(n)
        params[f"delta_{n}"] = ParameterEstimate(name=f"delta_{n}", value=float(d), u=float(u),
                                                 unit=a.unit, dof=None, flags=flags)
    if not params:
        raise ProcedureError(f"{proc}: the calibrations have no passport parameter in common")
    flags = ("changed",) if changed else ()
    return Estimate(procedure=proc, parameters=params, flags=flags, warnings=tuple(warn),
                    extra={"changed": changed, "pre": pre.procedure, "post": post.procedure})


def _exposure(rows: list, torquer_scale: float) -> dict[str, ParameterEstimate]:
    """The operating exposure: mean shift during minus before, noise ratio, rms level."""
    params: dict[str, ParameterEstimate] = {}
    y = np.array([torquer_scale * float(r["i_tm"]) for r in rows])
    u = np.array([abs(torquer_scale) * float(r.get("i_tm_u", 0.0) or 0.0) for r in rows])
    st = [str(r.get("state", "")).strip() for r in rows]
    pairs = [(j, next((k for k in range(j - 1, -1, -1) if st[k] == "before"), None))
             for j in range(len(rows)) if st[j] == "during"]
    pairs = [(j, k) for j, k in pairs if k is not None]
    if pairs:
        d = np.array([y[j] - y[k] for j, k in pairs])
        ud = np.array([math.hypot(u[j], u[k]) for j, k in pairs])
        w = 1 / np.where(ud > 0, ud, 1.0) ** 2
        m = float(np.sum(w * d) / np.sum(w))
        params["vib_shift"] = param("vib_shift", m, float(1 / math.sqrt(np.sum(w))),
                                    "rad/s")
        ratio = [u[j] / u[k] for j, k in pairs if u[k] > 0]
        if ratio:
            params["vib_noise_ratio"] = param("vib_noise_ratio", float(np.mean(ratio)), 0.0,
                                              "1", flags=("statistic",))
    lv = [float(r.get("level", 0.0) or 0.0) for r, s in zip(rows, st) if s == "during"]
    if lv:
        params["g_rms"] = param("g_rms", max(lv), 0.0, "m/s^2", flags=("statistic",))
    return params
