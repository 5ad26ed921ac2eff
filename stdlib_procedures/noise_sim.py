"""Five-term noise records in numpy (the generators of rigs/fmu/common/noise_terms.h) and the
Monte Carlo uncertainty of an Allan fit.

Each term is the exact mean over the sample interval τ0 of its continuous-time process, so the
Allan variance of a simulated record follows the five-term law at every τ = M τ0: Q as a white
uniform error of quantum sqrt(12) Q on the integrated output, N white, B a bank of first-order
Gauss-Markov processes (two per decade, variance B² ln(r)/π each) whose Allan floor is flat
over the record's τ range, K a random walk, R a ramp.
"""

from __future__ import annotations

import math
from typing import Any, Callable

import numpy as np
from scipy.signal import lfilter


def _bank(tau_lo: float, tau_hi: float) -> tuple[np.ndarray, float]:
    lo, hi = math.log10(tau_lo / 100.0), math.log10(tau_hi * 30.0)
    n = int(math.ceil(2.0 * (hi - lo))) + 1
    step = (hi - lo) / (n - 1)
    return 10 ** (lo + step * np.arange(n)), step * math.log(10.0) / math.pi


def _int_var(u: float) -> float:
    if u < 1e-3:
        return u**3 * (2.0 / 3.0 - u * (0.5 - u * 7.0 / 30.0))
    e = -math.expm1(-u)
    return 2.0 * u - 2.0 * e - e * e


def simulate(n: int, tau0: float, rng: np.random.Generator, *, Q: float = 0.0, N: float = 0.0,
             B: float = 0.0, K: float = 0.0, R: float = 0.0,
             B_tau: tuple[float, float] | None = None) -> np.ndarray:
    """``n`` samples (step means) of the five-term process at interval ``tau0``.

    ``B_tau`` is the (τ_min, τ_max) range of the flat B floor (default: τ0 to n τ0).
    """
    y = np.zeros(n)
    if N:
        y += rng.normal(0.0, N / math.sqrt(tau0), n)
    if B:
        lo, hi = B_tau or (tau0, n * tau0)
        times, share = _bank(lo, hi)
        var = B * B * share
        v22 = 0.0  # the parts independent of every state: one white draw for the whole bank
        for T in times:
            u = tau0 / T
            phi, e = math.exp(-u), -math.expm1(-u)
            v1, v2, cv = var * e * (2 - e), var * T * T * _int_var(u), var * T * e * e
            a11 = math.sqrt(v1)
            a21 = cv / a11 if a11 > 0 else 0.0
            v22 += max(v2 - a21 * a21, 0.0)
            n1 = rng.standard_normal(n)
            x0 = rng.normal(0.0, math.sqrt(var))
            x_end, _ = lfilter([a11], [1.0, -phi], n1, zi=[phi * x0])
            # step mean = (T e x_start + a21 n1 + ...) / tau0, x_start = x_end shifted by one
            y[0] += T * e * x0 / tau0
            y[1:] += (T * e / tau0) * x_end[:-1]
            y += (a21 / tau0) * n1
        y += rng.normal(0.0, math.sqrt(v22) / tau0, n)
    if K:
        sh = K * math.sqrt(tau0)
        n1, n2 = rng.standard_normal(n), rng.standard_normal(n)
        walk = np.concatenate([[0.0], np.cumsum(sh * n1)[:-1]])
        y += walk + sh * (0.5 * n1 + n2 / math.sqrt(12.0))
    if R:
        y += R * tau0 * (np.arange(n) + 0.5)
    if Q:
        q = math.sqrt(12.0) * Q
        e = (rng.random(n + 1) - 0.5) * q
        y += np.diff(e) / tau0
    return y


def monte_carlo(fit_record: Callable[[np.ndarray], dict[str, float]], n: int, tau0: float,
                coeffs: dict[str, float], trials: int, seed: int = 0,
                B_tau: tuple[float, float] | None = None) -> dict[str, Any]:
    """Refit ``trials`` simulated records of the fitted coefficients; the scatter is the u.

    ``fit_record(y) -> {term: value}`` runs the same Allan variance and fit as the original.
    Returns ``{"u": {term: sd}, "mean": {term: mean}, "trials": k}``.
    """
    rng = np.random.default_rng(seed)
    vals: dict[str, list[float]] = {t: [] for t in coeffs}
    for _ in range(trials):
        y = simulate(n, tau0, rng, B_tau=B_tau, **coeffs)
        try:
            got = fit_record(y)
        except Exception:  # noqa: BLE001 - a failed refit is left out of the scatter
            continue
        for t in vals:
            vals[t].append(got[t])
    k = min((len(v) for v in vals.values()), default=0)
    return {"u": {t: float(np.std(v, ddof=1)) if len(v) > 1 else float("nan")
                  for t, v in vals.items()},
            "mean": {t: float(np.mean(v)) if v else float("nan") for t, v in vals.items()},
            "trials": k}


def demote_undetected(status: dict[str, str], value: dict[str, float],
                      u: dict[str, float]) -> None:
    """A ``dominant`` term whose Monte Carlo u does not detect it becomes ``present``.

    The fit calls a term dominant when its share of the model passes 50 % somewhere in the fit
    range; at the longest τ (or lowest f), where few clusters scatter most, that happens by
    chance to terms the record cannot show. Dominant also requires C > 2 u(C), which is
    coefficient > 4 u(coefficient) (C ∝ coefficient², u(C) = 2 C u/coefficient)."""
    for t, st in status.items():
        if st == "dominant" and not value[t] > 4.0 * u[t]:
            status[t] = "present"
