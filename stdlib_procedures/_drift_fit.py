"""Weighted least squares of floated-gyro dwell drifts on given regressors (direct least squares).

Shared by the environmental gyro procedures (centrifuge, vibration): each dwell gives the drift
``y = S_TM i - e_I . omega`` with the standard uncertainty of its torquer-current mean and an
optional extra per-dwell variance (a Type B term such as the Earth-rate residue of a partial arm
revolution). The torquer conversion ``S_TM`` multiplies every reading: its uncertainty is a fully
correlated Type B term.
"""

from __future__ import annotations

from typing import Sequence

import numpy as np

from inertest_dsl.errors import ProcedureError

from . import _floated as F
from ._result import Builder, stat_param


def rank_guard(proc: str, X: np.ndarray, params: Sequence[str], g: float) -> None:
    """Refuse a design that does not separate every parameter, naming the combination."""
    n = np.linalg.norm(X, axis=0)
    Xn = X / np.where(n == 0, 1, n)
    s = np.linalg.svd(Xn, compute_uv=False)
    if s[-1] / s[0] < 1e-10:
        combos = F.confounded(X, params, g)
        raise ProcedureError(f"{proc}: the dwells do not separate every coefficient; "
                             f"determined only as a combination: {'; '.join(combos) or 'rank'}")


def variance_component(X: np.ndarray, y: np.ndarray, L: np.ndarray) -> float:
    """The common variance s2 >= 0 of the dwell means beside the known per-dwell variances
    ``L``: the root of chi2(s2) = sum r^2 / (s2 + L) = n - p, r the residuals of the fit
    weighted by 1 / (s2 + L) (bisection; chi2 falls as s2 grows)."""
    n, p = X.shape
    dof = n - p
    scale = float(np.sum((y - X @ np.linalg.lstsq(X, y, rcond=None)[0]) ** 2)) / dof
    tiny = 1e-300 + 1e-24 * max(scale, float(np.max(L, initial=0.0)))

    def excess(s2: float) -> float:
        v = s2 + L + tiny
        sig = np.sqrt(v)
        x = np.linalg.lstsq(X / sig[:, None], y / sig, rcond=None)[0]
        return float(np.sum((y - X @ x) ** 2 / v)) - dof

    if scale <= 0 or excess(0.0) <= 0:
        return 0.0
    lo, hi = 0.0, scale
    while excess(hi) > 0:
        lo, hi = hi, 2 * hi
    for _ in range(100):
        mid = 0.5 * (lo + hi)
        lo, hi = (mid, hi) if excess(mid) > 0 else (lo, mid)
    return 0.5 * (lo + hi)


def fit(proc: str, i: np.ndarray, ui: np.ndarray, known_rate: np.ndarray, X: np.ndarray,
        params: Sequence[str], *, torquer_scale: float | None, torquer_scale_u: float = 0.0,
        extra_var: np.ndarray | None = None, g: float = F.G_N,
        component: bool = False) -> tuple[Builder, np.ndarray]:
    """LS of ``S_TM i - known_rate`` on ``X``; returns the builder (base = the parameters) and
    the drifts. Absolute weights when every dwell has a standard uncertainty, else relative
    weights scaled by the reduced chi-square; ``component``: the dwell variance is a common
    variance estimated from the residuals (:func:`variance_component`) plus ``extra_var``
    (for records whose within-window scatter is not noise, e.g. a turning Earth rate)."""
    if torquer_scale is None or torquer_scale == 0:
        raise ProcedureError(f"{proc} needs the torquer conversion torquer_scale (rad/s/A, from "
                             "the gyro's passport or a calibration)")
    n, p = X.shape
    if n < p or (n == p and not np.all(ui > 0)):
        raise ProcedureError(f"{proc}: {n} dwells cannot determine {p} parameters with their "
                             "uncertainties (add angles or levels)")
    rank_guard(proc, X, params, g)
    y = torquer_scale * i - known_rate
    var = (torquer_scale * ui) ** 2
    if extra_var is not None:
        var = var + extra_var
    absolute = bool(np.all(ui > 0))
    if component and n > p:
        L = np.zeros(n) if extra_var is None else np.asarray(extra_var, dtype=float)
        var = variance_component(X, y, L) + L
        absolute = bool(np.all(var > 0))
        b_dof: float | None = n - p
    else:
        b_dof = None if absolute else n - p
    sig = np.sqrt(var) if absolute else np.ones_like(y)
    Xw, yw = X / sig[:, None], y / sig
    P = np.linalg.inv(Xw.T @ Xw)
    x = np.linalg.lstsq(Xw, yw, rcond=None)[0]
    res = y - X @ x
    dof = n - p
    cov = P if absolute else P * float(res @ res) / max(dof, 1)
    b = Builder(proc)
    b.add_base(x, cov, dof=b_dof)
    if torquer_scale_u:
        b.add_covB(P @ Xw.T @ (i / sig), torquer_scale_u ** 2)
    b.residuals = res
    b.extra["torquer_scale"] = torquer_scale
    b.extra["drift"] = [float(v) for v in y]
    if dof > 0:
        b.stat_params.append(stat_param("rms_residual", float(np.sqrt(res @ res / dof)), dof,
                                        "rad/s"))
    return b, y
