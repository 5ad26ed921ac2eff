"""Derived rate-gyro procedures over repeated gyro.rate_table results.

* ``gyro.rate_repeatability``: run-to-run scatter of scale factor and bias. The first argument
  holds one inner Estimate per run (``{run: Estimate}`` or ``(key, Estimate)`` pairs). Mean, sample
  SD (n - 1), relative SD, range; the run-to-run part net of the within-run uncertainty
  (``*_sd_run`` = sqrt(max(s² - mean u_r², 0))) and a chi-square test (5 %) of the scatter
  against the within-run uncertainties.
* ``gyro.rate_sf_temperature``: scale factor and bias against temperature. One inner Estimate per
  temperature (the measured DUT temperature ``extra['T_dut']`` when present, else the key, K).
  Weighted LS S(T) = S0 [1 + kS dT (+ kS2 dT²)] and b(T) = b0 + k0 dT with dT = T - nominal;
  thermal hysteresis = last minus first value at the nominal temperature; a run whose DUT
  temperature is off its setpoint by more than ``soak_guard`` is flagged ``soak_not_met``.
"""

from __future__ import annotations

from typing import Any, Mapping, Sequence

import numpy as np
from scipy import stats as sps

from inertest_dsl.errors import ProcedureError
from inertest_dsl.estimates import Column, Estimate, Param, register_estimator

from ._linfit import LinearFit
from ._result import Builder, param

_COLS = {"scale_factor": Column("scale factor of each inner run", "dimensionless", True),
         "bias": Column("bias of each inner run", "channel", True)}


def _points(estimates: Any, proc: str, need: Sequence[str]) -> list[tuple[Any, Estimate]]:
    items = list(estimates.items()) if isinstance(estimates, Mapping) else list(estimates)
    out = []
    for key, est in items:
        if not isinstance(est, Estimate):
            raise ProcedureError(f"{proc} needs an Estimate per inner run; got "
                                 f"{type(est).__name__}")
        missing = [n for n in need if n not in est.parameters]
        if missing:
            raise ProcedureError(f"{proc}: inner result {key!r} has no {', '.join(missing)}")
        out.append((key[0] if isinstance(key, (tuple, list)) else key, est))
    return out


def _vu(points, name):
    v = np.array([e[name].value for _, e in points])
    u = np.array([e[name].u for _, e in points])
    return v, u, points[0][1][name].unit


# --------------------------------------------------------------------------- repeatability

def _spread(b: Builder, v: np.ndarray, u: np.ndarray, name: str, unit: str,
            rel: bool = False) -> bool:
    n = v.size
    s = float(np.std(v, ddof=1))
    m = float(np.mean(v))
    us = s / np.sqrt(2 * (n - 1))
    b.stat_params += [param(f"{name}_mean", m, max(s, float(np.sqrt(np.mean(u**2)))) / np.sqrt(n),
                            unit, n - 1),
                      param(f"{name}_sd", s, us, unit, n - 1),
                      param(f"{name}_range", float(np.ptp(v)), us * 2, unit, n - 1,
                            ("statistic",))]
    net = float(np.sqrt(max(s**2 - np.mean(u**2), 0.0)))
    b.stat_params.append(param(f"{name}_sd_run", net, max(us, float(np.sqrt(np.mean(u**2))) /
                                                          np.sqrt(2 * (n - 1))), unit, n - 1))
    if rel:
        b.stat_params.append(param(f"{name}_sd_ppm", s / abs(m), us / abs(m), "1", n - 1))
        b.stat_params.append(param(f"{name}_sd_run_rel", net / abs(m), us / abs(m), "1", n - 1))
    chi2 = float(np.sum((v - m) ** 2 / np.maximum(u, 1e-300) ** 2))
    b.extra[f"{name}_chi2"] = chi2
    return chi2 > sps.chi2.ppf(0.95, n - 1)


@register_estimator(
    "gyro.rate_repeatability", kind="derived", columns=_COLS,
    outputs={**{f"scale_factor_{k}": "V/(rad/s)" for k in ("mean", "sd", "range", "sd_run")},
             "scale_factor_sd_ppm": "1", "scale_factor_sd_run_rel": "1",
             **{f"bias_{k}": "V" for k in ("mean", "sd", "range", "sd_run")}},
    params={"unit": "output unit of the channel, default 'V'"})
def rate_repeatability(estimates: Any, *, unit: str = "V") -> Estimate:
    """Run-to-run mean, SD (n - 1), relative SD and range of scale factor and bias."""
    proc = "gyro.rate_repeatability"
    pts = _points(estimates, proc, ("scale_factor", "bias"))
    if len(pts) < 3:
        raise ProcedureError(f"{proc} needs at least 3 runs for an SD; got {len(pts)}")
    b = Builder(proc)
    if len(pts) < 5:
        b.warnings.append(f"{len(pts)} runs: at least 5 recommended")
    S, uS, su = _vu(pts, "scale_factor")
    B, uB, bu = _vu(pts, "bias")
    for name, v, u, un, rel in (("scale_factor", S, uS, su, True), ("bias", B, uB, bu, False)):
        if _spread(b, v, u, name, un, rel):
            b.flag(f"{name}_scatter_exceeds_within_run")
            b.warnings.append(f"{name}: the run-to-run scatter exceeds the within-run "
                              "uncertainty (chi-square, 5 %)")
    b.extra["runs"] = [{"run": k, "scale_factor": e["scale_factor"].value,
                        "scale_factor_u": e["scale_factor"].u, "bias": e["bias"].value,
                        "bias_u": e["bias"].u} for k, e in pts]
    return b.estimate()


