"""Static gravity-field estimators of a single accelerometer.

``accel.tumble_2pos``, ``accel.cross_coupling_6pos``, ``accel.sequential_rotations``. The IA is
body x (channel suffix ``_x``), PA = y, OA = z. Readings: column ``u`` (+ ``u_u``); geometry from
``f_x, f_y, f_z`` or the tags ``angle`` (rad, head angle of mount S_z), ``mounting`` (``S_z`` /
``S_y``) and, for the 6-position test, ``position`` (1..6 or ``+x_up`` ...).
"""

from __future__ import annotations

import dataclasses
from typing import Any, Mapping, Sequence

import numpy as np

from inertest_dsl.errors import ProcedureError
from inertest_dsl.estimates import Column, Estimate, Param, register_estimator

from . import stats
from ._linfit import LinearFit, base_with_gravity
from ._result import Builder, param, stat_param
from ._rows import G_N, check_rows, col, deg, has, readings, specific_force, weighting

_COMMON_PARAMS = {
    "gravity": Param("site gravity g [m/s^2], default 9.80665", "acceleration"),
    "gravity_u": Param("standard uncertainty of g [m/s^2], default 0", "acceleration"),
    "weights": "'auto' (relative when n - p >= 3, else absolute), 'absolute' or 'relative'",
    "unit": "output unit of the channel, default 'V'",
}
_COLS = {
    "u": Column("channel mean", "channel", True),
    "u_u": Column("standard uncertainty of the mean (needed without residual dof)", "channel"),
    "angle": Column("head angle theta of the mount (or the f_* columns)", "angle"),
    "mounting": Column("'S_z' (default) or 'S_y'"),
    "f_x": Column("nominal specific force, body x (with f_y, f_z: instead of the tags)",
                  "acceleration"),
    "f_y": Column("... body y", "acceleration"), "f_z": Column("... body z", "acceleration"),
}


def _angles_text(rows: Sequence[Mapping[str, Any]]) -> str:
    if has(rows, "angle"):
        angs = sorted({round(float(np.degrees(float(r["angle"]))) % 360.0, 6) for r in rows})
        return ", ".join(f"{a:g} deg" for a in angs)
    return f"{len(rows)} readings without the IA vertical both ways"


# --------------------------------------------------------------------------- tumble_2pos

def _design_2pos(rows: Sequence[Mapping[str, Any]], gravity: float = G_N, **_: Any):
    f = specific_force(check_rows(rows, "accel.tumble_2pos"), "accel.tumble_2pos", gravity, "S_z")
    return np.column_stack([np.ones(len(f)), f[:, 0]]), ["bias_x", "scale_factor_x"]


@register_estimator(
    "accel.tumble_2pos",
    outputs={"bias_x": "V", "scale_factor_x": "V/(m/s^2)", "bias_in_x": "m/s^2"},
    columns=_COLS, design=_design_2pos,
    params={**_COMMON_PARAMS, "pendulous": "True for pendulous parts (flag even_terms_in_bias)"})
