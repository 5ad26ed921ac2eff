"""Temperature models of bias and scale factor, derived estimators.

The first argument maps the temperature index to the inner procedure's Estimate (default inner
procedure ``accel.tumble_2pos``): ``{T_K: Estimate}``, or a sequence of ``(key, Estimate)`` pairs
when a temperature repeats (key = T in K, or a tuple whose first item is T). The fit uses the
measured instrument temperature ``extra["T_dut"]`` when the inner Estimate has it, else the key.
Every ``bias_<ch>`` / ``scale_factor_<ch>`` present in all inner estimates is fitted against
``dT = T - nominal`` with the inner u as weights. Slope names carry the channel suffix:
``bias_tempco_x``, ``bias_tempco_below_x``, ``tempco_poly_bias_x_2``.
"""

from __future__ import annotations

import re
from dataclasses import replace
from typing import Any, Callable, Mapping, Sequence

import numpy as np
from scipy import stats as sps

from inertest_dsl.errors import ProcedureError
from inertest_dsl.estimates import Column, Estimate, Param, register_estimator

from ._result import Builder

_PARAMS = {
    "nominal": Param("nominal temperature T_H [K], default 298.15", "temperature"),
    "T_u": Param("standard uncertainty of each measured temperature [K], default 0.5",
                 "temperature_difference"),
    "weights": "'auto' (relative when n - p >= 3, else absolute), 'absolute' or 'relative'",
    "nominal_tol": Param("points within this of T_H count as T_H repeats [K], default 1",
                         "temperature_difference"),
}
_COLS = {"T": Column("temperature of the inner results (extra['T_dut'] of a run)", "temperature",
                     True)}


def _points(estimates: Any, proc: str) -> list[tuple[float, Estimate]]:
    items = list(estimates.items()) if isinstance(estimates, Mapping) else list(estimates)
    out = []
    for key, est in items:
        if not isinstance(est, Estimate):
            raise ProcedureError(f"{proc} needs an Estimate per temperature; got {type(est).__name__}")
        k = key[0] if isinstance(key, (tuple, list)) else key
        T = est.extra.get("T_dut", k) if est.extra else k
        try:
            out.append((float(T), est))
        except (TypeError, ValueError):
            raise ProcedureError(f"{proc}: temperature key {key!r} is not a number in K") from None
    return out


def _channels(points: list[tuple[float, Estimate]]) -> list[str]:
    common = set.intersection(*(set(e.parameters) for _, e in points))
    ch = sorted(m.group(1) for nm in common if (m := re.fullmatch(r"bias_([a-z0-9]+)", nm))
                and f"scale_factor_{m.group(1)}" in common)
    return ch


def _series(points, name: str) -> tuple[np.ndarray, np.ndarray, str]:
    v = np.array([e[name].value for _, e in points])
    u = np.array([e[name].u for _, e in points])
    return v, u, points[0][1][name].unit


class _Fit:
    """Weighted LS of one parameter's values against a basis of dT (re-solved for T changes)."""

    def __init__(self, proc: str, basis: Callable[[np.ndarray], np.ndarray], v, u, dT, mode, p):
        self.basis, n = basis, len(v)
        if mode not in ("auto", "absolute", "relative"):
            raise ProcedureError(f"{proc}: weights must be 'auto', 'absolute' or 'relative'")
        self.exact = bool(np.all(u == 0))
        if self.exact and n - p > 0:
            # exact inner values (no u): unit weights, scatter from the residuals - never u = 1
            # in the parameter's unit
            self.w = np.ones(n)
            c = self.solve(v, dT)
            r = v - basis(dT) @ c
            self.cov, self.dof = np.eye(n) * float(np.sum(r**2)) / (n - p), n - p
        elif self.exact:
            self.w, self.cov, self.dof = np.ones(n), np.zeros((n, n)), None
        elif np.any(u <= 0):
            raise ProcedureError(f"{proc}: every inner estimate needs u > 0 (or all u = 0)")
        else:
            self.w = 1.0 / u**2
            absolute = mode == "absolute" or (mode == "auto" and n - p < 3)
            if not absolute and n - p <= 0:
                raise ProcedureError(f"{proc}: relative weights need more points than parameters")
            c = self.solve(v, dT)
            r = v - basis(dT) @ c
            self.chi2 = float(np.sum(self.w * r**2))
            s2 = 1.0 if absolute else self.chi2 / (n - p)
            self.cov, self.dof = np.diag(s2 / self.w), (None if absolute else n - p)
        self.absolute = self.dof is None and not self.exact
        self.residuals = v - basis(dT) @ self.solve(v, dT)
        self.chi2 = float(np.sum(self.w * self.residuals**2))

    def solve(self, v: np.ndarray, dT: np.ndarray) -> np.ndarray:
        X = self.basis(dT) * np.sqrt(self.w)[:, None]
        d = np.linalg.norm(X, axis=0)
        c, *_ = np.linalg.lstsq(X / d, v * np.sqrt(self.w), rcond=None)
        return c / d


