"""Vibration and acoustic estimators of a single accelerometer (IA = body x).

``vib.accel_rectification``, ``vib.accel_vibropendulous``, ``vib.accel_stability``,
``vib.accel_strength`` (``vib.accel_acoustic``: :mod:`.accel_acoustic`). Readings carry the step mean of the output
``u_mean`` (an integrating channel: a vibration sampled at the DUT rate would alias), the
control accelerometer phasor ``u_ctrl_re``, ``u_ctrl_im`` (its magnitude is the measured level;
for random vibration ``u_ctrl_re`` is the rms), the DUT phasor ``u_dre``, ``u_dim`` and, for
acoustics, the mean square ``u_ms``; tags say the state (``state``: ``before``, ``on``,
``after``), the level and the geometry.
"""

from __future__ import annotations

import math
from typing import Any, Mapping, Sequence

import numpy as np
from scipy import stats as sps

from inertest_dsl.errors import ProcedureError
from inertest_dsl.estimates import Column, Estimate, Param, register_estimator

from ._result import Builder
from ._rows import G_N, check_rows

_MEAN = {"u_mean": Column("step mean of the channel", "channel", True),
         "u_mean_u": Column("its standard uncertainty", "channel", True),
         "state": Column("'before', 'on' or 'after' the vibration", None, True)}


def _f(r: Mapping[str, Any], key: str, default: float | None = None) -> float:
    v = r.get(key, default)
    if v is None:
        raise ProcedureError(f"a reading lacks '{key}'")
    return float(v)


def _level(r: Mapping[str, Any]) -> float:
    """The measured level: the control accelerometer (peak; rms for random), else the tag."""
    if r.get("u_ctrl_re") is not None:
        a = abs(complex(_f(r, "u_ctrl_re"), _f(r, "u_ctrl_im", 0.0)))
        if a > 0:
            return a
    return _f(r, "level")


def _level_u(rows: Sequence[Mapping[str, Any]]) -> tuple[float, float]:
    """Mean measured level of ``rows`` and its standard uncertainty from the control channel's
    ``_u`` (0 when the level is the tag)."""
    A = float(np.mean([_level(r) for r in rows]))
    u2 = 0.0
    for r in rows:
        if r.get("u_ctrl_re") is not None and _level(r) > 0:
            c = complex(_f(r, "u_ctrl_re"), _f(r, "u_ctrl_im", 0.0))
            ur, ui = _f(r, "u_ctrl_re_u", 0.0), _f(r, "u_ctrl_im_u", 0.0)
            u2 += ((c.real * ur) ** 2 + (c.imag * ui) ** 2) / abs(c) ** 2
    return A, math.sqrt(u2) / len(rows)


def shifts(rows: Sequence[Mapping[str, Any]], proc: str, group: Sequence[str]):
    """Per vibration reading: (group key, level, Delta = on - (before + after)/2, u(Delta)).

    ``before`` / ``after`` are the static readings nearest in time before / after each ``on``
    reading with the same group key."""
    rows = sorted(check_rows(rows, proc, 3), key=lambda r: float(r.get("t", 0.0)))
    out = []
    for i, r in enumerate(rows):
        if r.get("state") != "on":
            continue
        key = tuple(r.get(g) for g in group)
        same = [x for x in rows if tuple(x.get(g) for g in group) == key]
        j = same.index(r)
        bef = next((x for x in reversed(same[:j]) if x.get("state") == "before"), None)
        aft = next((x for x in same[j + 1:] if x.get("state") == "after"), None)
        stat = [x for x in (bef, aft) if x is not None]
        if not stat:
            raise ProcedureError(f"{proc}: a vibration reading without a static reading before "
                                 f"or after it (tags state: 'before' / 'after')")
        m = np.mean([_f(x, "u_mean") for x in stat])
        u2 = sum(_f(x, "u_mean_u", 0.0) ** 2 for x in stat) / len(stat) ** 2
        d = _f(r, "u_mean") - m
        out.append((key, _level(r) * float(r.get("_proj", 1.0)), d,
                    math.sqrt(_f(r, "u_mean_u", 0.0) ** 2 + u2),
                    r.get("signal") == "random"))
    if not out:
        raise ProcedureError(f"{proc}: no reading with state 'on'")
    return out