def tumble_2pos(rows: Sequence[Mapping[str, Any]], *, gravity: float = G_N, gravity_u: float = 0.0,
                weights: str = "auto", pendulous: bool = False, unit: str = "V") -> Estimate:
    """Bias and scale factor from the IA down / IA up pair (LS of u = u0 + k_x f_x; ABBA repeats
    and read-back angles accepted). A negative k_x is kept and flagged ``polarity_reversed``."""
    proc = "accel.tumble_2pos"
    rows = check_rows(rows, proc)
    A, names = _design_2pos(rows, gravity)
    fx = A[:, 1]
    up, down = fx > 0.5 * gravity, fx < -0.5 * gravity
    if not up.any() or not down.any():
        raise ProcedureError(f"{proc} needs readings at angle 90 deg and 270 deg (IA up and IA down); "
                             f"got {_angles_text(rows)} only")
    y, u = readings(rows, "u", proc)
    w, absolute = weighting(u, len(y), 2, proc, weights)
    fit = LinearFit(proc, A, y, names, w, absolute, powers=[0, 1], g0=gravity)
    b = Builder(proc)
    (sy,), gi = base_with_gravity(b, [fit], [y], gravity, gravity_u)
    c = lambda z: fit.coef(z[sy], z[gi])  # noqa: E731
    b.out("bias_x", unit, lambda z: c(z)[0])
    b.out("scale_factor_x", f"{unit}/(m/s^2)", lambda z: c(z)[1])
    b.out("bias_in_x", "m/s^2", lambda z: c(z)[0] / c(z)[1])
    b.residuals = fit.res.residuals
    k = fit.coef(y)[1]
    if k < 0:
        b.flag("polarity_reversed")
    if pendulous:
        b.flag("even_terms_in_bias")
    uu = u if u is not None else np.full(len(y), fit.sigma_out or 0.0)
    if abs(y[up].mean() - y[down].mean()) < 10 * float(np.mean(uu)):
        b.warnings.append("|u_up - u_down| < 10 u: IA probably not vertical or instrument not working")
    b.extra["sigma_hat"] = fit.sigma_out
    b.warnings.extend(fit.res.warnings)
    return b.estimate()


# --------------------------------------------------------------------------- cross_coupling_6pos

_NAMES6 = ["bias_x", "scale_factor_x", "cross_coupling_xy", "cross_coupling_xz"]


def _design_6pos(rows: Sequence[Mapping[str, Any]], gravity: float = G_N, **_: Any):
    proc = "accel.cross_coupling_6pos"
    f = specific_force(check_rows(rows, proc), proc, gravity, "S_z", positions=True)
    return np.column_stack([np.ones(len(f)), f]), list(_NAMES6)


@register_estimator(
    "accel.cross_coupling_6pos",
    outputs={"bias_x": "V", "bias_pair_mean_x": "V", "bias_pair_mean_y": "V",
             "bias_pair_mean_z": "V", "scale_factor_x": "V/(m/s^2)",
             "cross_coupling_xy": "V/(m/s^2)", "cross_coupling_xz": "V/(m/s^2)",
             "misalignment_xz": "rad", "misalignment_xy": "rad", "nonlin_2_x": "1/(m/s^2)",
             "cross_square_pp_x": "1/(m/s^2)", "sigma_hat": "V"},
    columns={**_COLS, "position": Column("1..6 (textbook order) or +x_up, -x_up, ..., "
                                         "instead of mounting + angle")},
    design=_design_6pos,
    params={**_COMMON_PARAMS, "K_oo_zero": "instrument declares K_oo = 0: even-term extension"})
