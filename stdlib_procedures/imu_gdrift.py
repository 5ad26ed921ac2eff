"""Gyro-triad g-dependent drift on the dividing head, Earth rate as the only rate input.

``imu.gyro_g_drift_8pos``: the g-free bias B_w and the g-sensitivity matrix M_g by the
``imu.general_lsq`` form (gyro triad, blocks {bias, linear} free, rate fixed = S) over the
recorded geometry (any azimuth and latitude). ``imu.gyro_g2_drift_11pos``: adds the three tilted
positions and the cross-product block M_2g. S is mandatory (an earlier estimate ``rates`` or
``--fix``): in every static position the vertical Earth rate and f lie on the same body axis, so
without S only b_jm + s_jm Omega_E sin(lat)/g is estimable. Its covariance (and that of an
earlier B_w, M_g) is propagated as a fixed block.

``solution='closed_form'`` (default) is the scheme's two-step form (:mod:`._gdrift_steps`): the
balanced positions alone give B_w and M_g, the tilted residuals M_2g, so unmodelled squares
M_g2 alias exactly as the scheme states; ``solution='lsq'`` is one least squares over every
reading (closure included), equal to it without squares and noise but spreading squares
differently.

The closed forms of the textbook (8 positions, spindle north) are here for the cross-checks;
``printed=True`` reproduces the printed misprints (the l_j3 sign, s_32 in the 45 deg l_21).
"""

from __future__ import annotations

from typing import Any, Mapping, Sequence

import numpy as np

from inertest_dsl.errors import ProcedureError
from inertest_dsl.estimates import Column, Estimate, EstimateInput, Param, register_estimator

from ._chain import fixed_block, g_names, s_names
from ._gdrift_steps import (check_solution, closure_check, equal_weights, restore_u, split_rows,
                            tilt_step)
from ._rows import AXES, G_N, OMEGA_E, check_rows, readings
from .imu_accel import _PROD, _kname, fit_triad, regressors, triad_design

_S_IN = EstimateInput("the gyro scale factors and cross-couplings S with their covariance "
                      "(imu.gyro_triad_rates)", tuple(s_names()),
                      units={n: "V/(rad/s)" for n in s_names()})
_G_IN = EstimateInput("the g-free bias B_w and g-sensitivity M_g (imu.gyro_g_drift_8pos)",
                      tuple(g_names()), required=False,
                      units={n: "V/(m/s^2)" for n in g_names() if n.startswith("g_sens")})

_OUT8 = {**{f"bias_{j}": "V" for j in AXES},
         **{f"g_sens_matrix_{j}{m}": "V/(m/s^2)" for j in AXES for m in AXES},
         **{f"g_drift_per_g_{j}{m}": "rad/s" for j in AXES for m in AXES},
         **{f"bias_drift_{j}": "V/s" for j in AXES}}
_OUT11 = {**_OUT8, **{f"g2_matrix_{j}_{p}": "V/(m/s^2)^2" for j in AXES for p in _PROD},
          **{f"g2_drift_per_g2_{j}_{p}": "rad/s" for j in AXES for p in _PROD}}
_COLS = {**{f"gyro_{j}": Column(f"gyro channel {j} mean", "channel", True) for j in AXES},
         **{f"gyro_{j}_u": Column(f"standard uncertainty of gyro_{j}", "channel") for j in AXES},
         "mounting": Column("dividing-head mounting A, B or C, with angle"),
         "angle": Column("head angle (or the f_* and omega_* columns)", "angle"),
         **{f"f_{j}": Column(f"specific force, body {j}", "acceleration") for j in AXES},
         **{f"omega_{j}": Column(f"mean inertial rate (Earth rate), body {j}", "angular_rate")
            for j in AXES},
         "t": Column("reading time (drift_term)", "time")}
