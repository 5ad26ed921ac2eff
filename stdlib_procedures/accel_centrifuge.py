"""Centrifuge estimators of a single accelerometer (IA = body x along the arm, toward the spin
axis; body z along the spin axis).

``accel.centrifuge_linear`` (u = c0 + k_x a), ``accel.centrifuge_poly`` (normalised polynomial
up to degree 4: K2, K3, K4) and ``accel.centrifuge_overrange`` (steps above the rated range,
first anomaly, saturation, pre/post shifts). The applied acceleration of a reading is
a = ω² R from its *measured* spin rate (``spin_rate``, or ``spin_rate_sq`` = mean ω²) and the
nominal radius R, or an ``a`` column. The radius and the rate scale enter as Type B terms:
(u(a)/a)² = (u(R)/R)² + (2 u(ω)/ω)².
"""

from __future__ import annotations

from typing import Any, Mapping, Sequence

import numpy as np
from scipy import stats as sps

from inertest_dsl.errors import ProcedureError
from inertest_dsl.estimates import Column, Estimate, Param, register_estimator

from ._linfit import LinearFit
from ._result import Builder, param, stat_param
from ._rows import check_rows, col, has, readings, weighting

_PARAMS = {
    "radius": Param("nominal effective radius R to the proof-mass centre [m] (required)",
                    "length"),
    "radius_u": Param("standard uncertainty of R [m], default 0", "length"),
    "rate_u_rel": "relative standard uncertainty of the measured spin rate (a common scale), "
                  "default 0",
    "weights": "'auto' (relative when n - p >= 3, else absolute), 'absolute' or 'relative'",
    "unit": "output unit of the channel, default 'V'",
}
_COLS = {
    "u": Column("channel mean", "channel", True),
    "u_u": Column("standard uncertainty of the mean", "channel"),
    "spin_rate": Column("mean measured spin rate (or the a column)", "angular_rate"),
    "spin_rate_sq": Column("mean of the squared measured spin rate", "dimensionless"),
    "a": Column("applied centripetal acceleration, instead of spin_rate", "acceleration"),
    "level": Column("commanded level (groups the hysteresis pairs)", "acceleration"),
    "sweep": Column("'up' or 'down' (hysteresis)"),
}


def _accel(rows: Sequence[Mapping[str, Any]], radius: float | None, proc: str,
           nominal: bool = False) -> np.ndarray:
    """a_i = ω_i² R at the nominal radius (or the ``a`` column; the commanded ``level`` for the
    nominal rows of a plan)."""
    if has(rows, "a"):
        return col(rows, "a", proc)
    if nominal and has(rows, "level") and not has(rows, "spin_rate"):
        return col(rows, "level", proc)
    if radius is None or not radius > 0:
        raise ProcedureError(f"{proc} needs the nominal radius 'radius' (m) of the mount")
    if has(rows, "spin_rate_sq"):
        return col(rows, "spin_rate_sq", proc) * radius
    if has(rows, "spin_rate"):
        return col(rows, "spin_rate", proc) ** 2 * radius
    raise ProcedureError(f"{proc} needs the measured spin rate (column 'spin_rate') or the "
                         "applied acceleration (column 'a') of every reading")


def _levels_text(a: np.ndarray) -> str:
    return ", ".join(f"{x / 9.80665:.3g} g" for x in sorted(set(np.round(a, 6))))


def _base(b: Builder, fit: LinearFit, y: np.ndarray, radius: float, radius_u: float,
          rate_u_rel: float) -> tuple[slice, int, int]:
    """Readings, then R and the rate scale ε (a ∝ R (1 + ε)²) as Type B base values."""
    sy = b.add_base(y, fit.cov_y, dof=fit.dof)
    ri = b.add_base([radius], np.zeros((1, 1)), np.array([[radius_u ** 2]])).start
    ei = b.add_base([0.0], np.zeros((1, 1)), np.array([[rate_u_rel ** 2]])).start
    return sy, ri, ei


def _scale(z: np.ndarray, ri: int, ei: int, radius: float) -> float:
    """True-over-nominal acceleration ratio for the base values (R, ε)."""
    return z[ri] * (1.0 + z[ei]) ** 2 / radius


# --------------------------------------------------------------------------- linear

def _design_linear(rows, radius: float | None = None, **_: Any):
    a = _accel(check_rows(rows, "accel.centrifuge_linear"), radius or 1.0,
               "accel.centrifuge_linear", nominal=True)
    return np.column_stack([np.ones_like(a), a]), ["offset_with_gravity_x", "scale_factor_x"]