def cross_coupling_6pos(rows: Sequence[Mapping[str, Any]], *, gravity: float = G_N,
                        gravity_u: float = 0.0, weights: str = "auto", K_oo_zero: bool = False,
                        unit: str = "V") -> Estimate:
    """u0, k_x, k_y, k_z by LS on rows [1, f_x, f_y, f_z]; pair means; misalignments. Without
    the remount (no z up/down) k_z is dropped and ``kz_not_measured`` is flagged."""
    proc = "accel.cross_coupling_6pos"
    rows = check_rows(rows, proc)
    A, names = _design_6pos(rows, gravity)
    y, u = readings(rows, "u", proc)
    rep = stats.observability(A, names)
    kz = True
    if "cross_coupling_xz" in rep["unobservable"]:
        A, names, kz = A[:, :3], names[:3], False
        rep = stats.observability(A, names)
    if rep["unobservable"]:
        raise ProcedureError(f"{proc}: the positions do not determine {', '.join(rep['unobservable'])}; "
                             "it needs each axis up and down (180 deg apart)")
    p = A.shape[1]
    w, absolute = weighting(u, len(y), p, proc, weights)
    fit = LinearFit(proc, A, y, names, w, absolute, powers=[0, 1, 1, 1][:p], g0=gravity)
    b = Builder(proc)
    (sy,), gi = base_with_gravity(b, [fit], [y], gravity, gravity_u)
    c = lambda z: fit.coef(z[sy], z[gi])  # noqa: E731
    # pair means: half-sum of the mean up and mean down readings of each vertical axis
    f = A[:, 1:] if kz else np.column_stack([A[:, 1:], np.zeros(len(y))])
    pair: dict[str, np.ndarray] = {}
    for ax, a in zip("xyz", range(3)):
        upm, dnm = f[:, a] > 0.9 * gravity, f[:, a] < -0.9 * gravity
        if upm.any() and dnm.any():
            pair[ax] = 0.5 * (upm / upm.sum() + dnm / dnm.sum())
    ext = K_oo_zero and kz and all(a in pair for a in "xyz")
    if K_oo_zero and not ext:
        b.warnings.append("even-term extension needs all three up/down pairs; not applied")
    if ext:
        b.out("bias_x", unit, lambda z: pair["z"] @ z[sy])
    else:
        b.out("bias_x", unit, lambda z: c(z)[0])
    for ax, q in pair.items():
        b.out(f"bias_pair_mean_{ax}", unit, lambda z, q=q: q @ z[sy])
    b.out("scale_factor_x", f"{unit}/(m/s^2)", lambda z: c(z)[1])
    b.out("cross_coupling_xy", f"{unit}/(m/s^2)", lambda z: c(z)[2])
    if kz:
        b.out("cross_coupling_xz", f"{unit}/(m/s^2)", lambda z: c(z)[3])
    b.out("misalignment_xz", "rad", lambda z: c(z)[2] / c(z)[1])
    if kz:
        b.out("misalignment_xy", "rad", lambda z: -c(z)[3] / c(z)[1])
    else:
        b.flag("kz_not_measured")
    if ext:
        m = lambda z, a: pair[a] @ z[sy]  # noqa: E731
        b.out("nonlin_2_x", "1/(m/s^2)", lambda z: (m(z, "x") - m(z, "z")) / (c(z)[1] * z[gi] ** 2))
        b.out("cross_square_pp_x", "1/(m/s^2)",
              lambda z: (m(z, "y") - m(z, "z")) / (c(z)[1] * z[gi] ** 2))
    b.residuals = fit.res.residuals
    if fit.coef(y)[1] < 0:
        b.flag("polarity_reversed")
    if len(pair) >= 2:  # significant spread of the pair means
        qs = list(pair.values())
        cy = fit.cov_y
        for i in range(len(qs)):
            for j in range(i + 1, len(qs)):
                d = qs[i] - qs[j]
                if abs(d @ y) > 2 * np.sqrt(d @ cy @ d):
                    b.flag("even_terms_present")
    if fit.sigma_out is not None:
        b.stat_params.append(stat_param("sigma_hat", fit.sigma_out, fit.res.dof, unit))
    b.warnings.extend(fit.res.warnings)
    return b.estimate()


# --------------------------------------------------------------------------- sequential_rotations

_SEQ_NAMES = ["bias_x", "scale_factor_x", "cross_coupling_xy", "vibropendulous_x", "head_zero_error"]


def _head_angles(rows: Sequence[Mapping[str, Any]], proc: str, convention: str) -> np.ndarray:
    if convention not in ("spec", "textbook"):
        raise ProcedureError(f"{proc}: convention must be 'spec' or 'textbook'; got {convention!r}")
    if has(rows, "f_x", "f_y"):
        a = np.arctan2(col(rows, "f_x", proc), col(rows, "f_y", proc))
    elif has(rows, "angle"):
        a = col(rows, "angle", proc) + (np.pi if convention == "textbook" else 0.0)
    else:
        raise ProcedureError(f"{proc} needs the tag 'angle' (rad, mount S_z) or columns f_x, f_y")
    return a


def _fourier(a: np.ndarray, harmonics: int) -> np.ndarray:
    cols = [np.ones_like(a), np.sin(a), np.cos(a)]
    if harmonics >= 2:
        cols += [np.sin(2 * a), np.cos(2 * a)]
    return np.column_stack(cols)


