"""Floated SDF gyro drift coefficients: servo schemes I-III and torque-feedback schemes I-III.

Servo mode (``gyro.servo_polar``, ``gyro.servo_vertical``, ``gyro.servo_horizontal``): readings
are crossing records (mark angles and timestamps of the servo-driven table); the coefficients
come from the exact least squares of the interval times (see ``_floated``), which needs no
sinc correction. The test-rotation Fourier coefficients C0..C4 per position (sinc-corrected)
and the closed forms are reported beside it as cross-checks. Torque feedback (``gyro.tf_*``):
readings are dwell means of the torquer current, drift = S_TM i - e_I . omega, weighted least
squares on the mean specific force. Signs are those of specific force (an axis pointing up
reads +g): the linear coefficients have the opposite sign of formulas that project the
down-pointing gravity vector.
"""

from __future__ import annotations

import math
from typing import Any, Mapping, Sequence

import numpy as np

from inertest_dsl.errors import ProcedureError
from inertest_dsl.estimates import Column, Estimate, Param, register_estimator

from . import _floated as F
from ._pooled import P_LACK_OF_FIT, lack_of_fit, reading_u
from ._result import Builder, stat_param

SERVO_COLUMNS = {
    "position": Column("position name (S/N, down/up, S ...): the scheme's geometry"),
    "crossing_angle": Column("mark angle of one crossing (one row per crossing)", "angle", True),
    "crossing_t": Column("its timestamp", "time", True)}
COMMON = {"latitude": Param("site latitude [rad]", "angle"),
          "gravity": Param("site gravity [m/s^2], default 9.80665", "acceleration")}
SERVO_PARAMS = {**COMMON,
                "timing_jitter": Param("standard deviation of a crossing timestamp [s], "
                                       "default 0", "time")}
SYMMETRIC = {"symmetric_bearing": "kII = -kSS (symmetric rotor bearing), default true"}


# ---------------------------------------------------------------- servo schemes
def crossing_records(rows: Sequence[Mapping[str, Any]], proc: str, lat: float,
                     g: float) -> list[F.Intervals]:
    """One record per crossing row (lists), or per position from rows of single crossings."""
    rows = list(rows)
    if not rows:
        raise ProcedureError(f"{proc} needs crossing records; got none")
    if all(isinstance(r.get("crossing_t"), (list, tuple)) for r in rows):
        return [F.Intervals(r, proc, lat, g) for r in rows]
    groups: dict[Any, dict[str, Any]] = {}
    for r in rows:
        key = r.get("position")
        grp = groups.setdefault(key, {**r, "crossing_angle": [], "crossing_t": []})
        grp["crossing_angle"].append(float(r["crossing_angle"]))
        grp["crossing_t"].append(float(r["crossing_t"]))
    return [F.Intervals(r, proc, lat, g) for r in groups.values()]


def _servo_design(proc: str, params: Sequence[str], symmetric: bool):
    def design(rows, latitude: float | None = None, gravity: float = F.G_N,
               symmetric_bearing: bool = symmetric, **_: Any):
        """Interval-averaged regressors of the planned crossing intervals (zero drift)."""
        lat = latitude or 0.0
        blocks = []
        for r in rows:
            step, span = float(r["step"]), float(r["span"])
            rate, start = float(r["rate"]), float(r["start"])
            n = int(round(span / step))
            marks = start + math.copysign(step, rate) * np.arange(n + 1)
            iv = F.Intervals({**r, "crossing_angle": list(marks),
                              "crossing_t": list(np.arange(n + 1.0))}, proc, lat, gravity)
            blocks.append(np.sum(iv.w[:, :, None] * iv.X, axis=1) / np.sum(iv.w, axis=1)[:, None])
        X = np.vstack(blocks)
        M = F.basis(params, symmetric_bearing and symmetric)
        return X @ M, list(params)
    return design