_PARAMS = {"gravity": Param("site gravity [m/s^2], default 9.80665", "acceleration"),
           "gravity_u": Param("u(g) [m/s^2], default 0", "acceleration"),
           "latitude": Param("site latitude [rad] (without omega_* columns)", "angle"),
           "weights": "'auto' (absolute when <ch>_u given), 'absolute' or 'relative'",
           "drift_term": "add the regressor t (needs the closure reading)",
           "fixed": "S (and B_w, M_g) held fixed: name=value±u;... (or --fix NAME=VALUE±U)",
           "unit": "output unit of the channels, default 'V'",
           "solution": "'closed_form' (default: the scheme's two-step form over the balanced "
                       "positions, closure reading as drift check) or 'lsq' (one least squares "
                       "over every reading)"}


def _design8(rows, gravity: float = G_N, latitude: float | None = None,
             solution: str = "closed_form", **_: Any):
    check_solution(solution, "imu.gyro_g_drift_8pos")
    return triad_design(rows, triad="gyro", blocks=("bias", "linear"), gravity=gravity,
                        latitude=latitude, proc="imu.gyro_g_drift_8pos")


def _design11(rows, gravity: float = G_N, latitude: float | None = None,
              solution: str = "closed_form", **_: Any):
    check_solution(solution, "imu.gyro_g2_drift_11pos")
    return triad_design(rows, triad="gyro", blocks=("bias", "linear", "products"),
                        gravity=gravity, latitude=latitude, proc="imu.gyro_g2_drift_11pos")


def _in_rate_units(b, info, unit: str, scale: float, fmt: str, src: str) -> None:
    """Outputs ``fmt`` = coefficient ``src`` x scale / s_jj (drift in rad/s per g or g^2), with
    their exact gradients (the coefficient's, scaled, and -value / s_jj at s_jj)."""
    fi, fnames, coef, cjac = info["fi"], info["fnames"], info["coef_fn"], info["coef_jac"]
    for j in AXES:
        sj = fnames.index(_kname(j, j))
        for key in [k for k in coef if k.startswith(src.format(j=j))]:
            tail = key[len(src.format(j=j)):]

            def jac(z, f=coef[key], jf=cjac[key], sj=sj):
                s = z[fi][sj]
                segs = [(st, np.atleast_1d(v) * (scale / s)) for st, v in jf(z)]
                segs.append((fi.start + sj, np.array([-f(z) * scale / s**2])))
                return segs

            b.out(fmt.format(j=j, t=tail), "rad/s",
                  lambda z, f=coef[key], sj=sj: f(z) * scale / z[fi][sj], jac=jac)


def _redundancy(b, rows, info, S: np.ndarray, S_cov: np.ndarray, proc: str) -> None:
    """Same attitude in two mountings: U_p - U_q must equal S (w_p - w_q) (north on other axes)."""
    f, w = info["R"]["f"], info["R"]["w"]
    g = np.max(np.linalg.norm(f, axis=1)) or 1.0
    keys = [tuple(np.round(fi / g, 6)) for fi in f]
    mounts = [str(r.get("mounting", "")) for r in rows]
    out = []
    for p in range(len(rows)):
        for q in range(p + 1, len(rows)):
            if keys[p] != keys[q] or mounts[p] == mounts[q] or np.allclose(w[p], w[q], atol=1e-12):
                continue
            dw = w[p] - w[q]
            for j, y in zip(range(3), info["ys"]):
                _, u = readings(rows, f"gyro_{AXES[j]}", proc)
                pred = float(S[j] @ dw)
                Jr = np.zeros(9)
                Jr[3 * j:3 * j + 3] = dw
                var = float(Jr @ S_cov @ Jr) + (0.0 if u is None else u[p] ** 2 + u[q] ** 2)
                d = float(y[p] - y[q])
                out.append({"readings": (p + 1, q + 1), "channel": AXES[j], "difference": d,
                            "predicted": pred, "U": 2 * np.sqrt(var)})
                if u is not None and abs(d - pred) > 2 * np.sqrt(var):
                    b.flag("meridian_misalignment_or_wrong_S")
                    b.warnings.append(f"channel {AXES[j]}: readings {p + 1} and {q + 1} (same "
                                      f"attitude) differ by {d:.4g}, S predicts {pred:.4g}: "
                                      "meridian misalignment or wrong S")
    b.extra["redundancy"] = out