def hysteresis(a_level: np.ndarray, sweep: list[str], r: np.ndarray) -> dict[float, float]:
    """Up-minus-down mean residual at each level that has both (V)."""
    out = {}
    for lv in sorted(set(np.round(a_level, 9))):
        m = np.isclose(a_level, lv)
        up = [r[i] for i in np.flatnonzero(m) if sweep[i] == "up"]
        dn = [r[i] for i in np.flatnonzero(m) if sweep[i] == "down"]
        if up and dn:
            out[float(lv)] = float(np.mean(up) - np.mean(dn))
    return out


@register_estimator(
    "accel.centrifuge_linear",
    outputs={"offset_with_gravity_x": "V", "scale_factor_x": "V/(m/s^2)",
             "nonlinearity_fs_x": "1", "hysteresis_max_x": "V", "centrifuge_radius_eff": "m",
             "sigma_hat": "V"},
    columns=_COLS, design=_design_linear,
    params={**_PARAMS,
            "full_scale": Param("full-scale input for the nonlinearity [m/s^2], default the "
                                "largest level", "acceleration"),
            "k_static": "static scale factor from accel.tumble_2pos, in V/(m/s^2), for "
                        "R_eff (default: none)",
            "k_static_u": "its standard uncertainty, in V/(m/s^2)"})
def centrifuge_linear(rows: Sequence[Mapping[str, Any]], *, radius: float | None = None,
                      radius_u: float = 0.0, rate_u_rel: float = 0.0, full_scale: float = 0.0,
                      k_static: float = 0.0, k_static_u: float = 0.0, weights: str = "auto",
                      unit: str = "V") -> Estimate:
    """c0 = u_0 + k_z g and k_x by LS on rows [1, ω²R]; residuals, nonlinearity as a fraction
    of the full-scale output, hysteresis (up minus down per level); R_eff = R k_x / k_static
    when the static scale factor is given. u(R) and u(ω) enter k_x as Type B."""
    proc = "accel.centrifuge_linear"
    rows = check_rows(rows, proc)
    a = _accel(rows, radius, proc)
    radius = float(radius) if radius else 1.0
    if len(set(np.round(a, 6))) < 3:
        raise ProcedureError(f"{proc} needs at least 3 distinct levels; got {_levels_text(a)}")
    A = np.column_stack([np.ones_like(a), a])
    y, u = readings(rows, "u", proc)
    w, absolute = weighting(u, len(y), 2, proc, weights)
    fit = LinearFit(proc, A, y, ["offset_with_gravity_x", "scale_factor_x"], w, absolute)
    b = Builder(proc)
    sy, ri, ei = _base(b, fit, y, radius, radius_u, rate_u_rel)
    c = lambda z: fit.coef(z[sy])  # noqa: E731
    b.out("offset_with_gravity_x", unit, lambda z: c(z)[0])
    b.out("scale_factor_x", f"{unit}/(m/s^2)", lambda z: c(z)[1] / _scale(z, ri, ei, radius))
    if k_static:
        ki = b.add_base([k_static], np.zeros((1, 1)), np.array([[k_static_u ** 2]])).start
        b.out("centrifuge_radius_eff", "m", lambda z: z[ri] * c(z)[1] / z[ki])
    r = fit.res.residuals
    b.residuals = r
    c1 = fit.coef(y)[1]
    fs = full_scale or float(np.max(np.abs(a)))
    dof = fit.res.dof
    b.stat_params.append(stat_param("nonlinearity_fs_x", float(np.max(np.abs(r)) / abs(c1 * fs)),
                                    dof, "1"))
    if fit.sigma_out is not None:
        b.stat_params.append(stat_param("sigma_hat", fit.sigma_out, dof, unit))
    if has(rows, "sweep"):
        lv = col(rows, "level", proc) if has(rows, "level") else a
        hy = hysteresis(lv, [str(x.get("sweep")) for x in rows], r)
        if hy:
            b.extra["hysteresis"] = hy
            b.stat_params.append(stat_param("hysteresis_max_x", max(hy.values(), key=abs),
                                            dof, unit))
    b.extra["schedule"] = [{"a": float(x), "rate": float(np.sqrt(x / radius)),
                            "rpm": float(60 * np.sqrt(x / radius) / (2 * np.pi))}
                           for x in sorted(set(np.round(a, 9)))]
    if c1 < 0:
        b.flag("polarity_reversed")
    if dof > 0 and fit.sigma_out and u is not None and fit.sigma_out > 3 * float(np.mean(u)):
        b.warnings.append("linear residuals well above the reading noise: fit "
                          "accel.centrifuge_poly")
    b.warnings.extend(fit.res.warnings)
    return b.estimate()