def _servo_estimate(proc: str, rows, params: Sequence[str], *, latitude, gravity,
                    symmetric: bool, timing_jitter: float) -> tuple[Builder, dict, list]:
    if latitude is None:
        raise ProcedureError(f"{proc} needs the site latitude (rig file [site] latitude)")
    g = gravity or F.G_N
    recs = crossing_records(rows, proc, latitude, g)
    for r in recs:
        if r.dt.size < 5:
            raise ProcedureError(f"{proc}: position {r.position!r} has {r.dt.size} crossing "
                                 "intervals; at least 5 are needed")
    M = F.basis(params, symmetric)
    X = np.vstack([np.sum(r.w[:, :, None] * r.X, axis=1) / np.sum(r.w, axis=1)[:, None]
                   for r in recs]) @ M
    _rank_guard(proc, X, params, g)
    fit = F.servo_fit(recs, M, jitter=timing_jitter, proc=proc)
    b = Builder(proc)
    sl = b.add_base(fit["x"], fit["cov"], dof=fit["dof"])
    idx = {p: sl.start + j for j, p in enumerate(params)}
    b.residuals = fit["residuals"]
    b.stat_params.append(stat_param("rms_residual", fit["rms"], fit["dof"], "s"))
    b.extra["revolution_time_s"] = {str(r.position): float(r.t[-1] - r.t[0]) * 2 * math.pi
                                    / abs(r.a[-1] - r.a[0]) for r in recs}
    b.extra["fourier"] = {}
    for r in recs:
        C, cov = F.fourier(r.mid, r.interval_drift(), r.step)
        b.extra["fourier"][str(r.position)] = {"C": [float(c) for c in C],
                                               "u": [float(math.sqrt(max(v, 0))) for v in
                                                     np.diag(cov)]}
    return b, idx, recs


def _rank_guard(proc: str, X: np.ndarray, params: Sequence[str], g: float) -> None:
    Xn = X / np.where(np.linalg.norm(X, axis=0) == 0, 1, np.linalg.norm(X, axis=0))
    s = np.linalg.svd(Xn, compute_uv=False)
    if s[-1] / s[0] < 1e-10:
        combos = F.confounded(X, params, g)
        raise ProcedureError(f"{proc}: the positions do not separate every coefficient; "
                             f"determined only as a combination: {'; '.join(combos) or 'rank'}")


def _closed_polar_servo(C: dict, lat: float, g: float) -> dict[str, float]:
    """Closed forms of scheme I (positions S and N), specific-force signs."""
    s, c = math.sin(lat), math.cos(lat)
    S, N = C["S"], C["N"]
    kSS = (N[4] + S[4]) / (g * g * c * c)
    C4 = 0.5 * (N[4] + S[4])
    return {"g_sens_I": (N[0] - S[0]) / (2 * g * s), "g_sens_O": (N[1] + S[1]) / (2 * g * c),
            "g_sens_S": (N[2] - S[2]) / (2 * g * c),
            "g2_IO": (N[1] - S[1]) / (g * g * math.sin(2 * lat)),
            "g2_IS": (N[2] + S[2]) / (g * g * math.sin(2 * lat)),
            "g2_OS": (N[3] - S[3]) / (g * g * c * c), "g2_SS": kSS, "g2_II": -kSS,
            "bias": 0.5 * (N[0] + S[0]) + C4 * (2 * math.tan(lat) ** 2 - 1)}


ALL9 = F.NAMES
SYM8 = tuple(n for n in ALL9 if n != "g2_II")


@register_estimator(
    "gyro.servo_polar", outputs={n: F.UNITS[n] for n in ALL9},
    columns=SERVO_COLUMNS, params={**SERVO_PARAMS, **SYMMETRIC},
    design=_servo_design("gyro.servo_polar", SYM8, True))
def servo_polar(rows, *, latitude: float | None = None, gravity: float = F.G_N,
                symmetric_bearing: bool = True, timing_jitter: float = 0.0) -> Estimate:
    """All nine drift coefficients from servo-mode crossings, table axis polar (positions S, N).

    Exact fit of the crossing intervals of both positions; kII = -kSS (symmetric bearing).
    Extra: Fourier C0..C4 per position (sinc-corrected), the closed forms, the S-N
    consistency differences of C4 and kOS, the revolution times.
    """
    proc = "gyro.servo_polar"
    params = SYM8 if symmetric_bearing else ALL9
    b, idx, recs = _servo_estimate(proc, rows, params, latitude=latitude, gravity=gravity,
                                   symmetric=symmetric_bearing, timing_jitter=timing_jitter)
    for n in ALL9:
        if n == "g2_II" and symmetric_bearing:
            b.out(n, F.UNITS[n], lambda z, k=idx["g2_SS"]: -z[k])
        else:
            b.out(n, F.UNITS[n], idx[n])
    four = {k: v["C"] for k, v in b.extra["fourier"].items()}
    if {"S", "N"} <= set(four):
        g = gravity or F.G_N
        c2 = (g * math.cos(latitude)) ** 2
        b.extra["closed_form"] = _closed_polar_servo(four, latitude, g)
        b.extra["consistency"] = {"C4_N_minus_S": four["N"][4] - four["S"][4],
                                  "kOS_N_minus_S": 2 * four["N"][3] / c2 + 2 * four["S"][3] / c2}
    if abs(math.sin(latitude)) < 0.2 or abs(math.cos(latitude)) < 0.2:
        b.warnings.append("latitude near the equator or a pole: the polar scheme divides by "
                          "sin or cos of the latitude (ill-conditioned)")
    return b.estimate()


