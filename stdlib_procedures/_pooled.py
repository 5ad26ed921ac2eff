"""Reading uncertainties of one channel pooled over the steps of a plan, and the lack-of-fit test.

Each step's ``u`` is a batch-means estimate on few dof (9 for a step of under 500 samples). A fit
weighted by those u favours the steps whose u came out low and its covariance then understates
u; a fit scaled by its own reduced chi-square rests on n - p dof only. Every step of one channel
sees the same white noise, so u_i^2 m_i (m_i: the samples the batch means use) estimates one
per-sample variance: pooled with the dof of all steps it gives u_i = s_p / sqrt(m_i) on
sum(nu_i) dof. Bartlett's test checks that the steps agree; if they do not (p < 1 %), each step
keeps its own u and the outputs carry the Welch-Satterthwaite dof of the steps' u.

A fit with these absolute weights keeps a lack-of-fit test: chi^2 / (n - p) against
F(n - p, nu) (chi^2(n - p) when the u are taken as exact). At p < 1 % the model does not fit
within the noise: the fit is flagged ``lack_of_fit`` and its covariance is scaled by the reduced
chi-square, on n - p dof (the rule of the procedure specs).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any, Mapping, Sequence

import numpy as np
from scipy import stats as sps

from inertest_dsl.reduction import batch_dof, batch_samples

from ._linfit import LinearFit
from ._result import Builder, jacobian

P_HOMOGENEOUS = 0.01
P_LACK_OF_FIT = 0.01


@dataclass
class ReadingU:
    """The u the fits weight by, and the dof it rests on."""

    u: np.ndarray                 # per reading
    pooled: bool                  # one per-sample variance for all readings
    dof: float | None             # pooled: sum of the steps' dof; None when per step
    step_dof: np.ndarray          # each reading's own batch-means dof (inf: unknown/exact)
    bartlett_p: float | None

    def summary(self) -> dict[str, Any]:
        return {"pooled": self.pooled, "dof": self.dof, "bartlett_p": self.bartlett_p}


def bartlett_p(v: np.ndarray, nu: np.ndarray) -> float:
    """Bartlett's test that variance estimates ``v`` on ``nu`` dof share one variance."""
    N = float(np.sum(nu))
    k = v.size
    if k < 2 or np.any(v <= 0):
        return 1.0 if k < 2 else 0.0
    sp2 = float(np.sum(nu * v) / N)
    M = N * np.log(sp2) - float(np.sum(nu * np.log(v)))
    C = 1.0 + (np.sum(1.0 / nu) - 1.0 / N) / (3.0 * (k - 1))
    return float(sps.chi2.sf(M / C, k - 1))


def reading_u(rows: Sequence[Mapping[str, Any]], u: np.ndarray | None) -> ReadingU | None:
    """Pooled (or per-step) reading u from each row's ``u`` and sample count ``n``; None when
    the rows have no u or no ``n`` (u of unknown origin)."""
    if u is None or any(r.get("n") is None for r in rows):
        return None
    n = [int(r["n"]) for r in rows]
    d = [batch_dof(k) for k in n]
    if any(x is None for x in d):
        return None
    nu = np.array(d, float)
    m = np.array([batch_samples(k) for k in n], float)
    v = u**2 * m
    p = bartlett_p(v, nu)
    if p < P_HOMOGENEOUS:
        return ReadingU(u=np.asarray(u, float), pooled=False, dof=None, step_dof=nu,
                        bartlett_p=p)
    sp2 = float(np.sum(nu * v) / np.sum(nu))
    return ReadingU(u=np.sqrt(sp2 / m), pooled=True, dof=float(np.sum(nu)), step_dof=nu,
                    bartlett_p=p)


@dataclass
class FitU:
    """A fit's reading variances (possibly scaled by its reduced chi-square) and their dof."""

    var_y: np.ndarray
    dof: float | None             # None: per-step u (the caller forms Welch-Satterthwaite)
    chi2: float
    nu: int
    p: float | None
    lack_of_fit: bool

    def summary(self) -> dict[str, Any]:
        return {"chi2": self.chi2, "dof": self.nu, "p": self.p, "lack_of_fit": self.lack_of_fit}


def lack_of_fit(chi2: float, nu: int, dof_u: float | None) -> float | None:
    """p-value of chi^2 on ``nu`` residual dof when the u rest on ``dof_u`` dof."""
    if nu <= 0:
        return None
    if dof_u is None or not np.isfinite(dof_u):
        return float(sps.chi2.sf(chi2, nu))
    return float(sps.f.sf(chi2 / nu, nu, dof_u))


def fit_u(fit: LinearFit, U: ReadingU) -> FitU:
    """The reading variances and dof of an absolute-weight ``fit`` by ``U``, with its test."""
    nu = int(fit.res.dof)
    chi2 = float(fit.res.chi2)
    p = lack_of_fit(chi2, nu, U.dof if U.pooled else None)
    if p is not None and p < P_LACK_OF_FIT:
        return FitU(fit.var_y * chi2 / nu, float(nu), chi2, nu, p, True)
    return FitU(fit.var_y, U.dof, chi2, nu, p, False)


def ws_dofs(b: Builder, parts: Sequence[tuple[slice, np.ndarray]]) -> dict[str, float | None]:
    """Welch-Satterthwaite dof of every output of ``b`` whose Type A part comes from the base
    blocks ``parts`` (slice, dof of each of its values; the values independent)."""
    z = np.asarray(b.z, float)
    covA = b.covA
    cov = covA + b.covB
    J = jacobian(b.values, z, np.sqrt(np.clip(np.diag(cov), 0, None)))
    dA = np.diag(covA)
    out: dict[str, float | None] = {}
    for k, name in enumerate(b.names()):
        uc2 = float(J[k] @ cov @ J[k])
        den = sum(float(np.sum((J[k, s] ** 2 * dA[s]) ** 2 / nu)) for s, nu in parts)
        out[name] = float(uc2**2 / den) if den > 0 and uc2 > 0 else None
    return out