# --------------------------------------------------------------------------- polynomial

_POLY_UNITS = ["V", "V/(m/s^2)", "V/(m/s^2)^2", "V/(m/s^2)^3", "V/(m/s^2)^4"]
_NL_UNITS = {2: "1/(m/s^2)", 3: "1/(m/s^2)^2", 4: "1/(m/s^2)^3"}


def _vander(x: np.ndarray, d: int) -> np.ndarray:
    return np.column_stack([x ** j for j in range(d + 1)])


def _design_poly(rows, radius: float | None = None, degree: int = 0, **_: Any):
    proc = "accel.centrifuge_poly"
    a = _accel(check_rows(rows, proc), radius or 1.0, proc, nominal=True)
    d = int(degree) or min(4, max(len(set(np.round(a, 6))) - 3, 1))
    names = [f"poly_k{j}_x" for j in range(d + 1)]
    return _vander(a, d), names  # the check normalises columns itself


def select_degree(x: np.ndarray, y: np.ndarray, w: np.ndarray | None, dmax: int,
                  alpha: float = 0.05) -> int:
    """Start at degree 1, add a term while its partial F-test is significant at ``alpha``."""
    ww = np.ones_like(y) if w is None else w

    def rss(d: int) -> float:
        V = _vander(x, d) * np.sqrt(ww)[:, None]
        coef, *_ = np.linalg.lstsq(V, y * np.sqrt(ww), rcond=None)
        r = y * np.sqrt(ww) - V @ coef
        return float(r @ r)

    d = 1
    while d < dmax:
        dof = len(y) - (d + 2)
        if dof <= 0:
            break
        r0, r1 = rss(d), rss(d + 1)
        F = (r0 - r1) / (r1 / dof) if r1 > 0 else np.inf
        if not sps.f.sf(F, 1, dof) < alpha:
            break
        d += 1
    return d


@register_estimator(
    "accel.centrifuge_poly",
    outputs={**{f"poly_k{j}_x": _POLY_UNITS[j] for j in range(5)},
             **{f"nonlin_{j}_x": _NL_UNITS[j] for j in (2, 3, 4)},
             "centrifuge_radius_eff": "m", "radius_error": "m", "degree": "1",
             "sigma_hat": "V"},
    columns=_COLS, design=_design_poly,
    params={**_PARAMS,
            "degree": "polynomial degree 1..4; 0 (default): F-test selection at 5 %",
            "k_static": "static scale factor from accel.tumble_2pos, in V/(m/s^2): separates "
                        "the radius error from the nonlinearity (default: none)",
            "k_static_u": "its standard uncertainty, in V/(m/s^2)"})
