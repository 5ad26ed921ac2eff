"""Five-term noise model fitted to an Allan variance table (``stats.allan_fit``).

σ²(τ) = R²τ²/2 + K²τ/3 + (2 ln 2/π) B² + N²/τ + 3Q²/τ² = Σ_p C_p τ^p, p = -2..2.

Method A (the estimate): weighted non-negative least squares on σ², weights
(n_c - 1) / (2 σ⁴) iterated with the model σ⁴, columns of W^½A scaled to unit norm before the
Lawson-Hanson NNLS. Uncertainties are "fit-only" (the LS covariance of the active terms, which
ignores the correlation between τ points) unless a Monte Carlo scatter replaces them
(:mod:`.noise_sim`). Method B (cross-check): slope read-offs on the log-log curve.

Status per term: ``dominant`` (its share of the fitted σ² exceeds 50 % at some fitted τ),
``present`` (C > 0, never dominant: poorly determined), ``absent`` (NNLS clamped it at zero
although a term of twice its detection limit would have dominated somewhere in the fit range)
and ``not_identifiable`` (not even that: the record is too short or the τ range too narrow to
tell; its value is then only an upper bound).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Any, Sequence

import numpy as np
from scipy.optimize import nnls

from inertest_dsl.errors import ProcedureError

from .allan_variance import AllanTable

TERMS = ("Q", "N", "B", "K", "R")
POWER = {"Q": -2, "N": -1, "B": 0, "K": 1, "R": 2}
B_PLATEAU = 2.0 * math.log(2.0) / math.pi      # σ² floor per B²
SLOPE = {"Q": -1.0, "N": -0.5, "B": 0.0, "K": 0.5, "R": 1.0}
READ_AT = {"Q": math.sqrt(3.0), "N": 1.0, "K": 3.0, "R": math.sqrt(2.0)}


def coefficient(term: str, C: float) -> float:
    """Noise coefficient from its σ² coefficient C_p."""
    C = max(C, 0.0)
    return {"Q": math.sqrt(C / 3.0), "N": math.sqrt(C), "B": math.sqrt(C / B_PLATEAU),
            "K": math.sqrt(3.0 * C), "R": math.sqrt(2.0 * C)}[term]


def model_coefficient(term: str, value: float) -> float:
    """σ² coefficient C_p of a noise coefficient (inverse of :func:`coefficient`)."""
    return {"Q": 3.0 * value**2, "N": value**2, "B": B_PLATEAU * value**2,
            "K": value**2 / 3.0, "R": value**2 / 2.0}[term]


def model_avar(tau: Any, **coeffs: float) -> np.ndarray:
    """The five-term σ²(τ) for coefficients given by name (Q=, N=, B=, K=, R=)."""
    t = np.asarray(tau, dtype=float)
    return sum(model_coefficient(k, v) * t ** POWER[k] for k, v in coeffs.items() if v)  \
        + np.zeros_like(t)


@dataclass
class AllanFit:
    """Result of :func:`allan_fit`; coefficients and u in the record's unit (SI)."""

    value: dict[str, float]
    u: dict[str, float]
    status: dict[str, str]
    C: dict[str, float]
    cov_C: np.ndarray
    read_off: dict[str, float | None]
    disagree: list[str]
    sigma_min: float
    tau_min: float
    tau_fit: np.ndarray
    avar_fit: np.ndarray
    used: np.ndarray
    iterations: int
    uncertainty: str = "fit-only"
    warnings: list[str] = field(default_factory=list)


def _nnls_weighted(A: np.ndarray, y: np.ndarray, w: np.ndarray) -> np.ndarray:
    sw = np.sqrt(w)
    Aw = A * sw[:, None]
    scale = np.linalg.norm(Aw, axis=0)
    scale[scale == 0] = 1.0
    c, _ = nnls(Aw / scale, y * sw, maxiter=50 * A.shape[1])
    return c / scale


