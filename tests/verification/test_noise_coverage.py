"""Monte Carlo coverage of the noise fits' k = 2 intervals (``make verify``).

INERTEST_NOISE_LONG=1: ``INERTEST_NOISE_TRIALS`` (default 200) trials of the five-term process
(the generators of noise_terms.h, the noise of every FMU model). A term is identifiable only
where the record's tau (or frequency) range reaches the region it dominates, so each trial has
three records, short and fast to long and slow, each of at most 36000 samples: 3 min at 100 Hz
(Q, N), 30 min at 10 Hz (N, B) and 10 h at 1 Hz (K, R). In each record a term is scored where
the truth makes it dominant (over half the model's sigma^2 at some tau of the Allan fit range,
over half the PSD in some bin of the PSD fit band): there the truth must lie within 2u of the
estimate, whatever status the fit gave. Each record goes through stats.allan_fit with its Monte
Carlo u (the computation of noise.allan and noise.gyro_allan, which differ only in units) and
stats.psd_fit with its Monte Carlo u (that of noise.psd). Pooled over the scored terms the
coverage is 95 +- 3 %; the terms fitted at zero are upper bounds that hold as often. Coverage
per term and record, the number of scored terms and the terms the fit called dominant where
the truth is not (false detections) are printed. A trial costs about 2 s of CPU.
"""

from __future__ import annotations

import math
import os

import numpy as np
import pytest

from inertest_dsl.api import estimate
from stdlib_procedures.allan_fit import TERMS, model_avar
from stdlib_procedures.noise_psd import PSD_TERMS, psd_fit, psd_monte_carlo, psd_welch
from stdlib_procedures.noise_sim import simulate

LONG = os.environ.get("INERTEST_NOISE_LONG") == "1"
TRIALS = int(os.environ.get("INERTEST_NOISE_TRIALS", "200"))
TRUE = dict(Q=1e-4, N=4.9e-4, B=2e-4, K=1.6e-5, R=3e-7)
RECORDS = (("100Hz-3min", 100.0, 18000), ("10Hz-30min", 10.0, 18000),
           ("1Hz-10h", 1.0, 36000))
MC = 20


def allan_identifiable(tau: np.ndarray) -> set[str]:
    tot = model_avar(tau, **TRUE)
    return {t for t in TERMS if np.max(model_avar(tau, **{t: TRUE[t]}) / tot) > 0.5}


def psd_identifiable(f: np.ndarray, tau0: float) -> set[str]:
    part = {"N": np.full_like(f, TRUE["N"] ** 2), "B": TRUE["B"] ** 2 / (2 * math.pi * f),
            "K": (TRUE["K"] / (2 * math.pi)) ** 2 / f**2,
            "Q": 4.0 / tau0 * np.sin(math.pi * f * tau0) ** 2 * TRUE["Q"] ** 2}
    tot = sum(part.values())
    return {t for t in PSD_TERMS if np.max(part[t] / tot) > 0.5}


class _Score:
    """k = 2 hits of the identifiable terms per term and record, bounds, false detections."""

    def __init__(self, name: str) -> None:
        self.name = name
        self.hits: dict[str, list[bool]] = {}
        self.bound_ok = self.bounds = 0
        self.false: dict[str, int] = {}

    def add(self, values, us, status, scored: set[str], label: str) -> None:
        for t, v in values.items():
            if t in scored:
                self.hits.setdefault(f"{t}@{label}", []).append(abs(v - TRUE[t]) <= 2 * us[t])
            elif status[t] == "dominant":
                self.false[f"{t}@{label}"] = self.false.get(f"{t}@{label}", 0) + 1
            if v == 0.0:
                self.bounds += 1
                self.bound_ok += TRUE[t] <= 2 * us[t]

    @property
    def coverage(self) -> float:
        h = [x for v in self.hits.values() for x in v]
        return float(np.mean(h)) if h else float("nan")

    def report(self, trials: int) -> str:
        per = ", ".join(f"{t} {np.mean(v):.3f} ({len(v)})" for t, v in self.hits.items())
        n = sum(len(v) for v in self.hits.values())
        fd = ", ".join(f"{t} {k}" for t, k in self.false.items()) or "none"
        return (f"{self.name}: {trials} trials, k=2 coverage {self.coverage:.3f} over {n} "
                f"scored terms [{per}]; upper bounds held {self.bound_ok}/{self.bounds}; "
                f"dominant where the truth is not: {fd}")


@pytest.mark.skipif(not LONG, reason="long Monte Carlo coverage: make verify")
def test_noise_fits_k2_coverage():
    rng = np.random.default_rng(2024)
    allan, psd = _Score("stats.allan_fit (noise.allan, noise.gyro_allan)"), \
        _Score("stats.psd_fit (noise.psd)")
    for i in range(TRIALS):
        for label, fs, n in RECORDS:
            tau0 = 1.0 / fs
            y = simulate(n, tau0, rng, **TRUE)
            a = estimate("stats.allan_fit", y, sample_rate=fs, monte_carlo=MC, seed=i)
            tau = np.asarray(a.extra["fit_curve"]["tau_s"])
            allan.add({t: a[f"allan_{t}"].value for t in TERMS},
                      {t: a[f"allan_{t}"].u for t in TERMS},
                      {t: a[f"allan_{t}"].flags[0] for t in TERMS}, allan_identifiable(tau),
                      label)
            w = psd_welch(y, tau0)
            p = psd_monte_carlo(psd_fit(w, tau0), n, tau0, MC, i)
            psd.add(p["value"], p["u"], p["status"], psd_identifiable(p["f_bins"], tau0), label)
    print()
    for s in (allan, psd):
        print(s.report(TRIALS))
    for s in (allan, psd):
        assert 0.92 <= s.coverage <= 0.98, s.report(TRIALS)
        assert s.bounds == 0 or s.bound_ok / s.bounds >= 0.92, s.report(TRIALS)