def _fit(rows, proc: str, blocks, rates, g_drift, fixed, *, gravity, gravity_u, latitude,
         weights, drift_term, unit):
    """One LS of ``blocks`` over ``rows`` with S (and ``g_drift``) fixed; the redundancy check
    and the outputs in rate units."""
    fx, fcov = fixed_block([(rates, s_names(), "input 'rates'"),
                            (g_drift, g_names(), "input 'g_drift'")], fixed, proc)
    miss = [n for n in s_names() if n not in fx]
    if miss:
        raise ProcedureError(f"{proc} needs S from a rate calibration (input 'rates', or --fix "
                             f"for {', '.join(miss)}): without it only b_jm + s_jm Omega_E "
                             "sin(lat)/g is estimable; see report_combination")
    b, info = fit_triad(rows, proc, triad="gyro", blocks=blocks, gravity=gravity,
                        gravity_u=gravity_u, latitude=latitude, weights=weights,
                        drift_term=drift_term, fixed=fx, fixed_cov=fcov, unit=unit)
    S = np.array([[fx[_kname(j, m)][0] for m in AXES] for j in AXES])
    ix = [fcov[0].index(n) for n in s_names()]
    _redundancy(b, rows, info, S, np.asarray(fcov[1])[np.ix_(ix, ix)], proc)
    _in_rate_units(b, info, unit, G_N, "g_drift_per_g_{j}{t}", "g_sens_matrix_{j}")
    b.extra["inputs"] = {k: e.procedure for k, e in (("rates", rates), ("g_drift", g_drift))
                         if e is not None}
    return b, info


@register_estimator(
    "imu.gyro_g_drift_8pos", outputs=_OUT8, columns=_COLS, design=_design8,
    inputs={"rates": _S_IN},
    params={**_PARAMS, "report_combination": "without S: report the combinations "
                                             "b_jm + s_jm Omega_E sin(lat)/g (flagged)"})
def gyro_g_drift_8pos(rows, *, rates: Estimate | None = None, gravity: float = G_N,
                      gravity_u: float = 0.0, latitude: float | None = None,
                      weights: str = "auto", drift_term: bool = False,
                      fixed: Mapping[str, tuple[float, float]] | None = None,
                      report_combination: bool = False, unit: str = "V",
                      solution: str = "closed_form") -> Estimate:
    """g-free gyro bias B_w and g-sensitivity M_g from 8 static positions with Earth rate.

    LS on [1, f] with the rate term S w fixed (S from ``rates`` or ``--fix``, its covariance
    propagated); the redundancy of positions 1/5 and 3/7 checks S and the meridian alignment.
    ``closed_form``: over the balanced positions (eq. 4.42 on the standard plan), the closure
    reading only checks drift; ``lsq``: over every reading.
    """
    proc = "imu.gyro_g_drift_8pos"
    check_solution(solution, proc)
    rows = check_rows(rows, proc)
    clos: list[int] = []
    if solution == "closed_form":
        step1, _, clos = split_rows(rows, proc, gravity, drift_term)
        all_rows, rows = rows, [rows[i] for i in step1]
    if rates is None and not any(n in (fixed or {}) for n in s_names()) and report_combination:
        b, _ = fit_triad(rows, proc, triad="gyro", blocks=("bias", "linear"), gravity=gravity,
                         gravity_u=gravity_u, latitude=latitude, weights=weights,
                         drift_term=drift_term, unit=unit)
        b.flag("combination_only")
        b.warnings.append("no S: g_sens_matrix_jm is b_jm + s_jm Omega_E sin(lat)/g and bias_j "
                          "contains the horizontal Earth rate terms")
        return b.estimate(per_flags={n: ("combination",) for n in b.names()})
    us = None
    if solution == "closed_form":
        rows, us = equal_weights(rows, proc)
    b, info = _fit(rows, proc, ("bias", "linear", "rate"), rates, None, fixed, gravity=gravity,
                   gravity_u=gravity_u, latitude=latitude, weights=weights,
                   drift_term=drift_term, unit=unit)
    if us is not None:
        restore_u(b, info, us)
        closure_check(b, all_rows, clos, proc, gravity)
    b.extra["solution"] = solution
    return b.estimate()