def _run(proc: str, estimates: Any, basis: Any, p: Any,
         outputs: Callable[[Builder, str, str, str, Callable], None], nominal: float, T_u: float,
         weights: str, params: Sequence[str] | None, nominal_tol: float,
         guard: Callable[[np.ndarray], None]) -> Estimate:
    pts = _points(estimates, proc)
    if not pts:
        raise ProcedureError(f"{proc} needs inner estimates at two or more temperatures; got none")
    T = np.array([t for t, _ in pts])
    dT = T - nominal
    guard(dT)
    chans = _channels(pts)
    names = list(params) if params else [f"{k}_{c}" for c in chans for k in ("bias", "scale_factor")]
    if not names:
        raise ProcedureError(f"{proc}: the inner estimates have no common bias_<ch> and "
                             "scale_factor_<ch> parameters")
    missing = [nm for nm in names if any(nm not in e.parameters for _, e in pts)]
    if missing:
        raise ProcedureError(f"{proc}: parameter {missing[0]} is missing from some inner estimates")
    b = Builder(proc)
    Ti = b.add_base(T, np.zeros((len(T), len(T))), np.eye(len(T)) * T_u**2)
    at_h = np.flatnonzero(np.abs(dT) <= nominal_tol)
    for nm in names:
        v, u, unit = _series(pts, nm)
        bas, pp = basis(nm, v, u, dT) if not isinstance(p, int) else (basis, p)
        fit = _Fit(proc, bas, v, u, dT, weights, pp)
        vi = b.add_base(v, fit.cov, dof=fit.dof)
        coef = (lambda z, fit=fit, vi=vi: fit.solve(z[vi], z[Ti] - nominal))
        ch = nm.split("_")[-1]
        outputs(b, nm, f"_{ch}", unit, coef)
        b.extra.setdefault("fits", {})[nm] = {"chi2": fit.chi2, "dof": len(v) - pp,
                                              "weighting": "absolute" if fit.absolute else "relative"}
        b.residuals = np.concatenate([b.residuals, fit.residuals])
        if fit.absolute and len(v) - pp > 0 and fit.chi2 > sps.chi2.ppf(0.99, len(v) - pp):
            b.warnings.append(f"{nm}: residuals of the {proc} model are significant "
                              f"(chi2 = {fit.chi2:.3g}, dof {len(v) - pp})")
            b.flag("model_residual_significant")
        if at_h.size >= 2:
            i, j = at_h[0], at_h[-1]
            r = fit.residuals  # compare after removing the model's own temperature effect
            if abs(r[j] - r[i]) > 2 * np.hypot(u[i], u[j]):
                b.flag("thermal_hysteresis_or_drift")
        if proc == "thermal.accel_piecewise":
            for side in (dT < -nominal_tol, dT > nominal_tol):
                seg = side | (np.abs(dT) <= nominal_tol)
                if side.sum() >= 2 and seg.sum() >= 3 and np.all(u > 0):
                    X = np.column_stack([np.ones(seg.sum()), dT[seg]]) / u[seg, None]
                    c, *_ = np.linalg.lstsq(X, v[seg] / u[seg], rcond=None)
                    chi2 = float(np.sum((v[seg] / u[seg] - X @ c) ** 2))
                    if chi2 > sps.chi2.ppf(0.99, seg.sum() - 2):
                        b.flag("nonlinear_within_segment")
    b.extra.update(temperatures=T.tolist(), nominal=nominal,
                   validity_range=(float(T.min()), float(T.max())))
    return b.estimate()


def _temps(rows: Any) -> np.ndarray:
    if isinstance(rows, Mapping):
        rows = list(rows.keys())
    out = []
    for r in rows:
        if isinstance(r, Mapping):
            out.append(float(r.get("T_dut", r.get("T"))))
        else:
            out.append(float(r[0] if isinstance(r, (tuple, list)) else r))
    return np.array(out)


# --------------------------------------------------------------------------- linear

def _lin_basis(dT: np.ndarray) -> np.ndarray:
    return np.column_stack([np.ones_like(dT), dT])


def _design_linear(rows: Any, nominal: float = 298.15, **_: Any):
    return _lin_basis(_temps(rows) - nominal), ["bias_x", "bias_tempco_x"]