@register_estimator(
    "gyro.servo_vertical", outputs={"g_sens_I": F.UNITS["g_sens_I"],
                                    "bias_plus_g2_II_g2": "rad/s"},
    columns=SERVO_COLUMNS, params=SERVO_PARAMS,
    design=_servo_design("gyro.servo_vertical", ("bias", "g_sens_I"), False))
def servo_vertical(rows, *, latitude: float | None = None, gravity: float = F.G_N,
                   timing_jitter: float = 0.0) -> Estimate:
    """kI and the combination w0 + kII g² from servo mode with the table axis vertical.

    Positions IA down and IA up; w0 and kII are not separable here (f_I² = g² in both).
    """
    proc = "gyro.servo_vertical"
    g = gravity or F.G_N
    b, idx, recs = _servo_estimate(proc, rows, ("bias", "g_sens_I"), latitude=latitude,
                                   gravity=gravity, symmetric=False, timing_jitter=timing_jitter)
    # the fitted 'bias' is w0 + kII f_I², f_I² = g² here (kII columns folded in)
    b.out("g_sens_I", F.UNITS["g_sens_I"], idx["g_sens_I"])
    b.out("bias_plus_g2_II_g2", "rad/s", idx["bias"])
    b.extra["confounded"] = ["w0 + g²·kII"]
    for r in recs:
        y = r.interval_drift()
        A = np.column_stack([np.ones_like(r.mid), np.sin(r.mid), np.cos(r.mid),
                             np.sin(2 * r.mid), np.cos(2 * r.mid)])
        C, *_ = np.linalg.lstsq(A, y, rcond=None)
        res = y - A @ C
        s2 = float(res @ res) / max(len(y) - 5, 1)
        u = np.sqrt(np.diag(s2 * np.linalg.inv(A.T @ A)))
        if np.any(np.abs(C[1:]) > 2 * u[1:]) and s2 > 0:
            b.warnings.append(f"position {r.position!r}: the drift varies with the table angle "
                              "(a harmonic exceeds 2u): mount tilt?")
    means = {str(r.position): float(np.mean(r.interval_drift())) for r in recs}
    b.extra["mean_drift"] = means
    if {"up", "down"} <= set(means):
        b.extra["closed_form"] = {"g_sens_I": (means["up"] - means["down"]) / (2 * g)}
    return b.estimate()


@register_estimator(
    "gyro.servo_horizontal", outputs={n: F.UNITS[n] for n in
                                      ("bias", "g_sens_O", "g_sens_S", "g2_OS", "g2_SS")},
    columns=SERVO_COLUMNS, params=SERVO_PARAMS,
    design=_servo_design("gyro.servo_horizontal",
                         ("bias", "g_sens_O", "g_sens_S", "g2_OS", "g2_SS"), False))
def servo_horizontal(rows, *, latitude: float | None = None, gravity: float = F.G_N,
                     timing_jitter: float = 0.0) -> Estimate:
    """w0, kO, kS, kOS, kSS from servo mode with the table axis horizontal North-South.

    f_I = 0 in this scheme: kI, kIO, kII and kIS do not enter the readings.
    """
    proc = "gyro.servo_horizontal"
    params = ("bias", "g_sens_O", "g_sens_S", "g2_OS", "g2_SS")
    b, idx, recs = _servo_estimate(proc, rows, params, latitude=latitude, gravity=gravity,
                                   symmetric=False, timing_jitter=timing_jitter)
    for n in params:
        b.out(n, F.UNITS[n], idx[n])
    b.extra["unobservable"] = ["kI", "kIO", "kII", "kIS"]
    g = gravity or F.G_N
    C = next(iter(b.extra["fourier"].values()))["C"]
    b.extra["closed_form"] = {"bias": C[0] - C[4], "g_sens_O": C[1] / g, "g_sens_S": -C[2] / g,
                              "g2_OS": -2 * C[3] / g ** 2, "g2_SS": 2 * C[4] / g ** 2}
    return b.estimate()


