"""Data-processing library functions ``stats.*``.

Pure numpy/scipy: gross-error tests (``outliers_tg``, ``outliers_3sigma``), least squares
(``lsq_line``, ``lsq_matrix`` / ``lsq_rows``, ``lsq_poly``) and the static observability check
(``observability``) shared by every estimator.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from math import comb
from typing import Any, Sequence

import numpy as np

from inertest_dsl.errors import ProcedureError

RANK_RTOL = 1e-10        # singular values <= RANK_RTOL * s_max count as zero (30-imu Part 3, guard 1)
NULL_ROW_TOL = 1e-6      # a parameter is unobservable if its row of V0 has norm above this
COND_WARN = 1e8          # conventions §11.6
COND_ADVISORY = 1e3

# Table П1: t_g(q, n), columns q = 0.100, 0.075, 0.050, 0.025 (normative reference data).
TG_Q = (0.100, 0.075, 0.050, 0.025)
TG_TABLE: dict[int, tuple[float, float, float, float]] = {
    3: (1.15, 1.15, 1.15, 1.15), 4: (1.42, 1.44, 1.46, 1.48), 5: (1.60, 1.64, 1.67, 1.72),
    6: (1.73, 1.77, 1.82, 1.89), 7: (1.83, 1.88, 1.94, 2.02), 8: (1.91, 1.96, 2.03, 2.13),
    9: (1.98, 2.04, 2.11, 2.21), 10: (2.03, 2.10, 2.18, 2.29), 11: (2.09, 2.14, 2.23, 2.36),
    12: (2.13, 2.20, 2.29, 2.41), 13: (2.17, 2.24, 2.33, 2.47), 14: (2.21, 2.28, 2.37, 2.50),
    15: (2.25, 2.32, 2.41, 2.55), 16: (2.28, 2.35, 2.44, 2.58), 17: (2.31, 2.38, 2.48, 2.62),
    18: (2.34, 2.41, 2.50, 2.66), 19: (2.36, 2.44, 2.53, 2.68), 20: (2.38, 2.46, 2.56, 2.71),
}


class RankDeficientError(ProcedureError):
    """A design matrix is rank-deficient; ``report`` is the :func:`observability` dict."""

    def __init__(self, message: str, report: dict[str, Any]) -> None:
        super().__init__(message)
        self.report = report


# --------------------------------------------------------------------------- outliers

def tg_grubbs(q: float, n: int) -> float:
    """Grubbs approximation of t_g(q, n) (extension beyond Table П1)."""
    if n < 3:
        raise ProcedureError(f"stats.outliers_tg needs n >= 3 values; got {n}")
    from scipy import stats as _sps  # ~1 s to import: only when an estimator runs

    t = _sps.t.ppf(1.0 - q / n, n - 2)
    return float((n - 1) / np.sqrt(n) * np.sqrt(t * t / (n - 2 + t * t)))


def tg_limit(q: float, n: int, extend: bool = False) -> float:
    """The limit t_g(q, n): Table П1 inside its range, else the Grubbs formula (``extend``)."""
    for k, qq in enumerate(TG_Q):
        if abs(q - qq) < 1e-12 and n in TG_TABLE:
            return TG_TABLE[n][k]
    if not extend:
        raise ProcedureError(f"stats.outliers_tg: q = {q} with n = {n} is not in Table П1 "
                             f"(q in {TG_Q}, 3 <= n <= 20); pass extend=True for the Grubbs formula")
    return tg_grubbs(q, n)


def _mean_s(x: np.ndarray) -> tuple[float, float]:
    return float(np.mean(x)), (float(np.std(x, ddof=1)) if x.size > 1 else 0.0)


def outliers_tg(x: Sequence[float], q: float = 0.05, *, iterate: bool = False,
                max_removed: int = 2, extend: bool = False) -> dict[str, Any]:
    """Gross-error test for small samples by the t_g table (Appendix 1).

    Returns ``{kept, kept_index, rejected: [(index, value, t)], mean, s, n_kept, t_1, t_n,
    t_limit, q, passes, criterion, warnings}``; ``mean`` and ``s`` are recomputed after rejection.
    """
    xa = np.asarray(x, dtype=float).ravel()
    n = xa.size
    if n < 3:
        raise ProcedureError(f"stats.outliers_tg needs at least 3 values; got {n}")
    if not np.all(np.isfinite(xa)):
        raise ProcedureError("stats.outliers_tg: values must be finite")
    if n > 20 and not extend:
        res = outliers_3sigma(xa)
        res["warnings"] = ["n > 20: delegated to stats.outliers_3sigma", *res["warnings"]]
        return res
    warnings: list[str] = []
    if n == 3:
        warnings.append("n = 3: the t_g test rejects about 8.6 % of normal samples whatever q")
    idx = np.arange(n)
    rejected: list[tuple[int, float, float]] = []
    passes = 0
    t1 = tn = tlim = float("nan")
    while True:
        cur = xa[idx]
        m = cur.size
        if m < 3:
            break
        tlim = tg_limit(q, m, extend)
        mean, s = _mean_s(cur)
        order = np.argsort(cur, kind="stable")
        lo, hi = order[0], order[-1]
        if s == 0.0:
            t1 = tn = 0.0
            passes += 1
            break
        t1 = abs(cur[lo] - mean) / s
        tn = abs(cur[hi] - mean) / s
        passes += 1
        budget = (max_removed - len(rejected)) if iterate else 2
        drop: list[tuple[int, float]] = []
        for pos, t in ((lo, t1), (hi, tn)):
            if t > tlim and budget > 0 and all(pos != d for d, _ in drop):
                drop.append((int(pos), float(t)))
                budget -= 1
        if not drop:
            break
        rejected.extend((int(idx[pos]), float(cur[pos]), t) for pos, t in drop)
        idx = np.delete(idx, [pos for pos, _ in drop])
        if not iterate or len(rejected) >= max_removed:
            break
    kept = xa[idx]
    mean, s = _mean_s(kept)
    return {"kept": kept.tolist(), "kept_index": idx.tolist(), "rejected": rejected,
            "mean": mean, "s": s, "n_kept": int(kept.size), "t_1": float(t1), "t_n": float(tn),
            "t_limit": float(tlim), "q": q, "passes": passes, "criterion": "tg",
            "warnings": warnings}


def outliers_3sigma(x: Sequence[float]) -> dict[str, Any]:
    """Three-sigma gross-error test for n > 20, about the core mean without the two extremes."""
    xa = np.asarray(x, dtype=float).ravel()
    n = xa.size
    if not np.all(np.isfinite(xa)):
        raise ProcedureError("stats.outliers_3sigma: values must be finite")
    if n <= 20:
        res = outliers_tg(xa)
        res["warnings"] = ["n <= 20: delegated to stats.outliers_tg", *res["warnings"]]
        return res
    order = np.argsort(xa, kind="stable")
    core = xa[order[1:-1]]
    cmean, cs = _mean_s(core)
    t = np.abs(xa - cmean) / cs if cs > 0 else np.zeros(n)
    bad = t > 3.0
    warnings = []
    if bad.sum() > 0.1 * n:
        warnings.append("more than 10 % of values flagged: distribution not normal or process unstable")
    idx = np.flatnonzero(~bad)
    kept = xa[idx]
    mean, s = _mean_s(kept)
    return {"kept": kept.tolist(), "kept_index": idx.tolist(),
            "rejected": [(int(i), float(xa[i]), float(t[i])) for i in np.flatnonzero(bad)],
            "mean": mean, "s": s, "n_kept": int(kept.size), "core_mean": cmean, "core_s": cs,
            "t_limit": 3.0, "criterion": "3sigma", "passes": 1, "warnings": warnings}


# --------------------------------------------------------------------------- observability

def _scaled(A: np.ndarray, weights: np.ndarray | None) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    Aw = A if weights is None else A * np.sqrt(weights)[:, None]
    d = np.linalg.norm(Aw, axis=0)
    excited = d > 0
    D = np.where(excited, d, 1.0)
    return Aw / D, D, excited


def _rref(M: np.ndarray, tol: float = 1e-9) -> np.ndarray:
    M = M.astype(float).copy()
    rows, cols = M.shape
    r = 0
    for c in range(cols):
        if r >= rows:
            break
        p = r + int(np.argmax(np.abs(M[r:, c])))
        if abs(M[p, c]) <= tol:
            continue
        M[[r, p]] = M[[p, r]]
        M[r] /= M[r, c]
        for k in range(rows):
            if k != r:
                M[k] -= M[k, c] * M[r]
        r += 1
    M[np.abs(M) < tol] = 0.0
    return M[:r]


def observability(A: Any, names: Sequence[str] | None = None, *, weights: Any = None,
                  rtol: float = RANK_RTOL) -> dict[str, Any]:
    """Rank, condition and unobservable parameters of ``A`` (n x m) after column normalisation.

    Thin: a QR of the n x m design first when n > m, so memory is O(n m).
    Returns ``{rank, condition, n_obs, n_params, unobservable, not_excited, null_space,
    alias_groups, warnings}``. ``null_space`` is the reduced row-echelon form of the parameter-
    space null vectors ``D^-1 V0`` as lists of ``(name, coef)``; ``alias_groups`` the names that
    share a null vector.
    """
    A = np.atleast_2d(np.asarray(A, dtype=float))
    n, m = A.shape
    names = list(names) if names is not None else [f"p{k}" for k in range(m)]
    if len(names) != m:
        raise ProcedureError(f"observability: {m} columns but {len(names)} names")
    w = None if weights is None else np.asarray(weights, dtype=float)
    As, D, excited = _scaled(A, w)
    if n > m:
        # the singular values and right vectors of As are those of its m x m triangular factor:
        # O(n m^2) time and O(n m) memory, never an n x n U
        As = np.linalg.qr(As, mode="r")
    s = np.linalg.svd(As, compute_uv=False) if min(n, m) else np.zeros(0)
    _, _, Vt = np.linalg.svd(As) if min(n, m) else (None, None, np.eye(m))
    smax = s[0] if s.size else 0.0
    rank = int(np.sum(s > rtol * smax)) if smax > 0 else 0
    V0 = Vt[rank:].T  # m x (m - rank)
    cond = float(smax / s[m - 1]) if (n >= m and s.size >= m and s[m - 1] > 0) else float("inf")
    unobs = [names[k] for k in range(m) if np.linalg.norm(V0[k]) > NULL_ROW_TOL] if V0.size else []
    null_space: list[list[tuple[str, float]]] = []
    groups: list[list[str]] = []
    if V0.size:
        N = (V0 / D[:, None]).T
        for row in _rref(N / np.max(np.abs(N), axis=1, keepdims=True)):
            rel = [(names[k], float(row[k])) for k in range(m) if row[k] != 0.0]
            null_space.append(rel)
            groups.append([nm for nm, _ in rel])
    warnings = []
    if rank < m:
        warnings.append("rank deficient: unobservable " + ", ".join(unobs))
    elif cond > COND_WARN:
        warnings.append(f"condition number {cond:.3g} > 1e8")
    elif cond > COND_ADVISORY:
        warnings.append(f"weakly observable (condition {cond:.3g}): check the predicted uncertainties")
    return {"rank": rank, "condition": cond, "n_obs": n, "n_params": m, "unobservable": unobs,
            "not_excited": [names[k] for k in range(m) if not excited[k]],
            "null_space": null_space, "alias_groups": groups, "warnings": warnings}


# --------------------------------------------------------------------------- least squares

@dataclass
class LsqResult:
    """Result of :func:`lsq_matrix` (column form)."""

    a: np.ndarray
    cov: np.ndarray
    residuals: np.ndarray
    sigma_hat: float | None
    dof: int
    rank: int
    condition: float
    names: list[str]
    weighting: str                       # "relative" (sigma-hat scaled) or "absolute"
    chi2: float
    birge: float | None
    report: dict[str, Any] = field(default_factory=dict)
    warnings: list[str] = field(default_factory=list)


def weighted_scale(chi2: float, dof: int, cov: np.ndarray, absolute: bool,
                   warnings: list[str]) -> tuple[float | None, float | None, str, np.ndarray]:
    """σ̂, the Birge ratio, the weighting word and the covariance of a weighted fit.

    Absolute weights keep ``cov`` and report the Birge ratio (warning above 2); relative
    weights scale ``cov`` by σ̂² (NaN when dof = 0, with a warning). Appends to ``warnings``."""
    sigma_hat = float(np.sqrt(chi2 / dof)) if dof > 0 else None
    birge = None
    if absolute:
        if dof > 0:
            birge = sigma_hat
            if birge > 2:
                warnings.append(f"Birge ratio {birge:.3g} > 2")
        return sigma_hat, birge, "absolute", cov
    if dof == 0:
        warnings.append("dof = 0: no residual estimate of sigma; give absolute weights")
    return sigma_hat, birge, "relative", cov * (sigma_hat**2 if dof > 0 else np.nan)


def lsq_matrix(X: Any, y: Any, *, weights: Any = None, absolute: bool = False,
               names: Sequence[str] | None = None, allow_rank_deficient: bool = False,
               rtol: float = RANK_RTOL) -> LsqResult:
    """Linear LS ``y = X a`` by SVD of the column-normalised (weighted) design (eq. П3.12).

    ``weights`` are 1/u_i^2 (absolute) or relative weights. With ``absolute`` the covariance is
    ``(X^T W X)^-1`` and the Birge ratio is reported; otherwise ``sigma_hat^2 (X^T W X)^-1`` with
    ``sigma_hat^2 = r^T W r / (n - m)`` (dof n - m; NaN covariance when dof = 0).
    A rank deficiency raises :class:`RankDeficientError` naming the unobservable parameters unless
    ``allow_rank_deficient`` (then the minimum-norm solution is returned).
    """
    X = np.atleast_2d(np.asarray(X, dtype=float))
    y = np.asarray(y, dtype=float).ravel()
    n, m = X.shape
    names = list(names) if names is not None else [f"p{k}" for k in range(m)]
    if y.size != n:
        raise ProcedureError(f"stats.lsq_matrix: X has {n} rows but y has {y.size} values")
    if n < m:
        raise ProcedureError(f"stats.lsq_matrix needs n >= m; got {n} observations for {m} parameters")
    if not (np.all(np.isfinite(X)) and np.all(np.isfinite(y))):
        raise ProcedureError("stats.lsq_matrix: non-finite value in the design or the observations")
    w = np.ones(n) if weights is None else np.asarray(weights, dtype=float).ravel()
    if w.size != n or np.any(~np.isfinite(w)) or np.any(w <= 0):
        raise ProcedureError("stats.lsq_matrix: weights must be n positive finite numbers")
    rep = observability(X, names, weights=w, rtol=rtol)
    if rep["rank"] < m and not allow_rank_deficient:
        raise RankDeficientError("rank-deficient design (rank %d of %d): unobservable %s"
                                 % (rep["rank"], m, ", ".join(rep["unobservable"])), rep)
    sw = np.sqrt(w)
    As, D, _ = _scaled(X, w)
    U, s, Vt = np.linalg.svd(As, full_matrices=False)
    r = rep["rank"]
    Ur, sr, Vr = U[:, :r], s[:r], Vt[:r].T
    a = (Vr @ ((Ur.T @ (sw * y)) / sr)) / D
    cov = (Vr / sr**2) @ Vr.T / np.outer(D, D)
    res = y - X @ a
    chi2 = float(np.sum(w * res**2))
    dof = n - r
    warnings = list(rep["warnings"])
    sigma_hat, birge, weighting, cov = weighted_scale(chi2, dof, cov, absolute, warnings)
    out = LsqResult(a=a, cov=cov, residuals=res, sigma_hat=sigma_hat, dof=dof, rank=r,
                    condition=rep["condition"], names=names, weighting=weighting, chi2=chi2,
                    birge=birge, report=rep, warnings=warnings)
    out.svd = (U, s, Vt)          # of the scaled design, for callers that need its pseudo-inverse
    return out


def lsq_rows(Y: Any, X: Any, **kw: Any) -> tuple[np.ndarray, list[LsqResult]]:
    """Row form ``Y = a X`` (eq. П3.14): Y is k x n, X is m x n; returns ``a`` (k x m) and the
    per-channel column-form results (each channel is the column form with design X^T)."""
    Y = np.atleast_2d(np.asarray(Y, dtype=float))
    X = np.atleast_2d(np.asarray(X, dtype=float))
    results = [lsq_matrix(X.T, Y[k], **kw) for k in range(Y.shape[0])]
    return np.array([r.a for r in results]), results


def lsq_line(x: Any, y: Any, *, weights: Any = None, absolute: bool = False,
             intermediates: bool = False) -> dict[str, Any]:
    """Straight line ``y = a0 + a1 x`` (Appendix 2), centred form, with u and covariance."""
    x = np.asarray(x, dtype=float).ravel()
    y = np.asarray(y, dtype=float).ravel()
    n = x.size
    if n < 2 or y.size != n:
        raise ProcedureError(f"stats.lsq_line needs n >= 2 pairs; got {n} x and {y.size} y")
    if not (np.all(np.isfinite(x)) and np.all(np.isfinite(y))):
        raise ProcedureError("stats.lsq_line: non-finite value")
    s1, s2, s3, s4 = x.sum(), (x * x).sum(), y.sum(), (x * y).sum()
    delta = n * s2 - s1 * s1
    if np.ptp(x) == 0:
        raise ProcedureError("stats.lsq_line: all x are equal (Delta = 0)")
    if weights is not None:
        r = lsq_matrix(np.column_stack([np.ones(n), x]), y, weights=weights, absolute=absolute)
        a0, a1, cov, res, sig, dof = r.a[0], r.a[1], r.cov, r.residuals, r.sigma_hat, r.dof
    else:
        xb, yb = x.mean(), y.mean()
        sxx = np.sum((x - xb) ** 2)
        a1 = float(np.sum((x - xb) * (y - yb)) / sxx)
        a0 = float(yb - a1 * xb)
        res = y - a0 - a1 * x
        dof = n - 2
        sig = float(np.sqrt(np.sum(res**2) / dof)) if dof > 0 else None
        var = sig**2 if sig is not None else np.nan
        cov = var * np.array([[s2, -s1], [-s1, n]]) / delta
    out: dict[str, Any] = {"a0": float(a0), "a1": float(a1), "u_a0": float(np.sqrt(cov[0, 0])),
                           "u_a1": float(np.sqrt(cov[1, 1])), "cov": np.asarray(cov),
                           "residuals": np.asarray(res), "sigma_hat": sig, "dof": int(dof)}
    if intermediates:
        out.update(s1=float(s1), s2=float(s2), s3=float(s3), s4=float(s4), Delta=float(delta),
                   Delta0=float(s3 * s2 - s1 * s4), Delta1=float(n * s4 - s1 * s3))
    return out


def poly_back_transform(c: float, h: float, degree: int) -> np.ndarray:
    """Matrix T with a = T b: coefficients b in x' = (x - c)/h to coefficients a in powers of x."""
    T = np.zeros((degree + 1, degree + 1))
    for k in range(degree + 1):
        for i in range(k + 1):
            T[i, k] = comb(k, i) * (-c) ** (k - i) / h**k
    return T