_LIN_OUT = {"bias": "V", "scale_factor": "V/(m/s^2)", "bias_tempco": "V/K",
            "scale_factor_tempco": "V/(m/s^2)/K", "scale_factor_tempco_rel": "1/K"}


@register_estimator("thermal.accel_linear", kind="derived", columns=_COLS, design=_design_linear,
                    outputs={**{f"{k}_{c}": u for k, u in _LIN_OUT.items() for c in "xyz"}},
                    params={**_PARAMS, "min_delta_T": Param("smallest allowed max |dT| [K], default 10",
                                                              "temperature_difference")})
def accel_linear(estimates: Any, *, nominal: float = 298.15, T_u: float = 0.5,
                 weights: str = "auto", nominal_tol: float = 1.0, min_delta_T: float = 10.0) -> Estimate:
    """u0(T) = u0_H + alpha dT, k(T) = k_H + beta dT (eq. 2.80); beta_rel = beta / k_H."""
    proc = "thermal.accel_linear"

    def guard(dT):
        if dT.size < 2 or np.ptp(dT) == 0:
            raise ProcedureError(f"{proc} needs inner estimates at two or more distinct temperatures")
        if np.max(np.abs(dT)) < min_delta_T:
            raise ProcedureError(f"{proc} needs |T - T_H| >= {min_delta_T:g} K at some point; "
                                 f"got at most {np.max(np.abs(dT)):.3g} K")

    def outputs(b, nm, suf, unit, coef):
        b.out(nm, unit, lambda z: coef(z)[0])
        kind = "bias" if nm.startswith("bias") else "scale_factor"
        b.out(f"{kind}_tempco{suf}", f"{unit}/K", lambda z: coef(z)[1])
        if kind == "scale_factor":
            b.out(f"scale_factor_tempco_rel{suf}", "1/K", lambda z: coef(z)[1] / coef(z)[0])

    return _run(proc, estimates, _lin_basis, 2, outputs, nominal, T_u, weights, None, nominal_tol, guard)


# --------------------------------------------------------------------------- piecewise

def _hinge_basis(dT: np.ndarray) -> np.ndarray:
    return np.column_stack([np.ones_like(dT), np.minimum(dT, 0), np.maximum(dT, 0)])


def _design_piecewise(rows: Any, nominal: float = 298.15, **_: Any):
    return _hinge_basis(_temps(rows) - nominal), ["bias_x", "bias_tempco_below_x", "bias_tempco_above_x"]


_PW_OUT = {"bias_tempco_below": "V/K", "bias_tempco_above": "V/K",
           "scale_factor_tempco_rel_below": "1/K", "scale_factor_tempco_rel_above": "1/K"}


@register_estimator("thermal.accel_piecewise", kind="derived", columns=_COLS,
                    design=_design_piecewise, params=_PARAMS,
                    outputs={f"{k}_{c}": u for k, u in {"bias": "V", "scale_factor": "V/(m/s^2)",
                                                           **_PW_OUT}.items() for c in "xyz"})
def accel_piecewise(estimates: Any, *, nominal: float = 298.15, T_u: float = 0.5,
                    weights: str = "auto", nominal_tol: float = 1.0) -> Estimate:
    """Hinge basis [1, min(dT, 0), max(dT, 0)]: slopes with respect to (T - T_H) on both segments
    (the printed lower-segment scale-factor formula with dT1 = T_H - T1 has the wrong sign)."""
    proc = "thermal.accel_piecewise"

    def guard(dT):
        if not (np.any(dT < -nominal_tol) and np.any(dT > nominal_tol)):
            raise ProcedureError(f"{proc} needs at least one temperature below and one above T_H "
                                 f"(beyond {nominal_tol:g} K); got dT = "
                                 + ", ".join(f"{x:.3g} K" for x in dT))

    def outputs(b, nm, suf, unit, coef):
        b.out(nm, unit, lambda z: coef(z)[0])
        if nm.startswith("bias"):
            b.out(f"bias_tempco_below{suf}", f"{unit}/K", lambda z: coef(z)[1])
            b.out(f"bias_tempco_above{suf}", f"{unit}/K", lambda z: coef(z)[2])
        else:
            b.out(f"scale_factor_tempco_rel_below{suf}", "1/K", lambda z: coef(z)[1] / coef(z)[0])
            b.out(f"scale_factor_tempco_rel_above{suf}", "1/K", lambda z: coef(z)[2] / coef(z)[0])

    return _run(proc, estimates, _hinge_basis, 3, outputs, nominal, T_u, weights, None, nominal_tol, guard)