def _slope(x: np.ndarray, y: np.ndarray, u: np.ndarray) -> tuple[float, float, float]:
    """Zero-intercept weighted LS y = s x: (s, u(s), Birge ratio)."""
    w = 1 / np.maximum(u, 1e-300) ** 2
    s = float(np.sum(w * x * y) / np.sum(w * x * x))
    us = float(1 / math.sqrt(np.sum(w * x * x)))
    birge = float(math.sqrt(np.sum(w * (y - s * x) ** 2) / max(len(x) - 1, 1))) if len(x) > 1 else 1.0
    return s, us, birge


# --------------------------------------------------------------------------- rectification

@register_estimator(
    "vib.accel_rectification",
    outputs={"nonlin_2_x": "1/(m/s^2)", "nonlin_3_x": "1/(m/s^2)^2",
             "vib_rect_coeff_x": "1/(m/s^2)", "scale_factor_x": "V/(m/s^2)"},
    columns={**_MEAN, "level": Column("commanded level (peak; rms for random)", "acceleration"),
             "signal": Column("'sine' (default) or 'random'"),
             "f_x": Column("static specific force on the IA (IA up: +g)", "acceleration")},
    params={"gravity": Param("site gravity g [m/s^2]", "acceleration"),
            "scale_factor": Param("k1 [V/(m/s^2)]; default: from the IA up / IA down static "
                                  "readings")})
def rectification(rows: Sequence[Mapping[str, Any]], *, gravity: float = G_N,
                  scale_factor: float | None = None) -> Estimate:
    """Vibration rectification: Delta = on - (before + after)/2 per level, zero-intercept LS on
    A^2/2 (sine peak A) or sigma^2 (random rms); horizontal K2 = s/k1; vertical (IA up and
    IA down) K2 = (s+ + s-)/(2 k1), K3 = (s+ - s-)/(6 g k1). The level is the control
    accelerometer's, times |f_x|/g on a vertical shaker (the IA's share of the vertical
    motion); k1 comes from the up/down statics unless given."""
    proc = "vib.accel_rectification"
    rows = check_rows(rows, proc, 3)
    for r in rows:
        if r.get("f_x") is None:
            raise ProcedureError(f"{proc}: readings need the static specific force f_x "
                                 f"(record on a mounted DUT)")
    side = lambda r: 1 if _f(r, "f_x") > 0.5 * gravity else -1 if _f(r, "f_x") < -0.5 * gravity else 0  # noqa: E731
    tagged = [{**r, "_side": side(r)} for r in rows]
    # on a vertical shaker the IA's share of the vibration is |f_x|/g of the level
    tagged = [{**r, "_proj": abs(_f(r, "f_x")) / gravity if r["_side"] else 1.0} for r in tagged]
    sh = shifts(tagged, proc, ["_side"])
    b = Builder(proc)
    sides = sorted({k[0] for k, *_ in sh})
    slopes = {}
    for sd in sides:
        sel = [(a, d, u, rnd) for k, a, d, u, rnd in sh if k[0] == sd]
        x = np.array([a * a if rnd else a * a / 2 for a, _, _, rnd in sel])
        y = np.array([d for _, d, _, _ in sel])
        u = np.array([uu for _, _, uu, _ in sel])
        slopes[sd] = _slope(x, y, u)
        b.extra[f"shifts_{'up' if sd > 0 else 'down' if sd < 0 else 'horizontal'}"] = [
            {"level": float(a), "shift": float(d), "u": float(uu)} for a, d, uu, _ in sel]
    if scale_factor is None:
        if not (1 in sides and -1 in sides):
            raise ProcedureError(f"{proc}: give scale_factor, or record IA up and IA down")
        st = {sd: [r for r in tagged if r["_side"] == sd and r.get("state") != "on"] for sd in (1, -1)}
        m = {sd: np.mean([_f(r, "u_mean") for r in st[sd]]) for sd in st}
        um = {sd: math.sqrt(sum(_f(r, "u_mean_u", 0.0) ** 2 for r in st[sd])) / len(st[sd])
              for sd in st}
        fx = {sd: np.mean([_f(r, "f_x") for r in st[sd]]) for sd in st}
        k1 = (m[1] - m[-1]) / (fx[1] - fx[-1])
        uk1 = math.hypot(um[1], um[-1]) / abs(fx[1] - fx[-1])
    else:
        k1, uk1 = float(scale_factor), 0.0
    keys = list(slopes)
    vals = [slopes[k][0] for k in keys] + [k1]
    sl = b.add_base(vals, np.diag([slopes[k][1] ** 2 for k in keys] + [uk1 ** 2]))
    ik = sl.start + len(keys)
    if 1 in slopes and -1 in slopes:
        ip, im = sl.start + keys.index(1), sl.start + keys.index(-1)
        K2 = lambda z: (z[ip] + z[im]) / (2 * z[ik])  # noqa: E731
        b.out("nonlin_3_x", "1/(m/s^2)^2", lambda z: (z[ip] - z[im]) / (6 * gravity * z[ik]))
    else:
        i0 = sl.start
        K2 = lambda z: z[i0] / z[ik]  # noqa: E731
        b.flag("K3_not_separated")
    b.out("nonlin_2_x", "1/(m/s^2)", K2)
    b.out("vib_rect_coeff_x", "1/(m/s^2)", K2)
    b.out("scale_factor_x", "V/(m/s^2)", ik)
    b.extra["birge_ratio"] = {str(k): v[2] for k, v in slopes.items()}
    return b.estimate()