def centrifuge_poly(rows: Sequence[Mapping[str, Any]], *, radius: float | None = None,
                    radius_u: float = 0.0, rate_u_rel: float = 0.0, degree: int = 0,
                    k_static: float = 0.0, k_static_u: float = 0.0, weights: str = "auto",
                    unit: str = "V") -> Estimate:
    """k_0 ... k_d of u = Σ k_j a^j by LS on the normalised x = a/a_max (never the raw powers),
    k_j = c_j / a_max^j, K_j = k_j / k_1. With ``k_static`` the effective radius
    R_eff = R k_1 / k_static is reported and K_j are for the true acceleration
    (K_j (R/R_eff)^(j-1)): the radius error is separated from the nonlinearity."""
    proc = "accel.centrifuge_poly"
    rows = check_rows(rows, proc)
    a = _accel(rows, radius, proc)
    radius = float(radius) if radius else 1.0
    n_levels = len(set(np.round(a, 6)))
    a_max = float(np.max(np.abs(a)))
    x = a / a_max
    y, u = readings(rows, "u", proc)
    degree = int(degree)
    if degree and not 1 <= degree <= 4:
        raise ProcedureError(f"{proc}: degree must be 1..4 (or 0 for the F-test); got {degree}")
    w0 = None if u is None else 1.0 / u ** 2
    d = degree or select_degree(x, y, w0, min(4, n_levels - 2))
    if n_levels < d + 1:
        raise ProcedureError(f"{proc}: degree {d} needs at least {d + 1} distinct levels; got "
                             f"{_levels_text(a)}")
    names = [f"poly_k{j}_x" for j in range(d + 1)]
    w, absolute = weighting(u, len(y), d + 1, proc, weights)
    fit = LinearFit(proc, _vander(x, d), y, names, w, absolute)
    b = Builder(proc)
    sy, ri, ei = _base(b, fit, y, radius, radius_u, rate_u_rel)
    c = lambda z: fit.coef(z[sy])  # noqa: E731
    ki = (b.add_base([k_static], np.zeros((1, 1)), np.array([[k_static_u ** 2]])).start
          if k_static else None)

    def kj(z: np.ndarray, j: int) -> float:
        return c(z)[j] / (a_max * _scale(z, ri, ei, radius)) ** j

    for j in range(d + 1):
        b.out(f"poly_k{j}_x", f"{unit}/(m/s^2)^{j}" if j > 1 else _POLY_UNITS[j].replace(
            "V", unit), lambda z, j=j: kj(z, j))
    if ki is not None:
        reff = lambda z: z[ri] * kj(z, 1) / z[ki]  # noqa: E731
        b.out("centrifuge_radius_eff", "m", reff)
        b.out("radius_error", "m", lambda z: reff(z) - z[ri])
    for j in range(2, d + 1):
        if ki is None:
            b.out(f"nonlin_{j}_x", _NL_UNITS[j], lambda z, j=j: kj(z, j) / kj(z, 1))
        else:
            b.out(f"nonlin_{j}_x", _NL_UNITS[j],
                  lambda z, j=j: kj(z, j) / kj(z, 1) * (z[ri] / reff(z)) ** (j - 1))
    b.residuals = fit.res.residuals
    dof = fit.res.dof
    b.stat_params.append(param("degree", float(d), 0.0, "1", flags=("statistic",)))
    if fit.sigma_out is not None:
        b.stat_params.append(stat_param("sigma_hat", fit.sigma_out, dof, unit))
    if float(np.min(np.abs(a))) > 0.1 * a_max:
        b.flag("k0_extrapolated")
    if dof < 2:
        b.warnings.append(f"{dof} residual degree(s) of freedom: add levels")
    cov = fit.res.cov
    sd = np.sqrt(np.clip(np.diag(cov), 0, None))
    with np.errstate(invalid="ignore", divide="ignore"):
        b.extra["correlation"] = (cov / np.outer(sd, sd)).tolist()
    b.warnings.extend(fit.res.warnings)
    return b.estimate()


# --------------------------------------------------------------------------- over-range

def _trend_deviation(a: np.ndarray, y: np.ndarray, u: np.ndarray, i: int) -> tuple[float, float]:
    """Reading i against the trend of the readings before it: (deviation, its standard
    uncertainty). The trend is a quadratic (linear with fewer than 4 points) by absolute
    weights, extrapolated to a_i."""
    d = 2 if i >= 4 else 1
    x0 = float(np.max(np.abs(a[:i])))
    V = _vander(a[:i] / x0, d) / u[:i, None]
    coef, *_ = np.linalg.lstsq(V, y[:i] / u[:i], rcond=None)
    cov = np.linalg.pinv(V.T @ V)
    v = _vander(np.array([a[i] / x0]), d)[0]
    pred = float(v @ coef)
    # a floor at 1e-9 of the output span: noise-free readings have u at rounding level
    floor = 1e-9 * float(np.ptp(y[:i + 1]) + abs(y[i]))
    return float(y[i] - pred), float(np.sqrt(u[i] ** 2 + v @ cov @ v + floor ** 2))


def first_anomaly(a: np.ndarray, y: np.ndarray, u: np.ndarray, jump: float = 5.0,
                  saturation: float = 0.5) -> tuple[int | None, str]:
    """Index of the first step whose reading jumps more than ``jump`` combined standard
    uncertainties from the trend of the steps before it, or whose local slope du/da falls
    below ``saturation`` x the trend slope (saturation, loss of signal); None if none."""
    for i in range(3, len(a)):
        dev, ud = _trend_deviation(a, y, u, i)
        k_trend = float(np.polyfit(a[:i], y[:i], 1)[0])
        slope = (y[i] - y[i - 1]) / (a[i] - a[i - 1]) if a[i] != a[i - 1] else k_trend
        if abs(slope) < saturation * abs(k_trend):
            return i, (f"output saturated at {a[i] / 9.80665:.4g} g (du/da {slope:.4g} against "
                       f"{k_trend:.4g} of the trend)")
        if abs(dev) > jump * ud:
            return i, (f"output jump of {dev:.4g} ({abs(dev) / ud:.1f} u) from the trend at "
                       f"{a[i] / 9.80665:.4g} g")
    return None, ""