# --------------------------------------------------------------------------- cubic

def _kunit(unit: str, k: int) -> str:
    return unit if k == 0 else f"{unit}/K" if k == 1 else f"{unit}/K^{k}"


def _poly_basis(degree: int) -> Callable[[np.ndarray], np.ndarray]:
    """Raw powers of dT; the column normalisation of the solver does the dT/100 K scaling."""
    return lambda dT: np.vander(dT, degree + 1, increasing=True)


def _design_cubic(rows: Any, nominal: float = 298.15, degree: int = 3, **_: Any):
    return _poly_basis(degree)(_temps(rows) - nominal), [f"tempco_poly_bias_x_{k}" for k in range(degree + 1)]


def _pick_degree(proc: str, v, u, dT, weights: str, degree: int) -> int:
    """Lowest degree whose higher terms are not significant, by backward elimination: from
    ``degree`` down, drop the top term while it is below 2u in the fit of that degree.

    The u of a term comes from the inner u (absolute weights), else from the residual scatter;
    with exact inner values and no residual degrees of freedom nothing can be tested, so the
    full degree is kept.
    """
    for d in range(degree, 1, -1):
        f = _Fit(proc, _poly_basis(d), v, u, dT, weights, d + 1)
        X = _poly_basis(d)(dT) * np.sqrt(f.w)[:, None]
        dof = len(v) - d - 1
        if f.absolute:
            s2 = 1.0
        elif dof > 0:
            s2 = f.chi2 / dof
        else:
            return d
        top = f.solve(v, dT)[-1]
        u_top = np.sqrt(max(np.linalg.pinv(X.T @ X)[-1, -1] * s2, 0.0))
        # a term at rounding level of the data is not significant even when the scatter is 0
        tiny = 1e3 * np.finfo(float).eps * max(float(np.max(np.abs(v))), 1e-300) \
            / max(float(np.max(np.abs(dT))) ** d, 1e-300)
        if abs(top) >= 2 * u_top and abs(top) > tiny:
            return d
    return 1


@register_estimator("thermal.accel_cubic", kind="derived", columns=_COLS, design=_design_cubic,
                    outputs={**{f"{p}_{c}": u for p, u in (("bias", "V"), ("scale_factor", "V/(m/s^2)"))
                                for c in "xyz"},
                             **{f"tempco_poly_{p}_{c}_{k}": _kunit(u, k)
                                for p, u in (("bias", "V"), ("scale_factor", "V/(m/s^2)"))
                                for c in "xyz" for k in range(4)}},
                    params={**_PARAMS, "degree": "polynomial degree, default 3",
                            "select_degree": "keep the lowest degree whose next term is not significant",
                            "parameters": "inner parameter names to fit (default bias_<ch>, scale_factor_<ch>)"})
def accel_cubic(estimates: Any, *, nominal: float = 298.15, T_u: float = 0.5, weights: str = "auto",
                nominal_tol: float = 1.0, degree: int = 3, select_degree: bool = False,
                parameters: Sequence[str] | None = None) -> Estimate:
    """k(T) = c0 + c1 dT + c2 dT^2 + c3 dT^3 per parameter (eqs. 2.86-2.88), by weighted LS with
    column scaling; ``tempco_poly_<param>_<k>`` in the parameter's unit x K^-k."""
    proc = "thermal.accel_cubic"
    warn: list[str] = []
    chosen: dict[str, int] = {}

    def guard(dT):
        nd = np.unique(np.round(dT, 9)).size
        if nd < degree + 1:
            raise ProcedureError(f"{proc} needs at least {degree + 1} distinct temperatures for "
                                 f"degree {degree}; got {nd}")
        if dT.size - (degree + 1) < 2:
            warn.append(f"only {dT.size - degree - 1} residual degrees of freedom")

    def basis(nm, v, u, dT):
        d = _pick_degree(proc, v, u, dT, weights, degree) if select_degree else degree
        chosen[nm] = d
        return _poly_basis(d), d + 1

    def outputs(b, nm, suf, unit, coef):
        b.out(nm, unit, lambda z: coef(z)[0])          # value at T_H (= c0)
        for k in range(chosen[nm] + 1):
            b.out(f"tempco_poly_{nm}_{k}", _kunit(unit, k),
                  lambda z, k=k: coef(z)[k])

    est = _run(proc, estimates, basis, None, outputs, nominal, T_u, weights, parameters,
               nominal_tol, guard)
    return replace(est, warnings=tuple(warn) + est.warnings, extra={**est.extra, "degree": chosen})
