"""Two consistency checks of the anisoelastic vibration schemes (``gyro_aniso``).

*Frequency independence* (textbook §3.7.1: repeat at other fixed frequencies). Per position the
dwells of every vibration frequency are fitted twice: with slopes common to all frequencies (the
estimator's model) and with slopes per frequency (the intercepts, i.e. the static dwells, shared).
The weighted residual drop is chi^2 with 5 (n_f - 1) degrees of freedom per position when the
dwell uncertainties are known (an F statistic otherwise); a p-value below ``alpha`` warns of a
structural resonance or fixture rectification.

*Static intercepts against gyro.tf_polar* (00 §11.5, chained estimate). The intercepts a_0..a_4
(the static harmonics of the drift over the table angle) predicted from the nine drift
coefficients of an earlier gyro.tf_polar run (with its covariance) plus the Earth rate on the IA,
against the fitted ones: the differences with u from both covariances (uncorrelated runs), and
their chi^2 over the five harmonics.
"""

from __future__ import annotations

import math
from typing import Any, Sequence

import numpy as np
from scipy import stats

from inertest_dsl.errors import ProcedureError
from inertest_dsl.estimates import Estimate

from . import _floated as F
from ._chain import from_estimate


def harmonics(a: np.ndarray) -> np.ndarray:
    return np.column_stack([np.ones_like(a), np.sin(a), np.cos(a), np.sin(2 * a), np.cos(2 * a)])


def frequencies(rows: Sequence[dict]) -> list[float]:
    """The distinct vibration frequencies of the vibrated dwells (tag ``freq``)."""
    fs = set()
    for r in rows:
        if float(r["level"]) != 0.0:
            f = r.get("freq")
            fs.add(round(float(f), 9) if f is not None else 0.0)
    return sorted(fs)


def _wls(X: np.ndarray, y: np.ndarray, sig: np.ndarray):
    Xw, yw = X / sig[:, None], y / sig
    x, *_ = np.linalg.lstsq(Xw, yw, rcond=None)
    r = yw - Xw @ x
    return x, float(r @ r), Xw


def frequency_test(positions: Sequence[str], rows: Sequence[dict], y: np.ndarray,
                   var: np.ndarray, absolute: bool) -> dict[str, Any] | None:
    """Slopes common to all frequencies against slopes per frequency, summed over positions;
    None with a single frequency."""
    fl = frequencies(rows)
    if len(fl) < 2:
        return None
    drop = rss_b = 0.0
    q = n_b = 0
    per: dict[str, Any] = {}
    for pos in positions:
        k = [j for j, r in enumerate(rows) if str(r.get("position")).strip() == pos]
        sub = [rows[j] for j in k]
        a = np.array([float(r["angle"]) for r in sub])
        w2 = np.array([float(r["level"]) ** 2 for r in sub])
        fr = np.array([round(float(r.get("freq") or 0.0), 9) for r in sub])
        Hh = harmonics(a)
        sig = np.sqrt(var[k]) if absolute else np.ones(len(k))
        _, rss_common, _ = _wls(np.column_stack([Hh, Hh * w2[:, None]]), y[k], sig)
        used = [f for f in fl if np.any((fr == f) & (w2 > 0))]
        Xb = np.column_stack([Hh] + [Hh * (w2 * (fr == f))[:, None] for f in used])
        xb, rss_sep, Xw = _wls(Xb, y[k], sig)
        P = np.linalg.pinv(Xw.T @ Xw)
        if not absolute:
            P = P * rss_sep / max(len(k) - Xb.shape[1], 1)
        per[pos] = {f"{f:g} Hz": {"slopes": xb[5 + 5 * i: 10 + 5 * i].tolist(),
                                  "slopes_u": np.sqrt(np.diag(P)[5 + 5 * i: 10 + 5 * i]).tolist()}
                    for i, f in enumerate(used)}
        drop += rss_common - rss_sep
        rss_b += rss_sep
        q += 5 * (len(used) - 1)
        n_b += len(k) - Xb.shape[1]
    if q == 0:
        return None
    if absolute:
        stat, p = drop, float(stats.chi2.sf(drop, q))
        kind = "chi2"
    else:
        if n_b <= 0:
            return None
        stat = (drop / q) / (rss_b / n_b)
        p, kind = float(stats.f.sf(stat, q, n_b)), "F"
    return {"statistic": float(stat), "kind": kind, "dof": q, "p_value": p,
            "frequencies_hz": fl, "per_frequency": per}


def static_pattern(proc: str, frames_of, position: str, lat: float, g: float):
    """5 x 9 map from the drift coefficients to the static harmonics, and the harmonics of the
    Earth rate on the IA, of a position (64 angles, exact for these trigonometric terms)."""
    C0, t, _ = frames_of(proc, position, lat)
    a = np.arange(64) * 2 * math.pi / 64
    C = F.rot(t, a) @ C0
    R = F.regressors(g * C[:, 2, :])
    earth = F.OMEGA_E * (C[:, :, 1] @ np.array([0.0, math.cos(lat), math.sin(lat)]))
    H = harmonics(a)
    return (np.linalg.lstsq(H, R, rcond=None)[0], np.linalg.lstsq(H, earth, rcond=None)[0])


def static_check(proc: str, frames_of, positions: Sequence[str], intercepts: Sequence[np.ndarray],
                 covs: Sequence[np.ndarray], static: Estimate, lat: float, g: float):
    """(differences fitted - predicted per position and harmonic, their covariance, chi^2, dof,
    p) against the coefficients of ``static`` (a gyro.tf_polar estimate)."""
    if static.procedure != "gyro.tf_polar":
        raise ProcedureError(f"{proc}: input 'static' must be a gyro.tf_polar result (got "
                             f"{static.procedure})")
    vals, (_, Cth) = from_estimate(static, F.NAMES, proc, "input 'static'")
    th = np.array([vals[n][0] for n in F.NAMES])
    d, blocks = [], []
    for pos, a_hat, Pa in zip(positions, intercepts, covs):
        S, e = static_pattern(proc, frames_of, pos, lat, g)
        d.append(np.asarray(a_hat) - (S @ th + e))
        blocks.append((S, Pa))
    d = np.concatenate(d)
    n = len(d)
    Cd = np.zeros((n, n))
    Ss = np.vstack([S for S, _ in blocks])
    Cd += Ss @ Cth @ Ss.T  # one tf_polar result: correlated across positions
    for k, (_, Pa) in enumerate(blocks):
        Cd[5 * k:5 * k + 5, 5 * k:5 * k + 5] += Pa
    chi = float(d @ np.linalg.pinv(Cd) @ d)
    dof = int(np.linalg.matrix_rank(Cd))
    return d, Cd, chi, dof, float(stats.chi2.sf(chi, dof)) if dof else float("nan")