def _steps(rows: Sequence[Mapping[str, Any]], radius: float | None, proc: str):
    a = _accel(rows, radius, proc)
    y, u = readings(rows, "u", proc)
    if u is None:
        raise ProcedureError(f"{proc} needs the reading uncertainties (column 'u_u')")
    return a, y, u


def overrange_watch(rows: Sequence[Mapping[str, Any]], *, radius: float | None = None,
                    jump: float = 5.0, **_: Any) -> str | None:
    """Runtime watch of the over-range steps: the reason to stop at the first anomaly."""
    if len(rows) < 4:
        return None
    a, y, u = _steps(rows, radius, "accel.centrifuge_overrange")
    i, why = first_anomaly(a, y, u, jump)
    return why if i is not None else None


def _tumble(inner: Sequence[tuple[Any, Estimate]], k: int, proc: str) -> Estimate:
    if len(inner) < 2:
        raise ProcedureError(f"{proc} needs the pre- and post-calibration results (two inner "
                             f"static calls); got {len(inner)}")
    return inner[0][1] if k == 0 else inner[-1][1]


@register_estimator(
    "accel.centrifuge_overrange",
    outputs={"max_level_reached": "m/s^2", "saturation_level": "m/s^2",
             "first_anomaly_level": "m/s^2", "shift_bias_x": "V", "shift_scale_factor_x":
             "V/(m/s^2)", "aborted": "1"},
    columns=_COLS,
    params={"radius": _PARAMS["radius"], "rated": Param("rated range [m/s^2]", "acceleration"),
            "jump": "anomaly threshold in combined standard uncertainties, default 5",
            "inner": "the pre- and post-calibration results (set by the executor)",
            "stopped": "why the run stopped the steps (set by the executor)",
            "unit": _PARAMS["unit"]},
    watch=overrange_watch)
def centrifuge_overrange(rows: Sequence[Mapping[str, Any]], *, radius: float | None = None,
                         rated: float = 0.0, jump: float = 5.0, inner: Sequence = (),
                         stopped: str = "", unit: str = "V") -> Estimate:
    """Steps above the rated range: the first anomaly (a jump from the trend of the earlier
    steps, or saturation), the highest level survived, and the bias and scale-factor shifts
    post minus pre (static calibrations before and after)."""
    proc = "accel.centrifuge_overrange"
    rows = check_rows(rows, proc, 1)
    a, y, u = _steps(rows, radius, proc)
    pre, post = _tumble(inner, 0, proc), _tumble(inner, 1, proc)
    b = Builder(proc)
    out: dict[str, Any] = {}
    for name in ("bias_x", "scale_factor_x"):
        p0, p1 = pre.parameters.get(name), post.parameters.get(name)
        if p0 is None or p1 is None:
            raise ProcedureError(f"{proc}: the static calibrations have no {name}")
        out[name] = param(f"shift_{name}", p1.value - p0.value, float(np.hypot(p0.u, p1.u)),
                          p0.unit)
    i, why = first_anomaly(a, y, u, jump)
    levels = [param("max_level_reached", float(a[i - 1] if i is not None else a[-1]), 0.0,
                    "m/s^2", flags=("statistic",))]
    if i is not None:
        levels.append(param("first_anomaly_level", float(a[i]), 0.0, "m/s^2",
                            flags=("statistic",)))
        if why.startswith("output saturated"):
            levels.append(param("saturation_level", float(a[i]), 0.0, "m/s^2",
                                flags=("statistic",)))
        b.flag("anomaly")
        b.warnings.append(why)
    stopped_early = bool(stopped)
    levels.append(param("aborted", 1.0 if stopped_early else 0.0, 0.0, "1",
                        flags=("statistic",)))
    if stopped_early:
        b.flag("aborted")
        b.extra["aborted_reason"] = stopped
    b.stat_params.extend([out["bias_x"], out["scale_factor_x"], *levels])
    if rated and float(np.max(a)) <= rated:
        b.warnings.append("no step above the rated range")
    b.extra["steps"] = [{"a": float(x), "u": float(v), "u_u": float(w)}
                        for x, v, w in zip(a, y, u)]
    return b.estimate()


__all__ = ["centrifuge_linear", "centrifuge_overrange", "centrifuge_poly", "first_anomaly",
           "hysteresis", "overrange_watch", "select_degree"]