# --------------------------------------------------------------------------- temperature

_TPARAMS = {
    "nominal": Param("reference temperature T0 [K], default 293.15", "temperature"),
    "quadratic": "also fit kS2 (dT²) of the scale factor; needs 4 temperatures",
    "soak_guard": Param("flag a run whose mean DUT temperature is further than this from its "
                        "setpoint [K], default 0.5", "temperature_difference"),
    "weights": "'auto' (relative when n - p >= 3, else absolute), 'absolute' or 'relative'",
}


def _tfit(proc, v, u, dT, order, weights):
    A = np.column_stack([dT**k for k in range(order + 1)])
    if weights not in ("auto", "absolute", "relative"):
        raise ProcedureError(f"{proc}: weights must be 'auto', 'absolute' or 'relative'")
    if np.all(u > 0):
        absolute = weights == "absolute" or (weights == "auto" and v.size - A.shape[1] < 3)
        return LinearFit(proc, A, v, [f"c{k}" for k in range(order + 1)], 1 / u**2, absolute)
    return LinearFit(proc, A, v, [f"c{k}" for k in range(order + 1)], None, False)


@register_estimator(
    "gyro.rate_sf_temperature", kind="derived",
    columns={**_COLS, "T": Column("DUT temperature of each inner run", "temperature", True)},
    outputs={"scale_factor": "V/(rad/s)", "bias": "V", "scale_factor_tempco_rel": "1/K",
             "scale_factor_tempco_rel_2": "1/K^2", "scale_factor_tempco": "V/(rad/s)/K",
             "bias_tempco": "V/K", "bias_tempco_in": "rad/s/K",
             "thermal_hysteresis_sf": "V/(rad/s)", "thermal_hysteresis_bias": "V"},
    params=_TPARAMS)
def rate_sf_temperature(estimates: Any, *, nominal: float = 293.15, quadratic: bool = False,
                        soak_guard: float = 0.5, weights: str = "auto") -> Estimate:
    """kS (relative SF tempco), k0 (bias tempco) and the values at T0 by weighted LS."""
    proc = "gyro.rate_sf_temperature"
    pts = _points(estimates, proc, ("scale_factor", "bias"))
    keys = []
    for k, _ in pts:
        try:
            keys.append(float(k))
        except (TypeError, ValueError):
            raise ProcedureError(f"{proc}: temperature key {k!r} is not a number in K") from None
    T = np.array([float(e.extra.get("T_dut") or k) for k, (_, e) in zip(keys, pts)])
    need = 4 if quadratic else 3
    if np.unique(np.round(T, 3)).size < need:
        raise ProcedureError(f"{proc} needs at least {need} distinct temperatures"
                             f"{' for the quadratic fit' if quadratic else ''}; got "
                             f"{np.unique(np.round(T, 3)).size}")
    dT = T - nominal
    S, uS, su = _vu(pts, "scale_factor")
    B, uB, bu = _vu(pts, "bias")
    fs = _tfit(proc, S, uS, dT, 2 if quadratic else 1, weights)
    fb = _tfit(proc, B, uB, dT, 1, weights)
    b = Builder(proc)
    zs = b.add_base(S, fs.cov_y, dof=fs.dof)
    zb = b.add_base(B, fb.cov_y, dof=fb.dof)
    cs = lambda z: fs.coef(z[zs])  # noqa: E731
    cb = lambda z: fb.coef(z[zb])  # noqa: E731
    b.out("scale_factor", su, lambda z: cs(z)[0])
    b.out("scale_factor_tempco", f"{su}/K", lambda z: cs(z)[1])
    b.out("scale_factor_tempco_rel", "1/K", lambda z: cs(z)[1] / cs(z)[0])
    if quadratic:
        b.out("scale_factor_tempco_rel_2", "1/K^2", lambda z: cs(z)[2] / cs(z)[0])
    b.out("bias", bu, lambda z: cb(z)[0])
    b.out("bias_tempco", f"{bu}/K", lambda z: cb(z)[1])
    b.out("bias_tempco_in", "rad/s/K", lambda z: cb(z)[1] / cs(z)[0])
    near = [i for i in range(len(pts)) if abs(keys[i] - nominal) <= max(soak_guard, 1.0)]
    if len(near) >= 2:
        i0, i1 = near[0], near[-1]
        b.out("thermal_hysteresis_sf", su, lambda z: z[zs][i1] - z[zs][i0])
        b.out("thermal_hysteresis_bias", bu, lambda z: z[zb][i1] - z[zb][i0])
    off = [(keys[i], T[i]) for i in range(len(pts)) if abs(T[i] - keys[i]) > soak_guard]
    if off:
        b.flag("soak_not_met")
        b.warnings.append("soak criterion not met: DUT at " + ", ".join(
            f"{t - 273.15:.2f} degC for setpoint {k - 273.15:.2f} degC" for k, t in off))
    b.extra.update(T=T.tolist(), scale_factor_T=S.tolist(), bias_T=B.tolist(),
                   nominal=nominal)
    dofs = {n: fs.dof for n in ("scale_factor", "scale_factor_tempco", "scale_factor_tempco_rel",
                                "scale_factor_tempco_rel_2", "bias_tempco_in")}
    dofs.update({n: fb.dof for n in ("bias", "bias_tempco")})
    dofs.update(thermal_hysteresis_sf=None, thermal_hysteresis_bias=None)
    return b.estimate(dof_override=dofs)