# --------------------------------------------------------------------------- vibropendulous

@register_estimator(
    "vib.accel_vibropendulous",
    outputs={"vibropendulous_in_x": "1/(m/s^2)", "vibropendulous_x": "V/(m/s^2)^2",
             "nonlin_2_plus_cross_square_pp_x": "1/(m/s^2)", "nonlin_2_x": "1/(m/s^2)",
             "cross_square_pp_x": "1/(m/s^2)"},
    columns={**_MEAN, "theta": Column("vibration axis angle from the IA toward the PA", "angle",
                                      True)},
    params={"scale_factor": Param("k1 [V/(m/s^2)] from a static calibration"),
            "level_match": Param("relative level mismatch between the wedge positions that "
                                 "warns, default 0.01")})
def vibropendulous(rows: Sequence[Mapping[str, Any]], *, scale_factor: float,
                   level_match: float = 0.01) -> Estimate:
    """K_ip from vibration along the IA-PA plane at angle theta: Delta = k1 A^2/2 (K2 cos^2 +
    K_ip sin cos + K_pp sin^2), by LS over all levels and angles; with +-45 deg only,
    K_ip = 2(s+ - s-)/k1 and K2 + K_pp = 2(s+ + s-)/k1; theta = 0 and 90 deg separate K2, K_pp.
    The sign of K_ip follows the declared PA."""
    proc = "vib.accel_vibropendulous"
    sh = shifts(rows, proc, ["theta"])
    th = np.array([float(k[0]) for k, *_ in sh])
    A = np.array([a for _, a, _, _, _ in sh])
    y = np.array([d for _, _, d, _, _ in sh])
    u = np.array([uu for _, _, _, uu, _ in sh])
    c, s = np.cos(th), np.sin(th)
    x = A * A / 2
    sep = bool(np.any(np.abs(c * c - s * s) > 0.5))  # an angle far from +-45 deg
    cols = [x * c * s] + ([x * c * c, x * s * s] if sep else [x * (c * c + s * s) / 2])
    M = np.column_stack(cols) / u[:, None]
    cov = np.linalg.inv(M.T @ M)
    coef = cov @ M.T @ (y / u)
    n, p = len(y), M.shape[1]
    chi2 = float(np.sum((M @ coef - y / u) ** 2))
    # the shifts' u come from the data (batch means, ~50 dof each): weights are absolute while
    # the residuals agree with them; a failed chi-square test (p < 1 %) scales by the Birge
    # ratio with n - p dof (a Birge scale on 8 points every time costs t_5 coverage for nothing)
    scaled = n - p >= 3 and sps.chi2.sf(chi2, n - p) < 0.01
    if scaled:
        cov = cov * chi2 / (n - p)
    k1 = float(scale_factor)
    b = Builder(proc)
    sl = b.add_base(coef, cov, dof=(n - p) if scaled else None)
    b.extra["chi2"] = {"value": chi2, "dof": n - p, "scaled": bool(scaled)}
    i = sl.start
    b.out("vibropendulous_x", "V/(m/s^2)^2", i)
    b.out("vibropendulous_in_x", "1/(m/s^2)", lambda z: z[i] / k1)
    if sep:
        b.out("nonlin_2_x", "1/(m/s^2)", lambda z: z[i + 1] / k1)
        b.out("cross_square_pp_x", "1/(m/s^2)", lambda z: z[i + 2] / k1)
        b.out("nonlin_2_plus_cross_square_pp_x", "1/(m/s^2)", lambda z: (z[i + 1] + z[i + 2]) / k1)
    else:
        b.out("nonlin_2_plus_cross_square_pp_x", "1/(m/s^2)", lambda z: z[i + 1] / k1)
        b.flag("K2_Kpp_not_separated")
    plus = A[np.isclose(th, math.pi / 4, atol=1e-3)]
    minus = A[np.isclose(th, -math.pi / 4, atol=1e-3)]
    if len(plus) and len(minus) and abs(plus.mean() / minus.mean() - 1) > level_match:
        b.warnings.append(f"the +45 and -45 deg levels differ by more than {level_match:.0%}")
    b.extra["pa_declaration"] = "coefficient signs refer to the declared PA"
    return b.estimate()


