"""``vib.gyro_random_life`` and ``vib.gyro_resonance_sweep``: random-vibration life with
before/after passport calibrations, and the resonance search by stepped sine.

Random life (textbook §3.7, goals 3-4): the pre- and post-calibrations are inner procedure calls
(their results reach the estimator as ``inner``); each passport parameter's change
``post - pre`` carries u = sqrt(u_pre^2 + u_post^2) and is flagged ``changed`` when it exceeds
U = 2u. Records of the exposure (before / during / after, per axis) give the vibration-induced
shift of the mean output and the noise during the vibration.

Resonance sweep (textbook §3.7, goal 1): stepped-sine dwells of the tracking-filter phasor of
the gyro rate (``vib_re``, ``vib_im``) over the control level give H_gyro(f) per orientation; a
local maximum of |H| above 3 x the median is a resonance, fitted with a sum of second-order
modes and a constant (complex least squares): f_n, gain, Q; the resonance-free bands are the
complement of f_n (1 +- 2/Q).
"""

from __future__ import annotations

import math
from typing import Any, Mapping, Sequence

import numpy as np

from inertest_dsl.errors import ProcedureError
from inertest_dsl.estimates import Column, Estimate, Param, ParameterEstimate, \
    register_estimator

from . import _floated as F
from ._result import param

LIFE = "vib.gyro_random_life"
SWEEP = "vib.gyro_resonance_sweep"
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
            "inner": "the pre- and post-calibration results (set by the executor)"})
def random_life(rows, *, torquer_scale: float | None = None, inner: Sequence = ()) -> Estimate:
    """Passport-parameter changes post minus pre with their significance, the vibration-induced
    shift and noise ratio of the operating exposure, and the rms level."""
    pre, post = _pair(inner, LIFE)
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
        raise ProcedureError(f"{LIFE}: the calibrations have no passport parameter in common")
    rows = list(rows)
    if rows and torquer_scale:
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
        lv = [float(r.get("level", 0.0) or 0.0) for r in rows if st[rows.index(r)] == "during"]
        if lv:
            params["g_rms"] = param("g_rms", max(lv), 0.0, "m/s^2", flags=("statistic",))
    flags = ("changed",) if changed else ()
    return Estimate(procedure=LIFE, parameters=params, flags=flags, warnings=tuple(warn),
                    extra={"changed": changed, "pre": pre.procedure, "post": post.procedure})


# ---------------------------------------------------------------- resonance sweep
def _modes(f: np.ndarray, x: np.ndarray, m: int) -> np.ndarray:
    """c0 + sum_k c_k / (1 - r^2 + i r / Q_k), x = [c0, (c, fn, Q) per mode]."""
    H = np.full(f.shape, x[0], dtype=complex)
    for k in range(m):
        c, fn, Q = x[1 + 3 * k: 4 + 3 * k]
        r = f / fn
        H = H + c / (1 - r * r + 1j * r / Q)
    return H


def fit_modes(f: np.ndarray, H: np.ndarray, peaks: Sequence[int]):
    """Complex least squares of the modal model; start values from the peaks (f_n at the
    peak, Q from the half-power width, c from the peak's imaginary part)."""
    from scipy.optimize import least_squares

    x0 = [float(np.median(H.real))]
    for p in peaks:
        mag = np.abs(H)
        half = mag[p] / math.sqrt(2)
        lo = p
        while lo > 0 and mag[lo] > half:
            lo -= 1
        hi = p
        while hi < len(f) - 1 and mag[hi] > half:
            hi += 1
        width = max(f[hi] - f[lo], 1e-9 * f[p])
        Q = max(f[p] / width, 0.6)
        c = -float(H[p].imag) / Q
        x0 += [c, float(f[p]), Q]
    scale = np.abs(np.asarray(x0)) + 1e-300

    def res(z):
        Hm = _modes(f, z * scale, len(peaks))
        d = (Hm - H) / (np.max(np.abs(H)) or 1.0)
        return np.concatenate([d.real, d.imag])

    sol = least_squares(res, np.ones(len(x0)), xtol=1e-15, ftol=1e-15, gtol=1e-15,
                        method="lm", max_nfev=4000)
    x = sol.x * scale
    dof = max(len(sol.fun) - len(x), 1)
    s2 = float(sol.fun @ sol.fun) / dof  # residual variance in the normalised units
    try:
        cov = np.linalg.inv(sol.jac.T @ sol.jac) * s2 * np.outer(scale, scale)
    except np.linalg.LinAlgError:
        cov = np.full((len(x), len(x)), np.nan)
    return x, cov