# ---------------------------------------------------------------- torque-feedback schemes
TF_COLUMNS = {
    "i_tm": Column("mean torquer current of a dwell", "current", True),
    "i_tm_u": Column("its standard uncertainty", "current"),
    "position": Column("position name (N/S, down/up, W/E): the scheme's geometry"),
    "angle": Column("platform angle of the dwell (tf_polar)", "angle"),
    **{f"f_{a}": Column(f"mean specific force, case {a} (with omega_y: instead of the "
                        "position geometry)", "acceleration") for a in "xyz"},
    "omega_y": Column("mean inertial rate about the input axis", "angular_rate")}
TF_PARAMS = {**COMMON,
             "torquer_scale": Param("torquer conversion S_TM = -k_TM/H [rad/s/A]",
                                    "torquer_scale"),
             "torquer_scale_u": Param("its standard uncertainty [rad/s/A], default 0",
                                      "torquer_scale")}


def _tf_geometry(rows, proc: str, lat: float, g: float) -> tuple[np.ndarray, np.ndarray]:
    """Mean f on case axes and e_I . omega per dwell: the row's kinematics, else the position."""
    if all(all(k in r for k in ("f_x", "f_y", "f_z", "omega_y")) for r in rows):
        f = np.array([[float(r["f_x"]), float(r["f_y"]), float(r["f_z"])] for r in rows])
        w = np.array([float(r["omega_y"]) for r in rows])
        return f, w
    f, w = [], []
    earth = F.OMEGA_E * np.array([0.0, math.cos(lat), math.sin(lat)])
    for r in rows:
        C0, t = F.position_geometry(proc, r.get("position"), lat)
        C = F.rot(t, np.array([float(r.get("angle", 0.0))]))[0] @ C0
        f.append(g * C[2, :])
        w.append(float(C[:, 1] @ earth))
    return np.array(f), np.array(w)


def _tf_design(params: Sequence[str], symmetric: bool):
    def design(rows, latitude: float | None = None, gravity: float = F.G_N,
               symmetric_bearing: bool = symmetric, **_: Any):
        """Regressors of the planned dwells' mean specific force."""
        f, _w = _tf_geometry(list(rows), "", latitude or 0.0, gravity or F.G_N)
        M = F.basis(params, symmetric_bearing and symmetric)
        return F.regressors(f) @ M, list(params)
    return design


def _pooled_cov(b: Builder, P: np.ndarray, Xw: np.ndarray, sig: np.ndarray, s_pool: np.ndarray,
                res: np.ndarray, nu: int, dof_u: float) -> tuple[np.ndarray, float]:
    """Covariance of the dwell-weighted fit (values unchanged) from the pooled reading u.

    Each dwell's batch-means u rests on 9 dof for a short dwell: a covariance from those u
    understates it (E[1/s^2] > 1/sigma^2). All dwells of the channel see one white noise, so
    the sandwich P Xw^T diag(s_pool^2 / sig^2) Xw P with the pooled u carries the summed dof;
    lack of fit (p < 1 %) scales it by the reduced chi-square, on n - p dof (_pooled.py).
    """
    r = (s_pool / sig) ** 2
    cov = P @ (Xw.T * r) @ Xw @ P
    chi2 = float(np.sum((res / s_pool) ** 2))
    p = lack_of_fit(chi2, nu, dof_u)
    b.extra["lack_of_fit"] = {"chi2": chi2, "dof": nu, "p": p}
    if p is not None and p < P_LACK_OF_FIT:
        b.flag("lack_of_fit")
        b.warnings.append(f"chi2 = {chi2:.4g} on {nu} dof (p = {p:.2g}): the model does not "
                          "fit within the noise; u scaled by the reduced chi-square")
        return cov * chi2 / nu, float(nu)
    return cov, dof_u