# --------------------------------------------------------------------------- stability

@register_estimator(
    "vib.accel_stability",
    outputs={"vib_mean_shift_x": "V", "vib_mean_shift_in_x": "m/s^2",
             "vib_ac_amplitude_x": "V", "vib_ac_ratio_x": "1", "vib_post_shift_x": "V"},
    columns={**_MEAN, "state": Column("'baseline', 'during' or 'post'", None, True)},
    params={"scale_factor": Param("k1 [V/(m/s^2)]"),
            "natural_freq": Param("f0 [Hz] for the expected amplitude (0: mu = 1)"),
            "damping_ratio": Param("xi for the expected amplitude"),
            "input_range": Param("range [m/s^2] for the saturation flag (0: none)")})
def stability(rows: Sequence[Mapping[str, Any]], *, scale_factor: float,
              natural_freq: float = 0.0, damping_ratio: float = 0.7,
              input_range: float = 0.0) -> Estimate:
    """Operation during vibration: mean shift during - baseline, the sensed AC amplitude at the
    drive frequency and its ratio to k1 A mu(f/f0), and the post - baseline shift."""
    proc = "vib.accel_stability"
    rows = check_rows(rows, proc, 3)
    by = {s: [r for r in rows if r.get("state") == s] for s in ("baseline", "during", "post")}
    if not all(by.values()):
        raise ProcedureError(f"{proc}: readings with state 'baseline', 'during' and 'post' needed")
    mean = lambda s: (np.mean([_f(r, "u_mean") for r in by[s]]),  # noqa: E731
                      math.sqrt(sum(_f(r, "u_mean_u", 0.0) ** 2 for r in by[s])) / len(by[s]))
    (mb, ub), (md, ud), (mp, up) = mean("baseline"), mean("during"), mean("post")
    Y = np.mean([complex(_f(r, "u_dre"), _f(r, "u_dim")) for r in by["during"]])
    uY = math.sqrt(sum(_f(r, "u_dre_u", 0.0) ** 2 + _f(r, "u_dim_u", 0.0) ** 2
                       for r in by["during"]) / 2) / len(by["during"])
    A, uA = _level_u(by["during"])
    f = np.mean([_f(r, "u_freq", 0.0) for r in by["during"]])
    mu = 1.0
    if natural_freq > 0 and f > 0:
        z = f / natural_freq
        mu = 1 / math.sqrt((1 - z * z) ** 2 + 4 * damping_ratio ** 2 * z * z)
    k1 = float(scale_factor)
    b = Builder(proc)
    sl = b.add_base([mb, md, mp, abs(Y), A], np.diag([ub ** 2, ud ** 2, up ** 2, uY ** 2, uA ** 2]))
    i = sl.start
    b.out("vib_mean_shift_x", "V", lambda z: z[i + 1] - z[i])
    b.out("vib_mean_shift_in_x", "m/s^2", lambda z: (z[i + 1] - z[i]) / k1)
    b.out("vib_ac_amplitude_x", "V", i + 3)
    # the ratio's u carries the control channel's: its noise is the level's uncertainty
    b.out("vib_ac_ratio_x", "1", lambda z: z[i + 3] / (abs(k1) * z[i + 4] * mu))
    b.out("vib_post_shift_x", "V", lambda z: z[i + 2] - z[i])
    if input_range > 0 and abs((md - mb) / k1) + A * mu + abs(mb / k1) > input_range:
        b.flag("saturated")
    b.extra["n_dropouts"] = 0
    b.extra["expected_ac_amplitude"] = float(abs(k1) * A * mu)
    return b.estimate()