def _design_seq(rows: Sequence[Mapping[str, Any]], gravity: float = G_N, harmonics: int = 2,
                convention: str = "spec", **_: Any):
    """Observability design in the physical parameters. Columns: 1, g sin a, g cos a (u0, k_x,
    k_y at small alpha0) and the second-harmonic pair (k_xy, alpha0), which together map onto the
    (sin 2a, cos 2a) plane; its basis is rotated by 45 deg, (sin 2a +/- cos 2a) g^2/2, because
    k_xy and alpha0 are both lost when either harmonic is missing."""
    proc = "accel.sequential_rotations"
    a = _head_angles(check_rows(rows, proc), proc, convention)
    F = _fourier(a, harmonics)
    A = np.column_stack([F[:, 0], gravity * F[:, 1], gravity * F[:, 2]])
    if harmonics >= 2:
        h = gravity**2 / 2
        A = np.column_stack([A, h * (F[:, 3] + F[:, 4]), h * (F[:, 3] - F[:, 4])])
    return A, _SEQ_NAMES[: A.shape[1]]


@register_estimator(
    "accel.sequential_rotations",
    outputs={"bias_x": "V", "scale_factor_x": "V/(m/s^2)", "cross_coupling_xy": "V/(m/s^2)",
             "vibropendulous_x": "V/(m/s^2)^2", "head_zero_error": "rad",
             "scale_factor_rot": "V/(m/s^2)", **{f"fourier_C{k}": "V" for k in range(5)},
             "sigma_hat": "V", "rms_residual": "V"},
    columns={**_COLS, "angle": Column("head reading alpha of mount S_z (alpha = 0: +y up), or "
                                      "the f_x, f_y columns", "angle")},
    design=_design_seq,
    params={**_COMMON_PARAMS, "harmonics": "2 (full model, default) or 1 (reduced, alpha0 known)",
            "alpha0_known": Param("head zero from a level [rad] (reduced model; comparison)",
                                  "angle"),
            "alpha0_known_u": Param("its standard uncertainty [rad]", "angle"),
            "convention": "'spec' (default) or 'textbook' (alpha_spec = alpha_textbook + 180 deg)"})