def allan_fit(table: AllanTable, *, terms: Sequence[str] = TERMS, tau_range: Sequence[float] | None = None,
              include_low_confidence: bool = False, max_iter: int = 10) -> AllanFit:
    """Method A weighted NNLS of the five-term model, statuses, and Method B read-offs.

    Raises
    ------
    ProcedureError
        Unknown terms, or fewer than 6 usable τ points.
    """
    bad = [t for t in terms if t not in TERMS]
    if bad or not terms:
        raise ProcedureError(f"stats.allan_fit: unknown term(s) {', '.join(bad) or '(none)'} "
                             f"(terms are {', '.join(TERMS)})")
    terms = [t for t in TERMS if t in terms]
    if table.avar.size and np.all(table.avar == 0.0):  # a constant record: no noise at all
        z = {t: 0.0 for t in TERMS}
        st = {t: ("absent" if t in terms else "not_fitted") for t in TERMS}
        return AllanFit(value=dict(z), u=dict(z), status=st, C=dict(z),
                        cov_C=np.zeros((len(terms), len(terms))), read_off={t: None for t in TERMS},
                        disagree=[], sigma_min=0.0, tau_min=float(table.tau[0]),
                        tau_fit=table.tau, avar_fit=table.avar, used=np.ones(table.tau.size, bool),
                        iterations=0, warnings=["constant record: every Allan variance is 0"])
    use = np.isfinite(table.avar) & (table.avar > 0)
    if not include_low_confidence:
        use &= ~table.low_confidence
    if tau_range is not None:
        lo, hi = float(tau_range[0]), float(tau_range[1])
        use &= (table.tau >= lo) & (table.tau <= hi)
    if use.sum() < 6:
        raise ProcedureError(f"stats.allan_fit needs at least 6 usable τ points; this table has "
                             f"{int(use.sum())} (a longer record, or include_low_confidence)")
    tau, y, nc = table.tau[use], table.avar[use], table.n_clusters[use].astype(float)
    A = np.column_stack([tau ** POWER[t] for t in terms])
    dof = np.maximum(nc - 1.0, 1.0)
    sig4 = y**2
    c = _nnls_weighted(A, y, dof / (2.0 * sig4))
    it = 1
    for it in range(2, max_iter + 1):
        fit = A @ c
        sig4 = np.where(fit > 0, fit, y) ** 2
        c_new = _nnls_weighted(A, y, dof / (2.0 * sig4))
        change = np.max(np.abs(c_new - c) / np.maximum(np.abs(c_new), 1e-300 + np.abs(c)))
        c = c_new
        if change < 1e-6:
            break
    w = dof / (2.0 * np.where(A @ c > 0, A @ c, y) ** 2)
    warnings: list[str] = []
    cov = _covariance(A, w, c > 0)
    cov_all = _covariance(A, w, np.ones(c.size, dtype=bool))
    fit = A @ c
    C = dict(zip(terms, c))
    value, u, status = {}, {}, {}
    decade = math.log10(tau[-1] / tau[0]) >= 1.0
    for k, t in enumerate(terms):
        share = c[k] * A[:, k] / np.where(fit > 0, fit, 1.0)
        value[t] = coefficient(t, c[k])
        uC = math.sqrt(cov[k, k]) if c[k] > 0 and np.isfinite(cov[k, k]) else \
            math.sqrt(max(cov_all[k, k], 0.0))
        if c[k] > 0:
            # delta method: d(coef)/dC = coef / (2C)
            u[t] = value[t] * uC / (2.0 * c[k])
            status[t] = "dominant" if np.any(share > 0.5) else "present"
        else:
            u[t] = coefficient(t, 2.0 * uC) / 2.0   # value + 2u: the upper bound at C = 2u(C)
            probe = 2.0 * uC * A[:, k]
            status[t] = "absent" if np.any(probe > 0.5 * (fit + probe)) else "not_identifiable"
        if not decade and status[t] in ("absent", "present"):
            status[t] = "not_identifiable"
    for t in TERMS:
        if t not in terms:
            value[t], u[t], status[t], C[t] = 0.0, 0.0, "not_fitted", 0.0
    read = read_offs(tau, np.sqrt(y))
    disagree = [t for t in terms if read.get(t) and status[t] in ("dominant", "present")
                and abs(read[t] / value[t] - 1.0) > 0.3]
    if disagree:
        warnings.append("Method A and the slope read-offs differ by more than 30 % for "
                        + ", ".join(disagree))
    if _runs_structure(np.sign(y - fit)[::3]):  # every third point: neighbours correlate
        warnings.append("the fit residuals have structure (runs test): a sinusoidal disturbance "
                        "or a term outside the five-term model")
    imin = int(np.argmin(table.avar[use]))
    return AllanFit(value=value, u=u, status=status, C=C, cov_C=cov, read_off=read,
                    disagree=disagree, sigma_min=float(np.sqrt(y[imin])), tau_min=float(tau[imin]),
                    tau_fit=tau, avar_fit=fit, used=use, iterations=it, warnings=warnings)


def _covariance(A: np.ndarray, w: np.ndarray, active: np.ndarray) -> np.ndarray:
    m = A.shape[1]
    cov = np.full((m, m), np.nan)
    idx = np.flatnonzero(active)
    if idx.size == 0:
        return cov
    Aa = A[:, idx] * np.sqrt(w)[:, None]
    scale = np.linalg.norm(Aa, axis=0)
    G = np.linalg.pinv((Aa / scale).T @ (Aa / scale)) / np.outer(scale, scale)
    cov[np.ix_(idx, idx)] = G
    return cov


def _runs_structure(signs: np.ndarray) -> bool:
    """Wald-Wolfowitz runs test on residual signs: too few runs at the 1 % level."""
    s = signs[signs != 0]
    n1, n2 = int(np.sum(s > 0)), int(np.sum(s < 0))
    n = n1 + n2
    if n1 < 5 or n2 < 5:
        return False
    runs = 1 + int(np.sum(s[1:] != s[:-1]))
    mu = 2.0 * n1 * n2 / n + 1.0
    var = (mu - 1.0) * (mu - 2.0) / (n - 1.0)
    return var > 0 and (runs - mu) / math.sqrt(var) < -2.576


def read_offs(tau: np.ndarray, adev: np.ndarray) -> dict[str, float | None]:
    """Method B: each term from the longest τ range where the local slope is within ±0.1 of
    its own, a fixed-slope line there, evaluated at the term's read-off τ (B: the minimum)."""
    lt, la = np.log10(tau), np.log10(adev)
    out: dict[str, float | None] = {t: None for t in TERMS}
    if tau.size < 3:
        return out
    slope = np.gradient(la, lt)
    if slope.size >= 3:
        slope = np.convolve(slope, np.ones(3) / 3.0, mode="same")
        slope[0], slope[-1] = slope[1], slope[-2]
    for t, a in SLOPE.items():
        ok = np.abs(slope - a) <= 0.1
        best, start = (0, 0), None
        for i, flag in enumerate(np.append(ok, False)):
            if flag and start is None:
                start = i
            elif not flag and start is not None:
                if i - start > best[1] - best[0]:
                    best = (start, i)
                start = None
        if best[1] - best[0] < 2:
            continue
        sl = slice(*best)
        if t == "B":
            out[t] = float(np.min(adev[sl]) / math.sqrt(B_PLATEAU))
            continue
        logC = float(np.mean(la[sl] - a * lt[sl]))
        out[t] = float(10 ** logC * READ_AT[t] ** a)
    return out