SWEEP_OUT = {"resonance_count": "1", "resonance_f_1": "Hz", "resonance_q_1": "1",
             "resonance_gain_1": "rad/s/(m/s^2)", "resonance_f_2": "Hz", "resonance_q_2": "1",
             "resonance_gain_2": "rad/s/(m/s^2)", "resonance_free_low": "Hz",
             "resonance_free_high": "Hz"}


@register_estimator(
    SWEEP, outputs=SWEEP_OUT,
    columns={"orientation": Column("vibration axis of the case (I, O, S)", None, True),
             "freq": Column("drive frequency", "frequency", True),
             "level": Column("control level (peak)", "acceleration", True),
             "vib_re": Column("tracking-filter in-phase rate", "angular_rate", True),
             "vib_im": Column("tracking-filter quadrature rate", "angular_rate", True)},
    params={"peak_ratio": "a resonance's |H| over the median |H|, default 3",
            "service_band": "the service vibration band [Hz, Hz] (flag a resonance in it)"})
def resonance_sweep(rows, *, peak_ratio: float = 3.0,
                    service_band: Sequence[float] = ()) -> Estimate:
    """Resonances per orientation (f_n, gain, Q from a modal fit of H_gyro(f)) and the
    resonance-free band around the lowest one, intersected across orientations."""
    rows = list(rows)
    if not rows:
        raise ProcedureError(f"{SWEEP}: no dwells")
    found: list[dict[str, Any]] = []
    frf: dict[str, Any] = {}
    for o in sorted({str(r.get("orientation")) for r in rows}):
        k = sorted((r for r in rows if str(r.get("orientation")) == o),
                   key=lambda r: float(r["freq"]))
        f = np.array([float(r["freq"]) for r in k])
        A = np.array([float(r["level"]) for r in k])
        if np.any(A <= 0):
            raise ProcedureError(f"{SWEEP}: a dwell without a vibration level")
        H = np.array([complex(float(r["vib_re"]), float(r["vib_im"])) for r in k]) / A
        frf[o] = {"f": f.tolist(), "re": H.real.tolist(), "im": H.imag.tolist()}
        mag = np.abs(H)
        med = float(np.median(mag))
        peaks = [j for j in range(1, len(f) - 1) if mag[j] >= mag[j - 1] and mag[j] > mag[j + 1]
                 and mag[j] > peak_ratio * med]
        if not peaks:
            continue
        x, cov = fit_modes(f, H, peaks)
        for m in range(len(peaks)):
            c, fn, Q = x[1 + 3 * m: 4 + 3 * m]
            u = [math.sqrt(max(cov[1 + 3 * m + j, 1 + 3 * m + j], 0.0))
                 for j in range(3)] if np.all(np.isfinite(cov)) else [0.0] * 3
            found.append({"orientation": o, "f_n": float(fn), "Q": float(abs(Q)),
                          "gain": float(abs(c) * abs(Q)), "c": float(c), "u": u})
    found.sort(key=lambda d: d["f_n"])
    params: dict[str, ParameterEstimate] = {
        "resonance_count": param("resonance_count", float(len(found)), 0.0, "1",
                                 flags=("statistic",))}
    for j, d in enumerate(found[:2], 1):
        params[f"resonance_f_{j}"] = param(f"resonance_f_{j}", d["f_n"], d["u"][1], "Hz")
        params[f"resonance_q_{j}"] = param(f"resonance_q_{j}", d["Q"], d["u"][2], "1")
        params[f"resonance_gain_{j}"] = param(f"resonance_gain_{j}", d["gain"],
                                              d["u"][0] * d["Q"], "rad/s/(m/s^2)")
    bands = [(d["f_n"] * (1 - 2 / d["Q"]), d["f_n"] * (1 + 2 / d["Q"])) for d in found]
    warn = []
    if found:
        params["resonance_free_low"] = param("resonance_free_low", max(bands[0][0], 0.0), 0.0,
                                             "Hz", flags=("statistic",))
        params["resonance_free_high"] = param("resonance_free_high", bands[0][1], 0.0, "Hz",
                                              flags=("statistic",))
    if len(service_band) == 2:
        lo, hi = sorted(float(v) for v in service_band)
        for d in found:
            if lo <= d["f_n"] <= hi:
                warn.append(f"resonance at {d['f_n']:.4g} Hz ({d['orientation']}) lies in the "
                            "service band: vibration isolation needed")
    return Estimate(procedure=SWEEP, parameters=params, warnings=tuple(warn),
                    extra={"resonances": found, "excluded_bands": bands, "frf": frf})