def lsq_poly(x: Any, y: Any, degree: int, *, weights: Any = None, absolute: bool = False,
             center_scale: bool = True) -> dict[str, Any]:
    """Polynomial LS ``y = a0 + ... + am x^m`` via :func:`lsq_matrix`, centred and scaled."""
    x = np.asarray(x, dtype=float).ravel()
    y = np.asarray(y, dtype=float).ravel()
    n = x.size
    if degree < 0 or n <= degree:
        raise ProcedureError(f"stats.lsq_poly: degree {degree} needs more than {degree} points; got {n}")
    warnings = []
    if n - degree - 1 < 3:
        warnings.append("few degrees of freedom")
    if degree > 6:
        warnings.append("degree above 6: use orthogonal polynomials")
    c, h = ((x.max() + x.min()) / 2, (x.max() - x.min()) / 2) if center_scale else (0.0, 1.0)
    if h == 0:
        h = 1.0
    xs = (x - c) / h
    V = np.vander(xs, degree + 1, increasing=True)
    r = lsq_matrix(V, y, weights=weights, absolute=absolute,
                   names=[f"a{k}" for k in range(degree + 1)])
    T = poly_back_transform(c, h, degree)
    return {"coeffs": T @ r.a, "cov": T @ r.cov @ T.T, "coeffs_scaled": r.a, "cov_scaled": r.cov,
            "center": c, "half_range": h, "residuals": r.residuals, "sigma_hat": r.sigma_hat,
            "dof": r.dof, "birge": r.birge, "condition": r.condition,
            "warnings": warnings + r.warnings}