def _tf_fit(proc: str, rows, params: Sequence[str], *, latitude, gravity, torquer_scale,
            torquer_scale_u, symmetric: bool, known: Mapping[str, float] | None = None,
            known_u: Mapping[str, float] | None = None):
    rows = list(rows)
    if latitude is None:
        raise ProcedureError(f"{proc} needs the site latitude (rig file [site] latitude)")
    if torquer_scale is None or torquer_scale == 0:
        raise ProcedureError(f"{proc} needs the torquer conversion torquer_scale (rad/s/A, "
                             "from the gyro's passport or a calibration)")
    g = gravity or F.G_N
    i = np.array([float(r["i_tm"]) for r in rows])
    ui = np.array([float(r.get("i_tm_u", 0.0) or 0.0) for r in rows])
    if len(rows) < len(params) or (len(rows) == len(params) and not np.all(ui > 0)):
        raise ProcedureError(f"{proc}: {len(rows)} dwells cannot determine {len(params)} "
                             "parameters with their uncertainties (give each dwell's "
                             "i_tm_u, or repeat the positions)")
    f, w = _tf_geometry(rows, proc, latitude, g)
    M = F.basis(params, symmetric)
    X9 = F.regressors(f)
    X = X9 @ M
    _rank_guard(proc, X, params, g)
    kn = np.zeros(9)
    for name, v in (known or {}).items():
        kn[F.NAMES.index(name)] = v
    y = torquer_scale * i - w - X9 @ kn
    absolute = bool(np.all(ui > 0))
    sig = np.abs(torquer_scale) * ui if absolute else np.ones_like(y)
    Xw, yw = X / sig[:, None], y / sig
    P = np.linalg.inv(Xw.T @ Xw)
    x = np.linalg.lstsq(Xw, yw, rcond=None)[0]  # QR/SVD: the normal equations lose digits
    res = y - X @ x
    dof = len(y) - len(params)
    cov = P if absolute else P * float(res @ res) / dof
    b = Builder(proc)
    base_dof = None if absolute else dof
    U = reading_u(rows, ui) if absolute else None
    if U is not None and U.pooled:
        cov, base_dof = _pooled_cov(b, P, Xw, sig, np.abs(torquer_scale) * U.u, res, dof, U.dof)
        b.extra["reading_u"] = U.summary()
    # S_TM enters every reading: a fully correlated Type B term
    dxdS = P @ Xw.T @ (i / sig)
    b.add_base(x, cov, dof=base_dof)
    if torquer_scale_u:
        b.add_covB(dxdS, torquer_scale_u ** 2)
    # known inputs (w0 of tf_oa_horizontal): Type B through their sensitivity
    for name, u in (known_u or {}).items():
        if u:
            b.add_covB(-(P @ Xw.T @ ((X9[:, F.NAMES.index(name)]) / sig)), u ** 2)
    b.residuals = res
    b.extra["torquer_scale"] = torquer_scale
    b.extra["drift"] = [float(v) for v in y + X9 @ kn]
    if dof > 0:
        b.stat_params.append(stat_param("rms_residual", float(np.sqrt(res @ res / dof)), dof,
                                        "rad/s"))
    return b, {p: j for j, p in enumerate(params)}, y + X9 @ kn, f


@register_estimator(
    "gyro.tf_polar", outputs={n: F.UNITS[n] for n in ALL9}, columns=TF_COLUMNS,
    params={**TF_PARAMS, **SYMMETRIC}, design=_tf_design(SYM8, True))