def sequential_rotations(rows: Sequence[Mapping[str, Any]], *, gravity: float = G_N,
                         gravity_u: float = 0.0, weights: str = "auto", harmonics: int = 2,
                         alpha0_known: float | None = None, alpha0_known_u: float = 0.0,
                         convention: str = "spec", unit: str = "V") -> Estimate:
    """Fourier LS over N head positions; signed k_xy branch (erratum of eqs. 2.76-2.77)."""
    proc = "accel.sequential_rotations"
    rows = check_rows(rows, proc)
    if harmonics not in (1, 2):
        raise ProcedureError(f"{proc}: harmonics must be 1 or 2; got {harmonics!r}")
    a = _head_angles(rows, proc, convention)
    am = np.mod(a, 2 * np.pi)
    am[np.isclose(am, 2 * np.pi, rtol=0, atol=1e-9)] = 0.0
    distinct = np.unique(np.round(am, 9))
    need = 5 if harmonics == 2 else 3
    if distinct.size < need:
        raise ProcedureError(f"{proc} needs at least {need} distinct head angles; got "
                             f"{distinct.size} ({', '.join(deg(x) for x in distinct)})")
    Ad, names = _design_seq(rows, gravity, harmonics, convention)
    rep = stats.observability(Ad, names)
    if rep["unobservable"]:
        raise ProcedureError(f"{proc}: the head angles ({', '.join(deg(x) for x in distinct)}) do not "
                             f"determine {', '.join(rep['unobservable'])}: a Fourier column is zero; "
                             "use equally spaced angles such as N = 8, 12 or 24 over 360 deg")
    y, u = readings(rows, "u", proc)
    F = _fourier(a, harmonics)
    p = F.shape[1]
    w, absolute = weighting(u, len(y), p, proc, weights)
    fit = LinearFit(proc, F, y, [f"fourier_C{k}" for k in range(p)], w, absolute)
    b = Builder(proc)
    (sy,), gi = base_with_gravity(b, [fit], [y], gravity, gravity_u)
    C = lambda z: fit.coef(z[sy])  # noqa: E731
    if harmonics == 2:
        def a0(z):
            c = C(z)
            return 0.5 * np.arctan(c[4] / c[3]) if c[3] != 0 else np.sign(c[4]) * np.pi / 4
        sgn = lambda x: 1.0 if x >= 0 else -1.0  # noqa: E731
        b.out("bias_x", unit, lambda z: C(z)[0])
        b.out("scale_factor_x", f"{unit}/(m/s^2)",
              lambda z: (C(z)[1] * np.cos(a0(z)) + C(z)[2] * np.sin(a0(z))) / z[gi])
        b.out("cross_coupling_xy", f"{unit}/(m/s^2)",
              lambda z: (-C(z)[1] * np.sin(a0(z)) + C(z)[2] * np.cos(a0(z))) / z[gi])
        b.out("vibropendulous_x", f"{unit}/(m/s^2)^2",
              lambda z: 2 / z[gi] ** 2 * sgn(C(z)[3]) * np.hypot(C(z)[3], C(z)[4]))
        b.out("head_zero_error", "rad", a0)
    else:
        ai = b.add_base([alpha0_known or 0.0], np.zeros((1, 1)), np.array([[alpha0_known_u**2]])).start
        b.out("bias_x", unit, lambda z: C(z)[0])
        b.out("scale_factor_x", f"{unit}/(m/s^2)",
              lambda z: (C(z)[1] * np.cos(z[ai]) + C(z)[2] * np.sin(z[ai])) / z[gi])
        b.out("cross_coupling_xy", f"{unit}/(m/s^2)",
              lambda z: (-C(z)[1] * np.sin(z[ai]) + C(z)[2] * np.cos(z[ai])) / z[gi])
    b.out("scale_factor_rot", f"{unit}/(m/s^2)", lambda z: np.hypot(C(z)[1], C(z)[2]) / z[gi])
    for k in range(p):
        b.out(f"fourier_C{k}", unit, lambda z, k=k: C(z)[k])
    res = fit.res.residuals
    b.residuals = res
    dof = fit.res.dof
    if fit.sigma_out is not None:
        b.stat_params.append(stat_param("sigma_hat", fit.sigma_out, dof, unit))
    b.stat_params.append(stat_param("rms_residual", float(np.sqrt(np.mean(res**2))), dof, unit))
    # drift: closing repeat of the first angle
    same = np.flatnonzero(np.abs(np.angle(np.exp(1j * (a - a[0])))) < 1e-9)
    if same.size > 1:
        i, j = same[0], same[-1]
        uu = u if u is not None else np.full(len(y), fit.sigma_out or 0.0)
        d = y[j] - y[i]
        b.extra["drift_difference"] = float(d)
        if abs(d) > 2 * np.hypot(uu[i], uu[j]):
            b.flag("drift")
    b.warnings.extend(fit.res.warnings)
    est = b.estimate()
    if harmonics == 1:
        return est
    P = dict(est.parameters)
    flags = list(est.flags)
    kxy = P["vibropendulous_x"]
    if abs(kxy.value) < 2 * kxy.u:
        flags.append("alpha0_not_observable")
        P["head_zero_error"] = _with_flags(P["head_zero_error"], "not_significant")
        for nm in ("scale_factor_x", "cross_coupling_xy"):
            P[nm] = _with_flags(P[nm], "depends_on_nonsignificant")
        red = sequential_rotations(rows, gravity=gravity, gravity_u=gravity_u, weights=weights,
                                   harmonics=1, alpha0_known=alpha0_known,
                                   alpha0_known_u=alpha0_known_u, convention=convention, unit=unit)
        est = dataclasses.replace(est, extra={**est.extra, "reduced": dict(red.parameters)})
    if alpha0_known is not None:
        h = P["head_zero_error"]
        if abs(h.value - alpha0_known) > 2 * np.hypot(h.u, alpha0_known_u):
            flags.append("second_harmonic_not_pure_kxy")
    return dataclasses.replace(est, parameters=P, flags=tuple(dict.fromkeys(flags)))


def _with_flags(p: Any, *flags: str) -> Any:
    return param(p.name, p.value, p.u, p.unit, p.dof, tuple(p.flags) + flags)