@register_estimator(
    "imu.gyro_g2_drift_11pos", outputs=_OUT11, columns=_COLS, design=_design11,
    inputs={"rates": _S_IN, "g_drift": _G_IN},
    params={**_PARAMS, "mechanical": "note the M_g2 (squares) aliasing when True"})
def gyro_g2_drift_11pos(rows, *, rates: Estimate | None = None,
                        g_drift: Estimate | None = None, gravity: float = G_N,
                        gravity_u: float = 0.0, latitude: float | None = None,
                        weights: str = "auto", drift_term: bool = False,
                        fixed: Mapping[str, tuple[float, float]] | None = None,
                        mechanical: bool = False, unit: str = "V",
                        solution: str = "closed_form") -> Estimate:
    """Gyro cross-product drift M_2g from 8 positions plus three tilts (Earth rate, S fixed).

    ``closed_form`` (default): the two-step form, B_w and M_g from the balanced positions, M_2g
    from the tilted residuals (eqs. 4.42, 4.45-4.47 corrected, on the standard plan); ``lsq``:
    one LS on [1, f, f_x f_y, f_y f_z, f_z f_x] over every reading. Both with S w fixed; with
    ``g_drift`` the bias and M_g are fixed too (covariance propagated) and both are the same.
    Products seen at one position only get dof 0.
    """
    proc = "imu.gyro_g2_drift_11pos"
    check_solution(solution, proc)
    rows = check_rows(rows, proc)
    if solution == "closed_form" and g_drift is None:
        step1, tilted, clos = split_rows(rows, proc, gravity, drift_term)
        sub, us = equal_weights([rows[i] for i in step1], proc)
        b, info = _fit(sub, proc, ("bias", "linear", "rate"), rates, None,
                       fixed, gravity=gravity, gravity_u=gravity_u, latitude=latitude,
                       weights=weights, drift_term=drift_term, unit=unit)
        restore_u(b, info, us)
        closure_check(b, rows, clos, proc, gravity)
        tilt_step(b, info, [rows[i] for i in tilted], proc, gravity, latitude, drift_term, unit)
    else:
        b, info = _fit(rows, proc, ("bias", "linear", "products", "rate"), rates, g_drift, fixed,
                       gravity=gravity, gravity_u=gravity_u, latitude=latitude, weights=weights,
                       drift_term=drift_term, unit=unit)
    b.extra["solution"] = solution if g_drift is None else "g_drift_fixed"
    _in_rate_units(b, info, unit, G_N**2, "g2_drift_per_g2_{j}{t}", "g2_matrix_{j}")
    q = regressors(rows, proc, ("bias", "linear", "products"), gravity, None)["q"]
    seen = (np.abs(q) > 1e-9 * gravity**2).sum(axis=0)
    dof0, per = {}, {}
    for k, pr in enumerate(_PROD):
        if seen[k] <= 1:
            for j in AXES:
                dof0[f"g2_matrix_{j}_{pr}"] = 0.0
                per[f"g2_matrix_{j}_{pr}"] = ("no_internal_check",)
    if dof0:
        b.warnings.append("cross products seen at one position only: dof = 0 (no internal "
                          "check); consider redundant_tilts")
    if mechanical:
        b.flag("squares_aliased")
        b.warnings.append("mechanical gyro: the squares M_g2 alias into bias_j "
                          "(g^2 (n_j1 + n_j2 + 2 n_j3)/4), g2_matrix_j_xy ((n_j1 + n_j2 - 2 "
                          "n_j3)/2) and g2_matrix_j_yz, _zx ((n_j2 - n_j1)/2) and cannot be "
                          "separated in 1 g" if b.extra["solution"] != "lsq" else
                          "mechanical gyro: the squares M_g2 cannot be separated in 1 g; with "
                          "solution 'lsq' they spread over bias_j, g_sens_matrix_jz and "
                          "g2_matrix_j_* by the plan's weights (the stated aliasing is that of "
                          "solution 'closed_form')")
    return b.estimate(per_flags=per, dof_override=dof0)