def tf_polar(rows, *, latitude: float | None = None, gravity: float = F.G_N,
             torquer_scale: float | None = None, torquer_scale_u: float = 0.0,
             symmetric_bearing: bool = True) -> Estimate:
    """All nine drift coefficients in torque-feedback mode, OA along Earth's axis (N and S).

    Weighted least squares of the dwell drifts on the mean specific force; kII = -kSS.
    Extra: Fourier C0..C4 per position and the closed forms.
    """
    proc = "gyro.tf_polar"
    params = SYM8 if symmetric_bearing else ALL9
    b, idx, drift, _ = _tf_fit(proc, rows, params, latitude=latitude, gravity=gravity,
                               torquer_scale=torquer_scale, torquer_scale_u=torquer_scale_u,
                               symmetric=symmetric_bearing)
    for n in ALL9:
        if n == "g2_II" and symmetric_bearing:
            b.out(n, F.UNITS[n], lambda z, k=idx["g2_SS"]: -z[k])
        else:
            b.out(n, F.UNITS[n], idx[n])
    pos = [str(r.get("position")) for r in rows]
    if {"N", "S"} <= set(pos) and all("angle" in r for r in rows):
        g = gravity or F.G_N
        s, c = math.sin(latitude), math.cos(latitude)
        C = {}
        for p in ("N", "S"):
            k = [j for j, q in enumerate(pos) if q == p]
            a = np.array([float(rows[j]["angle"]) for j in k])
            C[p] = F.fourier(a, drift[k])[0]
        N, S = C["N"], C["S"]
        s2 = math.sin(2 * latitude)
        b.extra["fourier"] = {p: [float(v) for v in C[p]] for p in C}
        b.extra["closed_form"] = {
            "bias": 0.5 * (N[0] + S[0]), "g_sens_O": (N[0] - S[0]) / (2 * g * s),
            "g_sens_I": (N[1] - S[1]) / (2 * g * c), "g_sens_S": -(N[2] + S[2]) / (2 * g * c),
            "g2_IO": (N[1] + S[1]) / (g * g * s2), "g2_OS": (S[2] - N[2]) / (g * g * s2),
            "g2_IS": (S[3] - N[3]) / (g * g * c * c),
            "g2_SS": (N[4] + S[4]) / (2 * g * g * c * c)}
        b.extra["closed_form"]["g2_II"] = -b.extra["closed_form"]["g2_SS"]
    return b.estimate()


@register_estimator(
    "gyro.tf_oa_vertical", outputs={"bias": "rad/s", "g_sens_O": F.UNITS["g_sens_O"]},
    columns=TF_COLUMNS, params=TF_PARAMS, design=_tf_design(("bias", "g_sens_O"), False))
def tf_oa_vertical(rows, *, latitude: float | None = None, gravity: float = F.G_N,
                   torquer_scale: float | None = None,
                   torquer_scale_u: float = 0.0) -> Estimate:
    """w0 and kO in torque-feedback mode from dwells with the OA down and up."""
    proc = "gyro.tf_oa_vertical"
    b, idx, drift, _ = _tf_fit(proc, rows, ("bias", "g_sens_O"), latitude=latitude,
                               gravity=gravity, torquer_scale=torquer_scale,
                               torquer_scale_u=torquer_scale_u, symmetric=False)
    b.out("bias", "rad/s", idx["bias"])
    b.out("g_sens_O", F.UNITS["g_sens_O"], idx["g_sens_O"])
    return b.estimate()


@register_estimator(
    "gyro.tf_oa_horizontal", outputs={"g_sens_S": F.UNITS["g_sens_S"],
                                      "g2_SS": F.UNITS["g2_SS"]},
    columns=TF_COLUMNS,
    params={**TF_PARAMS, "bias": Param("the known bias w0 [rad/s] (gyro.tf_oa_vertical)",
                                       "angular_rate"),
            "bias_u": Param("its standard uncertainty [rad/s], default 0", "angular_rate")},
    design=_tf_design(("g_sens_S", "g2_SS"), False))
def tf_oa_horizontal(rows, *, latitude: float | None = None, gravity: float = F.G_N,
                     torquer_scale: float | None = None, torquer_scale_u: float = 0.0,
                     bias: float | None = None, bias_u: float = 0.0) -> Estimate:
    """kS and kSS in torque-feedback mode, OA North, IA West then East; w0 is a known input."""
    proc = "gyro.tf_oa_horizontal"
    if bias is None:
        raise ProcedureError(f"{proc}: without the bias w0 only the combination w0 + g²·kSS is "
                             "determined; pass bias (from gyro.tf_oa_vertical)")
    b, idx, drift, _ = _tf_fit(proc, rows, ("g_sens_S", "g2_SS"), latitude=latitude,
                               gravity=gravity, torquer_scale=torquer_scale,
                               torquer_scale_u=torquer_scale_u, symmetric=False,
                               known={"bias": bias}, known_u={"bias": bias_u})
    b.out("g_sens_S", F.UNITS["g_sens_S"], idx["g_sens_S"])
    b.out("g2_SS", F.UNITS["g2_SS"], idx["g2_SS"])
    return b.estimate()