# --------------------------------------------------------------------------- strength

@register_estimator(
    "vib.accel_strength",
    outputs={"shift_bias_x": "V", "shift_scale_factor_x": "V/(m/s^2)",
             "bias_pre_x": "V", "scale_factor_pre_x": "V/(m/s^2)"},
    columns={**_MEAN, "phase": Column("'pre' or 'post' calibration", None, True),
             "f_x": Column("static specific force on the IA", "acceleration", True)})
def strength(rows: Sequence[Mapping[str, Any]]) -> Estimate:
    """Operability after vibration: two-position calibrations (IA up, IA down) before and after
    the exposure; the shifts post - pre of bias and scale factor with combined uncertainties."""
    proc = "vib.accel_strength"
    rows = check_rows(rows, proc, 4)
    out = {}
    for ph in ("pre", "post"):
        sel = [r for r in rows if r.get("phase") == ph]
        up = [r for r in sel if _f(r, "f_x") > 0]
        dn = [r for r in sel if _f(r, "f_x") < 0]
        if not up or not dn:
            raise ProcedureError(f"{proc}: the '{ph}' calibration needs IA up and IA down")
        mu_, md_ = np.mean([_f(r, "u_mean") for r in up]), np.mean([_f(r, "u_mean") for r in dn])
        uu = math.sqrt(sum(_f(r, "u_mean_u", 0.0) ** 2 for r in up)) / len(up)
        ud = math.sqrt(sum(_f(r, "u_mean_u", 0.0) ** 2 for r in dn)) / len(dn)
        fu, fd = np.mean([_f(r, "f_x") for r in up]), np.mean([_f(r, "f_x") for r in dn])
        out[ph] = (mu_, md_, uu, ud, fu, fd)
    b = Builder(proc)
    v = [out["pre"][0], out["pre"][1], out["post"][0], out["post"][1]]
    sl = b.add_base(v, np.diag([out["pre"][2] ** 2, out["pre"][3] ** 2,
                                out["post"][2] ** 2, out["post"][3] ** 2]))
    i = sl.start
    fu, fd = out["pre"][4], out["pre"][5]
    k = lambda a, d: (a - d) / (fu - fd)  # noqa: E731
    u0 = lambda a, d: a - k(a, d) * fu  # noqa: E731
    b.out("shift_bias_x", "V", lambda z: u0(z[i + 2], z[i + 3]) - u0(z[i], z[i + 1]))
    b.out("shift_scale_factor_x", "V/(m/s^2)", lambda z: k(z[i + 2], z[i + 3]) - k(z[i], z[i + 1]))
    b.out("bias_pre_x", "V", lambda z: u0(z[i], z[i + 1]))
    b.out("scale_factor_pre_x", "V/(m/s^2)", lambda z: k(z[i], z[i + 1]))
    return b.estimate()


# acoustic: vib.accel_acoustic lives in accel_acoustic.py (these names kept importable here)
from .accel_acoustic import acoustic, band_leak, band_mu_rms, equiv_accel  # noqa: E402


__all__ = ["acoustic", "band_leak", "band_mu_rms", "equiv_accel", "rectification", "shifts", "stability",
           "strength", "vibropendulous"]