# --------------------------------------------------------------------------- closed forms

def closed_form_8pos(U: np.ndarray, S: np.ndarray, gravity: float,
                     latitude: float) -> tuple[np.ndarray, np.ndarray]:
    """Eq. 4.42 (row-generic): U (8 x 3, positions 1-8 of the standard table, spindle north).
    Returns (B_w (3,), M_g (3 x 3))."""
    U = np.asarray(U, float)
    sl, cl = np.sin(latitude), np.cos(latitude)
    M = np.zeros((3, 3))
    M[:, 0] = (U[7] - U[5]) / (2 * gravity) - S[:, 0] * OMEGA_E * sl / gravity
    M[:, 1] = (U[1] - U[3]) / (2 * gravity) - S[:, 1] * OMEGA_E * sl / gravity
    M[:, 2] = (U[0] - U[2] + U[4] - U[6]) / (4 * gravity) - S[:, 2] * OMEGA_E * sl / gravity
    B = U.mean(axis=0) - OMEGA_E * cl / 2 * (S[:, 0] + S[:, 1])
    return B, M


def closed_form_g2(U9: np.ndarray, U10: np.ndarray, U11: np.ndarray, B: np.ndarray,
                   S: np.ndarray, Mg: np.ndarray, gravity: float, latitude: float,
                   delta: float, printed: bool = False) -> np.ndarray:
    """Eqs. 4.45-4.47: l (3 x 3, columns xy, yz, zx). ``printed`` uses the printed eq. 4.46
    (no leading minus: returns -l_j3)."""
    g, W = gravity, OMEGA_E
    sd, cd, sl, cl = np.sin(delta), np.cos(delta), np.sin(latitude), np.cos(latitude)
    k = 2.0 / (g**2 * np.sin(2 * delta))
    s, b = S, Mg
    l2 = k * (U9 - B - s[:, 0] * W * cl - s[:, 1] * W * sl * sd - s[:, 2] * W * sl * cd
              - b[:, 1] * g * sd - b[:, 2] * g * cd)
    l3 = (1 if printed else -1) * k * (U10 - B + s[:, 0] * W * sl * sd - s[:, 1] * W * cl
                                       - s[:, 2] * W * sl * cd + b[:, 0] * g * sd
                                       - b[:, 2] * g * cd)
    l1 = k * (U11 - B - s[:, 0] * W * sl * sd - s[:, 1] * W * sl * cd - s[:, 2] * W * cl
              - b[:, 0] * g * sd - b[:, 1] * g * cd)
    return np.column_stack([l1, l2, l3])


def l21_45deg(U11_y: float, B_y: float, S: np.ndarray, Mg: np.ndarray, gravity: float,
              latitude: float, printed: bool = False) -> float:
    """The 45 deg form of l_21 (channel y, column xy); ``printed`` uses s_32 for s_23."""
    g, W, r2 = gravity, OMEGA_E, np.sqrt(2) / 2
    s23 = S[2, 1] if printed else S[1, 2]
    return 2 / g**2 * (U11_y - B_y - s23 * W * np.cos(latitude)
                       - r2 * W * np.sin(latitude) * (S[1, 0] + S[1, 1])
                       - r2 * g * (Mg[1, 0] + Mg[1, 1]))


__all__: Sequence[str] = ("gyro_g_drift_8pos", "gyro_g2_drift_11pos", "closed_form_8pos",
                          "closed_form_g2", "l21_45deg")
